#include <catch2/catch.hpp>

#include "autosculpt/core/manipulation.h"

using namespace autosculpt;

TEST_CASE("rotate keeps its pivot fixed and rotates right-handed", "[core][manipulation]") {
  Manipulation m;
  m.op = ManipulationOp::Rotate;
  m.axis = Vec3(0, 0, 2);  // not unit: transform() normalises
  m.angle = M_PI / 2;
  m.center = Vec3(1, 0, 0);
  const auto t = m.transform(Vec3(5, 5, 5));
  CHECK((t * Vec3(1, 0, 0) - Vec3(1, 0, 0)).norm() < 1e-12);
  CHECK((t * Vec3(2, 0, 0) - Vec3(1, 1, 0)).norm() < 1e-12);
}

TEST_CASE("scale uses the centroid when no center is given", "[core][manipulation]") {
  Manipulation m;
  m.op = ManipulationOp::Scale;
  m.factor = Vec3(2, 3, 4);
  const Vec3 c(1, 1, 1);
  const auto t = m.transform(c);
  CHECK((t * c - c).norm() < 1e-12);
  CHECK((t * Vec3(2, 2, 2) - Vec3(3, 4, 5)).norm() < 1e-12);
}

TEST_CASE("translate ignores the pivot", "[core][manipulation]") {
  Manipulation m;
  m.op = ManipulationOp::Translate;
  m.translation = Vec3(1, -2, 3);
  m.center = Vec3(9, 9, 9);
  CHECK((m.transform(Vec3::Zero()) * Vec3(1, 1, 1) - Vec3(2, -1, 4)).norm() < 1e-12);
  CHECK(parse_manipulation_op(to_string(ManipulationOp::Scale)) == ManipulationOp::Scale);
  CHECK_FALSE(parse_manipulation_op("shear").has_value());
}

TEST_CASE("Manipulation's constructors give the maps they name", "[core][manipulation]") {
  const Vec3 c(1, 2, 3), x(0.5, -1, 2);
  CHECK(Manipulation::translate(Vec3(1, 0, 0)).transform(c) * x == x + Vec3(1, 0, 0));
  const Manipulation r = Manipulation::rotate(Vec3(0, 0, 2), M_PI / 2, Vec3::Zero());
  CHECK(r.axis.norm() == Approx(1.0));
  CHECK((r.transform(c) * Vec3(1, 0, 0)).isApprox(Vec3(0, 1, 0)));
  // Without a center the pivot is the centroid passed to transform().
  const Manipulation s = Manipulation::scale(2.0);
  CHECK(s.uniform_factor);
  CHECK((s.transform(c) * c).isApprox(c));
  CHECK((s.transform(c) * (c + Vec3(1, 0, 0))).isApprox(c + Vec3(2, 0, 0)));
  const Manipulation a = Manipulation::scale(Vec3(1, 2, 3), Vec3::Zero());
  CHECK_FALSE(a.uniform_factor);
  CHECK((a.transform(c) * Vec3(1, 1, 1)).isApprox(Vec3(1, 2, 3)));
}
