// Tests of include/autosculpt/io/mesh_cache_file.h: a cache file round-trips
// a mesh bit for bit, and any damage to it (truncation, a flipped bit, a
// foreign or newer file, absurd counts) is refused with a reason, not a crash.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "autosculpt/core/error.h"
#include "autosculpt/io/mesh_cache_file.h"
#include "autosculpt/mesh/icosphere.h"

using namespace autosculpt;

namespace {
MeshCacheEntry sample_entry() {
  MeshCacheEntry e;
  e.frame_index = 7;
  e.key = 0x0123456789abcdefull;
  e.mesh = make_icosphere(1);
  e.mesh.positions[3].x() = -0.0;                      // signed zero kept
  e.mesh.positions[4].y() = std::nextafter(0.5, 1.0);  // last bit kept
  e.mesh.compute_vertex_normals();
  return e;
}

std::string reason(const std::string& bytes) {
  try {
    decode_mesh_cache(bytes, "f");
  } catch (const Error& e) {
    return e.message();
  }
  return "";
}
}  // namespace

TEST_CASE("mesh cache file: round trip is bit for bit", "[io][cache]") {
  const MeshCacheEntry e = sample_entry();
  const std::string bytes = encode_mesh_cache(e);
  const MeshCacheEntry d = decode_mesh_cache(bytes);
  CHECK(d.frame_index == 7);
  CHECK(d.key == e.key);
  CHECK(d.mesh == e.mesh);
  CHECK(std::signbit(d.mesh.positions[3].x()));
  CHECK(hash_mesh(d.mesh) == hash_mesh(e.mesh));
  // Without normals as well.
  MeshCacheEntry bare = e;
  bare.mesh.normals.clear();
  CHECK(decode_mesh_cache(encode_mesh_cache(bare)).mesh == bare.mesh);
  CHECK(encode_mesh_cache(bare).size() < bytes.size());
}

TEST_CASE("mesh cache file: every truncation is refused as truncated", "[io][cache]") {
  const std::string bytes = encode_mesh_cache(sample_entry());
  for (std::size_t n = 0; n < bytes.size(); n += (n < 64 ? 1 : 97)) {
    INFO("length " << n);
    const std::string r = reason(bytes.substr(0, n));
    CHECK(!r.empty());
    if (n >= 56) CHECK(r.find("truncated") != std::string::npos);
  }
  CHECK(reason(bytes + "x").find("wrong size") != std::string::npos);
}

TEST_CASE("mesh cache file: a flipped bit anywhere is refused", "[io][cache]") {
  const std::string bytes = encode_mesh_cache(sample_entry());
  int refused = 0, tried = 0;
  for (std::size_t i = 0; i < bytes.size(); i += 13) {
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ (1 << (i % 8)));
    ++tried;
    refused += !reason(bad).empty();
  }
  CHECK(refused == tried);
  // In the payload the reason is the integrity check.
  std::string bad = bytes;
  bad[bytes.size() / 2] ^= 0x10;
  CHECK(reason(bad).find("integrity checksum mismatch") != std::string::npos);
}

TEST_CASE("mesh cache file: foreign, newer and absurd files say what they are", "[io][cache]") {
  CHECK(reason("") == "not a mesh cache file");
  CHECK(reason("{\"format\":\"autosculpt.session\"}") == "not a mesh cache file");
  std::string bytes = encode_mesh_cache(sample_entry());
  std::string newer = bytes;
  newer[8] = 2;
  CHECK(reason(newer).find("newer version (cache format 2") != std::string::npos);
  // A vertex count of 2^63 must not allocate or overflow.
  std::string huge = bytes;
  huge[31] = static_cast<char>(0x80);
  CHECK(reason(huge).find("truncated") != std::string::npos);
  // A triangle index out of range, with a valid checksum: the mesh check catches it.
  MeshCacheEntry e = sample_entry();
  e.mesh.triangles[2][1] = 1000;
  CHECK(reason(encode_mesh_cache(e)).find("triangle 2") != std::string::npos);
  e = sample_entry();
  e.mesh.positions[1].z() = std::numeric_limits<double>::quiet_NaN();
  CHECK(!reason(encode_mesh_cache(e)).empty());
}

TEST_CASE("hash64: depends on every byte and the length, chains with the seed", "[io][cache]") {
  std::string a(1000, 'a');
  const std::uint64_t h = hash64(a.data(), a.size());
  CHECK(hash64(a.data(), a.size()) == h);
  CHECK(hash64(a.data(), a.size() - 1) != h);
  CHECK(hash64(a.data(), a.size(), 1) != h);
  for (std::size_t i : {0u, 7u, 8u, 15u, 16u, 500u, 999u}) {
    std::string b = a;
    b[i] = 'b';
    CHECK(hash64(b.data(), b.size()) != h);
  }
  CHECK(hash64("", 0) != hash64("\0", 1));
  Hasher x, y;
  x.add(1.0);
  x.add(2.0);
  y.add(2.0);
  y.add(1.0);
  CHECK(x.value() != y.value());
  Hasher p, q;
  p.add(0.0);
  q.add(-0.0);
  CHECK(p.value() != q.value());
}

TEST_CASE("mesh cache file: an empty mesh round-trips (no copy from or to a null array)", "[io][cache]") {
  // Found by fuzz_cache_reader in a 10-minute run: a header with zero vertices
  // and triangles passed a null pointer to memcpy (undefined behaviour, caught
  // by UBSan in the sanitizer build that runs this test).
  MeshCacheEntry e;
  e.frame_index = 3;
  e.key = 42;
  const MeshCacheEntry d = decode_mesh_cache(encode_mesh_cache(e));
  CHECK(d.frame_index == 3);
  CHECK(d.key == 42);
  CHECK(d.mesh.positions.empty());
  CHECK(d.mesh.triangles.empty());
  // The fuzzer's input itself: read or refused, never undefined behaviour.
  const unsigned char raw[] = {0x41, 0x53, 0x4d, 0x43, 0x41, 0x43, 0x48, 0x45, 0x01, 0, 0, 0, 0, 0, 0, 0,
                               0,    0,    0,    0,    0,    0,    0,    0,    0,    0, 0, 0, 0, 0, 0, 0,
                               0,    0,    0,    0,    0,    0,    0,    0,    0,    0, 0, 0, 0, 0, 0, 0,
                               0x96, 0xd8, 0x3e, 0x97, 0x4e, 0x61, 0xa9, 0xcb};
  const std::string bytes(reinterpret_cast<const char*>(raw), sizeof raw);
  const std::string r = reason(bytes);
  if (r.empty()) CHECK(decode_mesh_cache(bytes, "f").mesh.positions.empty());
}
