#include "autosculpt/mesh/block_mesh.h"

#include <algorithm>
#include <cstring>
#include <unordered_set>

namespace autosculpt {

namespace {

// Splits `data` into blocks of kBlockSize, taking like[b] where its bytes are
// equal (a bitwise compare: -0.0 and 0.0 differ, NaN payloads count).
template <class T>
void split(const std::vector<T>& data, const std::vector<std::shared_ptr<const std::vector<T>>>* like,
           std::vector<std::shared_ptr<const std::vector<T>>>& out) {
  const std::size_t n = data.size(), bs = BlockMesh::kBlockSize;
  out.reserve((n + bs - 1) / bs);
  for (std::size_t b = 0; b * bs < n; ++b) {
    const std::size_t begin = b * bs, len = std::min(bs, n - begin);
    if (like && b < like->size()) {
      const auto& old = (*like)[b];
      if (old->size() == len && std::memcmp(old->data(), data.data() + begin, len * sizeof(T)) == 0) {
        out.push_back(old);
        continue;
      }
    }
    out.push_back(std::make_shared<const std::vector<T>>(data.begin() + static_cast<std::ptrdiff_t>(begin),
                                                         data.begin() + static_cast<std::ptrdiff_t>(begin + len)));
  }
}

template <class T>
void join(const std::vector<std::shared_ptr<const std::vector<T>>>& blocks, std::size_t n, std::vector<T>& out) {
  out.clear();
  out.reserve(n);
  for (const auto& b : blocks) out.insert(out.end(), b->begin(), b->end());
}

template <class T>
bool equal(const std::vector<std::shared_ptr<const std::vector<T>>>& blocks, const std::vector<T>& data) {
  std::size_t at = 0;
  for (const auto& b : blocks) {
    if (at + b->size() > data.size() || !std::equal(b->begin(), b->end(), data.begin() + static_cast<std::ptrdiff_t>(at)))
      return false;
    at += b->size();
  }
  return at == data.size();
}

template <class T>
std::size_t shared(const std::vector<std::shared_ptr<const std::vector<T>>>& a,
                   const std::vector<std::shared_ptr<const std::vector<T>>>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) n += a[i] == b[i];
  return n;
}

}  // namespace

BlockMesh::BlockMesh(const TriangleMesh& mesh, const BlockMesh* like)
    : vertices_(mesh.positions.size()), triangles_(mesh.triangles.size()) {
  split(mesh.positions, like ? &like->positions_ : nullptr, positions_);
  split(mesh.normals, like ? &like->normals_ : nullptr, normals_);
  split(mesh.triangles, like ? &like->triangle_blocks_ : nullptr, triangle_blocks_);
}

TriangleMesh BlockMesh::to_triangle_mesh() const {
  TriangleMesh m;
  join(positions_, vertices_, m.positions);
  if (!normals_.empty()) join(normals_, vertices_, m.normals);
  join(triangle_blocks_, triangles_, m.triangles);
  return m;
}

std::size_t BlockMesh::blocks_shared_with(const BlockMesh& other) const {
  return shared(positions_, other.positions_) + shared(normals_, other.normals_) +
         shared(triangle_blocks_, other.triangle_blocks_);
}

std::size_t BlockMesh::data_bytes() const {
  std::size_t normals = 0;
  for (const auto& b : normals_) normals += b->size();
  return (vertices_ + normals) * sizeof(Vec3) + triangles_ * sizeof(std::array<int32_t, 3>);
}

std::size_t BlockMesh::distinct_bytes(const std::vector<const BlockMesh*>& meshes) {
  std::unordered_set<const void*> seen;
  std::size_t bytes = 0;
  auto count = [&](const auto& blocks) {
    bytes += blocks.capacity() * sizeof(blocks[0]);
    for (const auto& b : blocks)
      if (seen.insert(b.get()).second) bytes += b->capacity() * sizeof((*b)[0]) + sizeof(*b);
  };
  for (const BlockMesh* m : meshes) {
    if (!m) continue;
    count(m->positions_);
    count(m->normals_);
    count(m->triangle_blocks_);
  }
  return bytes;
}

bool BlockMesh::operator==(const TriangleMesh& m) const {
  return equal(positions_, m.positions) && equal(normals_, m.normals) && equal(triangle_blocks_, m.triangles);
}

}  // namespace autosculpt
