// autosculpt-viewer: the GLFW + Dear ImGui sculpting application.
//   autosculpt-viewer SESSION [--screenshot FILE] [--frames N] [--script FILE] ...
// Exit codes: 0 done, 2 bad input (usage, missing or malformed session, bad
// script line, no display) with one line on standard error.
#include <exception>
#include <iostream>

#include "app.h"
#include "autosculpt/core/error.h"
#include "viewer_options.h"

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
    viewer::App app(options);
    return app.run();
  } catch (const Error& e) {
    std::cerr << "autosculpt-viewer: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "autosculpt-viewer: internal error: " << e.what() << "\n";
    return 1;
  }
}
