#pragma once
// Small constructed frames for the similarity tests.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "autosculpt/core/frame_index.h"
#include "autosculpt/core/keyframe.h"
#include "autosculpt/similarity/synthetic.h"

namespace autosculpt::test {

/// A stroke with samples f(0), f(1), ..., f(n-1), normal +z, radius `radius`,
/// pressure 0.8 (stroke and samples).
inline Stroke make_stroke(StrokeId id, int n, const std::function<Vec3(int)>& f, double radius = 1.0,
                          BrushType brush = BrushType::Draw) {
  Stroke s;
  s.id = id;
  s.brush = brush;
  s.mode = default_mode(brush);
  s.radius = radius;
  for (int i = 0; i < n; ++i) {
    Sample x;
    x.p = f(i);
    x.n = Vec3::UnitZ();
    x.radius = radius;
    x.pressure = 0.8;
    x.brush = brush;
    s.samples.push_back(x);
  }
  return s;
}

/// A straight stroke of n samples from `start`, one radius (1) apart along `dir`.
inline Stroke line(StrokeId id, int n, const Vec3& start, const Vec3& dir = Vec3::UnitX(),
                   BrushType brush = BrushType::Draw) {
  const Vec3 d = dir.normalized();
  return make_stroke(id, n, [&](int i) { return Vec3(start + i * d); }, 1.0, brush);
}

/// A circular arc in the z = 0 plane: n samples one radius (1) apart, of
/// curvature radius `rc` around `centre`, starting at angle a0, counter-clockwise.
inline Stroke arc(StrokeId id, int n, const Vec3& centre, double rc, double a0, BrushType brush = BrushType::Draw) {
  return make_stroke(id, n, [&](int i) {
    const double a = a0 + i / rc;
    return Vec3(centre + rc * Vec3(std::cos(a), std::sin(a), 0.0));
  }, 1.0, brush);
}

inline Keyframe frame_of(const std::vector<Stroke>& strokes, int index = 0) {
  Keyframe f;
  f.index = index;
  for (const Stroke& s : strokes) f.operations.emplace_back(s);
  synthetic::reindex(f);
  return f;
}

/// The strokes of `f` in a new order: order[k] is the old position of the k-th stroke.
inline Keyframe reorder(const Keyframe& f, const std::vector<int>& order) {
  const std::vector<const Stroke*> s = f.strokes();
  std::vector<Stroke> out;
  for (int k : order) out.push_back(*s[static_cast<std::size_t>(k)]);
  return frame_of(out, f.index);
}

inline Keyframe transformed(const Keyframe& f, const Eigen::Affine3d& t) {
  std::vector<Stroke> out;
  for (const Stroke* s : f.strokes()) {
    out.push_back(*s);
    transform_stroke(out.back(), t);
  }
  return frame_of(out, f.index);
}

/// A rigid motion followed by a uniform scale.
inline Eigen::Affine3d rigid_and_scale(double scale) {
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  t.prescale(scale);
  t.prerotate(Eigen::AngleAxisd(1.1, Vec3(0.2, -0.7, 0.4).normalized()));
  t.pretranslate(Vec3(12.0, -3.5, 40.0));
  return t;
}

}  // namespace autosculpt::test

namespace Catch {
template <>
struct StringMaker<autosculpt::SampleRef> {
  static std::string convert(const autosculpt::SampleRef& r) {
    return "{" + std::to_string(r.stroke) + ", " + std::to_string(r.sample) + "}";
  }
};
}  // namespace Catch
