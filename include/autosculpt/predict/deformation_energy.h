#pragma once
// The terms of the paper's deformation energy (Eq. 3, 4, 8, 9, 10-12) as
// header-only functions and functors templated on the scalar, the way Ceres'
// examples write cost functors: T = double evaluates them, T = ceres::Jet
// differentiates them (ceres::AutoDiffCostFunction), and any other scalar type
// with +, -, * works. No Ceres header is needed here.
//
// Conventions (those of deformation_graph.h): a node's affine A is 9 scalars
// in column-major order, A(row, col) = A[3 * col + row]; its translation delta
// is 3 scalars; lengths are in whatever unit the caller uses (the solver uses
// the scene length as unit, so every term is scale-free).
//
// deformation_graph.h's solver evaluates the same terms with analytic
// Jacobians; tests/predict/deformation_energy.cpp checks those against the
// derivatives of the templates here.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "autosculpt/core/types.h"

namespace autosculpt {

/// The skinning weights of Eq. 4 of a point whose nearest nodes are at the
/// ascending distances `d` (at least ell + 1 of them when the graph has them):
///   w_i = (1 - d_i / Theta) / sum_m (1 - d_m / Theta),  i < ell,
/// Theta = d_ell, the distance to the (ell+1)-th nearest node. With only ell
/// nodes or fewer, Theta = 1.5 times the largest distance; when every weight
/// would be 0 (all nodes as far as the (ell+1)-th) the nodes weigh equally.
/// Returns min(ell, d.size()) weights, each >= 0, summing to 1 (none for no d).
/// Example: d = {0, 1, 2}, ell = 2 gives {2/3, 1/3}.
inline std::vector<double> skinning_weights(const std::vector<double>& d, int ell) {
  ell = std::max(1, ell);
  const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(ell), d.size());
  const double theta = d.size() > k ? d[k] : (d.empty() ? 0.0 : d.back() * 1.5);
  std::vector<double> w(k);
  double sum = 0;
  for (std::size_t i = 0; i < k; ++i) {
    w[i] = theta > 0 ? std::max(0.0, 1.0 - d[i] / theta) : 1.0;
    sum += w[i];
  }
  if (!(sum > 0)) {
    std::fill(w.begin(), w.end(), 1.0);
    sum = static_cast<double>(k);
  }
  for (double& x : w) x /= sum;
  return w;
}

/// Rot(A) of Eq. 8 as 6 residuals whose squares sum to it:
///   [a1.a2, a1.a3, a2.a3, 1 - a1.a1, 1 - a2.a2, 1 - a3.a3],  a_k the columns of A.
/// Example: A = I gives 0; A = 2I gives (0, 0, 0, -3, -3, -3).
template <typename T>
void rigid_residuals(const T* a, T* r) {
  auto dot = [a](int i, int j) { return a[i] * a[j] + a[i + 1] * a[j + 1] + a[i + 2] * a[j + 2]; };
  r[0] = dot(0, 3);
  r[1] = dot(0, 6);
  r[2] = dot(3, 6);
  r[3] = T(1) - dot(0, 0);
  r[4] = T(1) - dot(3, 3);
  r[5] = T(1) - dot(6, 6);
}

/// The E_reg residual of the directed edge i -> j (Eq. 9), d = g_j - g_i:
///   A_i d + g_i + delta_i - (g_j + delta_j) = A_i d - d + delta_i - delta_j.
/// Example: A_i = I and delta_i = delta_j give 0 for any d.
template <typename T>
void reg_residuals(const T* A, const T* delta_i, const T* delta_j, const Vec3& d, T* r) {
  for (int row = 0; row < 3; ++row)
    r[row] = A[row] * d[0] + A[3 + row] * d[1] + A[6 + row] * d[2] - T(d[row]) + delta_i[row] - delta_j[row];
}

/// rho(p) of Eq. 3 over the point's skinned nodes: sum_m w_m (A_m (p - g_m) + g_m + delta_m).
/// `A[m]` and `delta[m]` point at node m's 9 and 3 scalars; `out` gets 3.
template <typename T>
void deformed_point(const Vec3& p, const std::vector<double>& w, const std::vector<Vec3>& g, const T* const* A,
                    const T* const* delta, T* out) {
  out[0] = out[1] = out[2] = T(0);
  for (std::size_t m = 0; m < g.size(); ++m) {
    const Vec3 e = p - g[m];
    for (int row = 0; row < 3; ++row)
      out[row] += T(w[m]) * (A[m][row] * e[0] + A[m][3 + row] * e[1] + A[m][6 + row] * e[2] + T(g[m][row]) +
                             delta[m][row]);
  }
}

/// E_rigid of one node times sqrt(weight) (Eq. 8): residuals(A (9), r (6)).
struct RigidTerm {
  double sqrt_weight = 1.0;
  template <typename T>
  bool operator()(const T* A, T* r) const {
    rigid_residuals(A, r);
    for (int k = 0; k < 6; ++k) r[k] *= T(sqrt_weight);
    return true;
  }
};

/// E_reg of the edge i -> j times sqrt(weight) (Eq. 9): residuals(A_i (9), delta_i (3), delta_j (3), r (3)).
struct RegTerm {
  Vec3 d = Vec3::Zero();  ///< g_j - g_i
  double sqrt_weight = 1.0;
  template <typename T>
  bool operator()(const T* A, const T* delta_i, const T* delta_j, T* r) const {
    reg_residuals(A, delta_i, delta_j, d, r);
    for (int k = 0; k < 3; ++k) r[k] *= T(sqrt_weight);
    return true;
  }
};

/// E_fitness (Eq. 10, phi given) or E_sculpt (Eq. 12, phi = 1) of one point p
/// with target t, over the blocks of its skinned nodes [A_0, delta_0, A_1, ...]:
///   sqrt(weight) phi (rho(p) - t).   (ceres::DynamicAutoDiffCostFunction takes it.)
struct PointTerm {
  Vec3 p = Vec3::Zero(), target = Vec3::Zero();
  std::vector<double> w;  ///< skinning weights (Eq. 4)
  std::vector<Vec3> g;    ///< the skinned nodes' positions
  double sqrt_weight = 1.0;
  double phi = 1.0;
  template <typename T>
  bool operator()(T const* const* blocks, T* r) const {
    std::vector<const T*> A(g.size()), delta(g.size());
    for (std::size_t m = 0; m < g.size(); ++m) {
      A[m] = blocks[2 * m];
      delta[m] = blocks[2 * m + 1];
    }
    T q[3];
    deformed_point(p, w, g, A.data(), delta.data(), q);
    for (int k = 0; k < 3; ++k) r[k] = T(sqrt_weight * phi) * (q[k] - T(target[k]));
    return true;
  }
};

/// E_conf of one confidence times sqrt(weight) (Eq. 11): sqrt(eta) (1 - phi^2).
struct ConfTerm {
  double sqrt_weight = 1.0;
  template <typename T>
  bool operator()(const T* phi, T* r) const {
    r[0] = T(sqrt_weight) * (T(1) - phi[0] * phi[0]);
    return true;
  }
};

}  // namespace autosculpt
