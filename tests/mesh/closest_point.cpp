#include <catch2/catch.hpp>

#include <random>

#include "autosculpt/mesh/closest_point.h"
#include "autosculpt/mesh/icosphere.h"

using namespace autosculpt;

TEST_CASE("closest points agree with brute force over all triangles", "[mesh][closest_point]") {
  const TriangleMesh m = make_icosphere(3, 2.0, Vec3(1, 0, 0));
  SurfaceQuery q(m);
  REQUIRE_FALSE(q.empty());
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-4, 4);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    double best = 1e300;
    for (const auto& t : m.triangles) {
      const Vec3 c = closest_point_on_triangle(p, m.positions[static_cast<std::size_t>(t[0])],
                                               m.positions[static_cast<std::size_t>(t[1])],
                                               m.positions[static_cast<std::size_t>(t[2])], nullptr);
      best = std::min(best, (c - p).norm());
    }
    const SurfacePoint sp = q.closest(p);
    CHECK(sp.distance == Approx(best).margin(1e-12));
    CHECK((sp.point - p).norm() == Approx(sp.distance).margin(1e-12));
    // On a sphere the normal points away from the centre.
    CHECK(sp.normal.dot((sp.point - Vec3(1, 0, 0)).normalized()) > 0.99);
  }
}

TEST_CASE("a triangle hint gives exactly the point of the plain query", "[mesh][closest_point]") {
  const TriangleMesh m = make_icosphere(3, 2.0, Vec3(1, 0, 0));
  SurfaceQuery q(m);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-4, 4);
  std::uniform_int_distribution<int> tri(-3, static_cast<int>(m.triangles.size()) + 3);  // some out of range
  int prev = -1;
  for (int i = 0; i < 500; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const SurfacePoint a = q.closest(p);
    // A random hint, the previous query's triangle, and the answer itself.
    for (int hint : {tri(rng), prev, a.triangle}) {
      const SurfacePoint b = q.closest(p, hint);
      CHECK(b.triangle == a.triangle);
      CHECK(b.point == a.point);
      CHECK(b.barycentric == a.barycentric);
      CHECK(b.distance == a.distance);
    }
    prev = a.triangle;
  }
  CHECK(q.closest(Vec3(NAN, 0, 0), 3).triangle == -1);
}

TEST_CASE("closest point on a triangle covers every Voronoi region", "[mesh][closest_point]") {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  Vec3 bc;
  CHECK((closest_point_on_triangle(Vec3(-1, -1, 0), a, b, c, &bc) - a).norm() < 1e-15);
  CHECK((closest_point_on_triangle(Vec3(2, -0.5, 0), a, b, c, &bc) - b).norm() < 1e-15);
  CHECK((closest_point_on_triangle(Vec3(0.5, -1, 3), a, b, c, &bc) - Vec3(0.5, 0, 0)).norm() < 1e-15);
  CHECK((closest_point_on_triangle(Vec3(1, 1, 0), a, b, c, &bc) - Vec3(0.5, 0.5, 0)).norm() < 1e-15);
  const Vec3 in = closest_point_on_triangle(Vec3(0.2, 0.3, 5), a, b, c, &bc);
  CHECK((in - Vec3(0.2, 0.3, 0)).norm() < 1e-15);
  CHECK(bc.sum() == Approx(1.0));
  // Degenerate triangle: still a finite answer.
  CHECK(closest_point_on_triangle(Vec3(1, 1, 1), a, a, a, &bc).allFinite());
}

TEST_CASE("empty meshes and non-finite queries give no point", "[mesh][closest_point]") {
  SurfaceQuery empty{TriangleMesh{}};
  CHECK(empty.closest(Vec3::Zero()).triangle == -1);
  SurfaceQuery q(make_icosphere(1));
  CHECK(q.closest(Vec3(NAN, 0, 0)).triangle == -1);
}

TEST_CASE("a refit query answers exactly as one built on the moved mesh; another topology is refused", "[mesh][closest_point]") {
  const TriangleMesh m = make_icosphere(3, 2.0, Vec3(1, 0, 0));
  SurfaceQuery q(m);
  // A stroke's worth of change: a bump pulled out of one side, twice (two refits).
  TriangleMesh moved = m;
  for (int pass = 1; pass <= 2; ++pass) {
    for (Vec3& p : moved.positions) {
      const double w = std::exp(-(p - Vec3(3, 0, 0)).squaredNorm() / 0.5);
      p += 0.6 * w * Vec3(1, 0.3 * pass, 0);
    }
    moved.normals.clear();  // computed by the refit, as by the constructor
    REQUIRE(q.refit(moved));
    CHECK(q.refits() == pass);
  }
  const SurfaceQuery built(moved);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-4, 5);
  for (int i = 0; i < 400; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const SurfacePoint a = q.closest(p), b = built.closest(p);
    CHECK(a.triangle == b.triangle);
    CHECK(a.point == b.point);
    CHECK(a.normal == b.normal);
    CHECK(a.distance == b.distance);
  }
  CHECK(q.mesh().positions == moved.positions);
  // Another topology (one triangle dropped, or another vertex count): refused, the query unchanged.
  TriangleMesh other = moved;
  other.triangles.pop_back();
  CHECK_FALSE(q.refit(other));
  const TriangleMesh finer = make_icosphere(4, 2.0, Vec3(1, 0, 0));
  CHECK_FALSE(q.refit(finer));
  CHECK(q.refits() == 2);
  CHECK(q.closest(Vec3(4, 0, 0)).point == built.closest(Vec3(4, 0, 0)).point);
  SurfaceQuery empty{TriangleMesh{}};
  CHECK_FALSE(empty.refit(m));
}

TEST_CASE("a mesh with a non-finite vertex: the closest point among its finite triangles", "[mesh][closest_point]") {
  TriangleMesh m = make_icosphere(2, 1.0);
  m.positions[0] = Vec3(NAN, 0, 0);
  m.positions[5] = Vec3(0, std::numeric_limits<double>::infinity(), 0);
  SurfaceQuery q(m);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    double best = std::numeric_limits<double>::infinity();
    for (const auto& t : m.triangles) {
      const Vec3& a = m.positions[static_cast<std::size_t>(t[0])];
      const Vec3& b = m.positions[static_cast<std::size_t>(t[1])];
      const Vec3& c = m.positions[static_cast<std::size_t>(t[2])];
      if (!a.allFinite() || !b.allFinite() || !c.allFinite()) continue;
      best = std::min(best, (closest_point_on_triangle(p, a, b, c, nullptr) - p).norm());
    }
    const SurfacePoint sp = q.closest(p);
    REQUIRE(sp.triangle >= 0);
    CHECK(sp.point.allFinite());
    CHECK(sp.distance == Approx(best).margin(1e-12));
  }
}
