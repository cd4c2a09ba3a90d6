// Tests of include/autosculpt/autocomplete/brush_hint.h: the across-frame
// brush hint follows the user's strokes; alternatives are ranked and distinct.
#include <catch2/catch.hpp>

#include "autocomplete/autocomplete_test_util.h"
#include "autosculpt/autocomplete/brush_hint.h"
#include "autosculpt/core/error.h"
#include "autosculpt/mesh/icosphere.h"

using namespace autosculpt;
using namespace autosculpt::test;

namespace {

const Vec3 kDirs[4] = {Vec3(1, 0, 0.2), Vec3(0, 1, 0.2), Vec3(-1, 0, 0.2), Vec3(0, -1, 0.2)};

Stroke ridge(const SculptDocument& doc, int k, double shift = 0.0) {
  const Vec3 d = kDirs[k] + Vec3(0, 0, shift);
  return across(doc, BrushType::Draw, 0.25, 0.6, {d + Vec3(0, 0, 0.3), d, d - Vec3(0, 0, 0.3)});
}

}  // namespace

TEST_CASE("brush hint: the suggestion follows each new stroke", "[brush_hint]") {
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3));
  for (int k = 0; k < 4; ++k) doc.apply(ridge(doc, k));
  BrushHintTool tool;
  CHECK(tool.update(doc).empty());  // the first frame has nothing to predict from
  doc.add_frame_from_mesh(1, make_icosphere(3));
  doc.apply(ridge(doc, 0, 0.1));
  const Suggestion first = tool.update(doc);
  REQUIRE(first.strokes.size() == 3);  // the three ridges not brushed yet
  CHECK(first.frame == 1);
  CHECK(first.tool == Tool::BrushHintAcross);
  for (const SuggestedStroke& s : first.strokes) {
    CHECK(s.provenance.source_frame == 0);
    CHECK(s.provenance.source_strokes.size() == 1);
    CHECK(s.confidence >= 0.0);
    CHECK(s.confidence <= 1.0);
  }
  // The user brushes the second ridge: it is no longer suggested.
  doc.apply(ridge(doc, 1, 0.1));
  const Suggestion second = tool.update(doc);
  CHECK(second.strokes.size() == 2);
  const StrokeId brushed_source = doc.session().frames[0].strokes()[1]->id;
  for (const SuggestedStroke& s : second.strokes) CHECK(s.provenance.source_strokes.front() != brushed_source);
  CHECK(tool.hints().matches.size() == 2);
}

TEST_CASE("brush hint: alternatives are ranked best first, distinct, and bounded", "[brush_hint]") {
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3));
  for (int k = 0; k < 4; ++k) doc.apply(ridge(doc, k));
  doc.add_frame_from_mesh(1, make_icosphere(3));
  for (int k = 0; k < 2; ++k) doc.apply(ridge(doc, k, 0.15));
  doc.add_frame_from_mesh(2, make_icosphere(3));
  doc.apply(ridge(doc, 0, 0.3));
  const Session& s = doc.session();
  SuggestionSet set = alternative_brush_hints(s, 2, 4);
  REQUIRE(!set.empty());
  CHECK(set.alternatives.size() <= 4);
  for (std::size_t i = 1; i < set.alternatives.size(); ++i)
    CHECK(set.alternatives[i - 1].score >= set.alternatives[i].score);
  // Two alternatives differ in what they suggest (stroke count or placement).
  for (std::size_t i = 0; i < set.alternatives.size(); ++i)
    for (std::size_t j = i + 1; j < set.alternatives.size(); ++j) {
      const Suggestion& a = set.alternatives[i];
      const Suggestion& b = set.alternatives[j];
      bool differ = a.strokes.size() != b.strokes.size();
      for (std::size_t k = 0; !differ && k < a.strokes.size(); ++k)
        differ = a.strokes[k].stroke.samples.front().p != b.strokes[k].stroke.samples.front().p;
      CHECK(differ);
    }
  // Frame 0 (with three ridges frame 1 lacks) appears as a source of its own.
  bool from_frame0 = false;
  for (const Suggestion& a : set.alternatives)
    for (const SuggestedStroke& x : a.strokes) from_frame0 = from_frame0 || x.provenance.source_frame == 0;
  CHECK(from_frame0);
  // n bounds the count; the cursor cycles.
  CHECK(alternative_brush_hints(s, 2, 1).alternatives.size() == 1);
  const Suggestion* first = set.active();
  set.next();
  if (set.alternatives.size() > 1) CHECK(set.active() != first);
  set.previous();
  CHECK(set.active() == first);
  CHECK_THROWS_AS(alternative_brush_hints(s, 2, 0), Error);
  CHECK_THROWS_AS(alternative_brush_hints(s, 3, 1), Error);
  CHECK(alternative_brush_hints(s, 0, 2).empty());
}
