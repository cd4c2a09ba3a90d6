// Every header-only header of the library (include/autosculpt/config.h), for
// the header-only consumer test: two translation units include them all, so
// a definition missing AUTOSCULPT_INLINE fails to link (defined twice) and a
// call into a compiled part fails to link (undefined).
#pragma once
#include "autosculpt/core/brush.h"
#include "autosculpt/core/keyframe.h"
#include "autosculpt/core/manipulation.h"
#include "autosculpt/core/session.h"
#include "autosculpt/core/stroke.h"
#include "autosculpt/mesh/closest_point.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/mesh/triangle_mesh.h"
#include "autosculpt/predict/deformation_energy.h"
#include "autosculpt/sculpt/mesh_measures.h"
#include "autosculpt/similarity/local_similarity.h"
#include "autosculpt/similarity/nearest_centroid_matching.h"
#include "autosculpt/similarity/sample_differential.h"
#include "autosculpt/similarity/sample_matching.h"
#include "autosculpt/similarity/similarity_options.h"

// Defined in header_only_b.cpp.
int check_similarity_and_matching();
