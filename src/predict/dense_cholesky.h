#pragma once
// DenseCholesky: the dense factorisation of the Gauss-Newton steps' normal
// matrix (DeformationSolver), by Eigen's LLT compiled for the baseline
// instruction set, or the same LLT compiled for AVX2 + FMA
// (dense_cholesky_avx2.cpp) when the processor has them. Internal to src/.
#include <Eigen/Core>

#include "autosculpt/predict/deformation_graph.h"

namespace autosculpt::detail {

/// True when `kernel` runs as asked here (Avx2: compiled in and the processor
/// and OS support AVX2 and FMA; Auto and Portable: always).
bool dense_kernel_available(DenseKernel kernel);

/// In-place Cholesky factorisation of a symmetric positive definite matrix:
/// reads the lower triangle of `H` and overwrites it with L (H = L L^T); the
/// upper triangle is left as it was. `H` must outlive the solves.
class DenseCholesky {
public:
  /// False when `H` is not numerically positive definite (then solve() must not be called).
  bool compute(Eigen::Ref<Eigen::MatrixXd> H, DenseKernel kernel = DenseKernel::Auto);
  /// x with H x = b.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  DenseKernel kernel() const { return kernel_; }

private:
  double* data_ = nullptr;
  Eigen::Index n_ = 0, stride_ = 0;
  DenseKernel kernel_ = DenseKernel::Portable;
};

// The AVX2 + FMA build (dense_cholesky_avx2.cpp); raw column-major storage
// only, so no Eigen type crosses between the two instruction sets.
bool llt_lower_avx2(double* a, long n, long stride);
void llt_solve_avx2(const double* l, long n, long stride, double* b);
bool llt_avx2_compiled();

}  // namespace autosculpt::detail
