#include "autosculpt/editing/pressure_curve.h"

#include <algorithm>
#include <cmath>

#include "autosculpt/core/error.h"

namespace autosculpt::editing {

double normalize_pressure(double raw, const PressureAxis& axis) {
  if (!std::isfinite(raw)) return 1.0;
  const double span = axis.max - axis.min;
  if (!(span > 0) || !std::isfinite(span)) return 1.0;
  return std::clamp((raw - axis.min) / span, 0.0, 1.0);
}

void PressureCurve::validate() const {
  if (!(std::isfinite(gamma) && gamma > 0)) throw Error("pressure curve: gamma must be finite and > 0");
  if (!(min_pressure >= 0 && min_pressure <= 1)) throw Error("pressure curve: min_pressure must be in [0, 1]");
}

double PressureCurve::map(double p) const {
  if (std::isnan(p)) throw Error("pressure curve: the pressure is NaN");
  p = std::clamp(p, 0.0, 1.0);
  const double g = (std::isfinite(gamma) && gamma > 0) ? gamma : 1.0;
  const double lo = std::isfinite(min_pressure) ? std::clamp(min_pressure, 0.0, 1.0) : 0.0;
  return std::clamp(lo + (1.0 - lo) * std::pow(p, g), 0.0, 1.0);
}

}  // namespace autosculpt::editing
