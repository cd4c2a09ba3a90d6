// autosculpt-viewer-tablet: the viewer with X11 XInput2 tablet pressure.
//
// The viewer takes any PressureSource (viewer/pressure_source.h); this one
// listens to the tablets of the viewer's X server (tablet_xi2.h). Everything
// else is the plain viewer: same options, same scripts, same exit codes.
#include <memory>

#include "app.h"
#include "tablet_xi2.h"

// From glfw3native.h (which would also pull in Xrandr's headers): the X11
// Window of a GLFW window.
extern "C" unsigned long glfwGetX11Window(GLFWwindow* window);

namespace {

class Xi2PressureSource : public autosculpt::viewer::PressureSource {
public:
  bool attach(GLFWwindow* window, autosculpt::viewer::TabletInput& input) override {
    return tablet_.open(glfwGetX11Window(window), input);
  }
  int poll(autosculpt::viewer::TabletInput& input) override { return tablet_.poll(input); }
  int devices() const override { return tablet_.devices(); }

private:
  autosculpt::tablet::Xi2Tablet tablet_;
};

}  // namespace

int main(int argc, char** argv) {
  return autosculpt::viewer::run_viewer(argc, argv, std::make_unique<Xi2PressureSource>());
}
