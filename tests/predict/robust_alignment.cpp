// The robust global similarity of the brush predictor (predict/robust_alignment.h).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "predict/robust_alignment.h"

using namespace autosculpt;
using namespace autosculpt::detail;

namespace {

Eigen::Affine3d similarity(double angle, const Vec3& axis, double scale, const Vec3& translation) {
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  t.linear() = scale * Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  t.translation() = translation;
  return t;
}

double relative_difference(const Eigen::Affine3d& a, const Eigen::Affine3d& b) {
  return (a.matrix() - b.matrix()).norm() / b.matrix().norm();
}

// `groups` strokes of `per_group` samples: short noisy arcs around random
// centres in [-1, 1]^3 (a scene of length about 1).
struct Scene {
  std::vector<Vec3> src;
  std::vector<int> group;
};

Scene strokes(int groups, int per_group, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scene s;
  for (int k = 0; k < groups; ++k) {
    const Vec3 c(u(rng), u(rng), u(rng));
    const Vec3 d = Vec3(u(rng), u(rng), u(rng)).normalized();
    const Vec3 e = d.cross(Vec3(u(rng), u(rng), u(rng))).normalized();
    for (int i = 0; i < per_group; ++i) {
      const double a = 0.4 * i / per_group;
      s.src.push_back(c + a * d + 0.5 * a * a * e + 0.01 * Vec3(u(rng), u(rng), u(rng)));
      s.group.push_back(k);
    }
  }
  return s;
}

std::vector<Vec3> mapped(const std::vector<Vec3>& pts, const Eigen::Affine3d& t) {
  std::vector<Vec3> out;
  for (const Vec3& p : pts) out.push_back(t * p);
  return out;
}

bool finite(const RobustAlignmentResult& r) {
  if (!r.transform.matrix().allFinite()) return false;
  for (double x : r.group_residual)
    if (std::isnan(x)) return false;
  return true;
}

}  // namespace

TEST_CASE("the similarity fitted from moments equals the per-point fit", "[predict][alignment]") {
  const Scene s = strokes(6, 20, 7);
  const Eigen::Affine3d T = similarity(0.7, Vec3(1, 2, 3), 1.3, Vec3(0.5, -0.2, 0.3));
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<Vec3> dst = mapped(s.src, T);
  for (Vec3& p : dst) p += Vec3(noise(rng), noise(rng), noise(rng));

  SECTION("unit weights") {
    const Eigen::Affine3d a = fit_similarity(moments_of(s.src, dst));
    const Eigen::Affine3d b = fit_similarity(s.src, dst, std::vector<double>(s.src.size(), 1.0));
    CHECK(relative_difference(a, b) < 1e-9);
  }
  SECTION("weights per group, as the robust fit sums them") {
    const std::vector<double> gw = {1.0, 0.5, 0.0, 2.0, 1e-3, 0.25};
    std::vector<GroupMoments> gm(gw.size());
    std::vector<double> w;
    for (std::size_t i = 0; i < s.src.size(); ++i) {
      gm[static_cast<std::size_t>(s.group[i])].add(s.src[i], dst[i]);
      w.push_back(gw[static_cast<std::size_t>(s.group[i])]);
    }
    GroupMoments m;
    for (std::size_t k = 0; k < gw.size(); ++k) m.add(gm[k], gw[k]);
    CHECK(relative_difference(fit_similarity(m), fit_similarity(s.src, dst, w)) < 1e-9);
  }
  SECTION("a single straight stroke (the nudge keeps the unspanned directions)") {
    std::vector<Vec3> a, b;
    for (int i = 0; i < 30; ++i) {
      a.push_back(Vec3(0.2, 0.1, -0.3) + 0.05 * i * Vec3(1, 0.5, 0.2));
      b.push_back(T * a.back());
    }
    CHECK(relative_difference(fit_similarity(moments_of(a, b)), fit_similarity(a, b, std::vector<double>(a.size(), 1.0))) <
          1e-9);
  }
  SECTION("the RMS residual in closed form") {
    const Eigen::Affine3d U = similarity(-0.3, Vec3(0, 1, 1), 0.8, Vec3(0.1, 0.2, 0.3));
    double e = 0;
    for (std::size_t i = 0; i < s.src.size(); ++i) e += (U * s.src[i] - dst[i]).squaredNorm();
    const double rms = std::sqrt(e / static_cast<double>(s.src.size()));
    CHECK(rms_residual(moments_of(s.src, dst), U) == Approx(rms).epsilon(1e-9));
  }
}

TEST_CASE("the robust similarity recovers the motion of the right groups and rejects the wrong ones",
          "[predict][alignment]") {
  const int good = 10, bad = 3;
  const Scene s = strokes(good + bad, 25, 11);
  const Eigen::Affine3d T = similarity(0.7, Vec3(1, 2, 3), 1.3, Vec3(0.5, -0.2, 0.3));
  const Eigen::Affine3d W = similarity(-0.9, Vec3(0, 1, -1), 0.9, Vec3(-1.0, 1.5, 0.4));
  std::vector<Vec3> dst, inlier_src, inlier_dst;
  for (std::size_t i = 0; i < s.src.size(); ++i) {
    const bool right = s.group[i] < good;
    dst.push_back((right ? T : W) * s.src[i]);
    if (right) {
      inlier_src.push_back(s.src[i]);
      inlier_dst.push_back(dst.back());
    }
  }
  const double tau = 0.1;
  const RobustAlignmentResult r = robust_similarity(s.src, dst, s.group, good + bad, tau);
  REQUIRE(r.group_residual.size() == static_cast<std::size_t>(good + bad));

  // fit_similarity's identity nudge (1e-3 of the variance) biases even an exact
  // fit by a few 1e-3 (angle towards 0, scale upwards by about 3e-3 even for
  // the identity): the robust fit recovers the fit to the right groups alone
  // to 1e-6, and so the true similarity up to that bias.
  const Eigen::Affine3d inliers =
      fit_similarity(inlier_src, inlier_dst, std::vector<double>(inlier_src.size(), 1.0));
  CHECK(relative_difference(r.transform, inliers) < 1e-6);
  CHECK(relative_difference(inliers, T) < 5e-3);
  CHECK(relative_difference(r.transform, T) < 5e-3);
  for (int k = 0; k < good; ++k) CHECK(r.group_residual[static_cast<std::size_t>(k)] < 0.1 * tau);
  for (int k = good; k < good + bad; ++k) CHECK(r.group_residual[static_cast<std::size_t>(k)] > 4 * tau);

}

TEST_CASE("the robust similarity is scale-free", "[predict][alignment]") {
  const int good = 10, bad = 3;
  const Scene s = strokes(good + bad, 25, 5);
  const Eigen::Affine3d T = similarity(0.7, Vec3(1, 2, 3), 1.3, Vec3(0.5, -0.2, 0.3));
  const Eigen::Affine3d W = similarity(-0.9, Vec3(0, 1, -1), 0.9, Vec3(-1.0, 1.5, 0.4));
  std::vector<Vec3> dst;
  for (std::size_t i = 0; i < s.src.size(); ++i) dst.push_back((s.group[i] < good ? T : W) * s.src[i]);
  const RobustAlignmentResult r1 = robust_similarity(s.src, dst, s.group, good + bad, 0.1);
  std::vector<Vec3> src_k = s.src, dst_k = dst;
  for (Vec3& p : src_k) p *= 1000;
  for (Vec3& p : dst_k) p *= 1000;
  const RobustAlignmentResult rk = robust_similarity(src_k, dst_k, s.group, good + bad, 100.0);
  CHECK((rk.transform.linear() - r1.transform.linear()).norm() < 1e-9 * r1.transform.linear().norm());
  CHECK((rk.transform.translation() - 1000 * r1.transform.translation()).norm() <
        1e-9 * 1000 * r1.transform.translation().norm());
  for (std::size_t k = 0; k < r1.group_residual.size(); ++k)
    CHECK(rk.group_residual[k] == Approx(1000 * r1.group_residual[k]).epsilon(1e-9).margin(1e-9));
}

TEST_CASE("the robust similarity of degenerate input is finite", "[predict][alignment]") {
  SECTION("no points") {
    const RobustAlignmentResult r = robust_similarity({}, {}, {}, 0, 0.1);
    CHECK(r.transform.isApprox(Eigen::Affine3d::Identity()));
    CHECK(r.group_residual.empty());
    const RobustAlignmentResult r3 = robust_similarity({}, {}, {}, 3, 0.1);
    CHECK(r3.transform.isApprox(Eigen::Affine3d::Identity()));
    CHECK(r3.group_residual == std::vector<double>(3, 0.0));
  }
  SECTION("one group of one point: the translation between them") {
    const RobustAlignmentResult r = robust_similarity({Vec3(1, 2, 3)}, {Vec3(1.01, 2, 3)}, {0}, 1, 0.1);
    REQUIRE(finite(r));
    CHECK(r.transform.linear().isApprox(Mat3::Identity()));
    CHECK((r.transform * Vec3(1, 2, 3) - Vec3(1.01, 2, 3)).norm() < 1e-12);
    CHECK(r.group_residual[0] < 1e-12);
  }
  SECTION("all points identical") {
    const std::vector<Vec3> src(12, Vec3(0.3, -0.7, 2.1)), dst(12, Vec3(0.35, -0.7, 2.1));
    std::vector<int> group;
    for (int i = 0; i < 12; ++i) group.push_back(i % 4);
    const RobustAlignmentResult r = robust_similarity(src, dst, group, 4, 0.1);
    REQUIRE(finite(r));
    CHECK((r.transform * src[0] - dst[0]).norm() < 1e-12);
    const RobustAlignmentResult same = robust_similarity(src, src, group, 4, 0.1);
    REQUIRE(finite(same));
    CHECK(same.transform.isApprox(Eigen::Affine3d::Identity()));
  }
  SECTION("tau not positive: the identity") {
    const Scene s = strokes(3, 5, 1);
    const RobustAlignmentResult r = robust_similarity(s.src, mapped(s.src, similarity(0.2, Vec3(0, 0, 1), 1.1, Vec3(1, 0, 0))),
                                                      s.group, 3, 0.0);
    REQUIRE(finite(r));
    CHECK(r.transform.isApprox(Eigen::Affine3d::Identity()));
  }
  SECTION("a non-finite pair: left out of the fit, its group reported as not explained") {
    const Scene s = strokes(4, 10, 2);
    const Eigen::Affine3d T = similarity(0.3, Vec3(0, 1, 0), 1.1, Vec3(0.2, 0, 0));
    std::vector<Vec3> dst = mapped(s.src, T);
    dst[3] = Vec3(std::nan(""), 0, 0);
    const RobustAlignmentResult r = robust_similarity(s.src, dst, s.group, 4, 0.1);
    REQUIRE(finite(r));
    CHECK(std::isinf(r.group_residual[0]));
    CHECK(r.group_residual[1] < 0.01);
  }
}
