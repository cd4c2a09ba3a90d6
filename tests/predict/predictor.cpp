#include <catch2/catch.hpp>

#include "autosculpt/core/error.h"
#include "autosculpt/predict/predictor.h"

using namespace autosculpt;

namespace {
Stroke row(StrokeId id, BrushType b, double y, double r = 0.05) {
  Stroke s;
  s.id = id;
  s.brush = b;
  s.radius = r;
  for (int j = 0; j < 6; ++j) {
    Sample smp;
    smp.p = Vec3(0.1 * j, y, 1.0);
    smp.n = Vec3::UnitZ();
    smp.radius = r;
    s.samples.push_back(smp);
  }
  return s;
}

Session two_frames() {
  Session s;
  Keyframe a, b;
  a.index = 0;
  b.index = 5;
  for (int i = 0; i < 3; ++i) a.operations.emplace_back(row(i + 1, BrushType::Clay, 0.3 * i));
  b.operations.emplace_back(row(10, BrushType::Clay, 0.01));  // re-brushes source stroke 1
  s.frames = {a, b};
  s.reindex();
  s.resolve_meshes();
  return s;
}
}  // namespace

TEST_CASE("identity copies the unmatched source strokes and reports matches", "[predict]") {
  const Session s = two_frames();
  PredictOptions o;
  o.method = PredictMethod::Identity;
  const Hints h = predict(s, 5, o);
  CHECK(h.method == "identity");
  CHECK(h.frame == 5);
  CHECK(h.source_frame == 0);
  REQUIRE(h.matches.size() == 1);
  CHECK(h.matches[0].stroke == 10);
  CHECK(h.matches[0].source == 1);
  REQUIRE(h.hints.size() == 2);
  for (const StrokeHint& hint : h.hints) {
    CHECK(hint.source != 1);
    CHECK(hint.confidence >= 0.0);
    CHECK(hint.confidence <= 1.0);
    CHECK(hint.samples.size() == 6);
  }
  CHECK(h.elapsed_ms >= 0.0);
}

TEST_CASE("identity moves hints by the frame's manipulations", "[predict]") {
  Session s = two_frames();
  Manipulation m;
  m.id = 99;
  m.op = ManipulationOp::Translate;
  m.translation = Vec3(0, 0, 3);
  s.frames[1].operations.insert(s.frames[1].operations.begin(), m);
  s.resolve_meshes();
  PredictOptions o;
  o.method = PredictMethod::Identity;
  const Hints h = predict(s, 5, o);
  REQUIRE(!h.hints.empty());
  for (const StrokeHint& hint : h.hints)
    for (const Sample& smp : hint.samples) CHECK(smp.p.z() == Approx(4.0));
}

TEST_CASE("predict rejects a missing frame and a first frame", "[predict]") {
  const Session s = two_frames();
  CHECK_THROWS_WITH(predict(s, 4), Catch::Contains("not in the session"));
  CHECK_THROWS_WITH(predict(s, 0), Catch::Contains("no earlier frame"));
}

TEST_CASE("prediction method names round-trip and unknown names are refused", "[predict]") {
  for (const std::string& name : prediction_methods()) {
    const auto m = parse_prediction_method(name);
    REQUIRE(m);
    CHECK(to_string(*m) == name);
  }
  CHECK(prediction_methods().size() == 3);
  CHECK_FALSE(parse_prediction_method("magic"));
  CHECK_FALSE(parse_prediction_method("Semi-Causal"));
  CHECK_FALSE(parse_prediction_method(""));
}
