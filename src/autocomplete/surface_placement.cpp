#include "autocomplete/surface_placement.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace autosculpt::detail {

double place_on_surface(Stroke& stroke, const SurfaceQuery* surface) {
  if (!surface || surface->empty() || stroke.samples.empty()) return 0.0;
  const double r = stroke.radius > 0 ? stroke.radius : 1.0;
  double moved = 0;
  if (stroke.mode == StrokeMode::Surface) {
    int n = 0;
    for (Sample& s : stroke.samples) {
      const SurfacePoint sp = surface->closest(s.p);
      if (sp.triangle < 0) continue;
      moved += sp.distance;
      ++n;
      s.p = sp.point;
      s.n = sp.normal;
    }
    return n ? moved / n / r : 0.0;
  }
  const SurfacePoint sp = surface->closest(stroke.samples[0].p);
  if (sp.triangle < 0) return 0.0;
  const Vec3 shift = sp.point - stroke.samples[0].p;
  for (Sample& s : stroke.samples) s.p += shift;
  stroke.samples[0].n = sp.normal;
  return sp.distance / r;
}

double placement_confidence(double moved_in_radii) {
  if (!std::isfinite(moved_in_radii)) return 0.0;
  return std::exp(-moved_in_radii * moved_in_radii);
}

bool overlaps_existing(const Stroke& stroke, const std::vector<const Stroke*>& existing) {
  if (stroke.samples.empty()) return false;
  for (const Stroke* s : existing) {
    if (s->brush != stroke.brush || s->samples.empty()) continue;
    const double r = std::max(stroke.radius, s->radius);
    std::size_t near = 0;
    for (const Sample& x : stroke.samples) {
      double d = std::numeric_limits<double>::infinity();
      for (const Sample& y : s->samples) d = std::min(d, (x.p - y.p).norm());
      if (d <= r) ++near;
    }
    if (2 * near >= stroke.samples.size()) return true;
  }
  return false;
}

}  // namespace autosculpt::detail
