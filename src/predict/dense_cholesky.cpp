#include "predict/dense_cholesky.h"

#include <Eigen/Cholesky>

namespace autosculpt::detail {

namespace {

bool cpu_has_avx2_fma() {
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
  // libgcc's checks include the OS saving the AVX state (XCR0).
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
#else
  return false;
#endif
}

}  // namespace

bool dense_kernel_available(DenseKernel kernel) {
  if (kernel != DenseKernel::Avx2) return true;
  return llt_avx2_compiled() && cpu_has_avx2_fma();
}

bool DenseCholesky::compute(Eigen::Ref<Eigen::MatrixXd> H, DenseKernel kernel) {
  data_ = H.data();
  n_ = H.rows();
  stride_ = H.outerStride();
  kernel_ = resolve_dense_kernel(kernel);
  if (H.rows() != H.cols()) return false;
  if (kernel_ == DenseKernel::Avx2) {
    if (!llt_lower_avx2(data_, static_cast<long>(n_), static_cast<long>(stride_))) return false;
  } else {
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(H);  // in place: H's lower triangle becomes L
    if (llt.info() != Eigen::Success) return false;
  }
  // LLT tests the pivots' sign only: a NaN entry passes it and reaches the diagonal.
  return H.diagonal().allFinite();
}

Eigen::VectorXd DenseCholesky::solve(const Eigen::VectorXd& b) const {
  Eigen::VectorXd x = b;
  if (kernel_ == DenseKernel::Avx2) {
    llt_solve_avx2(data_, static_cast<long>(n_), static_cast<long>(stride_), x.data());
    return x;
  }
  const Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> L(data_, n_, n_, Eigen::OuterStride<>(stride_));
  L.triangularView<Eigen::Lower>().solveInPlace(x);
  L.triangularView<Eigen::Lower>().transpose().solveInPlace(x);
  return x;
}

}  // namespace autosculpt::detail

namespace autosculpt {

DenseKernel resolve_dense_kernel(DenseKernel kernel) {
  if (kernel == DenseKernel::Portable) return DenseKernel::Portable;
  return detail::dense_kernel_available(DenseKernel::Avx2) ? DenseKernel::Avx2 : DenseKernel::Portable;
}

}  // namespace autosculpt
