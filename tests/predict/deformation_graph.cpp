// Ceres brings glog, whose CHECK would replace Catch's: include it first.
#include "predict/deformation_costs.h"
#undef CHECK
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "autosculpt/core/error.h"
#include "autosculpt/predict/deformation_graph.h"

using namespace autosculpt;

namespace {

// Points along a few curved strokes, like brushed samples.
std::vector<Vec3> stroke_points(unsigned seed, int strokes = 6, int per = 20) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> pts;
  for (int s = 0; s < strokes; ++s) {
    const Vec3 a(u(rng), u(rng), u(rng)), d(u(rng), u(rng), u(rng));
    for (int i = 0; i < per; ++i) {
      const double t = i / double(per - 1);
      pts.push_back(a + t * d + 0.2 * Vec3(std::sin(3 * t), std::cos(2 * t), t * t));
    }
  }
  return pts;
}

// Central-difference check of a cost function's Jacobians at `params`.
void check_jacobians(const ceres::CostFunction& f, std::vector<std::vector<double>> params) {
  const int nr = f.num_residuals();
  const auto& sizes = f.parameter_block_sizes();
  std::vector<double*> ptrs;
  for (auto& p : params) ptrs.push_back(p.data());
  std::vector<std::vector<double>> J(sizes.size());
  std::vector<double*> jptrs;
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    J[b].resize(static_cast<std::size_t>(nr * sizes[b]));
    jptrs.push_back(J[b].data());
  }
  std::vector<double> r(static_cast<std::size_t>(nr)), rp(r), rm(r);
  REQUIRE(f.Evaluate(ptrs.data(), r.data(), jptrs.data()));
  const double h = 1e-6;
  for (std::size_t b = 0; b < sizes.size(); ++b)
    for (int k = 0; k < sizes[b]; ++k) {
      const double x = params[b][static_cast<std::size_t>(k)];
      params[b][static_cast<std::size_t>(k)] = x + h;
      f.Evaluate(ptrs.data(), rp.data(), nullptr);
      params[b][static_cast<std::size_t>(k)] = x - h;
      f.Evaluate(ptrs.data(), rm.data(), nullptr);
      params[b][static_cast<std::size_t>(k)] = x;
      for (int i = 0; i < nr; ++i) {
        const double num = (rp[static_cast<std::size_t>(i)] - rm[static_cast<std::size_t>(i)]) / (2 * h);
        CHECK(J[b][static_cast<std::size_t>(i * sizes[b] + k)] == Approx(num).margin(1e-6));
      }
    }
}

}  // namespace

TEST_CASE("cost functors' analytic Jacobians match finite differences", "[predict][deformation]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  auto rnd = [&](int n) {
    std::vector<double> v(static_cast<std::size_t>(n));
    for (double& x : v) x = u(rng);
    return v;
  };
  const double sw = 1.7, phi = 0.8;
  check_jacobians(detail::RigidCost(&sw), {rnd(9)});
  check_jacobians(detail::RegCost(Vec3(0.3, -0.2, 0.5), &sw), {rnd(9), rnd(3), rnd(3)});
  // A point skinned to two nodes.
  detail::LinearPointCost lc(Vec3(0.1, 0.2, 0.3), Vec3(1, 0, -1), {0.4, 0.6}, {Vec3(0, 0, 0), Vec3(0.5, 0.1, 0)}, &sw, &phi);
  check_jacobians(lc, {rnd(9), rnd(3), rnd(9), rnd(3)});
  // The same point, point-to-plane: one residual.
  detail::LinearPointCost pc(Vec3(0.1, 0.2, 0.3), Vec3(1, 0, -1), {0.4, 0.6}, {Vec3(0, 0, 0), Vec3(0.5, 0.1, 0)}, &sw, &phi,
                             1.0, Vec3(0.6, 0.0, 0.8));
  CHECK(pc.num_residuals() == 1);
  check_jacobians(pc, {rnd(9), rnd(3), rnd(9), rnd(3)});
}

TEST_CASE("a pure rigid motion is recovered to 1e-6 relative", "[predict][deformation]") {
  const std::vector<Vec3> src = stroke_points(11);
  const Mat3 R = Eigen::AngleAxisd(0.9, Vec3(0.2, 1, 0.3).normalized()).toRotationMatrix();
  const Vec3 t(0.5, -1.2, 2.0);
  std::vector<PointTarget> fit;
  for (std::size_t i = 0; i < src.size(); ++i) fit.push_back({static_cast<int>(i), R * src[i] + t});
  DeformationSolver solver;
  solver.set_source(src);
  CHECK(solver.node_count() < src.size());
  // From the identity (no pre-alignment) a 0.9 rad turn takes more steps
  // than the per-update budget: allow them, the solve stops when converged.
  DeformationSolveOptions o;
  o.max_iterations = 40;
  const DeformationReport rep = solver.solve(fit, {}, o);
  CHECK(rep.converged);
  INFO("steps " << rep.iterations << ", final energy " << rep.final_energy);
  double diag = 0;
  for (const Vec3& a : src)
    for (const Vec3& b : src) diag = std::max(diag, (a - b).norm());
  for (std::size_t i = 0; i < src.size(); ++i)
    CHECK((solver.deformed_point(static_cast<int>(i)) - (R * src[i] + t)).norm() < 1e-6 * diag);
  // Points that were not constrained follow the same motion.
  const Vec3 probe = src[5] + Vec3(0.01, 0.02, -0.01);
  CHECK((solver.deform(probe) - (R * probe + t)).norm() < 1e-5 * diag);
  CHECK(rep.iterations > 0);
}

namespace {

// A bend: only a third of the points constrained, a few targets wrong.
std::vector<PointTarget> bend_targets(const std::vector<Vec3>& src, bool outliers) {
  std::vector<PointTarget> fit;
  for (std::size_t i = 0; i < src.size(); i += 3) {
    const Vec3& p = src[i];
    const double a = 0.6 * p.x();
    Vec3 t(std::sin(a) + p.x() * 0.2, p.y() + 0.3 * p.x() * p.x(), p.z());
    if (outliers && i % 27 == 0) t += Vec3(0.8, -0.5, 0.4);
    fit.push_back({static_cast<int>(i), t});
  }
  return fit;
}

}  // namespace

TEST_CASE("every accepted step lowers the energy, at both schedules and both backends", "[predict][deformation]") {
  const std::vector<Vec3> src = stroke_points(5);
  const std::vector<PointTarget> fit = bend_targets(src, true);
  for (WeightSchedule sched : {WeightSchedule::PerStep, WeightSchedule::WhenFlat}) {
    for (DeformationBackend backend : {DeformationBackend::GaussNewton, DeformationBackend::Ceres}) {
      DeformationSolver solver;
      solver.set_source(src);
      DeformationSolveOptions o;
      o.schedule = sched;
      o.backend = backend;
      o.max_iterations = sched == WeightSchedule::WhenFlat ? 60 : 12;
      const DeformationReport rep = solver.solve(fit, {}, o);
      REQUIRE(rep.energy.size() >= 2);
      REQUIRE(rep.energy.size() == rep.energy_before.size());
      if (backend == DeformationBackend::GaussNewton) {
        // Within a step the weights and confidences are fixed: never up.
        for (std::size_t i = 0; i < rep.energy.size(); ++i) CHECK(rep.energy[i] <= rep.energy_before[i]);
      }
      for (double phi : solver.confidences()) {
        CHECK(phi >= 0.0);
        CHECK(phi <= 1.0);
      }
      for (std::size_t i = 0; i < src.size(); ++i) CHECK(solver.deformed_point(static_cast<int>(i)).allFinite());
    }
  }
}

namespace {

// The bend's targets as point-to-plane terms: per target, the plane through
// it perpendicular to `normal_of(point)`.
template <class F>
std::vector<PointTarget> as_planes(const std::vector<PointTarget>& fit, const std::vector<Vec3>& src, F normal_of) {
  std::vector<PointTarget> out;
  for (const PointTarget& t : fit) out.push_back({t.point, t.target, normal_of(src[static_cast<std::size_t>(t.point)])});
  return out;
}

// Fixed weights (the paper's final ones), run to convergence.
DeformationSolveOptions converged_fixed_weights() {
  DeformationSolveOptions o;
  o.weights = {0.9765625, 0.78125, 10.0, 0.78125 * 8, 10.0};
  o.weight_decay = 1.0;
  o.min_weight = 0.0;
  o.relative_tolerance = 1e-12;
  o.convergence_tolerance = 1e-12;
  o.max_iterations = 200;
  o.max_fitness_per_node = 0;
  return o;
}

// Gauss-Newton and Ceres, both to convergence at fixed weights, reach the same
// energy (1e-6 relative), every accepted Gauss-Newton step lowers it, and
// both are a minimum (the identity start is far worse).
void check_gauss_newton_equals_ceres(const std::vector<Vec3>& src, const std::vector<PointTarget>& fit) {
  DeformationSolveOptions o = converged_fixed_weights();
  DeformationSolver gn, cs;
  gn.set_source(src);
  cs.set_source(src);
  o.backend = DeformationBackend::GaussNewton;
  const DeformationReport rg = gn.solve(fit, {}, o);
  for (std::size_t i = 0; i < rg.energy.size(); ++i) CHECK(rg.energy[i] <= rg.energy_before[i]);
  o.backend = DeformationBackend::Ceres;
  cs.solve(fit, {}, o);
  const double eg = gn.energy(fit, {}, o.weights), ec = cs.energy(fit, {}, o.weights);
  INFO("Gauss-Newton " << eg << ", Ceres " << ec);
  CHECK(std::abs(eg - ec) <= 1e-6 * ec);
  DeformationSolver id;
  id.set_source(src);
  CHECK(id.energy(fit, {}, o.weights) > 2 * eg);
}

}  // namespace

TEST_CASE("Gauss-Newton and Ceres reach the same energy on the same problem", "[predict][deformation]") {
  const std::vector<Vec3> src = stroke_points(7);
  check_gauss_newton_equals_ceres(src, bend_targets(src, false));
}

TEST_CASE("a pre-alignment is written into the nodes exactly", "[predict][deformation]") {
  const std::vector<Vec3> src = stroke_points(4);
  DeformationSolver solver;
  solver.set_source(src);
  Eigen::Affine3d M = Eigen::Affine3d::Identity();
  M.linear() = 1.7 * Eigen::AngleAxisd(2.1, Vec3(1, -2, 0.5).normalized()).toRotationMatrix();
  M.translation() = Vec3(3, -1, 2);
  solver.set_similarity(M);
  for (std::size_t i = 0; i < src.size(); ++i)
    CHECK((solver.deformed_point(static_cast<int>(i)) - M * src[i]).norm() < 1e-12 * 10);
  CHECK((solver.point_jacobian(3) - M.linear()).norm() < 1e-12 * 10);
}

TEST_CASE("points appended to a graph keep the state and grow it only where needed", "[predict][deformation]") {
  const std::vector<Vec3> all = stroke_points(12, 8, 20);
  const std::vector<Vec3> first(all.begin(), all.begin() + 60), more(all.begin() + 60, all.end());
  DeformationGraphOptions g;
  g.max_nodes = 40;
  DeformationSolver solver;
  solver.set_source(first, g);
  const std::size_t nodes = solver.node_count();
  Eigen::Affine3d M = Eigen::Affine3d::Identity();
  M.linear() = 0.8 * Eigen::AngleAxisd(0.6, Vec3(0, 1, 1).normalized()).toRotationMatrix();
  M.translation() = Vec3(-2, 1, 0.5);
  solver.set_similarity(M);
  REQUIRE(solver.add_points(more));
  CHECK(solver.point_count() == all.size());
  CHECK(solver.node_count() > nodes);
  // The new nodes start at the current (here affine) deformation: every point,
  // old or new, is still moved by M.
  for (std::size_t i = 0; i < all.size(); ++i)
    CHECK((solver.deformed_point(static_cast<int>(i)) - M * all[i]).norm() < 1e-9);
  // Appending points already covered by nodes adds no node.
  const std::size_t n2 = solver.node_count();
  REQUIRE(solver.add_points({all[3], all[70]}));
  CHECK(solver.node_count() == n2);
  // A far-away cloud would outgrow the budget: refused, nothing changed.
  std::vector<Vec3> far;
  for (int i = 0; i < 400; ++i) far.push_back(Vec3(100 + i, 50, 0));
  CHECK_FALSE(solver.add_points(far));
  CHECK(solver.point_count() == all.size() + 2);
  CHECK_THROWS_AS(solver.add_points({Vec3(NAN, 0, 0)}), Error);
}

TEST_CASE("a scaled scene gives the scaled deformation", "[predict][deformation]") {
  const std::vector<Vec3> src = stroke_points(9);
  std::vector<PointTarget> fit;
  for (std::size_t i = 0; i < src.size(); i += 2) {
    const Vec3& p = src[i];
    fit.push_back({static_cast<int>(i), p + Vec3(0.3 * p.y(), 0.1, 0.2 * p.x() * p.x())});
  }
  const double k = 1000.0;
  std::vector<Vec3> src_k;
  for (const Vec3& p : src) src_k.push_back(k * p);
  std::vector<PointTarget> fit_k = fit;
  for (PointTarget& t : fit_k) t.target *= k;
  DeformationSolver a, b;
  a.set_source(src);
  b.set_source(src_k);
  a.solve(fit, {});
  b.solve(fit_k, {});
  for (std::size_t i = 0; i < src.size(); ++i) {
    const Vec3 pa = a.deformed_point(static_cast<int>(i)) * k;
    const Vec3 pb = b.deformed_point(static_cast<int>(i));
    CHECK((pa - pb).norm() <= 1e-6 * k);
  }
}

TEST_CASE("degenerate inputs do not break the solver", "[predict][deformation]") {
  DeformationSolver s;
  s.set_source({});
  CHECK(s.solve({}, {}).converged);
  s.set_source({Vec3(1, 2, 3)});
  s.solve({{0, Vec3(2, 2, 3)}}, {});
  CHECK(s.deformed_point(0).allFinite());
  CHECK((s.deformed_point(0) - Vec3(2, 2, 3)).norm() < 1e-3);
  // Identical points and out-of-range or non-finite targets.
  s.set_source({Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0)});
  s.solve({{5, Vec3(1, 1, 1)}, {0, Vec3(NAN, 0, 0)}, {1, Vec3(1, 0, 0)}}, {});
  for (int i = 0; i < 3; ++i) CHECK(s.deformed_point(i).allFinite());
}


TEST_CASE("a point target and three plane targets through it along orthonormal normals are the same term",
          "[predict][deformation]") {
  // The plane terms take the solver's full 12n system (coordinates coupled),
  // the point terms its per-coordinate one: both must reach the same minimum.
  const std::vector<Vec3> src = stroke_points(9);
  const std::vector<PointTarget> fit = bend_targets(src, true);
  const Mat3 Q = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  std::vector<PointTarget> planes;
  for (const PointTarget& t : fit)
    for (int k = 0; k < 3; ++k) planes.push_back({t.point, t.target, 2.5 * Q.col(k)});  // any length
  DeformationSolveOptions o = converged_fixed_weights();
  o.weights.eta = 1e6;  // confidences pinned near 1: three plane confidences act as one
  o.max_iterations = 40;
  DeformationSolver a, b;
  a.set_source(src);
  b.set_source(src);
  a.solve(fit, {}, o);
  b.solve(planes, {}, o);
  double diag = 0;
  for (const Vec3& p : src) diag = std::max(diag, p.norm());
  for (std::size_t i = 0; i < src.size(); ++i)
    CHECK((a.deformed_point(static_cast<int>(i)) - b.deformed_point(static_cast<int>(i))).norm() < 1e-6 * diag);
}

TEST_CASE("plane targets let points slide along the plane and hold them on it", "[predict][deformation]") {
  // Every target is the point moved by (3, -2, 0.5), but only along z (its
  // plane's normal): the solution lifts the points by 0.5 and leaves x and y
  // where they were (nothing pulls sideways).
  const std::vector<Vec3> src = stroke_points(4);
  const Vec3 move(3.0, -2.0, 0.5);
  std::vector<PointTarget> fit;
  for (std::size_t i = 0; i < src.size(); i += 2) fit.push_back({static_cast<int>(i), src[i] + move, Vec3(0, 0, 7)});
  DeformationSolveOptions o;
  o.max_iterations = 40;
  DeformationSolver solver;
  solver.set_source(src);
  const DeformationReport rep = solver.solve(fit, {}, o);
  for (std::size_t i = 0; i < rep.energy.size(); ++i) CHECK(rep.energy[i] <= rep.energy_before[i]);
  for (std::size_t i = 0; i < src.size(); ++i) {
    const Vec3 q = solver.deformed_point(static_cast<int>(i));
    CHECK((q - (src[i] + Vec3(0, 0, 0.5))).norm() < 1e-6);
  }
}

TEST_CASE("Gauss-Newton and Ceres reach the same energy with plane targets", "[predict][deformation]") {
  const std::vector<Vec3> src = stroke_points(7);
  std::vector<PointTarget> fit = bend_targets(src, false);
  const std::vector<PointTarget> planes =
      as_planes(bend_targets(src, true), src, [](const Vec3& p) { return Vec3(p.x(), 1.0, -0.5 * p.z()); });
  fit.insert(fit.end(), planes.begin(), planes.end());
  check_gauss_newton_equals_ceres(src, fit);
}

TEST_CASE("a non-finite plane normal makes its target invalid", "[predict][deformation]") {
  const std::vector<Vec3> src = stroke_points(2);
  std::vector<PointTarget> fit = bend_targets(src, false);
  DeformationSolver a, b;
  a.set_source(src);
  b.set_source(src);
  a.solve(fit, {}, {});
  std::vector<PointTarget> bad = fit;
  bad.push_back({0, Vec3(5, 5, 5), Vec3(std::nan(""), 0, 1)});
  bad.push_back({1, Vec3(-5, 5, 5), Vec3(0, std::numeric_limits<double>::infinity(), 0)});
  b.solve(bad, {}, {});
  for (std::size_t i = 0; i < src.size(); ++i) {
    CHECK(b.deformed_point(static_cast<int>(i)).allFinite());
    CHECK((a.deformed_point(static_cast<int>(i)) - b.deformed_point(static_cast<int>(i))).norm() < 1e-12);
  }
}
