#pragma once
// Brush hint across frames as a tool: the predictor (brush_predictor.h) kept
// for a SculptDocument's current frame and recomputed after each stroke, its
// hints given as a Suggestion; and ranked alternative suggestions to cycle
// through (beyond the paper: its future work).
#include <cstdint>
#include <vector>

#include "autosculpt/autocomplete/mirror_hint.h"
#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/autocomplete/within_frame_hint.h"
#include "autosculpt/core/session.h"
#include "autosculpt/predict/brush_predictor.h"

namespace autosculpt {

class SculptDocument;

/// The source frame as the predictor should see it for `target`. The
/// predictor carries F(k-1)'s strokes by F(k)'s manipulations, which is right
/// when F(k) starts as a copy of F(k-1) (its manipulations are the motion
/// since). A frame that starts afresh (base shape, explicit mesh) holds its
/// whole pose in its manipulations, so F(k-1) is given in its own body frame:
/// its strokes (positions, normals by the inverse transpose, radii by the cube
/// root of |det|) and current mesh mapped by the inverse of its manipulations'
/// composed map (frame_manipulation_transform; its manipulations are assumed
/// to come before its strokes). Otherwise `source` unchanged.
Keyframe source_for(const Keyframe& source, const Keyframe& target);

struct BrushHintOptions {
  BrushPredictorOptions predictor;  ///< the one budget every update uses
  /// Also offer the within-frame repetition's next element (within_frame_hint.h)
  /// where no across-frame hint covers it: a new bump in a row, a new rib,
  /// which no earlier frame has (merge_within_frame). In the first frame the
  /// suggestion is that element alone.
  bool within_frame = true;
  WithinFrameHintOptions within;
  /// A within-frame hint is covered (dropped) by an across-frame hint or a
  /// stroke already brushed in the frame of the same brush whose path lies,
  /// on average, within this many brush radii of its own (and within half
  /// the step from the stroke it continues).
  double covered_radii = 0.5;
  /// With within_frame, also offer the mirror image of the frame's last
  /// stroke across the plane the frame's mirrored pairs of strokes and its
  /// body give (mirror_hint.h: the second of a pair of legs, of eyes), where
  /// neither an across-frame hint nor a brushed stroke covers it
  /// (covered_radii), and only when the within-frame hint has no element: a
  /// stroke that continues a row is not mirrored (on a body mirrored about
  /// many planes, a sphere, a row's strokes pair up about its middle and the
  /// image of its latest element would be the row run backwards).
  bool mirror = true;
  MirrorHintOptions mirror_options;
  /// Cyclic motion (a pulse, a sway swinging back, a walk cycle) repeats an
  /// earlier frame rather than the one just before. For a frame that starts
  /// afresh (not a copy) and has strokes, F(k-2) ... F(k-period_frames) are
  /// compared with F(k-1) by how closely F(k)'s strokes repeat theirs, carried
  /// by F(k)'s manipulations: per stroke of F(k), the nearest stroke of the
  /// same brush by the smaller of the two mean distances from one's samples
  /// to the other's path (so a stroke brushed longer or shorter repeats the
  /// one it extends), in the stroke's radii, at most period_cap; summed over
  /// F(k)'s strokes. The hints come from the candidate with the smallest sum
  /// when it is below period_ratio times F(k-1)'s and smaller than it by more
  /// than period_min radii; otherwise from F(k-1). Only the chosen source
  /// runs its predictor (a switch starts it cold once); the distances are
  /// kept per stroke. 1: F(k-1) only.
  int period_frames = 2;
  double period_ratio = 0.5;
  double period_min = 0.25;
  double period_cap = 4.0;
};

/// Appends to `across` the strokes of `within` (a within-frame hint for the
/// same frame, `frame`) that neither a stroke of `across` nor a stroke of
/// `frame` covers: same brush, mean distance from the within-frame stroke's
/// samples to the other's path at most `radii` times the larger radius and
/// at most half the distance between the within-frame stroke's centroid and
/// the frame's last stroke of its brush (so a dense row of dabs is not
/// mistaken for its own repetition). The appended strokes keep their
/// provenance (BrushHintWithin) and confidence; `across.score` becomes the
/// mean confidence of all its strokes. Returns how many were appended.
int merge_within_frame(Suggestion& across, const Suggestion& within, const Keyframe& frame, double radii = 0.5);

/// The across-frame brush hint of a document's current frame F(k), predicted
/// from the frame before it, F(k-1). Stateful: the predictor (matcher,
/// KD-trees, warm-started solver) is kept while the user brushes in F(k); a
/// change of frame, or an edit of F(k-1), resets it.
class BrushHintTool {
public:
  explicit BrushHintTool(const BrushHintOptions& options = {});
  ~BrushHintTool();
  BrushHintTool(BrushHintTool&&) noexcept;
  BrushHintTool& operator=(BrushHintTool&&) noexcept;

  /// Recomputes the suggestion for doc's current frame (call after every
  /// stroke): the across-frame hints, plus the within-frame repetition's
  /// next element where they do not cover it (BrushHintOptions::within_frame).
  /// The first frame gets only the latter. Empty when there is no frame.
  const Suggestion& update(const SculptDocument& doc);
  /// The same for session.frames[pos], predicted from the frame before it on
  /// the timeline (as predict() and `autosculpt predict` take it), for callers that hold a session rather
  /// than a document (the editor's suggestion worker, on snapshots). The
  /// frames must have their meshes (current_mesh) as a document gives them.
  /// The state is kept while the source frame (its operations, its mesh
  /// object), the positions and the target frame's timeline index are
  /// unchanged; the target frame's operations may change in any way between
  /// calls (strokes added, undone, edited). Throws Error
  /// when pos is not a frame position.
  const Suggestion& update(const Session& session, int pos);
  /// The last suggestion computed.
  const Suggestion& suggestion() const;
  /// The across-frame hints behind it (matches included; the within-frame
  /// strokes appended to the suggestion are not among them).
  const Hints& hints() const;
  const PredictionTimings& timings() const;
  /// Forgets the state (the next update rebuilds the predictor).
  void reset();

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct AlternativeHintOptions {
  /// Candidates tried, best first after ranking: the semi-causal predictor
  /// from F(k-1), the causal one from F(k-1), the semi-causal one from F(k-2)
  /// and F(k-3) (repetition with a longer period), and the identity baseline.
  int max_earlier_frames = 2;
  bool include_causal = true;
  bool include_identity = true;
  BrushPredictorOptions predictor;
  /// Two candidates are the same suggestion when every stroke of one has a
  /// stroke of the other of the same brush whose samples lie, on average,
  /// within this many brush radii of its own.
  double duplicate_radii = 0.5;
};

/// Up to `n` distinct alternative across-frame brush hints for frames[pos]
/// (n >= 1), ranked by score, best first. A candidate's score is its mean hint
/// confidence times the fraction of the strokes already in frames[pos] that it
/// matched to source strokes (1 when the frame has no strokes yet): a
/// candidate whose source frame explains more of what the user brushed ranks
/// higher. Candidates without hints are dropped. Throws Error when pos is not
/// a frame position or n < 1.
SuggestionSet alternative_brush_hints(const Session& session, int pos, int n,
                                      const AlternativeHintOptions& options = {});

}  // namespace autosculpt
