#pragma once
// MeshBuffers: a SculptMesh on the GPU (vertex array, interleaved positions
// and normals as float32, uint32 triangle indices), kept up to date from the
// engine's dirty ranges: after a stroke only the touched vertex and triangle
// ranges are uploaded (glBufferSubData); the buffers are reallocated (with
// room to grow) only when the mesh outgrows them.
#include <cstddef>
#include <cstdint>

#include "autosculpt/sculpt/sculpt_mesh.h"

namespace autosculpt::viewer {

struct UploadStats {
  std::size_t bytes = 0;       ///< uploaded by the last sync
  int ranges = 0;              ///< glBufferSubData calls of the last sync
  bool full = false;           ///< the last sync uploaded everything
  std::size_t total_bytes = 0; ///< since creation
};

class MeshBuffers {
public:
  MeshBuffers() = default;
  ~MeshBuffers();
  MeshBuffers(const MeshBuffers&) = delete;
  MeshBuffers& operator=(const MeshBuffers&) = delete;

  /// Uploads what `dirty` says changed in `mesh` (everything when `full`, on
  /// first use, or when the mesh no longer fits).
  void sync(const SculptMesh& mesh, const DirtyRanges& dirty, bool full);
  /// Draws the triangles (the caller has bound the program).
  void draw() const;
  int triangle_count() const { return triangles_; }
  const UploadStats& stats() const { return stats_; }

private:
  unsigned vao_ = 0, vbo_ = 0, ibo_ = 0;
  int vertex_capacity_ = 0, triangle_capacity_ = 0;
  int vertices_ = 0, triangles_ = 0;
  UploadStats stats_;
  void create();
  void upload_vertices(const SculptMesh& mesh, int begin, int end);
  void upload_triangles(const SculptMesh& mesh, int begin, int end);
};

}  // namespace autosculpt::viewer
