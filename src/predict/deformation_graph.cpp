#include "autosculpt/predict/deformation_graph.h"
#include "autosculpt/predict/deformation_energy.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <cmath>
#include <map>
#include <functional>
#include <limits>
#include <unordered_map>

#include <Eigen/Dense>

#include "autosculpt/core/error.h"
#include "autosculpt/core/point_index.h"
#include "predict/deformation_costs.h"
#include "predict/dense_cholesky.h"

namespace autosculpt {

namespace {

struct Skin {
  std::vector<int> node;
  std::vector<double> w;
};

// Greedy Poisson-disk subsampling in the points' order (deterministic): a point
// becomes a node when no node lies within `h` of it.
std::vector<int> subsample(const std::vector<Vec3>& pts, double h) {
  std::vector<int> nodes;
  if (pts.empty()) return nodes;
  if (!(h > 0)) {
    nodes.resize(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) nodes[i] = static_cast<int>(i);
    return nodes;
  }
  struct KeyHash {
    std::size_t operator()(const std::array<long long, 3>& k) const {
      return static_cast<std::size_t>(k[0] * 73856093LL ^ k[1] * 19349663LL ^ k[2] * 83492791LL);
    }
  };
  std::unordered_map<std::array<long long, 3>, std::vector<int>, KeyHash> grid;
  auto key = [h](const Vec3& p) {
    return std::array<long long, 3>{static_cast<long long>(std::floor(p.x() / h)),
                                    static_cast<long long>(std::floor(p.y() / h)),
                                    static_cast<long long>(std::floor(p.z() / h))};
  };
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto k = key(pts[i]);
    bool near = false;
    for (long long dx = -1; dx <= 1 && !near; ++dx)
      for (long long dy = -1; dy <= 1 && !near; ++dy)
        for (long long dz = -1; dz <= 1 && !near; ++dz) {
          auto it = grid.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == grid.end()) continue;
          for (int n : it->second)
            if ((pts[static_cast<std::size_t>(n)] - pts[i]).norm() < h) {
              near = true;
              break;
            }
        }
    if (!near) {
      nodes.push_back(static_cast<int>(i));
      grid[k].push_back(static_cast<int>(i));
    }
  }
  return nodes;
}

}  // namespace

namespace {

using Clock = std::chrono::steady_clock;

// Rot(A) of Eq. 8 as 6 residuals [a1.a2, a1.a3, a2.a3, 1 - a1.a1, 1 - a2.a2,
// 1 - a3.a3] and their Jacobian over vec(A) (column-major: k = 3 col + row).
void rigid_residuals(const Mat3& A, Eigen::Matrix<double, 6, 1>& f, Eigen::Matrix<double, 6, 9>* J) {
  autosculpt::rigid_residuals<double>(A.data(), f.data());  // deformation_energy.h
  if (!J) return;
  const Vec3 a1 = A.col(0), a2 = A.col(1), a3 = A.col(2);
  J->setZero();
  J->block<1, 3>(0, 0) = a2.transpose();
  J->block<1, 3>(0, 3) = a1.transpose();
  J->block<1, 3>(1, 0) = a3.transpose();
  J->block<1, 3>(1, 6) = a1.transpose();
  J->block<1, 3>(2, 3) = a3.transpose();
  J->block<1, 3>(2, 6) = a2.transpose();
  J->block<1, 3>(3, 0) = -2.0 * a1.transpose();
  J->block<1, 3>(4, 3) = -2.0 * a2.transpose();
  J->block<1, 3>(5, 6) = -2.0 * a3.transpose();
}

double rot_energy(const Mat3& A) {
  Eigen::Matrix<double, 6, 1> f;
  rigid_residuals(A, f, nullptr);
  return f.squaredNorm();
}

// The paper's last value of a halved weight: w0 halved until below min_w.
double final_weight(double w0, double min_w) {
  if (!(min_w > 0)) return w0;
  while (w0 >= min_w) w0 *= 0.5;
  return w0;
}

// A point residual of one solve: a fitness target (fit >= 0: its index, for
// phi) or a sculpt target (fit = -1), `mult` targets it stands for.
struct Term {
  int point = -1;
  Vec3 target = Vec3::Zero();  // normalised
  double mult = 1.0;
  int fit = -1;
  Vec3 normal = Vec3::Zero();  // unit: a point-to-plane term; zero: point-to-point
  bool plane() const { return normal.x() != 0.0 || normal.y() != 0.0 || normal.z() != 0.0; }
};

// The unit normal of a target (zero when it has none or it is degenerate).
Vec3 unit_normal(const Vec3& n) {
  const double len = n.norm();
  return len > 0 && std::isfinite(len) ? Vec3(n / len) : Vec3::Zero();
}

// Ceres path: confidences and the weight schedule between LM iterations.
struct ScheduleCallback;

}  // namespace

struct DeformationSolver::Impl {
  // Normalisation: x_n = (x - chi) / L.
  Vec3 chi = Vec3::Zero();
  double L = 1.0;
  DeformationGraphOptions gopt;

  std::vector<Vec3> points;  // normalised
  std::vector<Vec3> nodes;   // normalised
  std::vector<Skin> skins;   // per point
  PointIndex node_index;
  std::vector<std::vector<int>> edges;
  double node_spacing = 0;  // normalised

  // State (normalised units): rho(p) = sum_i w_i (A_i (p - g_i) + g_i + delta_i).
  std::vector<Mat3> A;
  std::vector<Vec3> delta;
  std::vector<double> phi;  // per fitness target

  // E_reg in the shared layout: X (4n x 3), row 4i + c holds column c of A_i
  // (c < 3) or delta_i (c = 3), column r the coordinate r; E_reg =
  // sum_edges |V^T X - d^T|^2 = tr(X^T Kreg X) - 2 tr(X^T Greg) + const.
  Eigen::MatrixXd Kreg;
  Eigen::MatrixXd Greg;  // 4n x 3
  DenseKernel kernel = DenseKernel::Auto;  // the current solve's (DeformationSolveOptions::dense_kernel)
  double lambda = 1e-4;  // LM damping, kept between solves
  double nu = 2.0;       // its growth factor after a rejected step

  // Workspace of the Gauss-Newton steps.
  Eigen::MatrixXd K, G, Kdd, KAd, Z, S, H, X, Hfull;
  Eigen::VectorXd rhs, sol, gfull, dfull;
  std::vector<Eigen::Matrix<double, 9, 9>> B;  // E_rigid's Gauss-Newton block per node
  std::vector<Eigen::Matrix<double, 9, 1>> gB;  // and its gradient

  // Ceres path: square roots of the current weights, read by the cost functors.
  double sw_alpha = 0, sw_beta = 0, sw_gamma = 0, sw_xi = 0, sw_eta = 0;

  mutable std::vector<Mat3> affines_cache;

  Skin skin_of(const Vec3& pn) const {
    Skin s;
    if (nodes.empty()) return s;
    const int ell = std::max(1, gopt.ell);
    std::vector<double> d;
    const std::vector<int> nn = node_index.nearest(pn, ell + 1, &d);
    s.w = skinning_weights(d, ell);  // Eq. 4
    s.node.assign(nn.begin(), nn.begin() + static_cast<std::ptrdiff_t>(s.w.size()));
    return s;
  }

  Vec3 rho(const Skin& s, const Vec3& pn) const {
    if (s.node.empty()) return pn;
    Vec3 q = Vec3::Zero();
    for (std::size_t m = 0; m < s.node.size(); ++m) {
      const std::size_t n = static_cast<std::size_t>(s.node[m]);
      q += s.w[m] * (A[n] * (pn - nodes[n]) + nodes[n] + delta[n]);
    }
    return q;
  }
  Vec3 rho_point(int i) const {
    const std::size_t k = static_cast<std::size_t>(i);
    return rho(skins[k], points[k]);
  }
  // A term's weight in the Gauss-Newton system: gamma phi^2 (fitness) or xi (sculpt), times its multiplicity.
  double term_weight(const Term& t, const EnergyWeights& w) const {
    const double ph = t.fit >= 0 ? phi[static_cast<std::size_t>(t.fit)] : 1.0;
    return (t.fit >= 0 ? w.gamma * ph * ph : w.xi) * t.mult;
  }
  // A term's squared residual: |rho(p) - t|^2, or (n . (rho(p) - t))^2 for a plane term.
  double residual2(const Term& t) const {
    const Vec3 e = rho_point(t.point) - t.target;
    if (!t.plane()) return e.squaredNorm();
    const double d = t.normal.dot(e);
    return d * d;
  }
  // A skinned point's nodes and its Ceres parameter blocks [A_0, delta_0, ...].
  void skin_blocks(const Skin& sk, std::vector<Vec3>& g, std::vector<double*>& blocks) {
    for (int n : sk.node) {
      g.push_back(nodes[static_cast<std::size_t>(n)]);
      blocks.push_back(A[static_cast<std::size_t>(n)].data());
      blocks.push_back(delta[static_cast<std::size_t>(n)].data());
    }
  }
  Mat3 jacobian(const Skin& sk) const {
    if (sk.node.empty()) return Mat3::Identity();
    Mat3 J = Mat3::Zero();
    for (std::size_t m = 0; m < sk.node.size(); ++m) J += sk.w[m] * A[static_cast<std::size_t>(sk.node[m])];
    return J;
  }

  Vec3 to_scene(const Vec3& xn) const { return chi + L * xn; }
  Vec3 to_norm(const Vec3& x) const { return (x - chi) / L; }

  void reset() {
    A.assign(nodes.size(), Mat3::Identity());
    delta.assign(nodes.size(), Vec3::Zero());
  }

  void build_reg() {
    const int n4 = 4 * static_cast<int>(nodes.size());
    Kreg.setZero(n4, n4);
    Greg.setZero(n4, 3);
    for (std::size_t i = 0; i < nodes.size(); ++i)
      for (int j : edges[i]) {
        // V: [d; 1] at node i, -e4 at node j; residual V^T X - d^T.
        const Vec3 d = nodes[static_cast<std::size_t>(j)] - nodes[i];
        Eigen::Vector4d vi(d.x(), d.y(), d.z(), 1.0);
        const int a = 4 * static_cast<int>(i), b = 4 * j;
        Kreg.block<4, 4>(a, a) += vi * vi.transpose();
        Kreg(b + 3, b + 3) += 1.0;
        Kreg.block<4, 1>(a, b + 3) -= vi;
        Kreg.block<1, 4>(b + 3, a) -= vi.transpose();
        Greg.block<4, 3>(a, 0) += vi * d.transpose();
        Greg.row(b + 3) -= d.transpose();
      }
  }

  double rigid_energy() const {
    double e = 0;
    for (const Mat3& a : A) e += rot_energy(a);
    return e;
  }
  double reg_energy() const {
    double e = 0;
    for (std::size_t i = 0; i < nodes.size(); ++i)
      for (int j : edges[i]) {
        const std::size_t jj = static_cast<std::size_t>(j);
        const Vec3 d = nodes[jj] - nodes[i];
        e += (A[i] * d - d + delta[i] - delta[jj]).squaredNorm();
      }
    return e;
  }
  double energy(const std::vector<Term>& terms, const EnergyWeights& w) const {
    double fit = 0, conf = 0, scul = 0;
    for (const Term& t : terms) {
      const double r2 = residual2(t);
      if (t.fit >= 0) {
        const double ph = phi[static_cast<std::size_t>(t.fit)];
        fit += t.mult * ph * ph * r2;
        conf += t.mult * (1.0 - ph * ph) * (1.0 - ph * ph);
      } else {
        scul += t.mult * r2;
      }
    }
    return w.alpha * rigid_energy() + w.beta * reg_energy() + w.gamma * fit + w.eta * conf + w.xi * scul;
  }
  // Closed-form optimum of gamma phi^2 r^2 + eta (1 - phi^2)^2 for each fitness target.
  void update_phi(const std::vector<Term>& terms, const EnergyWeights& w) {
    for (const Term& t : terms) {
      if (t.fit < 0) continue;
      const double r2 = residual2(t);
      const double u = w.eta > 0 ? std::clamp(1.0 - w.gamma * r2 / (2.0 * w.eta), 0.0, 1.0) : 0.0;
      phi[static_cast<std::size_t>(t.fit)] = std::sqrt(u);
    }
  }

  // One Levenberg-Marquardt step of the structure-aware Gauss-Newton solver
  // (see the header). Returns the energy after the step (== e0 if every trial
  // was rejected); counts the linear solves.
  double lm_step(const std::vector<Term>& terms, const EnergyWeights& w, double e0, int* solves);
  // The same step when point-to-plane terms couple the coordinates: the full
  // 12n system (K, G, B, gB of the other terms already built by lm_step).
  double lm_step_full(const std::vector<Term>& terms, const EnergyWeights& w, double e0, int* solves);
  // Levenberg-Marquardt's damping update after a trial with energy e1 against
  // e0 and the model's predicted decrease: true when the step is accepted.
  bool accept_step(double e0, double e1, double predicted) {
    if (e1 <= e0) {
      const double rho_gain = predicted > 0 ? (e0 - e1) / predicted : 1.0;
      lambda = std::max(lambda * std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho_gain - 1.0, 3)), 1e-9);
      nu = 2.0;
      return true;
    }
    lambda = std::min(lambda * nu, 1e12);
    nu *= 2.0;
    return false;
  }

  void fold_global(const Eigen::Quaterniond& q, const Vec3& T) {
    const Mat3 R = q.normalized().toRotationMatrix();
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      delta[i] = R * (nodes[i] + delta[i]) + T - nodes[i];
      A[i] = R * A[i];
    }
  }
};

double DeformationSolver::Impl::lm_step(const std::vector<Term>& terms, const EnergyWeights& w, double e0,
                                        int* solves) {
  const int n = static_cast<int>(nodes.size());
  const int n3 = 3 * n, n4 = 4 * n, n9 = 9 * n;
  // X from the state.
  X.resize(n4, 3);
  for (int i = 0; i < n; ++i) {
    X.block<3, 3>(4 * i, 0) = A[static_cast<std::size_t>(i)].transpose();
    X.row(4 * i + 3) = delta[static_cast<std::size_t>(i)].transpose();
  }
  // Shared normal matrix K and gradient G of the linear terms.
  K = w.beta * Kreg;
  G = w.beta * (Kreg * X - Greg);
  bool any_plane = false;
  for (const Term& t : terms) {
    if (t.plane()) {
      any_plane = true;  // coordinates coupled: the full system below
      continue;
    }
    const double wt = term_weight(t, w);
    if (!(wt > 0)) continue;
    const std::size_t k = static_cast<std::size_t>(t.point);
    const Skin& sk = skins[k];
    const Vec3& p = points[k];
    const Vec3 e = rho(sk, p) - t.target;
    const std::size_t m = sk.node.size();
    Eigen::Vector4d u[16];
    for (std::size_t a = 0; a < m && a < 16; ++a) {
      const Vec3 d = p - nodes[static_cast<std::size_t>(sk.node[a])];
      u[a] = sk.w[a] * Eigen::Vector4d(d.x(), d.y(), d.z(), 1.0);
    }
    for (std::size_t a = 0; a < m && a < 16; ++a) {
      const int ia = 4 * sk.node[a];
      G.block<4, 3>(ia, 0) += (wt * u[a]) * e.transpose();
      for (std::size_t b = 0; b < m && b < 16; ++b) K.block<4, 4>(ia, 4 * sk.node[b]) += (wt * u[a]) * u[b].transpose();
    }
  }
  // E_rigid: per node f (6), J (6 x 9); its Gauss-Newton block alpha J^T J
  // couples the coordinates of the node's A.
  B.resize(static_cast<std::size_t>(n));
  gB.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, 6, 1> f;
    Eigen::Matrix<double, 6, 9> J;
    rigid_residuals(A[static_cast<std::size_t>(i)], f, &J);
    B[static_cast<std::size_t>(i)] = w.alpha * J.transpose() * J;
    gB[static_cast<std::size_t>(i)] = w.alpha * J.transpose() * f;
  }
  if (any_plane) return lm_step_full(terms, w, e0, solves);
  // Unknowns: a (9n), index r * 3n + 3 i + c for A_i(r, c); delta (3n), per
  // coordinate r the n-vector of delta_i(r).
  auto ia = [n3](int r, int i, int c) { return r * n3 + 3 * i + c; };
  Eigen::VectorXd gA(n9), dA(n9);
  Eigen::MatrixXd gd(n, 3);
  Eigen::VectorXd dd(n);
  double dmax = 0;
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        gA(ia(r, i, c)) = G(4 * i + c, r) + gB[static_cast<std::size_t>(i)](3 * c + r);
        dA(ia(r, i, c)) = K(4 * i + c, 4 * i + c) + B[static_cast<std::size_t>(i)](3 * c + r, 3 * c + r);
        dmax = std::max(dmax, dA(ia(r, i, c)));
      }
      gd(i, r) = G(4 * i + 3, r);
    }
    dd(i) = K(4 * i + 3, 4 * i + 3);
    dmax = std::max(dmax, dd(i));
  }
  const double floor = 1e-12 * (1.0 + dmax);
  KAd.resize(n3, n);
  Eigen::MatrixXd KAA(n3, n3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      KAA.block<3, 3>(3 * i, 3 * j) = K.block<3, 3>(4 * i, 4 * j);
      KAd.block<3, 1>(3 * i, j) = K.block<3, 1>(4 * i, 4 * j + 3);
    }
  Kdd.resize(n, n);

  const std::vector<Mat3> A0 = A;
  const std::vector<Vec3> d0 = delta;
  for (int trial = 0; trial < 8; ++trial) {
    ++*solves;
    // Damped translation block, shared by the three coordinates; eliminate it.
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) Kdd(i, j) = K(4 * i + 3, 4 * j + 3);
    for (int i = 0; i < n; ++i) Kdd(i, i) += lambda * std::max(dd(i), floor) + floor;
    Eigen::LLT<Eigen::MatrixXd> ldd(Kdd);
    if (ldd.info() != Eigen::Success) {
      lambda *= 10;
      continue;
    }
    Z = ldd.solve(KAd.transpose());  // n x 3n
    S = KAA - KAd * Z;
    H.setZero(n9, n9);
    for (int r = 0; r < 3; ++r) H.block(r * n3, r * n3, n3, n3) = S;
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 9; ++k)
        for (int l = 0; l < 9; ++l)
          H(ia(k % 3, i, k / 3), ia(l % 3, i, l / 3)) += B[static_cast<std::size_t>(i)](k, l);
    for (int q = 0; q < n9; ++q) H(q, q) += lambda * std::max(dA(q), floor) + floor;
    const Eigen::MatrixXd gdz = ldd.solve(gd);  // n x 3
    rhs.resize(n9);
    for (int r = 0; r < 3; ++r) rhs.segment(r * n3, n3) = -gA.segment(r * n3, n3) + KAd * gdz.col(r);
    // In place (H is rebuilt for every trial): no 9n x 9n copy per step.
    detail::DenseCholesky lh;
    if (!lh.compute(H, kernel)) {
      lambda *= 10;
      continue;
    }
    sol = lh.solve(rhs);
    for (int r = 0; r < 3; ++r) {
      const Eigen::VectorXd ddr = ldd.solve(-gd.col(r) - KAd.transpose() * sol.segment(r * n3, n3));
      for (int i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) A[static_cast<std::size_t>(i)](r, c) = A0[static_cast<std::size_t>(i)](r, c) + sol(ia(r, i, c));
        delta[static_cast<std::size_t>(i)](r) = d0[static_cast<std::size_t>(i)](r) + ddr(i);
      }
    }
    bool finite = true;
    for (int i = 0; i < n && finite; ++i) finite = A[static_cast<std::size_t>(i)].allFinite() && delta[static_cast<std::size_t>(i)].allFinite();
    const double e1 = finite ? energy(terms, w) : std::numeric_limits<double>::infinity();
    // Gain ratio against the decrease the Gauss-Newton model predicts
    // (Nielsen's damping update). With E ~ E0 + 2 g.d + d.H.d and
    // (H + lambda D) d = -g, the model's decrease is -g.d + lambda d.D.d.
    double gd_dot = 0, dDd = 0;
    for (int q = 0; q < n9; ++q) {
      gd_dot -= gA(q) * sol(q);
      dDd += (lambda * std::max(dA(q), floor) + floor) * sol(q) * sol(q);
    }
    for (int r = 0; r < 3; ++r)
      for (int i = 0; i < n; ++i) {
        const double di = delta[static_cast<std::size_t>(i)](r) - d0[static_cast<std::size_t>(i)](r);
        gd_dot += -gd(i, r) * di;
        dDd += (lambda * std::max(dd(i), floor) + floor) * di * di;
      }
    if (accept_step(e0, e1, gd_dot + dDd)) return e1;
    A = A0;
    delta = d0;
  }
  return e0;
}

double DeformationSolver::Impl::lm_step_full(const std::vector<Term>& terms, const EnergyWeights& w, double e0,
                                             int* solves) {
  const int n = static_cast<int>(nodes.size());
  const int N = 12 * n;
  // Unknowns: 12 i + 4 r + c for row r of M_i = [A_i | delta_i], column c
  // (c = 3: delta_i(r)). The isotropic terms act on each row alike (K, G).
  Hfull.setZero(N, N);
  gfull.setZero(N);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const Eigen::Matrix4d k = K.block<4, 4>(4 * i, 4 * j);
      if (k.isZero(0.0)) continue;
      for (int r = 0; r < 3; ++r) Hfull.block<4, 4>(12 * i + 4 * r, 12 * j + 4 * r) = k;
    }
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) gfull(12 * i + 4 * r + c) = G(4 * i + c, r);
    // E_rigid: B's index 3 c + r is A_i(r, c).
    const auto& Bi = B[static_cast<std::size_t>(i)];
    const auto& gi = gB[static_cast<std::size_t>(i)];
    for (int k = 0; k < 9; ++k) {
      const int rk = k % 3, ck = k / 3;
      gfull(12 * i + 4 * rk + ck) += gi(k);
      for (int l = 0; l < 9; ++l) Hfull(12 * i + 4 * rk + ck, 12 * i + 4 * (l % 3) + l / 3) += Bi(k, l);
    }
  }
  // Point-to-plane terms: residual n . (rho(p) - t), Jacobian n_r u_a(c).
  for (const Term& t : terms) {
    if (!t.plane()) continue;
    const double wt = term_weight(t, w);
    if (!(wt > 0)) continue;
    const std::size_t k = static_cast<std::size_t>(t.point);
    const Skin& sk = skins[k];
    const Vec3& p = points[k];
    const double e = t.normal.dot(rho(sk, p) - t.target);
    const std::size_t m = std::min<std::size_t>(sk.node.size(), 16);
    Eigen::Matrix<double, 12, 1> J[16];
    for (std::size_t a = 0; a < m; ++a) {
      const Vec3 d = p - nodes[static_cast<std::size_t>(sk.node[a])];
      const Eigen::Vector4d u = sk.w[a] * Eigen::Vector4d(d.x(), d.y(), d.z(), 1.0);
      for (int r = 0; r < 3; ++r) J[a].segment<4>(4 * r) = t.normal[r] * u;
    }
    // Only the lower triangle (the factorisation reads no other).
    for (std::size_t a = 0; a < m; ++a) {
      const int ia = 12 * sk.node[a];
      gfull.segment<12>(ia) += (wt * e) * J[a];
      const Eigen::Matrix<double, 12, 1> wJ = wt * J[a];
      for (std::size_t b = 0; b < m; ++b) {
        const int ib = 12 * sk.node[b];
        if (ib < ia) Hfull.block<12, 12>(ia, ib).noalias() += wJ * J[b].transpose();
        else if (ib == ia) Hfull.block<12, 12>(ia, ia).triangularView<Eigen::Lower>() += wJ * J[a].transpose();
      }
    }
  }
  dfull = Hfull.diagonal();
  const double floor = 1e-12 * (1.0 + dfull.maxCoeff());
  for (int q = 0; q < N; ++q) dfull(q) = std::max(dfull(q), floor);

  const std::vector<Mat3> A0 = A;
  const std::vector<Vec3> d0 = delta;
  for (int trial = 0; trial < 8; ++trial) {
    ++*solves;
    H = Hfull;
    for (int q = 0; q < N; ++q) H(q, q) += lambda * dfull(q) + floor;
    detail::DenseCholesky lh;
    if (!lh.compute(H, kernel)) {
      lambda *= 10;
      continue;
    }
    sol = lh.solve(-gfull);
    for (int i = 0; i < n; ++i)
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
          A[static_cast<std::size_t>(i)](r, c) = A0[static_cast<std::size_t>(i)](r, c) + sol(12 * i + 4 * r + c);
        delta[static_cast<std::size_t>(i)](r) = d0[static_cast<std::size_t>(i)](r) + sol(12 * i + 4 * r + 3);
      }
    bool finite = sol.allFinite();
    const double e1 = finite ? energy(terms, w) : std::numeric_limits<double>::infinity();
    double predicted = -gfull.dot(sol);
    for (int q = 0; q < N; ++q) predicted += (lambda * dfull(q) + floor) * sol(q) * sol(q);
    if (accept_step(e0, e1, predicted)) return e1;
    A = A0;
    delta = d0;
  }
  return e0;
}

DeformationSolver::DeformationSolver() : impl_(std::make_unique<Impl>()) {}
DeformationSolver::~DeformationSolver() = default;
DeformationSolver::DeformationSolver(DeformationSolver&&) noexcept = default;
DeformationSolver& DeformationSolver::operator=(DeformationSolver&&) noexcept = default;

void DeformationSolver::set_source(const std::vector<Vec3>& points, const DeformationGraphOptions& options) {
  Impl& s = *impl_;
  for (const Vec3& p : points)
    if (!p.allFinite()) throw Error("deformation: a source point is not finite");
  s.gopt = options;
  s.chi = Vec3::Zero();
  for (const Vec3& p : points) s.chi += p;
  if (!points.empty()) s.chi /= static_cast<double>(points.size());
  double rms = 0;
  for (const Vec3& p : points) rms += (p - s.chi).squaredNorm();
  rms = points.empty() ? 0.0 : std::sqrt(rms / static_cast<double>(points.size()));
  s.L = rms > 0 ? rms : 1.0;
  s.points.clear();
  for (const Vec3& p : points) s.points.push_back(s.to_norm(p));

  // Node spacing: given, or a multiple of the median consecutive spacing.
  double h = options.node_spacing > 0 ? options.node_spacing / s.L : 0.0;
  if (h <= 0 && s.points.size() > 1) {
    std::vector<double> gaps;
    for (std::size_t i = 1; i < s.points.size(); ++i) {
      const double g = (s.points[i] - s.points[i - 1]).norm();
      if (g > 0) gaps.push_back(g);
    }
    if (!gaps.empty()) {
      std::nth_element(gaps.begin(), gaps.begin() + static_cast<long>(gaps.size() / 2), gaps.end());
      h = options.node_spacing_factor * gaps[gaps.size() / 2];
    }
  }
  std::vector<int> node_ids = subsample(s.points, h);
  while (options.max_nodes > 0 && static_cast<int>(node_ids.size()) > options.max_nodes && h > 0) {
    // Samples lie on strokes over a surface: the node count falls about as
    // 1 / h^2, so jump most of the way at once (each try is a full pass).
    const double ratio = static_cast<double>(node_ids.size()) / options.max_nodes;
    h *= std::max(1.1, 0.95 * std::sqrt(ratio));
    node_ids = subsample(s.points, h);
  }
  s.node_spacing = h;
  s.nodes.clear();
  for (int i : node_ids) s.nodes.push_back(s.points[static_cast<std::size_t>(i)]);
  s.node_index.build(s.nodes);
  s.edges.assign(s.nodes.size(), {});
  for (std::size_t i = 0; i < s.nodes.size(); ++i) {
    const std::vector<int> nn = s.node_index.nearest(s.nodes[i], options.graph_neighbours + 1);
    for (int j : nn)
      if (j != static_cast<int>(i)) s.edges[i].push_back(j);
  }
  s.skins.clear();
  for (const Vec3& p : s.points) s.skins.push_back(s.skin_of(p));
  s.reset();
  s.build_reg();
  s.lambda = 1e-4;
  s.nu = 2.0;
}

bool DeformationSolver::add_points(const std::vector<Vec3>& points) {
  Impl& s = *impl_;
  for (const Vec3& p : points)
    if (!p.allFinite()) throw Error("deformation: a source point is not finite");
  if (points.empty()) return true;
  if (s.nodes.empty() || !(s.node_spacing > 0)) return false;
  std::vector<Vec3> added;
  for (const Vec3& p : points) added.push_back(s.to_norm(p));
  // New nodes: Poisson-disk over the new points against the old and new nodes.
  std::vector<Vec3> fresh;
  for (const Vec3& p : added) {
    double d = std::numeric_limits<double>::infinity();
    s.node_index.nearest_one(p, &d);
    bool near = d < s.node_spacing;
    for (const Vec3& f : fresh) near = near || (f - p).norm() < s.node_spacing;
    if (!near) fresh.push_back(p);
  }
  const std::size_t total = s.nodes.size() + fresh.size();
  if (s.gopt.max_nodes > 0 && static_cast<double>(total) > 1.5 * s.gopt.max_nodes) return false;
  // The new nodes start where the current deformation takes them.
  for (const Vec3& g : fresh) {
    const Skin sk = s.skin_of(g);
    s.A.push_back(s.jacobian(sk));
    s.delta.push_back(s.rho(sk, g) - g);
  }
  s.nodes.insert(s.nodes.end(), fresh.begin(), fresh.end());
  s.points.insert(s.points.end(), added.begin(), added.end());
  s.node_index.build(s.nodes);
  s.edges.assign(s.nodes.size(), {});
  for (std::size_t i = 0; i < s.nodes.size(); ++i) {
    const std::vector<int> nn = s.node_index.nearest(s.nodes[i], s.gopt.graph_neighbours + 1);
    for (int j : nn)
      if (j != static_cast<int>(i)) s.edges[i].push_back(j);
  }
  s.skins.clear();
  for (const Vec3& p : s.points) s.skins.push_back(s.skin_of(p));
  s.build_reg();
  return true;
}

void DeformationSolver::reset() { impl_->reset(); }

void DeformationSolver::set_similarity(const Eigen::Affine3d& M) {
  Impl& s = *impl_;
  if (!M.matrix().allFinite()) throw Error("deformation: the initial similarity is not finite");
  const double det = M.linear().determinant();
  const double scale = std::cbrt(std::abs(det));
  if (!(scale > 0)) throw Error("deformation: the initial similarity is singular");
  Eigen::JacobiSVD<Mat3> svd(M.linear() / scale, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  const Mat3 R = svd.matrixU() * D * svd.matrixV().transpose();
  // Normalised units (chi = 0): y_n = s R x_n + Tn, Tn = (s R chi + t - chi) / L;
  // in the nodes: A_i = s R, delta_i = s R g_i + Tn - g_i.
  const Vec3 Tn = (scale * R * s.chi + M.translation() - s.chi) / s.L;
  for (std::size_t i = 0; i < s.nodes.size(); ++i) {
    s.A[i] = scale * R;
    s.delta[i] = scale * R * s.nodes[i] + Tn - s.nodes[i];
  }
}

std::size_t DeformationSolver::point_count() const { return impl_->points.size(); }
std::size_t DeformationSolver::node_count() const { return impl_->nodes.size(); }
const std::vector<Vec3>& DeformationSolver::nodes() const { return impl_->nodes; }

Vec3 DeformationSolver::deformed_point(int i) const { return impl_->to_scene(impl_->rho_point(i)); }

Vec3 DeformationSolver::deform(const Vec3& p) const {
  const Impl& s = *impl_;
  const Vec3 pn = s.to_norm(p);
  return s.to_scene(s.rho(s.skin_of(pn), pn));
}

Mat3 DeformationSolver::jacobian_at(const Vec3& p) const {
  const Impl& s = *impl_;
  return s.jacobian(s.skin_of(s.to_norm(p)));
}

Mat3 DeformationSolver::point_jacobian(int i) const { return impl_->jacobian(impl_->skins.at(static_cast<std::size_t>(i))); }

const std::vector<double>& DeformationSolver::confidences() const { return impl_->phi; }
Vec3 DeformationSolver::center_of_mass() const { return impl_->chi; }

const std::vector<Mat3>& DeformationSolver::node_affines() const {
  impl_->affines_cache = impl_->A;
  return impl_->affines_cache;
}

std::vector<Vec3> DeformationSolver::node_translations() const {
  std::vector<Vec3> out;
  for (const Vec3& d : impl_->delta) out.push_back(impl_->L * d);
  return out;
}

double DeformationSolver::energy(const std::vector<PointTarget>& fitness, const std::vector<PointTarget>& sculpt,
                                 const EnergyWeights& weights, const std::vector<double>& phi) const {
  Impl& s = *impl_;
  const int np = static_cast<int>(s.points.size());
  std::vector<Term> terms;
  for (std::size_t c = 0; c < fitness.size(); ++c) {
    if (fitness[c].point < 0 || fitness[c].point >= np || !fitness[c].target.allFinite() ||
        !fitness[c].normal.allFinite())
      continue;
    terms.push_back({fitness[c].point, s.to_norm(fitness[c].target), 1.0, static_cast<int>(c), unit_normal(fitness[c].normal)});
  }
  for (const PointTarget& t : sculpt)
    if (t.point >= 0 && t.point < np && t.target.allFinite() && t.normal.allFinite())
      terms.push_back({t.point, s.to_norm(t.target), 1.0, -1, unit_normal(t.normal)});
  const std::vector<double> saved = s.phi;
  s.phi.assign(fitness.size(), 1.0);
  if (phi.size() == fitness.size()) s.phi = phi;
  else s.update_phi(terms, weights);
  const double e = s.energy(terms, weights) * s.L * s.L;
  s.phi = saved;
  return e;
}

namespace {

struct ScheduleCallback final : public ceres::IterationCallback {
  std::function<void()> on_step;
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (summary.iteration > 0 && summary.step_is_successful) on_step();
    return ceres::SOLVER_CONTINUE;
  }
};

}  // namespace

DeformationReport DeformationSolver::solve(std::vector<PointTarget> fitness, const std::vector<PointTarget>& sculpt,
                                           const DeformationSolveOptions& options,
                                           const CorrespondenceUpdate& update) {
  Impl& s = *impl_;
  const auto t0 = Clock::now();
  DeformationReport report;
  if (!options.warm_start) s.reset();
  const int np = static_cast<int>(s.points.size());
  auto valid = [np](const PointTarget& t) {
    return t.point >= 0 && t.point < np && t.target.allFinite() && t.normal.allFinite();
  };
  fitness.erase(std::remove_if(fitness.begin(), fitness.end(), [&](const PointTarget& t) { return !valid(t); }),
                fitness.end());
  std::vector<PointTarget> sc;
  for (const PointTarget& t : sculpt)
    if (valid(t)) sc.push_back(t);
  s.phi.assign(fitness.size(), 1.0);
  if (s.nodes.empty() || (fitness.empty() && sc.empty())) {
    report.converged = true;
    return report;
  }

  // Representatives of the fitness targets and how many targets each stands for.
  const bool ref = options.reference;
  s.kernel = options.dense_kernel;
  std::vector<Term> terms;
  auto build_terms = [&]() {
    terms.clear();
    const double cap = options.max_fitness_per_node * static_cast<double>(s.nodes.size());
    if (ref || options.max_fitness_per_node <= 0 || static_cast<double>(fitness.size()) <= cap ||
        !(s.node_spacing > 0)) {
      for (std::size_t c = 0; c < fitness.size(); ++c)
        terms.push_back({fitness[c].point, s.to_norm(fitness[c].target), 1.0, static_cast<int>(c),
                         unit_normal(fitness[c].normal)});
    } else {
      // One representative per cell of half the node spacing, in the source and
      // in the target (targets far apart are never merged), and for a plane
      // term per direction of its normal (a cell of 1/2 per coordinate).
      const double cell = 0.5 * s.node_spacing;
      std::map<std::array<long long, 9>, std::size_t> slot;
      for (std::size_t c = 0; c < fitness.size(); ++c) {
        const Vec3& p = s.points[static_cast<std::size_t>(fitness[c].point)];
        const Vec3 q = s.to_norm(fitness[c].target);
        const Vec3 nrm = unit_normal(fitness[c].normal);
        std::array<long long, 9> key;
        for (int k = 0; k < 3; ++k) {
          key[static_cast<std::size_t>(k)] = static_cast<long long>(std::floor(p[k] / cell));
          key[static_cast<std::size_t>(k + 3)] = static_cast<long long>(std::floor(q[k] / cell));
          key[static_cast<std::size_t>(k + 6)] = static_cast<long long>(std::lround(2.0 * nrm[k]));
        }
        if (nrm.isZero(0.0)) key[6] = 9;  // point terms apart from plane terms
        auto it = slot.find(key);
        if (it == slot.end()) {
          slot.emplace(key, terms.size());
          terms.push_back({fitness[c].point, q, 1.0, static_cast<int>(c), nrm});
        } else {
          terms[it->second].mult += 1.0;
        }
      }
    }
    for (const PointTarget& t : sc) terms.push_back({t.point, s.to_norm(t.target), 1.0, -1, unit_normal(t.normal)});
  };
  build_terms();
  // A callback may replace the fitness targets: keep phi by index.
  auto apply_update = [&]() {
    if (!update) return false;
    if (!update(*this, fitness)) return false;
    fitness.erase(std::remove_if(fitness.begin(), fitness.end(), [&](const PointTarget& t) { return !valid(t); }),
                  fitness.end());
    s.phi.resize(fitness.size(), 1.0);
    build_terms();
    return true;
  };

  const EnergyWeights w0 = options.weights;
  const EnergyWeights wf{final_weight(w0.alpha, options.min_weight), final_weight(w0.beta, options.min_weight),
                         w0.gamma, final_weight(w0.eta, options.min_weight), w0.xi};
  EnergyWeights w = w0;
  auto is_final = [&]() { return w.alpha <= wf.alpha && w.beta <= wf.beta && w.eta <= wf.eta; };
  // The next weights of the schedule after a step; false when nothing changes.
  auto lower = [&](bool flat) {
    if (options.schedule == WeightSchedule::PerStep) {
      const double f = std::clamp(options.weight_decay, 0.0, 1.0);
      w.alpha = std::max(wf.alpha, w.alpha * f);
      w.beta = std::max(wf.beta, w.beta * f);
      w.eta = std::max(wf.eta, w.eta * f);
      return true;
    }
    if (!flat) return true;
    bool halved = false;
    if (w.alpha >= options.min_weight) { w.alpha *= 0.5; halved = true; }
    if (w.beta >= options.min_weight) { w.beta *= 0.5; halved = true; }
    if (w.eta >= options.min_weight) { w.eta *= 0.5; halved = true; }
    return halved;
  };
  const double L2 = s.L * s.L;

  if (ref) {
    // ------------------------------------------------------------ naive reference
    // Eq. 5 as written: R, T unknowns (the state's global part is already in
    // the nodes, so they start at identity and are folded back at the end).
    std::array<double, 4> quat{0, 0, 0, 1};
    std::array<double, 3> T{0, 0, 0};
    std::vector<std::array<double, 1>> phi_param(fitness.size(), {1.0});
    s.sw_alpha = std::sqrt(w.alpha);
    s.sw_beta = std::sqrt(w.beta);
    s.sw_gamma = std::sqrt(w.gamma);
    s.sw_xi = std::sqrt(w.xi);
    s.sw_eta = std::sqrt(w.eta);
    auto energy_ref = [&]() {
      const Eigen::Quaterniond q(quat[3], quat[0], quat[1], quat[2]);
      const Mat3 R = q.normalized().toRotationMatrix();
      const Vec3 Tv(T[0], T[1], T[2]);
      double fit = 0, conf = 0, scul = 0;
      for (const Term& t : terms) {
        const Vec3 e = R * s.rho_point(t.point) + Tv - t.target;
        const double r2 = t.plane() ? std::pow(t.normal.dot(e), 2) : e.squaredNorm();
        if (t.fit >= 0) {
          const double ph = phi_param[static_cast<std::size_t>(t.fit)][0];
          fit += ph * ph * r2;
          conf += std::pow(1.0 - ph * ph, 2);
        } else {
          scul += r2;
        }
      }
      return w.alpha * s.rigid_energy() + w.beta * s.reg_energy() + w.gamma * fit + w.eta * conf + w.xi * scul;
    };
    double prev = energy_ref();
    for (int it = 0; it < options.max_iterations; ++it) {
      ceres::Problem problem;
      for (std::size_t i = 0; i < s.nodes.size(); ++i) {
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<detail::NaiveRigid, 6, 9>(new detail::NaiveRigid{&s.sw_alpha}),
                                 nullptr, s.A[i].data());
        for (int j : s.edges[i]) {
          const std::size_t jj = static_cast<std::size_t>(j);
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<detail::NaiveReg, 3, 9, 3, 3>(
                                       new detail::NaiveReg{s.nodes[jj] - s.nodes[i], &s.sw_beta}),
                                   nullptr, s.A[i].data(), s.delta[i].data(), s.delta[jj].data());
        }
      }
      problem.AddParameterBlock(quat.data(), 4, new ceres::EigenQuaternionManifold());
      problem.AddParameterBlock(T.data(), 3);
      for (const Term& t : terms) {
        const Skin& sk = s.skins[static_cast<std::size_t>(t.point)];
        std::vector<Vec3> g;
        std::vector<double*> blocks;
        s.skin_blocks(sk, g, blocks);
        blocks.push_back(quat.data());
        blocks.push_back(T.data());
        const bool is_fit = t.fit >= 0;
        auto* f = new ceres::DynamicAutoDiffCostFunction<detail::NaivePoint, 4>(new detail::NaivePoint{
            s.points[static_cast<std::size_t>(t.point)], t.target, sk.w, g, is_fit ? &s.sw_gamma : &s.sw_xi, is_fit, 1.0,
            t.normal});
        for (std::size_t m = 0; m < sk.node.size(); ++m) {
          f->AddParameterBlock(9);
          f->AddParameterBlock(3);
        }
        f->AddParameterBlock(4);
        f->AddParameterBlock(3);
        if (is_fit) {
          f->AddParameterBlock(1);
          blocks.push_back(phi_param[static_cast<std::size_t>(t.fit)].data());
        }
        f->SetNumResiduals(t.plane() ? 1 : 3);
        problem.AddResidualBlock(f, nullptr, blocks);
        if (is_fit) {
          double* ph = phi_param[static_cast<std::size_t>(t.fit)].data();
          problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<detail::NaiveConf, 1, 1>(new detail::NaiveConf{&s.sw_eta, 1.0}), nullptr, ph);
          problem.SetParameterLowerBound(ph, 0, 0.0);
          problem.SetParameterUpperBound(ph, 0, 1.0);
        }
      }
      ceres::Solver::Options sopt;
      sopt.logging_type = ceres::SILENT;
      ceres::Solver::Summary summary;
      ceres::Solve(sopt, &problem, &summary);
      report.linear_solves += static_cast<int>(summary.iterations.size());
      ++report.iterations;
      const double e = energy_ref();
      report.energy_before.push_back(prev * L2);
      report.energy.push_back(e * L2);
      const bool flat = std::abs(e - prev) < options.relative_tolerance * (1.0 + e);
      prev = e;
      if (flat) {
        bool halved = false;
        if (w.alpha >= options.min_weight) { w.alpha *= 0.5; halved = true; }
        if (w.beta >= options.min_weight) { w.beta *= 0.5; halved = true; }
        if (w.eta >= options.min_weight) { w.eta *= 0.5; halved = true; }
        if (!halved) {
          report.converged = true;
          break;
        }
        s.sw_alpha = std::sqrt(w.alpha);
        s.sw_beta = std::sqrt(w.beta);
        s.sw_eta = std::sqrt(w.eta);
        prev = energy_ref();
      }
    }
    for (std::size_t c = 0; c < fitness.size(); ++c) s.phi[c] = phi_param[c][0];
    s.fold_global(Eigen::Quaterniond(quat[3], quat[0], quat[1], quat[2]), Vec3(T[0], T[1], T[2]));
    report.final_energy = s.energy(terms, w) * L2;
    report.solve_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return report;
  }

  if (options.backend == DeformationBackend::Ceres) {
    // ------------------------------------------------------------ Ceres, reduced problem
    // One Solve per round; the confidences and the weights are updated in an
    // iteration callback (the cost the trust region compares then changes
    // between iterations, as it does between the steps of the schedule).
    double round_energy = std::numeric_limits<double>::infinity();
    for (int round = 0; round < 20; ++round) {
      s.sw_alpha = std::sqrt(w.alpha);
      s.sw_beta = std::sqrt(w.beta);
      s.sw_gamma = std::sqrt(w.gamma);
      s.sw_xi = std::sqrt(w.xi);
      s.update_phi(terms, w);
      ceres::Problem::Options popt;
      ceres::Problem problem(popt);
      for (std::size_t i = 0; i < s.nodes.size(); ++i) {
        problem.AddResidualBlock(new detail::RigidCost(&s.sw_alpha), nullptr, s.A[i].data());
        for (int j : s.edges[i]) {
          const std::size_t jj = static_cast<std::size_t>(j);
          problem.AddResidualBlock(new detail::RegCost(s.nodes[jj] - s.nodes[i], &s.sw_beta), nullptr, s.A[i].data(),
                                   s.delta[i].data(), s.delta[jj].data());
        }
      }
      for (const Term& t : terms) {
        const Skin& sk = s.skins[static_cast<std::size_t>(t.point)];
        std::vector<Vec3> g;
        std::vector<double*> blocks;
        s.skin_blocks(sk, g, blocks);
        const bool is_fit = t.fit >= 0;
        problem.AddResidualBlock(new detail::LinearPointCost(s.points[static_cast<std::size_t>(t.point)], t.target, sk.w,
                                                             std::move(g), is_fit ? &s.sw_gamma : &s.sw_xi,
                                                             is_fit ? &s.phi[static_cast<std::size_t>(t.fit)] : nullptr, t.mult,
                                                             t.normal),
                                 nullptr, blocks);
      }
      bool final_flat = false;
      double last = s.energy(terms, w);
      ScheduleCallback cb;
      cb.on_step = [&]() {
        const double e = s.energy(terms, w);
        const bool flat = std::abs(e - last) < options.relative_tolerance * (1.0 + e);
        report.energy_before.push_back(last * L2);
        report.energy.push_back(e * L2);
        ++report.iterations;
        if (is_final() && flat && std::abs(e - last) < options.convergence_tolerance * (e + 1e-12)) final_flat = true;
        lower(flat);
        s.sw_alpha = std::sqrt(w.alpha);
        s.sw_beta = std::sqrt(w.beta);
        s.update_phi(terms, w);
        last = s.energy(terms, w);
      };
      ceres::Solver::Options sopt;
      sopt.minimizer_type = ceres::TRUST_REGION;
      sopt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
      sopt.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
      sopt.num_threads = std::max(1, options.num_threads);
      sopt.max_num_iterations = std::max(1, options.max_iterations);
      sopt.function_tolerance = 1e-12;
      sopt.gradient_tolerance = 1e-14;
      sopt.parameter_tolerance = 1e-12;
      sopt.update_state_every_iteration = true;
      sopt.callbacks.push_back(&cb);
      sopt.logging_type = ceres::SILENT;
      ceres::Solver::Summary summary;
      ceres::Solve(sopt, &problem, &summary);
      report.linear_solves += static_cast<int>(summary.iterations.size());
      report.converged = final_flat;
      // Another round while the confidences (updated between rounds too) or
      // the correspondences still move the minimum.
      const bool changed = apply_update();
      s.update_phi(terms, w);
      const double e = s.energy(terms, w);
      const bool settled = std::abs(round_energy - e) < options.convergence_tolerance * (e + 1e-12);
      round_energy = e;
      if (!changed && (settled || !is_final())) break;
    }
    s.update_phi(terms, w);
    report.final_energy = s.energy(terms, w) * L2;
    report.solve_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return report;
  }

  // -------------------------------------------------------------- Gauss-Newton
  for (int it = 0; it < options.max_iterations; ++it) {
    s.update_phi(terms, w);
    const double e0 = s.energy(terms, w);
    const double e1 = s.lm_step(terms, w, e0, &report.linear_solves);
    ++report.iterations;
    report.energy_before.push_back(e0 * L2);
    report.energy.push_back(e1 * L2);
    const bool flat = std::abs(e0 - e1) < options.relative_tolerance * (1.0 + e1);
    const bool done = flat && std::abs(e0 - e1) < options.convergence_tolerance * (e1 + 1e-12);
    // The callback runs every update_interval steps, and always after the last one.
    const bool last = it + 1 == options.max_iterations || (done && is_final());
    const bool changed = ((it + 1) % std::max(1, options.update_interval) == 0 || last) && apply_update();
    if (done && !changed && is_final()) {
      report.converged = true;
      break;
    }
    // PerStep lowers the weights after every step; the paper's schedule only
    // after a flat step with unchanged correspondences.
    if (options.schedule == WeightSchedule::PerStep || (flat && !changed)) lower(flat);
  }
  s.update_phi(terms, w);
  report.final_energy = s.energy(terms, w) * L2;
  report.solve_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return report;
}

}  // namespace autosculpt
