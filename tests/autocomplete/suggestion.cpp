// Tests of include/autosculpt/autocomplete/suggestion.h: accepting all hints,
// a selection-brush subset, provenance and origins.
#include <catch2/catch.hpp>

#include <set>

#include "autocomplete/autocomplete_test_util.h"
#include "autosculpt/autocomplete/brush_hint.h"
#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/core/error.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/sculpt/replay.h"

using namespace autosculpt;
using namespace autosculpt::test;

namespace {

// Frame 0: four draw strokes around the sphere; frame 1: a copy of the base
// where the user re-brushed the first of them.
SculptDocument two_frame_document() {
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3));
  const Vec3 dirs[4] = {Vec3(1, 0, 0.2), Vec3(0, 1, 0.2), Vec3(-1, 0, 0.2), Vec3(0, -1, 0.2)};
  for (const Vec3& d : dirs)
    doc.apply(across(doc, BrushType::Draw, 0.25, 0.6, {d + Vec3(0, 0, 0.3), d, d - Vec3(0, 0, 0.3)}));
  doc.add_frame_from_mesh(1, make_icosphere(3));
  doc.apply(across(doc, BrushType::Draw, 0.25, 0.6, {dirs[0] + Vec3(0, 0, 0.3), dirs[0], dirs[0] - Vec3(0, 0, 0.3)}));
  return doc;
}

Suggestion manual_suggestion(double scale) {
  Suggestion s;
  s.tool = SuggestionTool::Clone;
  s.frame = 0;
  for (int k = 0; k < 3; ++k) {
    SuggestedStroke ss;
    ss.stroke = make_stroke(BrushType::Clay, 0.1 * scale, 0.5, {});
    for (int i = 0; i < 3; ++i) {
      Sample x;
      x.p = scale * Vec3(k, 0.1 * i, 0);
      x.radius = 0.1 * scale;
      ss.stroke.samples.push_back(x);
    }
    s.strokes.push_back(ss);
  }
  return s;
}

}  // namespace

TEST_CASE("suggestion: tools map to the origins the session records", "[suggestion]") {
  CHECK(origin_of(SuggestionTool::BrushHintAcross) == StrokeOrigin::Hint);
  CHECK(origin_of(SuggestionTool::BrushHintWithin) == StrokeOrigin::Hint);
  CHECK(origin_of(SuggestionTool::ManipulationHint) == StrokeOrigin::Hint);
  CHECK(origin_of(SuggestionTool::Propagation) == StrokeOrigin::Propagation);
  CHECK(origin_of(SuggestionTool::Clone) == StrokeOrigin::Clone);
  CHECK(origin_of(SuggestionTool::Interpolation) == StrokeOrigin::Interpolation);
  std::set<std::string> names;
  for (SuggestionTool t : {SuggestionTool::BrushHintAcross, SuggestionTool::BrushHintWithin, SuggestionTool::ManipulationHint, SuggestionTool::Propagation, SuggestionTool::Clone,
                 SuggestionTool::Interpolation})
    names.insert(std::string(to_string(t)));
  CHECK(names.size() == 6);
}

TEST_CASE("suggestion: hints become suggested strokes with their provenance", "[suggestion]") {
  Hints h;
  h.frame = 4;
  h.source_frame = 2;
  StrokeHint a;
  a.source = 17;
  a.brush = BrushType::Crease;
  a.mode = StrokeMode::Surface;
  a.radius = 0.3;
  a.strength = 0.7;
  a.confidence = 0.8;
  Sample x;
  x.p = Vec3(1, 2, 3);
  a.samples = {x, x};
  h.hints = {a};
  const Suggestion s = suggestion_from_hints(h, 1);
  REQUIRE(s.strokes.size() == 1);
  CHECK(s.frame == 1);
  CHECK(s.tool == SuggestionTool::BrushHintAcross);
  CHECK(s.strokes[0].stroke.brush == BrushType::Crease);
  CHECK(s.strokes[0].stroke.radius == 0.3);
  CHECK(s.strokes[0].stroke.strength == 0.7);
  CHECK(s.strokes[0].stroke.samples.size() == 2);
  CHECK(s.strokes[0].stroke.samples[0].radius == 0.3);  // filled from the stroke
  CHECK(s.strokes[0].provenance.source_frame == 2);
  CHECK(s.strokes[0].provenance.source_strokes == std::vector<StrokeId>{17});
  CHECK(s.strokes[0].confidence == 0.8);
  CHECK(s.score == Approx(0.8));
}

TEST_CASE("suggestion: a selection stroke selects the hints within its radius, at any scale", "[suggestion]") {
  for (double scale : {1.0, 1e-3, 250.0}) {
    INFO("scale " << scale);
    const Suggestion s = manual_suggestion(scale);
    // A selection line along y = 0.5 at x in [0.5, 1.5]: radius 0.45 misses
    // (closest sample of stroke 1 is 0.3 away in y but at x = 1: inside), so
    // test the radius boundary on stroke 1 precisely.
    auto selection = [&](double y, double r) {
      Stroke sel = make_stroke(BrushType::Smooth, r * scale, 0.5, {});
      Sample a, b;
      a.p = scale * Vec3(0.8, y, 0);
      b.p = scale * Vec3(1.2, y, 0);
      a.radius = b.radius = r * scale;
      sel.samples = {a, b};
      return sel;
    };
    // Stroke 1's nearest sample is at y = 0.2: distance 0.3 from y = 0.5.
    CHECK(select_by_stroke(s, selection(0.5, 0.31)) == std::vector<std::size_t>{1});
    CHECK(select_by_stroke(s, selection(0.5, 0.29)).empty());
    // Per-sample radii: a selection whose radius grows along it reaches stroke 2 only at its end.
    Stroke grow = selection(-0.5, 0.1);
    grow.samples[0].p = scale * Vec3(0, -0.5, 0);
    grow.samples[1].p = scale * Vec3(2, -0.5, 0);
    grow.samples[1].radius = 0.6 * scale;
    CHECK(select_by_stroke(s, grow) == std::vector<std::size_t>{2});
  }
}

TEST_CASE("suggestion: accepting all hints applies exactly the predicted strokes with the real brushes", "[suggestion]") {
  SculptDocument doc = two_frame_document();
  BrushHintTool tool;
  const Suggestion& sg = tool.update(doc);
  REQUIRE(sg.frame == 1);
  REQUIRE(sg.strokes.size() >= 2);
  const Suggestion kept = sg;
  const std::size_t before = doc.session().frames[1].strokes().size();
  const std::set<StrokeId> old_ids = [&] {
    const auto v = doc.session().operation_ids();
    return std::set<StrokeId>(v.begin(), v.end());
  }();
  const std::vector<StrokeId> ids = accept(doc, kept);
  REQUIRE(ids.size() == kept.strokes.size());
  for (StrokeId id : ids) CHECK(old_ids.count(id) == 0);
  CHECK(std::set<StrokeId>(ids.begin(), ids.end()).size() == ids.size());

  const Keyframe& f = doc.session().frames[1];
  const auto strokes = f.strokes();
  REQUIRE(strokes.size() == before + kept.strokes.size());
  for (std::size_t k = 0; k < kept.strokes.size(); ++k) {
    const Stroke& got = *strokes[before + k];
    CHECK(got.origin == StrokeOrigin::Hint);
    CHECK(got.id == ids[k]);
    CHECK(got.brush == kept.strokes[k].stroke.brush);
    REQUIRE(got.samples.size() == kept.strokes[k].stroke.samples.size());
    for (std::size_t i = 0; i < got.samples.size(); ++i) CHECK(got.samples[i].p == kept.strokes[k].stroke.samples[i].p);
  }
  // The mesh is the frame's start with the manual stroke and the hinted
  // strokes brushed by the engine: the same as brushing them by hand.
  std::vector<Operation> ops = f.operations;
  const TriangleMesh replayed = replay_operations(*f.start_mesh, ops);
  CHECK(max_vertex_distance(doc.mesh(1).to_triangle_mesh(), replayed) == 0.0);
  // ... and the hinted strokes did change the shape.
  CHECK(max_vertex_distance(doc.mesh(1).to_triangle_mesh(), *doc.session().frames[0].start_mesh) > 0.0);
  // Each accepted stroke is its own undo step.
  for (std::size_t k = 0; k < kept.strokes.size(); ++k) CHECK(doc.undo());
  CHECK(doc.session().frames[1].strokes().size() == before);
}

TEST_CASE("suggestion: partial acceptance applies exactly the strokes a selection stroke passes over", "[suggestion]") {
  SculptDocument doc = two_frame_document();
  BrushHintTool tool;
  const Suggestion sg = tool.update(doc);
  REQUIRE(sg.strokes.size() >= 2);
  // A selection dab on the middle sample of the last suggested stroke.
  const Stroke& target = sg.strokes.back().stroke;
  Stroke sel = make_stroke(BrushType::Smooth, 0.5 * target.radius, 0.5, {target.samples[target.samples.size() / 2]});
  const std::vector<std::size_t> chosen = select_by_stroke(sg, sel);
  REQUIRE(!chosen.empty());
  CHECK(std::find(chosen.begin(), chosen.end(), sg.strokes.size() - 1) != chosen.end());
  CHECK(chosen.size() < sg.strokes.size());
  const std::size_t before = doc.session().frames[1].strokes().size();
  const std::vector<StrokeId> ids = accept(doc, sg, chosen);
  const auto strokes = doc.session().frames[1].strokes();
  REQUIRE(strokes.size() == before + chosen.size());
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    CHECK(strokes[before + k]->id == ids[k]);
    CHECK(strokes[before + k]->samples.front().p == sg.strokes[chosen[k]].stroke.samples.front().p);
  }
}

TEST_CASE("suggestion: accepting rejects a missing frame or stroke and changes nothing", "[suggestion]") {
  SculptDocument doc = two_frame_document();
  Suggestion s = manual_suggestion(1.0);
  s.frame = 5;
  CHECK_THROWS_AS(accept(doc, s), Error);
  s.frame = 1;
  CHECK_THROWS_AS(accept(doc, s, {0, 3}), Error);
  CHECK(doc.session().frames[1].strokes().size() == 1);
  CHECK(doc.current_frame() == 1);
  // Accepting into another frame than the current one leaves the current frame current.
  doc.set_current_frame(0);
  s.frame = 1;
  accept(doc, s, {0});
  CHECK(doc.current_frame() == 0);
  CHECK(doc.session().frames[1].strokes().size() == 2);
  CHECK(doc.session().frames[1].strokes().back()->origin == StrokeOrigin::Clone);
}
