// Mirror hint (mirror_hint.h): the second of a mirrored pair is hinted where
// the frame's mirrored strokes and its body put it, wherever the body was
// turned and whatever the scene's scale; rows of look-alike strokes, strokes
// on the plane, partners already brushed and frames without a body give no hint.
#include <catch2/catch.hpp>

#include <cmath>

#include "autosculpt/autocomplete/brush_hint.h"
#include "autosculpt/autocomplete/mirror_hint.h"
#include "autosculpt/autocomplete/shape_distance.h"
#include "autosculpt/core/error.h"
#include "surface_scene_util.h"

using namespace autosculpt;
using namespace autosculpt::test;

namespace {

const Vec3 kAxes(1.0, 0.8, 0.7);  // mirrored about x = 0, y = 0 and z = 0 only
constexpr double kR = 0.08;

// A short surface stroke (an eye) around latitude lat, longitude lon.
Stroke eye(StrokeId id, const SurfaceQuery& q, double lat, double lon, double dir) {
  return surface_stroke(id, BrushType::Draw, kR, 4, [&](int i) { return on_ellipsoid(kAxes, lat, lon + dir * 0.04 * i); }, q);
}

// A freeform pull (a leg) from the surface at lat, lon along `d`.
Stroke leg(StrokeId id, const SurfaceQuery& q, double lat, double lon, const Vec3& d) {
  Stroke s = surface_stroke(id, BrushType::SnakeHook, kR, 1, [&](int) { return on_ellipsoid(kAxes, lat, lon); }, q);
  s.mode = StrokeMode::Freeform;
  const Sample root = s.samples[0];
  for (int i = 1; i <= 4; ++i) {
    Sample x = root;
    x.p = root.p + 0.1 * i * d;
    s.samples.push_back(x);
  }
  return s;
}

Stroke mirrored_y(const Stroke& s) {
  Stroke m = s;
  for (Sample& x : m.samples) x.p.y() = -x.p.y(), x.n.y() = -x.n.y();
  return m;
}

struct Scene {
  std::shared_ptr<const TriangleMesh> mesh;
  std::vector<Stroke> strokes;
  Stroke expected;  // the mirror image of the last stroke
};

// Eyes at longitude +-0.5 (a mirrored pair about y = 0), the tail at the
// back (on no plane's pair), then one leg on the +y side.
Scene legs_scene(const Eigen::Affine3d& t = Eigen::Affine3d::Identity()) {
  auto base = ellipsoid(kAxes);
  const SurfaceQuery q(*base);
  const Stroke tail = surface_stroke(1, BrushType::Clay, 2 * kR, 5, [&](int i) { return on_ellipsoid(kAxes, 0.1 * i, M_PI); }, q);
  const Stroke e1 = eye(2, q, 0.4, 0.5, 1.0);
  const Stroke e2 = mirrored_y(e1);
  const Stroke l = leg(4, q, -0.4, 0.9, Vec3(0.2, 0.6, -0.7).normalized());
  Scene s;
  s.mesh = transformed(*base, t);
  s.strokes = {moved(tail, t, 1), moved(e1, t, 2), moved(e2, t, 3), moved(l, t, 4)};
  s.expected = moved(mirrored_y(l), t, 0);
  return s;
}

}  // namespace

TEST_CASE("mirror hint: the other leg of a pair, read from a mirrored pair of eyes", "[autocomplete][mirror]") {
  const Scene sc = legs_scene();
  const Session s = one_frame(sc.mesh, sc.strokes);
  const Suggestion sg = hint_mirror(s, 0);
  CHECK(sg.tool == SuggestionTool::BrushHintWithin);
  REQUIRE(sg.strokes.size() == 1);
  const SuggestedStroke& h = sg.strokes[0];
  INFO("distance " << path_distance(h.stroke.samples, sc.expected.samples) / kR << " radii");
  CHECK(path_distance(h.stroke.samples, sc.expected.samples) < 0.05 * kR);
  CHECK(h.stroke.brush == BrushType::SnakeHook);
  CHECK(h.stroke.mode == StrokeMode::Freeform);
  CHECK(h.stroke.id == 0);
  CHECK(h.stroke.origin == StrokeOrigin::Hint);
  CHECK(h.confidence > 0.8);
  CHECK(h.confidence <= 1.0);
  CHECK(h.provenance.tool == SuggestionTool::BrushHintWithin);
  REQUIRE(h.provenance.source_strokes.size() == 1);
  CHECK(h.provenance.source_strokes[0] == 4);
  // The freeform image starts on the surface.
  const SurfaceQuery q(*sc.mesh);
  CHECK(q.closest(h.stroke.samples[0].p).distance < 1e-9);
}

TEST_CASE("mirror hint: the plane follows the body when it is turned, and is scale-free", "[autocomplete][mirror]") {
  Eigen::Affine3d t = rigid_motion();
  const Scene turned = legs_scene(t);
  const Suggestion a = hint_mirror(one_frame(turned.mesh, turned.strokes), 0);
  REQUIRE(a.strokes.size() == 1);
  CHECK(path_distance(a.strokes[0].stroke.samples, turned.expected.samples) < 0.05 * kR);

  Eigen::Affine3d big = Eigen::Affine3d::Identity();
  big.scale(1000.0);
  const Scene scaled = legs_scene(big * t);
  const Suggestion b = hint_mirror(one_frame(scaled.mesh, scaled.strokes), 0);
  REQUIRE(b.strokes.size() == 1);
  for (std::size_t i = 0; i < a.strokes[0].stroke.samples.size(); ++i)
    CHECK((b.strokes[0].stroke.samples[i].p - big * a.strokes[0].stroke.samples[i].p).norm() < 1e-6 * 1000.0);
  CHECK(b.strokes[0].confidence == Approx(a.strokes[0].confidence).margin(1e-6));
}

TEST_CASE("mirror hint: no hint once the partner is brushed, for a stroke on the plane, or without a pair",
          "[autocomplete][mirror]") {
  Scene sc = legs_scene();
  // The partner brushed: its image is the first leg, already there.
  std::vector<Stroke> both = sc.strokes;
  Stroke partner = sc.expected;
  partner.id = 5;
  both.push_back(partner);
  CHECK(hint_mirror(one_frame(sc.mesh, both), 0).empty());
  // A stroke along the plane (the back's ridge): its image is itself.
  auto base = ellipsoid(kAxes);
  const SurfaceQuery q(*base);
  std::vector<Stroke> ridge = sc.strokes;
  ridge.back() = surface_stroke(6, BrushType::SnakeHook, kR, 5, [&](int i) { return on_ellipsoid(kAxes, 0.2 + 0.1 * i, 0.0); }, q);
  CHECK(hint_mirror(one_frame(sc.mesh, ridge), 0).empty());
  // Without the eyes there is no plane.
  std::vector<Stroke> no_pair = {sc.strokes[0], sc.strokes[1], sc.strokes[3]};
  no_pair[1].brush = BrushType::Inflate;  // one eye, of another brush than the leg's
  CHECK(hint_mirror(one_frame(sc.mesh, no_pair), 0).empty());
}

TEST_CASE("mirror hint: a row of look-alike dabs is no mirrored pair on a body not mirrored about their planes",
          "[autocomplete][mirror]") {
  auto mesh = ellipsoid(kAxes);
  const SurfaceQuery q(*mesh);
  // Dabs along a latitude, away from the body's planes of symmetry: each two
  // mirror each other, but the ellipsoid is not mirrored about their bisectors.
  for (int n : {3, 4, 6}) {
    std::vector<Stroke> row;
    for (int k = 0; k < n; ++k)
      row.push_back(surface_stroke(k + 1, BrushType::Clay, kR, 1, [&](int) { return on_ellipsoid(kAxes, 0.6, 0.3 + 0.2 * k); }, q));
    INFO(n << " dabs");
    CHECK(hint_mirror(one_frame(mesh, row), 0).empty());
  }
  // It is the body that says so: with its test loosened, three dabs (one
  // pair before the last) would be read as a mirrored pair.
  std::vector<Stroke> row;
  for (int k = 0; k < 3; ++k)
    row.push_back(surface_stroke(k + 1, BrushType::Clay, kR, 1, [&](int) { return on_ellipsoid(kAxes, 0.6, 0.3 + 0.2 * k); }, q));
  MirrorHintOptions loose;
  loose.body_radii = 1e6;
  CHECK(hint_mirror(one_frame(mesh, row), 0, loose).strokes.size() == 1);
}

TEST_CASE("mirror hint: frames without a body, broken strokes, bad options", "[autocomplete][mirror]") {
  const Scene sc = legs_scene();
  CHECK(hint_mirror(one_frame(nullptr, sc.strokes), 0).empty());  // no body to be symmetric
  CHECK(hint_mirror(one_frame(sc.mesh, {}), 0).empty());
  CHECK_THROWS_AS(hint_mirror(one_frame(sc.mesh, sc.strokes), 1), Error);
  CHECK_THROWS_AS(hint_mirror(Session{}, 0), Error);
  // A stroke with a non-finite sample is read as no stroke (the leg's hint stays).
  std::vector<Stroke> with_nan = sc.strokes;
  Stroke broken = sc.strokes[1];
  broken.id = 9;
  broken.samples[1].p.x() = std::nan("");
  with_nan.insert(with_nan.begin() + 1, broken);
  const Suggestion sg = hint_mirror(one_frame(sc.mesh, with_nan), 0);
  REQUIRE(sg.strokes.size() == 1);
  for (const Sample& x : sg.strokes[0].stroke.samples) CHECK(x.p.allFinite());
  // The last stroke broken: no hint, no crash.
  std::vector<Stroke> last_nan = sc.strokes;
  last_nan.back().samples[2].p.z() = std::nan("");
  CHECK(hint_mirror(one_frame(sc.mesh, last_nan), 0).empty());
  MirrorHintOptions o;
  o.history = 1;
  CHECK_THROWS_AS(hint_mirror(one_frame(sc.mesh, sc.strokes), 0, o), Error);
  o = {};
  o.pair_radii = std::nan("");
  CHECK_THROWS_AS(hint_mirror(one_frame(sc.mesh, sc.strokes), 0, o), Error);
  o = {};
  o.plane_angle_deg = 90;
  CHECK_THROWS_AS(hint_mirror(one_frame(sc.mesh, sc.strokes), 0, o), Error);
  o = {};
  o.body_fraction = 0;
  CHECK_THROWS_AS(hint_mirror(one_frame(sc.mesh, sc.strokes), 0, o), Error);
}

TEST_CASE("brush hint: offers the mirror image of the last stroke where nothing else covers it", "[autocomplete][mirror]") {
  const Scene sc = legs_scene();
  const Session s = one_frame(sc.mesh, sc.strokes);
  BrushHintTool tool;
  const Suggestion& sg = tool.update(s, 0);
  const SuggestedStroke* found = nullptr;
  for (const SuggestedStroke& h : sg.strokes)
    if (h.stroke.brush == BrushType::SnakeHook && path_distance(h.stroke.samples, sc.expected.samples) < 0.05 * kR)
      found = &h;
  REQUIRE(found != nullptr);
  CHECK(found->provenance.tool == SuggestionTool::BrushHintWithin);
  BrushHintOptions off;
  off.mirror = false;
  BrushHintTool without(off);
  for (const SuggestedStroke& h : without.update(s, 0).strokes) CHECK(h.stroke.brush != BrushType::SnakeHook);
}
