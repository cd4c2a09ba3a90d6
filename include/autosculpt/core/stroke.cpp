#include "autosculpt/core/stroke.h"

#include <algorithm>
#include <cmath>


namespace autosculpt {

AUTOSCULPT_INLINE double Stroke::arc_length() const {
  double len = 0.0;
  for (std::size_t i = 1; i < samples.size(); ++i) len += (samples[i].p - samples[i - 1].p).norm();
  return len;
}

AUTOSCULPT_INLINE Vec3 Stroke::centroid() const {
  Vec3 c = Vec3::Zero();
  if (samples.empty()) return c;
  for (const Sample& s : samples) c += s.p;
  return c / static_cast<double>(samples.size());
}

AUTOSCULPT_INLINE Sample lerp_sample(const Sample& a, const Sample& b, double t) {
  Sample x = a;
  x.p = a.p + t * (b.p - a.p);
  const double u = std::clamp(t, 0.0, 1.0);  // attributes are not extrapolated
  const Vec3 n = a.n + u * (b.n - a.n);
  x.n = n.squaredNorm() > 0.0 ? Vec3(n.normalized()) : a.n;
  x.radius = a.radius + u * (b.radius - a.radius);
  x.pressure = a.pressure + u * (b.pressure - a.pressure);
  x.A = a.A + u * (b.A - a.A);
  x.delta = a.delta + u * (b.delta - a.delta);
  return x;
}

AUTOSCULPT_INLINE void transform_stroke(Stroke& s, const Eigen::Affine3d& map) {
  const Mat3 L = map.linear();
  const double det = L.determinant();
  const bool invertible = std::isfinite(det) && det != 0.0;
  const Mat3 normal_map = invertible ? Mat3(L.inverse().transpose()) : Mat3::Identity();
  const double rs = std::cbrt(std::abs(det));
  s.radius *= rs;
  for (Sample& x : s.samples) {
    x.p = map * x.p;
    const Vec3 n = normal_map * x.n;
    if (n.allFinite() && n.squaredNorm() > 0.0) x.n = n.normalized();
    x.radius *= rs;
  }
}

AUTOSCULPT_INLINE Stroke transformed_stroke(const Stroke& s, const Eigen::Affine3d& map) {
  Stroke out = s;
  transform_stroke(out, map);
  return out;
}

}  // namespace autosculpt
