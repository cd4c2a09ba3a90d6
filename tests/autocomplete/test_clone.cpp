// Workflow clone (workflow_clone.h): the clone is equivariant under a rigid
// motion of shape, strokes and gestures; clones lie on the target surface;
// options do what they say; a new target gesture replaces the preview; bad
// gestures are errors.
#include <catch2/catch.hpp>

#include "autosculpt/autocomplete/workflow_clone.h"
#include "autosculpt/core/error.h"
#include "surface_scene_util.h"

using namespace autosculpt;
using namespace autosculpt::test;

namespace {

const Vec3 kAxes(1.0, 0.8, 0.6);
constexpr double kRadius = 0.05;

std::vector<Vec3> latitude_path(const SurfaceQuery& q, double lat, double lon0, double lon1, int n) {
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) p.push_back(q.closest(on_ellipsoid(kAxes, lat, lon0 + (lon1 - lon0) * i / (n - 1))).point);
  return p;
}

std::vector<Vec3> moved_points(const Eigen::Affine3d& t, const std::vector<Vec3>& v) {
  std::vector<Vec3> o;
  for (const Vec3& p : v) o.push_back(t * p);
  return o;
}

// Frame 0: four ribs across a latitude path and one stroke far away; frame 1:
// `motion` applied to frame 0's shape, no strokes.
struct Scene {
  Session session;
  std::vector<Vec3> gesture;
  Eigen::Affine3d motion;
};

Scene make_scene(const Eigen::Affine3d& motion) {
  Scene sc;
  sc.motion = motion;
  auto mesh = ellipsoid(kAxes);
  const SurfaceQuery q(*mesh);
  Keyframe f0 = frame_with_mesh(0, mesh);
  const double lons[] = {0.2, 0.5, 0.8, 1.1};
  StrokeId id = 1;
  for (double lon : lons)
    f0.operations.emplace_back(surface_stroke(id++, BrushType::Draw, kRadius, 5, [&](int i) {
      return on_ellipsoid(kAxes, 0.2 + 0.05 * i, lon);
    }, q));
  // A one-sample dab on the path, and a stroke far from it.
  f0.operations.emplace_back(surface_stroke(id++, BrushType::Clay, kRadius, 1, [&](int) {
    return on_ellipsoid(kAxes, 0.3, 0.65);
  }, q));
  f0.operations.emplace_back(surface_stroke(99, BrushType::Clay, kRadius, 6, [&](int i) {
    return on_ellipsoid(kAxes, -0.6, 3.0 + 0.05 * i);
  }, q));
  Keyframe f1 = frame_with_mesh(1, transformed(*mesh, motion));
  sc.session.frames = {f0, f1};
  sc.session.reindex();
  sc.gesture = latitude_path(q, 0.3, 0.0, 1.3, 14);
  return sc;
}

CloneGesture gesture(int frame, std::vector<Vec3> points) {
  CloneGesture g;
  g.frame = frame;
  g.points = std::move(points);
  return g;
}

const Stroke& source_stroke(const Session& s, StrokeId id) {
  for (const Stroke* st : s.frames[0].strokes())
    if (st->id == id) return *st;
  FAIL("no stroke " << id);
  return *s.frames[0].strokes()[0];
}

}  // namespace

TEST_CASE("clone: onto a rigidly moved copy reproduces the source strokes moved", "[autocomplete][clone]") {
  const Scene sc = make_scene(rigid_motion());
  const Suggestion sg = clone_workflow(sc.session, gesture(0, sc.gesture), gesture(1, moved_points(sc.motion, sc.gesture)));
  CHECK(sg.tool == SuggestionTool::Clone);
  CHECK(sg.frame == 1);
  // The four ribs and the dab are under the gesture; stroke 99 is not.
  REQUIRE(sg.strokes.size() == 5);
  const SurfaceQuery target(*sc.session.frames[1].current_mesh);
  for (const SuggestedStroke& ss : sg.strokes) {
    REQUIRE(ss.provenance.source_strokes.size() == 1);
    const StrokeId src = ss.provenance.source_strokes[0];
    CHECK(src != 99);
    CHECK(ss.provenance.tool == SuggestionTool::Clone);
    CHECK(ss.provenance.source_frame == 0);
    CHECK(ss.stroke.origin == StrokeOrigin::Clone);
    const Stroke expected = moved(source_stroke(sc.session, src), sc.motion, 0);
    CHECK(max_sample_distance(ss.stroke, expected) < 1e-6 * kRadius);
    CHECK(max_surface_distance(ss.stroke, target) < 1e-9 * kRadius);
    CHECK(ss.stroke.radius == Approx(kRadius));
    for (std::size_t i = 0; i < ss.stroke.samples.size(); ++i)
      CHECK(ss.stroke.samples[i].n.dot(expected.samples[i].n) > 0.999);
    CHECK(ss.confidence > 0.99);
  }
}

TEST_CASE("clone: a uniformly scaled copy with size ScaleWithLength reproduces the strokes scaled",
          "[autocomplete][clone]") {
  Eigen::Affine3d t = rigid_motion();
  t.scale(2.5);
  const Scene sc = make_scene(t);
  CloneOptions o;
  o.size = CloneSize::ScaleWithLength;
  const Suggestion sg = clone_workflow(sc.session, gesture(0, sc.gesture), gesture(1, moved_points(t, sc.gesture)), o);
  REQUIRE(sg.strokes.size() == 5);
  for (const SuggestedStroke& ss : sg.strokes) {
    const Stroke expected = moved(source_stroke(sc.session, ss.provenance.source_strokes[0]), t, 0);
    CHECK(max_sample_distance(ss.stroke, expected) < 1e-6 * expected.radius);
    CHECK(ss.stroke.radius == Approx(2.5 * kRadius));
    CHECK(ss.stroke.samples[0].radius == Approx(2.5 * kRadius));
  }
  // Size Keep: same placement along the gesture, radii unchanged.
  o.size = CloneSize::Keep;
  const Suggestion kept = clone_workflow(sc.session, gesture(0, sc.gesture), gesture(1, moved_points(t, sc.gesture)), o);
  REQUIRE(kept.strokes.size() == 5);
  for (const SuggestedStroke& ss : kept.strokes) CHECK(ss.stroke.radius == Approx(kRadius));
}

TEST_CASE("clone: orientation Keep keeps offsets' directions, FollowGesture turns them", "[autocomplete][clone]") {
  // A pure translation: both orientations reproduce the strokes moved.
  Eigen::Affine3d shift = Eigen::Affine3d::Identity();
  shift.translate(Vec3(3, 0, 0));
  const Scene a = make_scene(shift);
  CloneOptions keep;
  keep.orientation = CloneOrientation::Keep;
  const Suggestion ka = clone_workflow(a.session, gesture(0, a.gesture), gesture(1, moved_points(shift, a.gesture)), keep);
  REQUIRE(ka.strokes.size() == 5);
  for (const SuggestedStroke& ss : ka.strokes)
    CHECK(max_sample_distance(ss.stroke, moved(source_stroke(a.session, ss.provenance.source_strokes[0]), shift, 0)) <
          1e-6 * kRadius);
  // A rotation: Keep no longer turns the ribs with the shape.
  const Scene b = make_scene(rigid_motion());
  const Suggestion kb = clone_workflow(b.session, gesture(0, b.gesture), gesture(1, moved_points(b.motion, b.gesture)), keep);
  REQUIRE(kb.strokes.size() == 5);
  double worst = 0;
  for (const SuggestedStroke& ss : kb.strokes)
    worst = std::max(worst, max_sample_distance(ss.stroke, moved(source_stroke(b.session, ss.provenance.source_strokes[0]),
                                                                 b.motion, 0)));
  CHECK(worst > 0.2 * kRadius);
}

TEST_CASE("clone: within the same frame the clones lie on the surface, in order along the gesture",
          "[autocomplete][clone]") {
  const Scene sc = make_scene(rigid_motion());
  const SurfaceQuery q(*sc.session.frames[0].current_mesh);
  // A shorter gesture on the other side, brushed the other way.
  const std::vector<Vec3> target = latitude_path(q, -0.2, -1.0, -1.8, 9);
  CloneTool tool;
  tool.set_source(sc.session, gesture(0, sc.gesture));
  CHECK(tool.marked() == std::vector<StrokeId>{1, 2, 3, 4, 5});
  const Suggestion& sg = tool.set_target(sc.session, gesture(0, target));
  REQUIRE(sg.strokes.size() == 5);
  CHECK(sg.frame == 0);
  for (const SuggestedStroke& ss : sg.strokes) CHECK(max_surface_distance(ss.stroke, q) < 1e-9 * kRadius);
  // Ribs 1..4 were at increasing longitude along the source gesture; along the
  // target gesture (decreasing longitude) they keep their order.
  auto lon = [](const Stroke& s) { const Vec3 c = s.centroid(); return std::atan2(c.y(), c.x()); };
  for (std::size_t k = 1; k < 4; ++k) CHECK(lon(sg.strokes[k].stroke) < lon(sg.strokes[k - 1].stroke));
  for (const SuggestedStroke& ss : sg.strokes) {
    CHECK(lon(ss.stroke) < -0.9);
    CHECK(lon(ss.stroke) > -1.9);
  }
}

TEST_CASE("clone: a new target gesture replaces the preview", "[autocomplete][clone]") {
  const Scene sc = make_scene(rigid_motion());
  const SurfaceQuery q(*sc.session.frames[0].current_mesh);
  CloneTool tool;
  tool.set_source(sc.session, gesture(0, sc.gesture));
  const Suggestion first = tool.set_target(sc.session, gesture(0, latitude_path(q, -0.2, -1.0, -1.8, 9)));
  const Suggestion second = tool.set_target(sc.session, gesture(1, moved_points(sc.motion, sc.gesture)));
  REQUIRE(second.strokes.size() == first.strokes.size());
  CHECK(tool.preview().frame == 1);
  CHECK(tool.preview().strokes.size() == 5);
  CHECK(max_sample_distance(tool.preview().strokes[0].stroke,
                            moved(source_stroke(sc.session, 1), sc.motion, 0)) < 1e-6 * kRadius);
  // A rejected gesture keeps the preview.
  CHECK_THROWS_AS(tool.set_target(sc.session, gesture(1, {Vec3(1, 0, 0)})), Error);
  CHECK(tool.preview().frame == 1);
  CHECK(tool.preview().strokes.size() == 5);
  // Changing the options recomputes the preview for the same target.
  CloneOptions o;
  o.size = CloneSize::ScaleWithLength;
  tool.set_options(sc.session, o);
  CHECK(tool.preview().strokes.size() == 5);
  tool.clear_target();
  CHECK(tool.preview().empty());
}

TEST_CASE("clone: bad gestures are errors, an empty region is an empty clone", "[autocomplete][clone]") {
  const Scene sc = make_scene(rigid_motion());
  CloneTool tool;
  CHECK_THROWS_AS(tool.set_target(sc.session, gesture(0, sc.gesture)), Error);  // no source yet
  CHECK_THROWS_AS(tool.set_source(sc.session, gesture(0, {})), Error);
  CHECK_THROWS_AS(tool.set_source(sc.session, gesture(0, {Vec3(1, 0, 0)})), Error);
  CHECK_THROWS_AS(tool.set_source(sc.session, gesture(0, {Vec3(1, 0, 0), Vec3(1, 0, 0)})), Error);
  CHECK_THROWS_AS(tool.set_source(sc.session, gesture(0, {Vec3(1, 0, 0), Vec3(std::nan(""), 0, 0)})), Error);
  CHECK_THROWS_AS(tool.set_source(sc.session, gesture(2, sc.gesture)), Error);
  CHECK_THROWS_AS(tool.set_source(sc.session, gesture(-1, sc.gesture)), Error);
  CloneGesture bad_normals = gesture(0, sc.gesture);
  bad_normals.normals = {Vec3::UnitZ()};
  CHECK_THROWS_AS(tool.set_source(sc.session, bad_normals), Error);
  try {
    tool.set_source(sc.session, gesture(0, {Vec3(1, 0, 0)}));
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("two points") != std::string::npos);
  }
  // Coordinates whose squared distances overflow are errors, not crashes.
  CHECK_THROWS_AS(tool.set_source(sc.session, gesture(0, {Vec3(1e308, 0, 0), Vec3(-1e308, 0, 0)})), Error);
  tool.set_source(sc.session, gesture(0, sc.gesture));
  CHECK_THROWS_AS(tool.set_target(sc.session, gesture(1, {Vec3(1e300, 0, 0), Vec3(1e300, 1e300, 0)})), Error);
  CHECK(SurfaceQuery(*sc.session.frames[0].current_mesh).closest(Vec3(1e300, 1e300, 0)).point.allFinite());
  // Frame 1 has no strokes: nothing marked, nothing cloned.
  tool.set_source(sc.session, gesture(1, moved_points(sc.motion, sc.gesture)));
  CHECK(tool.marked().empty());
  CHECK(tool.set_target(sc.session, gesture(0, sc.gesture)).strokes.empty());
}
