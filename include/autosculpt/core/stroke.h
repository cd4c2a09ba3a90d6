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

  /// The brush radius at sample x (one of this stroke's): its own when it
  /// gives one (> 0), else the stroke's.
  double sample_radius(const Sample& x) const { return x.radius > 0 ? x.radius : radius; }
  /// Total polyline length through the sample positions.
  double arc_length() const;
  /// Mean of the sample positions (zero for no samples).
  Vec3 centroid() const;
};

/// The sample a fraction t of the way from a to b: position a.p + t (b.p - a.p)
/// (extrapolated for t outside [0, 1]); radius, pressure, normal (renormalised,
/// a's when the blend vanishes), A and delta blended with t clamped to [0, 1];
/// brush, frame, stroke and index are a's.
Sample lerp_sample(const Sample& a, const Sample& b, double t);

/// Maps a stroke by an affine map: positions by `map`, normals by its inverse
/// transpose (renormalised; kept when that vanishes), the stroke's and the
/// samples' radii by the cube root of |det|. A singular map (no normal map)
/// leaves the normals as they are.
void transform_stroke(Stroke& s, const Eigen::Affine3d& map);
/// The same, on a copy.
Stroke transformed_stroke(const Stroke& s, const Eigen::Affine3d& map);

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/core/stroke.cpp"
#endif
