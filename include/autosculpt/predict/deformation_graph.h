#pragma once
// The paper's deformation model (Eq. 2-5) and the energy of Eq. 6-12.
//
// Deformation graph: nodes g_i subsampled from the source points (every point
// a node is the paper's set-up, but far more expensive for the same result;
// DeformationGraphOptions::node_spacing and max_nodes choose). Each node has
// an affine A_i (3x3) and a translation delta_i. A point p is skinned to its
// ell nearest nodes with the weights of Eq. 4,
//   w_i(p) = (1 - |p - g_i| / Theta) / sum_m (1 - |p - g_m| / Theta),
// Theta the distance to the (ell+1)-th nearest node (so all ell weights are > 0),
// and deformed (Eq. 2-3)
//   rho(p) = sum_i w_i(p) (A_i (p - g_i) + g_i + delta_i).
//
// The global rotation R and translation T of Eq. 5 are folded into the nodes:
// A_i -> R A_i, delta_i -> R (g_i + delta_i) + T - g_i leaves every term of
// Eq. 6-12 unchanged (Rot(R A) = Rot(A), the regulariser's residual is only
// rotated, the skinning weights sum to 1), so the model above is the paper's
// with R, T absorbed, and a pre-alignment is written into the nodes
// (set_similarity). Without R, T the energy terms other than E_rigid are
// linear in M_i = [A_i | delta_i] and act identically on x, y and z.
//
// Energy (Eq. 6): E = alpha E_rigid + beta E_reg + gamma E_fitness + eta E_conf + xi E_sculpt,
//   E_rigid   = sum_i Rot(A_i)                                   (Eq. 7-8)
//   E_reg     = sum_i sum_{j in n(i)} |A_i (g_j - g_i) + g_i + delta_i - (g_j + delta_j)|^2   (Eq. 9)
//   E_fitness = sum_c phi_c^2 |rho(p_c) - t_c|^2                 (Eq. 10)
//   E_conf    = sum_c (1 - phi_c^2)^2                            (Eq. 11)
//   E_sculpt  = sum_s |rho(p_s) - t_s|^2                         (Eq. 12)
// The confidences phi have a closed-form optimum for fixed residuals
// (phi^2 = clamp(1 - gamma r^2 / (2 eta), 0, 1)): they are updated between
// steps instead of being solver unknowns.
//
// Solvers (DeformationSolveOptions::backend):
//  - GaussNewton (default): Levenberg-Marquardt written for this structure.
//    The normal matrix of the linear terms is one 4n x 4n matrix shared by the
//    three coordinates (E_reg's part built once per graph); E_rigid adds a 9x9
//    block per node coupling them. Each step eliminates the translations
//    (Schur complement of the shared n x n block) and solves the remaining 9n
//    unknowns with a dense Cholesky; a step is accepted only if it lowers the
//    energy (at that step's weights and confidences), else the damping grows.
//    Point-to-plane targets (PointTarget::normal; in E_fitness / E_sculpt the
//    residual is then n . (rho(p) - t)) couple the coordinates: a step with
//    any of them solves the full 12n system with a dense Cholesky instead.
//  - Ceres: the same reduced problem (no R, T) in Ceres (LM, sparse normal
//    Cholesky), one Solve per call with the confidence and weight updates in
//    an iteration callback: the library's reference and cross-check.
//  - reference = true: the naive set-up of the paper as first written (global
//    R, T as unknowns, confidences as bounded parameters, autodiff, default
//    solver options), for the benchmarks' speed-up column only.
//
// Weight schedule (DeformationSolveOptions::schedule): the paper starts at
// alpha, beta, eta = 1000, 100, 100 and halves them whenever the energy is
// flat until they are below 1 (WhenFlat; what refine uses). PerStep (the
// default) reaches the same final weights in a few steps: every step
// multiplies them by weight_decay (1/4) down to the paper's final values,
// then steps continue at those weights until the energy is flat.
//
// Scale: lengths are divided by a scene length (the RMS distance of the source
// points to their centroid chi) before solving and multiplied back after, so a
// scene scaled by s gives results scaled by s.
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

enum class DeformationBackend { GaussNewton, Ceres };
enum class WeightSchedule { PerStep, WhenFlat };
/// The dense factorisation of a Gauss-Newton step: Eigen's LLT either way,
/// compiled for the baseline instruction set (Portable) or for AVX2 + FMA
/// (Avx2; falls back to Portable where the processor or the build lacks them).
/// Auto: Avx2 where it runs. The two round differently (FMA): the same input
/// gives bitwise the same result on one machine, not across the two kernels.
enum class DenseKernel { Auto, Portable, Avx2 };
/// What `kernel` runs as here: Portable, or Avx2 where both this build and the
/// processor (and OS) have AVX2 + FMA.
DenseKernel resolve_dense_kernel(DenseKernel kernel);
/// "auto", "portable" or "avx2" (what benchmarks and the CLI print).
inline const char* to_string(DenseKernel kernel) {
  switch (kernel) {
    case DenseKernel::Portable: return "portable";
    case DenseKernel::Avx2: return "avx2";
    case DenseKernel::Auto: break;
  }
  return "auto";
}

struct DeformationSolveOptions {
  EnergyWeights weights;
  DeformationBackend backend = DeformationBackend::GaussNewton;
  WeightSchedule schedule = WeightSchedule::PerStep;
  /// PerStep: alpha, beta, eta multiplied by this after every step, never
  /// below the paper's final values (their initial values halved until < min_weight).
  double weight_decay = 0.25;
  /// Steps (one linearisation, LM-damped linear solve and acceptance test,
  /// then the confidence update and the correspondence callback). WhenFlat
  /// counts the same steps (the paper's schedule to convergence needs ~50).
  int max_iterations = 12;
  /// A step is flat when |E_i - E_(i-1)| < relative_tolerance (1 + E_i)
  /// (the paper's test): WhenFlat halves the weights then.
  double relative_tolerance = 1e-3;
  /// At the final weights, stop when a step is flat and lowers E by less than
  /// convergence_tolerance (E + 1e-12) (normalised units).
  double convergence_tolerance = 1e-4;
  /// Stop lowering a weight once it is below this.
  double min_weight = 1.0;
  /// Steps between calls of the correspondence callback (it always runs after
  /// the last step, so a caller reading its result sees the final state).
  int update_interval = 2;
  /// Threads for Ceres (1: no thread wake-ups; small problems are faster).
  int num_threads = 1;
  /// Continue from the previous solve's state (warm start) instead of identity.
  bool warm_start = true;
  /// At most this many fitness residuals per graph node: denser targets are
  /// thinned to one representative per cell of half the node spacing, weighted
  /// by how many it stands for. <= 0: never thin.
  double max_fitness_per_node = 3.0;
  /// Which build of the dense factorisation the GaussNewton backend's steps use.
  DenseKernel dense_kernel = DenseKernel::Auto;
  /// The naive reference configuration, for benchmarks only: the global R, T
  /// as unknowns (Eq. 5 as written), the confidences phi as Ceres parameters
  /// (bounded to [0, 1], with E_conf as residuals), automatic differentiation,
  /// a problem rebuilt for every solve, Ceres' default solver options and the
  /// paper's WhenFlat schedule (up to max_iterations outer iterations of up to
  /// 50 LM iterations). Combine with DeformationGraphOptions{node_spacing_factor
  /// = 0, max_nodes = 0} (every point a node). backend, schedule, num_threads,
  /// thinning and the correspondence callback are ignored.
  bool reference = false;
};

/// A point of the source whose deformed position should reach `target`; with
/// a nonzero `normal`, only the plane through `target` perpendicular to it
/// (point-to-plane: the residual is normal . (rho(p) - target), so the point
/// may slide along a surface but not off it). The normal need not be unit
/// (it is normalised); a non-finite one makes the target invalid (skipped).
struct PointTarget {
  int point = -1;        ///< index into the source points
  Vec3 target = Vec3::Zero();
  Vec3 normal = Vec3::Zero();
};

struct DeformationReport {
  int iterations = 0;       ///< steps taken (outer iterations for the reference)
  int linear_solves = 0;    ///< linear systems solved, rejected LM trials included
  /// Per step, the energy before and after it at that step's weights and
  /// confidences (scene units^2): after <= before for every accepted step.
  std::vector<double> energy_before, energy;
  double final_energy = 0.0;
  double solve_ms = 0.0;
  bool converged = false;
};

/// Embedded deformation of a set of source points. Stateful: keeps the graph,
/// E_reg's part of the normal matrix, the skinning and the last solution, so
/// repeated solves while the user keeps brushing in one frame are
/// warm-started and cheap.
class DeformationSolver {
public:
  DeformationSolver();
  ~DeformationSolver();
  DeformationSolver(DeformationSolver&&) noexcept;
  DeformationSolver& operator=(DeformationSolver&&) noexcept;

  /// Builds the graph over `points` (#P source positions, scene units) and
  /// resets the transformations to identity.
  void set_source(const std::vector<Vec3>& points, const DeformationGraphOptions& options = {});

  /// Appends source points (e.g. a new stroke's samples) and keeps the state:
  /// points farther than the node spacing from every node become new nodes,
  /// started at the current deformation there (A = its local linear part,
  /// delta = where it moves the node); skinning, edges and E_reg's part are
  /// rebuilt. The normalisation stays that of set_source. Returns false (and
  /// changes nothing) when the nodes would exceed 1.5 max_nodes: call
  /// set_source over all the points then.
  bool add_points(const std::vector<Vec3>& points);

  /// Called between outer iterations with the current solver: may replace
  /// the fitness targets (e.g. ICP closest points). Return true if changed.
  using CorrespondenceUpdate = std::function<bool(const DeformationSolver&, std::vector<PointTarget>&)>;

  /// Minimises Eq. 6 for the given fitness (Eq. 10) and sculpt (Eq. 12) targets.
  DeformationReport solve(std::vector<PointTarget> fitness, const std::vector<PointTarget>& sculpt,
                          const DeformationSolveOptions& options = {},
                          const CorrespondenceUpdate& update = {});

  /// Resets every node to identity.
  void reset();
  /// Sets the state to a similarity x -> M x (rotation, uniform scale and
  /// translation; M's linear part is orthogonalised), written into the nodes:
  /// A_i = s R, delta_i = s R g_i + t - g_i. A starting point for solve() with
  /// warm_start, e.g. a robust pre-alignment.
  void set_similarity(const Eigen::Affine3d& M);

  std::size_t point_count() const;
  std::size_t node_count() const;
  const std::vector<Vec3>& nodes() const;

  /// rho(p_i): the deformed position of source point i.
  Vec3 deformed_point(int i) const;
  /// rho(p) for any point p (skinned to its nearest nodes).
  Vec3 deform(const Vec3& p) const;
  /// The local linear part at p (sum_i w_i A_i), e.g. to carry normals and radii.
  Mat3 jacobian_at(const Vec3& p) const;
  /// The same at source point i (its stored skinning: no nearest-node search).
  Mat3 point_jacobian(int i) const;
  /// The confidence phi of each fitness target of the last solve (same order).
  const std::vector<double>& confidences() const;
  /// chi, the centre of mass of the source points.
  Vec3 center_of_mass() const;
  /// The energy of Eq. 6 of the current state for these targets, weights and
  /// confidences (phi: one per fitness target; empty: the closed-form optimum),
  /// without thinning (scene units^2). For tests and cross-checks.
  double energy(const std::vector<PointTarget>& fitness, const std::vector<PointTarget>& sculpt,
                const EnergyWeights& weights, const std::vector<double>& phi = {}) const;

  /// Per-node A_i and delta_i (scene units), e.g. to interpolate (t * transform).
  const std::vector<Mat3>& node_affines() const;
  std::vector<Vec3> node_translations() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace autosculpt
