// FrameMatcher: the global similarity (Eq. 15), normalisation, candidates and
// Eq. 16, invariances, incremental updates and bad input.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "autosculpt/core/error.h"
#include "autosculpt/similarity/frame_matcher.h"
#include "similarity/similarity_test_util.h"

using namespace autosculpt;
using namespace autosculpt::test;
namespace syn = autosculpt::synthetic;

namespace {

syn::FramePair creature_pair(std::uint32_t seed, double fraction = 0.6) {
  syn::CreatureOptions co;
  co.seed = seed;
  syn::FramePairOptions fo;
  fo.motion = syn::Motion::Rigid;
  fo.amount = 0.5;
  fo.brushed_fraction = fraction;
  fo.shuffle = true;
  fo.seed = 100 + seed;
  return syn::make_frame_pair(co, fo);
}

std::vector<int> primaries(const MatchResult& r, std::size_t n) {
  std::vector<int> out;
  for (std::size_t c = 0; c < n; ++c) {
    const StrokeCorrespondence* p = r.primary(static_cast<int>(c));
    out.push_back(p ? p->source : -1);
  }
  return out;
}

// Fraction of current samples whose best source sample is the same in a and b
// (b's strokes are a's permuted: b's stroke k is a's stroke order[k]).
double best_agreement(const MatchResult& a, const MatchResult& b, const std::vector<int>& order) {
  std::size_t same = 0, total = 0;
  for (std::size_t k = 0; k < b.current.size(); ++k) {
    const auto& sa = a.current[static_cast<std::size_t>(order[k])];
    const auto& sb = b.current[k];
    REQUIRE(sa.size() == sb.size());
    for (std::size_t j = 0; j < sa.size(); ++j) {
      same += sa[j].source == sb[j].source;
      ++total;
    }
  }
  return total ? static_cast<double>(same) / static_cast<double>(total) : 1.0;
}

std::vector<int> identity_order(std::size_t n) {
  std::vector<int> o(n);
  std::iota(o.begin(), o.end(), 0);
  return o;
}

void check_same_result(const MatchResult& a, const MatchResult& b) {
  REQUIRE(a.source.size() == b.source.size());
  for (std::size_t k = 0; k < a.source.size(); ++k) {
    REQUIRE(a.source[k].size() == b.source[k].size());
    for (std::size_t i = 0; i < a.source[k].size(); ++i) {
      CHECK(a.source[k][i].current == b.source[k][i].current);
      CHECK(a.source[k][i].similarity == b.source[k][i].similarity);
    }
  }
  REQUIRE(a.current.size() == b.current.size());
  for (std::size_t k = 0; k < a.current.size(); ++k)
    for (std::size_t j = 0; j < a.current[k].size(); ++j) {
      CHECK(a.current[k][j].source == b.current[k][j].source);
      CHECK(a.current[k][j].similarity == b.current[k][j].similarity);
    }
  REQUIRE(a.strokes.size() == b.strokes.size());
  for (std::size_t k = 0; k < a.strokes.size(); ++k) {
    CHECK(a.strokes[k].current == b.strokes[k].current);
    CHECK(a.strokes[k].source == b.strokes[k].source);
    CHECK(a.strokes[k].score == b.strokes[k].score);
  }
}

SimilarityOptions with(Neighbourhood n, bool mean = true) {
  SimilarityOptions o;
  o.neighbourhood = n;
  o.mean_diffusion = mean;
  return o;
}

}  // namespace

TEST_CASE("Upsilon accumulates Delta along the diagonal of the stroke pair", "[similarity][frame_matcher]") {
  // All strokes of one brush; samples one radius apart, so no resampling happens.
  const Keyframe prev = frame_of({line(1, 8, Vec3(0, 0, 0)), line(2, 6, Vec3(1, 1.3, 0)), arc(3, 7, Vec3(0, 9, 0), 4.0, 0.0)});
  const Keyframe cur = frame_of({line(11, 5, Vec3(0, 0.2, 0)), arc(12, 6, Vec3(0, 9, 0), 4.0, 0.3)}, 1);
  const auto ps = prev.strokes();
  const auto cs = cur.strokes();
  for (Neighbourhood nb : {Neighbourhood::SemiCausal, Neighbourhood::Causal}) {
    CAPTURE(to_string(nb));
    FrameMatcher m(with(nb));
    m.set_source(prev);
    m.set_current(cur);
    const MatchResult& r = m.result();
    // Flattened brushing order (one brush type): the causal diagonal's path.
    std::vector<SampleRef> src_order, cur_order;
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < static_cast<int>(ps[static_cast<std::size_t>(k)]->samples.size()); ++i) src_order.push_back({k, i});
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < static_cast<int>(cs[static_cast<std::size_t>(k)]->samples.size()); ++j) cur_order.push_back({k, j});
    for (std::size_t ci = 0; ci < cur_order.size(); ++ci) {
      double norm_sum = 0.0;
      for (std::size_t si = 0; si < src_order.size(); ++si) {
        const SampleRef s = cur_order[ci], sp = src_order[si];
        double expect = 0.0;
        if (nb == Neighbourhood::SemiCausal) {
          for (int d = 0; d <= std::min(s.sample, sp.sample); ++d)
            expect += m.local_similarity({sp.stroke, sp.sample - d}, {s.stroke, s.sample - d});
        } else {
          for (std::size_t d = 0; d <= std::min(ci, si); ++d)
            expect += m.local_similarity(src_order[si - d], cur_order[ci - d]);
        }
        CHECK(m.global_similarity(sp, s) == Approx(expect).epsilon(1e-5).margin(1e-6));
        norm_sum += m.normalised_similarity(sp, s);
      }
      // Normalisation over s'; a sample whose Upsilon is 0 everywhere (the
      // first causal sample: nothing brushed before it) has no match.
      const SampleRef s = cur_order[ci];
      if (r.current[static_cast<std::size_t>(s.stroke)][static_cast<std::size_t>(s.sample)].source.stroke >= 0)
        CHECK(norm_sum == Approx(1.0).epsilon(1e-5));
      else
        CHECK((nb == Neighbourhood::Causal && ci == 0));
    }
  }
}

TEST_CASE("stored Upsilon matches Delta summed along the diagonal on a sculpted scene", "[similarity][frame_matcher]") {
  // A richer scene than above: every neighbourhood structure (isolated and
  // clustered strokes, dabs, freeform strokes, curls) and deformed samples
  // (m-hat not zero), so that every kernel path is compared with Delta as
  // local_similarity() computes it.
  syn::FramePair fp = creature_pair(11);
  int k = 0;
  for (Stroke* st : fp.source.strokes())
    for (Sample& x : st->samples)
      if (++k % 5 == 0) {
        x.A = Eigen::AngleAxisd(0.01 * (k % 13), Vec3::UnitZ()).toRotationMatrix();
        x.delta = Vec3(0.0, 0.002 * (k % 7), 0.0);
      }
  // A stroke that curls back on itself in both frames: same-stroke neighbours
  // far along it (offsets the batched kernel does not hold).
  for (Keyframe* f : {&fp.source, &fp.current}) {
    f->operations.emplace_back(make_stroke(5000, 30, [](int i) {
      const double a = 0.45 * i;
      return Vec3(3.0 + 0.6 * std::cos(a), 0.6 * std::sin(a), 0.02 * i);
    }, 0.15));
    synthetic::reindex(*f);
  }
  const auto ps = fp.source.strokes();
  const auto cs = fp.current.strokes();
  for (Neighbourhood nb : {Neighbourhood::SemiCausal, Neighbourhood::Causal}) {
    CAPTURE(to_string(nb));
    SimilarityOptions o = with(nb);
    o.resample_spacing = 0.0;  // address the samples as given
    FrameMatcher m(o);
    m.set_source(fp.source);
    m.set_current(fp.current);
    int checked = 0;
    std::uint32_t rnd = 12345;
    auto next = [&](std::size_t n) { rnd = rnd * 1664525u + 1013904223u; return static_cast<std::size_t>(rnd >> 8) % n; };
    while (checked < (nb == Neighbourhood::SemiCausal ? 3000 : 100)) {
      const std::size_t a = next(ps.size()), c = next(cs.size());
      if (ps[a]->brush != cs[c]->brush) continue;
      const SampleRef sp{static_cast<int>(a), static_cast<int>(next(ps[a]->samples.size()))};
      const SampleRef s{static_cast<int>(c), static_cast<int>(next(cs[c]->samples.size()))};
      double expect = 0.0;
      if (nb == Neighbourhood::SemiCausal) {
        for (int d = 0; d <= std::min(s.sample, sp.sample); ++d)
          expect += m.local_similarity({sp.stroke, sp.sample - d}, {s.stroke, s.sample - d});
      } else {
        // Walk back along the brushing order of the brush type, across strokes.
        SampleRef x = sp, y = s;
        auto back = [](const std::vector<Stroke*>& st, SampleRef r) {
          const BrushType b = st[static_cast<std::size_t>(r.stroke)]->brush;
          if (r.sample > 0) return SampleRef{r.stroke, r.sample - 1};
          for (int q = r.stroke - 1; q >= 0; --q)
            if (st[static_cast<std::size_t>(q)]->brush == b)
              return SampleRef{q, static_cast<int>(st[static_cast<std::size_t>(q)]->samples.size()) - 1};
          return SampleRef{-1, -1};
        };
        while (x.stroke >= 0 && y.stroke >= 0) {
          expect += m.local_similarity(x, y);
          x = back(ps, x);
          y = back(cs, y);
        }
      }
      CHECK(m.global_similarity(sp, s) == Approx(expect).epsilon(2e-5).margin(1e-5));
      ++checked;
    }
  }
}

TEST_CASE("Eq. 16: each source sample takes its best candidate, duplicates are allowed", "[similarity][frame_matcher]") {
  const syn::FramePair fp = creature_pair(3);
  SimilarityOptions o;
  FrameMatcher m(o);
  m.set_source(fp.source);
  m.set_current(fp.current);
  const MatchResult r = m.result();
  const auto ps = fp.source.strokes();
  const auto cs = fp.current.strokes();
  // Samples of F(k) per brush, to brute-force the candidates.
  std::size_t matched = 0, shared = 0;
  std::map<std::pair<int, int>, int> uses;
  for (std::size_t k = 0; k < ps.size(); ++k) {
    for (std::size_t i = 0; i < ps[k]->samples.size(); ++i) {
      const SampleRef sp{static_cast<int>(k), static_cast<int>(i)};
      double best = -1.0;
      for (std::size_t c = 0; c < cs.size(); ++c) {
        if (cs[c]->brush != ps[k]->brush) continue;
        for (std::size_t j = 0; j < cs[c]->samples.size(); ++j) {
          const SampleRef s{static_cast<int>(c), static_cast<int>(j)};
          const CurrentSampleMatch& cm = r.current[c][j];
          if (cm.source.stroke < 0) continue;
          const double v = m.normalised_similarity(sp, s);
          // s' is a candidate of s when it reaches 35% of s's best.
          if (v >= o.candidate_threshold * cm.similarity * (1 + 1e-6) && v > best) best = v;
        }
      }
      const SourceSampleMatch& sm = r.source[k][i];
      if (best < 0) {
        // No s within a hair of the threshold: nothing may be matched.
        if (sm.current.stroke >= 0)
          CHECK(m.normalised_similarity(sp, sm.current) <= o.candidate_threshold * r.current[static_cast<std::size_t>(sm.current.stroke)][static_cast<std::size_t>(sm.current.sample)].similarity * (1 + 1e-5));
        continue;
      }
      REQUIRE(sm.current.stroke >= 0);
      ++matched;
      CHECK(sm.similarity == Approx(best).epsilon(1e-5));
      CHECK(m.normalised_similarity(sp, sm.current) == Approx(best).epsilon(1e-5));
      if (++uses[{sm.current.stroke, sm.current.sample}] == 2) ++shared;
    }
  }
  CHECK(matched > 100);
  CHECK(shared > 0);  // several source samples share a current sample
}

TEST_CASE("matching is invariant to a rigid motion and a uniform scale of F(k)", "[similarity][frame_matcher]") {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    const syn::FramePair fp = creature_pair(seed);
    for (Neighbourhood nb : {Neighbourhood::SemiCausal, Neighbourhood::Causal}) {
      CAPTURE(seed, to_string(nb));
      const MatchResult a = match_frames(fp.source, fp.current, with(nb));
      for (double scale : {1.0, 1000.0, 0.001}) {
        CAPTURE(scale);
        const Keyframe moved = transformed(fp.current, rigid_and_scale(scale));
        const MatchResult b = match_frames(fp.source, moved, with(nb));
        CHECK(primaries(a, fp.truth.size()) == primaries(b, fp.truth.size()));
        CHECK(best_agreement(a, b, identity_order(fp.truth.size())) >= 0.995);
      }
    }
  }
}

TEST_CASE("semi-causal matching is invariant to the order F(k)'s strokes were brushed in", "[similarity][frame_matcher]") {
  for (std::uint32_t seed : {4u, 5u}) {
    const syn::FramePair fp = creature_pair(seed);
    const std::size_t n = fp.truth.size();
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::reverse(order.begin(), order.end());
    std::rotate(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n / 3), order.end());
    const Keyframe permuted = reorder(fp.current, order);
    const MatchResult a = match_frames(fp.source, fp.current);
    const MatchResult b = match_frames(fp.source, permuted);
    const std::vector<int> pa = primaries(a, n), pb = primaries(b, n);
    for (std::size_t k = 0; k < n; ++k) CHECK(pb[k] == pa[static_cast<std::size_t>(order[k])]);
    CHECK(best_agreement(a, b, order) == 1.0);

    // The causal method is not: its neighbourhoods and diffusion follow the order.
    const MatchResult ca = match_frames(fp.source, fp.current, with(Neighbourhood::Causal));
    const MatchResult cb = match_frames(fp.source, permuted, with(Neighbourhood::Causal));
    CHECK(best_agreement(ca, cb, order) < 0.9);
  }
}

TEST_CASE("stroke-level matches survive resampling F(k) at another spacing", "[similarity][frame_matcher]") {
  for (std::uint32_t seed : {6u, 7u, 8u}) {
    const syn::FramePair fp = creature_pair(seed);
    const MatchResult a = match_frames(fp.source, fp.current);
    const std::vector<int> pa = primaries(a, fp.truth.size());
    for (double factor : {0.4, 0.7, 1.6}) {
      CAPTURE(seed, factor);
      std::vector<Stroke> resampled;
      for (const Stroke* s : fp.current.strokes())
        resampled.push_back(syn::resample_stroke(*s, factor * 0.5 * s->radius));  // the pair's spacing is 0.5 r
      const MatchResult b = match_frames(fp.source, frame_of(resampled, 1));
      const std::vector<int> pb = primaries(b, fp.truth.size());
      std::size_t same = 0;
      for (std::size_t k = 0; k < pa.size(); ++k) same += pa[k] == pb[k];
      CHECK(same == pa.size());
    }
  }
}

TEST_CASE("adding strokes one by one gives the one-shot result", "[similarity][frame_matcher]") {
  const syn::FramePair fp = creature_pair(9);
  for (Neighbourhood nb : {Neighbourhood::SemiCausal, Neighbourhood::Causal}) {
    for (bool mean : {true, false}) {
      CAPTURE(to_string(nb), mean);
      const MatchResult one = match_frames(fp.source, fp.current, with(nb, mean));
      FrameMatcher m(with(nb, mean));
      m.set_source(fp.source);
      for (const Stroke* s : fp.current.strokes()) {
        m.add_stroke(*s);
        (void)m.result();  // interleave reads with updates, as an editor would
      }
      check_same_result(one, m.result());

      // set_current() with a frame that extends the strokes already there only adds the rest.
      FrameMatcher p(with(nb, mean));
      p.set_source(fp.source);
      Keyframe half = fp.current;
      half.operations.resize(half.operations.size() / 2);
      p.set_current(half);
      const std::size_t evals = p.stats().delta_evaluations;
      p.set_current(fp.current);
      CHECK(p.stats().delta_evaluations > evals);
      check_same_result(one, p.result());
    }
  }
}

TEST_CASE("a new stroke far from the others costs exactly its own columns", "[similarity][frame_matcher]") {
  const Keyframe prev = frame_of({line(1, 10, Vec3(0, 0, 0)), line(2, 10, Vec3(0, 1.3, 0)), line(3, 6, Vec3(0, 0, 0), Vec3::UnitY(), BrushType::Clay)});
  for (Neighbourhood nb : {Neighbourhood::SemiCausal, Neighbourhood::Causal}) {
    CAPTURE(to_string(nb));
    FrameMatcher m(with(nb));
    m.set_source(prev);
    m.add_stroke(line(11, 10, Vec3(0, 0, 0)));
    const FrameMatcher::Stats before = m.stats();
    m.add_stroke(line(12, 7, Vec3(100, 0, 0)));
    // 7 new samples x 20 draw samples of F(k-1); no earlier neighbourhood changes.
    CHECK(m.stats().delta_evaluations - before.delta_evaluations == 7 * 20);
    CHECK(m.stats().columns_computed - before.columns_computed == 7);
    CHECK(m.stats().neighbourhood_updates == before.neighbourhood_updates);
    // A stroke of another brush type touches only its own brush's samples (6).
    m.add_stroke(line(13, 3, Vec3(0, 0.5, 0), Vec3::UnitX(), BrushType::Clay));
    CHECK(m.stats().delta_evaluations - before.delta_evaluations == 7 * 20 + 3 * 6);

    // A stroke right beside the first one: semi-causal recomputes the first
    // stroke's neighbourhoods and the Upsilon columns from there on; causal
    // never revisits earlier samples.
    const FrameMatcher::Stats mid = m.stats();
    m.add_stroke(line(14, 10, Vec3(0, 1.3, 0)));
    if (nb == Neighbourhood::SemiCausal) {
      CHECK(m.stats().neighbourhood_updates > mid.neighbourhood_updates);
      CHECK(m.stats().columns_computed - mid.columns_computed > 10);
      CHECK(m.stats().columns_computed - mid.columns_computed <= 20);
    } else {
      CHECK(m.stats().neighbourhood_updates == 0);
      CHECK(m.stats().columns_computed - mid.columns_computed == 10);
    }
  }
}

TEST_CASE("a stroke beside the end of another recomputes only that end", "[similarity][frame_matcher]") {
  const Keyframe prev = frame_of({line(1, 20, Vec3(0, 0, 0)), line(2, 8, Vec3(12, 1.2, 0)), arc(3, 12, Vec3(5, 9, 0), 5.0, 0.0)});
  const Stroke a = line(11, 20, Vec3(0, 0, 0));
  const Stroke b = line(12, 8, Vec3(12, 1.2, 0));  // beside a's samples 12..19
  const Stroke c = arc(13, 12, Vec3(5, 9, 0), 5.0, 0.0);
  FrameMatcher m;
  m.set_source(prev);
  m.add_stroke(c);
  m.add_stroke(a);
  (void)m.result();
  const FrameMatcher::Stats before = m.stats();
  m.add_stroke(b);
  const std::size_t columns = m.stats().columns_computed - before.columns_computed;
  CHECK(m.stats().neighbourhood_updates > before.neighbourhood_updates);
  CHECK(columns > 8);        // b's columns and a tail of a's
  CHECK(columns <= 8 + 12);  // a's head (samples before 8) is kept
  // And the result is the one-shot result.
  check_same_result(match_frames(prev, frame_of({c, a, b}, 1)), m.result());
  REQUIRE(m.result().primary(1) != nullptr);
  CHECK(m.result().primary(1)->source == 0);
  CHECK(m.result().primary(2)->source == 1);
}

TEST_CASE("neighbourhoods hold the nearest samples of the same brush and frame", "[similarity][frame_matcher]") {
  const Keyframe prev = frame_of({line(1, 6, Vec3(0, 0, 0)), line(2, 6, Vec3(0.5, 0.6, 0)),
                                  line(3, 6, Vec3(0, 0.3, 0), Vec3::UnitX(), BrushType::Clay)});
  FrameMatcher semi, causal(with(Neighbourhood::Causal));
  for (FrameMatcher* m : {&semi, &causal}) m->set_source(prev);
  // Semi-causal: 6 nearest draw samples, brushed before or after, never itself, never clay.
  const std::vector<SampleRef> ns = semi.source_neighbourhood({0, 2});
  REQUIRE(ns.size() == 6);
  CHECK(std::find(ns.begin(), ns.end(), SampleRef{0, 2}) == ns.end());
  CHECK(std::count_if(ns.begin(), ns.end(), [](const SampleRef& r) { return r.stroke == 1; }) > 0);  // a later stroke
  for (const SampleRef& r : ns) CHECK(r.stroke != 2);
  // Causal: only samples brushed before.
  const std::vector<SampleRef> nc = causal.source_neighbourhood({0, 2});
  CHECK(nc == std::vector<SampleRef>{{0, 1}, {0, 0}});
  for (const SampleRef& r : causal.source_neighbourhood({1, 3}))
    CHECK((r.stroke == 0 || (r.stroke == 1 && r.sample < 3)));
  // F(k): |n(s)| = 4.
  semi.set_current(frame_of({line(11, 6, Vec3(0, 0, 0))}, 1));
  CHECK(semi.current_neighbourhood({0, 2}).size() == 4);
}

TEST_CASE("bad input never crashes and matches nothing it should not", "[similarity][frame_matcher]") {
  const Keyframe empty;
  const Keyframe one_sample = frame_of({line(1, 1, Vec3(0, 0, 0)), line(2, 1, Vec3(3, 0, 0))});
  const Keyframe normal = frame_of({line(1, 8, Vec3(0, 0, 0)), line(2, 5, Vec3(0, 1.5, 0))});
  const Keyframe clay_only = frame_of({line(1, 8, Vec3(0, 0, 0), Vec3::UnitX(), BrushType::Clay)}, 1);

  SECTION("empty frames") {
    for (const auto* pair : {&empty, &normal}) {
      const MatchResult r1 = match_frames(*pair, empty);
      CHECK(r1.strokes.empty());
      const MatchResult r2 = match_frames(empty, *pair);
      CHECK(r2.strokes.empty());
      for (const auto& st : r2.current)
        for (const CurrentSampleMatch& c : st) CHECK(c.source.stroke == -1);
    }
  }
  SECTION("one-sample strokes") {
    for (const Keyframe* a : {&one_sample, &normal})
      for (const Keyframe* b : {&one_sample, &normal}) {
        const MatchResult r = match_frames(*a, *b);
        for (const auto& st : r.current)
          for (const CurrentSampleMatch& c : st) CHECK(std::isfinite(c.similarity));
      }
    // A lone sample has no neighbourhood, so nothing to compare: no match.
    const MatchResult r = match_frames(normal, frame_of({line(9, 1, Vec3(0, 0, 0))}, 1));
    CHECK(r.current[0][0].source.stroke == -1);
  }
  SECTION("frames with different brush types only") {
    const MatchResult r = match_frames(normal, clay_only);
    CHECK(r.strokes.empty());
    for (const auto& st : r.source)
      for (const SourceSampleMatch& s : st) CHECK(s.current.stroke == -1);
  }
  SECTION("NaN and other non-finite values") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<Stroke> bad = {line(11, 8, Vec3(0, 0, 0)), line(12, 5, Vec3(0, 1.5, 0)), line(13, 3, Vec3(5, 5, 0))};
    bad[0].samples[3].p.x() = nan;
    bad[0].samples[5].n = Vec3(nan, 0, 0);
    bad[1].samples[1].radius = inf;
    bad[1].samples[2].pressure = nan;
    bad[1].samples[3].A(0, 0) = nan;
    bad[1].samples[4].delta = Vec3(inf, 0, 0);
    for (Sample& s : bad[2].samples) s.p = Vec3(nan, nan, nan);  // nothing valid left
    bad[1].radius = nan;
    for (Neighbourhood nb : {Neighbourhood::SemiCausal, Neighbourhood::Causal}) {
      for (double spacing : {1.0, 0.0}) {
        SimilarityOptions o = with(nb);
        o.resample_spacing = spacing;
        CAPTURE(to_string(nb), spacing);
        const MatchResult r = match_frames(normal, frame_of(bad, 1), o);
        REQUIRE(r.current.size() == 3);
        CHECK(r.current[0][3].source.stroke == -1);  // the NaN position is skipped
        CHECK(r.current[0][4].source.stroke >= 0);   // its neighbours are not
        for (const CurrentSampleMatch& c : r.current[2]) CHECK(c.source.stroke == -1);
        for (const auto& st : r.current)
          for (const CurrentSampleMatch& c : st) {
            CHECK(std::isfinite(c.similarity));
            CHECK(std::isfinite(c.quality));
          }
        for (const StrokeCorrespondence& c : r.strokes) CHECK(std::isfinite(c.score));
        // NaN in F(k-1) too.
        const MatchResult r2 = match_frames(frame_of(bad, 0), normal, o);
        for (const auto& st : r2.current)
          for (const CurrentSampleMatch& c : st) CHECK(std::isfinite(c.similarity));
      }
    }
  }
  SECTION("coincident samples and strokes without a radius") {
    Stroke dot = line(21, 5, Vec3(1, 1, 1));
    for (Sample& s : dot.samples) s.p = Vec3(1, 1, 1);
    Stroke no_radius = line(22, 6, Vec3(0, 3, 0));
    no_radius.radius = 0;
    for (Sample& s : no_radius.samples) s.radius = -1;
    const MatchResult r = match_frames(normal, frame_of({dot, no_radius}, 1));
    REQUIRE(r.current.size() == 2);
    for (const auto& st : r.current)
      for (const CurrentSampleMatch& c : st) CHECK(std::isfinite(c.similarity));
  }
  SECTION("out-of-range brush values and huge coordinates") {
    Stroke odd = line(31, 5, Vec3(0, 0, 0));
    odd.brush = static_cast<BrushType>(200);
    // Squared distances overflow to infinity.
    const Stroke far = make_stroke(32, 6, [](int i) { return Vec3(1e200 * (1 + 0.1 * i), -1e200, 0); });
    const Keyframe weird = frame_of({odd, far, line(33, 4, Vec3(0, 3, 0))}, 1);
    for (Neighbourhood nb : {Neighbourhood::SemiCausal, Neighbourhood::Causal}) {
      const MatchResult r = match_frames(normal, weird, with(nb));
      REQUIRE(r.current.size() == 3);
      for (const CurrentSampleMatch& c : r.current[0]) CHECK(c.source.stroke == -1);
      for (const auto& st : r.current)
        for (const CurrentSampleMatch& c : st) CHECK(std::isfinite(c.similarity));
      const MatchResult r2 = match_frames(weird, normal, with(nb));
      CHECK(r2.source.size() == 3);
    }
  }
  SECTION("invalid options are rejected") {
    SimilarityOptions o;
    o.target_neighbourhood_size = 0;
    CHECK_THROWS_AS(FrameMatcher(o), Error);
    o = SimilarityOptions();
    o.omega_p = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(FrameMatcher(o), Error);
  }
  SECTION("queries outside the frames answer 0 or empty") {
    FrameMatcher m;
    m.set_source(normal);
    m.set_current(normal);
    CHECK(m.global_similarity({7, 0}, {0, 0}) == 0.0);
    CHECK(m.local_similarity({0, 0}, {0, 99}) == 0.0);
    CHECK(m.normalised_similarity({-1, 0}, {0, 0}) == 0.0);
    CHECK(m.source_neighbourhood({5, 5}).empty());
  }
}

TEST_CASE("other neighbourhood sizes and weights still match", "[similarity][frame_matcher]") {
  const syn::FramePair fp = creature_pair(10, 0.6);
  auto right = [&](const SimilarityOptions& o) {
    const MatchResult r = match_frames(fp.source, fp.current, o);
    std::size_t n = 0;
    for (std::size_t c = 0; c < fp.truth.size(); ++c) {
      const StrokeCorrespondence* p = r.primary(static_cast<int>(c));
      n += p && p->source == fp.truth[c][0];
    }
    return static_cast<double>(n) / static_cast<double>(fp.truth.size());
  };
  SimilarityOptions sizes;  // structured kernel, other sizes
  sizes.source_neighbourhood_size = 5;
  sizes.target_neighbourhood_size = 3;
  SimilarityOptions weights;  // omega_t = 5: the generic greedy kernel, sizes 4 and 6
  weights.omega_t_same_stroke = 5.0;
  SimilarityOptions both = sizes;  // the generic kernel with sizes known at run time
  both.omega_t_same_stroke = 5.0;
  const double base = right(SimilarityOptions());
  CHECK(base > 0.6);
  for (const SimilarityOptions* o : {&sizes, &weights, &both}) CHECK(right(*o) > 0.5);
  FrameMatcher m(sizes);
  m.set_source(fp.source);
  m.set_current(fp.current);
  CHECK(m.source_neighbourhood({0, 0}).size() == 5);
  CHECK(m.current_neighbourhood({0, 0}).size() == 3);
}
