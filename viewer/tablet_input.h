#pragma once
// Tablet input, the part without X11: pen events as a tablet reports them
// (raw valuators), decoding XInput2's sparse valuator masks, the pressure
// curve, and the state a stroke reads its sample pressure from.
//
// The X11 XInput2 module (tablet_xi2.h) and the script player's recorded pen
// events (script_player.h, `pen` lines) both call TabletInput::on_pen_event,
// so recorded events go through the same code path as a real tablet.
// Without a pen, or once the mouse moves on its own, pressure is 1.
#include <cstdint>
#include <string>
#include <vector>

namespace autosculpt::viewer {

/// A pressure axis as a device describes it (XIValuatorClassInfo min / max).
struct PressureAxis {
  int number = -1;   ///< valuator number in the device's events
  double min = 0.0, max = 1.0;
};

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

/// Decodes the valuator values of an XInput2 event: `mask` has one bit per
/// valuator (LSB first within each byte, mask_len bytes) and `values` holds one
/// entry per set bit, in valuator order. Returns the value of valuator
/// `number`, or false when the mask does not have it set.
bool valuator_value(const unsigned char* mask, int mask_len, const double* values, int number, double& out);

/// Pressure mapping: raw values are normalised to [0, 1] over the axis range,
/// then shaped by p -> min_pressure + (1 - min_pressure) * p^gamma.
struct PressureCurve {
  double gamma = 1.0;         ///< > 1 softer, < 1 harder
  double min_pressure = 0.0;  ///< floor so a light touch still sculpts
  double map(double normalized) const;
};

/// Normalised raw pressure over the axis range, clamped to [0, 1]
/// (a degenerate axis gives 1).
double normalize_pressure(double raw, const PressureAxis& axis);

class TabletInput {
public:
  PressureCurve curve;

  /// Sets the pressure axis of a device (from the X11 module or a recording).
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
