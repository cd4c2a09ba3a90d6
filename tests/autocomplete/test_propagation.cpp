// Edit propagation (edit_propagation.h): details brushed in one frame follow
// the motion between frames (known rigid and non-rigid motions) and lie on the
// target frame's surface; within a frame they are repeated along the strokes
// similar to the one they lie on.
#include <catch2/catch.hpp>

#include "autosculpt/autocomplete/edit_propagation.h"
#include "autosculpt/core/error.h"
#include "autosculpt/similarity/synthetic.h"
#include "surface_scene_util.h"

using namespace autosculpt;
using namespace autosculpt::test;

namespace {

constexpr double kCoarse = 0.08;  // brush radius of the outline strokes
constexpr double kFine = 0.04;    // brush radius of the details

// Frame 0 of a body `axes` (an ellipsoid): outline strokes (draw, along
// meridians) and details (clay, short strokes beside some of them). Frame 1:
// the body moved by `move` (positions), the outline re-brushed there, no details.
struct Scene {
  Session session;
  std::vector<StrokeId> details;
};

Scene make_scene(const Vec3& axes, const std::function<Vec3(const Vec3&)>& move, double scale = 1.0) {
  Scene sc;
  auto mesh = ellipsoid(axes);
  const SurfaceQuery q(*mesh);
  Keyframe f0 = frame_with_mesh(0, mesh);
  TriangleMesh moved_mesh = *mesh;
  for (Vec3& p : moved_mesh.positions) p = move(p);
  moved_mesh.compute_vertex_normals();
  auto mesh1 = std::make_shared<const TriangleMesh>(std::move(moved_mesh));
  const SurfaceQuery q1(*mesh1);
  Keyframe f1 = frame_with_mesh(1, mesh1);
  // Irregular longitudes and lengths: no two outline strokes look alike (a
  // symmetric outline would leave the correspondence ambiguous).
  const double lons[] = {0.3, 1.0, 2.1, 2.9, 4.0, 5.3};
  StrokeId id = 1;
  for (int k = 0; k < 6; ++k) {
    auto at = [&](int i) { return on_ellipsoid(axes, -1.0 + 0.05 * k + 0.2 * i, lons[k]); };
    f0.operations.emplace_back(surface_stroke(id, BrushType::Draw, scale * kCoarse, 7 + k, at, q));
    f1.operations.emplace_back(surface_stroke(100 + id, BrushType::Draw, scale * kCoarse, 7 + k, [&](int i) { return move(at(i)); }, q1));
    ++id;
  }
  for (int k = 0; k < 3; ++k) {
    sc.details.push_back(id);
    f0.operations.emplace_back(surface_stroke(id++, BrushType::Clay, scale * kFine, 4, [&](int i) {
      return on_ellipsoid(axes, -0.4 + 0.1 * i, lons[k] + 0.15);
    }, q));
  }
  sc.session.frames = {f0, f1};
  sc.session.reindex();
  return sc;
}

const Stroke& stroke_by_id(const Keyframe& f, StrokeId id) {
  for (const Stroke* s : f.strokes())
    if (s->id == id) return *s;
  FAIL("no stroke " << id);
  return *f.strokes()[0];
}

// The worst distance of a propagated stroke's samples to the details moved
// by `move` (mapped sample by sample), in fine brush radii.
double motion_error(const Scene& sc, const Suggestion& sg, const std::function<Vec3(const Vec3&)>& move,
                    double scale = 1.0) {
  double worst = 0;
  for (const SuggestedStroke& ss : sg.strokes) {
    const Stroke& src = stroke_by_id(sc.session.frames[0], ss.provenance.source_strokes.at(0));
    REQUIRE(ss.stroke.samples.size() == src.samples.size());
    for (std::size_t i = 0; i < src.samples.size(); ++i)
      worst = std::max(worst, (ss.stroke.samples[i].p - move(src.samples[i].p)).norm() / (scale * kFine));
  }
  return worst;
}

}  // namespace

TEST_CASE("propagation: details follow a rigid motion onto the other frame's surface", "[autocomplete][propagation]") {
  const Eigen::Affine3d t = rigid_motion();
  auto move = [&](const Vec3& p) { return Vec3(t * p); };
  const Scene sc = make_scene(Vec3(0.9, 0.7, 1.4), move);
  const Suggestion sg = propagate_to_frame(sc.session, 0, 1);
  CHECK(sg.tool == SuggestionTool::Propagation);
  CHECK(sg.frame == 1);
  // The outline is in both frames: only the details are propagated.
  REQUIRE(sg.strokes.size() == 3);
  std::vector<StrokeId> got;
  for (const SuggestedStroke& ss : sg.strokes) {
    got.push_back(ss.provenance.source_strokes.at(0));
    CHECK(ss.provenance.tool == SuggestionTool::Propagation);
    CHECK(ss.provenance.source_frame == 0);
    CHECK(ss.stroke.origin == StrokeOrigin::Propagation);
    CHECK(ss.stroke.brush == BrushType::Clay);
    // A similarity explains a rigid motion exactly: full confidence.
    CHECK(ss.confidence > 0.99);
    CHECK(ss.confidence <= 1.0);
    CHECK(ss.stroke.radius == Approx(kFine).epsilon(1e-9));
  }
  CHECK(got == sc.details);
  const SurfaceQuery target(*sc.session.frames[1].current_mesh);
  for (const SuggestedStroke& ss : sg.strokes) CHECK(max_surface_distance(ss.stroke, target) < 1e-9 * kFine);
  const double err = motion_error(sc, sg, move);
  INFO("rigid motion: worst sample error " << err << " fine radii");
  // Exact up to the projection onto the moved mesh.
  CHECK(err < 1e-6);
}

TEST_CASE("propagation: details follow a non-rigid bend", "[autocomplete][propagation]") {
  // The synthetic creature's bend, a quarter of its nominal amount: the
  // body's axis (z) bends into an arc of about 20 degrees. (Stronger bends
  // of this outline of look-alike meridians mislead the stroke matching.)
  auto move = [](const Vec3& p) { return synthetic::move_point(synthetic::Motion::Bend, 0.25, p + Vec3(0, 0, 2)); };
  const Scene sc = make_scene(Vec3(0.8, 0.8, 1.8), move);
  const Suggestion sg = propagate_to_frame(sc.session, 0, 1);
  REQUIRE(sg.strokes.size() == 3);
  const SurfaceQuery target(*sc.session.frames[1].current_mesh);
  for (const SuggestedStroke& ss : sg.strokes) {
    CHECK(max_surface_distance(ss.stroke, target) < 1e-9 * kFine);
    INFO("confidence " << ss.confidence);
    CHECK(ss.confidence > 0.0);
    CHECK(ss.confidence < 1.0);  // a bend is not a similarity
  }
  const double err = motion_error(sc, sg, move);
  INFO("bend: worst sample error " << err << " fine radii");
  CHECK(err < 0.5);
  // The predictor's deformation graph instead: also close.
  PropagationOptions o;
  o.deformation = PropagationOptions::Deformation::Predictor;
  const Suggestion sp = propagate_to_frame(sc.session, 0, 1, o);
  REQUIRE(sp.strokes.size() == 3);
  const double errp = motion_error(sc, sp, move);
  INFO("bend, predictor deformation: worst sample error " << errp << " fine radii");
  CHECK(errp < 0.5);
}

TEST_CASE("propagation: scale-free", "[autocomplete][propagation]") {
  // The bend scene at 1000 times the size: the same errors in brush radii,
  // the same confidences.
  auto bend = [](double k) {
    return [k](const Vec3& p) {
      return Vec3(k * synthetic::move_point(synthetic::Motion::Bend, 0.25, p / k + Vec3(0, 0, 2)));
    };
  };
  const Scene a = make_scene(Vec3(0.8, 0.8, 1.8), bend(1.0));
  const Scene b = make_scene(1000.0 * Vec3(0.8, 0.8, 1.8), bend(1000.0), 1000.0);
  const Suggestion sa = propagate_to_frame(a.session, 0, 1), sb = propagate_to_frame(b.session, 0, 1);
  REQUIRE(sa.strokes.size() == 3);
  REQUIRE(sb.strokes.size() == 3);
  CHECK(motion_error(b, sb, bend(1000.0), 1000.0) == Approx(motion_error(a, sa, bend(1.0))).epsilon(1e-3));
  for (std::size_t k = 0; k < 3; ++k) CHECK(sb.strokes[k].confidence == Approx(sa.strokes[k].confidence).margin(1e-3));
}

TEST_CASE("propagation: only the strokes asked for, to several frames", "[autocomplete][propagation]") {
  const Eigen::Affine3d t = rigid_motion();
  const Scene sc = make_scene(Vec3(0.9, 0.7, 1.4), [&](const Vec3& p) { return Vec3(t * p); });
  PropagationOptions o;
  o.strokes = {sc.details[1]};
  const std::vector<Suggestion> v = propagate_to_frames(sc.session, 0, {1}, o);
  REQUIRE(v.size() == 1);
  REQUIRE(v[0].strokes.size() == 1);
  CHECK(v[0].strokes[0].provenance.source_strokes == std::vector<StrokeId>{sc.details[1]});
  // Backwards: frame 1 has nothing frame 0 lacks.
  CHECK(propagate_to_frame(sc.session, 1, 0).strokes.empty());
}

TEST_CASE("propagation: frames that copy the source or a target are left alone", "[autocomplete][propagation]") {
  // Frames 0 and 1 as before; frame 2 copies 1, frame 3 copies 2 (live
  // copies: they have whatever 1 gets), frame 4 starts from its own mesh.
  const Eigen::Affine3d t = rigid_motion();
  Scene sc = make_scene(Vec3(0.9, 0.7, 1.4), [&](const Vec3& p) { return Vec3(t * p); });
  Session& s = sc.session;
  for (int k = 2; k <= 4; ++k) {
    Keyframe f = s.frames[1];
    f.index = k;
    f.operations.clear();
    if (k < 4) {
      f.start.kind = StartShape::Kind::Copy;
      f.start.copy_of = k - 1;
    }
    s.frames.push_back(f);
  }
  s.reindex();
  CHECK(copied_ancestor(s, 3, {1}) == 1);
  CHECK(copied_ancestor(s, 3, {0}) == -1);
  CHECK(copied_ancestor(s, 4, {0, 1, 2, 3}) == -1);
  const std::vector<Suggestion> v = propagate_to_frames(s, 0, {3, 2, 1, 4});
  REQUIRE(v.size() == 4);
  CHECK(v[0].frame == 3);
  CHECK(v[0].empty());  // copies 2, which copies 1
  CHECK(v[1].empty());  // copies 1
  CHECK(v[2].strokes.size() == 3);
  CHECK(v[3].strokes.size() == 9);  // no strokes of its own: everything frame 0 has
  // From frame 2: frame 1 is what 2 copies (the strokes would reach 2
  // twice), frame 3 copies 2; frame 0 receives them.
  const std::vector<Suggestion> w = propagate_to_frames(s, 2, {0, 1, 3});
  CHECK(w[1].empty());
  CHECK(w[2].empty());
}

TEST_CASE("propagation: bad frames and ids are errors", "[autocomplete][propagation]") {
  const Scene sc = make_scene(Vec3(0.9, 0.7, 1.4), [](const Vec3& p) { return p; });
  CHECK_THROWS_AS(propagate_to_frame(sc.session, 0, 0), Error);
  CHECK_THROWS_AS(propagate_to_frame(sc.session, 0, 2), Error);
  CHECK_THROWS_AS(propagate_to_frame(sc.session, -1, 1), Error);
  PropagationOptions o;
  o.strokes = {12345};
  CHECK_THROWS_AS(propagate_to_frame(sc.session, 0, 1, o), Error);
  CHECK_THROWS_AS(propagate_within_frame(sc.session, 0, o), Error);
  CHECK_THROWS_AS(propagate_within_frame(sc.session, 5), Error);
  // An empty frame propagates nothing, and an empty target receives the details.
  Session s = sc.session;
  s.frames[1].operations.clear();
  s.reindex();
  CHECK(propagate_within_frame(s, 1).strokes.empty());
  CHECK_FALSE(propagate_to_frame(s, 0, 1).strokes.empty());
}

TEST_CASE("propagation within a frame repeats details along the similar strokes", "[autocomplete][propagation]") {
  // A sphere: three equal meridian ribs 2 pi / 3 apart; two details beside rib 1.
  const Vec3 axes(1, 1, 1);
  auto mesh = ellipsoid(axes);
  const SurfaceQuery q(*mesh);
  Keyframe f = frame_with_mesh(0, mesh);
  const double step = 2.0 * 3.14159265358979 / 3;
  for (int k = 0; k < 3; ++k)
    f.operations.emplace_back(surface_stroke(k + 1, BrushType::Draw, kCoarse, 9, [&](int i) {
      return on_ellipsoid(axes, -0.8 + 0.2 * i, 0.1 + k * step);
    }, q));
  // A shorter draw stroke elsewhere is not similar to the ribs.
  f.operations.emplace_back(surface_stroke(4, BrushType::Draw, kCoarse, 3, [&](int i) {
    return on_ellipsoid(axes, 1.2, 0.1 * i);
  }, q));
  for (int d = 0; d < 2; ++d)
    f.operations.emplace_back(surface_stroke(10 + d, BrushType::Clay, kFine, 3, [&](int i) {
      return on_ellipsoid(axes, -0.4 + 0.5 * d + 0.05 * i, 0.1 + 0.12);
    }, q));
  Session s;
  s.frames = {f};
  s.reindex();
  const Suggestion sg = propagate_within_frame(s, 0);
  CHECK(sg.frame == 0);
  REQUIRE(sg.strokes.size() == 4);  // two details on each of ribs 2 and 3
  for (const SuggestedStroke& ss : sg.strokes) {
    CHECK(max_surface_distance(ss.stroke, q) < 1e-9 * kFine);
    const StrokeId src = ss.provenance.source_strokes.at(0);
    const Stroke& d = stroke_by_id(s.frames[0], src);
    // The expected copy: the detail turned about z onto the other rib.
    double best = 1e300;
    for (int k = 1; k < 3; ++k) {
      const Mat3 r = Eigen::AngleAxisd(k * step, Vec3::UnitZ()).toRotationMatrix();
      double worst = 0;
      for (std::size_t i = 0; i < d.samples.size(); ++i)
        worst = std::max(worst, (ss.stroke.samples[i].p - r * d.samples[i].p).norm());
      best = std::min(best, worst);
    }
    CHECK(best < 0.25 * kFine);
  }
  // Asking again with the copies in place gives nothing new.
  Keyframe& g = s.frames[0];
  StrokeId next = 50;
  for (const SuggestedStroke& ss : sg.strokes) {
    Stroke st = ss.stroke;
    st.id = next++;
    g.operations.emplace_back(st);
  }
  s.reindex();
  PropagationOptions o;
  o.strokes = {10, 11};
  CHECK(propagate_within_frame(s, 0, o).strokes.empty());
}
