#include "suggestion_actions.h"

#include <algorithm>
#include <string>

#include "autosculpt/core/error.h"
#include "autosculpt/sculpt/sculpt_document.h"

namespace autosculpt::viewer {

Origin origin_for(Tool tool) {
  switch (tool) {
    case Tool::BrushHintAcross:
    case Tool::BrushHintWithin:
    case Tool::ManipulationHint: return Origin::Hint;
    case Tool::Propagation: return Origin::Propagation;
    case Tool::Clone: return Origin::Clone;
    case Tool::Interpolation: return Origin::Interpolation;
  }
  return Origin::Hint;
}

const char* tool_name(Tool tool) {
  switch (tool) {
    case Tool::BrushHintAcross: return "brush hint across frames";
    case Tool::BrushHintWithin: return "brush hint within a frame";
    case Tool::ManipulationHint: return "manipulation hint";
    case Tool::Propagation: return "edit propagation";
    case Tool::Clone: return "workflow clone";
    case Tool::Interpolation: return "interpolation";
  }
  return "?";
}

Suggestion to_suggestion(const Hints& hints, int frame_pos, Tool tool) {
  Suggestion s;
  s.tool = tool;
  s.frame = frame_pos;
  for (const StrokeHint& h : hints.hints) {
    if (h.samples.size() < 2 || !(h.radius > 0)) continue;
    SuggestedStroke ss;
    ss.stroke.brush = h.brush;
    ss.stroke.mode = h.mode;
    ss.stroke.radius = h.radius;
    ss.stroke.strength = std::clamp(h.strength, 0.0, 1.0);
    ss.stroke.samples = h.samples;
    ss.provenance.tool = tool;
    ss.provenance.source_frame = hints.source_frame;
    ss.provenance.source_strokes = {h.source};
    ss.confidence = h.confidence;
    s.score += h.confidence;
    s.strokes.push_back(std::move(ss));
  }
  return s;
}

namespace {
double point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}
}  // namespace

std::vector<std::size_t> strokes_under(const Suggestion& suggestion, const Stroke& selection) {
  std::vector<std::size_t> out;
  const auto& sel = selection.samples;
  if (sel.empty()) return out;
  for (std::size_t i = 0; i < suggestion.strokes.size(); ++i) {
    bool hit = false;
    for (const Sample& s : suggestion.strokes[i].stroke.samples) {
      for (std::size_t k = 0; k < sel.size() && !hit; ++k) {
        const double r = sel[k].has_radius && sel[k].radius > 0 ? sel[k].radius : selection.radius;
        const Vec3& a = sel[k].p;
        const Vec3& b = k + 1 < sel.size() ? sel[k + 1].p : sel[k].p;
        if (point_segment_distance(s.p, a, b) <= r) hit = true;
      }
      if (hit) break;
    }
    if (hit) out.push_back(i);
  }
  return out;
}

std::vector<std::size_t> all_strokes(const Suggestion& suggestion) {
  std::vector<std::size_t> v(suggestion.strokes.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = i;
  return v;
}

std::vector<Operation> accept_suggestion(SculptDocument& doc, const Suggestion& suggestion,
                                         const std::vector<std::size_t>& indices, bool with_manipulations,
                                         const std::function<void(const Operation&)>& applied) {
  if (suggestion.frame < 0 || suggestion.frame >= doc.frame_count())
    throw Error("accept: the suggestion is for frame position " + std::to_string(suggestion.frame) +
                ", which does not exist");
  for (std::size_t i : indices)
    if (i >= suggestion.strokes.size())
      throw Error("accept: stroke index " + std::to_string(i) + " is out of range");
  doc.set_current_frame(suggestion.frame);
  const Origin origin = origin_for(suggestion.tool);
  std::vector<Operation> done;
  auto record = [&](Operation op, const std::vector<StrokeId>& ids) {
    // One id per applied operation (no symmetry: the document's options have none).
    if (!ids.empty()) std::visit([&](auto& o) { o.id = ids.front(); }, op);
    if (applied) applied(op);
    done.push_back(std::move(op));
  };
  if (with_manipulations) {
    for (const SuggestedManipulation& m : suggestion.manipulations) {
      Manipulation op = m.manipulation;
      op.id = 0;
      op.origin = origin;
      record(op, doc.apply(op));
    }
  }
  for (std::size_t i : indices) {
    Stroke s = suggestion.strokes[i].stroke;
    s.id = 0;
    s.origin = origin;
    s.has_origin = true;
    for (Sample& p : s.samples) p.brush = s.brush;
    record(s, doc.apply(s));
  }
  return done;
}

}  // namespace autosculpt::viewer
