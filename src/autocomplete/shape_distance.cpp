#include "autosculpt/autocomplete/shape_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "autosculpt/core/error.h"
#include "autosculpt/mesh/closest_point.h"

namespace autosculpt {

ShapeDistance shape_distance(const TriangleMesh& a, const TriangleMesh& b) {
  if (a.empty() || b.empty()) throw Error("shape distance: a mesh is empty");
  const SurfaceQuery qa(a), qb(b);
  ShapeDistance d;
  double sum = 0.0;
  auto one_way = [&](const TriangleMesh& from, const SurfaceQuery& to) {
    for (const Vec3& p : from.positions) {
      const double x = to.closest(p).distance;
      sum += x;
      d.max = std::max(d.max, x);
    }
  };
  one_way(a, qb);
  one_way(b, qa);
  d.mean = sum / static_cast<double>(a.positions.size() + b.positions.size());
  Box3 box = a.bounding_box();
  box.extend(b.bounding_box());
  d.diagonal = box.diagonal().norm();
  return d;
}

namespace {

std::vector<Vec3> resample_path(const std::vector<Sample>& samples, int n) {
  std::vector<Vec3> p;
  for (const Sample& s : samples)
    if (s.p.allFinite()) p.push_back(s.p);
  std::vector<Vec3> out;
  if (p.empty()) return out;
  std::vector<double> acc(p.size(), 0.0);
  for (std::size_t i = 1; i < p.size(); ++i) acc[i] = acc[i - 1] + (p[i] - p[i - 1]).norm();
  std::size_t i = 1;
  for (int k = 0; k < n; ++k) {
    if (p.size() == 1) {
      out.push_back(p[0]);
      continue;
    }
    const double at = acc.back() * k / (n - 1);
    while (i + 1 < p.size() && acc[i] < at) ++i;
    const double seg = acc[i] - acc[i - 1];
    const double u = seg > 0 ? std::clamp((at - acc[i - 1]) / seg, 0.0, 1.0) : 0.0;
    out.push_back((1 - u) * p[i - 1] + u * p[i]);
  }
  return out;
}

}  // namespace

std::vector<Vec3> resampled_path(const std::vector<Sample>& samples) { return resample_path(samples, 16); }

double resampled_path_distance(const std::vector<Vec3>& x, const std::vector<Vec3>& y, bool either_way) {
  const std::size_t n = x.size();
  if (n == 0 || y.size() != n) return std::numeric_limits<double>::infinity();
  double fwd = 0, rev = 0;
  for (std::size_t k = 0; k < n; ++k) {
    fwd += (x[k] - y[k]).norm();
    rev += (x[k] - y[n - 1 - k]).norm();
  }
  return (either_way ? std::min(fwd, rev) : fwd) / static_cast<double>(n);
}

double path_distance(const std::vector<Sample>& a, const std::vector<Sample>& b, bool either_way) {
  return resampled_path_distance(resampled_path(a), resampled_path(b), either_way);
}

}  // namespace autosculpt
