#pragma once
// PolylineFrame (internal to the autocomplete tools): a polyline on a surface
// (a gesture, or a stroke used as one) parameterised by arc length, with a
// moving orthonormal frame (tangent, surface normal, binormal) at every arc
// length. The workflow clone maps points between two of them by normalised
// arc length and offset in this frame.
#include <vector>

#include "autosculpt/core/types.h"

namespace autosculpt::detail {

class PolylineFrame {
public:
  PolylineFrame() = default;
  /// `points` #P positions (consecutive duplicates dropped), `normals` #P unit
  /// normals (the surface's at each point). Needs two distinct points: check
  /// valid() afterwards.
  PolylineFrame(const std::vector<Vec3>& points, const std::vector<Vec3>& normals);

  bool valid() const { return points_.size() >= 2 && length_ > 0; }
  double length() const { return length_; }
  const std::vector<Vec3>& points() const { return points_; }

  /// The arc length of the polyline point closest to q, and that point and distance.
  double closest(const Vec3& q, Vec3* point = nullptr, double* distance = nullptr) const;
  /// Distance from q to the polyline.
  double distance(const Vec3& q) const;
  /// The frame at arc length u (clamped to [0, length]): columns tangent,
  /// normal, binormal = tangent x normal; `point` receives the position there.
  Mat3 frame_at(double u, Vec3* point) const;

private:
  std::vector<Vec3> points_, normals_, tangents_;
  std::vector<double> arc_;  // cumulative arc length at each point
  double length_ = 0;
};

/// An orthonormal frame with columns (t, n, t x n) for tangent t and normal n
/// (n made orthogonal to t); when they are parallel or zero, a fixed fallback.
Mat3 orthonormal_frame(const Vec3& tangent, const Vec3& normal);

}  // namespace autosculpt::detail
