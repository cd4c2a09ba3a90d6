// Tests of viewer/camera.h: framing, projection and its inverse, orbit and
// pan behave as a Blender-like camera should, at any scene scale.
#include "camera.h"

#include <catch2/catch.hpp>

using namespace autosculpt;
using namespace autosculpt::viewer;

namespace {
Box3 box_of(double s, const Vec3& c) { return Box3(c - Vec3(1, 0.5, 0.7) * s, c + Vec3(1, 0.5, 0.7) * s); }
}  // namespace

TEST_CASE("frame: the box is centred and every corner is inside the view", "[camera]") {
  for (double scale : {1e-3, 1.0, 1e3}) {
    Camera cam;
    const Box3 b = box_of(scale, Vec3(2, -1, 3) * scale);
    cam.frame(b, 800.0 / 600.0);
    Vec3 s;
    REQUIRE(cam.project(b.center(), 800, 600, s));
    CHECK(s.x() == Approx(400).margin(1e-6));
    CHECK(s.y() == Approx(300).margin(1e-6));
    for (int k = 0; k < 8; ++k) {
      const Vec3 c = b.corner(static_cast<Box3::CornerType>(k));
      REQUIRE(cam.project(c, 800, 600, s));
      CHECK(s.x() > 0);
      CHECK(s.x() < 800);
      CHECK(s.y() > 0);
      CHECK(s.y() < 600);
      CHECK(s.z() > 0);
      CHECK(s.z() < 1);
    }
  }
}

TEST_CASE("frame is scale-free: a scaled scene projects to the same pixels", "[camera]") {
  Camera a, b;
  a.frame(box_of(1.0, Vec3(0.3, 0.1, 0)), 1.5);
  b.frame(box_of(1000.0, Vec3(300, 100, 0)), 1.5);
  const Vec3 p(0.7, -0.2, 0.4);
  Vec3 sa, sb;
  REQUIRE(a.project(p, 600, 400, sa));
  REQUIRE(b.project(p * 1000.0, 600, 400, sb));
  CHECK(sa.x() == Approx(sb.x()).epsilon(1e-9));
  CHECK(sa.y() == Approx(sb.y()).epsilon(1e-9));
}

TEST_CASE("ray inverts project", "[camera]") {
  Camera cam;
  cam.frame(box_of(2.0, Vec3::Zero()), 1.0);
  cam.orbit(123, -45);
  const Vec3 p(0.4, 0.9, -0.3);
  Vec3 s;
  REQUIRE(cam.project(p, 640, 480, s));
  const Ray r = cam.ray(s.x(), s.y(), 640, 480);
  const Vec3 d = p - r.origin;
  const double off_ray = (d - d.dot(r.direction) * r.direction).norm();
  CHECK(off_ray < 1e-9);
  CHECK(d.dot(r.direction) > 0);
}

TEST_CASE("orbit turns about the target at constant distance and pitch stays short of the pole", "[camera]") {
  Camera cam;
  cam.frame(box_of(1.0, Vec3(1, 2, 3)), 1.0);
  const Vec3 t = cam.target;
  const double d = (cam.eye() - t).norm();
  cam.orbit(300, 0);
  CHECK((cam.eye() - t).norm() == Approx(d));
  cam.orbit(0, 1e6);
  CHECK(cam.pitch < 3.14159265 / 2);
  CHECK(cam.up().z() > 0);
  CHECK((cam.eye() - t).norm() == Approx(d));
}

TEST_CASE("pan moves the picture with the cursor", "[camera]") {
  Camera cam;
  cam.frame(box_of(1.0, Vec3::Zero()), 1.0);
  Vec3 before, after;
  const Vec3 p = cam.target;  // a point in the plane the pan is measured in
  REQUIRE(cam.project(p, 500, 500, before));
  cam.pan(40, -25, 500);
  REQUIRE(cam.project(p, 500, 500, after));
  CHECK(after.x() - before.x() == Approx(40).margin(1e-6));
  CHECK(after.y() - before.y() == Approx(-25).margin(1e-6));
}

TEST_CASE("zoom moves towards the target and stays bounded", "[camera]") {
  Camera cam;
  cam.frame(box_of(1.0, Vec3::Zero()), 1.0);
  const double d = cam.distance;
  cam.zoom(2);
  CHECK(cam.distance == Approx(d * 0.85 * 0.85));
  cam.zoom(1e4);
  CHECK(cam.distance > 0);
  CHECK(cam.near_plane() > 0);
}

TEST_CASE("unproject_on_plane returns a point under the pixel on the view plane through the anchor", "[camera]") {
  Camera cam;
  cam.frame(box_of(1.0, Vec3::Zero()), 1.0);
  const Vec3 anchor(0.2, 0.1, 0.3);
  const Vec3 q = cam.unproject_on_plane(100, 200, 400, 400, anchor);
  CHECK((q - anchor).dot(cam.forward()) == Approx(0).margin(1e-12));
  Vec3 s;
  REQUIRE(cam.project(q, 400, 400, s));
  CHECK(s.x() == Approx(100).margin(1e-6));
  CHECK(s.y() == Approx(200).margin(1e-6));
}
