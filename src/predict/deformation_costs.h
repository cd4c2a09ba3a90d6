#pragma once
// Cost functors of the deformation energy (Eq. 7-12), with analytic Jacobians:
// autodiff on the fitness term (14 parameter blocks, 79 parameters) dominated
// the solve time of small problems.
//
// Conventions: a node's affine A is a parameter block of 9 doubles in
// column-major order (Eigen's default), so A(row, col) = A[3 * col + row]; its
// translation delta is a block of 3. Only the naive functors have the global
// rotation R (an Eigen quaternion block (x, y, z, w) on
// ceres::EigenQuaternionManifold) and translation T (a block of 3); the
// solver's reduced problem folds them into the nodes (LinearPointCost). Every residual is multiplied by the square root
// of its energy weight, read through a pointer at each evaluation so the
// weight schedule needs no problem rebuild. All lengths are in the solver's
// normalised units (scene units divided by the scene length), chi = 0.
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <array>
#include <cmath>
#include <vector>

#include "autosculpt/core/types.h"
#include "autosculpt/predict/deformation_energy.h"

namespace autosculpt::detail {

/// E_rigid for one node (Eq. 8): 6 residuals over A (9 parameters):
///   [a1.a2, a1.a3, a2.a3, 1 - a1.a1, 1 - a2.a2, 1 - a3.a3] * sqrt(alpha).
/// Example: A = I gives 0; A = 2I gives (0, 0, 0, -3, -3, -3) sqrt(alpha).
class RigidCost final : public ceres::SizedCostFunction<6, 9> {
public:
  explicit RigidCost(const double* sqrt_weight) : w_(sqrt_weight) {}
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const double* a = params[0];
    const double s = *w_;
    const Eigen::Map<const Vec3> a1(a), a2(a + 3), a3(a + 6);
    residuals[0] = s * a1.dot(a2);
    residuals[1] = s * a1.dot(a3);
    residuals[2] = s * a2.dot(a3);
    residuals[3] = s * (1.0 - a1.dot(a1));
    residuals[4] = s * (1.0 - a2.dot(a2));
    residuals[5] = s * (1.0 - a3.dot(a3));
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 6, 9, Eigen::RowMajor>> J(jacobians[0]);
      J.setZero();
      J.block<1, 3>(0, 0) = s * a2.transpose();
      J.block<1, 3>(0, 3) = s * a1.transpose();
      J.block<1, 3>(1, 0) = s * a3.transpose();
      J.block<1, 3>(1, 6) = s * a1.transpose();
      J.block<1, 3>(2, 3) = s * a3.transpose();
      J.block<1, 3>(2, 6) = s * a2.transpose();
      J.block<1, 3>(3, 0) = -2.0 * s * a1.transpose();
      J.block<1, 3>(4, 3) = -2.0 * s * a2.transpose();
      J.block<1, 3>(5, 6) = -2.0 * s * a3.transpose();
    }
    return true;
  }

private:
  const double* w_;
};

/// E_reg for the directed edge i -> j (Eq. 9): 3 residuals over A_i (9),
/// delta_i (3), delta_j (3):
///   sqrt(beta) (A_i d + g_i + delta_i - (g_j + delta_j)),  d = g_j - g_i.
/// Example: A_i = I and delta_i = delta_j give 0 for any d.
class RegCost final : public ceres::SizedCostFunction<3, 9, 3, 3> {
public:
  RegCost(const Vec3& d, const double* sqrt_weight) : d_(d), w_(sqrt_weight) {}
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Mat3> A(params[0]);
    const Eigen::Map<const Vec3> di(params[1]), dj(params[2]);
    const double s = *w_;
    Eigen::Map<Vec3> r(residuals);
    r = s * (A * d_ - d_ + di - dj);
    if (jacobians) {
      if (jacobians[0]) {
        Eigen::Map<Eigen::Matrix<double, 3, 9, Eigen::RowMajor>> J(jacobians[0]);
        J.setZero();
        for (int col = 0; col < 3; ++col)
          for (int row = 0; row < 3; ++row) J(row, 3 * col + row) = s * d_[col];
      }
      if (jacobians[1]) {
        Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[1]);
        J = s * Mat3::Identity();
      }
      if (jacobians[2]) {
        Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[2]);
        J = -s * Mat3::Identity();
      }
    }
    return true;
  }

private:
  Vec3 d_;
  const double* w_;
};

/// E_fitness (Eq. 10) or E_sculpt (Eq. 12) for one point of the reduced
/// problem (R, T folded into the nodes): 3 residuals
///   sqrt(weight) * phi * (sum_m w_m (A_m (p - g_m) + g_m + delta_m) - t)
/// over the blocks [A_0, delta_0, ..., A_{n-1}, delta_{n-1}]; linear in them.
/// phi is read through a pointer (nullptr: 1, as for E_sculpt). With a
/// (unit) normal n the term is point-to-plane: 1 residual, n . (that vector).
/// Example: every A = I, delta = 0 gives sqrt(weight) phi (p - t).
class LinearPointCost final : public ceres::CostFunction {
public:
  LinearPointCost(const Vec3& p, const Vec3& target, std::vector<double> weights, std::vector<Vec3> nodes,
                  const double* sqrt_weight, const double* phi, double multiplicity = 1.0,
                  const Vec3& normal = Vec3::Zero())
      : p_(p), t_(target), n_(normal), plane_(!normal.isZero(0.0)), wm_(std::move(weights)), g_(std::move(nodes)),
        w_(sqrt_weight), phi_(phi), mult_(std::sqrt(multiplicity)) {
    set_num_residuals(plane_ ? 1 : 3);
    for (std::size_t m = 0; m < g_.size(); ++m) {
      mutable_parameter_block_sizes()->push_back(9);
      mutable_parameter_block_sizes()->push_back(3);
    }
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const std::size_t n = g_.size();
    Vec3 q = Vec3::Zero();
    for (std::size_t m = 0; m < n; ++m) {
      const Eigen::Map<const Mat3> A(params[2 * m]);
      const Eigen::Map<const Vec3> d(params[2 * m + 1]);
      q += wm_[m] * (A * (p_ - g_[m]) + g_[m] + d);
    }
    const double s = *w_ * mult_ * (phi_ ? *phi_ : 1.0);
    if (plane_) {
      residuals[0] = s * n_.dot(q - t_);
      if (!jacobians) return true;
      for (std::size_t m = 0; m < n; ++m) {
        const Vec3 e = p_ - g_[m];
        if (double* JA = jacobians[2 * m])
          for (int col = 0; col < 3; ++col)
            for (int row = 0; row < 3; ++row) JA[3 * col + row] = s * wm_[m] * n_[row] * e[col];
        if (double* Jd = jacobians[2 * m + 1])
          for (int row = 0; row < 3; ++row) Jd[row] = s * wm_[m] * n_[row];
      }
      return true;
    }
    Eigen::Map<Vec3> r(residuals);
    r = s * (q - t_);
    if (!jacobians) return true;
    for (std::size_t m = 0; m < n; ++m) {
      const Vec3 e = p_ - g_[m];
      if (double* JA = jacobians[2 * m]) {
        Eigen::Map<Eigen::Matrix<double, 3, 9, Eigen::RowMajor>> J(JA);
        J.setZero();
        for (int col = 0; col < 3; ++col)
          for (int row = 0; row < 3; ++row) J(row, 3 * col + row) = s * wm_[m] * e[col];
      }
      if (double* Jd = jacobians[2 * m + 1]) {
        Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(Jd);
        J = (s * wm_[m]) * Mat3::Identity();
      }
    }
    return true;
  }

private:
  Vec3 p_, t_, n_;
  bool plane_;
  std::vector<double> wm_;
  std::vector<Vec3> g_;
  const double* w_;
  const double* phi_;
  double mult_;
};

// ---------------------------------------------------------------------------
// The naive reference configuration (DeformationSolveOptions::reference): the
// same residuals written once for automatic differentiation, and the
// confidence phi of a fitness residual as a parameter with E_conf (Eq. 11) as
// its own residual. Benchmarks compare against it; the solver never uses it
// otherwise.

/// E_rigid (Eq. 8) for autodiff: AutoDiffCostFunction<NaiveRigid, 6, 9>.
struct NaiveRigid {
  const double* w;
  template <typename T>
  bool operator()(const T* a, T* r) const {
    return RigidTerm{*w}(a, r);
  }
};

/// E_reg (Eq. 9) for autodiff: AutoDiffCostFunction<NaiveReg, 3, 9, 3, 3>.
struct NaiveReg {
  Vec3 d;
  const double* w;
  template <typename T>
  bool operator()(const T* A, const T* di, const T* dj, T* r) const {
    return RegTerm{d, *w}(A, di, dj, r);
  }
};

/// E_fitness (Eq. 10, phi a parameter: the last block) or E_sculpt (Eq. 12,
/// no phi block) for autodiff, over [A_0, delta_0, ..., R (4), T (3), (phi)]:
/// DynamicAutoDiffCostFunction<NaivePoint, 4>.
struct NaivePoint {
  Vec3 p, t;
  std::vector<double> wm;
  std::vector<Vec3> g;
  const double* w;
  bool with_phi;
  double mult;
  Vec3 normal = Vec3::Zero();  ///< nonzero (unit): one point-to-plane residual
  template <typename T>
  bool operator()(T const* const* params, T* r) const {
    const std::size_t n = g.size();
    std::vector<const T*> A(n), d(n);
    for (std::size_t m = 0; m < n; ++m) {
      A[m] = params[2 * m];
      d[m] = params[2 * m + 1];
    }
    T q[3];
    deformed_point(p, wm, g, A.data(), d.data(), q);
    // Eigen quaternion order (x, y, z, w): ceres::QuaternionRotatePoint wants (w, x, y, z).
    const T* qx = params[2 * n];
    const T wxyz[4] = {qx[3], qx[0], qx[1], qx[2]};
    T Rq[3];
    ceres::QuaternionRotatePoint(wxyz, q, Rq);
    const T* tr = params[2 * n + 1];
    T s = T(*w * std::sqrt(mult));
    if (with_phi) s = s * params[2 * n + 2][0];
    if (!normal.isZero(0.0)) {
      r[0] = T(0.0);
      for (int k = 0; k < 3; ++k) r[0] += T(normal[k]) * (Rq[k] + tr[k] - T(t[k]));
      r[0] = s * r[0];
      return true;
    }
    for (int k = 0; k < 3; ++k) r[k] = s * (Rq[k] + tr[k] - T(t[k]));
    return true;
  }
};

/// E_conf (Eq. 11) for one confidence: sqrt(eta) (1 - phi^2), AutoDiffCostFunction<NaiveConf, 1, 1>.
struct NaiveConf {
  const double* w;
  double mult;
  template <typename T>
  bool operator()(const T* phi, T* r) const {
    return ConfTerm{*w * std::sqrt(mult)}(phi, r);
  }
};

}  // namespace autosculpt::detail
