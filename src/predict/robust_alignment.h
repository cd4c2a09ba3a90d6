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
};

/// A robust similarity from point pairs grouped by stroke correspondence (a
/// wrongly matched stroke is wrong as a whole). `tau` > 0 is a length (the
/// predictor uses 0.1 of the scene length).
///
///  1. The moments of each group (GroupMoments), once.
///  2. Candidates, in the order a = 0..groups-1, b = a..groups-1, at most 300:
///     the similarity fitted (fit_similarity(GroupMoments)) to group a alone
///     (b = a) or to groups a and b, scored by
///       score(T) = sum_k w_k exp(-(r_k(T) / tau)^2),
///     w_k the group's pair count and r_k its RMS residual under T
///     (rms_residual). The identity is the initial best; a candidate replaces
///     it when its score is higher by a factor 1 + 1e-12.
///  3. Four refinements: the fit to all groups weighted by exp(-(r_k / tau)^2)
///     under the current best, kept when it scores at least as high.
///  4. group_residual: the exact per-pair mean residual per group under the result.
///
/// Departure from the first version (per-point fits and scores): scoring and
/// the refinement weights use the RMS residual of a group, not its mean
/// residual (RMS >= mean; equal when all the group's residuals are equal), so
/// that a candidate costs O(groups) instead of O(points).
///
/// Cost: O(points) for the moments and the final residuals, plus
/// O(min(300, groups (groups + 1) / 2) * groups) for the candidates.
///
/// Pairs with a non-finite coordinate or a group outside [0, groups) take no
/// part in the fit. Identity (with its residuals) when tau is not > 0 or the
/// result is not finite. Throws Error when src, dst and group differ in length.
RobustAlignmentResult robust_similarity(const std::vector<Vec3>& src, const std::vector<Vec3>& dst,
                                        const std::vector<int>& group, int groups, double tau);

}  // namespace autosculpt::detail
