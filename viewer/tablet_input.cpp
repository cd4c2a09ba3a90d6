#include "tablet_input.h"

#include <algorithm>
#include <cmath>

namespace autosculpt::viewer {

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
    const double p = a ? editing::normalize_pressure(e.raw_pressure, *a) : e.raw_pressure;
    pressure_ = std::isnan(p) ? 1.0 : curve.map(p);  // a reading that is not a number: full pressure, as before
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
