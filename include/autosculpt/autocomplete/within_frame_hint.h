#pragma once
// Brush hint within a frame: the spatial-repetition hint of "Autocomplete 3D
// Sculpting" (2018) that the paper relies on for patterns inside one frame
// (a row of bumps, ribs, scales). The recent strokes of the last stroke's
// brush are the elements of a pattern; each element gets a local frame on the
// surface:
//   origin o_k   the centroid of its samples,
//   normal       the mean of its sample normals (the surface's where they are),
//   tangent      its own brushing direction (first to last sample) when it is
//                at least a brush radius long, otherwise the direction from the
//                previous element (dabs, one-sample strokes);
// and a context: where the two previous elements lie in this frame (in
// units of the pattern's median spacing) and the previous element's own
// direction. The latest element's context is matched against the earlier
// elements' contexts (a Gaussian of width sigma of the difference, times a
// similarity of radius and of the change of length from the element before,
// so a row that lengthens or shortens steadily is still one pattern); the
// best match j says what came next there: the step d = F_j^T (o_(j+1) - o_j)
// and the turn F_j^T F_(j+1). The hint is element j+1's shape (samples in
// its frame) placed at o_n + F_n d, turned likewise, scaled by the radius
// change from j to n and stretched along its direction by the length change,
// snapped to the surface, so the pattern keeps its spacing, orientation and
// taper across a curved surface. With count > 1 the prediction is
// repeated from the predicted element.
//
// No hint below min_elements elements, when the elements are more than
// max_spacing brush radii apart, or when the best context similarity is
// under min_similarity (no repetition).
#include <memory>

#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/core/session.h"

namespace autosculpt {

class SurfaceQuery;

struct WithinFrameHintOptions {
  /// Elements of the pattern needed before a hint (two steps that agree).
  int min_elements = 3;
  /// Recent strokes of the brush considered.
  int history = 12;
  /// Width of the context Gaussian, in median element spacings.
  double sigma = 0.35;
  /// Minimum context similarity in [0, 1] for a hint.
  double min_similarity = 0.5;
  /// Elements farther apart than this many brush radii (the pattern's median
  /// step) are not read as one pattern: repeated details sit near each other.
  double max_spacing = 12.0;
  /// How many next strokes to predict.
  int count = 1;
  /// Snap the hints to the frame's surface.
  bool place_on_surface = true;
};

/// Stateful: keeps the frame's surface query between updates (the hint is
/// recomputed after each stroke; the AABB tree only when the mesh changes).
class WithinFrameHint {
public:
  explicit WithinFrameHint(const WithinFrameHintOptions& options = {});
  ~WithinFrameHint();
  WithinFrameHint(WithinFrameHint&&) noexcept;
  WithinFrameHint& operator=(WithinFrameHint&&) noexcept;

  /// The hint for frames[frame] in its current state (SuggestionTool::BrushHintWithin;
  /// empty when there is no repetition). Throws Error when the position is
  /// not a frame of `session`.
  const Suggestion& update(const Session& session, int frame);
  /// The same, snapping to `surface` when it is given: a query over
  /// frames[frame].current_mesh the caller already keeps (BrushHintTool passes
  /// its predictor's), instead of indexing that mesh again. Null: its own.
  const Suggestion& update(const Session& session, int frame, const SurfaceQuery* surface);
  const Suggestion& suggestion() const;
  const WithinFrameHintOptions& options() const;

  /// Up to n alternatives, best first (not in the paper: its future work):
  /// the k-th one's first step follows the k-th best matching context (e.g.
  /// in a row that changed direction once, continuing either way). Fewer
  /// when fewer contexts match; empty with no repetition. Throws as update().
  SuggestionSet alternatives(const Session& session, int frame, int n);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One-shot.
Suggestion hint_within_frame(const Session& session, int frame, const WithinFrameHintOptions& options = {});

}  // namespace autosculpt
