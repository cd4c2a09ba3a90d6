// The paper's figure cases (Fig. 9, 14, 15, 16) on constructed frames.
// Strokes are sampled one brush radius apart, the default resample spacing,
// so the samples the similarity works on are the ones built here.
#include <catch2/catch.hpp>

#include <algorithm>

#include "autosculpt/similarity/frame_matcher.h"
#include "similarity/similarity_test_util.h"

using namespace autosculpt;
using namespace autosculpt::test;

namespace {

SimilarityOptions causal_options() {
  SimilarityOptions o;
  o.neighbourhood = Neighbourhood::Causal;
  return o;
}

// Three parallel strokes of one brush type, unevenly spaced so that no two
// neighbours tie: b'1 (y = 0), b'2 (y = 1.3), b'3 (y = 2.2).
std::vector<Stroke> three_rows(StrokeId first_id) {
  return {line(first_id, 8, Vec3(0, 0, 0)), line(first_id + 1, 6, Vec3(1, 1.3, 0)),
          line(first_id + 2, 7, Vec3(0.5, 2.2, 0))};
}

}  // namespace

TEST_CASE("Fig. 14: same strokes in another order: semi-causal matches s8 to s'6, causal does not",
          "[similarity][paper]") {
  const Keyframe prev = frame_of(three_rows(1), 0);
  // F(k): the same strokes after a rigid motion.
  const Keyframe same = transformed(frame_of(three_rows(11), 1), rigid_and_scale(1.0));
  // The middle row's 4th sample: "s'6" in F(k-1).
  const SampleRef s6_prev{1, 3};

  SECTION("same order: both methods match the middle row's sample to s'6") {
    for (const SimilarityOptions& o : {SimilarityOptions(), causal_options()}) {
      const MatchResult r = match_frames(prev, same, o);
      CAPTURE(to_string(o.neighbourhood));
      CHECK(r.current[1][3].source == s6_prev);
    }
  }
  SECTION("middle row brushed last (order b1, b3, b2)") {
    const Keyframe reordered = reorder(same, {0, 2, 1});
    // The middle row is now F(k)'s third stroke: its 4th sample is "s8".
    const SampleRef s8{2, 3};
    const MatchResult semi = match_frames(prev, reordered);
    CHECK(semi.current[s8.stroke][s8.sample].source == s6_prev);
    REQUIRE(semi.primary(2) != nullptr);
    CHECK(semi.primary(2)->source == 1);

    // The causal neighbourhood of s8 now holds b3's samples, which F(k-1)'s
    // causal neighbourhood of s'6 never had, and its diffusion runs through
    // strokes in another order: it prefers a sample of the last source row.
    const MatchResult causal = match_frames(prev, reordered, causal_options());
    CHECK(causal.current[s8.stroke][s8.sample].source != s6_prev);
    CHECK(causal.current[s8.stroke][s8.sample].source.stroke != 1);
  }
}

TEST_CASE("Fig. 15: a frame brushed in another order is matched stroke for stroke", "[similarity][paper]") {
  // Strokes of different shapes and lengths, some close enough to be in each
  // other's neighbourhoods.
  const std::vector<Stroke> strokes = {
      arc(1, 12, Vec3(0, 0, 0), 5.0, 0.2),
      line(2, 8, Vec3(-2, -1.5, 0)),
      line(3, 5, Vec3(-1.5, -2.7, 0)),
      arc(4, 9, Vec3(12, 0, 0), 3.0, 1.0),
      line(5, 6, Vec3(10, 5, 0), Vec3(1, 1, 0)),
      arc(6, 10, Vec3(-10, 3, 0), 8.0, -0.5),
  };
  const Keyframe prev = frame_of(strokes, 0);
  std::vector<Stroke> moved = strokes;
  for (Stroke& s : moved) {
    s.id += 100;
    synthetic::move_stroke(s, synthetic::Motion::Bend, 0.1);
    transform_stroke(s, rigid_and_scale(1.0));
  }
  const std::vector<int> order = {3, 0, 5, 1, 4, 2};
  const Keyframe cur = reorder(frame_of(moved, 1), order);
  for (const SimilarityOptions& o : {SimilarityOptions(), [] { SimilarityOptions x; x.mean_diffusion = false; return x; }()}) {
    CAPTURE(o.mean_diffusion);
    const MatchResult r = match_frames(prev, cur, o);
    for (int k = 0; k < 6; ++k) {
      CAPTURE(k);
      const StrokeCorrespondence* p = r.primary(k);
      REQUIRE(p != nullptr);
      CHECK(p->source == order[static_cast<std::size_t>(k)]);
      CHECK(p->share > 0.5);
    }
  }
}

TEST_CASE("Fig. 16: one long current stroke against two short source strokes", "[similarity][paper]") {
  // F(k-1): a long stroke b'1, two short strokes b'2 and b'3 end to end beside
  // it (a sample's gap between them), and a long stroke b'4 elsewhere.
  const Keyframe prev = frame_of({line(1, 10, Vec3(0, 0, 0), Vec3::UnitY()), line(2, 4, Vec3(1.4, 0, 0), Vec3::UnitY()),
                                  line(3, 4, Vec3(1.4, 5, 0), Vec3::UnitY()),
                                  line(4, 10, Vec3(20, 0, 0), Vec3(1, 0.3, 0))},
                                 0);
  // F(k): b1 as b'1, and one long stroke b2 where b'2 and b'3 were.
  const Keyframe cur = transformed(
      frame_of({line(11, 10, Vec3(0, 0, 0), Vec3::UnitY()), line(12, 9, Vec3(1.4, 0, 0), Vec3::UnitY())}, 1),
      rigid_and_scale(1.0));
  const MatchResult r = match_frames(prev, cur);

  REQUIRE(r.primary(0) != nullptr);
  CHECK(r.primary(0)->source == 0);
  // b2 corresponds to both short strokes, and to nothing else.
  std::vector<int> sources;
  for (const StrokeCorrespondence& c : r.strokes)
    if (c.current == 1) sources.push_back(c.source);
  std::sort(sources.begin(), sources.end());
  CHECK(sources == std::vector<int>{1, 2});
  // Sample level: b2's first part matches b'2 sample for sample ("s6 <-> s'6"),
  // its end matches b'3 ("s7 <-> s'8").
  for (int j = 0; j < 4; ++j) CHECK(r.current[1][static_cast<std::size_t>(j)].source == SampleRef{1, j});
  CHECK(r.current[1][8].source == SampleRef{2, 3});
  int in_b3 = 0;
  for (int j = 5; j < 9; ++j) in_b3 += r.current[1][static_cast<std::size_t>(j)].source.stroke == 2;
  CHECK(in_b3 >= 3);
  // Eq. 16: every sample of b'2 is matched into b2.
  for (const SourceSampleMatch& m : r.source[1]) CHECK(m.current.stroke == 1);

  // With Eq. 15's sum compared as it is (mean_diffusion off), the end of b2
  // prefers the long stroke b'4 (a longer diagonal accumulates more), which is
  // why the default compares Upsilon per diffusion step.
  SimilarityOptions literal;
  literal.mean_diffusion = false;
  const MatchResult rl = match_frames(prev, cur, literal);
  CHECK(rl.current[1][8].source.stroke != 2);
}

TEST_CASE("Fig. 9: a match ambiguous with two strokes is resolved by the third", "[similarity][paper]") {
  // F(k-1): a stroke A far away; B with C on one side and E on the other,
  // close enough that B's neighbourhoods hold samples of both; D, a copy of B
  // with nothing around it.
  const Stroke a = arc(1, 8, Vec3(-20, 0, 0), 4.0, 0.0);
  const Keyframe prev = frame_of({a, line(2, 9, Vec3(0, 0, 0)), line(3, 9, Vec3(0, 0.6, 0)), line(4, 9, Vec3(0, -0.7, 0)),
                                  line(5, 9, Vec3(0, 20, 0))},
                                 0);
  const SampleRef s9_prev{1, 4};   // the middle of B
  const SampleRef s14_prev{4, 4};  // the middle of D
  FrameMatcher m;
  m.set_source(prev);
  Stroke a2 = a, b2 = line(12, 9, Vec3(0, 0, 0)), c2 = line(13, 9, Vec3(0, 0.6, 0));
  a2.id = 11;
  for (Stroke* s : {&a2, &b2, &c2}) transform_stroke(*s, rigid_and_scale(1.0));
  m.add_stroke(a2);
  m.add_stroke(b2);
  const SampleRef s5{1, 4};
  // Two strokes: B's neighbourhoods in F(k) hold only B's own samples, like D's.
  CHECK(m.result().current[1][4].source == s14_prev);
  CHECK(m.normalised_similarity(s14_prev, s5) > m.normalised_similarity(s9_prev, s5));
  // The third stroke, C, enters B's neighbourhoods (an incremental update of
  // existing neighbourhoods) and makes B' the better match.
  const std::size_t updates = m.stats().neighbourhood_updates;
  m.add_stroke(c2);
  CHECK(m.stats().neighbourhood_updates > updates);
  CHECK(m.result().current[1][4].source == s9_prev);
  REQUIRE(m.result().primary(1) != nullptr);
  CHECK(m.result().primary(1)->source == 1);
  REQUIRE(m.result().primary(2) != nullptr);
  CHECK(m.result().primary(2)->source == 2);
}
