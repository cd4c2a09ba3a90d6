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
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "autosculpt/core/hints.h"
#include "autosculpt/core/session.h"
#include "autosculpt/predict/brush_predictor.h"

namespace autosculpt {

/// The prediction methods (see the top of this header).
enum class PredictMethod : std::uint8_t { SemiCausal, Causal, Identity };

/// The spec's name of a method ("semi-causal", "causal", "identity"): the name
/// `autosculpt predict --method` takes and the hints file's "method" records.
std::string_view to_string(PredictMethod m);
/// Parses a method's name; std::nullopt for anything else (case-sensitive).
std::optional<PredictMethod> parse_prediction_method(std::string_view s);

struct PredictOptions {
  PredictMethod method = PredictMethod::SemiCausal;
  /// The paper's weight schedule (halve after a flat step) to convergence
  /// instead of the per-step schedule every update uses (BrushPredictorOptions::refine).
  bool refine = false;
  /// BrushPredictorOptions::Registration::analogous_change (on by default;
  /// off to measure what it adds).
  bool analogous_change = true;
  /// The solver's dense factorisation (DeformationSolveOptions::dense_kernel):
  /// Auto uses the AVX2 + FMA build where the processor has it; Portable gives
  /// bitwise the same hints on every x86-64 processor.
  DenseKernel dense_kernel = DenseKernel::Auto;
};

/// The BrushPredictor options predict() runs for `options` (method Causal or
/// SemiCausal; Identity is no BrushPredictor method and maps as SemiCausal),
/// for callers keeping a predictor warm with the same budget.
BrushPredictorOptions brush_predictor_options(const PredictOptions& options);

/// The names parse_prediction_method accepts, in the order `autosculpt predict --help` lists them.
std::vector<std::string> prediction_methods();

/// Predicts the strokes still missing from the frame with timeline index
/// `frame`, from the frame just before it on the timeline. Throws Error when
/// the frame is not in the session or has no earlier frame.
/// Hints::elapsed_ms is the wall time of the prediction itself.
Hints predict(const Session& session, int frame, const PredictOptions& options = {});

/// The source frame as the predictor should see it for `target`. The
/// predictor carries F(k-1)'s strokes by F(k)'s manipulations, which is right
/// when F(k) starts as a copy of F(k-1) (its manipulations are the motion
/// since). A frame that starts afresh (base shape, explicit mesh) holds its
/// whole pose in its manipulations, so F(k-1) is given in its own body frame:
/// its strokes (positions, normals by the inverse transpose, radii by the cube
/// root of |det|) and current mesh mapped by the inverse of its manipulations'
/// composed map (its manipulations are assumed to come before its strokes).
/// Otherwise `source` unchanged. predict() applies it.
Keyframe source_as_seen_by(const Keyframe& source, const Keyframe& target);

/// The composed affine map of the manipulations of `frame` (pivots defaulting
/// to the centroid of the shape at the time of each manipulation, starting
/// from the frame's start mesh).
Eigen::Affine3d frame_manipulation_transform(const Keyframe& frame);

}  // namespace autosculpt
