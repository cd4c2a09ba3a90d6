#pragma once
// The pen pressure curve: a tablet's raw pressure value, normalised over its
// axis range, shaped into the [0, 1] pressure a stroke sample carries
// (Sample::pressure, which scales the brush's strength and radius).
//
//   p = clamp((raw - axis.min) / (axis.max - axis.min), 0, 1)
//   pressure = min_pressure + (1 - min_pressure) * p^gamma
//
// Monotone non-decreasing in raw, and always in [min_pressure, 1].
#include <cstdint>

namespace autosculpt::editing {

/// A pressure axis as a device describes it (e.g. XIValuatorClassInfo min / max).
struct PressureAxis {
  int number = -1;   ///< valuator number in the device's events
  double min = 0.0, max = 1.0;
};

/// Normalised raw pressure over the axis range, clamped to [0, 1]. A
/// degenerate axis (max <= min) or a non-finite value gives 1 (full pressure:
/// a device that cannot say is treated as a mouse).
double normalize_pressure(double raw, const PressureAxis& axis);

struct PressureCurve {
  double gamma = 1.0;         ///< > 1 softer, < 1 harder; must be finite and > 0
  double min_pressure = 0.0;  ///< floor so a light touch still sculpts, in [0, 1]

  /// Throws Error when gamma or min_pressure are out of range (or NaN).
  void validate() const;
  /// The shaped pressure of a normalised value in [0, 1] (values outside are
  /// clamped). Throws Error for NaN (a caller decides what a broken device
  /// reading means; TabletInput treats it as "no pressure"). Bad settings
  /// (a UI slider at 0) fall back to gamma 1 and a clamped floor.
  double map(double normalized) const;
};

}  // namespace autosculpt::editing
