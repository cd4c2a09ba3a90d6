#include "autosculpt/sculpt/frame_shape.h"

#include "autosculpt/core/error.h"
#include "autosculpt/sculpt/sculpt_mesh.h"

namespace autosculpt {

TriangleMesh FrameShape::materialise() const {
  if (blocks) return blocks->to_triangle_mesh();
  if (positions && corners) return SculptMesh::to_triangle_mesh(*positions, *corners);
  throw Error("frame shape: there is no shape to materialise");
}

int complete_frames(Session& s, const std::vector<FrameShape>& shapes) {
  int given = 0;
  for (std::size_t i = 0; i < s.frames.size() && i < shapes.size(); ++i) {
    Keyframe& f = s.frames[i];
    if (f.current_mesh || !shapes[i].present()) continue;
    f.current_mesh = std::make_shared<const TriangleMesh>(shapes[i].materialise());
    ++given;
  }
  // Starts after every current mesh is there (a copy's start is its source's shape).
  for (std::size_t i = 0; i < s.frames.size() && i < shapes.size(); ++i) {
    Keyframe& f = s.frames[i];
    if (f.start_mesh || !shapes[i].present()) continue;
    switch (f.start.kind) {
      case StartShape::Kind::Base: f.start_mesh = s.base_mesh(); break;
      case StartShape::Kind::Mesh: f.start_mesh = f.start.mesh.mesh; break;
      case StartShape::Kind::Copy:
        for (std::size_t j = 0; j < i; ++j)
          if (s.frames[j].index == f.start.copy_of) f.start_mesh = s.frames[j].current_mesh;
        break;
    }
  }
  return given;
}

}  // namespace autosculpt
