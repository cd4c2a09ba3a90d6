#pragma once
// Distances between two shapes, for comparing in-betweens with keyframes and
// with vertex blending whatever their topology.
#include <vector>

#include "autosculpt/core/stroke.h"
#include "autosculpt/mesh/triangle_mesh.h"

namespace autosculpt {

struct ShapeDistance {
  double mean = 0.0;  ///< mean over both vertex sets of the distance to the other surface (scene units)
  double max = 0.0;   ///< largest such distance (vertex-to-surface Hausdorff distance)
  double diagonal = 0.0;  ///< bounding-box diagonal of the union, to make the two relative
};

/// Symmetric vertex-to-surface distance between meshes a and b (exact closest
/// points, through SurfaceQuery). Both must be non-empty.
ShapeDistance shape_distance(const TriangleMesh& a, const TriangleMesh& b);

/// Mean distance between two stroke paths, both resampled at 16 points evenly
/// by arc length (their finite samples), point k to point k; with
/// `either_way`, the smaller of that and of b taken the other way round (a
/// surface stroke brushed backwards). How far a hint is from the stroke it
/// suggests. Infinity when either path has no finite sample.
double path_distance(const std::vector<Sample>& a, const std::vector<Sample>& b, bool either_way = false);

/// The 16 points path_distance compares: the finite sample positions
/// resampled evenly by arc length (empty when none is finite). For comparing
/// one path with many others (resample once).
std::vector<Vec3> resampled_path(const std::vector<Sample>& samples);
/// path_distance on two resampled_path results (the same points a rigid
/// motion or a reflection of the samples would give moved alike); infinity
/// when either is empty or their sizes differ.
double resampled_path_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b, bool either_way = false);

}  // namespace autosculpt
