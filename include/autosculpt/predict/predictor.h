#pragma once
// Brush prediction across frames: suggest the strokes still missing from a
// frame, as deformed copies of the strokes of the frame before it.
//
// Methods (PredictOptions::method):
//  - "semi-causal" (default): the paper's method (brush_predictor.h): the
//    semi-causal global similarity for the correspondences, the deformation
//    graph and the energy of Eq. 2-12 for the prediction.
//  - "causal": the same optimiser with the causal neighbourhood of the 2015
//    hand-drawn animation paper, for comparison (the paper's Fig. 14).
//  - "identity": a baseline, not the paper's method. Each source-frame stroke
//    that no current stroke overlaps is copied as it is, moved only by the
//    manipulations already performed in the current frame. A current stroke
//    overlaps a source stroke of the same brush when at least half of the
//    samples of one lie within the larger of the two radii of the other's
//    polyline; it is then reported in `matches`.
#include <string>
#include <vector>

#include "autosculpt/core/hints.h"
#include "autosculpt/core/session.h"

namespace autosculpt {

struct PredictOptions {
  std::string method = "semi-causal";
  /// Run the optimisation to convergence instead of the capped interactive budget.
  bool refine = false;
  /// Use the interactive budget (BrushPredictorOptions' defaults: a coarse
  /// graph, a few iterations) instead of the one-shot one; what a viewer
  /// recomputing after every stroke uses.
  bool interactive = false;
};

/// The names `method` accepts, in the order `autosculpt predict --help` lists them.
std::vector<std::string> prediction_methods();

/// Predicts the strokes still missing from the frame with timeline index
/// `frame`, from the frame just before it on the timeline. Throws Error when
/// the frame is not in the session, has no earlier frame, or the method is unknown.
/// Hints::elapsed_ms is the wall time of the prediction itself.
Hints predict(const Session& session, int frame, const PredictOptions& options = {});

/// The composed affine map of the manipulations of `frame` (pivots defaulting
/// to the centroid of the shape at the time of each manipulation, starting
/// from the frame's start mesh).
Eigen::Affine3d frame_manipulation_transform(const Keyframe& frame);

}  // namespace autosculpt
