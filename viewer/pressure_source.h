#pragma once
// PressureSource: where the viewer gets pen pressure besides the mouse (which
// gives 1) and the script player's recorded pen events. The viewer builds and
// runs without one; examples/tablet/ plugs in X11 XInput2 tablets.
struct GLFWwindow;

namespace autosculpt::viewer {

class TabletInput;

class PressureSource {
public:
  virtual ~PressureSource() = default;
  /// Called once the viewer's window exists (interactive runs only): starts
  /// listening and gives `input` the devices' pressure axes. False: no
  /// device; the viewer drops the source and works with the mouse.
  virtual bool attach(GLFWwindow* window, TabletInput& input) = 0;
  /// Feeds the pending pen events to `input` (every frame); returns how many.
  virtual int poll(TabletInput& input) = 0;
  /// Tablets found (for the panel).
  virtual int devices() const = 0;
};

}  // namespace autosculpt::viewer
