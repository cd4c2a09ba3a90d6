#pragma once
// Hints: what a predictor suggests for a frame: the hints file of
// autosculpt/session-format.md (installed beside these headers; docs/ in the source tree).
#include <string>
#include <vector>

#include "autosculpt/core/stroke.h"

namespace autosculpt {

/// A predicted stroke: a deformed copy of source-frame stroke `source`.
struct StrokeHint {
  StrokeId source = 0;
  BrushType brush = BrushType::Draw;
  StrokeMode mode = StrokeMode::Surface;
  double radius = 0.0;
  double strength = 0.5;    ///< extension: the source stroke's strength
  double confidence = 0.0;  ///< in [0, 1]
  std::vector<Sample> samples;
};

/// A stroke already in the frame and the source-frame stroke it was matched to.
struct StrokeMatch {
  StrokeId stroke = 0;
  StrokeId source = 0;
  double score = 0.0;  ///< in [0, 1]
};

struct Hints {
  int frame = 0;         ///< timeline index of the frame the hints are for
  int source_frame = 0;  ///< timeline index of the frame the strokes came from
  std::string method;    ///< e.g. "identity", "semi-causal"
  std::vector<StrokeHint> hints;
  std::vector<StrokeMatch> matches;
  double elapsed_ms = 0.0;  ///< the prediction's own wall time
};

}  // namespace autosculpt
