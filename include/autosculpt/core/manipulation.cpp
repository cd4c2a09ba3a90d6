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

AUTOSCULPT_INLINE Manipulation Manipulation::translate(const Vec3& t) {
  Manipulation m;
  m.op = ManipulationOp::Translate;
  m.translation = t;
  return m;
}

AUTOSCULPT_INLINE Manipulation Manipulation::rotate(const Vec3& axis, double angle, std::optional<Vec3> center) {
  Manipulation m;
  m.op = ManipulationOp::Rotate;
  m.axis = axis.normalized();
  m.angle = angle;
  m.center = center;
  return m;
}

AUTOSCULPT_INLINE Manipulation Manipulation::scale(const Vec3& factor, std::optional<Vec3> center) {
  Manipulation m;
  m.op = ManipulationOp::Scale;
  m.factor = factor;
  m.uniform_factor = factor.x() == factor.y() && factor.y() == factor.z();
  m.center = center;
  return m;
}

AUTOSCULPT_INLINE Manipulation Manipulation::scale(double factor, std::optional<Vec3> center) {
  return scale(Vec3::Constant(factor), center);
}

}  // namespace autosculpt
