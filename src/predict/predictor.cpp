#include "autosculpt/predict/predictor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "autosculpt/core/error.h"
#include "autosculpt/predict/brush_predictor.h"

namespace autosculpt {

std::string_view to_string(PredictMethod m) {
  switch (m) {
    case PredictMethod::SemiCausal: return "semi-causal";
    case PredictMethod::Causal: return "causal";
    case PredictMethod::Identity: return "identity";
  }
  return "unknown";
}

std::optional<PredictMethod> parse_prediction_method(std::string_view s) {
  for (PredictMethod m : {PredictMethod::SemiCausal, PredictMethod::Causal, PredictMethod::Identity})
    if (s == to_string(m)) return m;
  return std::nullopt;
}

std::vector<std::string> prediction_methods() {
  std::vector<std::string> out;
  for (PredictMethod m : {PredictMethod::SemiCausal, PredictMethod::Causal, PredictMethod::Identity})
    out.emplace_back(to_string(m));
  return out;
}

Keyframe source_as_seen_by(const Keyframe& source, const Keyframe& target) {
  const bool copies = target.start.kind == StartShape::Kind::Copy && target.start.copy_of == source.index;
  if (copies || source.manipulations().empty()) return source;
  const Eigen::Affine3d back = frame_manipulation_transform(source).inverse();
  if (!back.matrix().allFinite()) return source;
  Keyframe out = source;
  for (Stroke* st : out.strokes()) transform_stroke(*st, back);
  if (source.current_mesh) {
    auto m = std::make_shared<TriangleMesh>(*source.current_mesh);
    for (Vec3& p : m->positions) p = back * p;
    m->compute_vertex_normals();
    out.current_mesh = m;
  }
  return out;
}

Eigen::Affine3d frame_manipulation_transform(const Keyframe& frame) {
  Eigen::Affine3d total = Eigen::Affine3d::Identity();
  Vec3 c = Vec3::Zero();
  if (frame.start_mesh && !frame.start_mesh->positions.empty()) {
    for (const Vec3& p : frame.start_mesh->positions) c += p;
    c /= static_cast<double>(frame.start_mesh->positions.size());
  }
  for (const Manipulation* m : frame.manipulations()) {
    const Eigen::Affine3d t = m->transform(c);
    total = t * total;
    c = t * c;  // the centroid of an affinely mapped shape is the mapped centroid
  }
  return total;
}

namespace {

double point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - p).norm();
}

double point_polyline_distance(const Vec3& p, const std::vector<Vec3>& line) {
  if (line.size() == 1) return (p - line[0]).norm();
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < line.size(); ++i) d = std::min(d, point_segment_distance(p, line[i - 1], line[i]));
  return d;
}

// Fraction of the points of `a` within `tol` of polyline `b`.
double covered_fraction(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double tol) {
  if (a.empty() || b.empty()) return 0.0;
  std::size_t n = 0;
  for (const Vec3& p : a)
    if (point_polyline_distance(p, b) <= tol) ++n;
  return static_cast<double>(n) / static_cast<double>(a.size());
}

std::vector<Vec3> positions_of(const Stroke& s, const Eigen::Affine3d& t) {
  std::vector<Vec3> out;
  out.reserve(s.samples.size());
  for (const Sample& smp : s.samples) out.push_back(t * smp.p);
  return out;
}

Hints predict_identity(const Keyframe& target, const Keyframe& source) {
  Hints h;
  const Eigen::Affine3d t = frame_manipulation_transform(target);
  const Mat3 normal_map = t.linear().inverse().transpose();
  const double radius_scale = std::cbrt(std::abs(t.linear().determinant()));

  const std::vector<const Stroke*> src = source.strokes();
  const std::vector<const Stroke*> cur = target.strokes();
  std::vector<std::vector<Vec3>> src_pts;
  std::vector<Eigen::AlignedBox3d> src_box;
  src_pts.reserve(src.size());
  for (const Stroke* s : src) {
    src_pts.push_back(positions_of(*s, t));
    src_box.emplace_back();
    for (const Vec3& p : src_pts.back())
      if (p.allFinite()) src_box.back().extend(p);  // a non-finite point is within tol of nothing
  }

  std::vector<char> matched(src.size(), 0);
  for (const Stroke* c : cur) {
    const std::vector<Vec3> cp = positions_of(*c, Eigen::Affine3d::Identity());
    Eigen::AlignedBox3d cbox;
    for (const Vec3& p : cp)
      if (p.allFinite()) cbox.extend(p);
    double best = 0.0;
    int best_i = -1;
    for (std::size_t i = 0; i < src.size(); ++i) {
      if (src[i]->brush != c->brush) continue;
      const double tol = std::max(c->radius, src[i]->radius * radius_scale);
      // Boxes farther apart than tol: no point of one is within tol of the
      // other (both fractions 0), so the pair is skipped without the
      // all-pairs distances (the same answer).
      Eigen::AlignedBox3d grown = src_box[i];
      grown.min().array() -= tol;
      grown.max().array() += tol;
      if (!grown.intersects(cbox)) continue;
      const double score = std::max(covered_fraction(cp, src_pts[i], tol),
                                    covered_fraction(src_pts[i], cp, tol));
      if (score >= 0.5 && score > best) {
        best = score;
        best_i = static_cast<int>(i);
      }
    }
    if (best_i >= 0) {
      matched[static_cast<std::size_t>(best_i)] = 1;
      h.matches.push_back({c->id, src[static_cast<std::size_t>(best_i)]->id, best});
    }
  }

  for (std::size_t i = 0; i < src.size(); ++i) {
    if (matched[i]) continue;
    const Stroke& s = *src[i];
    StrokeHint hint;
    hint.source = s.id;
    hint.brush = s.brush;
    hint.mode = s.mode;
    hint.radius = s.radius * radius_scale;
    hint.strength = s.strength;
    // A copy knows nothing about how the frame changed: say so.
    hint.confidence = 0.5;
    for (const Sample& smp : s.samples) {
      Sample o = smp;
      o.p = t * smp.p;
      Vec3 n = normal_map * smp.n;
      o.n = n.norm() > 0 ? Vec3(n.normalized()) : smp.n;
      o.radius = smp.radius * radius_scale;
      o.frame = target.index;
      o.has_normal = o.has_pressure = o.has_radius = true;
      hint.samples.push_back(o);
    }
    h.hints.push_back(std::move(hint));
  }
  return h;
}

}  // namespace

BrushPredictorOptions brush_predictor_options(const PredictOptions& options) {
  BrushPredictorOptions bo;
  bo.similarity.neighbourhood = options.method == PredictMethod::Causal ? Neighbourhood::Causal : Neighbourhood::SemiCausal;
  bo.refine = options.refine;
  bo.registration.analogous_change = options.analogous_change;
  bo.solve.dense_kernel = options.dense_kernel;
  return bo;
}

Hints predict(const Session& session, int frame, const PredictOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const int pos = session.find_frame(frame);
  if (pos < 0) throw Error("frame " + std::to_string(frame) + " is not in the session");
  // The frame before it on the timeline: the largest index below `frame`.
  int src_pos = -1;
  for (std::size_t i = 0; i < session.frames.size(); ++i) {
    const int idx = session.frames[i].index;
    if (idx < frame && (src_pos < 0 || idx > session.frames[static_cast<std::size_t>(src_pos)].index))
      src_pos = static_cast<int>(i);
  }
  if (src_pos < 0) throw Error("frame " + std::to_string(frame) + " has no earlier frame to predict from");

  const Keyframe& target = session.frames[static_cast<std::size_t>(pos)];
  const Keyframe source = source_as_seen_by(session.frames[static_cast<std::size_t>(src_pos)], target);
  Hints h;
  if (options.method == PredictMethod::Identity) {
    h = predict_identity(target, source);
  } else {
    BrushPredictor bp(brush_predictor_options(options));
    bp.set_source(source);
    h = bp.predict(target);
  }
  h.frame = target.index;
  h.source_frame = source.index;
  h.method = std::string(to_string(options.method));
  h.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return h;
}

}  // namespace autosculpt
