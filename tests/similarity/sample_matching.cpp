#include <catch2/catch.hpp>

#include "autosculpt/similarity/sample_matching.h"
#include "similarity/similarity_test_util.h"

using namespace autosculpt;
using namespace autosculpt::test;

namespace {

// A result for `nsrc` source strokes and one current stroke whose samples'
// best source strokes are `best` (-1: none), quality q each.
MatchResult votes(const std::vector<int>& source_sizes, const std::vector<int>& best, double q = 0.8) {
  MatchResult r;
  for (int n : source_sizes) r.source.emplace_back(static_cast<std::size_t>(n));
  r.current.emplace_back();
  for (std::size_t j = 0; j < best.size(); ++j) {
    CurrentSampleMatch m;
    if (best[j] >= 0) {
      m.source = {best[j], 0};
      m.quality = q;
      m.similarity = 0.1;
      m.diffusion_length = 1;
    }
    r.current[0].push_back(m);
  }
  return r;
}

std::vector<Stroke> strokes_of_sizes(const std::vector<int>& sizes, StrokeId first) {
  std::vector<Stroke> s;
  for (std::size_t k = 0; k < sizes.size(); ++k)
    s.push_back(line(first + static_cast<StrokeId>(k), sizes[k], Vec3(0, 3.0 * static_cast<double>(k), 0)));
  return s;
}

std::vector<const Stroke*> ptrs(const std::vector<Stroke>& s) {
  std::vector<const Stroke*> p;
  for (const Stroke& x : s) p.push_back(&x);
  return p;
}

}  // namespace

TEST_CASE("match_strokes: primary by share, secondaries over secondary_share", "[similarity][sample_matching]") {
  const std::vector<Stroke> src = strokes_of_sizes({4, 5, 5, 3}, 1);
  const std::vector<Stroke> cur = strokes_of_sizes({10}, 11);
  MatchResult r = votes({4, 5, 5, 3}, {1, 1, 1, 1, 1, 1, 2, 2, 2, 3});
  // Eq. 16 put all of source stroke 2's samples on the current stroke.
  for (SourceSampleMatch& m : r.source[2]) m.current = {0, 7};
  SimilarityOptions o;
  match_strokes(r, ptrs(src), ptrs(cur), o);
  REQUIRE(r.strokes.size() == 2);
  CHECK(r.strokes[0].source == 1);
  CHECK(r.strokes[0].primary);
  CHECK(r.strokes[0].share == Approx(0.6));
  CHECK(r.strokes[0].coverage == 0.0);
  CHECK(r.strokes[0].score == Approx(0.8 * 0.6));
  CHECK(r.strokes[0].source_id == 2);
  CHECK(r.strokes[0].current_id == 11);
  CHECK(r.strokes[1].source == 2);
  CHECK_FALSE(r.strokes[1].primary);
  CHECK(r.strokes[1].share == Approx(0.3));
  CHECK(r.strokes[1].coverage == Approx(1.0));
  CHECK(r.strokes[1].score == Approx(0.8));  // quality x max(share, coverage)
  // Source stroke 3 has 10% of the votes: below secondary_share.
  CHECK(r.primary(0) == &r.strokes[0]);
  CHECK(r.primary(1) == nullptr);

  const std::vector<StrokeMatch> all = to_stroke_matches(r);
  REQUIRE(all.size() == 2);
  CHECK(all[1].stroke == 11);
  CHECK(all[1].source == 3);
  CHECK(to_stroke_matches(r, true).size() == 1);

  o.secondary_share = 0.35;
  match_strokes(r, ptrs(src), ptrs(cur), o);
  CHECK(r.strokes.size() == 1);
  o.min_match_score = 0.5;  // the primary scores 0.48: the stroke is unmatched
  match_strokes(r, ptrs(src), ptrs(cur), o);
  CHECK(r.strokes.empty());
}

TEST_CASE("match_strokes: unmatched samples count against the share, ties go to quality", "[similarity][sample_matching]") {
  const std::vector<Stroke> src = strokes_of_sizes({4, 4}, 1);
  const std::vector<Stroke> cur = strokes_of_sizes({4}, 11);
  MatchResult r = votes({4, 4}, {0, 1, -1, -1});
  r.current[0][1].quality = 0.9;
  match_strokes(r, ptrs(src), ptrs(cur), SimilarityOptions());
  REQUIRE(r.strokes.size() == 2);
  CHECK(r.strokes[0].source == 1);  // equal shares (0.25), higher quality
  CHECK(r.strokes[0].share == Approx(0.25));
  CHECK(r.strokes[1].source == 0);

  MatchResult none = votes({4, 4}, {-1, -1, -1, -1});
  match_strokes(none, ptrs(src), ptrs(cur), SimilarityOptions());
  CHECK(none.strokes.empty());
}
