#pragma once
// The sample differential u-hat(s_a, s_b) of Eq. 13 and the local frame of s_b
// it is measured in.
//
// u-hat(s_a, s_b) = (omega_p p-hat, omega_a a-hat, omega_t t-hat, omega_m m-hat),
// all w.r.t. s_b (s_a is a neighbour of s_b in the same frame):
//   p-hat (3)  the offset p(s_a) - p(s_b) in the local frame of s_b (stroke
//              tangent, surface normal, their cross product), divided by the
//              brush radius of s_b. The frame makes it invariant to rigid
//              motion; the radius makes it invariant to a uniform scale of the
//              scene and, unlike the sample spacing, to resampling a stroke.
//   a-hat (5)  (radius(s_a) - radius(s_b)) / radius(s_b), pressure(s_a) -
//              pressure(s_b), and n(s_a) - n(s_b) in the local frame of s_b.
//              n(s) only holds samples of s's brush type, so the brush-type
//              difference is always zero and is left out.
//   t-hat (1)  index(s_a) - index(s_b) along the stroke for the same stroke,
//              1 for other strokes; with omega_t = 10 for the same stroke and 0
//              otherwise (the paper's values) neighbours on the same stroke
//              only pair with same-stroke neighbours at the same offset ("to
//              observe the brush stroke topology").
//   m-hat (2)  |A(s_a) - A(s_b)|_F and |delta(s_a) - delta(s_b)| / radius(s_b):
//              rotation-invariant magnitudes of the difference of the local
//              deformations m(s) = (A, delta) (Eq. 2); zero for undeformed samples.
#include "autosculpt/config.h"
#include <Eigen/Core>
#include <vector>

#include "autosculpt/core/sample.h"
#include "autosculpt/similarity/similarity_options.h"

namespace autosculpt {

/// The frame p-hat and the normal difference are expressed in.
struct LocalFrame {
  /// Columns: unit tangent e_t (brushing direction), unit normal e_n (the
  /// sample normal made orthogonal to e_t), e_b = e_t x e_n. Orthonormal.
  Mat3 axes = Mat3::Identity();
  /// The length p-hat is measured in (> 0, scene units): the brush radius of s_b.
  double scale = 1.0;
};

/// Tangent of sample i of the polyline `positions` in brushing direction:
/// p[i+1] - p[i-1] (one-sided at the ends), skipping coincident points.
/// Unnormalised; zero when the polyline has fewer than two distinct points.
Vec3 stroke_tangent(const std::vector<Vec3>& positions, int i);

/// The local frame for tangent `tangent` and normal `normal` (any lengths):
/// e_t = the tangent, e_n = the normal made orthogonal to it. When the tangent
/// is zero (one-sample strokes) `fallback_tangent` (e.g. the direction to the
/// nearest neighbour) projected on the normal's plane is used, the normal kept
/// exact; when that is zero or parallel to the normal too, a fixed direction.
/// A zero or non-finite normal is replaced by one perpendicular to the tangent.
/// `scale` must be > 0 (non-finite or <= 0 gives 1).
LocalFrame make_local_frame(const Vec3& tangent, const Vec3& normal, double scale,
                            const Vec3& fallback_tangent = Vec3::Zero());

/// The brush radius used as the scale of s: s.radius when finite and > 0,
/// otherwise `stroke_radius` when finite and > 0, otherwise `fallback` (> 0).
double sample_scale(const Sample& s, double stroke_radius, double fallback);

/// Number of components of u-hat: p-hat 3, a-hat 5, t-hat 1, m-hat 2.
inline constexpr int kDifferentialSize = 11;
using Differential = Eigen::Matrix<double, kDifferentialSize, 1>;

/// u-hat(s_a, s_b) (Eq. 13), weighted. `frame_b` is the local frame of s_b
/// (its scale is s_b's radius); `same_stroke` tells whether s_a and s_b are
/// on the same stroke; t-hat uses a.index - b.index. Inputs must be finite.
Differential sample_differential(const Sample& a, const Sample& b, const LocalFrame& frame_b,
                                 bool same_stroke, const SimilarityOptions& options);

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/similarity/sample_differential.cpp"
#endif
