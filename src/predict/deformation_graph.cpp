#include "autosculpt/predict/deformation_graph.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <cmath>
#include <map>
#include <unordered_map>

#include "autosculpt/core/error.h"
#include "autosculpt/core/point_index.h"
#include "predict/deformation_costs.h"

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

  // Parameters (normalised units).
  std::vector<std::array<double, 9>> A;
  std::vector<std::array<double, 3>> delta;
  std::array<double, 4> quat{0, 0, 0, 1};  // Eigen order x, y, z, w
  std::array<double, 3> T{0, 0, 0};

  // Square roots of the current weights, read by the cost functors.
  double sw_alpha = 0, sw_beta = 0, sw_gamma = 0, sw_xi = 0, sw_eta = 0;
  std::vector<double> phi;  // per fitness target

  mutable std::vector<Mat3> affines_cache;

  // The Ceres problem kept between solves: parameter blocks and the E_rigid
  // and E_reg residuals are built once per graph; each solve swaps only the
  // point residuals (fitness and sculpt).
  std::unique_ptr<ceres::Problem> problem;
  std::vector<ceres::ResidualBlockId> point_blocks;
  std::shared_ptr<ceres::ParameterBlockOrdering> ordering;

  void build_structure() {
    ceres::Problem::Options popt;
    popt.enable_fast_removal = true;
    problem = std::make_unique<ceres::Problem>(popt);
    point_blocks.clear();
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      problem->AddParameterBlock(A[i].data(), 9);
      problem->AddParameterBlock(delta[i].data(), 3);
      problem->AddResidualBlock(new detail::RigidCost(&sw_alpha), nullptr, A[i].data());
      for (int j : edges[i]) {
        const std::size_t jj = static_cast<std::size_t>(j);
        problem->AddResidualBlock(new detail::RegCost(nodes[jj] - nodes[i], &sw_beta), nullptr, A[i].data(),
                                  delta[i].data(), delta[jj].data());
      }
    }
    problem->AddParameterBlock(quat.data(), 4, new ceres::EigenQuaternionManifold());
    problem->AddParameterBlock(T.data(), 3);
    // The global R and T touch every fitness residual: eliminated early they
    // would make the whole normal matrix dense. Order them last.
    ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      ordering->AddElementToGroup(A[i].data(), 0);
      ordering->AddElementToGroup(delta[i].data(), 0);
    }
    ordering->AddElementToGroup(quat.data(), 1);
    ordering->AddElementToGroup(T.data(), 1);
  }

  Skin skin_of(const Vec3& pn) const {
    Skin s;
    if (nodes.empty()) return s;
    const int ell = std::max(1, gopt.ell);
    std::vector<double> d;
    const std::vector<int> nn = node_index.nearest(pn, ell + 1, &d);
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(ell), nn.size());
    double theta = nn.size() > k ? d[k] : (d.empty() ? 0.0 : d.back() * 1.5);
    double sum = 0;
    for (std::size_t i = 0; i < k; ++i) {
      const double wi = theta > 0 ? std::max(0.0, 1.0 - d[i] / theta) : 1.0;
      s.node.push_back(nn[i]);
      s.w.push_back(wi);
      sum += wi;
    }
    if (!(sum > 0)) {
      // All nodes at the same distance as the (ell+1)-th: weigh them equally.
      for (double& w : s.w) w = 1.0;
      sum = static_cast<double>(s.w.size());
    }
    for (double& w : s.w) w /= sum;
    return s;
  }

  Mat3 R() const { return Eigen::Quaterniond(quat[3], quat[0], quat[1], quat[2]).normalized().toRotationMatrix(); }

  Vec3 local(const Skin& s, const Vec3& pn) const {
    Vec3 q = Vec3::Zero();
    for (std::size_t m = 0; m < s.node.size(); ++m) {
      const std::size_t n = static_cast<std::size_t>(s.node[m]);
      const Eigen::Map<const Mat3> Am(A[n].data());
      const Eigen::Map<const Vec3> dm(delta[n].data());
      q += s.w[m] * (Am * (pn - nodes[n]) + nodes[n] + dm);
    }
    if (s.node.empty()) q = pn;
    return q;
  }

  Vec3 global_n(const Skin& s, const Vec3& pn) const {
    return R() * local(s, pn) + Eigen::Map<const Vec3>(T.data());
  }

  Vec3 to_scene(const Vec3& xn) const { return chi + L * xn; }
  Vec3 to_norm(const Vec3& x) const { return (x - chi) / L; }

  void reset() {
    A.assign(nodes.size(), {1, 0, 0, 0, 1, 0, 0, 0, 1});
    delta.assign(nodes.size(), {0, 0, 0});
    quat = {0, 0, 0, 1};
    T = {0, 0, 0};
  }

  double rigid_energy() const {
    double e = 0;
    for (const auto& a : A) {
      const Eigen::Map<const Vec3> a1(a.data()), a2(a.data() + 3), a3(a.data() + 6);
      e += std::pow(a1.dot(a2), 2) + std::pow(a1.dot(a3), 2) + std::pow(a2.dot(a3), 2) +
           std::pow(1 - a1.dot(a1), 2) + std::pow(1 - a2.dot(a2), 2) + std::pow(1 - a3.dot(a3), 2);
    }
    return e;
  }
  double reg_energy() const {
    double e = 0;
    for (std::size_t i = 0; i < nodes.size(); ++i)
      for (int j : edges[i]) {
        const std::size_t jj = static_cast<std::size_t>(j);
        const Vec3 d = nodes[jj] - nodes[i];
        const Vec3 r = Eigen::Map<const Mat3>(A[i].data()) * d - d + Eigen::Map<const Vec3>(delta[i].data()) -
                       Eigen::Map<const Vec3>(delta[jj].data());
        e += r.squaredNorm();
      }
    return e;
  }
};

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
    h *= 1.25;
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
  s.problem.reset();  // parameter blocks point into A and delta: rebuilt lazily
  s.point_blocks.clear();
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
  // Normalised units (chi = 0): y_n = s R x_n + (s R chi + t - chi) / L; the
  // local part q(x) = s x (A_i = s I, delta_i = (s - 1) g_i), then R q + T.
  const Eigen::Quaterniond q(R);
  s.quat = {q.x(), q.y(), q.z(), q.w()};
  const Vec3 Tn = (scale * R * s.chi + M.translation() - s.chi) / s.L;
  s.T = {Tn.x(), Tn.y(), Tn.z()};
  for (std::size_t i = 0; i < s.nodes.size(); ++i) {
    s.A[i] = {scale, 0, 0, 0, scale, 0, 0, 0, scale};
    const Vec3 d = (scale - 1.0) * s.nodes[i];
    s.delta[i] = {d.x(), d.y(), d.z()};
  }
}

std::size_t DeformationSolver::point_count() const { return impl_->points.size(); }
std::size_t DeformationSolver::node_count() const { return impl_->nodes.size(); }
const std::vector<Vec3>& DeformationSolver::nodes() const { return impl_->nodes; }

Vec3 DeformationSolver::deformed_point(int i) const {
  const Impl& s = *impl_;
  const std::size_t k = static_cast<std::size_t>(i);
  return s.to_scene(s.global_n(s.skins[k], s.points[k]));
}

Vec3 DeformationSolver::deform(const Vec3& p) const {
  const Impl& s = *impl_;
  const Vec3 pn = s.to_norm(p);
  return s.to_scene(s.global_n(s.skin_of(pn), pn));
}

Mat3 DeformationSolver::jacobian_at(const Vec3& p) const {
  const Impl& s = *impl_;
  const Skin sk = s.skin_of(s.to_norm(p));
  Mat3 J = Mat3::Zero();
  for (std::size_t m = 0; m < sk.node.size(); ++m)
    J += sk.w[m] * Eigen::Map<const Mat3>(s.A[static_cast<std::size_t>(sk.node[m])].data());
  if (sk.node.empty()) J = Mat3::Identity();
  return s.R() * J;
}

Mat3 DeformationSolver::point_jacobian(int i) const {
  const Impl& s = *impl_;
  const Skin& sk = s.skins.at(static_cast<std::size_t>(i));
  Mat3 J = Mat3::Zero();
  for (std::size_t m = 0; m < sk.node.size(); ++m)
    J += sk.w[m] * Eigen::Map<const Mat3>(s.A[static_cast<std::size_t>(sk.node[m])].data());
  if (sk.node.empty()) J = Mat3::Identity();
  return s.R() * J;
}

const std::vector<double>& DeformationSolver::confidences() const { return impl_->phi; }
Mat3 DeformationSolver::rotation() const { return impl_->R(); }
Vec3 DeformationSolver::translation() const {
  // rho(x) = chi + L (R (x - chi)/L + T) in scene units: R (x - chi) + chi + L T.
  return impl_->L * Eigen::Map<const Vec3>(impl_->T.data());
}
Vec3 DeformationSolver::center_of_mass() const { return impl_->chi; }

const std::vector<Mat3>& DeformationSolver::node_affines() const {
  impl_->affines_cache.clear();
  for (const auto& a : impl_->A) impl_->affines_cache.push_back(Eigen::Map<const Mat3>(a.data()));
  return impl_->affines_cache;
}

std::vector<Vec3> DeformationSolver::node_translations() const {
  std::vector<Vec3> out;
  for (const auto& d : impl_->delta) out.push_back(impl_->L * Eigen::Map<const Vec3>(d.data()));
  return out;
}

DeformationReport DeformationSolver::solve(std::vector<PointTarget> fitness, const std::vector<PointTarget>& sculpt,
                                           const DeformationSolveOptions& options,
                                           const CorrespondenceUpdate& update) {
  Impl& s = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  DeformationReport report;
  if (!options.warm_start) s.reset();
  const int np = static_cast<int>(s.points.size());
  auto valid = [np](const PointTarget& t) { return t.point >= 0 && t.point < np && t.target.allFinite(); };
  fitness.erase(std::remove_if(fitness.begin(), fitness.end(), [&](const PointTarget& t) { return !valid(t); }),
                fitness.end());
  std::vector<PointTarget> sc;
  for (const PointTarget& t : sculpt)
    if (valid(t)) sc.push_back(t);
  if (s.nodes.empty() || (fitness.empty() && sc.empty())) {
    s.phi.assign(fitness.size(), 1.0);
    report.converged = true;
    return report;
  }

  EnergyWeights w = options.weights;
  s.sw_alpha = std::sqrt(w.alpha);
  s.sw_beta = std::sqrt(w.beta);
  s.sw_gamma = std::sqrt(w.gamma);
  s.sw_xi = std::sqrt(w.xi);
  s.phi.assign(fitness.size(), 1.0);

  const bool ref = options.reference;
  std::unique_ptr<ceres::Problem> ref_problem;  // reference: rebuilt for every solve
  std::vector<std::array<double, 1>> phi_param;  // reference: phi as parameters
  if (!ref && !s.problem) s.build_structure();
  ceres::Problem* problem = s.problem.get();
  if (!ref) {
    for (ceres::ResidualBlockId id : s.point_blocks) problem->RemoveResidualBlock(id);
    s.point_blocks.clear();
  }

  // Representatives of the fitness targets and how many targets each stands for.
  std::vector<int> rep_of;        // fitness index -> representative slot
  std::vector<int> rep_target;    // slot -> fitness index
  std::vector<double> rep_count;  // slot -> multiplicity
  auto thin = [&]() {
    rep_of.assign(fitness.size(), -1);
    rep_target.clear();
    rep_count.clear();
    const double cap = options.max_fitness_per_node * static_cast<double>(s.nodes.size());
    if (ref || options.max_fitness_per_node <= 0 || static_cast<double>(fitness.size()) <= cap ||
        !(s.node_spacing > 0)) {
      for (std::size_t c = 0; c < fitness.size(); ++c) {
        rep_of[c] = static_cast<int>(c);
        rep_target.push_back(static_cast<int>(c));
        rep_count.push_back(1.0);
      }
      return;
    }
    // One representative per cell of half the node spacing, in the source and
    // in the target (targets far apart are never merged).
    const double cell = 0.5 * s.node_spacing;
    std::map<std::array<long long, 6>, int> slot;
    for (std::size_t c = 0; c < fitness.size(); ++c) {
      const Vec3& p = s.points[static_cast<std::size_t>(fitness[c].point)];
      const Vec3 q = s.to_norm(fitness[c].target);
      std::array<long long, 6> key;
      for (int k = 0; k < 3; ++k) {
        key[static_cast<std::size_t>(k)] = static_cast<long long>(std::floor(p[k] / cell));
        key[static_cast<std::size_t>(k + 3)] = static_cast<long long>(std::floor(q[k] / cell));
      }
      auto it = slot.find(key);
      if (it == slot.end()) {
        it = slot.emplace(key, static_cast<int>(rep_target.size())).first;
        rep_target.push_back(static_cast<int>(c));
        rep_count.push_back(0.0);
      }
      rep_of[c] = it->second;
      rep_count[static_cast<std::size_t>(it->second)] += 1.0;
    }
  };
  // A point residual: analytic (PointCost, phi read through a pointer) or, in
  // the reference configuration, autodiff with phi as a parameter block.
  auto add_point = [&](const PointTarget& t, const double* sw, std::size_t fit_index, bool is_fitness,
                       double multiplicity) {
    const Skin& sk = s.skins[static_cast<std::size_t>(t.point)];
    std::vector<Vec3> g;
    std::vector<double*> blocks;
    for (int n : sk.node) {
      g.push_back(s.nodes[static_cast<std::size_t>(n)]);
      blocks.push_back(s.A[static_cast<std::size_t>(n)].data());
      blocks.push_back(s.delta[static_cast<std::size_t>(n)].data());
    }
    blocks.push_back(s.quat.data());
    blocks.push_back(s.T.data());
    const Vec3 p = s.points[static_cast<std::size_t>(t.point)];
    const Vec3 target = s.to_norm(t.target);
    if (!ref) {
      s.point_blocks.push_back(problem->AddResidualBlock(
          new detail::PointCost(p, target, sk.w, std::move(g), sw, is_fitness ? &s.phi[fit_index] : nullptr,
                                multiplicity),
          nullptr, blocks));
      return;
    }
    auto* f = new ceres::DynamicAutoDiffCostFunction<detail::NaivePoint, 4>(
        new detail::NaivePoint{p, target, sk.w, g, sw, is_fitness, multiplicity});
    for (std::size_t m = 0; m < sk.node.size(); ++m) {
      f->AddParameterBlock(9);
      f->AddParameterBlock(3);
    }
    f->AddParameterBlock(4);
    f->AddParameterBlock(3);
    if (is_fitness) {
      f->AddParameterBlock(1);
      blocks.push_back(phi_param[fit_index].data());
    }
    f->SetNumResiduals(3);
    problem->AddResidualBlock(f, nullptr, blocks);
    if (is_fitness) {
      problem->AddResidualBlock(new ceres::AutoDiffCostFunction<detail::NaiveConf, 1, 1>(
                                    new detail::NaiveConf{&s.sw_eta, multiplicity}),
                                nullptr, phi_param[fit_index].data());
      problem->SetParameterLowerBound(phi_param[fit_index].data(), 0, 0.0);
      problem->SetParameterUpperBound(phi_param[fit_index].data(), 0, 1.0);
    }
  };
  auto build = [&]() {
    s.phi.resize(fitness.size(), 1.0);
    thin();
    if (ref) {
      // The naive set-up: a new problem with every residual, autodiff.
      ref_problem = std::make_unique<ceres::Problem>();
      problem = ref_problem.get();
      phi_param.assign(fitness.size(), {1.0});
      for (std::size_t c = 0; c < fitness.size(); ++c) phi_param[c][0] = s.phi[c];
      for (std::size_t i = 0; i < s.nodes.size(); ++i) {
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<detail::NaiveRigid, 6, 9>(
                                      new detail::NaiveRigid{&s.sw_alpha}),
                                  nullptr, s.A[i].data());
        for (int j : s.edges[i]) {
          const std::size_t jj = static_cast<std::size_t>(j);
          problem->AddResidualBlock(new ceres::AutoDiffCostFunction<detail::NaiveReg, 3, 9, 3, 3>(
                                        new detail::NaiveReg{s.nodes[jj] - s.nodes[i], &s.sw_beta}),
                                    nullptr, s.A[i].data(), s.delta[i].data(), s.delta[jj].data());
        }
      }
      problem->AddParameterBlock(s.quat.data(), 4, new ceres::EigenQuaternionManifold());
      problem->AddParameterBlock(s.T.data(), 3);
    } else {
      for (ceres::ResidualBlockId id : s.point_blocks) problem->RemoveResidualBlock(id);
      s.point_blocks.clear();
    }
    for (std::size_t r = 0; r < rep_target.size(); ++r) {
      const std::size_t c = static_cast<std::size_t>(rep_target[r]);
      add_point(fitness[c], &s.sw_gamma, c, true, rep_count[r]);
    }
    for (const PointTarget& t : sc) add_point(t, &s.sw_xi, 0, false, 1.0);
  };
  build();

  ceres::Solver::Options sopt;
  if (!ref) {
    sopt.minimizer_type = ceres::TRUST_REGION;
    sopt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    sopt.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    sopt.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    sopt.num_threads = std::max(1, options.num_threads);
    sopt.max_num_iterations = std::max(1, options.lm_iterations);
    sopt.function_tolerance = 1e-12;
    sopt.gradient_tolerance = 1e-14;
    sopt.parameter_tolerance = 1e-12;
    sopt.linear_solver_ordering = s.ordering;
  }
  sopt.logging_type = ceres::SILENT;
  sopt.minimizer_progress_to_stdout = false;

  auto residual2 = [&](const PointTarget& t) {
    const std::size_t k = static_cast<std::size_t>(t.point);
    return (s.global_n(s.skins[k], s.points[k]) - s.to_norm(t.target)).squaredNorm();
  };
  auto energy = [&]() {
    // The energy the solver minimises: over the representatives, each counted
    // as many times as the targets it stands for.
    double fit = 0, conf = 0, scul = 0;
    for (std::size_t r = 0; r < rep_target.size(); ++r) {
      const std::size_t c = static_cast<std::size_t>(rep_target[r]);
      const double ph = ref ? phi_param[c][0] : s.phi[c];
      fit += rep_count[r] * ph * ph * residual2(fitness[c]);
      conf += rep_count[r] * std::pow(1.0 - ph * ph, 2);
    }
    for (const PointTarget& t : sc) scul += residual2(t);
    return w.alpha * s.rigid_energy() + w.beta * s.reg_energy() + w.gamma * fit + w.eta * conf + w.xi * scul;
  };

  // Ceres' timing summary on stderr, for profiling (AUTOSCULPT_DEBUG_SOLVER=1).
  const bool debug = std::getenv("AUTOSCULPT_DEBUG_SOLVER") != nullptr;
  s.sw_eta = std::sqrt(w.eta);
  double prev = energy();
  for (int it = 0; it < options.max_outer_iterations; ++it) {
    ceres::Solver::Summary summary;
    ceres::Solve(sopt, problem, &summary);
    report.lm_iterations += static_cast<int>(summary.iterations.size());
    if (debug)
      std::fprintf(stderr, "solve[%d nodes, %d params, %d blocks]: pre %.2f ms, min %.2f ms (jac %.2f, lin %.2f, res %.2f), post %.2f ms, total %.2f ms, it %zu\n",
                   static_cast<int>(s.nodes.size()), summary.num_parameters, summary.num_residual_blocks, 1e3 * summary.preprocessor_time_in_seconds, 1e3 * summary.minimizer_time_in_seconds,
                   1e3 * summary.jacobian_evaluation_time_in_seconds, 1e3 * summary.linear_solver_time_in_seconds,
                   1e3 * summary.residual_evaluation_time_in_seconds, 1e3 * summary.postprocessor_time_in_seconds,
                   1e3 * summary.total_time_in_seconds, summary.iterations.size());
    if (ref) {
      for (std::size_t c = 0; c < fitness.size(); ++c) s.phi[c] = phi_param[c][0];
    } else {
      // Confidences: closed-form optimum of gamma phi^2 r^2 + eta (1 - phi^2)^2.
      for (std::size_t c = 0; c < fitness.size(); ++c) {
        const double u = std::clamp(1.0 - w.gamma * residual2(fitness[c]) / (2.0 * w.eta), 0.0, 1.0);
        s.phi[c] = std::sqrt(u);
      }
    }
    bool changed = false;
    if (update) {
      changed = update(*this, fitness);
      if (changed) {
        std::vector<double> old_phi = s.phi;
        fitness.erase(std::remove_if(fitness.begin(), fitness.end(), [&](const PointTarget& t) { return !valid(t); }),
                      fitness.end());
        s.phi.assign(fitness.size(), 1.0);
        for (std::size_t c = 0; c < fitness.size() && c < old_phi.size(); ++c) s.phi[c] = old_phi[c];
        build();
      }
    }
    const double e = energy();
    report.energy.push_back(e * s.L * s.L);
    ++report.outer_iterations;
    const bool flat = std::abs(e - prev) < options.relative_tolerance * (1.0 + e);
    prev = e;
    if (flat && !changed) {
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
      prev = energy();
    }
  }
  if (ref) ref_problem.reset();
  report.final_energy = prev * s.L * s.L;
  report.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace autosculpt
