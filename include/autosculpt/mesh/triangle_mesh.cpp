#include "autosculpt/mesh/triangle_mesh.h"

#include <cmath>

#include "autosculpt/core/error.h"

namespace autosculpt {

AUTOSCULPT_INLINE Box3 TriangleMesh::bounding_box() const {
  Box3 box;  // default-constructed AlignedBox is empty
  for (const Vec3& p : positions) box.extend(p);
  return box;
}

AUTOSCULPT_INLINE void TriangleMesh::compute_vertex_normals() {
  const std::size_t n = positions.size();
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int32_t v : triangles[t]) {
      if (v < 0 || static_cast<std::size_t>(v) >= n)
        throw Error("", "triangle " + std::to_string(t),
                    "refers to vertex " + std::to_string(v) + " of " + std::to_string(n));
    }
  }
  std::vector<Vec3> sum(n, Vec3::Zero());
  // The cross product's length is twice the triangle area, so summing raw cross
  // products weights each face by its area. One sequential pass: deterministic.
  for (const auto& tri : triangles) {
    const Vec3& a = positions[static_cast<std::size_t>(tri[0])];
    const Vec3& b = positions[static_cast<std::size_t>(tri[1])];
    const Vec3& c = positions[static_cast<std::size_t>(tri[2])];
    const Vec3 fn = (b - a).cross(c - a);
    if (!fn.allFinite()) continue;
    for (int32_t v : tri) sum[static_cast<std::size_t>(v)] += fn;
  }
  for (Vec3& s : sum) {
    const double len = s.norm();
    if (len > 0.0 && std::isfinite(len)) {
      s /= len;
    } else {
      s = Vec3::UnitZ();
    }
  }
  normals = std::move(sum);
}

AUTOSCULPT_INLINE std::string TriangleMesh::check() const {
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (!positions[i].allFinite())
      return "vertex " + std::to_string(i) + " has a non-finite coordinate";
  }
  const std::size_t n = positions.size();
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int32_t v : triangles[t]) {
      if (v < 0 || static_cast<std::size_t>(v) >= n)
        return "triangle " + std::to_string(t) + " refers to vertex " + std::to_string(v) +
               " of " + std::to_string(n);
    }
  }
  if (!normals.empty()) {
    if (normals.size() != n)
      return "mesh has " + std::to_string(normals.size()) + " normals for " +
             std::to_string(n) + " vertices";
    for (std::size_t i = 0; i < normals.size(); ++i) {
      if (!normals[i].allFinite())
        return "normal " + std::to_string(i) + " has a non-finite coordinate";
    }
  }
  return {};
}

}  // namespace autosculpt
