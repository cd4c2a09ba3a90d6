// Tests of autosculpt/core/stroke.h: arc length, centroid, lerp_sample and
// transform_stroke (the one implementation the library uses everywhere).
#include "autosculpt/core/stroke.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace autosculpt;

namespace {
Sample at(const Vec3& p, const Vec3& n, double r, double pressure) {
  Sample s;
  s.p = p;
  s.n = n.normalized();
  s.radius = r;
  s.pressure = pressure;
  return s;
}
}  // namespace

TEST_CASE("arc length and centroid of a polyline", "[core][stroke]") {
  Stroke s;
  CHECK(s.arc_length() == 0.0);
  CHECK(s.centroid().isZero());
  s.samples = {at({0, 0, 0}, {0, 0, 1}, 1, 1), at({3, 0, 0}, {0, 0, 1}, 1, 1), at({3, 4, 0}, {0, 0, 1}, 1, 1)};
  CHECK(s.arc_length() == Approx(7.0));
  CHECK(s.centroid().isApprox(Vec3(2, 4.0 / 3.0, 0)));
}

TEST_CASE("lerp_sample blends attributes, extrapolates only the position", "[core][stroke]") {
  Sample a = at({0, 0, 0}, {0, 0, 1}, 1.0, 0.2);
  Sample b = at({2, 0, 0}, {1, 0, 0}, 3.0, 1.0);
  a.index = 4;
  b.index = 5;
  b.A = 2.0 * Mat3::Identity();
  b.delta = Vec3(0, 2, 0);
  const Sample m = lerp_sample(a, b, 0.5);
  CHECK(m.p.isApprox(Vec3(1, 0, 0)));
  CHECK(m.radius == Approx(2.0));
  CHECK(m.pressure == Approx(0.6));
  CHECK(m.n.norm() == Approx(1.0));
  CHECK(m.n.isApprox(Vec3(1, 0, 1).normalized()));
  CHECK(m.A.isApprox(1.5 * Mat3::Identity()));
  CHECK(m.delta.isApprox(Vec3(0, 1, 0)));
  CHECK(m.index == 4);  // discrete fields are a's
  const Sample e = lerp_sample(a, b, 1.5);
  CHECK(e.p.isApprox(Vec3(3, 0, 0)));
  CHECK(e.radius == Approx(3.0));  // clamped
  CHECK(e.pressure == Approx(1.0));
  // Opposite normals blend to zero at the middle: a's is kept, never NaN.
  const Sample c = lerp_sample(at({0, 0, 0}, {0, 0, 1}, 1, 1), at({1, 0, 0}, {0, 0, -1}, 1, 1), 0.5);
  CHECK(c.n.isApprox(Vec3(0, 0, 1)));
}

TEST_CASE("transform_stroke maps positions, normals by the inverse transpose, radii by cbrt|det|",
          "[core][stroke]") {
  Stroke s;
  s.radius = 0.5;
  s.samples = {at({1, 0, 0}, {1, 1, 0}, 0.5, 1), at({0, 1, 0}, {0, 0, 1}, 0.25, 1)};
  Eigen::Affine3d m = Eigen::Affine3d::Identity();
  m.linear() = Eigen::Vector3d(8, 1, 1).asDiagonal();  // det 8: radii x2
  m.translation() = Vec3(0, 0, 1);
  const Stroke t = transformed_stroke(s, m);
  CHECK(t.radius == Approx(1.0));
  CHECK(t.samples[0].radius == Approx(1.0));
  CHECK(t.samples[1].radius == Approx(0.5));
  CHECK(t.samples[0].p.isApprox(Vec3(8, 0, 1)));
  // A normal stays perpendicular to the mapped surface: (1, 1, 0) -> (1/8, 1, 0).
  CHECK(t.samples[0].n.isApprox(Vec3(1.0 / 8.0, 1, 0).normalized()));
  const Vec3 tangent = m.linear() * Vec3(1, -1, 0);  // a tangent of the original surface
  CHECK(std::abs(t.samples[0].n.dot(tangent)) < 1e-12);
  // In place gives the same, and the original is untouched by the copy.
  Stroke u = s;
  transform_stroke(u, m);
  CHECK(u.samples[1].p.isApprox(t.samples[1].p));
  CHECK(s.samples[0].p.isApprox(Vec3(1, 0, 0)));
  // A singular map keeps the normals rather than producing NaN.
  Eigen::Affine3d flat = Eigen::Affine3d::Identity();
  flat.linear()(2, 2) = 0.0;
  const Stroke f = transformed_stroke(s, flat);
  CHECK(f.samples[1].n.isApprox(Vec3(0, 0, 1)));
  CHECK(f.samples[0].p.allFinite());
}
