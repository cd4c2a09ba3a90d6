#pragma once
// Pen input, the part without a window system: pen events as a tablet
// reports them (raw values), and the state a stroke reads its sample
// pressure from, shaped by the library's pressure curve
// (autosculpt/editing/pressure_curve.h).
//
// A PressureSource (pressure_source.h; the XInput2 one is examples/tablet/)
// and the script player's recorded pen events (script_player.h, `pen` lines)
// both call TabletInput::on_pen_event, so recorded events go through the same
// code path as a real tablet. Without a pen, or once the mouse moves on its
// own, pressure is 1.
#include <cstdint>
#include <utility>
#include <vector>

#include "autosculpt/editing/pressure_curve.h"

namespace autosculpt::viewer {

using editing::PressureAxis;
using editing::PressureCurve;

/// One event from a pen: where, the raw pressure value, and whether the tip
/// touches (button 1 down).
struct PenEvent {
  enum class Kind : std::uint8_t { Down, Move, Up };
  Kind kind = Kind::Move;
  double x = 0.0, y = 0.0;  ///< window pixels, top-left origin
  double raw_pressure = 0.0;
  bool has_pressure = false;
  int device = -1;
};

class TabletInput {
public:
  PressureCurve curve;

  /// Sets the pressure axis of a device (from a pressure source or a recording).
  void set_axis(int device, const PressureAxis& axis);
  /// A pen event: updates the current pressure and the pen position.
  void on_pen_event(const PenEvent& e);
  /// The mouse moved at (x, y): if no pen event came from (about) that place,
  /// the pointer is a mouse and pressure falls back to 1.
  void on_mouse_move(double x, double y);

  /// Pressure for the next sample, in [0, 1] (1 for a mouse).
  double pressure() const { return pen_active_ ? pressure_ : 1.0; }
  bool pen_active() const { return pen_active_; }
  bool tip_down() const { return tip_down_; }
  double x() const { return x_; }
  double y() const { return y_; }
  /// Events handled since construction (tests, the status bar).
  int events() const { return events_; }

private:
  std::vector<std::pair<int, PressureAxis>> axes_;
  double pressure_ = 1.0, x_ = 0.0, y_ = 0.0;
  bool pen_active_ = false, tip_down_ = false;
  int events_ = 0;
  const PressureAxis* axis(int device) const;
};

}  // namespace autosculpt::viewer
