#include "stroke_ribbons.h"

namespace autosculpt::viewer {

void append_ribbon(const std::vector<Sample>& samples, double radius, const Vec3& view, const Rgba& color,
                   std::vector<RibbonVertex>& out, double width_scale, double lift) {
  const std::size_t n = samples.size();
  if (n < 2) return;
  auto r_of = [&](const Sample& s) { return s.has_radius && s.radius > 0 ? s.radius : radius; };
  std::vector<Vec3> left(n), right(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 a = samples[i == 0 ? 0 : i - 1].p, b = samples[i + 1 < n ? i + 1 : n - 1].p;
    Vec3 t = b - a;
    if (t.squaredNorm() == 0) t = Vec3::UnitX();
    Vec3 side = t.cross(view);
    if (side.squaredNorm() < 1e-24) side = t.unitOrthogonal();
    side.normalize();
    const double r = r_of(samples[i]);
    const Vec3 c = samples[i].p + samples[i].n * (lift * r);
    left[i] = c - side * (width_scale * r);
    right[i] = c + side * (width_scale * r);
  }
  auto push = [&](const Vec3& p) {
    RibbonVertex v{{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())},
                   {color.r, color.g, color.b, color.a}};
    out.push_back(v);
  };
  for (std::size_t i = 0; i + 1 < n; ++i) {
    push(left[i]), push(right[i]), push(right[i + 1]);
    push(left[i]), push(right[i + 1]), push(left[i + 1]);
  }
}

}  // namespace autosculpt::viewer
