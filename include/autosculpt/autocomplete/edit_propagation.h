#pragma once
// Edit propagation (the paper's "Edit propagation" tool, Fig. 6): after the
// user adds finer-scale strokes in one frame, suggest them
//  - in other frames, deformed by the correspondence between the frames and
//    placed on each frame's surface. The stroke correspondence is the
//    predictor's (brush_predictor.h: the semi-causal matching of the strokes
//    both frames share). The deformation is, by default, a moving-least-
//    squares similarity: the matched strokes give point pairs (samples paired
//    by normalised arc length, each stroke's brushing direction chosen to
//    agree with a global fit), and each sample of a propagated stroke moves
//    by the similarity (rotation, uniform scale, translation) fitted to all
//    pairs with weights 1 / (d^2 + r^2), d its distance to the pair's source
//    point and r its brush radius; so a detail follows the coarse strokes
//    around it, exactly under a rigid motion. Deformation::Predictor uses the
//    predictor's deformation graph (Eq. 2-12) instead; it is also the
//    fallback when the matched strokes give fewer than three
//    non-collinear points (e.g. the target frame has no strokes yet, and
//    only its manipulations and surface say where things went). Confidence:
//    exp(-e^2), e the fit's weighted RMS residual in brush radii (1 for a
//    rigid motion, lower the less a similarity explains the motion around
//    the stroke), or the predictor's confidence; times a factor that falls
//    with how far the stroke had to move to reach the surface;
//  - in the same frame, on the regions similar to the one it was brushed on:
//    the stroke the details lie along (the anchor) is matched to the other
//    strokes of its brush and size, and the details are cloned along each of
//    them with the workflow clone's arc-length map (workflow_clone.h).
#include <vector>

#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/core/session.h"
#include "autosculpt/predict/brush_predictor.h"

namespace autosculpt {

struct PropagationOptions {
  enum class Deformation {
    LocalSimilarity,  ///< moving-least-squares similarity from the matched strokes
    Predictor,        ///< the predictor's deformation graph
  };
  Deformation deformation = Deformation::LocalSimilarity;
  /// Ids of the source-frame strokes to propagate. Empty: across frames, every
  /// source stroke the target frame has no match for (the strokes it lacks);
  /// within a frame, the trailing run of strokes of the frame's last brush
  /// (the details just brushed).
  std::vector<StrokeId> strokes;
  /// The correspondence between frames.
  BrushPredictorOptions predictor = [] {
    BrushPredictorOptions o;
    o.refine = true;  // propagation is not on the per-stroke latency budget
    return o;
  }();
  /// Put propagated strokes on the target frame's surface.
  bool place_on_surface = true;

  // Within a frame.
  /// The anchor is the stroke nearest the details whose mean distance to them
  /// is at most this many (anchor radius + detail radius).
  double anchor_distance_factor = 2.0;
  /// Strokes similar to the anchor: same brush and mode, arc length and radius
  /// within this relative tolerance of the anchor's.
  double similar_tolerance = 0.35;
};

/// Propagates strokes of frame `from` to frame `to` (positions in
/// session.frames). Suggestion::frame is `to`; each stroke's provenance names
/// its source stroke. A propagated stroke that lands on a stroke of the same
/// brush already in `to` (half its samples within the larger radius) is left
/// out: it is there already. Throws Error for positions out of range or from == to.
Suggestion propagate_to_frame(const Session& session, int from, int to, const PropagationOptions& options = {});

/// The same for several target frames (one suggestion each, in `to`'s
/// order). A `copy` start is live (the format's rule), so two kinds of
/// target get an empty suggestion: one whose start copies, directly or
/// through a chain of copies, the source frame or another target (the
/// strokes reach it through the copy), and one the source frame copies (the
/// strokes would reach the source a second time).
std::vector<Suggestion> propagate_to_frames(const Session& session, int from, const std::vector<int>& to,
                                            const PropagationOptions& options = {});

/// The position of the frame among `candidates` (positions) that frame `pos`
/// copies its start shape from, directly or through a chain of copies; -1
/// when none. E.g. to tell which frames inherit strokes added to another.
int copied_ancestor(const Session& session, int pos, const std::vector<int>& candidates);

/// Propagates details of frame `frame` to the similar regions of the same
/// frame. Empty when the details lie along no stroke, or no other stroke is
/// similar to it. Clones that would land on strokes of the same brush already
/// there are left out. Throws Error for a position out of range or ids not in the frame.
Suggestion propagate_within_frame(const Session& session, int frame, const PropagationOptions& options = {});

}  // namespace autosculpt
