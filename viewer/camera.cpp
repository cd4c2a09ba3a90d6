#include "camera.h"

#include <algorithm>
#include <cmath>

namespace autosculpt::viewer {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxPitch = 89.9 * kPi / 180.0;
}  // namespace

void Camera::frame(const Box3& box, double aspect) {
  if (box.isEmpty()) return;
  target = box.center();
  const double radius = std::max(0.5 * box.diagonal().norm(), 1e-300);
  scene_size = 2.0 * radius;
  const double half = 0.5 * fov_y;
  const double half_x = std::atan(std::tan(half) * std::max(aspect, 1e-6));
  const double limit = std::min(half, half_x);
  distance = 1.15 * radius / std::sin(limit);
}

void Camera::orbit(double dx, double dy, double pixels_per_turn) {
  yaw -= dx / pixels_per_turn * kPi;
  pitch = std::clamp(pitch + dy / pixels_per_turn * kPi, -kMaxPitch, kMaxPitch);
}

void Camera::pan(double dx, double dy, double viewport_height) {
  const double world_per_pixel = 2.0 * distance * std::tan(0.5 * fov_y) / std::max(viewport_height, 1.0);
  target += (-dx * right() + dy * up()) * world_per_pixel;
}

void Camera::zoom(double steps) {
  distance *= std::pow(0.85, steps);
  distance = std::clamp(distance, 1e-3 * scene_size, 1e3 * scene_size);
}

Vec3 Camera::forward() const {
  // From the eye towards the target.
  return -Vec3(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
}
Vec3 Camera::right() const { return forward().cross(Vec3::UnitZ()).normalized(); }
Vec3 Camera::up() const { return right().cross(forward()); }
Vec3 Camera::eye() const { return target - distance * forward(); }

double Camera::near_plane() const { return std::max(distance - scene_size, 0.0) + 1e-3 * scene_size; }
double Camera::far_plane() const { return distance + 4.0 * scene_size; }

Mat4 Camera::view() const {
  const Vec3 f = forward(), r = right(), u = up(), e = eye();
  Mat4 m = Mat4::Identity();
  m.block<1, 3>(0, 0) = r.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -r.dot(e);
  m(1, 3) = -u.dot(e);
  m(2, 3) = f.dot(e);
  return m;
}

Mat4 Camera::projection(double aspect) const {
  const double n = near_plane(), f = far_plane();
  const double t = 1.0 / std::tan(0.5 * fov_y);
  Mat4 p = Mat4::Zero();
  p(0, 0) = t / std::max(aspect, 1e-6);
  p(1, 1) = t;
  p(2, 2) = -(f + n) / (f - n);
  p(2, 3) = -2.0 * f * n / (f - n);
  p(3, 2) = -1.0;
  return p;
}

bool Camera::project(const Vec3& world, int width, int height, Vec3& screen) const {
  const double aspect = static_cast<double>(width) / std::max(height, 1);
  const Eigen::Vector4d c = projection(aspect) * view() * world.homogeneous();
  if (c.w() <= 0) return false;
  const Vec3 ndc = c.head<3>() / c.w();
  screen = Vec3((ndc.x() * 0.5 + 0.5) * width, (0.5 - ndc.y() * 0.5) * height, ndc.z() * 0.5 + 0.5);
  return true;
}

Ray Camera::ray(double x, double y, int width, int height) const {
  const double aspect = static_cast<double>(width) / std::max(height, 1);
  const double ndc_x = 2.0 * x / std::max(width, 1) - 1.0;
  const double ndc_y = 1.0 - 2.0 * y / std::max(height, 1);
  const double t = std::tan(0.5 * fov_y);
  Ray r;
  r.origin = eye();
  r.direction = (forward() + right() * ndc_x * t * aspect + up() * ndc_y * t).normalized();
  return r;
}

Vec3 Camera::unproject_on_plane(double x, double y, int width, int height, const Vec3& anchor) const {
  const Ray r = ray(x, y, width, height);
  const Vec3 n = forward();
  const double denom = r.direction.dot(n);
  if (std::abs(denom) < 1e-12) return anchor;
  return r.origin + r.direction * ((anchor - r.origin).dot(n) / denom);
}

}  // namespace autosculpt::viewer
