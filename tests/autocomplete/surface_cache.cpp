// Tests of src/autocomplete/surface_cache.h (internal): one query per mesh,
// kept; the tree of a replaced mesh refitted to its successor, with the
// queries a fresh build gives.
#include <catch2/catch.hpp>

#include "autocomplete/surface_cache.h"
#include "autosculpt/mesh/icosphere.h"

using namespace autosculpt;

namespace {

std::shared_ptr<const TriangleMesh> moved(const TriangleMesh& m, double amount) {
  TriangleMesh out = m;
  for (Vec3& p : out.positions) p *= 1.0 + amount * p.z();
  out.normals.clear();
  out.compute_vertex_normals();
  return std::make_shared<const TriangleMesh>(std::move(out));
}

}  // namespace

TEST_CASE("surface cache: kept per mesh, a replaced mesh's tree refitted to its successor", "[autocomplete][surface_cache]") {
  detail::SurfaceCache cache;
  auto a = std::make_shared<const TriangleMesh>(make_icosphere(3));
  const SurfaceQuery* qa = cache.get(a);
  REQUIRE(qa);
  CHECK(cache.get(a) == qa);  // kept
  CHECK(cache.get(nullptr) == nullptr);
  CHECK(cache.get(std::make_shared<const TriangleMesh>()) == nullptr);

  // While the first mesh is still held (another frame shows it), a second
  // mesh gets a query of its own and the first keeps its own.
  auto b = moved(*a, 0.2);
  const SurfaceQuery* qb = cache.get(b);
  REQUIRE(qb);
  CHECK(qb != qa);
  CHECK(cache.get(a) == qa);
  CHECK(qa->refits() == 0);

  // The first mesh let go (replaced by a sculpted copy): its tree is reused
  // for the successor, refitted, and answers as a fresh build does.
  a.reset();
  auto c = moved(*b, 0.1);
  const SurfaceQuery* qc = cache.get(c);
  CHECK(qc == qa);
  CHECK(qc->refits() == 1);
  const SurfaceQuery fresh(*c);
  for (const Vec3& p : {Vec3(2, 0.3, 0.1), Vec3(-0.2, 1.5, 0.9), Vec3(0.1, -0.2, -3.0), Vec3(0, 0, 0.05)}) {
    const SurfacePoint x = qc->closest(p), y = fresh.closest(p);
    CHECK(x.distance == Approx(y.distance).epsilon(1e-12));
    CHECK((x.point - y.point).norm() < 1e-12);
  }
  CHECK(cache.get(b) == qb);  // untouched

  // Another topology is never refitted onto: a query of its own.
  b.reset();
  auto d = std::make_shared<const TriangleMesh>(make_icosphere(2));
  const SurfaceQuery* qd = cache.get(d);
  REQUIRE(qd);
  CHECK(qd != qb);
  CHECK(qd != qc);
  CHECK(qd->mesh().triangles.size() == d->triangles.size());
}
