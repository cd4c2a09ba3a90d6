#pragma once
// BlockMesh: an immutable TriangleMesh kept in fixed-size blocks that meshes
// made from one another share (copy-on-write at block granularity).
//
// A keyframe that copies an earlier one usually changes a small part of it
// (a few strokes): stored as a BlockMesh "like" the frame it copies, every
// block of positions, normals or triangles that is equal bit for bit to the
// block at the same place in that frame is the same object, held by
// shared_ptr<const ...>; only the changed blocks take memory. Dynamic
// topology appends vertices and triangles at the end and fills removed slots
// with the last element (SculptMesh::compact), so the blocks it does not touch
// stay where they were and stay shared (the tail blocks differ).
//
// Immutable once made, so several threads may read one (and share its
// blocks) without locks; to_triangle_mesh() materialises the plain mesh
// where a TriangleMesh is needed (the frame shown, the predictor's input).
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "autosculpt/core/types.h"
#include "autosculpt/mesh/triangle_mesh.h"

namespace autosculpt {

class BlockMesh {
public:
  /// Vertices (positions, normals) and triangles per block: 512 x 24 bytes =
  /// 12 KB, small enough that a stroke's scattered vertex ranges change few of
  /// the bytes, large enough that the block pointers (about 40 bytes a block)
  /// cost under 0.4%.
  static constexpr std::size_t kBlockSize = 512;

  BlockMesh() = default;
  /// Stores `mesh`. With `like` (e.g. the shape of the frame this one
  /// copies), every block equal bit for bit to `like`'s block at the same
  /// index is shared with it instead of copied.
  explicit BlockMesh(const TriangleMesh& mesh, const BlockMesh* like = nullptr);

  /// The plain mesh, bit for bit the one stored.
  TriangleMesh to_triangle_mesh() const;

  std::size_t vertex_count() const { return vertices_; }
  std::size_t triangle_count() const { return triangles_; }
  bool has_normals() const { return !normals_.empty() || vertices_ == 0; }

  /// Blocks (positions, normals and triangles together), and how many of
  /// them are the very objects `other` holds (shared, not copies).
  std::size_t block_count() const { return positions_.size() + normals_.size() + triangle_blocks_.size(); }
  std::size_t blocks_shared_with(const BlockMesh& other) const;
  /// Bytes of all the blocks' data (what a plain TriangleMesh of it takes).
  std::size_t data_bytes() const;

  /// Bytes of the distinct blocks of all `meshes` together (each shared block
  /// counted once) plus their pointers: what they take in memory.
  static std::size_t distinct_bytes(const std::vector<const BlockMesh*>& meshes);

  bool operator==(const TriangleMesh& m) const;

private:
  using Positions = std::vector<Vec3>;
  using Triangles = std::vector<std::array<int32_t, 3>>;
  std::vector<std::shared_ptr<const Positions>> positions_, normals_;
  std::vector<std::shared_ptr<const Triangles>> triangle_blocks_;
  std::size_t vertices_ = 0, triangles_ = 0;
};

}  // namespace autosculpt
