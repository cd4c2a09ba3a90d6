#pragma once
// Stroke: an ordered list of samples brushed with one brush.
#include "autosculpt/config.h"
#include <cstdint>
#include <vector>

#include "autosculpt/core/brush.h"
#include "autosculpt/core/sample.h"

namespace autosculpt {

using StrokeId = std::int64_t;

struct Stroke {
  StrokeId id = 0;  ///< stable, unique across the whole session
  BrushType brush = BrushType::Draw;
  StrokeMode mode = StrokeMode::Surface;
  double radius = 0.0;    ///< > 0, scene units; a sample may override it
  double strength = 0.5;  ///< in [0, 1]
  StrokeOrigin origin = StrokeOrigin::Manual;
  std::vector<Sample> samples;  ///< at least one, in brushing order

  // Whether the file gave these optional fields (see Sample::has_normal).
  bool has_strength = true;
  bool has_origin = true;

  /// Total polyline length through the sample positions.
  double arc_length() const;
  /// Mean of the sample positions (zero for no samples).
  Vec3 centroid() const;
};

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/core/stroke.cpp"
#endif
