#pragma once
// One file of the keyframe mesh cache (SESSION.cache/frame-<index>.mesh): a
// frame's final mesh in binary, with the checksum of what it was computed
// from (its key) and a checksum of the file itself.
//
// Layout (little-endian, no padding):
//   offset  size          field
//   0       8             magic "ASMCACHE"
//   8       4   u32       format version (kMeshCacheFormatVersion)
//   12      4   i32       the frame's timeline index
//   16      8   u64       key: checksum over what the mesh was computed from
//                         (the frame's operations, its start, the engine
//                         settings and version; see sculpt/frame_cache.h)
//   24      8   u64       V, vertex count
//   32      8   u64       F, triangle count
//   40      4   u32       flags: bit 0 = per-vertex normals present
//   44      4   u32       reserved, 0
//   48      24V f64       positions, x y z per vertex
//   ...     24V f64       normals (only with flag bit 0)
//   ...     12F i32       triangles, three vertex indices each
//   end-8   8   u64       integrity: hash64 of every byte before it
// A reader accepts a file only when the size is exactly what the counts say,
// the integrity checksum matches, every index is in range and every number
// finite; a file of a newer format version is refused by name.
#include <cstdint>
#include <string>
#include <string_view>

#include "autosculpt/mesh/triangle_mesh.h"

namespace autosculpt {

constexpr std::uint32_t kMeshCacheFormatVersion = 1;

/// A 64-bit non-cryptographic hash (8 bytes a step, multiply-xorshift mixing),
/// the same on every platform of either byte order. Meant to detect edits,
/// torn writes and bit rot, not an adversary. `seed` chains hashes.
std::uint64_t hash64(const void* data, std::size_t size, std::uint64_t seed = 0);

/// Incremental form of hash64 over a sequence of values (order matters):
/// Hasher h; h.add(x); h.add(y); h.value(). Doubles are hashed by their bits.
class Hasher {
public:
  explicit Hasher(std::uint64_t seed = 0) : h_(seed ^ 0x9e3779b97f4a7c15ull) {}
  void add_u64(std::uint64_t v);
  void add(double v);
  void add(std::int64_t v) { add_u64(static_cast<std::uint64_t>(v)); }
  void add(int v) { add_u64(static_cast<std::uint64_t>(static_cast<std::int64_t>(v))); }
  void add(bool v) { add_u64(v ? 1u : 0u); }
  void add(std::string_view s);
  void add_bytes(const void* data, std::size_t size) { add_u64(hash64(data, size, h_)); }
  std::uint64_t value() const;

private:
  std::uint64_t h_;
  std::uint64_t n_ = 0;
};

/// Hash of a mesh's positions, triangles and normals (what TriangleMesh::operator== compares).
std::uint64_t hash_mesh(const TriangleMesh& mesh);

struct MeshCacheEntry {
  int frame_index = 0;
  std::uint64_t key = 0;
  TriangleMesh mesh;
};

/// The bytes of a cache file holding `entry`.
std::string encode_mesh_cache(const MeshCacheEntry& entry);

/// Parses a cache file. Throws Error(name, "", reason) with a short reason:
/// "not a mesh cache file", "truncated (N bytes, the header says M)",
/// "integrity checksum mismatch (the file is corrupted)", "written by a newer
/// version (cache format 3; this library reads 1)", "triangle 7 refers to
/// vertex 90 of 80", ... Never reads outside `bytes`, whatever they hold.
MeshCacheEntry decode_mesh_cache(std::string_view bytes, const std::string& name = "mesh cache");

}  // namespace autosculpt
