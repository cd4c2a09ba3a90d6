#include "autosculpt/autocomplete/suggestion.h"

#include <algorithm>
#include <string>

#include "autosculpt/core/error.h"
#include "autosculpt/sculpt/sculpt_document.h"
#include "predict/stroke_registration.h"

namespace autosculpt {

std::string_view to_string(SuggestionTool t) {
  switch (t) {
    case SuggestionTool::BrushHintAcross: return "brush_hint_across";
    case SuggestionTool::BrushHintWithin: return "brush_hint_within";
    case SuggestionTool::ManipulationHint: return "manipulation_hint";
    case SuggestionTool::Propagation: return "propagation";
    case SuggestionTool::Clone: return "clone";
    case SuggestionTool::Interpolation: return "interpolation";
  }
  return "unknown";
}

StrokeOrigin origin_of(SuggestionTool t) {
  switch (t) {
    case SuggestionTool::BrushHintAcross:
    case SuggestionTool::BrushHintWithin:
    case SuggestionTool::ManipulationHint: return StrokeOrigin::Hint;
    case SuggestionTool::Propagation: return StrokeOrigin::Propagation;
    case SuggestionTool::Clone: return StrokeOrigin::Clone;
    case SuggestionTool::Interpolation: return StrokeOrigin::Interpolation;
  }
  return StrokeOrigin::Hint;
}

Suggestion suggestion_from_hints(const Hints& hints, int frame, SuggestionTool tool) {
  Suggestion s;
  s.tool = tool;
  s.frame = frame;
  double sum = 0.0;
  for (const StrokeHint& h : hints.hints) {
    SuggestedStroke ss;
    ss.stroke.id = 0;
    ss.stroke.brush = h.brush;
    ss.stroke.mode = h.mode;
    ss.stroke.radius = h.radius;
    ss.stroke.strength = h.strength;
    ss.stroke.origin = origin_of(tool);
    ss.stroke.samples = h.samples;
    for (Sample& x : ss.stroke.samples) {
      x.brush = h.brush;
      if (!(x.radius > 0)) x.radius = h.radius;
    }
    ss.provenance.tool = tool;
    ss.provenance.source_frame = hints.source_frame;
    ss.provenance.source_strokes = {h.source};
    ss.confidence = std::clamp(h.confidence, 0.0, 1.0);
    sum += ss.confidence;
    s.strokes.push_back(std::move(ss));
  }
  s.score = s.strokes.empty() ? 0.0 : sum / static_cast<double>(s.strokes.size());
  return s;
}

namespace {

double sample_radius(const Stroke& s, std::size_t i) {
  const double r = s.samples[i].radius;
  return r > 0 ? r : s.radius;
}

// Whether p lies within the selection's (linearly interpolated) radius of its polyline.
bool within_selection(const Vec3& p, const Stroke& sel) {
  const auto& v = sel.samples;
  if (v.size() == 1) return (p - v[0].p).norm() <= sample_radius(sel, 0);
  for (std::size_t i = 1; i < v.size(); ++i) {
    const detail::SegmentPoint sp = detail::closest_on_segment(v[i - 1].p, v[i].p, p);
    const double r = (1.0 - sp.t) * sample_radius(sel, i - 1) + sp.t * sample_radius(sel, i);
    if (sp.distance <= r) return true;
  }
  return false;
}

}  // namespace

std::vector<std::size_t> select_by_stroke(const Suggestion& suggestion, const Stroke& selection) {
  std::vector<std::size_t> out;
  if (selection.samples.empty()) return out;
  for (std::size_t k = 0; k < suggestion.strokes.size(); ++k) {
    for (const Sample& x : suggestion.strokes[k].stroke.samples) {
      if (within_selection(x.p, selection)) {
        out.push_back(k);
        break;
      }
    }
  }
  return out;
}

std::vector<StrokeId> accept(SculptDocument& doc, const Suggestion& suggestion) {
  std::vector<std::size_t> all(suggestion.strokes.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  return accept(doc, suggestion, all, true);
}

std::vector<StrokeId> accept(SculptDocument& doc, const Suggestion& suggestion,
                             const std::vector<std::size_t>& strokes, bool with_manipulations) {
  if (suggestion.frame < 0 || suggestion.frame >= doc.frame_count())
    throw Error("accept: the suggestion is for frame position " + std::to_string(suggestion.frame) +
                ", which the document does not have (" + std::to_string(doc.frame_count()) + " frames)");
  for (std::size_t i : strokes)
    if (i >= suggestion.strokes.size())
      throw Error("accept: stroke index " + std::to_string(i) + " is out of range (the suggestion has " +
                  std::to_string(suggestion.strokes.size()) + " strokes)");
  const StrokeOrigin origin = origin_of(suggestion.tool);
  const int previous = doc.current_frame();
  doc.set_current_frame(suggestion.frame);
  std::vector<StrokeId> ids;
  auto record = [&](Operation op) {
    const std::vector<StrokeId> got = doc.apply(std::move(op));
    ids.insert(ids.end(), got.begin(), got.end());
  };
  try {
    if (with_manipulations) {
      for (const SuggestedManipulation& m : suggestion.manipulations) {
        Manipulation x = m.manipulation;
        x.id = 0;
        x.origin = origin;
        record(x);
      }
    }
    for (std::size_t i : strokes) {
      Stroke x = suggestion.strokes[i].stroke;
      x.id = 0;
      x.origin = origin;
      x.has_origin = true;
      record(std::move(x));
    }
  } catch (...) {
    if (previous >= 0) doc.set_current_frame(previous);
    throw;
  }
  if (previous >= 0) doc.set_current_frame(previous);
  return ids;
}

}  // namespace autosculpt
