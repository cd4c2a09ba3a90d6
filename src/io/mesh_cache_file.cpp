#include "autosculpt/io/mesh_cache_file.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "autosculpt/core/error.h"

namespace autosculpt {

namespace {

constexpr char kMagic[8] = {'A', 'S', 'M', 'C', 'A', 'C', 'H', 'E'};
constexpr std::size_t kHeaderSize = 48;
constexpr std::uint64_t kP0 = 0xa0761d6478bd642full, kP1 = 0xe7037ed1a0b428dbull, kP2 = 0x8ebc6af09c88c6e3ull;

constexpr bool little_endian() {
#if defined(__BYTE_ORDER__) && defined(__ORDER_BIG_ENDIAN__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  return false;
#else
  return true;
#endif
}

inline std::uint64_t bswap64(std::uint64_t v) { return __builtin_bswap64(v); }

inline std::uint64_t load_le64(const unsigned char* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return little_endian() ? v : bswap64(v);
}

// 64x64 -> 128 multiply, folded: the mixing step of the hash.
inline std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  const unsigned __int128 r = static_cast<unsigned __int128>(a) * b;
  return static_cast<std::uint64_t>(r) ^ static_cast<std::uint64_t>(r >> 64);
}

void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
std::uint32_t get_u32(const unsigned char* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
std::uint64_t get_u64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

// Appends `count` 8-byte (or 4-byte) words in little-endian order.
template <class T>
void put_array(std::string& out, const T* data, std::size_t count) {
  if (count == 0) return;  // an empty mesh: data may be null (memcpy's arguments must not be)
  static_assert(sizeof(T) == 8 || sizeof(T) == 4, "words of 4 or 8 bytes");
  const std::size_t at = out.size();
  out.resize(at + count * sizeof(T));
  std::memcpy(&out[at], data, count * sizeof(T));
  if (!little_endian()) {
    for (std::size_t i = 0; i < count; ++i) {
      char* w = &out[at + i * sizeof(T)];
      for (std::size_t a = 0, b = sizeof(T) - 1; a < b; ++a, --b) std::swap(w[a], w[b]);
    }
  }
}
template <class T>
void get_array(T* data, const unsigned char* p, std::size_t count) {
  if (count == 0) return;
  std::memcpy(data, p, count * sizeof(T));
  if (!little_endian()) {
    unsigned char* d = reinterpret_cast<unsigned char*>(data);
    for (std::size_t i = 0; i < count; ++i) {
      unsigned char* w = d + i * sizeof(T);
      for (std::size_t a = 0, b = sizeof(T) - 1; a < b; ++a, --b) std::swap(w[a], w[b]);
    }
  }
}

}  // namespace

std::uint64_t hash64(const void* data, std::size_t size, std::uint64_t seed) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = mix(seed ^ kP0, static_cast<std::uint64_t>(size) ^ kP1);
  std::size_t i = 0;
  // Two independent lanes so the multiplies overlap.
  std::uint64_t h2 = h ^ kP2;
  for (; i + 16 <= size; i += 16) {
    h = mix(load_le64(p + i) ^ kP1, h ^ kP0);
    h2 = mix(load_le64(p + i + 8) ^ kP2, h2 ^ kP0);
  }
  std::uint64_t tail = 0;
  std::size_t shift = 0;
  for (; i < size; ++i, shift += 8) {
    if (shift == 64) {
      h = mix(tail ^ kP1, h ^ kP0);
      tail = 0;
      shift = 0;
    }
    tail |= static_cast<std::uint64_t>(p[i]) << shift;
  }
  h = mix(tail ^ kP2, h ^ kP1);
  return mix(h ^ kP0, h2 ^ kP2);
}

void Hasher::add_u64(std::uint64_t v) {
  h_ = mix(v ^ kP1, h_ ^ kP0);
  ++n_;
}
void Hasher::add(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, 8);
  add_u64(b);
}
void Hasher::add(std::string_view s) {
  add_u64(s.size());
  add_bytes(s.data(), s.size());
}
std::uint64_t Hasher::value() const { return mix(h_ ^ kP2, n_ ^ kP1); }

std::uint64_t hash_mesh(const TriangleMesh& m) {
  static_assert(sizeof(Vec3) == 24, "Vec3 is three packed doubles");
  Hasher h(0x6d657368);
  h.add_u64(m.positions.size());
  h.add_bytes(m.positions.data(), m.positions.size() * sizeof(Vec3));
  h.add_u64(m.triangles.size());
  h.add_bytes(m.triangles.data(), m.triangles.size() * sizeof(m.triangles[0]));
  h.add_u64(m.normals.size());
  h.add_bytes(m.normals.data(), m.normals.size() * sizeof(Vec3));
  return h.value();
}

std::string encode_mesh_cache(const MeshCacheEntry& e) {
  const TriangleMesh& m = e.mesh;
  const bool normals = !m.normals.empty();
  if (normals && m.normals.size() != m.positions.size())
    throw Error("mesh cache: the mesh has " + std::to_string(m.normals.size()) + " normals for " +
                std::to_string(m.positions.size()) + " vertices");
  std::string out;
  out.reserve(kHeaderSize + m.positions.size() * 48 + m.triangles.size() * 12 + 8);
  out.append(kMagic, 8);
  put_u32(out, kMeshCacheFormatVersion);
  put_u32(out, static_cast<std::uint32_t>(e.frame_index));
  put_u64(out, e.key);
  put_u64(out, m.positions.size());
  put_u64(out, m.triangles.size());
  put_u32(out, normals ? 1u : 0u);
  put_u32(out, 0);
  put_array(out, reinterpret_cast<const double*>(m.positions.data()), m.positions.size() * 3);
  if (normals) put_array(out, reinterpret_cast<const double*>(m.normals.data()), m.normals.size() * 3);
  put_array(out, reinterpret_cast<const std::int32_t*>(m.triangles.data()), m.triangles.size() * 3);
  put_u64(out, hash64(out.data(), out.size()));
  return out;
}

MeshCacheEntry decode_mesh_cache(std::string_view bytes, const std::string& name) {
  const unsigned char* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t n = bytes.size();
  if (n < 12 || std::memcmp(p, kMagic, 8) != 0) throw Error(name, "", "not a mesh cache file");
  const std::uint32_t version = get_u32(p + 8);
  if (version > kMeshCacheFormatVersion)
    throw Error(name, "", "written by a newer version (cache format " + std::to_string(version) +
                              "; this library reads " + std::to_string(kMeshCacheFormatVersion) + ")");
  if (version != kMeshCacheFormatVersion)
    throw Error(name, "", "unknown cache format " + std::to_string(version));
  if (n < kHeaderSize + 8)
    throw Error(name, "", "truncated (" + std::to_string(n) + " bytes, shorter than the header)");
  MeshCacheEntry e;
  e.frame_index = static_cast<std::int32_t>(get_u32(p + 12));
  e.key = get_u64(p + 16);
  const std::uint64_t nv = get_u64(p + 24), nf = get_u64(p + 32);
  const std::uint32_t flags = get_u32(p + 40);
  if ((flags & ~1u) != 0 || get_u32(p + 44) != 0) throw Error(name, "", "unknown flags in the header");
  const bool normals = flags & 1u;
  // Sizes in 128 bits: counts from a corrupted header must not overflow.
  const unsigned __int128 want = static_cast<unsigned __int128>(kHeaderSize) + 8 +
                                 static_cast<unsigned __int128>(nv) * (normals ? 48 : 24) +
                                 static_cast<unsigned __int128>(nf) * 12;
  if (want != n) {
    const std::string said = want > std::numeric_limits<std::uint64_t>::max()
                                 ? std::string("more than 2^64")
                                 : std::to_string(static_cast<std::uint64_t>(want));
    throw Error(name, "", (want > n ? "truncated (" : "wrong size (") + std::to_string(n) +
                              " bytes, the header says " + said + ")");
  }
  if (get_u64(p + n - 8) != hash64(p, n - 8))
    throw Error(name, "", "integrity checksum mismatch (the file is corrupted)");
  if (nv > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max()) ||
      nf > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max()))
    throw Error(name, "", "more vertices or triangles than a mesh can hold");
  TriangleMesh& m = e.mesh;
  std::size_t at = kHeaderSize;
  m.positions.resize(nv);
  get_array(reinterpret_cast<double*>(m.positions.data()), p + at, nv * 3);
  at += nv * 24;
  if (normals) {
    m.normals.resize(nv);
    get_array(reinterpret_cast<double*>(m.normals.data()), p + at, nv * 3);
    at += nv * 24;
  }
  m.triangles.resize(nf);
  get_array(reinterpret_cast<std::int32_t*>(m.triangles.data()), p + at, nf * 3);
  const std::string problem = m.check();
  if (!problem.empty()) throw Error(name, "", problem);
  for (const Vec3& v : m.normals)
    if (!v.allFinite()) throw Error(name, "", "a normal is not finite");
  return e;
}

}  // namespace autosculpt
