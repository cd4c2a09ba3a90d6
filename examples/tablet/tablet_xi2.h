#pragma once
// Tablet pressure from X11 XInput2. It opens its own connection to the
// window's X server, finds the devices with an "Abs Pressure" valuator,
// selects their motion and button events on the viewer's window, and turns
// each into a PenEvent for TabletInput::on_pen_event (viewer/tablet_input.h),
// the same call the script player's recorded pen events make.
#include <memory>

#include "tablet_input.h"

namespace autosculpt::tablet {

/// Decodes the valuator values of an XInput2 event: `mask` has one bit per
/// valuator (LSB first within each byte, mask_len bytes) and `values` holds one
/// entry per set bit, in valuator order. Returns the value of valuator
/// `number`, or false when the mask does not have it set.
bool valuator_value(const unsigned char* mask, int mask_len, const double* values, int number, double& out);

class Xi2Tablet {
public:
  Xi2Tablet();
  ~Xi2Tablet();
  Xi2Tablet(const Xi2Tablet&) = delete;
  Xi2Tablet& operator=(const Xi2Tablet&) = delete;

  /// Starts listening on X11 window `window` (a Window id); false (and the
  /// viewer works with the mouse only) when there is no X server, no
  /// XInput 2 or no tablet. `input` receives the pressure axes.
  bool open(unsigned long window, viewer::TabletInput& input);
  /// Feeds every pending event to `input`; returns the number handled.
  int poll(viewer::TabletInput& input);
  /// Tablets found by open().
  int devices() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace autosculpt::tablet
