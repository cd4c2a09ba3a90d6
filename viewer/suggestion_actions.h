#pragma once
// What the viewer does with a suggestion: turn the predictor's hints into the
// shared suggestion model, find the hinted strokes a selection-brush stroke
// passes over, and accept hinted strokes into the document.
//
// These are the viewer-side stand-ins for autosculpt::suggestion_from_hints,
// select_by_stroke and accept (autocomplete/suggestion.h), whose bodies live
// on another branch: when they are merged, these three functions forward to
// them and nothing else in the viewer changes.
#include <cstddef>
#include <functional>
#include <vector>

#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/core/hints.h"

namespace autosculpt {
class SculptDocument;
}

namespace autosculpt::viewer {

/// The hints as a suggestion of the across-frame brush-hint tool for frame
/// position `frame_pos`.
Suggestion to_suggestion(const Hints& hints, int frame_pos, Tool tool = Tool::BrushHintAcross);

/// Indices of the suggested strokes with a sample within the selection
/// stroke's radius (per-sample radii honoured) of its polyline.
std::vector<std::size_t> strokes_under(const Suggestion& suggestion, const Stroke& selection);

/// Applies the suggestion's manipulations (when with_manipulations) and the
/// strokes at `indices` to the document's frame suggestion.frame, each as one
/// document step with origin origin_of(tool) and a fresh id. `applied` (if
/// set) is called with each operation as recorded (id filled in) right after
/// it is applied, so a caller can journal them one by one. Returns them all,
/// in order. Throws Error for a bad frame or index (before applying anything)
/// or an operation the engine rejects (the ones before it stay applied).
std::vector<Operation> accept_suggestion(SculptDocument& doc, const Suggestion& suggestion,
                                         const std::vector<std::size_t>& indices, bool with_manipulations,
                                         const std::function<void(const Operation&)>& applied = {});

/// All stroke indices of a suggestion.
std::vector<std::size_t> all_strokes(const Suggestion& suggestion);

/// origin_of(tool) and to_string(tool) without the library's bodies (same mapping).
Origin origin_for(Tool tool);
const char* tool_name(Tool tool);

}  // namespace autosculpt::viewer
