#pragma once
// BrushPredictor: the paper's brush prediction across frames ("Brush
// prediction", "Optimization process", Algorithm 1). With the strokes the user
// has brushed in F(k) as implicit handles, the strokes of F(k-1) are deformed
// (deformation_graph.h) to predict the ones still missing in F(k):
//
//  1. similarity (frame_matcher.h): semi-causal (the paper) or causal ([53])
//     sample and stroke correspondences between F(k-1) and F(k): the prior;
//  2. alignment: a robust similarity fitted to those correspondences (and to
//     them brushed the other way), each candidate refined by ICP and the one
//     that puts F(k)'s strokes nearest F(k-1)'s kept, the manipulations alone
//     (as they are and refined) among the candidates; while one stroke is all
//     the evidence, of the candidates explaining it about as well, the one
//     moving F(k-1) least (at the first update and every fresh registration);
//  3. matching and registration in one loop (Registration): every F(k)
//     stroke paired with the source strokes it lies on where the current
//     deformation (or, when F(k) shares F(k-1)'s topology and has a shape of
//     its own, F(k)'s registered surface) puts them, the prior breaking ties;
//     the pairs' covered parts mapped by arc length onto the current strokes
//     are the fitness targets of the forward deformation F(k-1) -> F(k)
//     (deformation_graph.h), with E_sculpt pulling the first samples of
//     freeform strokes onto F(k)'s surface and surface targets from F(k)'s
//     registered surface for the rest; repeated until the pairs are stable,
//     annealed on the first update (stiff first: look-alike strokes are told
//     apart once the rest is registered);
//  4. output: each source stroke not covered by F(k)'s strokes, deformed (only
//     its uncovered part when F(k) re-brushed part of it), plus the change the
//     user made to the wholly re-brushed strokes like it when they agree
//     (Registration::analogous_change, beyond the paper: a limb grown, a
//     tentacle swung); surface strokes projected onto F(k)'s surface, freeform
//     strokes starting on it.
// Registration::rounds = 0 gives the paper's passes instead: the similarity's
// stroke correspondences as the matching, Eq. 16 targets, the backward ICP
// pass (F(k)'s samples deformed onto F(k-1)'s) for the samples Eq. 16 leaves
// unmatched, one forward solve and the coverage_* check.
//
// Stateful: keeps the matcher (F(k-1)'s neighbourhoods and KD-trees), the
// surface queries and caches and the forward deformation (warm-started)
// between updates, so while the user keeps brushing in one frame an update
// costs the new stroke's similarity, one or two pairings and a few warm
// Gauss-Newton steps (bench_prediction_latency: about 7 ms p50 at 2,000
// source samples). A warm state registered on the first few strokes is
// redone from scratch when it falls behind (Registration::restart_ratio).
// Every caller (viewer, BrushHintTool, predict()) runs the same options.
#include <memory>
#include <string>

#include "autosculpt/core/hints.h"
#include "autosculpt/core/keyframe.h"
#include "autosculpt/predict/deformation_graph.h"
#include "autosculpt/similarity/similarity_options.h"

namespace autosculpt {
class SurfaceQuery;
}

namespace autosculpt {

struct BrushPredictorOptions {
  SimilarityOptions similarity;     ///< Neighbourhood::Causal gives the "causal" method
  /// The deformation graph: nodes a few sample spacings apart, at most
  /// max_nodes (a step's dense solve grows as the cube of the node count).
  DeformationGraphOptions graph = [] {
    DeformationGraphOptions g;
    g.max_nodes = 24;
    return g;
  }();
  /// The solve of every update (viewer, tools, CLI alike): the structure-aware
  /// Gauss-Newton solver with the per-step weight schedule, warm-started,
  /// stopping at the final weights once a step gains < 0.3% (measured: the
  /// same hints as 0.01% on bench_prediction_accuracy, cold and replay).
  DeformationSolveOptions solve = [] {
    DeformationSolveOptions o;
    o.convergence_tolerance = 3e-3;
    return o;
  }();
  /// The paper's schedule instead (halve the weights after a flat step), to
  /// convergence: up to refine_iterations steps (`autosculpt predict --refine`).
  bool refine = false;
  int refine_iterations = 80;
  /// A warm update (the forward state is the previous update's solution)
  /// starts the per-step schedule this many steps in (weights x decay^k):
  /// 4 starts one step above the final weights (alpha 1000/256), so a warm
  /// solve takes about 4 Gauss-Newton steps instead of 6. Measured, session
  /// 19 (bench_prediction_accuracy --replay --seeds 20, 2 -> 4): every
  /// family's pooled share within 2% unchanged (95/82/80/82/84/76%, rigid
  /// to joint), single cells within -4..+4 points; bench_scripted_user 116
  /// strokes either way; p50 at 2,000 samples 0.83x (F(k) at another
  /// resolution, 9.7 ms) and 0.89x (shared topology, 6.1 ms) of the old
  /// schedule's, interleaved in one process (bench_prediction_latency
  /// BM_*_WarmSkip2). 6 (start at the final weights) lost up to 27 points on
  /// single cells (rigid trimmed, F(k) bare).
  int warm_skip_steps = 4;
  /// The first solve of a source/target pair (from the pre-alignment, no warm
  /// state) runs the paper's WhenFlat schedule to convergence (the paper's
  /// passes only: the registration loop anneals instead).
  bool careful_cold_start = true;
  /// Run the backward ICP pass (paper: yes), with at most this many steps
  /// (the paper's passes only).
  bool backward_pass = true;
  int backward_iterations = 2;
  /// Use F(k)'s own shape, when it has one, as surface targets.
  bool use_target_shape = true;
  /// When F(k)'s mesh is at another resolution than F(k-1)'s (no surface
  /// correspondence), its surface holds the source strokes not re-brushed by
  /// point-to-plane targets (the tangent plane at the closest point,
  /// projected anew in every solve of the registration loop once the point has
  /// moved a quarter radius: they may slide along F(k)'s surface, not off it;
  /// costs the full 12n system per step, about 1.7x the update on
  /// bench_prediction_latency's other-resolution scene); false: closest
  /// points on the first update only (the paper).
  bool surface_planes = true;
  /// The paper's passes only (Registration::rounds = 0):
  /// a source stroke the matcher paired with F(k) still gets a hint unless at
  /// least this fraction of its samples, deformed, lies within coverage_radius
  /// brush radii of F(k)'s strokes of its brush (0: trust the matcher alone).
  /// Measured when introduced (session 3, bench_prediction_accuracy, 3 seeds,
  /// the old one-shot budget): hints
  /// within 2% of the truth 78/57/51/47/48% -> 87/69/60/63/58% (rigid, bend,
  /// twist, growth, wave); brushed strokes hinted again 18/29/24/44/29% ->
  /// 20/34/36/49/38% (a matched stroke the deformation leaves uncovered).
  double coverage_fraction = 0.5;
  double coverage_radius = 1.0;

  /// Matching and registration in one loop: after each solve, every F(k)
  /// stroke is paired anew with the source strokes by how well the deformed
  /// source strokes lie on it (distance along its path, direction, extent),
  /// the semi-causal similarity as the prior; one-to-one (a source stroke is
  /// re-brushed once per frame unless split strokes cover different parts of
  /// it; a merged stroke covers two), strokes near no deformed source stroke
  /// re-brush nothing. The pairs give the fitness targets (the source
  /// stroke's covered part mapped by arc length onto the current stroke), and
  /// the loop stops when the pairs are stable or after `rounds` solves.
  /// A source stroke counts as re-brushed where F(k)'s strokes cover it: it
  /// gets a hint only for its longest uncovered part, when that part is at
  /// least min_hint_part of its length and two radii. rounds = 0: the
  /// paper's matching alone (the similarity's stroke correspondences, the
  /// coverage_* check above).
  struct Registration {
    int rounds = 3;
    double inlier_radius = 0.75;    ///< a current sample lies on a source stroke within this many radii...
    double residual_factor = 2.5;   ///< ...or this many times what the registration is still off by
    double direction_weight = 0.5;
    double extent_weight = 0.5;
    /// Weight of the similarity (Eq. 13-16) in a pair's cost, against the
    /// geometric terms (distance, direction, extent) of the registration.
    /// Measured, session 8 (bench_similarity_accuracy, 20 seeds, 40% brushed
    /// shuffled, rigid / bend / twist / growth / wave): 0.5: 100 / 95.0 / 87.3 /
    /// 94.5 / 95.5%; 0.35: 100 / 97.7 / 87.3 / 97.7 / 96.8%; 0.25: 100 / 97.7 /
    /// 93.6 / 96.4 / 96.8%; 0.15: 100 / 98.2 / 93.2 / 94.1 / 96.8% (twist with
    /// 0.1-radius jitter 90.5 / 90.5 / 88.2 / 88.6%).
    double prior_weight = 0.25;
    double min_inliers = 0.25;      ///< share of a current stroke's samples a pair must explain
    /// ...and not a pair explaining less than crossing_current of the current
    /// stroke while covering less than crossing_source of the source's length:
    /// strokes that cross or graze (a new stroke beside an old one). Measured
    /// (bench_similarity_accuracy, 20 seeds, rigid / bend / twist / growth /
    /// wave): new strokes left unmatched 97.2 / 88.7 / 85.8 / 92.5 / 93.4 ->
    /// 98.1 / 89.6 / 85.8 / 92.5 / 94.3%, twist with 0.1-radius jitter 88.2 ->
    /// 90.0%, all rows 98.0 / 92.5 / 84.1 / 91.5 / 91.8 -> 98.0 / 92.5 / 84.3 /
    /// 91.5 / 91.6%; 0.6 / 0.2 was worse on bend and twist.
    double crossing_current = 0.5;
    double crossing_source = 0.1;
    double max_overlap = 0.5;       ///< of two pairs' parts of one stroke
    /// An end where both strokes of a pair run on beyond its inliers, by tails
    /// within this ratio of each other, is mapped to that end (else only the
    /// inliers' part, which pins a stroke to where a too-stiff deformation
    /// already put it); a tail on one side only is a trimmed or extended re-brush.
    double tail_ratio = 3.0;
    /// While the registration is coarse (its residual, not the radii, sets the
    /// inlier distance: every sample is an inlier and projecting one stroke's
    /// ends onto the other says nothing), a pair explaining this share of both
    /// strokes is mapped end to end (a stroke trimmed or extended a lot can
    /// then be stretched to fit: the share keeps those out). Measured, 3 / 20
    /// seeds, share 0.7 / 0.85 / 0.9 / 0.95 / off: bench_prediction_accuracy
    /// bend, F(k) bare 71/71/67/62/60%, other mesh resolution 77/73/71/67/65%
    /// within 2%; bench_similarity_accuracy rigid, ends trimmed or extended
    /// by up to half, 96.4 (10 seeds)/95.9/99.1/99.1/99.5% right.
    double end_to_end_share = 0.9;
    /// While the registration is coarser than the inlier radius, a pair pins
    /// the deformation only when it is this much cheaper than its current
    /// stroke's next choice (look-alike strokes wait for a finer registration).
    double ambiguity_margin = 0.25;
    /// When F(k)'s own surface is evidence (its mesh has its own shape), a
    /// pair that leaves an end of either stroke uncovered and whose chords
    /// over the covered part differ in direction (|cos| below this) pins the
    /// deformation only from the final level of the annealing on: in the
    /// stiff levels it is as often a look-alike neighbour or a stroke the
    /// motion has not reached yet, and the surface and the other pairs carry
    /// the deformation there.
    /// 0: every pair from the first level (bench_prediction_accuracy
    /// --seeds 20, cold, other mesh resolution, twist / joint 68 / 46 ->
    /// 72 / 49% within 2%; benchmarks/README.md, session 21).
    double partial_pair_cosine = 0.95;
    /// A cold registration (from the pre-alignment) is annealed: the weights
    /// start at their initial values and are lowered x1/4 per round (this
    /// many Gauss-Newton steps each) down to the paper's final ones, the pairs
    /// re-found after each round; at most `rounds` more rounds at the final
    /// weights until the pairs are stable. While coarse, the residual the
    /// inlier distance follows is this quantile of F(k)'s samples' distances
    /// to the deformed source strokes (the median once fine); measured on
    /// bench_similarity_accuracy, all rows: 0.5 -> 0.85 gives 80/64/40/58/58%
    /// -> 84/75/54/56/64% (rigid, bend, twist, growth, wave).
    int steps_per_level = 3;
    double coarse_quantile = 0.85;
    /// A warm update's pairs stand when its last solve moved no source sample
    /// by this many (median) brush radii: re-pairing could not change them much.
    double settled = 0.1;
    /// While the warm state is not settled (F(k)'s samples' median distance
    /// to it above `settled` radii), a warm update registers afresh (annealed,
    /// from the verified alignment) when the similarity fitted to all of F(k)'s strokes leaves
    /// them nearer F(k-1)'s than the warm state does, by this factor, or when
    /// the warm state is still coarse and F(k) has 1.5 times the strokes it had
    /// at the last fresh registration.
    double restart_ratio = 0.5;
    /// ... and, whatever the two residuals compare to, when F(k) has this many times the
    /// strokes it had at the last fresh registration (0: never): a warm state
    /// found on the first strokes keeps their basin. At most log2(strokes)
    /// fresh registrations per frame. Measured (bench_prediction_accuracy
    /// --replay --seeds 10, last update, rigid / bend / twist / growth / wave):
    /// other mesh resolution 98/51/61/63/67% -> 98/68/69/63/79%, F(k) bare
    /// 98/60/54/66/64% -> 98/66/68/62/76%; update p50 at 2,000 samples 7.1 ->
    /// 7.5 ms (bench_prediction_latency, same minutes).
    double restart_growth = 2.0;
    /// A fresh registration (cold or restarted) that leaves more than a
    /// quarter of F(k)'s strokes unpaired is redone from the next alignment
    /// hypotheses (least residual first), up to this many runs in all; the
    /// run kept: a fine one (its inlier distance set by the radii, not by
    /// its residual) first, then the most strokes paired, then the least
    /// residual (1: one run). Measured (10 / 20 seeds): cold twist, F(k) bare,
    /// 59 -> 64% within 2%; bench_similarity_accuracy twist with 0.1 / 0.3-
    /// radius jitter 90.0 / 77.7 -> 91.4 / 81.4%, all rows 84.3 -> 84.8%; the
    /// strokes that re-brush nothing left unmatched unchanged.
    int starts = 3;
    /// ICP steps refining each alignment hypothesis before it is verified.
    int alignment_icp_steps = 4;
    double covered_fraction = 0.8;  ///< a source stroke this much within inlier_radius of F(k)'s strokes is covered
    double min_hint_part = 0.3;
    /// Analogous change (beyond the paper): what the deformation does not
    /// explain of a wholly re-brushed stroke (the current stroke minus the
    /// deformed source stroke, end to end by arc length, in the frame of the
    /// deformed source stroke: along its chord, along its normal and across;
    /// a quadratic in the arc length) is what the user changed in that stroke
    /// itself (a limb grown longer, a tentacle swayed the other way). It is
    /// carried over to the hints of the source strokes like it (same brush and
    /// mode; lengths and radii within analogous_ratio, Gaussian weights in
    /// their log ratios; at least analogous_min_pairs of weight, as one
    /// trimmed re-brush and one grown stroke look alike, unless every pair is
    /// a freeform stroke re-brushed from its root, within a quarter radius: a
    /// limb keeps its root), shrunk by W / (W +
    /// analogous_prior) (W the summed weights) and by a significance test:
    /// max(0, 1 - analogous_significance * (spread + jitter) / (n_eff |mean|^2))
    /// (spread: the pairs' change curves about the mean; jitter: what the
    /// quadratic leaves of them; n_eff the effective number of pairs), so
    /// re-brushes trimmed or jittered each its own way carry almost nothing.
    /// Measured in benchmarks/README.md, "Session 14".
    bool analogous_change = true;
    double analogous_ratio = 1.5;
    double analogous_prior = 0.25;
    double analogous_significance = 4.0;
    double analogous_min_pairs = 1.5;
  } registration;
};

/// Where the time of the last update went (milliseconds): stroke matching,
/// the robust global alignment, indexing F(k)'s shape (`surface`: a refit
/// when only its vertices moved, a rebuild for a new topology, as dynamic
/// topology gives after every stroke; 0 for the same mesh object), the
/// backward pass, the forward pass (surface targets and the solve), the
/// output (coverage check and hints). `total` is the whole update.
struct PredictionTimings {
  double matching = 0, alignment = 0, backward = 0, forward = 0, output = 0, total = 0;
  double surface = 0;
};

class BrushPredictor {
public:
  explicit BrushPredictor(const BrushPredictorOptions& options = {});
  ~BrushPredictor();
  BrushPredictor(BrushPredictor&&) noexcept;
  BrushPredictor& operator=(BrushPredictor&&) noexcept;

  /// Sets the source frame F(k-1) (copied) and its final shape. Resets the state.
  void set_source(const Keyframe& source);
  /// Predicts for `target` (F(k)) in its current state. Call again after each
  /// new stroke: the matcher and the solver continue from the previous update.
  /// F(k)'s shape (current_mesh) is indexed once per mesh object, as meshes
  /// are shared and immutable (keyframe.h): a changed shape must come as a new
  /// mesh, not be edited in place through another pointer to it.
  Hints predict(const Keyframe& target);

  const PredictionTimings& timings() const;
  const BrushPredictorOptions& options() const;

  /// The predictor's surface query over `mesh` when it is the mesh the last
  /// predict() indexed (F(k)'s current_mesh), else null: for tools that query
  /// the same surface after each update (BrushHintTool's within-frame
  /// element) instead of indexing it a second time. Valid until the next
  /// predict() or set_source().
  const SurfaceQuery* target_surface(const std::shared_ptr<const TriangleMesh>& mesh) const;

  /// Every stroke pair of the last update (current stroke id, source stroke
  /// id, score in [0, 1]), grouped by current stroke in F(k)'s order, each
  /// current stroke's primary pair (the one explaining most of it) first. Unlike
  /// Hints::matches this keeps the secondary pairs (a merged stroke's second
  /// source) and the pairs whose source still gets a hint for the part not
  /// brushed yet. With Registration::rounds = 0: the similarity's stroke
  /// correspondences, primary ones first.
  const std::vector<StrokeMatch>& stroke_pairs() const;

  /// The forward-pass deformation of the last update (F(k-1) -> F(k)), e.g. to
  /// interpolate frames with part of it.
  const DeformationSolver& forward_deformation() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace autosculpt
