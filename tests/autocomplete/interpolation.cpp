// Tests of include/autosculpt/autocomplete/interpolation.h: t = 0 and t = 1
// give the keyframes, in-betweens follow the workflow (rotations stay rigid,
// limbs grow), extrapolation continues it, bad input is an error.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "autocomplete/autocomplete_test_util.h"
#include "autosculpt/autocomplete/interpolation.h"
#include "autosculpt/autocomplete/shape_distance.h"
#include "autosculpt/core/error.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/sculpt/replay.h"

using namespace autosculpt;
using namespace autosculpt::test;

namespace {

Manipulation rotation(const Vec3& axis, double angle, std::optional<Vec3> center) {
  return Manipulation::rotate(axis, angle, center);
}

Manipulation translation(const Vec3& t) { return Manipulation::translate(t); }

TriangleMesh mapped(const TriangleMesh& m, const Eigen::Affine3d& t) {
  TriangleMesh out = m;
  for (Vec3& p : out.positions) p = t * p;
  out.compute_vertex_normals();
  return out;
}

Eigen::Affine3d rotation_about(const Vec3& axis, double angle, const Vec3& c) {
  Eigen::Affine3d r = Eigen::Affine3d::Identity();
  r.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  r.translation() = c - r.linear() * c;
  return r;
}

// Frame 0: a body with a limb; frame 4: a copy that moved and grew a second limb.
SculptDocument growing(double scale) {
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3, scale));
  doc.apply(pull(doc, BrushType::Drag, Vec3(-1, 0, 0), Vec3(-1, 0, 0), 0.8 * scale, 0.4 * scale));
  doc.add_frame_copy(4, 0);
  doc.apply(translation(scale * Vec3(0.5, 0, 0)));
  doc.apply(pull(doc, BrushType::Drag, Vec3(0, 1, 0), Vec3(0, 1, 0), 1.0 * scale, 0.35 * scale));
  return doc;
}

// The largest y of the shape: how far the second limb reaches.
double reach_y(const TriangleMesh& m) {
  double y = -std::numeric_limits<double>::infinity();
  for (const Vec3& p : m.positions) y = std::max(y, p.y());
  return y;
}

}  // namespace

TEST_CASE("interpolation: a stroke prefix cuts the path at the given fraction of its arc length", "[interpolation]") {
  Stroke s = make_stroke(BrushType::Drag, 0.1, 0.5, {});
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 3, 0)}) {
    Sample x;
    x.p = p;
    s.samples.push_back(x);
  }
  CHECK_FALSE(stroke_prefix(s, 0.0));
  CHECK_FALSE(stroke_prefix(s, -1.0));
  const auto full = stroke_prefix(s, 1.0);
  REQUIRE(full);
  CHECK(full->samples.size() == 3);
  const auto half = stroke_prefix(s, 0.5);  // length 4: cut at 2, one unit up the second segment
  REQUIRE(half);
  REQUIRE(half->samples.size() == 3);
  CHECK((half->samples[2].p - Vec3(1, 1, 0)).norm() < 1e-15);
  CHECK(half->arc_length() == Approx(2.0).epsilon(1e-14));
  const auto quarter = stroke_prefix(s, 0.25);  // exactly at the corner
  REQUIRE(quarter);
  CHECK(quarter->samples.size() == 2);
  CHECK(quarter->samples[1].p == Vec3(1, 0, 0));
  // A dab has no length: its strength fades in.
  Stroke dab = s;
  dab.samples.resize(1);
  CHECK(stroke_prefix(dab, 0.5)->strength == Approx(0.25));
  // Manipulations scale through their parameters.
  const auto r = partial_operation(rotation(Vec3::UnitZ(), 0.8, Vec3::Zero()), 0.25);
  CHECK(std::get<Manipulation>(*r).angle == Approx(0.2));
  Manipulation sc;
  sc.op = ManipulationOp::Scale;
  sc.factor = Vec3(4, 1, 9);
  const auto half_scale = partial_operation(sc, 0.5);
  CHECK(std::get<Manipulation>(*half_scale).factor.isApprox(Vec3(2, 1, 3), 1e-14));
}

TEST_CASE("interpolation: t = 0 and t = 1 give the keyframes bit for bit, t = 1/2 grows the limb halfway", "[interpolation]") {
  for (double scale : {1.0, 0.02}) {
    INFO("scale " << scale);
    const SculptDocument doc = growing(scale);
    const Session& s = doc.session();
    const WorkflowInterpolator w(s, 0, 1);
    CHECK(w.method() == InterpolationMethod::Workflow);
    const TriangleMesh& a = *s.frames[0].current_mesh;
    const TriangleMesh& b = *s.frames[1].current_mesh;
    // Same vertex count, same triangles, every position equal: the replays
    // are deterministic, so anything else is a bug.
    CHECK(max_vertex_distance(w.at(0.0).mesh, a) == 0.0);
    CHECK(max_vertex_distance(w.at(1.0).mesh, b) == 0.0);
    CHECK(same_topology(a, b) == false);  // the new limb changed the topology
    const InBetween mid = w.at(0.5);
    for (const Operation& op : mid.operations)
      std::visit([](const auto& x) { CHECK(x.origin == StrokeOrigin::Interpolation); }, op);
    // Halfway: the body moved half as far, the new limb reaches about halfway.
    const double ya = reach_y(a), yb = reach_y(b), ym = reach_y(mid.mesh);
    INFO("reach " << ya << " " << ym << " " << yb);
    CHECK(ym > ya + 0.2 * (yb - ya));
    CHECK(ym < yb - 0.2 * (yb - ya));
    const ShapeDistance da = shape_distance(mid.mesh, a), db = shape_distance(mid.mesh, b);
    CHECK(da.max > 0.02 * da.diagonal);
    CHECK(db.max > 0.02 * db.diagonal);
    // N in-betweens are at k / (N + 1).
    const std::vector<InBetween> three = interpolate(s, 0, 1, 3);
    REQUIRE(three.size() == 3);
    CHECK(three[1].t == 0.5);
    CHECK(max_vertex_distance(three[1].mesh, mid.mesh) == 0.0);
  }
}

TEST_CASE("interpolation: a rotation between keyframes stays rigid where vertex blending shrinks", "[interpolation]") {
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3));
  doc.apply(pull(doc, BrushType::Drag, Vec3(1, 0, 0), Vec3(1, 0, 0), 0.8, 0.4));
  doc.add_frame_copy(1, 0);
  const Vec3 axis(0, 0, 1), pivot(0.2, 0, 0);
  doc.apply(rotation(axis, M_PI / 2, pivot));
  const Session& s = doc.session();
  const WorkflowInterpolator w(s, 0, 1);
  const TriangleMesh& a = *s.frames[0].current_mesh;
  const TriangleMesh& b = *s.frames[1].current_mesh;
  REQUIRE(same_topology(a, b));
  const InBetween mid = w.at(0.5);
  const TriangleMesh rigid = mapped(a, rotation_about(axis, M_PI / 4, pivot));
  CHECK(max_vertex_distance(mid.mesh, rigid) <= 1e-9 * diagonal(a));
  // Linear blending cuts the corner: the limb's tip comes 1 - cos(45 deg) of
  // its distance to the pivot closer to it.
  const TriangleMesh blend = blend_vertices(a, b, 0.5);
  const ShapeDistance d = shape_distance(blend, mid.mesh);
  CHECK(d.max > 0.1 * d.diagonal);
  CHECK(blend_vertices(a, b, 0.0).positions == a.positions);
}

TEST_CASE("interpolation: extrapolation repeats the workflow in the moving body's frame", "[interpolation]") {
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3));
  doc.apply(across(doc, BrushType::Draw, 0.3, 0.7, {Vec3(0, 1, 0.2), Vec3(0, 1, -0.2)}));
  const Vec3 d(0.6, 0.1, 0);
  doc.add_frame_copy(2, 0);
  doc.apply(translation(d));
  doc.add_frame_copy(4, 2);
  doc.apply(translation(d));
  const Session& s = doc.session();
  const WorkflowInterpolator w(s, 1, 2);
  const TriangleMesh& b = *s.frames[2].current_mesh;
  Eigen::Affine3d step = Eigen::Affine3d::Identity();
  step.translation() = d;
  CHECK(max_vertex_distance(w.at(2.0).mesh, mapped(b, step)) <= 1e-9 * diagonal(b));
  Eigen::Affine3d two = Eigen::Affine3d::Identity();
  two.translation() = 2.0 * d;
  CHECK(max_vertex_distance(w.at(3.0).mesh, mapped(b, two)) <= 1e-9 * diagonal(b));
  Eigen::Affine3d half = Eigen::Affine3d::Identity();
  half.translation() = 0.5 * d;
  CHECK(max_vertex_distance(w.at(1.5).mesh, mapped(b, half)) <= 1e-9 * diagonal(b));

  // With a stroke in B, the repetition brushes it again where the body went.
  SculptDocument g = growing(1.0);
  const WorkflowInterpolator wg(g.session(), 0, 1);
  const InBetween next = wg.at(2.0);
  const TriangleMesh& gb = *g.session().frames[1].current_mesh;
  // The limb grows on from its tip, by about its length again.
  INFO("reach " << reach_y(gb) << " -> " << reach_y(next.mesh));
  CHECK(reach_y(next.mesh) > reach_y(gb) + 0.5);
  double x_next = 0, x_b = 0;
  for (const Vec3& p : next.mesh.positions) x_next += p.x() / next.mesh.positions.size();
  for (const Vec3& p : gb.positions) x_b += p.x() / gb.positions.size();
  CHECK(x_next > x_b + 0.25);  // and the body kept swimming
}

TEST_CASE("interpolation: re-brushed frames interpolate through the predictor's transformations", "[interpolation]") {
  // Both frames start from the same sphere; B re-brushes A's strokes rotated
  // 40 degrees about z (the sphere is symmetric about that axis).
  const double angle = 40.0 * M_PI / 180.0;
  const Vec3 axis = Vec3::UnitZ();
  const std::vector<std::vector<Vec3>> paths = {
      {Vec3(1, 0, 0.5), Vec3(1, 0.2, 0.2), Vec3(1, 0.3, -0.2)},
      {Vec3(0.2, 1, 0.4), Vec3(-0.1, 1, 0.1), Vec3(-0.3, 1, -0.3)},
      {Vec3(1, -1, 0), Vec3(0.8, -1, 0.5)}};
  auto brush = [&](SculptDocument& doc, double a) {
    const Mat3 r = Eigen::AngleAxisd(a, axis).toRotationMatrix();
    for (const auto& p : paths) {
      // Samples about a quarter radius apart, as a brushing user gives them.
      std::vector<Sample> v;
      for (std::size_t i = 0; i + 1 < p.size(); ++i)
        for (int j = 0; j < 6; ++j) v.push_back(surface_sample(doc, r * (p[i] + (j / 6.0) * (p[i + 1] - p[i])), 0.3));
      v.push_back(surface_sample(doc, r * p.back(), 0.3));
      doc.apply(make_stroke(BrushType::Draw, 0.3, 0.8, v));
    }
  };
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3));
  brush(doc, 0.0);
  doc.add_frame_from_mesh(1, make_icosphere(3));
  brush(doc, angle);
  const Session& s = doc.session();
  const WorkflowInterpolator w(s, 0, 1);
  REQUIRE(w.method() == InterpolationMethod::Deformation);
  const TriangleMesh& a = *s.frames[0].current_mesh;
  const TriangleMesh& b = *s.frames[1].current_mesh;
  const ShapeDistance d0 = shape_distance(w.at(0.0).mesh, a);
  CHECK(d0.max <= 1e-6 * d0.diagonal);  // A's own operations, to rounding
  const ShapeDistance d1 = shape_distance(w.at(1.0).mesh, b);
  INFO("t = 1 vs B: mean " << d1.mean / d1.diagonal << ", max " << d1.max / d1.diagonal);
  CHECK(d1.mean <= 0.005 * d1.diagonal);
  CHECK(d1.max <= 0.05 * d1.diagonal);
  // ... and much closer to B than A itself is (the bumps moved).
  const ShapeDistance ab = shape_distance(a, b);
  INFO("A vs B: mean " << ab.mean / ab.diagonal << ", max " << ab.max / ab.diagonal);
  CHECK(d1.max < 0.5 * ab.max);
  // Halfway is A's workflow rotated half as far.
  SculptDocument half;
  half.add_frame_from_mesh(0, make_icosphere(3));
  brush(half, angle / 2);
  const ShapeDistance dh = shape_distance(w.at(0.5).mesh, *half.session().frames[0].current_mesh);
  INFO("t = 1/2 vs A rotated halfway: mean " << dh.mean / dh.diagonal << ", max " << dh.max / dh.diagonal);
  CHECK(dh.mean <= 0.005 * dh.diagonal);
  CHECK(dh.max <= 0.05 * dh.diagonal);
  const TriangleMesh& hm = *half.session().frames[0].current_mesh;
  CHECK(dh.mean < 0.5 * shape_distance(a, hm).mean);
  CHECK(dh.mean < 0.5 * shape_distance(b, hm).mean);
  // t = 2 extrapolates: A's workflow rotated twice as far.
  SculptDocument twice;
  twice.add_frame_from_mesh(0, make_icosphere(3));
  brush(twice, 2 * angle);
  const TriangleMesh& tm = *twice.session().frames[0].current_mesh;
  const ShapeDistance d2 = shape_distance(w.at(2.0).mesh, tm);
  INFO("t = 2 vs A rotated twice as far: mean " << d2.mean / d2.diagonal << ", max " << d2.max / d2.diagonal);
  CHECK(d2.mean <= 0.005 * d2.diagonal);
  // Not checked against A or B: re-brushing by surface picks on the faceted
  // sphere already puts B up to 0.7% of the diagonal from A rotated exactly,
  // and extrapolating doubles that noise.
}

TEST_CASE("interpolation: bad input is an error", "[interpolation]") {
  const SculptDocument doc = growing(1.0);
  const Session& s = doc.session();
  CHECK_THROWS_AS(WorkflowInterpolator(s, 1, 0), Error);
  CHECK_THROWS_AS(WorkflowInterpolator(s, 0, 0), Error);
  CHECK_THROWS_AS(WorkflowInterpolator(s, 0, 2), Error);
  CHECK_THROWS_AS(WorkflowInterpolator(s, -1, 1), Error);
  InterpolationOptions o;
  o.method = InterpolationMethod::Deformation;  // B is a copy, not a re-brush from the same start
  CHECK_THROWS_AS(WorkflowInterpolator(s, 0, 1, o), Error);
  const WorkflowInterpolator w(s, 0, 1);
  CHECK_THROWS_AS(w.at(-0.1), Error);
  CHECK_THROWS_AS(w.at(std::nan("")), Error);
  CHECK_THROWS_AS(w.at(std::numeric_limits<double>::infinity()), Error);
  CHECK_THROWS_AS(interpolate(s, 0, 1, 0), Error);
  // Frames with different start shapes and no copy between them.
  SculptDocument other;
  other.add_frame_from_mesh(0, make_icosphere(2));
  other.add_frame_from_mesh(1, make_icosphere(3));
  CHECK_THROWS_AS(WorkflowInterpolator(other.session(), 0, 1), Error);
  CHECK_THROWS_AS(blend_vertices(*s.frames[0].current_mesh, *s.frames[1].current_mesh, 0.5), Error);
}
