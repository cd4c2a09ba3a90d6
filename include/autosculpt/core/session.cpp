#include "autosculpt/core/session.h"

#include <algorithm>

#include "autosculpt/core/error.h"
#include "autosculpt/mesh/icosphere.h"

namespace autosculpt {

AUTOSCULPT_INLINE std::shared_ptr<const TriangleMesh> default_base_mesh() {
  // Built once; immutable and shared by every session that has no base.
  static const std::shared_ptr<const TriangleMesh> mesh =
      std::make_shared<const TriangleMesh>(make_icosphere(5));
  return mesh;
}

AUTOSCULPT_INLINE StrokeId operation_id(const Operation& op) {
  return std::visit([](const auto& o) { return o.id; }, op);
}

AUTOSCULPT_INLINE std::shared_ptr<const TriangleMesh> Session::base_mesh() const {
  if (base.present() && base.mesh) return base.mesh;
  return default_base_mesh();
}

AUTOSCULPT_INLINE int Session::find_frame(int index) const {
  auto it = std::lower_bound(frames.begin(), frames.end(), index,
                             [](const Keyframe& f, int i) { return f.index < i; });
  if (it != frames.end() && it->index == index) return static_cast<int>(it - frames.begin());
  // Frames may not be sorted while a caller builds them: fall back to a scan.
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (frames[i].index == index) return static_cast<int>(i);
  return -1;
}

AUTOSCULPT_INLINE void Session::reindex() {
  for (Keyframe& f : frames) {
    int stroke_pos = 0;
    for (Operation& op : f.operations) {
      Stroke* s = std::get_if<Stroke>(&op);
      if (!s) continue;
      for (std::size_t i = 0; i < s->samples.size(); ++i) {
        Sample& smp = s->samples[i];
        smp.frame = f.index;
        smp.stroke = stroke_pos;
        smp.index = static_cast<int>(i);
        smp.brush = s->brush;
      }
      ++stroke_pos;
    }
  }
  invalidate_all();
}

namespace detail {
AUTOSCULPT_INLINE Vec3 centroid_of(const TriangleMesh& m) {
  Vec3 c = Vec3::Zero();
  if (m.positions.empty()) return c;
  for (const Vec3& p : m.positions) c += p;
  return c / static_cast<double>(m.positions.size());
}
}  // namespace

AUTOSCULPT_INLINE void Session::resolve_meshes() {
  const std::shared_ptr<const TriangleMesh> basem = base_mesh();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    Keyframe& f = frames[i];
    switch (f.start.kind) {
      case StartShape::Kind::Base: f.start_mesh = basem; break;
      case StartShape::Kind::Copy: {
        int pos = -1;
        for (std::size_t j = 0; j < i; ++j)
          if (frames[j].index == f.start.copy_of) pos = static_cast<int>(j);
        if (pos < 0)
          throw Error("", "frames[" + std::to_string(i) + "].start.copy",
                      "frame " + std::to_string(f.start.copy_of) + " is not an earlier frame");
        f.start_mesh = frames[static_cast<std::size_t>(pos)].current_mesh;
        break;
      }
      case StartShape::Kind::Mesh: f.start_mesh = f.start.mesh.mesh; break;
    }
    if (f.mesh.present() && f.mesh.mesh) {
      f.current_mesh = f.mesh.mesh;
      continue;
    }
    // No recorded final shape: apply the frame's manipulations to the start
    // shape. Strokes need the sculpting engine to replay and are not applied here.
    std::vector<const Manipulation*> manips = f.manipulations();
    if (manips.empty() || !f.start_mesh) {
      f.current_mesh = f.start_mesh;
      continue;
    }
    auto m = std::make_shared<TriangleMesh>(*f.start_mesh);
    for (const Manipulation* op : manips) {
      const Eigen::Affine3d t = op->transform(detail::centroid_of(*m));
      for (Vec3& p : m->positions) p = t * p;
    }
    m->compute_vertex_normals();
    f.current_mesh = std::move(m);
  }
}

AUTOSCULPT_INLINE const FrameIndex& Session::frame_index(int pos) const {
  if (pos < 0 || pos >= static_cast<int>(frames.size()))
    throw Error("frame position " + std::to_string(pos) + " is not in the session");
  if (index_cache_.v.size() != frames.size()) index_cache_.v.assign(frames.size(), nullptr);
  auto& slot = index_cache_.v[static_cast<std::size_t>(pos)];
  if (!slot) slot = std::make_shared<FrameIndex>(frames[static_cast<std::size_t>(pos)]);
  return *slot;
}

AUTOSCULPT_INLINE void Session::invalidate(int pos) const {
  if (pos >= 0 && pos < static_cast<int>(index_cache_.v.size()))
    index_cache_.v[static_cast<std::size_t>(pos)].reset();
}

AUTOSCULPT_INLINE void Session::invalidate_all() const { index_cache_.v.clear(); }

AUTOSCULPT_INLINE std::vector<StrokeId> Session::operation_ids() const {
  std::vector<StrokeId> ids;
  for (const Keyframe& f : frames)
    for (const Operation& op : f.operations) ids.push_back(operation_id(op));
  return ids;
}

AUTOSCULPT_INLINE StrokeId Session::next_id() const {
  StrokeId m = 0;
  for (StrokeId id : operation_ids()) m = std::max(m, id);
  return m + 1;
}

}  // namespace autosculpt
