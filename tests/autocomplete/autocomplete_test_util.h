#pragma once
// Helpers shared by the autocomplete tests: strokes placed on a document's
// current surface, and mesh comparisons.
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <vector>

#include "autosculpt/core/stroke.h"
#include "autosculpt/sculpt/sculpt_document.h"

namespace autosculpt::test {

/// The surface point of the current frame seen from direction `dir` of its centroid.
inline Sample surface_sample(const SculptDocument& doc, const Vec3& dir, double radius) {
  const SculptMesh& m = doc.mesh();
  const Vec3 c = m.centroid(), d = dir.normalized();
  const double far = 10.0 * m.bounds().diagonal().norm();
  auto hit = m.pick(c + far * d, -d);
  if (!hit) throw std::runtime_error("no surface towards the given direction");
  const auto t = m.triangle(hit->triangle);
  Sample s;
  s.p = hit->point;
  s.n = (hit->barycentric[0] * m.normal(t[0]) + hit->barycentric[1] * m.normal(t[1]) +
         hit->barycentric[2] * m.normal(t[2])).normalized();
  s.radius = radius;
  return s;
}

inline Stroke make_stroke(BrushType b, double radius, double strength, std::vector<Sample> samples) {
  Stroke s;
  s.brush = b;
  s.mode = default_mode(b);
  s.radius = radius;
  s.strength = strength;
  for (Sample& x : samples) {
    x.radius = radius;
    x.brush = b;
  }
  s.samples = std::move(samples);
  return s;
}

/// A surface stroke through the surface points seen from each direction.
inline Stroke across(const SculptDocument& doc, BrushType b, double radius, double strength,
                     std::initializer_list<Vec3> dirs) {
  std::vector<Sample> v;
  for (const Vec3& d : dirs) v.push_back(surface_sample(doc, d, radius));
  return make_stroke(b, radius, strength, v);
}

/// A freeform stroke from the surface point seen from `from_dir`, `length` along `dir`, n + 1 samples.
inline Stroke pull(const SculptDocument& doc, BrushType b, const Vec3& from_dir, const Vec3& dir, double length,
                   double radius, int n = 3) {
  const Sample start = surface_sample(doc, from_dir, radius);
  std::vector<Sample> v{start};
  for (int i = 1; i <= n; ++i) {
    Sample s = start;
    s.p = start.p + (length * i / n) * dir.normalized();
    v.push_back(s);
  }
  return make_stroke(b, radius, 0.5, v);
}

inline double diagonal(const TriangleMesh& m) { return m.bounding_box().diagonal().norm(); }

/// Largest vertex distance between two meshes of the same topology; infinity otherwise.
inline double max_vertex_distance(const TriangleMesh& a, const TriangleMesh& b) {
  if (a.positions.size() != b.positions.size() || a.triangles != b.triangles)
    return std::numeric_limits<double>::infinity();
  double d = 0;
  for (std::size_t i = 0; i < a.positions.size(); ++i) d = std::max(d, (a.positions[i] - b.positions[i]).norm());
  return d;
}

}  // namespace autosculpt::test
