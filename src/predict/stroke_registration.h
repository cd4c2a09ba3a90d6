#pragma once
// Stroke matching by registration: which source stroke each F(k) stroke
// re-brushes, decided by where the current deformation puts the source
// strokes (brush_predictor.cpp, the matching/registration loop). Internal
// (not installed).
//
// The semi-causal similarity (Eq. 13-16) cannot tell look-alike strokes apart
// (the parallel strokes of a cluster, rings of one curvature); once F(k-1) is
// registered onto F(k) their positions can. For every pair (current stroke c,
// source stroke j) of one brush whose bounding boxes come within the inlier
// distance, each sample of c is projected onto j's deformed polyline:
//   - inlier: distance <= tol = max(inlier_radius * radius, residual_factor * residual),
//     radius the larger of c's sample radius and j's (deformed) radius,
//     `residual` what the registration is still off by (the caller's estimate);
//   - cost = mean over inliers of (d / tol)^2
//          + direction_weight * (1 - |cos|) between c's inlier chord and j's chord over the same part
//          + extent_weight * (1 - max(inlier share of c, covered share of j))
//          + prior_weight * (1 - prior(c, j))        (prior: the similarity's stroke score, in [0, 1]).
// A pair is valid with at least max(1, min_inliers * |c|) inliers, unless
// its inliers are less than crossing_current of c and cover less than
// crossing_source of j's length (strokes that cross or graze).
// Assignment: valid pairs by increasing cost (ties: c, then j), accepted when
// the part of c it explains overlaps no more than max_overlap of an accepted
// pair of c (a merged stroke explains two source strokes with two halves), and
// the part of j it covers overlaps no more than max_overlap of what another
// current stroke covers of j (split strokes cover different parts); a second
// pair of one current stroke (a merge) must also cover at least half of its
// source stroke and run along it (|cos| >= 0.7). A stroke with no accepted
// pair re-brushes nothing (new detail).
// Targets: the covered part of the source mapped by arc length onto the
// current stroke between the inliers nearest its ends, or from an end where
// both strokes run on beyond the inliers (tail_ratio) to that end.
//
// Scale-free: every length is relative to the brush radii or the residual.
// Deterministic. O(sum over candidate pairs of |c| |j|).
#include <map>
#include <memory>
#include <vector>

#include "autosculpt/core/point_index.h"
#include "autosculpt/core/types.h"

namespace autosculpt::detail {

/// A polyline with its cumulative arc length (s[0] = 0).
struct Polyline {
  std::vector<Vec3> p;
  std::vector<double> s;
  std::vector<double> radius;  ///< per point
  int brush = 0;
  double length() const { return s.empty() ? 0.0 : s.back(); }
};
Polyline make_polyline(std::vector<Vec3> points, std::vector<double> radius, int brush);

/// The point of segment [a, b] closest to q: its distance, and its parameter
/// t in [0, 1] (0 for a degenerate segment).
struct SegmentPoint {
  double distance = 0;
  double t = 0;
};
SegmentPoint closest_on_segment(const Vec3& a, const Vec3& b, const Vec3& q);

struct PolylineProjection {
  double distance = 0;
  double s = 0;  ///< arc length of the closest point
};
/// The closest point of `line` to `q` (first of equals). `line` non-empty.
PolylineProjection project(const Polyline& line, const Vec3& q);
/// The point at arc length s (clamped to the ends).
Vec3 point_at(const Polyline& line, double s);

/// The points of a set of polylines in one KD-tree per brush, built once and
/// shared by register_strokes and registration_residual.
struct PolylineIndex {
  struct Brush {
    std::vector<std::pair<int, int>> ref;  ///< (polyline, point) of each indexed point
    PointIndex index;
  };
  std::map<int, Brush> by_brush;
  double max_segment = 0;  ///< longest segment of any polyline
  explicit PolylineIndex(const std::vector<Polyline>& lines);
};

struct StrokeRegistrationOptions {
  double inlier_radius = 0.75;
  double residual_factor = 2.5;
  double direction_weight = 0.5;
  double extent_weight = 0.5;
  double prior_weight = 0.5;
  double min_inliers = 0.25;
  double max_overlap = 0.5;
  /// Where both strokes run on beyond the covered part at one end, by tails
  /// within this ratio of each other, that end is mapped to that end.
  double tail_ratio = 3.0;
  /// While the tolerance follows the residual (coarse), a pair explaining this
  /// share of both strokes is mapped end to end.
  double end_to_end_share = 0.9;
  double crossing_current = 0.5;
  double crossing_source = 0.1;
};

/// An accepted (current, source) pair and the parts of both it covers.
struct StrokePairing {
  int current = -1, source = -1;
  double cost = 0;
  int inliers = 0;
  /// Arc lengths along the current stroke of the inlier closest to each end
  /// of the covered part of the source: c_at_u0 is where the current stroke
  /// is at source arc length u0, c_at_u1 at u1 (c_at_u0 > c_at_u1 when brushed
  /// the other way).
  double u0 = 0, u1 = 0;
  double c_at_u0 = 0, c_at_u1 = 0;
  /// Inlier sample range of the current stroke (indices into its polyline).
  int c_first = 0, c_last = 0;
  /// The covered part is long enough (half a radius) to map along;
  /// otherwise pairing_target projects.
  bool along = true;
  double share_current = 0;  ///< inlier share of the current stroke's samples
  double share_source = 0;   ///< covered share of the source stroke's length
  double cosine = 1;         ///< |cos| between the two strokes' chords over the covered part
  /// How much cheaper this pair is than the next cheapest pair of its current
  /// stroke with another source stroke over the same part of it (+inf when
  /// there is none): small when look-alike strokes (a cluster) are in reach.
  double margin = 0;
};

/// The similarity's scores in [0, 1]: per current stroke, (source stroke,
/// score) sorted by source stroke; a pair not listed scores 0. Sparse: a
/// frame's strokes each have a few candidates, and a dense current x source
/// table grew to gigabytes on frames of thousands of strokes.
using StrokePrior = std::vector<std::vector<std::pair<int, double>>>;

/// The score of (current c, source j) in `prior` (0 where absent).
double prior_score(const StrokePrior& prior, int c, int j);

/// `prior` may be empty (no prior). residual >= 0, in scene units.
/// `index` is PolylineIndex(source).
std::vector<StrokePairing> register_strokes(const std::vector<Polyline>& source, const PolylineIndex& index,
                                            const std::vector<Polyline>& current, const StrokePrior& prior,
                                            double residual, const StrokeRegistrationOptions& options = {});

/// What a registration is still off by, seen from F(k): the `quantile` (0.5: median) over the
/// current polylines' points of the distance to the nearest source polyline
/// of their brush (its nearest point and the two segments at it); 0 when there
/// is nothing to compare. Independent of any pairing (a deformation fitted to
/// wrong pairs fits them well but leaves F(k)'s strokes off its source strokes).
double registration_residual(const std::vector<Polyline>& source, const PolylineIndex& index,
                             const std::vector<Polyline>& current, double quantile = 0.5);

/// Where source arc length u lies on the current stroke for pairing `p`: the
/// linear map of [u0, u1] onto [c_at_u0, c_at_u1]; for a part too short to
/// map along (StrokePairing::along false) the closest point of `current` to `fallback`.
Vec3 pairing_target(const StrokePairing& p, const Polyline& current, double u, const Vec3& fallback);

}  // namespace autosculpt::detail
