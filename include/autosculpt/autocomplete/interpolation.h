#pragma once
// Workflow interpolation and extrapolation (the paper's "Workflow
// interpolation", Fig. 8): in-between shapes of two keyframes A and B made by
// replaying interpolated operations with the sculpting engine, so they follow
// topology changes (limbs growing, parts appearing) that vertex blending cannot.
//
// Two workflows, chosen by InterpolationMethod::Auto from how B was made:
//
//  - Workflow (B starts as a copy of A: B = A + B's operations). The in-between
//    at t in [0, 1] is A's shape with every operation of B performed up to
//    fraction t: a stroke up to fraction t of its arc length (a drag limb grows
//    t of its length, a grab moves t of its displacement), a translation by t T,
//    a rotation by t * angle (log / exp), a scale by factor^t. t = 0 is A's
//    shape and t = 1 replays exactly B's operations on A's shape, i.e. B.
//    t > 1 extrapolates: B's workflow repeated in the body's frame (its strokes
//    carried by the motion increment D = P_B P_A^-1, B's own manipulations,
//    applied first as explicit-pivot manipulations; a freeform stroke's j-th
//    repetition also starts j times its own displacement, last sample minus
//    first, further on, where the geometry it pulled went), the last
//    repetition performed up to the fractional part of t - 1. This assumes
//    B's manipulations come before its strokes.
//
//  - Deformation (A and B start from the same shape, B re-brushes A): the
//    predictor (brush_predictor.h, run to convergence) deforms A's strokes
//    onto B's; its optimised transformation of A's samples, rho(p), is split
//    into the similarity G = (s, R, T) that best fits it (Umeyama; the
//    predictor's global alignment with its R and T) and the local remainder
//    q_1(p) = G^-1 rho(p) (the node affines A_i and translations delta_i).
//    The paper's "halved transformations" at t = 1/2 generalise to any t as
//      A_i(t) = (1 - t) I + t A_i,  delta_i(t) = t delta_i,
//      G(t) = (s^t, exp(t log R), t T)  (log / exp, about the samples' centroid),
//    and since the skinning weights of Eq. 4 sum to one, the local part at t
//    is q_t(p) = p + t (q_1(p) - p). The in-between replays A's start shape
//    with A's operations (strokes moved by q_t; A's strokes that B dropped
//    performed up to fraction 1 - t), B's strokes that match nothing in A
//    (brought back by G^-1) performed up to fraction t, then G(t) as a scale,
//    a rotation and a translation. t = 0 replays A's own operations (to
//    rounding); t = 1 is the predictor's reconstruction of B from A's
//    workflow; t > 1 extrapolates the same transformations.
//
// All tolerances are relative (to brush radii or the shape's size): nothing
// depends on the scene's units.
#include <memory>
#include <optional>
#include <vector>

#include "autosculpt/autocomplete/manipulation_hint.h"
#include "autosculpt/core/session.h"
#include "autosculpt/predict/brush_predictor.h"
#include "autosculpt/sculpt/apply_stroke.h"

namespace autosculpt {

enum class InterpolationMethod { Auto, Workflow, Deformation };
std::string_view to_string(InterpolationMethod m);

struct InterpolationOptions {
  InterpolationMethod method = InterpolationMethod::Auto;
  /// Engine settings for the replays (the session's own: the defaults).
  SculptOptions sculpt;
  /// The predictor of the Deformation workflow, run to convergence (offline work).
  BrushPredictorOptions predictor = [] {
    BrushPredictorOptions o;
    o.refine = true;
    return o;
  }();
};

/// One in-between (or extrapolated) shape.
struct InBetween {
  double t = 0.0;
  TriangleMesh mesh;
  std::vector<Operation> operations;  ///< what was replayed on the start shape, origin Interpolation
};

/// `stroke` performed up to fraction t in [0, 1] of its arc length (the cut
/// sample interpolated linearly); a stroke of zero length has its strength
/// scaled by t instead. std::nullopt for t <= 0 or when nothing would remain.
std::optional<Stroke> stroke_prefix(const Stroke& stroke, double t);
/// A stroke as stroke_prefix; a manipulation scaled by t (translation t T,
/// angle t a, factor^t; t > 1 extrapolates). std::nullopt when t <= 0.
std::optional<Operation> partial_operation(const Operation& op, double t);

/// Interpolates frames[pos_a] and frames[pos_b] (pos_a < pos_b). Stateful: the
/// predictor runs once, at construction, and each at() replays.
class WorkflowInterpolator {
public:
  /// Throws Error when a position is not a frame, pos_a >= pos_b, or neither
  /// workflow applies (B is not a copy of A and they share no start shape).
  WorkflowInterpolator(const Session& session, int pos_a, int pos_b, const InterpolationOptions& options = {});
  ~WorkflowInterpolator();
  WorkflowInterpolator(WorkflowInterpolator&&) noexcept;
  WorkflowInterpolator& operator=(WorkflowInterpolator&&) noexcept;

  InterpolationMethod method() const;
  /// The operations for parameter t (finite, >= 0) and the shape they replay on.
  std::vector<Operation> operations(double t) const;
  const TriangleMesh& start_shape(double t) const;
  /// The shape at t: start_shape(t) with operations(t) replayed. Throws Error for t < 0 or not finite.
  InBetween at(double t) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// `count` in-betweens at t = k / (count + 1), k = 1..count.
std::vector<InBetween> interpolate(const Session& session, int pos_a, int pos_b, int count,
                                   const InterpolationOptions& options = {});

/// Linear vertex blending (1 - t) a + t b, the geometric baseline. Throws Error
/// when a and b differ in vertex count or triangles.
TriangleMesh blend_vertices(const TriangleMesh& a, const TriangleMesh& b, double t);
/// Whether a and b have the same vertex count and the same triangles.
bool same_topology(const TriangleMesh& a, const TriangleMesh& b);

}  // namespace autosculpt
