// Speed of the brush predictor's robust global alignment
// (src/predict/robust_alignment.h): G stroke correspondences ("groups") of 50
// point pairs each, 80% under one similarity with noise (1% of the scene),
// 20% under a wrong one (wrongly matched strokes).
//
//   build/bin/bench_alignment [--benchmark_filter=...]
//
// BM_Moments: detail::robust_similarity (per-group moments, O(1) fit and
// O(groups) ranking per candidate, then a few O(points) passes: the 8 best
// rescored exactly, the refinements). BM_PerPoint: the version it replaced, kept
// below as the baseline (every candidate fitted and scored over all points,
// O(groups^2 points)), run in the same process so that the speed-up is a ratio.
// Both at 20, 40 and 80 groups (candidates capped at 300 in both). Times are
// the thread's CPU time (the machine is shared). BM_Moments' counters compare
// its result with the baseline's on the same input: rel_diff (relative
// difference of the transforms) and same_drops (1 when both drop the same
// groups at the predictor's 4 tau cut).
#include <benchmark/benchmark.h>

#include <cmath>
#include <ctime>
#include <random>
#include <vector>

#include "predict/robust_alignment.h"

using namespace autosculpt;

namespace {

double thread_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The O(groups^2 points) version, as brush_predictor.cpp had it before the moments.
Eigen::Affine3d per_point_robust_similarity(const std::vector<Vec3>& src, const std::vector<Vec3>& dst,
                                            const std::vector<int>& group, int groups, double tau,
                                            std::vector<double>* group_residual) {
  std::vector<std::vector<int>> members(static_cast<std::size_t>(groups));
  for (std::size_t i = 0; i < group.size(); ++i) members[static_cast<std::size_t>(group[i])].push_back(static_cast<int>(i));
  auto residuals = [&](const Eigen::Affine3d& t) {
    std::vector<double> r(static_cast<std::size_t>(groups), 0.0);
    for (int k = 0; k < groups; ++k) {
      const auto& m = members[static_cast<std::size_t>(k)];
      for (int i : m) r[static_cast<std::size_t>(k)] += (t * src[static_cast<std::size_t>(i)] - dst[static_cast<std::size_t>(i)]).norm();
      if (!m.empty()) r[static_cast<std::size_t>(k)] /= static_cast<double>(m.size());
    }
    return r;
  };
  auto score = [&](const std::vector<double>& r) {
    double sc = 0;
    for (int k = 0; k < groups; ++k)
      sc += static_cast<double>(members[static_cast<std::size_t>(k)].size()) * std::exp(-std::pow(r[static_cast<std::size_t>(k)] / tau, 2));
    return sc;
  };
  auto fit_groups = [&](const std::vector<double>& gw) {
    std::vector<double> w(src.size());
    for (std::size_t i = 0; i < src.size(); ++i) w[i] = gw[static_cast<std::size_t>(group[i])];
    return detail::fit_similarity(src, dst, w);
  };
  Eigen::Affine3d best = Eigen::Affine3d::Identity();
  double best_score = score(residuals(best));
  std::vector<double> gw(static_cast<std::size_t>(groups));
  int tried = 0;
  for (int a = 0; a < groups && tried < 300; ++a)
    for (int b = a; b < groups && tried < 300; ++b, ++tried) {
      std::fill(gw.begin(), gw.end(), 0.0);
      gw[static_cast<std::size_t>(a)] = gw[static_cast<std::size_t>(b)] = 1.0;
      const Eigen::Affine3d t = fit_groups(gw);
      const double sc = score(residuals(t));
      if (sc > best_score * (1 + 1e-12)) {
        best_score = sc;
        best = t;
      }
    }
  for (int it = 0; it < 4; ++it) {
    const std::vector<double> r = residuals(best);
    for (int k = 0; k < groups; ++k) gw[static_cast<std::size_t>(k)] = std::exp(-std::pow(r[static_cast<std::size_t>(k)] / tau, 2));
    const Eigen::Affine3d t = fit_groups(gw);
    if (score(residuals(t)) >= best_score) {
      best_score = score(residuals(t));
      best = t;
    }
  }
  if (group_residual) *group_residual = residuals(best);
  return best;
}

struct Scene {
  std::vector<Vec3> src, dst;
  std::vector<int> group;
  int groups = 0;
  double tau = 0.1;
};

Scene make_scene(int groups) {
  std::mt19937 rng(static_cast<std::uint32_t>(groups));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  Eigen::Affine3d good = Eigen::Affine3d::Identity(), bad = Eigen::Affine3d::Identity();
  good.linear() = 1.2 * Eigen::AngleAxisd(0.5, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  good.translation() = Vec3(0.3, -0.1, 0.2);
  bad.linear() = Eigen::AngleAxisd(-0.8, Vec3(0, 1, -1).normalized()).toRotationMatrix();
  bad.translation() = Vec3(-0.8, 1.2, 0.4);
  Scene s;
  s.groups = groups;
  for (int k = 0; k < groups; ++k) {
    const Eigen::Affine3d& t = (k % 5 == 4) ? bad : good;
    const Vec3 c(u(rng), u(rng), u(rng));
    const Vec3 d = Vec3(u(rng), u(rng), u(rng)).normalized();
    for (int i = 0; i < 50; ++i) {
      const Vec3 x = c + 0.01 * i * d + 0.02 * Vec3(u(rng), u(rng), u(rng));
      s.src.push_back(x);
      s.dst.push_back(t * x + Vec3(noise(rng), noise(rng), noise(rng)));
      s.group.push_back(k);
    }
  }
  return s;
}

void BM_PerPoint(benchmark::State& state) {
  const Scene s = make_scene(static_cast<int>(state.range(0)));
  std::vector<double> res;
  for (auto _ : state) {
    const double t0 = thread_seconds();
    const Eigen::Affine3d t = per_point_robust_similarity(s.src, s.dst, s.group, s.groups, s.tau, &res);
    state.SetIterationTime(thread_seconds() - t0);
    benchmark::DoNotOptimize(t.matrix().data());
  }
  state.counters["points"] = static_cast<double>(s.src.size());
}

void BM_Moments(benchmark::State& state) {
  const Scene s = make_scene(static_cast<int>(state.range(0)));
  detail::RobustAlignmentResult r;
  for (auto _ : state) {
    const double t0 = thread_seconds();
    r = detail::robust_similarity(s.src, s.dst, s.group, s.groups, s.tau);
    state.SetIterationTime(thread_seconds() - t0);
    benchmark::DoNotOptimize(r.transform.matrix().data());
  }
  std::vector<double> old_res;
  const Eigen::Affine3d old = per_point_robust_similarity(s.src, s.dst, s.group, s.groups, s.tau, &old_res);
  bool same = true;
  for (int k = 0; k < s.groups; ++k)
    same = same && (r.group_residual[static_cast<std::size_t>(k)] > 4 * s.tau) == (old_res[static_cast<std::size_t>(k)] > 4 * s.tau);
  state.counters["points"] = static_cast<double>(s.src.size());
  state.counters["rel_diff"] = (r.transform.matrix() - old.matrix()).norm() / old.matrix().norm();
  state.counters["same_drops"] = same ? 1.0 : 0.0;
}

}  // namespace

BENCHMARK(BM_PerPoint)->Arg(20)->Arg(40)->Arg(80)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Moments)->Arg(20)->Arg(40)->Arg(80)->UseManualTime()->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
