#include "autosculpt/autocomplete/interpolation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <Eigen/Geometry>
#include <unsupported/Eigen/MatrixFunctions>
#include <string>

#include "autosculpt/core/error.h"
#include "autosculpt/predict/predictor.h"
#include "autosculpt/sculpt/replay.h"

namespace autosculpt {

std::string_view to_string(InterpolationMethod m) {
  switch (m) {
    case InterpolationMethod::Auto: return "auto";
    case InterpolationMethod::Workflow: return "workflow";
    case InterpolationMethod::Deformation: return "deformation";
  }
  return "auto";
}

namespace {



bool same_start(const Keyframe& a, const Keyframe& b) {
  if (a.start.kind != b.start.kind) return false;
  switch (a.start.kind) {
    case StartShape::Kind::Base: return true;
    case StartShape::Kind::Copy: return a.start.copy_of == b.start.copy_of;
    case StartShape::Kind::Mesh:
      return a.start_mesh && b.start_mesh &&
             (a.start_mesh == b.start_mesh ||
              (a.start_mesh->positions == b.start_mesh->positions &&
               a.start_mesh->triangles == b.start_mesh->triangles));
  }
  return false;
}

Vec3 nearest_on_strokes(const Vec3& p, const std::vector<const Stroke*>& strokes) {
  Vec3 best = p;
  double best_d = std::numeric_limits<double>::infinity();
  for (const Stroke* s : strokes) {
    const auto& v = s->samples;
    for (std::size_t i = 0; i < v.size(); ++i) {
      Vec3 c = v[i].p;
      if (i + 1 < v.size()) {
        const Vec3 ab = v[i + 1].p - v[i].p;
        const double len2 = ab.squaredNorm();
        const double u = len2 > 0 ? std::clamp((p - v[i].p).dot(ab) / len2, 0.0, 1.0) : 0.0;
        c = v[i].p + u * ab;
      }
      const double d = (c - p).norm();
      if (d < best_d) {
        best_d = d;
        best = c;
      }
    }
  }
  return best;
}

// The point at fraction u in [0, 1] of a stroke's arc length.
Vec3 point_at_fraction(const Stroke& s, double u) {
  const auto& v = s.samples;
  const double target = std::clamp(u, 0.0, 1.0) * s.arc_length();
  double acc = 0;
  for (std::size_t i = 1; i < v.size(); ++i) {
    const double seg = (v[i].p - v[i - 1].p).norm();
    if (acc + seg >= target && seg > 0) return v[i - 1].p + ((target - acc) / seg) * (v[i].p - v[i - 1].p);
    acc += seg;
  }
  return v.back().p;
}

void require_t(double t) {
  if (!std::isfinite(t) || t < 0) throw Error("interpolation: t must be finite and >= 0 (got " + std::to_string(t) + ")");
}

}  // namespace

std::optional<Stroke> stroke_prefix(const Stroke& stroke, double t) {
  if (!(t > 0) || stroke.samples.empty()) return std::nullopt;
  if (t >= 1.0) return stroke;
  const auto& v = stroke.samples;
  std::vector<double> acc(v.size(), 0.0);
  for (std::size_t i = 1; i < v.size(); ++i) acc[i] = acc[i - 1] + (v[i].p - v[i - 1].p).norm();
  const double total = acc.back();
  Stroke out = stroke;
  // A dab (or a path of zero length) has no length to cut: its strength fades in.
  if (!(total > 0)) {
    out.strength = stroke.strength * t;
    return out;
  }
  const double target = t * total;
  out.samples.clear();
  out.samples.push_back(v[0]);
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (acc[i] < target) {
      out.samples.push_back(v[i]);
      continue;
    }
    const double seg = acc[i] - acc[i - 1];
    const double u = seg > 0 ? (target - acc[i - 1]) / seg : 1.0;
    if (u > 0) out.samples.push_back(lerp_sample(v[i - 1], v[i], u));
    break;
  }
  // A cut that keeps only the first sample would change nothing.
  if (out.samples.size() < 2) return std::nullopt;
  return out;
}

std::optional<Operation> partial_operation(const Operation& op, double t) {
  if (!(t > 0)) return std::nullopt;
  if (const Stroke* s = std::get_if<Stroke>(&op)) {
    std::optional<Stroke> p = stroke_prefix(*s, std::min(t, 1.0));
    if (!p) return std::nullopt;
    return Operation(std::move(*p));
  }
  Manipulation m = std::get<Manipulation>(op);
  if (t == 1.0) return Operation(m);
  switch (m.op) {
    case ManipulationOp::Translate: m.translation *= t; break;
    case ManipulationOp::Rotate: m.angle *= t; break;
    case ManipulationOp::Scale:
      for (int k = 0; k < 3; ++k) m.factor[k] = std::pow(m.factor[k], t);
      break;
  }
  return Operation(m);
}

bool same_topology(const TriangleMesh& a, const TriangleMesh& b) {
  return a.positions.size() == b.positions.size() && a.triangles == b.triangles;
}

TriangleMesh blend_vertices(const TriangleMesh& a, const TriangleMesh& b, double t) {
  if (!same_topology(a, b))
    throw Error("vertex blending needs the same topology (" + std::to_string(a.vertex_count()) + " vs " +
                std::to_string(b.vertex_count()) + " vertices, " + std::to_string(a.triangle_count()) + " vs " +
                std::to_string(b.triangle_count()) + " triangles)");
  TriangleMesh m = a;
  for (std::size_t i = 0; i < m.positions.size(); ++i) m.positions[i] = (1.0 - t) * a.positions[i] + t * b.positions[i];
  m.compute_vertex_normals();
  return m;
}

// ------------------------------------------------------------------ interpolator
struct WorkflowInterpolator::Impl {
  InterpolationOptions options;
  InterpolationMethod method = InterpolationMethod::Workflow;
  Keyframe a, b;
  std::shared_ptr<const TriangleMesh> a_start, a_shape, b_shape;

  // Workflow: the motion increment between A and B, about B's centroid.
  Eigen::Affine3d increment = Eigen::Affine3d::Identity();
  double length_scale = 1.0;

  // Deformation: the predictor, what it matched, and its transformation of
  // A's samples split into a global similarity and a local remainder.
  std::unique_ptr<BrushPredictor> predictor;
  std::set<StrokeId> a_matched, b_matched;
  SimilarityMotion global;               // fitted to the deformed samples, about their centroid
  std::map<StrokeId, std::vector<Vec3>> local_target;  // q_1 of each sample of each A stroke

  Eigen::Matrix4d global_log = Eigen::Matrix4d::Zero();  // log of G's 4x4 matrix

  // G(t) = exp(t log G): the screw motion (with scale), so points travel on
  // arcs about G's own axis instead of cutting chords.
  Eigen::Affine3d rigid(double t) const {
    Eigen::Affine3d m = Eigen::Affine3d::Identity();
    m.matrix() = (t * global_log).exp();
    m.matrix().row(3) << 0, 0, 0, 1;
    return m;
  }

  // q_t of the header applied to a stroke of A.
  Stroke local_deformed(const Stroke& s, double t) const {
    Stroke out = s;
    const auto it = local_target.find(s.id);
    if (it == local_target.end()) return out;
    for (std::size_t i = 0; i < out.samples.size() && i < it->second.size(); ++i)
      out.samples[i].p = s.samples[i].p + t * (it->second[i] - s.samples[i].p);
    return out;
  }

  std::vector<Operation> workflow_ops(double t) const {
    std::vector<Operation> ops;
    auto push = [&](const Operation& op, double f) {
      std::optional<Operation> p = partial_operation(op, f);
      if (!p) return;
      std::visit([](auto& x) { x.origin = StrokeOrigin::Interpolation; x.id = 0; }, *p);
      ops.push_back(std::move(*p));
    };
    if (t <= 1.0) {
      for (const Operation& op : b.operations) push(op, t);
      return ops;
    }
    // Extrapolation: repetitions of B's workflow. Each starts with the motion
    // increment (explicit pivots, so it is exactly `increment`), then B's
    // strokes carried by the motion so far; the last repetition is performed
    // up to the fractional part of t - 1.
    const double extra = t - 1.0;
    const int full = static_cast<int>(std::floor(extra));
    const double frac = extra - full;
    Vec3 pivot = Vec3::Zero();
    for (const Vec3& p : b_shape->positions) pivot += p;
    pivot /= static_cast<double>(std::max<std::size_t>(1, b_shape->positions.size()));
    Eigen::Affine3d carry = Eigen::Affine3d::Identity();
    for (int j = 1; j <= full + 1; ++j) {
      const double f = j <= full ? 1.0 : frac;
      if (f <= 0) break;
      Eigen::Affine3d step = Eigen::Affine3d::Identity();
      for (const Manipulation& m : manipulations_for(increment, carry * pivot, length_scale)) {
        std::optional<Operation> pm = partial_operation(m, f);
        if (!pm) continue;
        step = std::get<Manipulation>(*pm).transform(carry * pivot) * step;
        push(m, f);
      }
      carry = step * carry;
      for (const Operation& op : b.operations) {
        const Stroke* s = std::get_if<Stroke>(&op);
        if (!s) continue;
        Stroke x = transformed_stroke(*s, carry);
        // A freeform stroke carried geometry from its first sample to its
        // last: repeated, it starts where the geometry went (a limb grows on,
        // a grabbed tip keeps moving).
        if (s->mode == StrokeMode::Freeform && s->samples.size() >= 2) {
          const Vec3 moved = carry.linear() * (static_cast<double>(j) * (s->samples.back().p - s->samples.front().p));
          for (Sample& y : x.samples) y.p += moved;
        }
        push(Operation(std::move(x)), f);
      }
    }
    return ops;
  }

  std::vector<Operation> deformation_ops(double t) const {
    std::vector<Operation> ops;
    auto push = [&](Operation op, double f) {
      std::optional<Operation> p = partial_operation(op, f);
      if (!p) return;
      std::visit([](auto& x) { x.origin = StrokeOrigin::Interpolation; x.id = 0; }, *p);
      ops.push_back(std::move(*p));
    };
    for (const Operation& op : a.operations) {
      if (const Stroke* s = std::get_if<Stroke>(&op)) {
        const double f = a_matched.count(s->id) ? 1.0 : 1.0 - t;
        push(Operation(local_deformed(*s, t)), f);
      } else {
        push(op, 1.0);
      }
    }
    // B's own new strokes, brought back to A's frame by the rigid part.
    const Eigen::Affine3d back = rigid(1.0).inverse();
    for (const Operation& op : b.operations)
      if (const Stroke* s = std::get_if<Stroke>(&op))
        if (!b_matched.count(s->id)) push(Operation(transformed_stroke(*s, back)), std::min(t, 1.0));
    for (const Manipulation& x : manipulations_for(rigid(t), global.pivot, length_scale)) push(x, 1.0);
    return ops;
  }
};

WorkflowInterpolator::WorkflowInterpolator(const Session& session, int pos_a, int pos_b,
                                           const InterpolationOptions& options)
    : impl_(std::make_unique<Impl>()) {
  const int n = static_cast<int>(session.frames.size());
  if (pos_a < 0 || pos_a >= n || pos_b < 0 || pos_b >= n)
    throw Error("interpolation: frame positions " + std::to_string(pos_a) + ", " + std::to_string(pos_b) +
                " are not both in the session (" + std::to_string(n) + " frames)");
  if (pos_a >= pos_b) throw Error("interpolation: frame A must come before frame B on the timeline");
  Impl& m = *impl_;
  m.options = options;
  m.a = session.frames[static_cast<std::size_t>(pos_a)];
  m.b = session.frames[static_cast<std::size_t>(pos_b)];
  if (!m.a.current_mesh || !m.b.current_mesh || !m.a.start_mesh || !m.b.start_mesh)
    throw Error("interpolation: the frames' shapes are not resolved (replay the session first)");
  m.a_start = m.a.start_mesh;
  m.a_shape = m.a.current_mesh;
  m.b_shape = m.b.current_mesh;
  {
    const Box3 box = m.b_shape->bounding_box();
    m.length_scale = box.isEmpty() ? 1.0 : box.diagonal().norm();
  }
  const bool b_copies_a = m.b.start.kind == StartShape::Kind::Copy && m.b.start.copy_of == m.a.index;
  const bool shared_start = same_start(m.a, m.b);
  InterpolationMethod method = options.method;
  if (method == InterpolationMethod::Auto) {
    if (b_copies_a) method = InterpolationMethod::Workflow;
    else if (shared_start) method = InterpolationMethod::Deformation;
    else
      throw Error("interpolation: frame " + std::to_string(m.b.index) + " neither starts as a copy of frame " +
                  std::to_string(m.a.index) + " nor shares its start shape, so no workflow leads from one to the other");
  }
  if (method == InterpolationMethod::Workflow && !b_copies_a)
    throw Error("interpolation: the workflow method needs frame " + std::to_string(m.b.index) +
                " to start as a copy of frame " + std::to_string(m.a.index));
  if (method == InterpolationMethod::Deformation && !shared_start)
    throw Error("interpolation: the deformation method needs frames " + std::to_string(m.a.index) + " and " +
                std::to_string(m.b.index) + " to start from the same shape");
  m.method = method;

  if (method == InterpolationMethod::Workflow) {
    // P_B P_A^-1 for a copy is B's own manipulations.
    m.increment = frame_manipulation_transform(m.b);
    return;
  }
  if (m.a.strokes().empty() || m.b.strokes().empty())
    throw Error("interpolation: the deformation method needs strokes in both frames " + std::to_string(m.a.index) +
                " and " + std::to_string(m.b.index));
  m.predictor = std::make_unique<BrushPredictor>(options.predictor);
  m.predictor->set_source(m.a);
  const Hints h = m.predictor->predict(m.b);
  // Every pair counts as a stroke present in both frames (the second source
  // of a merged stroke, a stroke B re-brushed in part); the snapping below
  // uses the whole-stroke matches only.
  for (const StrokeMatch& x : m.predictor->stroke_pairs()) {
    m.b_matched.insert(x.stroke);
    m.a_matched.insert(x.source);
  }
  const DeformationSolver& d = m.predictor->forward_deformation();
  // The solver's source points are A's samples in stroke order (brush_predictor.cpp).
  std::vector<const Stroke*> a_strokes = static_cast<const Keyframe&>(m.a).strokes();
  std::size_t samples = 0;
  for (const Stroke* st : a_strokes) samples += st->samples.size();
  if (d.point_count() == 0 || d.point_count() != samples)
    throw Error("interpolation: the predictor found no deformation of frame " + std::to_string(m.a.index) +
                "'s strokes towards frame " + std::to_string(m.b.index));
  Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(samples)), dst(3, static_cast<Eigen::Index>(samples));
  {
    // A's strokes that B re-brushed land on B's strokes: each deformed sample
    // is snapped to the nearest point of the B strokes matched to its stroke
    // (the predictor's deformation only approximates them).
    std::map<StrokeId, std::vector<const Stroke*>> matched_to;
    for (const StrokeMatch& x : h.matches)
      for (const Stroke* st : static_cast<const Keyframe&>(m.b).strokes())
        if (st->id == x.stroke) matched_to[x.source].push_back(st);
    // A stroke re-brushed as one stroke, in the same direction and about as
    // long, corresponds by arc length (snapping alone would keep an error along
    // the stroke).
    Eigen::Index k = 0;
    for (const Stroke* st : a_strokes) {
      const auto it = matched_to.find(st->id);
      const Eigen::Index first = k;
      for (const Sample& x : st->samples) {
        src.col(k) = x.p;
        Vec3 q = d.deformed_point(static_cast<int>(k));
        if (it != matched_to.end()) q = nearest_on_strokes(q, it->second);
        dst.col(k) = q;
        ++k;
      }
      if (it == matched_to.end() || it->second.size() != 1 || st->samples.size() < 2) continue;
      const Stroke& bs = *it->second.front();
      if (bs.samples.size() < 2) continue;
      const Vec3 da = d.deformed_point(static_cast<int>(k - 1)) - d.deformed_point(static_cast<int>(first));
      const Vec3 db = bs.samples.back().p - bs.samples.front().p;
      const double la = st->arc_length(), lb = bs.arc_length();
      if (!(da.dot(db) > 0) || !(la > 0) || lb < 0.75 * la || lb > la / 0.75) continue;
      double acc = 0;
      for (std::size_t i = 0; i < st->samples.size(); ++i) {
        if (i > 0) acc += (st->samples[i].p - st->samples[i - 1].p).norm();
        dst.col(first + static_cast<Eigen::Index>(i)) = point_at_fraction(bs, acc / la);
      }
    }
  }
  Eigen::Affine3d fit = Eigen::Affine3d::Identity();
  if (samples >= 3) fit.matrix() = Eigen::umeyama(src, dst, /*with_scaling=*/true);
  else fit.translation() = dst.rowwise().mean() - src.rowwise().mean();
  const Vec3 chi = src.rowwise().mean();
  m.global = SimilarityMotion::from_transform(fit, chi);
  const Eigen::Affine3d g = m.global.transform();
  m.global_log = g.matrix().log();
  if (!m.global_log.allFinite())
    throw Error("interpolation: the motion from frame " + std::to_string(m.a.index) + " to frame " +
                std::to_string(m.b.index) + " has no principal logarithm (a half turn?)");
  const Eigen::Affine3d inv = g.inverse();
  {
    Eigen::Index k = 0;
    for (const Stroke* st : a_strokes) {
      std::vector<Vec3>& q = m.local_target[st->id];
      for (std::size_t i = 0; i < st->samples.size(); ++i, ++k) q.push_back(inv * Vec3(dst.col(k)));
    }
  }
}

WorkflowInterpolator::~WorkflowInterpolator() = default;
WorkflowInterpolator::WorkflowInterpolator(WorkflowInterpolator&&) noexcept = default;
WorkflowInterpolator& WorkflowInterpolator::operator=(WorkflowInterpolator&&) noexcept = default;

InterpolationMethod WorkflowInterpolator::method() const { return impl_->method; }

std::vector<Operation> WorkflowInterpolator::operations(double t) const {
  require_t(t);
  return impl_->method == InterpolationMethod::Workflow ? impl_->workflow_ops(t) : impl_->deformation_ops(t);
}

const TriangleMesh& WorkflowInterpolator::start_shape(double t) const {
  require_t(t);
  if (impl_->method == InterpolationMethod::Workflow) return t <= 1.0 ? *impl_->a_shape : *impl_->b_shape;
  return *impl_->a_start;
}

InBetween WorkflowInterpolator::at(double t) const {
  InBetween r;
  r.t = t;
  r.operations = operations(t);
  r.mesh = replay_operations(start_shape(t), r.operations, impl_->options.sculpt);
  return r;
}

std::vector<InBetween> interpolate(const Session& session, int pos_a, int pos_b, int count,
                                   const InterpolationOptions& options) {
  if (count < 1) throw Error("interpolation: the in-between count must be >= 1 (got " + std::to_string(count) + ")");
  const WorkflowInterpolator w(session, pos_a, pos_b, options);
  std::vector<InBetween> out;
  for (int k = 1; k <= count; ++k) out.push_back(w.at(static_cast<double>(k) / (count + 1)));
  return out;
}

}  // namespace autosculpt
