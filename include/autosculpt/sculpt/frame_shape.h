#pragma once
// FrameShape: a keyframe's shape as a snapshot hands it to another thread
// (the save worker, the suggestion worker) without making its TriangleMesh on
// the editor's thread: either the shared blocks the document keeps it in
// (mesh/block_mesh.h: a frame away from the shown one), or a copy of the live
// engine mesh's positions and corners (the frame being sculpted: copying them
// is a few memcpy, converting them, normals included, is the costly part).
// materialise() makes the TriangleMesh on the thread that needs it, bit for
// bit the one SculptDocument::session() gives for that frame.
#include <cstdint>
#include <memory>
#include <vector>

#include "autosculpt/core/session.h"
#include "autosculpt/mesh/block_mesh.h"

namespace autosculpt {

struct FrameShape {
  std::shared_ptr<const BlockMesh> blocks;
  /// SculptMesh::positions() and corner_vertices() as they were (both or neither).
  std::shared_ptr<const std::vector<Vec3>> positions;
  std::shared_ptr<const std::vector<int32_t>> corners;

  bool present() const { return blocks || (positions && corners); }
  /// The frame's TriangleMesh. Throws Error when there is no shape.
  TriangleMesh materialise() const;
};

/// Gives every frame of `session` (a SculptDocument::built_frames() copy)
/// that has no current_mesh but a shape in `shapes` (indexed like
/// session.frames) its current_mesh (materialised) and, when missing, its
/// start_mesh (the current mesh of the frame it copies, or the base or
/// explicit start). Any thread, on its own copy. Returns how many it gave.
int complete_frames(Session& session, const std::vector<FrameShape>& shapes);

}  // namespace autosculpt
