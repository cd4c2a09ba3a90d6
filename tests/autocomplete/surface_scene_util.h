#pragma once
// Small sculpted scenes on curved surfaces for the propagation, clone and
// within-frame hint tests: meshes, strokes placed on them, rigid copies.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "autosculpt/core/session.h"
#include "autosculpt/mesh/closest_point.h"
#include "autosculpt/mesh/icosphere.h"

namespace autosculpt::test {

/// An ellipsoid with semi-axes `axes` centred at the origin (an icosphere, 4 subdivisions).
inline std::shared_ptr<const TriangleMesh> ellipsoid(const Vec3& axes) {
  TriangleMesh m = make_icosphere(4);
  for (Vec3& p : m.positions) p = p.cwiseProduct(axes);
  m.compute_vertex_normals();
  return std::make_shared<const TriangleMesh>(std::move(m));
}

inline std::shared_ptr<const TriangleMesh> transformed(const TriangleMesh& mesh, const Eigen::Affine3d& t) {
  TriangleMesh m = mesh;
  for (Vec3& p : m.positions) p = t * p;
  m.compute_vertex_normals();
  return std::make_shared<const TriangleMesh>(std::move(m));
}

/// The point of the ellipsoid `axes` at latitude `lat` and longitude `lon` (radians).
inline Vec3 on_ellipsoid(const Vec3& axes, double lat, double lon) {
  return Vec3(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)).cwiseProduct(axes);
}

/// A surface stroke with samples f(0..n-1) moved onto `surface`, normals the surface's.
inline Stroke surface_stroke(StrokeId id, BrushType brush, double radius, int n, const std::function<Vec3(int)>& f,
                             const SurfaceQuery& surface) {
  Stroke s;
  s.id = id;
  s.brush = brush;
  s.mode = StrokeMode::Surface;
  s.radius = radius;
  for (int i = 0; i < n; ++i) {
    const SurfacePoint sp = surface.closest(f(i));
    Sample x;
    x.p = sp.point;
    x.n = sp.normal;
    x.radius = radius;
    x.pressure = 0.8;
    x.brush = brush;
    s.samples.push_back(x);
  }
  return s;
}

/// A keyframe at timeline `index` whose shape is `mesh` (start and current).
inline Keyframe frame_with_mesh(int index, std::shared_ptr<const TriangleMesh> mesh) {
  Keyframe f;
  f.index = index;
  f.start_mesh = mesh;
  f.current_mesh = mesh;
  return f;
}

/// A session of one frame (timeline index 0) with shape `mesh` and `strokes`.
inline Session one_frame(std::shared_ptr<const TriangleMesh> mesh, std::vector<Stroke> strokes) {
  Keyframe f = frame_with_mesh(0, std::move(mesh));
  for (Stroke& st : strokes) f.operations.emplace_back(std::move(st));
  Session s;
  s.frames = {f};
  s.reindex();
  return s;
}

/// Applies a rigid (or any affine) map to a stroke's positions and normals.
inline Stroke moved(const Stroke& s, const Eigen::Affine3d& t, StrokeId id) {
  Stroke o = s;
  o.id = id;
  const Mat3 nt = t.linear().inverse().transpose();
  const double k = std::cbrt(std::abs(t.linear().determinant()));
  o.radius *= k;
  for (Sample& x : o.samples) {
    x.p = t * x.p;
    x.n = (nt * x.n).normalized();
    x.radius *= k;
  }
  return o;
}

/// Largest distance between corresponding samples of two strokes of equal size.
inline double max_sample_distance(const Stroke& a, const Stroke& b) {
  REQUIRE(a.samples.size() == b.samples.size());
  double d = 0;
  for (std::size_t i = 0; i < a.samples.size(); ++i) d = std::max(d, (a.samples[i].p - b.samples[i].p).norm());
  return d;
}

/// Largest distance of a stroke's samples from a surface.
inline double max_surface_distance(const Stroke& s, const SurfaceQuery& surface) {
  double d = 0;
  for (const Sample& x : s.samples) d = std::max(d, surface.closest(x.p).distance);
  return d;
}

inline Eigen::Affine3d rigid_motion() {
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  t.rotate(Eigen::AngleAxisd(0.8, Vec3(1, 2, 3).normalized()));
  t.pretranslate(Vec3(2.0, -1.0, 0.5));
  return t;
}

}  // namespace autosculpt::test
