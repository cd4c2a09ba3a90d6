// Tests of include/autosculpt/sculpt/sculpt_mesh.h: invariants of the corner
// table, octree queries against brute force, local refresh, topology
// operations, compaction, undo and dirty ranges.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <set>

#include "autosculpt/core/error.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/sculpt/mesh_measures.h"
#include "autosculpt/sculpt/sculpt_mesh.h"

using namespace autosculpt;

namespace {
TriangleMesh two_tetrahedra_sharing_a_vertex() {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  auto tet = [&](int a, int b, int c, int d) {
    m.triangles.push_back({a, c, b});
    m.triangles.push_back({a, b, d});
    m.triangles.push_back({a, d, c});
    m.triangles.push_back({b, c, d});
  };
  tet(0, 1, 2, 3);
  tet(0, 4, 5, 6);
  return m;
}

TriangleMesh grid(int n) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.positions.push_back({double(i) / n, double(j) / n, 0.0});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  return m;
}
}  // namespace

TEST_CASE("sculpt mesh: an icosphere round-trips and satisfies every invariant", "[sculpt_mesh]") {
  const TriangleMesh ico = make_icosphere(3);
  SculptMesh m(ico);
  CHECK(m.check_invariants().empty());
  CHECK(m.vertex_count() == static_cast<int>(ico.vertex_count()));
  CHECK(m.triangle_count() == static_cast<int>(ico.triangle_count()));
  CHECK(m.to_triangle_mesh() == ico);
  for (int v = 0; v < m.vertex_count(); ++v) {
    CHECK_FALSE(m.is_boundary_vertex(v));
    CHECK(m.normal(v).dot(m.position(v).normalized()) > 0.99);
  }
}

TEST_CASE("sculpt mesh: non-manifold vertices are split, open meshes have boundaries", "[sculpt_mesh]") {
  SculptMesh m(two_tetrahedra_sharing_a_vertex());
  CHECK(m.check_invariants().empty());
  CHECK(m.vertex_count() == 8);
  const TriangleMesh out = m.to_triangle_mesh();
  CHECK(topology_report(out).manifold_watertight());
  CHECK(out.positions[7] == out.positions[0]);

  SculptMesh g(grid(4));
  CHECK(g.check_invariants().empty());
  CHECK(g.is_boundary_vertex(0));
  CHECK_FALSE(g.is_boundary_vertex(6));
  CHECK(g.to_triangle_mesh() == [] { auto m = grid(4); m.compute_vertex_normals(); return m; }());
}

TEST_CASE("sculpt mesh: bad input throws, degenerate triangles are dropped", "[sculpt_mesh]") {
  TriangleMesh bad = make_icosphere(1);
  bad.positions[3].x() = std::nan("");
  CHECK_THROWS_AS(SculptMesh(bad), Error);
  TriangleMesh out_of_range = make_icosphere(1);
  out_of_range.triangles[0][1] = 999;
  CHECK_THROWS_AS(SculptMesh(out_of_range), Error);
  TriangleMesh degen = make_icosphere(1);
  degen.triangles.push_back({1, 1, 2});
  SculptMesh d(degen);
  CHECK(d.triangle_count() == static_cast<int>(degen.triangle_count()) - 1);
  CHECK(d.check_invariants().empty());
  SculptMesh empty{TriangleMesh{}};
  CHECK(empty.check_invariants().empty());
  CHECK_FALSE(empty.pick(Vec3(0, 0, 5), Vec3(0, 0, -1)).has_value());
}

TEST_CASE("sculpt mesh: radius queries and ray picks agree with brute force", "[sculpt_mesh]") {
  SculptMesh m(make_icosphere(4));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int i = 0; i < 50; ++i) {
    const Vec3 c(u(rng), u(rng), u(rng));
    const double r = 0.05 + 0.3 * std::abs(u(rng));
    std::vector<int> got;
    m.vertices_within(c, r, got);
    std::sort(got.begin(), got.end());
    std::vector<int> want;
    for (int v = 0; v < m.vertex_count(); ++v)
      if ((m.position(v) - c).norm() <= r) want.push_back(v);
    CHECK(got == want);
  }
  for (int i = 0; i < 50; ++i) {
    const Vec3 dir = Vec3(u(rng), u(rng), u(rng)).normalized();
    const Vec3 origin = -3.0 * dir;
    auto hit = m.pick(origin, dir);
    REQUIRE(hit.has_value());
    CHECK(hit->t == Approx(2.0).margin(0.01));
    CHECK(hit->point.norm() == Approx(1.0).margin(0.01));
    // brute force over every triangle gives the same nearest triangle distance
    double best = 1e300;
    for (int t = 0; t < m.triangle_count(); ++t) {
      const auto tri = m.triangle(t);
      const Vec3 p0 = m.position(tri[0]), e1 = m.position(tri[1]) - p0, e2 = m.position(tri[2]) - p0;
      const Vec3 pv = dir.cross(e2);
      const double det = e1.dot(pv);
      if (det == 0) continue;
      const Vec3 tv = origin - p0;
      const double uu = tv.dot(pv) / det;
      const Vec3 qv = tv.cross(e1);
      const double vv = dir.dot(qv) / det;
      const double tt = e2.dot(qv) / det;
      if (uu >= 0 && vv >= 0 && uu + vv <= 1 && tt >= 0) best = std::min(best, tt);
    }
    CHECK(hit->t == Approx(best).epsilon(1e-12));
  }
  CHECK_FALSE(m.pick(Vec3(5, 5, 5), Vec3(1, 0, 0)).has_value());
  CHECK_FALSE(m.pick(Vec3(0, 0, 5), Vec3(0, 0, 0)).has_value());
}

TEST_CASE("sculpt mesh: moving vertices refreshes normals and octree locally", "[sculpt_mesh]") {
  SculptMesh m(make_icosphere(4));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int round = 0; round < 20; ++round) {
    std::vector<int> vs;
    m.vertices_within(m.position(round * 37 % m.vertex_count()), 0.3, vs);
    for (int v : vs) m.set_position(v, m.position(v) + Vec3(u(rng), u(rng), u(rng)));
    m.refresh();
    REQUIRE(m.check_invariants().empty());
  }
  // a far move leaves the root cell and rebuilds the octree
  const int before = m.octree_rebuild_count();
  m.set_position(0, Vec3(50, 0, 0));
  m.refresh();
  CHECK(m.octree_rebuild_count() == before + 1);
  CHECK(m.check_invariants().empty());
  std::vector<int> near;
  m.vertices_within(Vec3(50, 0, 0), 1e-9, near);
  CHECK(near == std::vector<int>{0});
}

TEST_CASE("sculpt mesh: random splits, collapses and flips keep a closed manifold", "[sculpt_mesh]") {
  SculptMesh m(make_icosphere(2));
  std::mt19937 rng(11);
  int splits = 0, collapses = 0, flips = 0;
  for (int i = 0; i < 3000; ++i) {
    const int c = static_cast<int>(rng() % (3u * static_cast<unsigned>(m.triangle_count())));
    const int kind = static_cast<int>(rng() % 3);
    if (m.triangle_deleted(c / 3)) continue;
    const Vec3 a = m.position(m.corner_vertex(SculptMesh::next(c)));
    const Vec3 b = m.position(m.corner_vertex(SculptMesh::prev(c)));
    if (kind == 0 && m.triangle_count() < 3000) splits += m.split_edge(c, 0.5 * (a + b)) >= 0;
    else if (kind == 1 && m.triangle_count() > 40) collapses += m.collapse_edge(c, 0.5 * (a + b));
    else flips += m.flip_edge(c);
    if (i % 50 == 0) {
      m.compact();
      REQUIRE(m.check_invariants().empty());
    }
  }
  m.compact();
  REQUIRE(m.check_invariants().empty());
  const TopologyReport r = topology_report(m.to_triangle_mesh());
  INFO(r.summary());
  CHECK(r.manifold_watertight());
  CHECK(r.euler() == 2);
  CHECK(splits > 100);
  CHECK(collapses > 100);
  CHECK(flips > 100);
}

TEST_CASE("sculpt mesh: undo restores the exact mesh after edits and topology changes", "[sculpt_mesh]") {
  SculptMesh m(make_icosphere(3));
  const TriangleMesh before = m.to_triangle_mesh();
  const std::vector<Vec3> normals_before = m.normals();
  m.begin_change();
  std::mt19937 rng(5);
  for (int i = 0; i < 400; ++i) {
    const int c = static_cast<int>(rng() % (3u * static_cast<unsigned>(m.triangle_count())));
    if (m.triangle_deleted(c / 3)) continue;
    const Vec3 a = m.position(m.corner_vertex(SculptMesh::next(c)));
    const Vec3 b = m.position(m.corner_vertex(SculptMesh::prev(c)));
    switch (rng() % 4) {
      case 0: m.split_edge(c, 0.5 * (a + b)); break;
      case 1: m.collapse_edge(c, 0.5 * (a + b)); break;
      case 2: m.flip_edge(c); break;
      default: m.set_position(m.corner_vertex(c), 1.1 * m.position(m.corner_vertex(c))); break;
    }
    if (i % 97 == 0) m.compact();
  }
  m.compact();
  const MeshChange change = m.end_change();
  CHECK(m.to_triangle_mesh() != before);
  m.undo(change);
  REQUIRE(m.check_invariants() == "");
  CHECK(m.to_triangle_mesh() == before);
  CHECK(m.normals() == normals_before);
}

TEST_CASE("sculpt mesh: dirty ranges report exactly what changed", "[sculpt_mesh]") {
  SculptMesh m(make_icosphere(3));
  DirtyRanges first = m.take_dirty();
  CHECK(first.counts_changed);
  CHECK(m.take_dirty().empty());
  m.set_position(100, m.position(100) * 1.01);
  m.refresh();
  DirtyRanges d = m.take_dirty();
  CHECK_FALSE(d.counts_changed);
  REQUIRE_FALSE(d.vertices.empty());
  bool covers = false;
  for (auto [b, e] : d.vertices) covers = covers || (b <= 100 && 100 < e);
  CHECK(covers);
  CHECK(d.triangles.empty());  // only positions and normals moved
  m.split_edge(0, 0.5 * (m.position(m.corner_vertex(1)) + m.position(m.corner_vertex(2))));
  m.refresh();
  d = m.take_dirty();
  CHECK(d.counts_changed);
  CHECK_FALSE(d.triangles.empty());
}

TEST_CASE("sculpt mesh: memory stays under 150 bytes per triangle", "[sculpt_mesh]") {
  SculptMesh m(make_icosphere(6));
  const double per = static_cast<double>(m.memory_bytes()) / m.triangle_count();
  INFO("bytes per triangle " << per);
  CHECK(per < 150.0);
}

TEST_CASE("sculpt mesh: a ray into a closed mesh always hits it in any pose", "[sculpt_mesh]") {
  // A watertight mesh has no gaps: a ray from outside through its centre must
  // hit, also when it crosses an edge or a vertex exactly or an octree cell is
  // flat. Rotated copies put triangles edge-on to the axes and the cells.
  const TriangleMesh base = make_icosphere(3);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int misses = 0, rays = 0;
  for (int pose = 0; pose < 24; ++pose) {
    const double angle = pose == 0 ? 0.9 : 3.0 * u(rng);
    const Vec3 axis = pose == 0 ? Vec3(0, 0, 1) : Vec3(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    TriangleMesh moved = base;
    for (auto& p : moved.positions) p = R * p;
    const SculptMesh m(moved);
    const Vec3 c = m.centroid();
    const double diag = m.bounds().diagonal().norm();
    std::vector<Vec3> dirs = {(R * Vec3(1, 0, -0.1)).normalized()};
    for (int v = 0; v < m.vertex_count(); v += 7) dirs.push_back((m.position(v) - c).normalized());
    for (int i = 0; i < 40; ++i) dirs.push_back(Vec3(u(rng), u(rng), u(rng)).normalized());
    for (const Vec3& d : dirs) {
      ++rays;
      if (!m.pick(c + 10.0 * diag * d, -d).has_value()) ++misses;
      if (!m.pick(c, d).has_value()) ++misses;  // from inside
    }
  }
  CHECK(rays > 1000);
  CHECK(misses == 0);
}
