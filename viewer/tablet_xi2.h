#pragma once
// Tablet pressure from X11 XInput2 (optional: built when libXi is found,
// AUTOSCULPT_VIEWER_XI2). It opens its own connection to the window's X
// server, finds the devices with an "Abs Pressure" valuator, selects their
// motion and button events on the viewer's window, and turns each into a
// PenEvent for TabletInput::on_pen_event (tablet_input.h), the same call
// the script player's recorded pen events make.
#include <memory>

#include "tablet_input.h"

namespace autosculpt::viewer {

class Xi2Tablet {
public:
  Xi2Tablet();
  ~Xi2Tablet();
  Xi2Tablet(const Xi2Tablet&) = delete;
  Xi2Tablet& operator=(const Xi2Tablet&) = delete;

  /// Starts listening on X11 window `window` (a Window id); false (and the
  /// viewer works with the mouse only) when there is no X server, no
  /// XInput 2 or no tablet. `input` receives the pressure axes.
  bool open(unsigned long window, TabletInput& input);
  /// Feeds every pending event to `input`; returns the number handled.
  int poll(TabletInput& input);
  /// Tablets found by open().
  int devices() const;
  /// Whether this build has the module at all.
  static bool available();

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace autosculpt::viewer
