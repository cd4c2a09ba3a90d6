// Tests of include/autosculpt/autocomplete/brush_hint.h: the across-frame
// brush hint follows the user's strokes; alternatives are ranked and distinct.
#include <catch2/catch.hpp>

#include "autocomplete/autocomplete_test_util.h"
#include "autosculpt/autocomplete/brush_hint.h"
#include "autosculpt/autocomplete/shape_distance.h"
#include "autosculpt/core/error.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/predict/predictor.h"

using namespace autosculpt;
using namespace autosculpt::test;

namespace {

const Vec3 kDirs[4] = {Vec3(1, 0, 0.2), Vec3(0, 1, 0.2), Vec3(-1, 0, 0.2), Vec3(0, -1, 0.2)};

Stroke ridge(const SculptDocument& doc, int k, double shift = 0.0) {
  const Vec3 d = kDirs[k] + Vec3(0, 0, shift);
  return across(doc, BrushType::Draw, 0.25, 0.6, {d + Vec3(0, 0, 0.3), d, d - Vec3(0, 0, 0.3)});
}

// The mean distance of the hint for source stroke `src` to that stroke carried
// by `carry` (+inf when no hint comes from it).
double hint_error(const Suggestion& sg, const Stroke& src, const Eigen::Affine3d& carry) {
  for (const SuggestedStroke& h : sg.strokes) {
    if (h.provenance.source_strokes.empty() || h.provenance.source_strokes[0] != src.id) continue;
    REQUIRE(h.stroke.samples.size() == src.samples.size());
    double d = 0;
    for (std::size_t i = 0; i < src.samples.size(); ++i) d += (h.stroke.samples[i].p - carry * src.samples[i].p).norm();
    return d / static_cast<double>(src.samples.size());
  }
  return std::numeric_limits<double>::infinity();
}

// A rotation by `a` about the z axis through the origin.
Manipulation rotate(double a) {
  Manipulation m;
  m.op = ManipulationOp::Rotate;
  m.axis = Vec3::UnitZ();
  m.angle = a;
  m.center = Vec3::Zero();
  return m;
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
  CHECK(first.tool == SuggestionTool::BrushHintAcross);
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

TEST_CASE("brush hint: frames posed afresh by their manipulations get hints where the body went", "[brush_hint]") {
  // Each frame starts from the sphere and is posed by a rotation about z, then
  // brushed: frame 1's hints are frame 0's ridges carried by the pose change.
  // (a1 = 0.9 would hit a SculptMesh::pick miss on the rotated icosphere: reported.)
  const double a0 = 0.3, a1 = 0.8;
  auto posed_ridge = [&](const SculptDocument& doc, int k, double angle) {
    const Mat3 r = Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix();
    const Vec3 d = kDirs[k];
    // Nine samples along the ridge, about a quarter radius apart, as brushing gives them.
    std::vector<Sample> v;
    for (int i = 0; i <= 8; ++i) v.push_back(surface_sample(doc, r * (d + Vec3(0, 0, 0.29 - 0.07 * i)), 0.25));
    return make_stroke(BrushType::Draw, 0.25, 0.6, v);
  };
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3));
  doc.apply(rotate(a0));
  for (int k = 0; k < 4; ++k) doc.apply(posed_ridge(doc, k, a0));
  doc.add_frame_from_mesh(1, make_icosphere(3));
  doc.apply(rotate(a1));
  doc.apply(posed_ridge(doc, 0, a1));
  const Session& ses = doc.session();
  // What the predictor is given: frame 0 in its body frame, so that frame 1's
  // pose carries each stroke by exactly the pose change a1 - a0.
  const Keyframe given = source_for(ses.frames[0], ses.frames[1]);
  const Eigen::Affine3d carry = frame_manipulation_transform(ses.frames[1]);
  const Mat3 step = Eigen::AngleAxisd(a1 - a0, Vec3::UnitZ()).toRotationMatrix();
  const auto orig = ses.frames[0].strokes();
  const auto mapped = given.strokes();
  REQUIRE(mapped.size() == orig.size());
  for (std::size_t k = 0; k < orig.size(); ++k) {
    CHECK(mapped[k]->id == orig[k]->id);
    for (std::size_t i = 0; i < orig[k]->samples.size(); ++i) {
      CHECK((carry * mapped[k]->samples[i].p - step * orig[k]->samples[i].p).norm() < 1e-12);
      CHECK((mapped[k]->samples[i].n - Eigen::AngleAxisd(-a0, Vec3::UnitZ()) * orig[k]->samples[i].n).norm() < 1e-12);
    }
  }
  // A copy keeps the source as it is.
  SculptDocument chain;
  chain.add_frame_from_mesh(0, make_icosphere(2));
  chain.apply(rotate(a0));
  chain.apply(posed_ridge(chain, 0, a0));
  chain.add_frame_copy(1, 0);
  CHECK(source_for(chain.session().frames[0], chain.session().frames[1]).strokes()[0]->samples[0].p ==
        chain.session().frames[0].strokes()[0]->samples[0].p);
  // The tool suggests the three ridges it did not match (the four ridges are
  // alike, so which one the matcher pairs with the brushed one is its call).
  BrushHintTool tool;
  const Suggestion sg = tool.update(doc);
  REQUIRE(sg.strokes.size() == 3);
  REQUIRE(tool.hints().matches.size() == 1);
  const StrokeId brushed = tool.hints().matches.at(0).source;
  for (const SuggestedStroke& h : sg.strokes) CHECK(h.provenance.source_strokes.front() != brushed);
}

TEST_CASE("brush hint: a frame re-sculpted from the base keeps the body where it is while a limb grows",
          "[brush_hint]") {
  // Frame 0: a trunk pulled up from the top, two branches pulled from the
  // sides, a clay stroke across the trunk. Frame 1 starts afresh from the
  // sphere (turned a little about z, the trunk's axis).
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3));
  doc.apply(pull(doc, BrushType::Drag, Vec3(0, 0, 1), Vec3(0, 0, 1), 0.9, 0.35, 4));
  doc.apply(pull(doc, BrushType::Drag, Vec3(1, 0, 0.3), Vec3(1, 0, 0.6), 0.4, 0.2, 4));
  doc.apply(pull(doc, BrushType::Drag, Vec3(-0.5, 0.8, 0.3), Vec3(-0.5, 0.8, 0.6), 0.4, 0.2, 4));
  {
    Sample a = surface_sample(doc, Vec3(0.2, 0, 1), 0.3), b = surface_sample(doc, Vec3(-0.2, 0.1, 1), 0.3);
    REQUIRE(std::min(a.p.z(), b.p.z()) > 1.1);  // on the trunk, above the unit sphere
    doc.apply(make_stroke(BrushType::Clay, 0.3, 0.5, {a, b}));
  }
  const double turn = 0.1;
  const Eigen::Affine3d carry(Eigen::AngleAxisd(turn, Vec3::UnitZ()));
  doc.add_frame_from_mesh(1, make_icosphere(3));
  doc.apply(rotate(turn));
  const std::vector<const Stroke*> src = doc.session().frames[0].strokes();
  BrushHintTool tool;
  // Before the first stroke nothing of frame 1 tells the strokes apart from
  // frame 0's: the sphere has no trunk yet, so it is no evidence (the clay
  // stroke on the trunk stays up there, the trunk straight).
  const Suggestion before = tool.update(doc);
  REQUIRE(before.strokes.size() == 4);
  for (std::size_t k = 0; k < 4; ++k) CHECK(hint_error(before, *src[k], carry) <= 0.01 * src[k]->radius);
  // The trunk brushed longer: one straight stroke fits the body's pose and
  // its flip equally well; the body stays, the branches' hints with it
  // (within a radius: the trunk's growth drags its surroundings a little).
  doc.apply(pull(doc, BrushType::Drag, Vec3(0, 0, 1), Vec3(0, 0, 1), 1.4, 0.35, 4));
  const Suggestion after = tool.update(doc);
  REQUIRE(after.strokes.size() == 3);
  for (std::size_t k = 1; k < 3; ++k) CHECK(hint_error(after, *src[k], carry) <= src[k]->radius);
}

TEST_CASE("brush hint: a limb brushed shorter does not shrink the body's other hints", "[brush_hint]") {
  // Frame 0: a tail pulled out along -x, its tip swung to one side; two eyes
  // drawn at +x, four legs. Frame 1 starts afresh from the sphere, moved
  // along x by a manipulation, and the tail is brushed again, half as long,
  // its tip straight or swung to the other side: the one stroke is all the
  // evidence. A similarity fitted to it scales the whole body by about a
  // half and ICP on its samples slides it; the manipulations alone explain
  // it too and move the body least, so the eyes' hints stay where the
  // manipulation put them (within a radius: the tail's change drags its
  // surroundings a little).
  auto tail = [](const SculptDocument& doc, double length, double swing) {
    const Sample start = surface_sample(doc, Vec3(-1, 0, 0), 0.45);
    std::vector<Sample> v{start};
    for (int i = 1; i <= 4; ++i) {
      Sample x = start;
      const double f = i / 4.0;
      x.p = start.p + Vec3(-f * length, f * f * swing, 0);
      v.push_back(x);
    }
    return make_stroke(BrushType::Drag, 0.45, 0.5, v);
  };
  for (const double swing : {0.0, 0.3}) {
    CAPTURE(swing);
    SculptDocument doc;
    doc.add_frame_from_mesh(0, make_icosphere(3));
    doc.apply(tail(doc, 1.2, -swing));
    for (const double y : {0.4, -0.4}) doc.apply(across(doc, BrushType::Draw, 0.2, 1.0, {Vec3(0.8, y, 0.6), Vec3(0.8, 1.1 * y, 0.6)}));
    // Four legs.
    for (const Vec3& at : {Vec3(-0.4, 1, -0.8), Vec3(-0.4, -1, -0.8), Vec3(0.5, 1, -0.8), Vec3(0.5, -1, -0.8)})
      doc.apply(pull(doc, BrushType::SnakeHook, at, Vec3(0.1, at.y(), -0.8), 0.5, 0.22, 4));
    // Frame 1: the body moved along x by a manipulation (swimming forward), then the tail.
    doc.add_frame_from_mesh(1, make_icosphere(3));
    const Vec3 moved(0.5, 0, 0);
    Manipulation m;
    m.op = ManipulationOp::Translate;
    m.translation = moved;
    doc.apply(m);
    doc.apply(tail(doc, 0.6, swing));
    const std::vector<const Stroke*> src = doc.session().frames[0].strokes();
    BrushHintTool tool;
    const Suggestion sg = tool.update(doc);
    for (std::size_t k = 1; k < 3; ++k) {
      CAPTURE(k);
      CHECK(hint_error(sg, *src[k], Eigen::Affine3d(Eigen::Translation3d(moved))) <= src[k]->radius);
    }
  }
}

TEST_CASE("brush hint: another frame at the same position (a frame inserted before it) starts the state afresh",
          "[brush_hint]") {
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3));
  for (int k = 0; k < 4; ++k) doc.apply(ridge(doc, k));
  doc.add_frame_from_mesh(4, make_icosphere(3));
  doc.apply(ridge(doc, 0, 0.1));
  doc.apply(ridge(doc, 1, 0.1));
  const Session a = doc.session();
  // The same source frame (same operations, same mesh object), and at position
  // 1 another frame: index 2, the other two ridges brushed lower.
  Session b = a;
  doc.add_frame_from_mesh(2, make_icosphere(3));
  doc.apply(ridge(doc, 2, -0.1));
  doc.apply(ridge(doc, 3, -0.1));
  b.frames[1] = doc.session().frames[1];
  REQUIRE(b.frames[1].index == 2);
  REQUIRE(b.frames[0].current_mesh == a.frames[0].current_mesh);
  BrushHintTool tool;
  tool.update(a, 1);
  const Suggestion warm = tool.update(b, 1);
  const Suggestion cold = suggestion_from_hints(predict(b, 2), 1);
  REQUIRE(warm.strokes.size() == cold.strokes.size());
  REQUIRE_FALSE(warm.strokes.empty());
  for (std::size_t i = 0; i < warm.strokes.size(); ++i) {
    REQUIRE(warm.strokes[i].stroke.samples.size() == cold.strokes[i].stroke.samples.size());
    for (std::size_t j = 0; j < warm.strokes[i].stroke.samples.size(); ++j)
      CHECK(warm.strokes[i].stroke.samples[j].p == cold.strokes[i].stroke.samples[j].p);
  }
  CHECK_THROWS_AS(tool.update(b, 2), Error);
  CHECK(tool.update(b, 0).empty());
}

namespace {

// A dab (one sample) on the equator at longitude phi.
Stroke equator_dab(const SculptDocument& doc, double phi) {
  return across(doc, BrushType::Draw, 0.15, 0.6, {Vec3(std::cos(phi), std::sin(phi), 0)});
}

Stroke dab_at(const Vec3& p, double radius) {
  Sample s;
  s.p = p;
  s.n = p.normalized();
  return make_stroke(BrushType::Draw, radius, 0.6, {s});
}

}  // namespace

TEST_CASE("brush hint: the within-frame repetition's next element, in the first frame and where no across-frame hint covers it",
          "[brush_hint]") {
  const double step = 0.4;
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3));
  for (int k = 0; k < 5; ++k) doc.apply(equator_dab(doc, k * step));
  // The first frame: nothing to predict from across frames, but the row goes on.
  BrushHintTool tool;
  const Suggestion first = tool.update(doc);
  REQUIRE(first.strokes.size() == 1);
  CHECK(first.tool == SuggestionTool::BrushHintAcross);
  CHECK(first.strokes[0].provenance.tool == SuggestionTool::BrushHintWithin);
  const Vec3 next(std::cos(5 * step), std::sin(5 * step), 0);
  CHECK((first.strokes[0].stroke.samples.at(0).p - next).norm() < 0.25 * step);
  CHECK(first.score == Approx(first.strokes[0].confidence));
  BrushHintOptions across_only;
  across_only.within_frame = false;
  BrushHintTool without(across_only);
  CHECK(without.update(doc).empty());

  // Frame 1 re-brushes the first three: the across-frame hints are the other
  // two; the repetition's next element is the fourth, which they cover.
  doc.add_frame_from_mesh(1, make_icosphere(3));
  for (int k = 0; k < 3; ++k) doc.apply(equator_dab(doc, k * step));
  const Suggestion second = tool.update(doc);
  CHECK(second.strokes.size() == 2);
  for (const SuggestedStroke& s : second.strokes) CHECK(s.provenance.tool == SuggestionTool::BrushHintAcross);
  CHECK(second.strokes.size() == without.update(doc).strokes.size());
  // All five re-brushed, and a sixth beyond frame 0's row: nothing left
  // across frames; the row's next element is new, so it is offered.
  for (int k = 3; k < 6; ++k) doc.apply(equator_dab(doc, k * step));
  const Suggestion third = tool.update(doc);
  CHECK(without.update(doc).empty());
  REQUIRE(third.strokes.size() == 1);
  CHECK(third.strokes[0].provenance.tool == SuggestionTool::BrushHintWithin);
  CHECK(third.strokes[0].provenance.source_frame == 1);
  const Vec3 seventh(std::cos(6 * step), std::sin(6 * step), 0);
  CHECK((third.strokes[0].stroke.samples.at(0).p - seventh).norm() < 0.25 * step);
  // Snapped with the predictor's query of the frame's mesh, it is the
  // one-shot within-frame hint's element (its own query), bit for bit.
  const Suggestion alone = hint_within_frame(doc.session(), 1);
  REQUIRE(alone.strokes.size() == 1);
  CHECK(alone.strokes[0].stroke.samples.at(0).p == third.strokes[0].stroke.samples.at(0).p);
  CHECK(alone.strokes[0].confidence == third.strokes[0].confidence);
}

TEST_CASE("brush hint: merge_within_frame drops what the frame or the across-frame hints already have", "[brush_hint]") {
  const double r = 0.1;
  Keyframe frame;
  for (int k = 0; k < 3; ++k) frame.operations.emplace_back(dab_at(Vec3(1, 0.5 * k, 0), r));
  auto within_at = [&](const Vec3& p, double confidence) {
    Suggestion w;
    w.tool = SuggestionTool::BrushHintWithin;
    SuggestedStroke s;
    s.stroke = dab_at(p, r);
    s.provenance.tool = SuggestionTool::BrushHintWithin;
    s.confidence = confidence;
    w.strokes.push_back(s);
    return w;
  };
  Suggestion across_sg;
  SuggestedStroke a;
  a.stroke = dab_at(Vec3(1, 2.0, 0), r);
  a.confidence = 1.0;
  across_sg.strokes.push_back(a);
  // A new place: appended, the score the mean of all.
  {
    Suggestion s = across_sg;
    CHECK(merge_within_frame(s, within_at(Vec3(1, 1.5, 0), 0.5), frame) == 1);
    REQUIRE(s.strokes.size() == 2);
    CHECK(s.strokes[1].provenance.tool == SuggestionTool::BrushHintWithin);
    CHECK(s.score == Approx(0.75));
  }
  // On an across-frame hint (0.3 radii off): dropped.
  {
    Suggestion s = across_sg;
    CHECK(merge_within_frame(s, within_at(Vec3(1, 2.03, 0), 0.5), frame) == 0);
    CHECK(s.strokes.size() == 1);
  }
  // On a stroke already brushed (the row wrapped round onto its start): dropped.
  {
    Suggestion s = across_sg;
    CHECK(merge_within_frame(s, within_at(Vec3(1, 0.02, 0), 0.5), frame) == 0);
  }
  // Another brush is no cover.
  {
    Suggestion s = across_sg;
    Suggestion w = within_at(Vec3(1, 2.0, 0), 0.5);
    w.strokes[0].stroke.brush = BrushType::Clay;
    CHECK(merge_within_frame(s, w, frame) == 1);
  }
  // A dense row of dabs (0.4 radii apart) continues: the next dab is 0.4
  // radii from the last one, which does not cover it.
  {
    Keyframe dense;
    for (int k = 0; k < 4; ++k) dense.operations.emplace_back(dab_at(Vec3(1, 0.04 * k, 0), r));
    Suggestion s;
    CHECK(merge_within_frame(s, within_at(Vec3(1, 0.16, 0), 0.5), dense) == 1);
  }
  // Bad input.
  Suggestion s;
  CHECK_THROWS_AS(merge_within_frame(s, within_at(Vec3(1, 1.5, 0), 0.5), frame, -1.0), Error);
  CHECK_THROWS_AS(merge_within_frame(s, within_at(Vec3(1, 1.5, 0), 0.5), frame, std::nan("")), Error);
  Suggestion nan_within = within_at(Vec3(std::nan(""), 0, 0), 0.5);
  CHECK_NOTHROW(merge_within_frame(s, nan_within, frame));
}

TEST_CASE("brush hint: a frame that repeats the one before last (a sway swinging back) is hinted from it", "[brush_hint]") {
  // Four tentacles pulled down from around the equator, swung sideways one
  // way in frames 0 and 2 and the other way in frame 1; each frame afresh
  // from the sphere. Once frame 2's first tentacle shows the swing of frame
  // 0, the other three are hinted from frame 0, where they are.
  auto tentacle = [](const SculptDocument& doc, int t, int frame) {
    const double phi = M_PI / 2 * t;
    const Vec3 out(std::cos(phi), std::sin(phi), 0), side(-std::sin(phi), std::cos(phi), 0);
    const double swing = frame % 2 ? -0.6 : 0.6;
    return pull(doc, BrushType::Drag, out - Vec3(0, 0, 0.3), out + swing * side, 0.8, 0.2, 4);
  };
  SculptDocument doc;
  for (int f = 0; f < 3; ++f) {
    doc.add_frame_from_mesh(f, make_icosphere(3));
    if (f < 2)
      for (int t = 0; t < 4; ++t) doc.apply(tentacle(doc, t, f));
  }
  BrushHintTool tool;
  BrushHintOptions one;
  one.period_frames = 1;
  BrushHintTool previous_only(one);
  // No stroke yet: nothing tells the sources apart, F(k-1) it is.
  CHECK(tool.update(doc).strokes.size() == 4);
  CHECK(tool.hints().source_frame == 1);
  doc.apply(tentacle(doc, 0, 2));
  const Suggestion& sg = tool.update(doc);
  CHECK(tool.hints().source_frame == 0);
  CHECK(previous_only.update(doc).strokes.size() == 3);
  CHECK(previous_only.hints().source_frame == 1);
  REQUIRE(sg.strokes.size() == 3);
  for (const SuggestedStroke& h : sg.strokes) {
    CHECK(h.provenance.source_frame == 0);
    // Where frame 0's tentacle lies (the same sphere, the same swing).
    double best = std::numeric_limits<double>::infinity();
    for (const Stroke* src : doc.session().frames[0].strokes())
      best = std::min(best, path_distance(h.stroke.samples, src->samples) / src->radius);
    CHECK(best < 0.5);
  }
  // The stroke edited in place (its id kept) into frame 1's swing: from frame 1 again.
  Session edited = doc.session();
  auto& ops = edited.frames[2].operations;
  for (auto it = ops.rbegin(); it != ops.rend(); ++it)
    if (auto* st = std::get_if<Stroke>(&*it)) {
      st->samples = edited.frames[1].strokes().front()->samples;
      break;
    }
  tool.update(edited, 2);
  CHECK(tool.hints().source_frame == 1);
  tool.update(doc.session(), 2);
  CHECK(tool.hints().source_frame == 0);
  // A frame copying frame 1 carries frame 1's shape: hinted from it, whatever the strokes.
  SculptDocument chain;
  for (int f = 0; f < 2; ++f) {
    chain.add_frame_from_mesh(f, make_icosphere(3));
    for (int t = 0; t < 4; ++t) chain.apply(tentacle(chain, t, f));
  }
  chain.add_frame_copy(2, 1);
  chain.apply(tentacle(chain, 0, 2));
  BrushHintTool tool_copy;
  tool_copy.update(chain);
  CHECK(tool_copy.hints().source_frame == 1);
  // Growth (each frame's tentacles longer, no swing) repeats F(k-1) best: kept.
  auto grown = [](const SculptDocument& d, int t, int frame) {
    const double phi = M_PI / 2 * t;
    const Vec3 out(std::cos(phi), std::sin(phi), 0);
    return pull(d, BrushType::Drag, out - Vec3(0, 0, 0.3), out - Vec3(0, 0, 0.3), 0.4 + 0.3 * frame, 0.2, 4);
  };
  SculptDocument growing;
  for (int f = 0; f < 3; ++f) {
    growing.add_frame_from_mesh(f, make_icosphere(3));
    for (int t = 0; t < (f < 2 ? 4 : 1); ++t) growing.apply(grown(growing, t, f));
  }
  BrushHintTool tool_growing;
  CHECK(tool_growing.update(growing).strokes.size() == 3);
  CHECK(tool_growing.hints().source_frame == 1);
}
