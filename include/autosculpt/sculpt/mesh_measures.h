#pragma once
// Measures of a triangle mesh that the sculpting tests and benchmarks check
// (and a viewer may show): enclosed volume, topology, edge lengths, quality.
#include "autosculpt/config.h"
#include <string>
#include <vector>

#include "autosculpt/mesh/triangle_mesh.h"

namespace autosculpt {

/// Signed volume enclosed by a closed, consistently oriented mesh (divergence
/// theorem, sum of signed tetrahedra from the origin): > 0 for outward CCW
/// winding. Summed in triangle order: deterministic.
double enclosed_volume(const TriangleMesh& mesh);

struct TopologyReport {
  int vertices = 0;           ///< vertices used by a triangle
  int edges = 0;              ///< undirected edges
  int faces = 0;
  int boundary_edges = 0;     ///< edges with one triangle
  int nonmanifold_edges = 0;  ///< edges with more than two triangles
  int inconsistent_edges = 0; ///< two triangles traversing the edge the same way
  int nonmanifold_vertices = 0;  ///< vertices whose triangles form more than one fan
  int degenerate_triangles = 0;  ///< a repeated vertex index
  int euler() const { return vertices - edges + faces; }
  /// Closed 2-manifold, consistently oriented.
  bool manifold_watertight() const {
    return boundary_edges == 0 && nonmanifold_edges == 0 && inconsistent_edges == 0 &&
           nonmanifold_vertices == 0 && degenerate_triangles == 0;
  }
  std::string summary() const;
};

/// Counts the topology of `mesh` (indices must be in range).
TopologyReport topology_report(const TriangleMesh& mesh);

struct QualityReport {
  double min_edge = 0.0, max_edge = 0.0, mean_edge = 0.0;
  /// Triangle quality 2 sqrt(3) |n| / sum of squared edges in [0, 1]
  /// (1 equilateral, 0 degenerate): the minimum and the fraction below 0.2.
  double min_quality = 0.0;
  double fraction_below_02 = 0.0;
  double min_angle_deg = 0.0;
  bool all_finite = true;
};

QualityReport quality_report(const TriangleMesh& mesh);

/// Mean over vertices of |p - mean of its neighbours|, divided by the mean
/// edge length: 0 for a flat regular grid, larger for a bumpy surface.
double roughness(const TriangleMesh& mesh);
/// The same mean over the listed vertices only (their full one-rings count).
double roughness(const TriangleMesh& mesh, const std::vector<int>& vertices);

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/sculpt/mesh_measures.cpp"
#endif
