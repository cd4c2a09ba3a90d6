#include "autosculpt/autocomplete/shape_distance.h"

#include <algorithm>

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

}  // namespace autosculpt
