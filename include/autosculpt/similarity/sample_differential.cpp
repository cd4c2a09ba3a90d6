#include "autosculpt/similarity/sample_differential.h"

#include <cmath>

namespace autosculpt {

namespace detail {
AUTOSCULPT_INLINE bool finite_nonzero(const Vec3& v) { return v.allFinite() && v.squaredNorm() > 0.0; }

// A unit vector perpendicular to `v` (unit), chosen from the world axis least
// aligned with it: deterministic, used only for degenerate input.
AUTOSCULPT_INLINE Vec3 any_perpendicular(const Vec3& v) {
  const Vec3 a = std::abs(v.x()) <= std::abs(v.y()) && std::abs(v.x()) <= std::abs(v.z()) ? Vec3::UnitX()
                 : std::abs(v.y()) <= std::abs(v.z())                                      ? Vec3::UnitY()
                                                                                           : Vec3::UnitZ();
  return (a - a.dot(v) * v).normalized();
}
}  // namespace

AUTOSCULPT_INLINE Vec3 stroke_tangent(const std::vector<Vec3>& positions, int i) {
  const int n = static_cast<int>(positions.size());
  if (i < 0 || i >= n) return Vec3::Zero();
  const Vec3& p = positions[static_cast<std::size_t>(i)];
  // The nearest distinct point on each side (coincident samples carry no direction).
  Vec3 fwd = Vec3::Zero(), bwd = Vec3::Zero();
  for (int j = i + 1; j < n; ++j) {
    const Vec3 d = positions[static_cast<std::size_t>(j)] - p;
    if (d.squaredNorm() > 0.0) { fwd = d; break; }
  }
  for (int j = i - 1; j >= 0; --j) {
    const Vec3 d = p - positions[static_cast<std::size_t>(j)];
    if (d.squaredNorm() > 0.0) { bwd = d; break; }
  }
  const Vec3 t = fwd + bwd;  // central difference when both exist
  if (t.squaredNorm() > 0.0) return t;
  return fwd.squaredNorm() > 0.0 ? fwd : bwd;  // a hairpin: fwd = -bwd
}

AUTOSCULPT_INLINE LocalFrame make_local_frame(const Vec3& tangent, const Vec3& normal, double scale,
                            const Vec3& fallback_tangent) {
  LocalFrame f;
  f.scale = std::isfinite(scale) && scale > 0.0 ? scale : 1.0;
  const bool has_n = detail::finite_nonzero(normal);
  const Vec3 n = has_n ? Vec3(normal.normalized()) : Vec3::Zero();
  // The stroke's tangent is kept exact and the normal bent to it: the stroke
  // direction is the more reliable of the two (freeform strokes leave the
  // surface). A fallback direction is only a hint: the normal stays exact.
  Vec3 t = Vec3::Zero();
  if (detail::finite_nonzero(tangent)) {
    const Vec3 c = tangent.normalized();
    const Vec3 np = has_n ? Vec3(n - n.dot(c) * c) : Vec3::Zero();
    if (np.norm() > 1e-6) {
      f.axes.col(0) = c;
      f.axes.col(1) = np.normalized();
      f.axes.col(2) = f.axes.col(0).cross(f.axes.col(1));
      return f;
    }
    t = c;  // no normal, or parallel to it: a fixed normal below
  } else if (detail::finite_nonzero(fallback_tangent)) {
    const Vec3 c = fallback_tangent.normalized();
    const Vec3 tp = has_n ? Vec3(c - c.dot(n) * n) : c;
    if (tp.norm() > 1e-6) {
      if (!has_n) {
        t = c;
      } else {
        f.axes.col(0) = tp.normalized();
        f.axes.col(1) = n;
        f.axes.col(2) = f.axes.col(0).cross(f.axes.col(1));
        return f;
      }
    }
  }
  if (t.squaredNorm() > 0.0) {
    f.axes.col(0) = t;
    f.axes.col(1) = detail::any_perpendicular(t);
  } else if (has_n) {
    f.axes.col(1) = n;
    f.axes.col(0) = detail::any_perpendicular(n);
  } else {
    f.axes = Mat3::Identity();
    f.axes.col(0) = Vec3::UnitX();
    f.axes.col(1) = Vec3::UnitZ();
  }
  f.axes.col(2) = f.axes.col(0).cross(f.axes.col(1));
  return f;
}

AUTOSCULPT_INLINE double sample_scale(const Sample& s, double stroke_radius, double fallback) {
  if (std::isfinite(s.radius) && s.radius > 0.0) return s.radius;
  if (std::isfinite(stroke_radius) && stroke_radius > 0.0) return stroke_radius;
  return std::isfinite(fallback) && fallback > 0.0 ? fallback : 1.0;
}

AUTOSCULPT_INLINE Differential sample_differential(const Sample& a, const Sample& b, const LocalFrame& frame_b,
                                 bool same_stroke, const SimilarityOptions& o) {
  const Mat3 rt = frame_b.axes.transpose();
  const double inv = 1.0 / frame_b.scale;
  Differential u;
  u.segment<3>(0) = o.omega_p * inv * (rt * (a.p - b.p));
  u(3) = o.omega_a * (a.radius - frame_b.scale) * inv;
  u(4) = o.omega_a * (a.pressure - b.pressure);
  u.segment<3>(5) = o.omega_a * (rt * (a.n - b.n));
  const double omega_t = same_stroke ? o.omega_t_same_stroke : o.omega_t_other_stroke;
  // Same stroke: the offset along it. Other strokes: an indicator (their stroke
  // indices depend on the brushing order, which the semi-causal method ignores).
  u(8) = omega_t * (same_stroke ? static_cast<double>(a.index - b.index) : 1.0);
  u(9) = o.omega_m * (a.A - b.A).norm();
  u(10) = o.omega_m * (a.delta - b.delta).norm() * inv;
  return u;
}

}  // namespace autosculpt
