// Stroke pairing by registration (src/predict/stroke_registration.h).
#include "predict/stroke_registration.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace autosculpt;
using namespace autosculpt::detail;

namespace {

constexpr double kR = 0.1;  // brush radius

// A straight stroke along x at height y, from x0 to x1, sampled at half a radius.
Polyline line(double y, double x0, double x1, int brush = 0, double z = 0) {
  std::vector<Vec3> p;
  const int n = std::max(1, static_cast<int>(std::lround(std::abs(x1 - x0) / (0.5 * kR))));
  for (int i = 0; i <= n; ++i) p.push_back(Vec3(x0 + (x1 - x0) * i / n, y, z));
  return make_polyline(p, std::vector<double>(p.size(), kR), brush);
}

Polyline jittered(Polyline l, double amount, unsigned seed) {
  std::vector<Vec3> p = l.p;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double a = std::sin(12.9898 * (i + 1) + 78.233 * seed) * 43758.5453;
    const double b = std::sin(39.3468 * (i + 1) + 11.135 * seed) * 24634.6345;
    p[i] += amount * kR * Vec3(2 * (a - std::floor(a)) - 1, 2 * (b - std::floor(b)) - 1, 0);
  }
  return make_polyline(p, l.radius, l.brush);
}

const StrokePairing* pair_of(const std::vector<StrokePairing>& pairs, int current, int source) {
  for (const StrokePairing& p : pairs)
    if (p.current == current && p.source == source) return &p;
  return nullptr;
}

int pairs_of_current(const std::vector<StrokePairing>& pairs, int current) {
  int n = 0;
  for (const StrokePairing& p : pairs) n += p.current == current;
  return n;
}

// `dense[c][j]`: the prior's score of (c, j), 0 for none.
std::vector<StrokePairing> run(const std::vector<Polyline>& src, const std::vector<Polyline>& cur,
                               const std::vector<std::vector<double>>& dense = {}, double residual = 0) {
  const PolylineIndex index(src);
  StrokePrior prior(dense.size());
  for (std::size_t c = 0; c < dense.size(); ++c)
    for (std::size_t j = 0; j < dense[c].size(); ++j)
      if (dense[c][j] > 0) prior[c].push_back({static_cast<int>(j), dense[c][j]});
  return register_strokes(src, index, cur, prior, residual);
}

}  // namespace

TEST_CASE("registration: a stroke pairs with the look-alike it lies on, one to one, whatever the prior says",
          "[predict][registration]") {
  // Three parallel strokes 1.3 radii apart; the current stroke re-brushes the
  // middle one with 0.2-radius jitter; the prior prefers a neighbour.
  const std::vector<Polyline> src = {line(0, 0, 1), line(1.3 * kR, 0, 1), line(2.6 * kR, 0, 1)};
  const std::vector<Polyline> cur = {jittered(line(1.3 * kR, 0, 1), 0.2, 1)};
  const std::vector<std::vector<double>> prior = {{1.0, 0.0, 1.0}};
  const auto pairs = run(src, cur, prior);
  REQUIRE(pairs.size() == 1);
  CHECK(pairs[0].source == 1);
  CHECK(pairs[0].share_current == Approx(1.0));
  CHECK(pairs[0].u0 == 0.0);
  CHECK(pairs[0].u1 == Approx(src[1].length()));
  // Two current strokes on the same source stroke over the same part: only one pairs.
  const auto twice = run(src, {cur[0], jittered(line(1.3 * kR, 0, 1), 0.2, 2)});
  CHECK(pairs_of_current(twice, 0) + pairs_of_current(twice, 1) == 1);
}

TEST_CASE("registration: reversed, trimmed and extended strokes pair and map end to end", "[predict][registration]") {
  const std::vector<Polyline> src = {line(0, 0, 1), line(0.5, 0, 1)};
  SECTION("brushed the other way") {
    const auto pairs = run(src, {line(0, 1, 0)});
    REQUIRE(pairs.size() == 1);
    const StrokePairing& p = pairs[0];
    CHECK(p.source == 0);
    CHECK(p.c_at_u0 > p.c_at_u1);  // the source's start is the current stroke's end
    const Polyline cur = line(0, 1, 0);
    CHECK((pairing_target(p, cur, 0.0, src[0].p.front()) - Vec3(0, 0, 0)).norm() < 1e-9);
    CHECK((pairing_target(p, cur, src[0].length(), src[0].p.back()) - Vec3(1, 0, 0)).norm() < 1e-9);
  }
  SECTION("trimmed to its first half") {
    const auto pairs = run(src, {line(0, 0, 0.5)});
    REQUIRE(pairs.size() == 1);
    CHECK(pairs[0].u0 == 0.0);
    CHECK(pairs[0].u1 == Approx(0.5).margin(0.05));
    CHECK(pairs[0].share_source == Approx(0.5).margin(0.05));
  }
  SECTION("extended by half its length") {
    const auto pairs = run(src, {line(0, -0.25, 1.25)});
    REQUIRE(pairs.size() == 1);
    CHECK(pairs[0].source == 0);
    CHECK(pairs[0].u0 == 0.0);
    CHECK(pairs[0].u1 == Approx(src[0].length()));
  }
}

TEST_CASE("registration: split strokes cover different parts of one source, a merged one covers two",
          "[predict][registration]") {
  SECTION("split") {
    const std::vector<Polyline> src = {line(0, 0, 1)};
    const auto pairs = run(src, {line(0, 0, 0.5), line(0, 0.5, 1)});
    CHECK(pair_of(pairs, 0, 0) != nullptr);
    CHECK(pair_of(pairs, 1, 0) != nullptr);
  }
  SECTION("merged") {
    const std::vector<Polyline> src = {line(0, 0, 0.48), line(0, 0.52, 1)};
    const auto pairs = run(src, {line(0, 0, 1)});
    CHECK(pair_of(pairs, 0, 0) != nullptr);
    CHECK(pair_of(pairs, 0, 1) != nullptr);
  }
  SECTION("a stroke crossing two others pairs with neither as a merge") {
    const std::vector<Polyline> src = {line(0, 0, 1), line(0.5, 0, 1)};
    // Along y at x = 0.5, crossing both.
    std::vector<Vec3> p;
    for (int i = 0; i <= 20; ++i) p.push_back(Vec3(0.5, -0.25 + 1.0 * i / 20, 0));
    const auto pairs = run(src, {make_polyline(p, std::vector<double>(p.size(), kR), 0)});
    CHECK(pairs.empty());
  }
}

TEST_CASE("registration: a stroke far from every source stroke, or of another brush, re-brushes nothing",
          "[predict][registration]") {
  const std::vector<Polyline> src = {line(0, 0, 1), line(0.5, 0, 1, /*brush=*/1)};
  const auto pairs = run(src, {line(0, 0, 1, 0, /*z=*/5 * kR), line(0.5, 0, 1, /*brush=*/0)});
  CHECK(pairs.empty());
  // The residual widens the reach: registered to within 3 radii, 2 radii off is an inlier.
  const auto loose = run(src, {line(0, 0, 1, 0, 2 * kR)}, {}, 3 * kR);
  CHECK(pair_of(loose, 0, 0) != nullptr);
}

TEST_CASE("registration: deterministic, and scale-free", "[predict][registration]") {
  std::vector<Polyline> src, cur;
  for (int k = 0; k < 6; ++k) {
    src.push_back(line(1.3 * kR * k, 0.1 * k, 1));
    if (k % 2) cur.push_back(jittered(line(1.3 * kR * k, 0.1 * k, 1), 0.3, static_cast<unsigned>(k)));
  }
  const auto a = run(src, cur), b = run(src, cur);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].current == b[i].current);
    CHECK(a[i].source == b[i].source);
    CHECK(a[i].cost == b[i].cost);
  }
  auto scaled = [](const std::vector<Polyline>& ls, double s) {
    std::vector<Polyline> out;
    for (const Polyline& l : ls) {
      std::vector<Vec3> p = l.p;
      std::vector<double> r = l.radius;
      for (Vec3& x : p) x *= s;
      for (double& x : r) x *= s;
      out.push_back(make_polyline(p, r, l.brush));
    }
    return out;
  };
  const auto big = run(scaled(src, 1000), scaled(cur, 1000));
  REQUIRE(big.size() == a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(big[i].source == a[i].source);
    CHECK(big[i].cost == Approx(a[i].cost).margin(1e-9));
  }
  for (std::size_t i = 0; i < a.size(); ++i) CHECK(a[i].source == 2 * a[i].current + 1);
}

TEST_CASE("registration residual: zero on the source strokes, the offset beside them", "[predict][registration]") {
  const std::vector<Polyline> src = {line(0, 0, 1), line(0.5, 0, 1)};
  const PolylineIndex index(src);
  CHECK(registration_residual(src, index, {line(0, 0.1, 0.9)}) == Approx(0.0).margin(1e-12));
  CHECK(registration_residual(src, index, {line(0.03, 0.1, 0.9)}) == Approx(0.03).epsilon(1e-9));
  CHECK(registration_residual(src, index, {}) == 0.0);
  CHECK(registration_residual(src, index, {line(0, 0, 1, /*brush=*/3)}) == 0.0);  // no stroke of its brush
}

TEST_CASE("registration: where both strokes run on beyond the inliers, the ends are mapped to the ends",
          "[predict][registration]") {
  // The deformed source veers off the current stroke over its last fifth (a
  // bend not bent far enough yet) while the current stroke runs on as far:
  // the end of one is the end of the other, not the last inlier.
  std::vector<Vec3> sp;
  for (int i = 0; i <= 20; ++i) {
    const double x = 0.05 * i;
    sp.push_back(Vec3(x, x > 0.8 ? 2.0 * (x - 0.8) : 0.0, 0));
  }
  const Polyline src = make_polyline(sp, std::vector<double>(sp.size(), kR), 0);
  const Polyline cur = line(0, 0, 1.0);
  const auto pairs = run({src}, {cur});
  REQUIRE(pairs.size() == 1);
  const StrokePairing& p = pairs[0];
  CHECK(p.u1 == Approx(src.length()));
  CHECK(p.c_at_u1 == Approx(cur.length()));
  CHECK((pairing_target(p, cur, src.length(), src.p.back()) - Vec3(1, 0, 0)).norm() < 1e-9);
  // A tail on the source's side only (the current stroke trimmed) stays unmapped.
  const auto trimmed = run({src}, {line(0, 0, 0.6)});
  REQUIRE(trimmed.size() == 1);
  CHECK(trimmed[0].u1 < 0.8 * src.length());
}

TEST_CASE("registration: a new stroke that only grazes the end of a long one re-brushes nothing",
          "[predict][registration]") {
  // A long source stroke along x; a new stroke starting over its last 5% and
  // running on at 60 degrees: under half of it lies on the source, which it
  // covers by a twentieth. A re-brush of the source's first third still pairs,
  // as does a short re-brush lying wholly on it.
  const std::vector<Polyline> src = {line(0, 0, 2)};
  std::vector<Vec3> p;
  for (int i = 0; i <= 4; ++i) p.push_back(Vec3(1.9 + 0.025 * i, 0, 0));
  for (int i = 1; i <= 14; ++i) p.push_back(Vec3(2.0 + 0.025 * i, 0.0433 * i, 0));
  const Polyline graze = make_polyline(p, std::vector<double>(p.size(), kR), 0);
  const auto none = run(src, {graze});
  CHECK(none.empty());
  StrokeRegistrationOptions off;
  off.crossing_current = 0;  // the rule off: the grazing stroke pairs
  const PolylineIndex index(src);
  CHECK(register_strokes(src, index, {graze}, {}, 0, off).size() == 1);
  const auto part = run(src, {jittered(line(0, 0, 0.7), 0.1, 3)});
  REQUIRE(part.size() == 1);
  CHECK(part[0].share_source == Approx(0.35).margin(0.05));
  const auto short_one = run(src, {line(0, 1.0, 1.15)});
  CHECK(short_one.size() == 1);
}
