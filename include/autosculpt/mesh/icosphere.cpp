#include "autosculpt/mesh/icosphere.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "autosculpt/core/error.h"

namespace autosculpt {

AUTOSCULPT_INLINE TriangleMesh make_icosphere(int subdivisions, double radius, const Vec3& center) {
  if (subdivisions < 0 || subdivisions > 8)
    throw Error("", "", "make_icosphere: subdivisions must be in [0, 8], got " +
                            std::to_string(subdivisions));
  if (!(std::isfinite(radius) && radius > 0.0))
    throw Error("", "", "make_icosphere: radius must be finite and positive");
  if (!center.allFinite()) throw Error("", "", "make_icosphere: center must be finite");

  // Unit-sphere construction first; scale and translate at the end so every
  // midpoint is projected in the same well-conditioned frame.
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> p = {
      {-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
      {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (Vec3& v : p) v.normalize();
  std::vector<std::array<int32_t, 3>> f = {
      {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
      {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
      {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
      {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};

  for (int level = 0; level < subdivisions; ++level) {
    // Each edge is split once: the key is the ordered vertex pair, so the two
    // triangles sharing an edge get the same midpoint vertex. Vertex numbering
    // follows the triangle traversal order, never the hash order.
    std::unordered_map<uint64_t, int32_t> midpoint;
    midpoint.reserve(f.size() * 3 / 2);
    p.reserve(p.size() + f.size() * 3 / 2);
    auto mid = [&](int32_t a, int32_t b) {
      const uint64_t lo = static_cast<uint32_t>(std::min(a, b));
      const uint64_t hi = static_cast<uint32_t>(std::max(a, b));
      const uint64_t key = (lo << 32) | hi;
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      const auto id = static_cast<int32_t>(p.size());
      p.push_back((p[static_cast<std::size_t>(a)] + p[static_cast<std::size_t>(b)]).normalized());
      midpoint.emplace(key, id);
      return id;
    };
    std::vector<std::array<int32_t, 3>> next;
    next.reserve(f.size() * 4);
    for (const auto& tri : f) {
      const int32_t a = tri[0], b = tri[1], c = tri[2];
      const int32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      next.push_back({a, ab, ca});
      next.push_back({b, bc, ab});
      next.push_back({c, ca, bc});
      next.push_back({ab, bc, ca});
    }
    f = std::move(next);
  }

  TriangleMesh mesh;
  mesh.positions.reserve(p.size());
  for (const Vec3& v : p) mesh.positions.push_back(center + radius * v);
  mesh.triangles = std::move(f);
  mesh.compute_vertex_normals();
  return mesh;
}

}  // namespace autosculpt
