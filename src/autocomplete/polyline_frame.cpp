#include "autocomplete/polyline_frame.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "predict/stroke_registration.h"

namespace autosculpt::detail {

Mat3 orthonormal_frame(const Vec3& tangent, const Vec3& normal) {
  Vec3 t = tangent.allFinite() ? tangent : Vec3::Zero();
  Vec3 n = normal.allFinite() ? normal : Vec3::Zero();
  if (t.norm() == 0) {
    // Any direction perpendicular to the normal.
    const Vec3 nn = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::UnitZ();
    t = std::abs(nn.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    t -= t.dot(nn) * nn;
  }
  t.normalize();
  n -= n.dot(t) * t;
  if (!(n.norm() > 1e-12)) {
    n = std::abs(t.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
    n -= n.dot(t) * t;
  }
  n.normalize();
  Mat3 f;
  f.col(0) = t;
  f.col(1) = n;
  f.col(2) = t.cross(n);
  return f;
}

PolylineFrame::PolylineFrame(const std::vector<Vec3>& points, const std::vector<Vec3>& normals) {
  // Scale-free duplicate test: relative to the polyline's extent.
  Box3 box;
  for (const Vec3& p : points) box.extend(p);
  const double tol = box.isEmpty() ? 0.0 : 1e-12 * box.diagonal().norm();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    if (!points_.empty() && (points[i] - points_.back()).norm() <= tol) continue;
    points_.push_back(points[i]);
    normals_.push_back(i < normals.size() ? normals[i] : Vec3::Zero());
  }
  arc_.assign(points_.size(), 0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) arc_[i] = arc_[i - 1] + (points_[i] - points_[i - 1]).norm();
  length_ = arc_.empty() ? 0.0 : arc_.back();
  tangents_.resize(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1;
    const std::size_t b = std::min(i + 1, points_.size() - 1);
    Vec3 t = points_[b] - points_[a];
    tangents_[i] = t.norm() > 0 ? Vec3(t.normalized()) : Vec3::Zero();
  }
}

double PolylineFrame::closest(const Vec3& q, Vec3* point, double* distance) const {
  double best = std::numeric_limits<double>::infinity(), best_u = 0;
  Vec3 best_p = points_.empty() ? Vec3::Zero() : points_[0];
  for (std::size_t k = 0; k + 1 < points_.size(); ++k) {
    const SegmentPoint sp = closest_on_segment(points_[k], points_[k + 1], q);
    if (sp.distance < best) {
      best = sp.distance;
      best_u = arc_[k] + sp.t * (points_[k + 1] - points_[k]).norm();
      best_p = points_[k] + sp.t * (points_[k + 1] - points_[k]);
    }
  }
  if (point) *point = best_p;
  if (distance) *distance = best;
  return best_u;
}

double PolylineFrame::distance(const Vec3& q) const {
  double d = std::numeric_limits<double>::infinity();
  closest(q, nullptr, &d);
  return d;
}

Mat3 PolylineFrame::frame_at(double u, Vec3* point) const {
  if (points_.size() < 2) {
    if (point) *point = points_.empty() ? Vec3::Zero() : points_[0];
    return Mat3::Identity();
  }
  u = std::clamp(u, 0.0, length_);
  const auto it = std::upper_bound(arc_.begin(), arc_.end(), u);
  std::size_t k = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - arc_.begin()) - 1));
  k = std::min(k, points_.size() - 2);
  const double seg = arc_[k + 1] - arc_[k];
  const double a = seg > 0 ? std::clamp((u - arc_[k]) / seg, 0.0, 1.0) : 0.0;
  if (point) *point = (1 - a) * points_[k] + a * points_[k + 1];
  // Tangents and normals interpolated between the vertices, so the frame turns
  // smoothly along the polyline instead of jumping at its corners.
  Vec3 t = (1 - a) * tangents_[k] + a * tangents_[k + 1];
  if (!(t.norm() > 1e-12)) t = points_[k + 1] - points_[k];
  const Vec3 n = (1 - a) * normals_[k] + a * normals_[k + 1];
  return orthonormal_frame(t, n);
}

}  // namespace autosculpt::detail
