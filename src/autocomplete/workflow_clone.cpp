#include "autosculpt/autocomplete/workflow_clone.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "autocomplete/polyline_frame.h"
#include "autocomplete/surface_placement.h"
#include "autocomplete/surface_cache.h"
#include "autosculpt/core/error.h"

namespace autosculpt {

namespace {

// The sample's place relative to the source gesture.
struct SampleParam {
  double t = 0;                    // normalised arc length u / L_s
  Vec3 local = Vec3::Zero();       // F_s^T (p - c_s)
  Vec3 world = Vec3::Zero();       // p - c_s
  Vec3 local_n = Vec3::UnitZ();    // F_s^T n
};

struct Marked {
  Stroke stroke;
  std::vector<SampleParam> params;
};

double median_radius(const Keyframe& f) {
  std::vector<double> r;
  for (const Stroke* s : f.strokes())
    if (std::isfinite(s->radius) && s->radius > 0) r.push_back(s->radius);
  if (r.empty()) return 0.0;
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
  return r[r.size() / 2];
}

void check_gesture(const Session& session, const CloneGesture& g, const std::string& what) {
  if (g.frame < 0 || g.frame >= static_cast<int>(session.frames.size()))
    throw Error(what + ": frame position " + std::to_string(g.frame) + " is not in the session (it has " +
                std::to_string(session.frames.size()) + " frames)");
  for (std::size_t i = 0; i < g.points.size(); ++i)
    if (!g.points[i].allFinite()) throw Error(what + ": point " + std::to_string(i) + " is not finite");
  if (!g.normals.empty() && g.normals.size() != g.points.size())
    throw Error(what + ": " + std::to_string(g.normals.size()) + " normals for " + std::to_string(g.points.size()) +
                " points");
  for (std::size_t i = 0; i < g.normals.size(); ++i)
    if (!g.normals[i].allFinite() || !(g.normals[i].norm() > 0))
      throw Error(what + ": normal " + std::to_string(i) + " is not a finite non-zero vector");
  if (!std::isfinite(g.radius)) throw Error(what + ": the radius is not finite");
  if (g.points.size() < 2) throw Error(what + ": needs at least two points, got " + std::to_string(g.points.size()));
  Box3 box;
  for (const Vec3& p : g.points) box.extend(p);
  if (!std::isfinite(box.diagonal().squaredNorm()))
    throw Error(what + ": its points are too far apart to measure (squared distances overflow)");
}

detail::PolylineFrame gesture_frame(const CloneGesture& g, const SurfaceQuery* surface, bool project, const std::string& what) {
  std::vector<Vec3> pts = g.points, nrm = g.normals;
  const bool given_normals = !nrm.empty();
  if (!given_normals) nrm.assign(pts.size(), Vec3::Zero());
  if (surface && !surface->empty()) {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const SurfacePoint sp = surface->closest(pts[i]);
      if (sp.triangle < 0) continue;
      if (project) pts[i] = sp.point;
      if (!given_normals) nrm[i] = sp.normal;
    }
  }
  detail::PolylineFrame f(pts, nrm);
  if (!f.valid()) throw Error(what + ": needs at least two distinct points");
  return f;
}

}  // namespace

struct CloneTool::Impl {
  CloneOptions opt;
  detail::SurfaceCache surfaces;

  bool has_source = false;
  CloneGesture source_gesture;
  bool explicit_strokes = false;
  std::vector<StrokeId> explicit_ids;
  int source_pos = -1, source_index = -1;
  detail::PolylineFrame source;
  std::vector<Marked> marked;
  std::vector<StrokeId> marked_ids;

  bool has_target = false;
  CloneGesture target;
  Suggestion preview;

  void compute(const Session& session);
};

CloneTool::CloneTool(const CloneOptions& options) : impl_(std::make_unique<Impl>()) { impl_->opt = options; }
CloneTool::~CloneTool() = default;
CloneTool::CloneTool(CloneTool&&) noexcept = default;
CloneTool& CloneTool::operator=(CloneTool&&) noexcept = default;

const CloneOptions& CloneTool::options() const { return impl_->opt; }
const std::vector<StrokeId>& CloneTool::marked() const { return impl_->marked_ids; }
const Suggestion& CloneTool::preview() const { return impl_->preview; }

void CloneTool::clear_target() {
  impl_->has_target = false;
  impl_->preview = Suggestion{};
  impl_->preview.tool = SuggestionTool::Clone;
}

void CloneTool::set_source(const Session& session, const CloneGesture& gesture) { set_source(session, gesture, {}, false); }

void CloneTool::set_source(const Session& session, const CloneGesture& gesture, const std::vector<StrokeId>& strokes) {
  set_source(session, gesture, strokes, true);
}

void CloneTool::set_source(const Session& session, const CloneGesture& gesture, const std::vector<StrokeId>& strokes,
                           bool explicit_strokes) {
  Impl& s = *impl_;
  check_gesture(session, gesture, "source gesture");
  const Keyframe& f = session.frames[static_cast<std::size_t>(gesture.frame)];
  const SurfaceQuery* surface = s.surfaces.get(f.current_mesh);
  detail::PolylineFrame g = gesture_frame(gesture, surface, s.opt.project_gestures, "source gesture");

  double radius = gesture.radius;
  if (!(radius > 0)) radius = s.opt.region_radius_factor * median_radius(f);

  std::vector<Marked> marked;
  std::vector<StrokeId> ids;
  for (const Stroke* st : f.strokes()) {
    if (st->samples.empty() || !std::all_of(st->samples.begin(), st->samples.end(),
                                            [](const Sample& x) { return x.p.allFinite() && x.n.allFinite(); }))
      continue;  // nothing sensible to clone
    if (explicit_strokes) {
      if (std::find(strokes.begin(), strokes.end(), st->id) == strokes.end()) continue;
    } else {
      int inside = 0;
      for (const Sample& smp : st->samples) {
        const double r = st->sample_radius(smp);
        if (g.distance(smp.p) <= radius + r) ++inside;
      }
      if (inside == 0 || inside < s.opt.min_inside_fraction * static_cast<double>(st->samples.size())) continue;
    }
    Marked m;
    m.stroke = *st;
    for (const Sample& smp : st->samples) {
      SampleParam prm;
      Vec3 c;
      const double u = g.closest(smp.p, &c);
      const Mat3 F = g.frame_at(u, nullptr);
      prm.t = u / g.length();
      prm.world = smp.p - c;
      prm.local = F.transpose() * prm.world;
      prm.local_n = F.transpose() * smp.n;
      m.params.push_back(prm);
    }
    ids.push_back(st->id);
    marked.push_back(std::move(m));
  }
  s.has_source = true;
  s.explicit_strokes = explicit_strokes;
  s.explicit_ids = strokes;
  s.source_gesture = gesture;
  s.source_pos = gesture.frame;
  s.source_index = f.index;
  s.source = std::move(g);
  s.marked = std::move(marked);
  s.marked_ids = std::move(ids);
  clear_target();
}

void CloneTool::Impl::compute(const Session& session) {
  check_gesture(session, target, "target gesture");
  const Keyframe& f = session.frames[static_cast<std::size_t>(target.frame)];
  const SurfaceQuery* surface = surfaces.get(f.current_mesh);
  const detail::PolylineFrame g = gesture_frame(target, surface, opt.project_gestures, "target gesture");
  const double k = opt.size == CloneSize::ScaleWithLength ? g.length() / source.length() : 1.0;
  const bool follow = opt.orientation == CloneOrientation::FollowGesture;

  Suggestion out;
  out.tool = SuggestionTool::Clone;
  out.frame = target.frame;
  for (const Marked& m : marked) {
    SuggestedStroke ss;
    ss.stroke = m.stroke;
    ss.stroke.id = 0;
    ss.stroke.origin = StrokeOrigin::Clone;
    ss.stroke.has_origin = true;
    ss.stroke.radius = m.stroke.radius * k;
    for (std::size_t i = 0; i < ss.stroke.samples.size(); ++i) {
      Sample& smp = ss.stroke.samples[i];
      const SampleParam& prm = m.params[i];
      Vec3 c;
      const Mat3 F = g.frame_at(prm.t * g.length(), &c);
      smp.p = follow ? Vec3(c + k * (F * prm.local)) : Vec3(c + k * prm.world);
      if (follow) {
        const Vec3 n = F * prm.local_n;
        if (n.norm() > 0) smp.n = n.normalized();
      }
      smp.radius *= k;
      smp.frame = f.index;
      smp.has_normal = smp.has_pressure = smp.has_radius = true;
    }
    const double moved = opt.place_on_surface ? detail::place_on_surface(ss.stroke, surface) : 0.0;
    for (const Sample& smp : ss.stroke.samples)
      if (!smp.p.allFinite() || !smp.n.allFinite() || !std::isfinite(smp.radius))
        throw Error("target gesture: the cloned strokes are not finite (a gesture too far out or too long)");
    ss.confidence = detail::placement_confidence(moved);
    ss.provenance.tool = SuggestionTool::Clone;
    ss.provenance.source_frame = source_index;
    ss.provenance.source_strokes = {m.stroke.id};
    out.strokes.push_back(std::move(ss));
  }
  double sum = 0;
  for (const SuggestedStroke& ss : out.strokes) sum += ss.confidence;
  out.score = out.strokes.empty() ? 0.0 : sum / static_cast<double>(out.strokes.size());
  preview = std::move(out);
}

const Suggestion& CloneTool::set_target(const Session& session, const CloneGesture& gesture) {
  Impl& s = *impl_;
  if (!s.has_source) throw Error("clone: set a source gesture before a target gesture");
  if (s.source_pos >= static_cast<int>(session.frames.size()))
    throw Error("clone: the source frame is no longer in the session");
  const CloneGesture previous = s.target;
  const bool had = s.has_target;
  s.target = gesture;
  try {
    s.compute(session);
  } catch (...) {
    s.target = previous;  // a rejected gesture keeps the previous preview
    s.has_target = had;
    throw;
  }
  s.has_target = true;
  return s.preview;
}

void CloneTool::set_options(const Session& session, const CloneOptions& options) {
  Impl& s = *impl_;
  s.opt = options;
  if (!s.has_source) return;
  const bool had_target = s.has_target;
  const CloneGesture target = s.target;
  set_source(session, CloneGesture(s.source_gesture), std::vector<StrokeId>(s.explicit_ids), s.explicit_strokes);  // the marked set depends on the options too
  if (had_target) set_target(session, target);
}

Suggestion clone_workflow(const Session& session, const CloneGesture& source, const CloneGesture& target,
                          const CloneOptions& options) {
  CloneTool tool(options);
  tool.set_source(session, source);
  return tool.set_target(session, target);
}

}  // namespace autosculpt
