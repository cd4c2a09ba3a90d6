#pragma once
// The robust global similarity that the brush predictor (brush_predictor.cpp,
// step 3) fits to its stroke handles before the deformation: rotation, uniform
// scale and translation mapping F(k-1)'s matched samples onto F(k)'s, robust to
// whole strokes matched wrongly. Internal (not installed).
//
// Conventions: point pairs (src[i], dst[i]) in scene units; group[i] in
// [0, groups) names the stroke correspondence of pair i; a similarity T maps
// src to dst, T x = s R x + t, s in [0.2, 5], det R = +1.
#include <vector>

#include "autosculpt/core/types.h"

namespace autosculpt::detail {

/// Sums over one group's point pairs (x src, y dst), each of weight 1:
/// w = #pairs, sx = sum x, sy = sum y, sxy = sum x y^T (3 by 3), sxx = sum |x|^2,
/// syy = sum |y|^2. Weighted sums of groups (add) are the moments of the union
/// with those weights per group.
struct GroupMoments {
  double w = 0;
  Vec3 sx = Vec3::Zero(), sy = Vec3::Zero();
  Mat3 sxy = Mat3::Zero();
  double sxx = 0, syy = 0;

  /// Adds pair (x, y) with weight 1.
  void add(const Vec3& x, const Vec3& y);
  /// Adds `weight` times the moments `m`.
  void add(const GroupMoments& m, double weight = 1.0);
};

/// The moments of all pairs (src[i], dst[i]), weight 1 each.
GroupMoments moments_of(const std::vector<Vec3>& src, const std::vector<Vec3>& dst);

/// Weighted similarity (Umeyama) mapping src[i] to dst[i] with weights w[i]
/// (all three the same length). The cross-covariance H = sum w (x - cx)(y - cy)^T
/// is nudged by 1e-3 * var * I (var = sum w |x - cx|^2) so that directions the
/// points do not span (a single straight stroke) keep no rotation instead of an
/// arbitrary one; note that the nudge also biases a well-posed fit towards the
/// identity by about 1e-3 relative (rotation angle and scale). The scale is
/// clamped to [0.2, 5]. Identity when the weights sum to <= 0 or the result is
/// not finite. O(#points).
Eigen::Affine3d fit_similarity(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, const std::vector<double>& w);

/// The same fit from the moments of the pairs: equal to fit_similarity over
/// the pairs the moments sum (up to rounding: centroids, cross-covariance and
/// variance are differences of sums, so keep the coordinates near the origin
/// relative to the points' spread). When the source variance is within
/// rounding of zero (the source points one point) the translation alone. O(1).
Eigen::Affine3d fit_similarity(const GroupMoments& m);

/// Root mean square residual sqrt(sum |T x - y|^2 / w) of the pairs summed in
/// `m`, in closed form from the moments (T's linear part taken as s R, s^2 =
/// trace(L^T L) / 3); 0 for no pairs. O(1).
double rms_residual(const GroupMoments& m, const Eigen::Affine3d& t);

struct RobustAlignmentResult {
  Eigen::Affine3d transform = Eigen::Affine3d::Identity();
  /// Per group, the exact mean residual |T x - y| over its pairs (0 for an
  /// empty group, +inf for a group holding a pair with a non-finite coordinate).
  std::vector<double> group_residual;
  /// The candidates of step 3 (the 8 best ranked, in enumeration order), for
  /// a caller that verifies them against other evidence.
  std::vector<Eigen::Affine3d> candidates;
};

/// A robust similarity from point pairs grouped by stroke correspondence (a
/// wrongly matched stroke is wrong as a whole). `tau` > 0 is a length (the
/// predictor uses 0.1 of the scene length). With r_k(T) a residual of group k
/// under T and w_k its pair count, a similarity's score is
///   score(T) = sum_k w_k exp(-(r_k(T) / tau)^2).
///
///  1. The moments of each group (GroupMoments), once.
///  2. Candidates, in the order a = 0..groups-1, b = a..groups-1, at most 300:
///     the similarity fitted (fit_similarity(GroupMoments)) to group a alone
///     (b = a) or to groups a and b, ranked by their score with r_k the RMS
///     residual (rms_residual), O(groups) each.
///  3. The 8 best ranked, in enumeration order, rescored with r_k the exact
///     mean residual |T x - y| of the group (O(points) each); the identity is
///     the initial best, a candidate replaces it when its score is higher by a
///     factor 1 + 1e-12.
///  4. Up to four refinements: the fit (from the moments) to all groups
///     weighted by exp(-(r_k / tau)^2) under the current best, kept when its
///     exact score is at least as high (a rejected refit would repeat).
///  5. group_residual: the exact mean residual per group under the result.
///
/// Departure from the first version (every candidate fitted and scored over
/// all points): candidates are ranked by the RMS residual of each group, not
/// its mean residual (RMS >= mean; equal when all the group's residuals are
/// equal). Why the 8 best are rescored by the exact mean: ranking and choosing
/// by the RMS alone (every step from moments) turned the bend rows of
/// bench_prediction_accuracy --quick --method semi-causal from 76% to 53% of
/// the hints within 2% (split 88 -> 0%, merged 88 -> 0%, noisy 75 -> 6%): on a
/// non-rigid motion no similarity explains much, and the RMS, which punishes
/// a partly explained stroke more than the mean, preferred a fit that shrinks
/// everything onto two groups. With the rescoring the whole table is the same
/// as the per-point version's.
///
/// Cost: O(points) for the moments, plus about 14 passes over the points (the
/// rescoring, the refinements, the final residuals), plus
/// O(min(300, groups (groups + 1) / 2) * groups) for the ranking
/// (benchmarks/bench_alignment.cpp: 15-30x faster than the per-point version
/// at 20-80 groups of 50 points).
///
/// Pairs with a non-finite coordinate or a group outside [0, groups) take no
/// part in the fit. Identity (with its residuals) when tau is not > 0 or the
/// result is not finite. Throws Error when src, dst and group differ in length.
RobustAlignmentResult robust_similarity(const std::vector<Vec3>& src, const std::vector<Vec3>& dst,
                                        const std::vector<int>& group, int groups, double tau);

}  // namespace autosculpt::detail
