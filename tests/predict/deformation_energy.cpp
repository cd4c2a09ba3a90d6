// Tests of autosculpt/predict/deformation_energy.h: the energy terms'
// values on the header's examples, the skinning weights' invariants, and the
// solver's analytic Jacobians (deformation_costs.h) against the derivatives
// of the templates (Ceres' Jet).
// Ceres brings glog, whose CHECK would replace Catch's: include it first.
#include "predict/deformation_costs.h"

#include <catch2/catch.hpp>

#include <random>

#include "autosculpt/predict/deformation_energy.h"

using namespace autosculpt;

TEST_CASE("skinning weights (Eq. 4): the header's example, positive, summing to 1, nearest heaviest",
          "[predict][energy]") {
  const std::vector<double> w = skinning_weights({0.0, 1.0, 2.0}, 2);
  REQUIRE(w.size() == 2);
  CHECK(w[0] == Approx(2.0 / 3.0));
  CHECK(w[1] == Approx(1.0 / 3.0));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 5.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> d(6);
    for (double& x : d) x = u(rng);
    std::sort(d.begin(), d.end());
    for (int ell = 1; ell <= 5; ++ell) {
      const std::vector<double> v = skinning_weights(d, ell);
      REQUIRE(static_cast<int>(v.size()) == ell);
      double sum = 0;
      for (std::size_t i = 0; i < v.size(); ++i) {
        CHECK(v[i] >= 0.0);
        if (i > 0) CHECK(v[i] <= v[i - 1] + 1e-15);
        sum += v[i];
      }
      CHECK(sum == Approx(1.0));
    }
  }
  CHECK(skinning_weights({}, 4).empty());
  // Every node as far as the (ell+1)-th: equal weights, not 0/0.
  const std::vector<double> eq = skinning_weights({1.0, 1.0, 1.0}, 2);
  CHECK(eq[0] == Approx(0.5));
  CHECK(eq[1] == Approx(0.5));
}

TEST_CASE("rigid and regulariser terms: the header's examples", "[predict][energy]") {
  double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, r[6];
  RigidTerm{2.0}(I, r);
  for (double x : r) CHECK(x == 0.0);
  double A2[9] = {2, 0, 0, 0, 2, 0, 0, 0, 2};
  RigidTerm{2.0}(A2, r);
  CHECK(r[3] == Approx(-6.0));
  CHECK(r[0] == 0.0);
  double di[3] = {0.3, -1, 2}, rr[3];
  RegTerm{Vec3(1, 2, 3), 1.0}(I, di, di, rr);
  for (double x : rr) CHECK(x == Approx(0.0));
  RegTerm{Vec3(1, 2, 3), 1.0}(A2, di, di, rr);  // (2I - I) d = d
  CHECK(Vec3(rr[0], rr[1], rr[2]).isApprox(Vec3(1, 2, 3)));
  double phi = 0.5, rc;
  ConfTerm{2.0}(&phi, &rc);
  CHECK(rc == Approx(1.5));
}

TEST_CASE("PointTerm at the identity deformation is the point's offset to its target", "[predict][energy]") {
  PointTerm t;
  t.p = Vec3(1, 2, 3);
  t.target = Vec3(1, 2, 4);
  t.w = {0.25, 0.75};
  t.g = {Vec3(0, 0, 0), Vec3(5, 5, 5)};
  t.sqrt_weight = 2.0;
  t.phi = 0.5;
  const double A[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, d[3] = {0, 0, 0};
  const double* blocks[4] = {A, d, A, d};
  double r[3];
  REQUIRE(t(blocks, r));
  CHECK(Vec3(r[0], r[1], r[2]).isApprox(Vec3(0, 0, -1)));  // 2 * 0.5 * (p - t)
  // A translation of every node moves rho(p) by it (the weights sum to 1).
  const double shift[3] = {0, 0, 1};
  const double* moved[4] = {A, shift, A, shift};
  REQUIRE(t(moved, r));
  CHECK(Vec3(r[0], r[1], r[2]).norm() < 1e-12);
}

TEST_CASE("the solver's analytic Jacobians equal the templates' derivatives", "[predict][energy]") {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  double A[9], di[3], dj[3];
  for (double& x : A) x = n(rng);
  for (double& x : di) x = n(rng);
  for (double& x : dj) x = n(rng);
  const double sw = 1.7;
  {
    detail::RigidCost analytic(&sw);
    double r[6], J[6 * 9];
    double* jac[1] = {J};
    const double* params[1] = {A};
    REQUIRE(analytic.Evaluate(params, r, jac));
    ceres::AutoDiffCostFunction<RigidTerm, 6, 9> autodiff(new RigidTerm{sw});
    double r2[6], J2[6 * 9];
    double* jac2[1] = {J2};
    REQUIRE(autodiff.Evaluate(params, r2, jac2));
    for (int k = 0; k < 6; ++k) CHECK(r[k] == Approx(r2[k]));
    for (int k = 0; k < 54; ++k) CHECK(J[k] == Approx(J2[k]).margin(1e-12));
  }
  {
    const Vec3 d(0.5, -2, 1);
    detail::RegCost analytic(d, &sw);
    double r[3], Ja[27], Jb[9], Jc[9];
    double* jac[3] = {Ja, Jb, Jc};
    const double* params[3] = {A, di, dj};
    REQUIRE(analytic.Evaluate(params, r, jac));
    ceres::AutoDiffCostFunction<RegTerm, 3, 9, 3, 3> autodiff(new RegTerm{d, sw});
    double r2[3], Ja2[27], Jb2[9], Jc2[9];
    double* jac2[3] = {Ja2, Jb2, Jc2};
    REQUIRE(autodiff.Evaluate(params, r2, jac2));
    for (int k = 0; k < 3; ++k) CHECK(r[k] == Approx(r2[k]));
    for (int k = 0; k < 27; ++k) CHECK(Ja[k] == Approx(Ja2[k]).margin(1e-12));
    for (int k = 0; k < 9; ++k) CHECK(Jb[k] == Approx(Jb2[k]).margin(1e-12));
    for (int k = 0; k < 9; ++k) CHECK(Jc[k] == Approx(Jc2[k]).margin(1e-12));
  }
}
