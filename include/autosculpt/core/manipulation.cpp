#include "autosculpt/core/manipulation.h"

namespace autosculpt {

AUTOSCULPT_INLINE std::string_view to_string(ManipulationOp op) {
  switch (op) {
    case ManipulationOp::Translate: return "translate";
    case ManipulationOp::Rotate: return "rotate";
    case ManipulationOp::Scale: return "scale";
  }
  return "translate";
}

AUTOSCULPT_INLINE std::optional<ManipulationOp> parse_manipulation_op(std::string_view s) {
  if (s == "translate") return ManipulationOp::Translate;
  if (s == "rotate") return ManipulationOp::Rotate;
  if (s == "scale") return ManipulationOp::Scale;
  return std::nullopt;
}

AUTOSCULPT_INLINE Eigen::Affine3d Manipulation::transform(const Vec3& centroid) const {
  const Vec3 pivot = center ? *center : centroid;
  Eigen::Affine3d m = Eigen::Affine3d::Identity();
  switch (op) {
    case ManipulationOp::Translate:
      m.translation() = translation;
      break;
    case ManipulationOp::Rotate: {
      const double n = axis.norm();
      const Vec3 a = n > 0 ? Vec3(axis / n) : Vec3::UnitZ();
      const Mat3 r = Eigen::AngleAxisd(angle, a).toRotationMatrix();
      m.linear() = r;
      m.translation() = pivot - r * pivot;
      break;
    }
    case ManipulationOp::Scale: {
      const Mat3 s = factor.asDiagonal();
      m.linear() = s;
      m.translation() = pivot - s * pivot;
      break;
    }
  }
  return m;
}

}  // namespace autosculpt
