#pragma once
// Keyframe: a timeline position, the shape it started from, the operations
// performed in it, and its current shape.
#include "autosculpt/config.h"
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "autosculpt/core/manipulation.h"
#include "autosculpt/core/stroke.h"
#include "autosculpt/mesh/triangle_mesh.h"

namespace autosculpt {

/// A stroke or a manipulation, in the order it was performed.
using Operation = std::variant<Stroke, Manipulation>;

/// How a mesh was given in a session file; kept so that saving writes it back
/// the same way. `mesh` holds the resolved geometry (shared, immutable).
struct MeshRef {
  enum class Kind { None, Uri, Inline, Named };
  Kind kind = Kind::None;
  std::string text;  ///< the uri (Uri) or the entry name (Named)
  std::shared_ptr<const TriangleMesh> mesh;

  bool present() const { return kind != Kind::None; }
};

struct StartShape {
  enum class Kind { Base, Copy, Mesh };
  Kind kind = Kind::Base;
  int copy_of = -1;   ///< Copy: the timeline index of an earlier frame
  MeshRef mesh;       ///< Mesh: the explicit mesh
  bool given = true;  ///< the file had a `start` field (false: defaulted to base)
};

struct Keyframe {
  int index = 0;  ///< timeline position; strictly increasing along Session::frames
  StartShape start;
  MeshRef mesh;   ///< the frame's shape after its operations, if the file gave one
  std::vector<Operation> operations;

  /// Resolved shapes (filled by Session::resolve_meshes()): the start shape, and
  /// the current shape (`mesh` if given, otherwise the start shape with the
  /// frame's manipulations applied).
  std::shared_ptr<const TriangleMesh> start_mesh;
  std::shared_ptr<const TriangleMesh> current_mesh;

  /// Pointers to the frame's strokes in operation order (skips manipulations).
  std::vector<const Stroke*> strokes() const;
  std::vector<Stroke*> strokes();
  /// Pointers to the frame's manipulations in operation order.
  std::vector<const Manipulation*> manipulations() const;
};

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/core/keyframe.cpp"
#endif
