// Eigen's LLT compiled for AVX2 + FMA (CMakeLists.txt gives this file alone
// -mavx2 -mfma); dense_cholesky.cpp calls it only when the processor has them.
//
// Every Eigen template instantiated here is compiled with AVX2 instructions.
// Were they in namespace Eigen, the linker could keep these copies for the
// rest of the library too (inline functions are merged by name) and run AVX2
// code on a processor without it. Eigen is therefore included under another
// namespace name, so nothing here shares a name with the baseline build
// (tests/predict/dense_cholesky_symbols.cmake checks the object file).
// Include nothing else that instantiates inline code (no autosculpt header but
// the plain declarations below).
namespace autosculpt::detail {
bool llt_lower_avx2(double* a, long n, long stride);
void llt_solve_avx2(const double* l, long n, long stride, double* b);
bool llt_avx2_compiled();
}  // namespace autosculpt::detail

#if defined(__AVX2__) && defined(__FMA__)

#define Eigen autosculpt_avx2_eigen
#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace autosculpt::detail {

bool llt_avx2_compiled() { return true; }

bool llt_lower_avx2(double* a, long n, long stride) {
  Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> H(a, n, n, Eigen::OuterStride<>(stride));
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd, 0, Eigen::OuterStride<>>> llt(H);
  return llt.info() == Eigen::Success;
}

void llt_solve_avx2(const double* l, long n, long stride, double* b) {
  const Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> L(l, n, n, Eigen::OuterStride<>(stride));
  Eigen::Map<Eigen::VectorXd> x(b, n);
  L.triangularView<Eigen::Lower>().solveInPlace(x);
  L.triangularView<Eigen::Lower>().transpose().solveInPlace(x);
}

}  // namespace autosculpt::detail

#else

namespace autosculpt::detail {
bool llt_avx2_compiled() { return false; }
bool llt_lower_avx2(double*, long, long) { return false; }
void llt_solve_avx2(const double*, long, long, double*) {}
}  // namespace autosculpt::detail

#endif
