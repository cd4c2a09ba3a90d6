#pragma once
// SurfaceQuery: exact closest points on a static TriangleMesh, through an AABB
// tree over its triangles. Used to put predicted surface strokes on a frame's
// surface and to register one frame's surface onto another's.
//
// Thread safety: queries are const and may run concurrently.
#include "autosculpt/config.h"
#include <memory>
#include <vector>

#include "autosculpt/mesh/triangle_mesh.h"

namespace autosculpt {

struct SurfacePoint {
  Vec3 point = Vec3::Zero();   ///< closest point on the surface
  Vec3 normal = Vec3::UnitZ(); ///< interpolated vertex normal there (unit)
  int triangle = -1;           ///< triangle holding it; -1 when the mesh is empty
  Vec3 barycentric = Vec3::Zero();
  double distance = 0.0;       ///< |query - point|
};

class SurfaceQuery {
public:
  SurfaceQuery();
  /// Builds over `mesh` (copied; normals computed when the mesh has none).
  explicit SurfaceQuery(const TriangleMesh& mesh);
  ~SurfaceQuery();
  SurfaceQuery(SurfaceQuery&&) noexcept;
  SurfaceQuery& operator=(SurfaceQuery&&) noexcept;

  bool empty() const;
  const TriangleMesh& mesh() const;

  /// Takes `mesh`'s vertex positions (and normals, computed when it has
  /// none) when it has the query's triangles and vertex count (a sculpted
  /// shape without topology change): the tree keeps its order and only its
  /// boxes are recomputed, O(n) instead of a rebuild. Queries stay exact;
  /// they slow down as the shape drifts far from the one the tree was built
  /// for (refits() counts the refits since the build, for callers that
  /// rebuild now and then). False, the query unchanged, for another topology.
  bool refit(const TriangleMesh& mesh);
  int refits() const;

  /// The closest point of the surface to `q`. Non-finite q or an empty mesh
  /// give triangle == -1. A q so far out that squared distances overflow
  /// (|q| ~ 1e154) gets a surface point, not necessarily the closest.
  SurfacePoint closest(const Vec3& q) const;
  /// The same point, found faster when `hint_triangle` (e.g. the previous
  /// query's triangle for a nearby q) is close to it: its distance bounds the
  /// search from the start. Any hint (or -1) gives exactly closest(q).
  SurfacePoint closest(const Vec3& q, int hint_triangle) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Closest point to p on triangle (a, b, c), with its barycentric coordinates.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3* barycentric);

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/mesh/closest_point.cpp"
#endif
