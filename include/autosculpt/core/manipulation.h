#pragma once
// Manipulation: translate, rotate or scale a frame's whole shape, recorded as an
// operation like a stroke.
#include "autosculpt/config.h"
#include <optional>
#include <string_view>

#include "autosculpt/core/brush.h"
#include "autosculpt/core/stroke.h"
#include "autosculpt/core/types.h"

namespace autosculpt {

enum class ManipulationOp : std::uint8_t { Translate, Rotate, Scale };
std::string_view to_string(ManipulationOp op);
std::optional<ManipulationOp> parse_manipulation_op(std::string_view s);

struct Manipulation {
  StrokeId id = 0;  ///< unique across the session (shares the id space of strokes)
  ManipulationOp op = ManipulationOp::Translate;
  Vec3 translation = Vec3::Zero();  ///< translate
  Vec3 axis = Vec3::UnitZ();        ///< rotate: unit axis
  double angle = 0.0;               ///< rotate: radians, right-handed about axis
  Vec3 factor = Vec3::Ones();       ///< scale: per-axis factors, each > 0
  bool uniform_factor = true;       ///< scale: the file gave one number
  std::optional<Vec3> center;       ///< pivot of rotate/scale; absent: the shape's centroid
  StrokeOrigin origin = StrokeOrigin::Manual;

  /// The affine map x -> M x this manipulation applies, with `centroid` used as
  /// the pivot when `center` is absent.
  Eigen::Affine3d transform(const Vec3& centroid) const;
};

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/core/manipulation.cpp"
#endif
