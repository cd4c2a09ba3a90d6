#include "tablet_input.h"

#include <algorithm>
#include <cmath>

namespace autosculpt::viewer {

bool valuator_value(const unsigned char* mask, int mask_len, const double* values, int number, double& out) {
  if (!mask || !values || number < 0 || number >= 8 * mask_len) return false;
  if (!(mask[number >> 3] & (1u << (number & 7)))) return false;
  int k = 0;  // values are packed: count the set bits below `number`
  for (int i = 0; i < number; ++i)
    if (mask[i >> 3] & (1u << (i & 7))) ++k;
  out = values[k];
  return true;
}

double PressureCurve::map(double p) const {
  if (!std::isfinite(p)) return 1.0;
  p = std::clamp(p, 0.0, 1.0);
  const double g = (std::isfinite(gamma) && gamma > 0) ? gamma : 1.0;
  const double lo = std::clamp(min_pressure, 0.0, 1.0);
  return std::clamp(lo + (1.0 - lo) * std::pow(p, g), 0.0, 1.0);
}

double normalize_pressure(double raw, const PressureAxis& axis) {
  if (!std::isfinite(raw)) return 1.0;
  const double span = axis.max - axis.min;
  if (!(span > 0) || !std::isfinite(span)) return 1.0;
  return std::clamp((raw - axis.min) / span, 0.0, 1.0);
}

void TabletInput::set_axis(int device, const PressureAxis& a) {
  for (auto& [d, ax] : axes_)
    if (d == device) { ax = a; return; }
  axes_.emplace_back(device, a);
}

const PressureAxis* TabletInput::axis(int device) const {
  for (const auto& [d, ax] : axes_)
    if (d == device) return &ax;
  return nullptr;
}

void TabletInput::on_pen_event(const PenEvent& e) {
  ++events_;
  pen_active_ = true;
  x_ = e.x;
  y_ = e.y;
  if (e.kind == PenEvent::Kind::Down) tip_down_ = true;
  if (e.has_pressure) {
    const PressureAxis* a = axis(e.device);
    pressure_ = curve.map(a ? normalize_pressure(e.raw_pressure, *a) : std::clamp(e.raw_pressure, 0.0, 1.0));
  }
  if (e.kind == PenEvent::Kind::Up) {
    tip_down_ = false;
    pressure_ = 0.0;
  }
}

void TabletInput::on_mouse_move(double x, double y) {
  // A pen also moves the core pointer: the same place means it is still the pen.
  if (pen_active_ && std::abs(x - x_) < 2.0 && std::abs(y - y_) < 2.0) return;
  pen_active_ = false;
  tip_down_ = false;
  pressure_ = 1.0;
}

}  // namespace autosculpt::viewer
