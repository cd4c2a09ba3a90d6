// autosculpt-viewer: the GLFW + Dear ImGui sculpting application.
//   autosculpt-viewer SESSION [--screenshot FILE] [--frames N] [--script FILE] ...
// Exit codes: 0 done, 2 bad input (usage, missing or malformed session, bad
// script line, no display) with one line on standard error.
#include "app.h"

int main(int argc, char** argv) { return autosculpt::viewer::run_viewer(argc, argv); }
