// autosculpt-viewer-tablet: the viewer with X11 XInput2 tablet pressure.
//
// The viewer takes any PressureSource (viewer/pressure_source.h); this one
// listens to the tablets of the viewer's X server (tablet_xi2.h). Everything
// else is the plain viewer: same options, same scripts, same exit codes.
#include <exception>
#include <iostream>
#include <memory>

#include "app.h"
#include "autosculpt/core/error.h"
#include "tablet_xi2.h"
#include "viewer_options.h"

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
  using namespace autosculpt;
  viewer::ViewerOptions options;
  try {
    options = viewer::parse_viewer_options(argc, argv);
  } catch (const Error& e) {
    std::cerr << "autosculpt-viewer: " << e.what() << "\n" << viewer::viewer_usage();
    return 2;
  }
  if (options.help) {
    std::cout << viewer::viewer_usage();
    return 0;
  }
  try {
    viewer::App app(options, std::make_unique<Xi2PressureSource>());
    return app.run();
  } catch (const Error& e) {
    std::cerr << "autosculpt-viewer: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "autosculpt-viewer: internal error: " << e.what() << "\n";
    return 1;
  }
}
