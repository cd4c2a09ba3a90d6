#include "autosculpt/editing/accept_suggestion.h"

#include <string>

#include "autosculpt/core/error.h"
#include "autosculpt/sculpt/sculpt_document.h"

namespace autosculpt::editing {

std::vector<std::size_t> all_strokes(const Suggestion& suggestion) {
  std::vector<std::size_t> v(suggestion.strokes.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = i;
  return v;
}

std::vector<Operation> accept_suggestion(SculptDocument& doc, const Suggestion& suggestion,
                                         const std::vector<std::size_t>& indices, bool with_manipulations,
                                         const std::function<void(const Operation&)>& applied) {
  // Validate everything up front, so a bad index applies nothing.
  if (suggestion.frame < 0 || suggestion.frame >= doc.frame_count())
    throw Error("accept: the suggestion is for frame position " + std::to_string(suggestion.frame) +
                ", which does not exist");
  for (std::size_t i : indices)
    if (i >= suggestion.strokes.size())
      throw Error("accept: stroke index " + std::to_string(i) + " is out of range");
  const StrokeOrigin origin = origin_of(suggestion.tool);
  std::vector<Operation> done;
  // The library accepts a whole suggestion; a one-operation suggestion per
  // call lets the journal see each operation before the next is applied.
  Suggestion one;
  one.tool = suggestion.tool;
  one.frame = suggestion.frame;
  auto record = [&](Operation op, const std::vector<StrokeId>& ids) {
    if (!ids.empty()) std::visit([&](auto& o) { o.id = ids.front(); }, op);
    std::visit([&](auto& o) { o.origin = origin; }, op);
    if (applied) applied(op);
    done.push_back(std::move(op));
  };
  if (with_manipulations) {
    for (const SuggestedManipulation& m : suggestion.manipulations) {
      one.manipulations = {m};
      one.strokes.clear();
      record(m.manipulation, accept(doc, one, {}, true));
    }
  }
  one.manipulations.clear();
  for (std::size_t i : indices) {
    one.strokes = {suggestion.strokes[i]};
    Stroke s = suggestion.strokes[i].stroke;
    s.has_origin = true;
    record(s, accept(doc, one, {0}, false));
  }
  doc.set_current_frame(suggestion.frame);
  return done;
}

}  // namespace autosculpt::editing
