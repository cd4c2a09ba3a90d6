#pragma once
// Putting suggested strokes on a frame's surface (internal to the autocomplete
// tools): surface strokes lie on the mesh, freeform strokes start on it.
#include <vector>

#include "autosculpt/core/stroke.h"
#include "autosculpt/mesh/closest_point.h"

namespace autosculpt::detail {

/// Moves `stroke` onto `surface`: every sample of a surface stroke to its
/// closest surface point (normal: the surface's there); a freeform stroke
/// shifted as a whole so that its first sample lies on the surface. Returns
/// the mean distance moved divided by the stroke's radius (0 when `surface` is
/// null or empty: nothing moved).
double place_on_surface(Stroke& stroke, const SurfaceQuery* surface);

/// A confidence in [0, 1] that falls as strokes had to move farther (in brush
/// radii) to reach the surface: exp(-moved^2).
double placement_confidence(double moved_in_radii);

/// Whether `stroke` repeats one of `existing`: a stroke of the same brush
/// that at least half of its samples lie within the larger of the two radii
/// of (a suggestion of what is already there is no suggestion).
bool overlaps_existing(const Stroke& stroke, const std::vector<const Stroke*>& existing);

}  // namespace autosculpt::detail
