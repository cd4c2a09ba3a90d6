#pragma once
// A baseline for stroke-level matching (not the paper's method): each stroke
// of F(k) corresponds to the stroke of F(k-1), of the same brush type, whose
// centroid is nearest its own, in scene coordinates, with no alignment.
#include "autosculpt/config.h"
#include <vector>

#include "autosculpt/core/stroke.h"
#include "autosculpt/similarity/sample_matching.h"

namespace autosculpt {

/// One primary correspondence per current stroke that has a same-brush source
/// stroke (share, coverage and quality are 1, score is 1 / (1 + d / r) for
/// centroid distance d and the current stroke's radius r). Strokes without a
/// finite sample are skipped.
std::vector<StrokeCorrespondence> nearest_centroid_matching(const std::vector<const Stroke*>& source,
                                                            const std::vector<const Stroke*>& current);

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/similarity/nearest_centroid_matching.cpp"
#endif
