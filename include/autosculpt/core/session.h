#pragma once
// Session: the base shape and the keyframes in timeline order: the document a
// user sculpts, and what session files (autosculpt/session-format.md, installed beside these headers; docs/ in the source tree) hold.
#include "autosculpt/config.h"
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "autosculpt/core/frame_index.h"
#include "autosculpt/core/keyframe.h"

namespace autosculpt {

class Session {
public:
  /// Named meshes (the file's top-level `meshes`), sorted by name.
  std::map<std::string, MeshRef> meshes;
  /// The base shape; kind None means the library's default base shape.
  MeshRef base;
  /// Keyframes in timeline order (strictly increasing Keyframe::index).
  std::vector<Keyframe> frames;

  /// The base mesh: `base` resolved, or the default icosphere.
  std::shared_ptr<const TriangleMesh> base_mesh() const;

  /// Position in `frames` of the frame with timeline index `index`, or -1.
  int find_frame(int index) const;

  /// Sets every sample's t(s) (frame, stroke, index) and brush from its place
  /// in the session. Call after building or editing frames in code.
  void reindex();

  /// Fills Keyframe::start_mesh and current_mesh for every frame, in timeline
  /// order (a `copy` start takes the earlier frame's current mesh).
  /// Throws Error if a copy refers to a frame that is not earlier.
  void resolve_meshes();

  /// Query structures for frames[pos]: built on first use and cached until
  /// invalidate(pos) (or invalidate_all()) is called after an edit.
  const FrameIndex& frame_index(int pos) const;
  void invalidate(int pos) const;
  void invalidate_all() const;

  /// All stroke ids and manipulation ids in the session.
  std::vector<StrokeId> operation_ids() const;
  /// An id not used yet (max + 1).
  StrokeId next_id() const;

private:
  // Cached FrameIndex objects point into `frames`: a copied or moved session
  // starts with an empty cache so it never sees another session's strokes.
  struct IndexCache {
    std::vector<std::shared_ptr<FrameIndex>> v;
    IndexCache() = default;
    IndexCache(const IndexCache&) {}
    IndexCache(IndexCache&&) noexcept {}
    IndexCache& operator=(const IndexCache&) { v.clear(); return *this; }
    IndexCache& operator=(IndexCache&&) noexcept { v.clear(); return *this; }
  };
  mutable IndexCache index_cache_;
};

/// The default base shape: a unit-radius icosphere centred at the origin,
/// 5 subdivisions (20,480 triangles), normals computed.
std::shared_ptr<const TriangleMesh> default_base_mesh();

/// The identifier of an operation, whichever alternative it holds.
StrokeId operation_id(const Operation& op);

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/core/session.cpp"
#endif
