#pragma once
// What an editing host does with a suggestion beyond the model
// (autocomplete/suggestion.h): accept it operation by operation, so each
// applied operation can be journalled before the next one is applied.
#include <cstddef>
#include <functional>
#include <vector>

#include "autosculpt/autocomplete/suggestion.h"

namespace autosculpt {
class SculptDocument;
}

namespace autosculpt::editing {

/// Applies the suggestion's manipulations (when with_manipulations) and the
/// strokes at `indices` to the document's frame suggestion.frame through
/// autosculpt::accept, one operation at a time (one document step each, origin
/// origin_of(tool), fresh id). `applied` (if set) is called with each operation
/// as recorded (id and origin filled in) right after it is applied, so a caller
/// can journal them one by one. Leaves suggestion.frame current. Returns them
/// all, in order. Throws Error for a bad frame or index (before applying
/// anything) or an operation the engine rejects (the ones before it stay applied).
std::vector<Operation> accept_suggestion(SculptDocument& doc, const Suggestion& suggestion,
                                         const std::vector<std::size_t>& indices, bool with_manipulations,
                                         const std::function<void(const Operation&)>& applied = {});

/// All stroke indices of a suggestion.
std::vector<std::size_t> all_strokes(const Suggestion& suggestion);

}  // namespace autosculpt::editing
