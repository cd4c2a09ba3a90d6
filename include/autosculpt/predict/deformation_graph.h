#pragma once
// The paper's deformation model (Eq. 2-5) and the energy of Eq. 6-12,
// minimised with Levenberg-Marquardt and sparse Cholesky (Ceres).
//
// Deformation graph: nodes g_i subsampled from the source points (every point
// a node is the paper's set-up, but ~5-10x more expensive for the same result;
// DeformationGraphOptions::node_spacing chooses). Each node has an affine
// A_i (3x3, identity at start) and a translation delta_i. A point p is skinned
// to its ell nearest nodes with the weights of Eq. 4,
//   w_i(p) = (1 - |p - g_i| / Theta) / sum_m (1 - |p - g_m| / Theta),
// Theta the distance to the (ell+1)-th nearest node (so all ell weights are > 0),
// and deformed locally (Eq. 2-3)
//   q(p) = sum_i w_i(p) (A_i (p - g_i) + g_i + delta_i),
// then globally (Eq. 5): rho(p) = R (q(p) - chi) + chi + T, R a rotation, chi
// the centre of mass of the source points.
//
// Energy (Eq. 6): E = alpha E_rigid + beta E_reg + gamma E_fitness + eta E_conf + xi E_sculpt,
//   E_rigid   = sum_i Rot(A_i)                                   (Eq. 7-8)
//   E_reg     = sum_i sum_{j in n(i)} |A_i (g_j - g_i) + g_i + delta_i - (g_j + delta_j)|^2   (Eq. 9)
//   E_fitness = sum_c phi_c^2 |rho(p_c) - t_c|^2                 (Eq. 10)
//   E_conf    = sum_c (1 - phi_c^2)^2                            (Eq. 11)
//   E_sculpt  = sum_s |rho(p_s) - t_s|^2                         (Eq. 12)
// The confidences phi have a closed-form optimum for fixed residuals
// (phi^2 = clamp(1 - gamma r^2 / (2 eta), 0, 1)): they are updated between
// solves instead of being solver unknowns.
//
// Scale: lengths are divided by a scene length (the RMS distance of the source
// points to chi) before solving and multiplied back after, so a scene scaled by
// s gives results scaled by s.
#include <array>
#include <functional>
#include <memory>
#include <vector>

#include "autosculpt/core/types.h"

namespace autosculpt {

struct DeformationGraphOptions {
  /// Nodes influencing each point (the paper's ell = 6).
  int ell = 6;
  /// Graph neighbours of each node for E_reg.
  int graph_neighbours = 6;
  /// Node spacing in scene units; <= 0: automatic, node_spacing_factor times
  /// the median distance between consecutive points (a point-spacing measure
  /// that does not depend on the scene's units).
  double node_spacing = 0.0;
  double node_spacing_factor = 3.0;
  /// Upper bound on the node count (spacing grows to respect it).
  int max_nodes = 400;
};

/// Energy weights of Eq. 6, with the paper's initial values, and the halving
/// schedule of its implementation section.
struct EnergyWeights {
  double alpha = 1000.0;  ///< E_rigid
  double beta = 100.0;    ///< E_reg
  double gamma = 10.0;    ///< E_fitness
  double eta = 100.0;     ///< E_conf
  double xi = 10.0;       ///< E_sculpt
};

struct DeformationSolveOptions {
  EnergyWeights weights;
  /// Outer iterations (each: an LM solve with correspondences fixed, then a
  /// confidence and correspondence update, then the weight schedule).
  int max_outer_iterations = 40;
  /// LM iterations inside each outer iteration.
  int lm_iterations = 5;
  /// Halve alpha, beta, eta when |E_i - E_(i-1)| < relative_tolerance (1 + E_i).
  double relative_tolerance = 1e-3;
  /// Stop halving a weight once it is below this.
  double min_weight = 1.0;
  /// Threads for Ceres (1: no thread wake-ups; small problems are faster).
  int num_threads = 1;
  /// Continue from the previous solve's state (warm start) instead of identity.
  bool warm_start = true;
  /// At most this many fitness residuals per graph node: denser targets are
  /// thinned to one representative per cell of half the node spacing, weighted
  /// by how many it stands for (the cost of an LM iteration is dominated by
  /// the fitness residuals, each touching ell nodes). <= 0: never thin.
  double max_fitness_per_node = 3.0;
  /// The naive reference configuration, for benchmarks only: the confidences
  /// phi as Ceres parameters (bounded to [0, 1], with E_conf as residuals)
  /// instead of their closed-form update, automatic differentiation instead of
  /// the analytic Jacobians, a problem rebuilt for every solve and Ceres'
  /// default solver options (up to 50 LM iterations per outer iteration).
  /// Combine with DeformationGraphOptions{node_spacing_factor = 0, max_nodes = 0}
  /// (every point a node). Same energy, same schedule, same result up to the
  /// solvers' tolerances; lm_iterations, num_threads and thinning are ignored.
  bool reference = false;
};

/// A point of the source whose deformed position should reach `target`.
struct PointTarget {
  int point = -1;        ///< index into the source points
  Vec3 target = Vec3::Zero();
};

struct DeformationSolveOptions;

struct DeformationReport {
  int outer_iterations = 0;
  int lm_iterations = 0;
  std::vector<double> energy;  ///< total E after each outer iteration (scene units^2, weights of that iteration)
  double final_energy = 0.0;
  double solve_ms = 0.0;
  bool converged = false;
};

/// Embedded deformation of a set of source points. Stateful: keeps the graph,
/// the Ceres problem and the last solution, so repeated solves while the user
/// keeps brushing in one frame are warm-started and cheap.
class DeformationSolver {
public:
  DeformationSolver();
  ~DeformationSolver();
  DeformationSolver(DeformationSolver&&) noexcept;
  DeformationSolver& operator=(DeformationSolver&&) noexcept;

  /// Builds the graph over `points` (#P source positions, scene units) and
  /// resets the transformations to identity.
  void set_source(const std::vector<Vec3>& points, const DeformationGraphOptions& options = {});

  /// Called between outer iterations with the current solver: may replace
  /// the fitness targets (e.g. ICP closest points). Return true if changed.
  using CorrespondenceUpdate = std::function<bool(const DeformationSolver&, std::vector<PointTarget>&)>;

  /// Minimises Eq. 6 for the given fitness (Eq. 10) and sculpt (Eq. 12) targets.
  DeformationReport solve(std::vector<PointTarget> fitness, const std::vector<PointTarget>& sculpt,
                          const DeformationSolveOptions& options = {},
                          const CorrespondenceUpdate& update = {});

  /// Resets every node to identity and R, T to identity.
  void reset();
  /// Sets the state to a similarity x -> M x (rotation, uniform scale and
  /// translation; M's linear part is orthogonalised): R, T from M, every
  /// A_i = s I and delta_i chosen so that the local part is the scale about chi.
  /// A starting point for solve() with warm_start, e.g. a robust pre-alignment.
  void set_similarity(const Eigen::Affine3d& M);

  std::size_t point_count() const;
  std::size_t node_count() const;
  const std::vector<Vec3>& nodes() const;

  /// rho(p_i): the deformed position of source point i.
  Vec3 deformed_point(int i) const;
  /// rho(p) for any point p (skinned to its nearest nodes).
  Vec3 deform(const Vec3& p) const;
  /// The local linear part at p (sum_i w_i R A_i), e.g. to carry normals and radii.
  Mat3 jacobian_at(const Vec3& p) const;
  /// The same at source point i (its stored skinning: no nearest-node search).
  Mat3 point_jacobian(int i) const;
  /// The confidence phi of each fitness target of the last solve (same order).
  const std::vector<double>& confidences() const;
  /// Global rotation R and translation T, and chi.
  Mat3 rotation() const;
  Vec3 translation() const;
  Vec3 center_of_mass() const;

  /// Per-node A_i and delta_i (scene units), e.g. to interpolate (t * transform).
  const std::vector<Mat3>& node_affines() const;
  std::vector<Vec3> node_translations() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace autosculpt
