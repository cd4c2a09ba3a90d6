// The dense factorisation of the Gauss-Newton steps (predict/dense_cholesky.h):
// the portable and the AVX2 + FMA builds of Eigen's LLT.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "autosculpt/predict/deformation_graph.h"
#include "predict/dense_cholesky.h"

using namespace autosculpt;
using namespace autosculpt::detail;

namespace {

// A random symmetric positive definite n x n matrix, condition ~ 1e4.
Eigen::MatrixXd spd(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd A(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) A(i, j) = g(rng);
  Eigen::MatrixXd H = A * A.transpose() / n;
  H.diagonal().array() += 1e-4;
  return H;
}

Eigen::VectorXd random_vector(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) b(i) = u(rng);
  return b;
}

}  // namespace

TEST_CASE("Auto resolves to the AVX2 build exactly where it runs", "[predict][dense]") {
  CHECK(dense_kernel_available(DenseKernel::Portable));
  CHECK(dense_kernel_available(DenseKernel::Auto));
  CHECK(resolve_dense_kernel(DenseKernel::Portable) == DenseKernel::Portable);
  const DenseKernel a = resolve_dense_kernel(DenseKernel::Auto);
  CHECK(a == (dense_kernel_available(DenseKernel::Avx2) ? DenseKernel::Avx2 : DenseKernel::Portable));
  CHECK(resolve_dense_kernel(DenseKernel::Avx2) == a);
  if (!dense_kernel_available(DenseKernel::Avx2)) WARN("no AVX2 + FMA here: both kernels run the portable build");
  CHECK(std::string(to_string(DenseKernel::Auto)) == "auto");
  CHECK(std::string(to_string(DenseKernel::Portable)) == "portable");
  CHECK(std::string(to_string(DenseKernel::Avx2)) == "avx2");
}

TEST_CASE("both kernels factor in place and solve to the precision of Eigen's LLT", "[predict][dense]") {
  for (int n : {1, 7, 96, 288, 517}) {
    const Eigen::MatrixXd H = spd(n, static_cast<unsigned>(n));
    const Eigen::VectorXd b = random_vector(n, 3u + static_cast<unsigned>(n));
    const Eigen::VectorXd ref = Eigen::LLT<Eigen::MatrixXd>(H).solve(b);
    for (DenseKernel k : {DenseKernel::Portable, DenseKernel::Avx2}) {
      INFO("n = " << n << ", kernel " << static_cast<int>(k));
      // Inside a larger matrix: a stride other than the rows, the rest untouched.
      Eigen::MatrixXd big = Eigen::MatrixXd::Constant(n + 5, n + 3, 7.0);
      big.block(2, 1, n, n) = H;
      DenseCholesky llt;
      REQUIRE(llt.compute(big.block(2, 1, n, n), k));
      CHECK(llt.kernel() == resolve_dense_kernel(k));
      const Eigen::VectorXd x = llt.solve(b);
      CHECK((H * x - b).norm() <= 1e-9 * b.norm() * (1.0 + H.norm() * x.norm() / b.norm()));
      CHECK((x - ref).norm() <= 1e-8 * ref.norm());
      // Only the lower triangle of the block was written; the upper is H's.
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < j; ++i) REQUIRE(big(2 + i, 1 + j) == H(i, j));
      CHECK((big.topRows(2).array() == 7.0).all());
      CHECK((big.bottomRows(3).array() == 7.0).all());
      CHECK((big.col(0).array() == 7.0).all());
      CHECK((big.rightCols(2).array() == 7.0).all());
      // L L^T reproduces H.
      const Eigen::MatrixXd L = big.block(2, 1, n, n).triangularView<Eigen::Lower>();
      CHECK((L * L.transpose() - H).norm() <= 1e-12 * H.norm() * n);
      if (k == DenseKernel::Portable) {
        // The portable build is Eigen's LLT itself: bitwise its answer.
        CHECK(x == ref);
      }
    }
  }
}

TEST_CASE("both kernels report a matrix that is not positive definite", "[predict][dense]") {
  for (DenseKernel k : {DenseKernel::Portable, DenseKernel::Avx2}) {
    Eigen::MatrixXd H = spd(40, 9);
    H(17, 17) = -1.0;
    DenseCholesky llt;
    CHECK_FALSE(llt.compute(H, k));
    Eigen::MatrixXd nan = spd(12, 2);
    nan(5, 3) = nan(3, 5) = std::nan("");
    CHECK_FALSE(llt.compute(nan, k));
    Eigen::MatrixXd wide(3, 4);
    wide.setIdentity();
    CHECK_FALSE(llt.compute(wide, k));
  }
}

TEST_CASE("the deformation solver reaches the same state with either kernel, deterministically",
          "[predict][dense][deformation]") {
  // Samples along a few bent strokes; point and plane targets of a twist.
  std::vector<Vec3> src;
  for (int s = 0; s < 6; ++s)
    for (int i = 0; i < 30; ++i) {
      const double t = i / 29.0;
      src.push_back(Vec3(std::cos(s + 2 * t), std::sin(s + 2 * t), 0.3 * s + t));
    }
  std::vector<PointTarget> fit;
  for (std::size_t i = 0; i < src.size(); i += 3) {
    const double a = 0.4 * src[i].z();
    const Vec3 q(std::cos(a) * src[i].x() - std::sin(a) * src[i].y(), std::sin(a) * src[i].x() + std::cos(a) * src[i].y(),
                 src[i].z());
    fit.push_back({static_cast<int>(i), q, i % 2 == 0 ? Vec3(q.x(), q.y(), 0.2) : Vec3::Zero()});
  }
  auto run = [&](DenseKernel k) {
    DeformationSolver solver;
    solver.set_source(src);
    DeformationSolveOptions o;
    o.dense_kernel = k;
    o.max_iterations = 30;
    const DeformationReport rep = solver.solve(fit, {}, o);
    for (std::size_t i = 0; i < rep.energy.size(); ++i) CHECK(rep.energy[i] <= rep.energy_before[i]);
    std::vector<Vec3> out;
    for (std::size_t i = 0; i < src.size(); ++i) out.push_back(solver.deformed_point(static_cast<int>(i)));
    return std::make_pair(rep.final_energy, out);
  };
  const auto p = run(DenseKernel::Portable), v = run(DenseKernel::Avx2);
  CHECK(std::abs(p.first - v.first) <= 1e-9 * p.first);
  double worst = 0;
  for (std::size_t i = 0; i < src.size(); ++i) worst = std::max(worst, (p.second[i] - v.second[i]).norm());
  CHECK(worst <= 1e-7);
  // Each kernel gives bitwise the same answer twice.
  for (DenseKernel k : {DenseKernel::Portable, DenseKernel::Avx2}) {
    const auto again = run(k);
    const auto& first = k == DenseKernel::Portable ? p : v;
    CHECK(again.first == first.first);
    CHECK(again.second == first.second);
  }
}
