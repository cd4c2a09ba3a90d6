// Tests of editing/accept_suggestion.h: accepting through the library applies
// the picked strokes with the hint origin, fresh ids, one step each, and
// reports each operation (for the journal) as it is applied.
#include "autosculpt/editing/accept_suggestion.h"

#include <catch2/catch.hpp>

#include "autosculpt/core/error.h"
#include "autosculpt/sculpt/sculpt_document.h"
#include "editing_test_util.h"

using namespace autosculpt;
using namespace autosculpt::editing;

namespace {
Hints three_hints() {
  Hints h;
  h.frame = 4;
  h.source_frame = 0;
  for (int i = 0; i < 3; ++i) {
    const Stroke s = editing_test::sphere_stroke(-0.5 + 0.5 * i);
    StrokeHint x;
    x.source = 10 + i;
    x.brush = s.brush;
    x.radius = s.radius;
    x.strength = 0.4;
    x.confidence = 0.5 + 0.1 * i;
    x.samples = s.samples;
    h.hints.push_back(x);
  }
  return h;
}
}  // namespace

TEST_CASE("accept_suggestion applies the chosen strokes as hints with fresh ids", "[suggestion]") {
  SculptDocument doc{Session()};
  doc.add_frame_from_base(0);
  doc.apply(editing_test::sphere_stroke(0.0));
  const auto before = doc.mesh().positions();
  const Suggestion s = suggestion_from_hints(three_hints(), 0);
  int calls = 0;
  const std::vector<Operation> done =
      accept_suggestion(doc, s, {0, 2}, true, [&](const Operation&) { ++calls; });
  CHECK(calls == 2);
  REQUIRE(done.size() == 2);
  const auto strokes = doc.session().frames[0].strokes();
  REQUIRE(strokes.size() == 3);
  CHECK(strokes[1]->origin == StrokeOrigin::Hint);
  CHECK(strokes[2]->origin == StrokeOrigin::Hint);
  CHECK(strokes[1]->id != strokes[0]->id);
  CHECK(strokes[2]->id != strokes[1]->id);
  CHECK(std::get<Stroke>(done[1]).id == strokes[2]->id);
  CHECK(std::get<Stroke>(done[0]).origin == StrokeOrigin::Hint);
  CHECK(doc.mesh().positions() != before);
  // One step each.
  CHECK(doc.undo());
  CHECK(doc.undo());
  CHECK(doc.session().frames[0].strokes().size() == 1);
  // Bad index or frame: nothing applied.
  CHECK_THROWS_AS(accept_suggestion(doc, s, {5}, true), Error);
  Suggestion elsewhere = s;
  elsewhere.frame = 3;
  CHECK_THROWS_AS(accept_suggestion(doc, elsewhere, {0}, true), Error);
  CHECK(doc.session().frames[0].strokes().size() == 1);
}
