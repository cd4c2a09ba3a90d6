#pragma once
// Manipulation hint (the paper's "Manipulation hint", Fig. 5): for a new
// frame, extrapolate the manipulations (translation, rotation, scale) of the
// recent frames and suggest the frame's initial shape.
//
// The frames' own manipulations are extrapolated parameter by parameter when
// they line up (the same operation types in the same order; a frame without
// manipulations counts as the identity): translations and pivots linearly,
// rotations through their rotation vectors axis * angle (the log map; exp
// back), scales through log factors. A frame that starts as a copy of the one
// before holds the motion's increment: constant velocity repeats the last
// one, m_k, and with three frames constant acceleration gives 2 m_k - m_(k-1).
// A frame that starts afresh (base shape, explicit mesh) holds the whole pose:
// 2 p_k - p_(k-1), or with three frames 3 p_k - 3 p_(k-1) + p_(k-2). So a user
// who rotates by the same angle every frame, about a fixed pivot or about the
// moving centroid, gets that rotation back exactly.
//
// When the operations do not line up, the frames' composed poses are used:
// the pose P_k is the composed map of frame k's manipulations after the pose
// of the frame its start copies; the increment D_k = P_k P_(k-1)^-1 is written
// as a similarity about the last frame's centroid c,
//   D(x) = s R (x - c) + c + t,  parameters (log s, log R, t),
// repeated (constant velocity) or extrapolated linearly (acceleration), and
// the suggestion is that map as a scale, a rotation (Eigen::AngleAxis) and a
// translation. Non-uniform scale goes through its geometric mean there.
#include <vector>

#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/core/session.h"
#include "autosculpt/mesh/triangle_mesh.h"

namespace autosculpt {

/// A similarity x -> exp(log_scale) exp([rotation]) (x - pivot) + pivot + translation.
struct SimilarityMotion {
  double log_scale = 0.0;
  Vec3 rotation = Vec3::Zero();     ///< axis * angle (radians)
  Vec3 translation = Vec3::Zero();  ///< scene units: where the pivot goes, minus the pivot
  Vec3 pivot = Vec3::Zero();

  Eigen::Affine3d transform() const;
  /// The nearest similarity to `map` (polar decomposition of its linear part), about `pivot`.
  static SimilarityMotion from_transform(const Eigen::Affine3d& map, const Vec3& pivot);
  bool is_identity(double length_scale) const;
};

struct ManipulationHintOptions {
  /// Use constant acceleration when three earlier frames allow (else constant velocity).
  bool use_acceleration = true;
};

struct ManipulationHintResult {
  Suggestion suggestion;                                  ///< tool ManipulationHint, manipulations only
  SimilarityMotion increment;                             ///< the suggested motion from the previous frame's pose
  Eigen::Affine3d start_to_suggested = Eigen::Affine3d::Identity();  ///< the suggested map of the frame's start shape
  TriangleMesh initial_shape;                             ///< the start shape with the suggestion applied
  int frames_used = 0;                                    ///< earlier frames the extrapolation used (0, 2 or 3)
};

/// The pose of frames[pos] (see above). Needs resolved start meshes.
Eigen::Affine3d frame_pose(const Session& session, int pos);

/// Extrapolates the next increment from the poses of the last two or three
/// frames (oldest first), about `pivot`. Fewer than two poses give the identity.
SimilarityMotion extrapolate_motion(const std::vector<Eigen::Affine3d>& poses, const Vec3& pivot,
                                    const ManipulationHintOptions& options = {});

/// Manipulations (scale, rotate about `pivot`, translate, each with an explicit
/// center) that realise `map` on a shape; parts that are the identity (relative
/// to `length_scale`) are left out.
std::vector<Manipulation> manipulations_for(const Eigen::Affine3d& map, const Vec3& pivot, double length_scale);

/// The manipulation hint for frames[pos] (a new frame, usually a copy of the
/// frame before it): the extrapolated motion of the frames before it, as
/// manipulations to apply to its start shape. Empty suggestion when fewer than
/// two frames precede it or nothing moves. Throws Error when pos is not a frame.
ManipulationHintResult manipulation_hint(const Session& session, int pos,
                                         const ManipulationHintOptions& options = {});

}  // namespace autosculpt
