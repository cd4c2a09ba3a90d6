#pragma once
// The suggestion model shared by every autocomplete tool: what a tool
// proposes (hinted strokes or manipulations, each with its provenance and a
// confidence), and what the user does with it: accept all, accept the subset
// a selection-brush stroke passes over, or ignore it (keep brushing; the tool
// recomputes the suggestion after each new stroke).
//
// Accepting applies the strokes with the real brushes to the document's
// current frame and records them with their origin (hint, propagation,
// clone, interpolation), so a session can tell manual from autocompleted work.
//
// A tool may offer alternatives: SuggestionSet holds them ranked, best first,
// and the user cycles through them.
#include <cstddef>
#include <string_view>
#include <vector>

#include "autosculpt/core/hints.h"
#include "autosculpt/core/keyframe.h"
#include "autosculpt/core/manipulation.h"
#include "autosculpt/core/stroke.h"

namespace autosculpt {

class SculptDocument;

/// The autocomplete tool that made a suggestion.
enum class SuggestionTool : std::uint8_t {
  BrushHintAcross,   ///< brush hint across frames (the predictor)
  BrushHintWithin,   ///< brush hint within a frame (spatial repetition)
  ManipulationHint,  ///< extrapolated manipulations for a new frame
  Propagation,       ///< edit propagation
  Clone,             ///< workflow clone
  Interpolation,     ///< in-betweens and extrapolation
};
std::string_view to_string(SuggestionTool t);
/// The stroke origin recorded when a suggestion of tool `t` is accepted.
StrokeOrigin origin_of(SuggestionTool t);

/// Where a suggested operation came from.
struct Provenance {
  SuggestionTool tool = SuggestionTool::BrushHintAcross;
  int source_frame = -1;                ///< timeline index of the frame its sources are in (-1: none)
  std::vector<StrokeId> source_strokes;  ///< the strokes (or manipulations) it was derived from
};

struct SuggestedStroke {
  Stroke stroke;  ///< brush, mode, radius, strength, samples; id and origin are set on acceptance
  Provenance provenance;
  double confidence = 0.0;  ///< in [0, 1]
};

struct SuggestedManipulation {
  Manipulation manipulation;
  Provenance provenance;
  double confidence = 0.0;  ///< in [0, 1]
};

struct Suggestion {
  SuggestionTool tool = SuggestionTool::BrushHintAcross;
  int frame = -1;  ///< position in SculptDocument / Session::frames the suggestion is for
  std::vector<SuggestedManipulation> manipulations;  ///< applied before the strokes
  std::vector<SuggestedStroke> strokes;
  double score = 0.0;  ///< ranking among alternatives (higher is better)

  bool empty() const { return strokes.empty() && manipulations.empty(); }
};

/// Ranked alternatives (best first) with a cursor to cycle through them.
struct SuggestionSet {
  std::vector<Suggestion> alternatives;
  std::size_t current = 0;

  bool empty() const { return alternatives.empty(); }
  const Suggestion* active() const { return empty() ? nullptr : &alternatives[current % alternatives.size()]; }
  void next() { if (!empty()) current = (current + 1) % alternatives.size(); }
  void previous() { if (!empty()) current = (current + alternatives.size() - 1) % alternatives.size(); }
};

/// The predictor's hints as a suggestion of tool `tool` for frame `frame`.
Suggestion suggestion_from_hints(const Hints& hints, int frame, SuggestionTool tool = SuggestionTool::BrushHintAcross);

/// The indices of the suggested strokes a selection-brush stroke passes over:
/// a suggested stroke is selected when one of its samples lies within the
/// selection stroke's radius (per-sample radii honoured) of the selection
/// polyline. Manipulations are not selected by strokes.
std::vector<std::size_t> select_by_stroke(const Suggestion& suggestion, const Stroke& selection);

/// Applies the suggestion's manipulations and then the strokes with indices in
/// `strokes` (all of them when `all` is true) to the document's frame
/// `suggestion.frame`, as one undo step per operation, each recorded with
/// origin origin_of(suggestion.tool) and a fresh session-unique id. Returns the
/// ids given. Throws Error when the frame does not exist or an index is out of range.
std::vector<StrokeId> accept(SculptDocument& doc, const Suggestion& suggestion);
std::vector<StrokeId> accept(SculptDocument& doc, const Suggestion& suggestion,
                             const std::vector<std::size_t>& strokes, bool with_manipulations = true);

}  // namespace autosculpt
