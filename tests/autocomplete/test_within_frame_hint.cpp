// Brush hint within a frame (within_frame_hint.h): a row of evenly spaced
// elements on a curved surface is continued at the right place, on the
// surface, in the right orientation; no hint without repetition; degenerate
// frames do not break it.
#include <catch2/catch.hpp>

#include <random>

#include "autosculpt/autocomplete/within_frame_hint.h"
#include "autosculpt/core/error.h"
#include "surface_scene_util.h"

using namespace autosculpt;
using namespace autosculpt::test;

namespace {

constexpr double kR = 0.05;

// A dab (one sample) at latitude lat, longitude lon of the ellipsoid.
Stroke dab(StrokeId id, const Vec3& axes, const SurfaceQuery& q, double lat, double lon) {
  return surface_stroke(id, BrushType::Clay, kR, 1, [&](int) { return on_ellipsoid(axes, lat, lon); }, q);
}

// A short rib across latitude `lat` at longitude `lon`: along the meridian.
Stroke rib(StrokeId id, const Vec3& axes, const SurfaceQuery& q, double lat, double lon) {
  return surface_stroke(id, BrushType::Draw, kR, 5, [&](int i) { return on_ellipsoid(axes, lat - 0.1 + 0.05 * i, lon); },
                        q);
}

}  // namespace

TEST_CASE("within-frame hint: a row of bumps along a curved path is continued", "[autocomplete][within]") {
  // A latitude circle (not a geodesic: the row turns on the surface) of an ellipsoid.
  const Vec3 axes(1.0, 0.8, 0.7);
  auto mesh = ellipsoid(axes);
  const SurfaceQuery q(*mesh);
  const double lat = 0.6, step = 0.25;
  for (int n : {3, 4}) {
    std::vector<Stroke> row;
    for (int k = 0; k < n; ++k) row.push_back(dab(k + 1, axes, q, lat, k * step));
    const Session s = one_frame(mesh, row);
    const Suggestion sg = hint_within_frame(s, 0);
    INFO(n << " bumps");
    CHECK(sg.tool == SuggestionTool::BrushHintWithin);
    REQUIRE(sg.strokes.size() == 1);
    const SuggestedStroke& h = sg.strokes[0];
    const Vec3 expected = q.closest(on_ellipsoid(axes, lat, n * step)).point;
    const double spacing = (row[1].samples[0].p - row[0].samples[0].p).norm();
    const double err = (h.stroke.samples.at(0).p - expected).norm();
    INFO("error " << err / spacing << " spacings");
    CHECK(err < 0.15 * spacing);
    CHECK(q.closest(h.stroke.samples[0].p).distance < 1e-9 * kR);
    CHECK(h.stroke.brush == BrushType::Clay);
    CHECK(h.stroke.origin == StrokeOrigin::Hint);
    CHECK(h.stroke.radius == Approx(kR));
    CHECK(h.confidence > 0.5);
    CHECK(h.confidence <= 1.0);
    CHECK(h.provenance.tool == SuggestionTool::BrushHintWithin);
    CHECK_FALSE(h.provenance.source_strokes.empty());
  }
}

TEST_CASE("within-frame hint: a hand-brushed row (jittered) is still continued", "[autocomplete][within]") {
  // Each bump off its place by up to 5% of the spacing, in random directions.
  const Vec3 axes(1.0, 0.8, 0.7);
  auto mesh = ellipsoid(axes);
  const SurfaceQuery q(*mesh);
  const double lat = 0.4, step = 0.25;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hinted = 0;
  double worst = 0;
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<Stroke> row;
    for (int k = 0; k < 5; ++k) row.push_back(dab(k + 1, axes, q, lat + 0.05 * step * u(rng), k * step + 0.05 * step * u(rng)));
    const Suggestion sg = hint_within_frame(one_frame(mesh, row), 0);
    if (sg.strokes.empty()) continue;
    ++hinted;
    const double spacing = (row[4].samples[0].p - row[3].samples[0].p).norm();
    const Vec3 expected = q.closest(on_ellipsoid(axes, lat, 5 * step)).point;
    worst = std::max(worst, (sg.strokes[0].stroke.samples[0].p - expected).norm() / spacing);
  }
  INFO("hinted " << hinted << " of 10, worst error " << worst << " spacings");
  CHECK(hinted >= 8);
  CHECK(worst < 0.3);
}

TEST_CASE("within-frame hint: ribs keep their spacing and orientation across a sphere", "[autocomplete][within]") {
  const Vec3 axes(1.0, 1.0, 1.0);
  auto mesh = ellipsoid(axes);
  const SurfaceQuery q(*mesh);
  std::vector<Stroke> ribs;
  for (int k = 0; k < 4; ++k) ribs.push_back(rib(k + 1, axes, q, 0.4, 0.3 * k));
  const Session s = one_frame(mesh, ribs);
  WithinFrameHintOptions o;
  o.count = 2;
  WithinFrameHint tool(o);
  const Suggestion& sg = tool.update(s, 0);
  REQUIRE(sg.strokes.size() == 2);
  for (int c = 0; c < 2; ++c) {
    const Stroke expected = rib(0, axes, q, 0.4, 0.3 * (4 + c));
    const Stroke& got = sg.strokes[static_cast<std::size_t>(c)].stroke;
    const double spacing = (ribs[1].centroid() - ribs[0].centroid()).norm();
    INFO("hint " << c << ": worst sample error " << max_sample_distance(got, expected) / spacing << " spacings");
    CHECK(max_sample_distance(got, expected) < 0.15 * spacing);
    CHECK(max_surface_distance(got, q) < 1e-9 * kR);
    // Oriented like the ribs: along the meridian (mostly +z).
    const Vec3 dir = (got.samples.back().p - got.samples.front().p).normalized();
    const Vec3 edir = (expected.samples.back().p - expected.samples.front().p).normalized();
    CHECK(dir.dot(edir) > 0.98);
  }
  CHECK(&tool.suggestion() == &sg);
  // Each hint names the rib whose shape it repeats (a user stroke), first.
  for (const SuggestedStroke& h : sg.strokes) {
    REQUIRE_FALSE(h.provenance.source_strokes.empty());
    CHECK(h.provenance.source_strokes[0] >= 1);
    CHECK(h.provenance.source_strokes[0] <= 4);
  }
}

TEST_CASE("within-frame hint: a row whose elements shorten steadily is continued shorter still", "[autocomplete][within]") {
  // Ribs along a latitude of the unit sphere, each 0.8 times as long as the
  // one before (spikes along a back, branches up a trunk): the next one is
  // where the row goes, 0.8 times the last one's length (not a copy of it).
  const Vec3 axes(1.0, 1.0, 1.0);
  auto mesh = ellipsoid(axes);
  const SurfaceQuery q(*mesh);
  auto tapered_rib = [&](StrokeId id, int k) {
    const double h = 0.2 * std::pow(0.8, k);  // radians of latitude: 4 radii, then shorter
    return surface_stroke(id, BrushType::Draw, kR, 5, [&](int i) { return on_ellipsoid(axes, 0.4 - h / 2 + h * i / 4, 0.3 * k); },
                          q);
  };
  std::vector<Stroke> ribs;
  for (int k = 0; k < 5; ++k) ribs.push_back(tapered_rib(k + 1, k));
  const Suggestion sg = hint_within_frame(one_frame(mesh, ribs), 0);
  REQUIRE(sg.strokes.size() == 1);
  const Stroke& got = sg.strokes[0].stroke;
  const Stroke expected = tapered_rib(0, 5);
  const double spacing = (ribs[1].centroid() - ribs[0].centroid()).norm();
  INFO("length " << got.arc_length() << " expected " << expected.arc_length() << " (last rib " << ribs.back().arc_length() << ")");
  CHECK(std::abs(got.arc_length() - expected.arc_length()) < 0.05 * expected.arc_length());
  CHECK((got.centroid() - expected.centroid()).norm() < 0.15 * spacing);
  CHECK(max_sample_distance(got, expected) < 0.15 * spacing);
  CHECK(sg.strokes[0].confidence > 0.5);
}

TEST_CASE("within-frame hint: scale-free", "[autocomplete][within]") {
  // The same row scaled by 1000 gives the same hint scaled by 1000.
  const Vec3 axes(1.0, 0.8, 0.7);
  Eigen::Affine3d big = Eigen::Affine3d::Identity();
  big.scale(1000.0);
  auto mesh = ellipsoid(axes);
  auto mesh_big = transformed(*mesh, big);
  const SurfaceQuery q(*mesh), qb(*mesh_big);
  std::vector<Stroke> row, row_big;
  for (int k = 0; k < 4; ++k) {
    row.push_back(dab(k + 1, axes, q, 0.3, 0.2 * k));
    row_big.push_back(moved(row.back(), big, k + 1));
  }
  const Suggestion a = hint_within_frame(one_frame(mesh, row), 0);
  const Suggestion b = hint_within_frame(one_frame(mesh_big, row_big), 0);
  REQUIRE(a.strokes.size() == 1);
  REQUIRE(b.strokes.size() == 1);
  CHECK((b.strokes[0].stroke.samples[0].p - 1000.0 * a.strokes[0].stroke.samples[0].p).norm() < 1e-3 * 1000.0 * kR);
  CHECK(b.strokes[0].confidence == Approx(a.strokes[0].confidence).margin(1e-6));
}

TEST_CASE("within-frame hint: no hint without repetition", "[autocomplete][within]") {
  const Vec3 axes(1.0, 0.8, 0.7);
  auto mesh = ellipsoid(axes);
  const SurfaceQuery q(*mesh);
  // Scattered dabs at random places: 200 random layouts, (almost) never a hint.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lat(-1.2, 1.2), lon(-3.1, 3.1);
  int hinted = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Stroke> v;
    for (int k = 0; k < 4; ++k) v.push_back(dab(k + 1, axes, q, lat(rng), lon(rng)));
    hinted += !hint_within_frame(one_frame(mesh, v), 0).strokes.empty();
  }
  INFO("random layouts hinted: " << hinted << " of 200");
  CHECK(hinted == 0);  // far apart: not one pattern
  // Scattered within a patch a few spacings wide (where a row would be).
  std::uniform_real_distribution<double> near(-0.25, 0.25);
  int local = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Stroke> v;
    for (int k = 0; k < 4; ++k) v.push_back(dab(k + 1, axes, q, 0.3 + near(rng), near(rng)));
    local += !hint_within_frame(one_frame(mesh, v), 0).strokes.empty();
  }
  INFO("random local layouts hinted: " << local << " of 200");
  CHECK(local <= 6);  // measured: 4 of 200 (by chance some do look like a row)
  // An accelerating row (steps 0.1, 0.3, 0.7) is not a repetition either.
  std::vector<Stroke> v = {dab(1, axes, q, 0.2, 0.0), dab(2, axes, q, 0.2, 0.1), dab(3, axes, q, 0.2, 0.4),
                           dab(4, axes, q, 0.2, 1.1)};
  CHECK(hint_within_frame(one_frame(mesh, v), 0).strokes.empty());
  // Two elements are not a pattern yet.
  CHECK(hint_within_frame(one_frame(mesh, {dab(1, axes, q, 0.2, 0.0), dab(2, axes, q, 0.2, 0.3)}), 0).strokes.empty());
  // The last stroke's brush decides: a draw stroke after the dabs ends the row.
  std::vector<Stroke> w = {dab(1, axes, q, 0.2, 0.0), dab(2, axes, q, 0.2, 0.3), dab(3, axes, q, 0.2, 0.6),
                           rib(4, axes, q, -0.5, 2.0)};
  CHECK(hint_within_frame(one_frame(mesh, w), 0).strokes.empty());
}

TEST_CASE("within-frame hint: empty frames, no mesh, bad input", "[autocomplete][within]") {
  const Vec3 axes(1.0, 0.8, 0.7);
  auto mesh = ellipsoid(axes);
  const SurfaceQuery q(*mesh);
  CHECK(hint_within_frame(one_frame(mesh, {}), 0).empty());
  CHECK_THROWS_AS(hint_within_frame(one_frame(mesh, {}), 1), Error);
  CHECK_THROWS_AS(hint_within_frame(Session{}, 0), Error);
  // Coincident dabs: no spacing, no hint, no crash.
  CHECK(hint_within_frame(one_frame(mesh, {dab(1, axes, q, 0.2, 0.0), dab(2, axes, q, 0.2, 0.0),
                                           dab(3, axes, q, 0.2, 0.0)}), 0).empty());
  // Without a mesh the hint is still given, from the strokes alone.
  std::vector<Stroke> row;
  for (int k = 0; k < 4; ++k) row.push_back(dab(k + 1, axes, q, 0.3, 0.2 * k));
  const Suggestion sg = hint_within_frame(one_frame(nullptr, row), 0);
  REQUIRE(sg.strokes.size() == 1);
  CHECK((sg.strokes[0].stroke.samples[0].p - q.closest(on_ellipsoid(axes, 0.3, 0.8)).point).norm() < 0.05);
  // A stroke with a non-finite sample is skipped, not trusted.
  Stroke broken = dab(9, axes, q, 0.3, 0.8);
  broken.samples[0].p.x() = std::nan("");
  row.push_back(broken);
  const Suggestion sb = hint_within_frame(one_frame(mesh, row), 0);
  REQUIRE(sb.strokes.size() == 1);
  CHECK(sb.strokes[0].stroke.samples[0].p.allFinite());
}

TEST_CASE("within-frame hint: alternatives follow the other matching contexts", "[autocomplete][within]") {
  const Vec3 axes(1.0, 0.8, 0.7);
  auto mesh = ellipsoid(axes);
  const SurfaceQuery q(*mesh);
  WithinFrameHint tool;
  // Five evenly spaced dabs: the contexts of dabs 3 and 4 both match dab 5's.
  std::vector<Stroke> row;
  for (int k = 0; k < 5; ++k) row.push_back(dab(k + 1, axes, q, 0.3, 0.25 * k));
  const Session s = one_frame(mesh, row);
  const SuggestionSet set = tool.alternatives(s, 0, 4);
  REQUIRE(set.alternatives.size() == 2);
  const Vec3 expected = q.closest(on_ellipsoid(axes, 0.3, 1.25)).point;
  const double spacing = (row[1].samples[0].p - row[0].samples[0].p).norm();
  for (const Suggestion& a : set.alternatives) {
    REQUIRE(a.strokes.size() == 1);
    CHECK((a.strokes[0].stroke.samples[0].p - expected).norm() < 0.15 * spacing);
  }
  CHECK(set.alternatives[0].score >= set.alternatives[1].score);
  // Three dabs: one context to match; none without repetition.
  row.resize(3);
  CHECK(tool.alternatives(one_frame(mesh, row), 0, 4).alternatives.size() == 1);
  const std::vector<Stroke> scattered = {dab(1, axes, q, 0.2, 0.0), dab(2, axes, q, 0.2, 0.1), dab(3, axes, q, 0.2, 0.4),
                                         dab(4, axes, q, 0.2, 1.1)};
  CHECK(tool.alternatives(one_frame(mesh, scattered), 0, 4).empty());
  CHECK_THROWS_AS(tool.alternatives(s, 3, 2), Error);
}
