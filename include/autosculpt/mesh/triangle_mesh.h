#pragma once
// TriangleMesh: a plain indexed triangle mesh (positions, triangles, per-vertex
// normals). This is the exchange type of the library: readers produce it,
// writers consume it, sessions reference it. The sculpting engine keeps its own
// editable structure and converts to/from this type.
#include "autosculpt/config.h"
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "autosculpt/core/types.h"

namespace autosculpt {

struct TriangleMesh {
  /// #V vertex positions, in the scene's units.
  std::vector<Vec3> positions;
  /// #F triangles, counter-clockwise seen from outside, indices into positions.
  std::vector<std::array<int32_t, 3>> triangles;
  /// #V unit per-vertex normals, or empty when not computed yet.
  std::vector<Vec3> normals;

  std::size_t vertex_count() const { return positions.size(); }
  std::size_t triangle_count() const { return triangles.size(); }
  bool empty() const { return positions.empty() || triangles.empty(); }

  /// Axis-aligned bounding box of the positions (empty box for no vertices).
  Box3 bounding_box() const;

  /// Recomputes `normals` as area-weighted averages of incident face normals.
  /// Vertices with no incident (non-degenerate) face get +Z. One sequential
  /// pass over the triangles, so the result is bit-for-bit deterministic.
  /// Throws Error when a triangle index is out of range.
  void compute_vertex_normals();

  /// Returns an empty string when the mesh is usable (every index in range,
  /// every coordinate finite, normals empty or of size #V), otherwise a short
  /// description of the first problem found, e.g. "triangle 12 refers to vertex 90 of 80".
  std::string check() const;

  bool operator==(const TriangleMesh& o) const {
    return positions == o.positions && triangles == o.triangles && normals == o.normals;
  }
  bool operator!=(const TriangleMesh& o) const { return !(*this == o); }
};

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/mesh/triangle_mesh.cpp"
#endif
