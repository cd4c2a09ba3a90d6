// Tests of include/autosculpt/autocomplete/manipulation_hint.h: constant
// velocity and constant acceleration are recovered exactly.
#include <catch2/catch.hpp>

#include <cmath>

#include "autocomplete/autocomplete_test_util.h"
#include "autosculpt/autocomplete/manipulation_hint.h"
#include "autosculpt/core/error.h"
#include "autosculpt/mesh/icosphere.h"

using namespace autosculpt;
using namespace autosculpt::test;

namespace {

Manipulation rotation(const Vec3& axis, double angle, std::optional<Vec3> center) {
  return Manipulation::rotate(axis, angle, center);
}

Manipulation translation(const Vec3& t) { return Manipulation::translate(t); }

Manipulation scaling(double f) {
  Manipulation m;
  m.op = ManipulationOp::Scale;
  m.factor = Vec3::Constant(f);
  return m;
}

// A lumpy shape (so rotations show) scaled by `scale`.
SculptDocument lumpy(double scale) {
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3, scale));
  doc.apply(pull(doc, BrushType::Drag, Vec3(1, 0.2, 0), Vec3(1, 0.3, 0), 0.6 * scale, 0.4 * scale));
  doc.apply(across(doc, BrushType::Draw, 0.3 * scale, 0.8, {Vec3(0, 1, 1), Vec3(0.2, 1, 0.8)}));
  return doc;
}

TriangleMesh mapped(const TriangleMesh& m, const Eigen::Affine3d& t) {
  TriangleMesh out = m;
  for (Vec3& p : out.positions) p = t * p;
  return out;
}

Eigen::Affine3d rotation_about(const Vec3& axis, double angle, const Vec3& c) {
  Eigen::Affine3d r = Eigen::Affine3d::Identity();
  r.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  r.translation() = c - r.linear() * c;
  return r;
}

}  // namespace

TEST_CASE("manipulation hint: a constant-velocity rotation is recovered exactly", "[manipulation_hint]") {
  for (double scale : {1.0, 0.01, 40.0}) {
    INFO("scale " << scale);
    const Vec3 axis(0.3, -0.5, 0.8);
    const Vec3 pivot = scale * Vec3(0.7, -0.2, 0.4);
    const double theta = 0.37;
    SculptDocument doc = lumpy(scale);
    for (int k = 1; k <= 2; ++k) {
      doc.add_frame_copy(4 * k, 4 * (k - 1));
      doc.apply(rotation(axis, theta, pivot));
    }
    doc.add_frame_copy(12, 8);
    const Session& s = doc.session();
    const ManipulationHintResult h = manipulation_hint(s, 3);
    REQUIRE(h.frames_used == 3);
    CHECK(h.suggestion.score == Approx(1.0));  // both increments agree
    REQUIRE(!h.suggestion.manipulations.empty());
    const TriangleMesh& prev = *s.frames[2].current_mesh;
    const TriangleMesh expected = mapped(prev, rotation_about(axis, theta, pivot));
    CHECK(max_vertex_distance(h.initial_shape, expected) <= 1e-9 * diagonal(prev));
    // The rotation part is the same rotation (axis and angle).
    CHECK(h.increment.rotation.norm() == Approx(theta).epsilon(1e-12));
    CHECK(h.increment.rotation.normalized().dot(axis.normalized()) == Approx(1.0).epsilon(1e-12));
    // Accepting the suggestion gives the suggested shape.
    accept(doc, h.suggestion);
    CHECK(max_vertex_distance(doc.mesh(3).to_triangle_mesh(), expected) <= 1e-9 * diagonal(prev));
    CHECK(doc.session().frames[3].manipulations().front()->origin == StrokeOrigin::Hint);
  }
}

TEST_CASE("manipulation hint: frames from the base with absolute poses continue the motion", "[manipulation_hint]") {
  const Vec3 axis(0, 0, 1);
  const double theta = 0.5;
  SculptDocument doc;
  for (int k = 0; k < 3; ++k) {
    doc.add_frame_from_mesh(k, make_icosphere(2));
    doc.apply(across(doc, BrushType::Draw, 0.3, 0.8, {Vec3(1, 0, 0), Vec3(1, 0.2, 0.1)}));
    if (k > 0) doc.apply(rotation(axis, k * theta, Vec3::Zero()));
  }
  const ManipulationHintResult h = manipulation_hint(doc.session(), 2, {/*use_acceleration=*/false});
  CHECK(h.frames_used == 2);
  // Predicting frame 2 from frames 0 and 1: rotation by 2 theta from the base.
  const TriangleMesh& start = *doc.session().frames[2].start_mesh;
  CHECK(h.increment.rotation.z() == Approx(theta).epsilon(1e-12));
  CHECK(h.start_to_suggested.linear().isApprox(Eigen::AngleAxisd(2 * theta, axis).toRotationMatrix(), 1e-12));
  CHECK(max_vertex_distance(h.initial_shape, mapped(start, rotation_about(axis, 2 * theta, Vec3::Zero()))) <=
        1e-9 * diagonal(start));
}

TEST_CASE("manipulation hint: three frames extrapolate a constant acceleration exactly", "[manipulation_hint]") {
  const Vec3 axis(1, 1, 0);
  const Vec3 pivot(0.1, 0.2, -0.3);
  SculptDocument doc = lumpy(1.0);
  // Increments theta, 2 theta, then translations d, 2 d.
  const double theta = 0.2;
  const Vec3 d(0.1, -0.05, 0.2);
  for (int k = 1; k <= 2; ++k) {
    doc.add_frame_copy(k, k - 1);
    doc.apply(rotation(axis, k * theta, pivot));
    doc.apply(translation(k * d));
  }
  doc.add_frame_copy(3, 2);
  const ManipulationHintResult h = manipulation_hint(doc.session(), 3);
  REQUIRE(h.frames_used == 3);
  // Increment 3: rotation 3 theta about the pivot, then translation 3 d.
  const TriangleMesh& prev = *doc.session().frames[2].current_mesh;
  Eigen::Affine3d tr = Eigen::Affine3d::Identity();
  tr.translation() = 3 * d;
  CHECK(max_vertex_distance(h.initial_shape, mapped(prev, tr * rotation_about(axis, 3 * theta, pivot))) <=
        1e-9 * diagonal(prev));
  CHECK(h.increment.rotation.norm() == Approx(3 * theta).epsilon(1e-12));
  CHECK(h.suggestion.score < 1.0);  // the motion is not steady
  // Without acceleration, the last increment repeats.
  const ManipulationHintResult v = manipulation_hint(doc.session(), 3, {false});
  CHECK(v.increment.rotation.norm() == Approx(2 * theta).epsilon(1e-12));
  CHECK(v.frames_used == 2);
}

TEST_CASE("manipulation hint: a steady translation and scale continue", "[manipulation_hint]") {
  SculptDocument doc = lumpy(1.0);
  for (int k = 1; k <= 2; ++k) {
    doc.add_frame_copy(k, k - 1);
    doc.apply(translation(Vec3(0.5, 0, 0.1)));
    doc.apply(scaling(1.1));
  }
  doc.add_frame_copy(3, 2);
  // The user's operations repeat: translate, then scale about the moved centroid.
  const ManipulationHintResult h = manipulation_hint(doc.session(), 3);
  const TriangleMesh& prev = *doc.session().frames[2].current_mesh;
  SculptMesh expected(prev);
  apply_manipulation(expected, translation(Vec3(0.5, 0, 0.1)));
  apply_manipulation(expected, scaling(1.1));
  CHECK(max_vertex_distance(h.initial_shape, expected.to_triangle_mesh()) <= 1e-9 * diagonal(prev));
  CHECK(h.suggestion.manipulations.size() == 2);
  CHECK(std::exp(h.increment.log_scale) == Approx(1.1).epsilon(1e-12));
}

TEST_CASE("manipulation hint: too little history gives no suggestion, bad frames are errors", "[manipulation_hint]") {
  SculptDocument doc = lumpy(1.0);
  doc.add_frame_copy(1, 0);
  CHECK(manipulation_hint(doc.session(), 0).suggestion.empty());
  CHECK(manipulation_hint(doc.session(), 1).suggestion.empty());
  CHECK_THROWS_AS(manipulation_hint(doc.session(), 2), Error);
  CHECK_THROWS_AS(manipulation_hint(doc.session(), -1), Error);
  // Frames that do not move: nothing to suggest.
  doc.add_frame_copy(2, 1);
  CHECK(manipulation_hint(doc.session(), 2).suggestion.empty());
}
