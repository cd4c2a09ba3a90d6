#include "predict/robust_alignment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/SVD>

#include "autosculpt/core/error.h"

namespace autosculpt::detail {

namespace {

// The similarity from the centroids, the cross-covariance H = sum w (x - cs)(y - cd)^T
// and the source variance var = sum w |x - cs|^2: the part both fits share, so
// that they agree by construction.
Eigen::Affine3d similarity_from(const Vec3& cs, const Vec3& cd, Mat3 H, double var) {
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  H += 1e-3 * (var + 1e-300) * Mat3::Identity();
  Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  const Mat3 R = svd.matrixV() * D * svd.matrixU().transpose();
  double scale = 1.0;
  if (var > 0) {
    const double sv = (svd.singularValues().asDiagonal() * D).trace();
    scale = std::clamp(sv / var, 0.2, 5.0);
  }
  t.linear() = scale * R;
  t.translation() = cd - scale * R * cs;
  if (!t.matrix().allFinite()) return Eigen::Affine3d::Identity();
  return t;
}

double sq(double x) { return x * x; }

// Candidates rescored by their exact mean-residual score after the RMS ranking.
constexpr std::size_t kRescored = 8;

// The RMS residual of a group under T x = L x + t, with what depends on T
// alone computed once: sum |L x + t - y|^2 = s^2 sxx + syy + w |t|^2
// + 2 t.(L sx) - 2 t.sy - 2 trace(L sxy), L^T L = s^2 I.
struct Residual {
  Mat3 L;
  Vec3 t;
  double s2, tt;
  explicit Residual(const Eigen::Affine3d& T)
      : L(T.linear()), t(T.translation()), s2(L.squaredNorm() / 3.0), tt(t.squaredNorm()) {}
  double operator()(const GroupMoments& m) const {
    if (!(m.w > 0)) return 0.0;
    const double e = s2 * m.sxx + m.syy + m.w * tt + 2.0 * t.dot(L * m.sx - m.sy) - 2.0 * (L * m.sxy).trace();
    return std::sqrt(std::max(0.0, e / m.w));
  }
};

}  // namespace

void GroupMoments::add(const Vec3& x, const Vec3& y) {
  w += 1;
  sx += x;
  sy += y;
  sxy += x * y.transpose();
  sxx += x.squaredNorm();
  syy += y.squaredNorm();
}

void GroupMoments::add(const GroupMoments& m, double weight) {
  w += weight * m.w;
  sx += weight * m.sx;
  sy += weight * m.sy;
  sxy += weight * m.sxy;
  sxx += weight * m.sxx;
  syy += weight * m.syy;
}

GroupMoments moments_of(const std::vector<Vec3>& src, const std::vector<Vec3>& dst) {
  GroupMoments m;
  for (std::size_t i = 0; i < src.size() && i < dst.size(); ++i) m.add(src[i], dst[i]);
  return m;
}

Eigen::Affine3d fit_similarity(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, const std::vector<double>& w) {
  double W = 0;
  Vec3 cs = Vec3::Zero(), cd = Vec3::Zero();
  for (std::size_t i = 0; i < src.size(); ++i) {
    W += w[i];
    cs += w[i] * src[i];
    cd += w[i] * dst[i];
  }
  if (!(W > 0)) return Eigen::Affine3d::Identity();
  cs /= W;
  cd /= W;
  Mat3 H = Mat3::Zero();
  double var = 0;
  for (std::size_t i = 0; i < src.size(); ++i) {
    H += w[i] * (src[i] - cs) * (dst[i] - cd).transpose();
    var += w[i] * (src[i] - cs).squaredNorm();
  }
  return similarity_from(cs, cd, H, var);
}

Eigen::Affine3d fit_similarity(const GroupMoments& m) {
  const double W = m.w;
  if (!(W > 0)) return Eigen::Affine3d::Identity();
  const Vec3 cs = m.sx / W, cd = m.sy / W;
  // Differences of sums: below a few ulps of sxx the variance is rounding, and
  // the points one point (no rotation, no scale to recover).
  double var = m.sxx - W * cs.squaredNorm();
  if (!(var > 64 * std::numeric_limits<double>::epsilon() * m.sxx)) {
    Eigen::Affine3d t = Eigen::Affine3d::Identity();
    t.translation() = cd - cs;
    return t.matrix().allFinite() ? t : Eigen::Affine3d::Identity();
  }
  const Mat3 H = m.sxy - W * cs * cd.transpose();
  return similarity_from(cs, cd, H, var);
}

double rms_residual(const GroupMoments& m, const Eigen::Affine3d& t) {
  return Residual(t)(m);
}

RobustAlignmentResult robust_similarity(const std::vector<Vec3>& src, const std::vector<Vec3>& dst,
                                        const std::vector<int>& group, int groups, double tau) {
  if (src.size() != dst.size() || src.size() != group.size())
    throw Error("robust_similarity: " + std::to_string(src.size()) + " source points, " + std::to_string(dst.size()) +
                " targets and " + std::to_string(group.size()) + " group labels");
  groups = std::max(groups, 0);
  const std::size_t G = static_cast<std::size_t>(groups);
  auto usable = [&](std::size_t i) {
    return group[i] >= 0 && group[i] < groups && src[i].allFinite() && dst[i].allFinite();
  };

  // Moments about the centroids of all usable pairs, so that the differences
  // of sums in the fit and the residuals lose no more than the spread allows.
  Vec3 x0 = Vec3::Zero(), y0 = Vec3::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < src.size(); ++i)
    if (usable(i)) {
      x0 += src[i];
      y0 += dst[i];
      ++n;
    }
  if (n > 0) {
    x0 /= static_cast<double>(n);
    y0 /= static_cast<double>(n);
  }
  std::vector<GroupMoments> gm(G);
  for (std::size_t i = 0; i < src.size(); ++i)
    if (usable(i)) gm[static_cast<std::size_t>(group[i])].add(src[i] - x0, dst[i] - y0);

  // In the centred coordinates a map T x = L x + t reads L x' + (t + L x0 - y0).
  auto centred = [&](const Eigen::Affine3d& t) {
    Eigen::Affine3d c = t;
    c.translation() = t.translation() + t.linear() * x0 - y0;
    return c;
  };
  auto uncentred = [&](const Eigen::Affine3d& c) {
    Eigen::Affine3d t = c;
    t.translation() = c.translation() - c.linear() * x0 + y0;
    return t;
  };
  std::vector<double> r(G);
  auto score_of_r = [&]() {
    double sc = 0;
    for (std::size_t k = 0; k < G; ++k) sc += gm[k].w * std::exp(-sq(r[k] / tau));
    return sc;
  };
  auto rms_score = [&](const Eigen::Affine3d& c) {
    const Residual res(c);
    for (std::size_t k = 0; k < G; ++k) r[k] = res(gm[k]);
    return score_of_r();
  };
  // The exact mean residual per group, O(points); in uncentred coordinates.
  auto mean_residuals = [&](const Eigen::Affine3d& t) {
    std::fill(r.begin(), r.end(), 0.0);
    for (std::size_t i = 0; i < src.size(); ++i)
      if (usable(i)) r[static_cast<std::size_t>(group[i])] += (t * src[i] - dst[i]).norm();
    for (std::size_t k = 0; k < G; ++k)
      if (gm[k].w > 0) r[k] /= gm[k].w;
  };
  auto mean_score = [&](const Eigen::Affine3d& c) {
    mean_residuals(uncentred(c));
    return score_of_r();
  };

  Eigen::Affine3d best = centred(Eigen::Affine3d::Identity());
  std::vector<Eigen::Affine3d> candidates;
  if (tau > 0 && std::isfinite(tau)) {
    // Rank the candidates by their RMS score, O(groups) each.
    struct Candidate {
      double score;
      int order;
      Eigen::Affine3d c;
    };
    std::vector<Candidate> cands;
    int tried = 0;
    for (int a = 0; a < groups && tried < 300; ++a)
      for (int b = a; b < groups && tried < 300; ++b, ++tried) {
        GroupMoments m = gm[static_cast<std::size_t>(a)];
        if (b != a) m.add(gm[static_cast<std::size_t>(b)]);
        const Eigen::Affine3d c = fit_similarity(m);
        cands.push_back({rms_score(c), tried, c});
      }
    const std::size_t K = std::min<std::size_t>(kRescored, cands.size());
    std::partial_sort(cands.begin(), cands.begin() + static_cast<long>(K), cands.end(),
                      [](const Candidate& p, const Candidate& q) {
                        return p.score > q.score || (p.score == q.score && p.order < q.order);
                      });
    // The best few by their exact mean-residual score, in enumeration order
    // (the first of near-ties wins, as before).
    std::sort(cands.begin(), cands.begin() + static_cast<long>(K),
              [](const Candidate& p, const Candidate& q) { return p.order < q.order; });
    double best_score = mean_score(best);
    std::vector<double> best_r = r;
    for (std::size_t i = 0; i < K; ++i) {
      candidates.push_back(uncentred(cands[i].c));
      const double sc = mean_score(cands[i].c);
      if (sc > best_score * (1 + 1e-12)) {
        best_score = sc;
        best = cands[i].c;
        best_r = r;
      }
    }
    // Soft-reweighted refits; once one is rejected the next would repeat it.
    for (int it = 0; it < 4; ++it) {
      GroupMoments m;
      for (std::size_t k = 0; k < G; ++k) m.add(gm[k], std::exp(-sq(best_r[k] / tau)));
      const Eigen::Affine3d c = fit_similarity(m);
      const double sc = mean_score(c);
      if (!(sc >= best_score)) break;
      best_score = sc;
      best = c;
      best_r = r;
    }
  }

  RobustAlignmentResult out;
  out.transform = uncentred(best);
  if (!out.transform.matrix().allFinite()) out.transform = Eigen::Affine3d::Identity();
  for (const Eigen::Affine3d& c : candidates)
    if (c.matrix().allFinite()) out.candidates.push_back(c);
  out.group_residual.assign(G, 0.0);
  std::vector<double> count(G, 0.0);
  for (std::size_t i = 0; i < src.size(); ++i) {
    if (group[i] < 0 || group[i] >= groups) continue;
    const std::size_t k = static_cast<std::size_t>(group[i]);
    out.group_residual[k] += usable(i) ? (out.transform * src[i] - dst[i]).norm()
                                       : std::numeric_limits<double>::infinity();
    count[k] += 1;
  }
  for (std::size_t k = 0; k < G; ++k)
    if (count[k] > 0) out.group_residual[k] /= count[k];
  return out;
}

}  // namespace autosculpt::detail
