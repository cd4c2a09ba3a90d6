#pragma once
// The viewer's command line:
//   autosculpt-viewer SESSION [--screenshot FILE] [--frames N] [--script FILE]
//                     [--recover | --discard-journal] [--size WxH] [--hide-ui]
//                     [--autosave SECONDS] [--method NAME]
#include <string>

#include "autosculpt/predict/predictor.h"

namespace autosculpt::viewer {

struct ViewerOptions {
  std::string session;     ///< the session file (required)
  std::string screenshot;  ///< headless: write a PNG after the script / frames
  int frames = 3;          ///< frames rendered before the screenshot
  std::string script;      ///< headless: UI actions to play
  bool recover = false;    ///< replay an unfinished journal without asking
  bool discard_journal = false;
  int width = 1280, height = 800;
  bool hide_ui = false;    ///< no panels (pixel tests)
  double autosave_seconds = 60.0;
  PredictMethod method = PredictMethod::SemiCausal;
  bool help = false;

  bool headless() const { return !screenshot.empty() || !script.empty(); }
};

/// The usage text.
const char* viewer_usage();

/// Parses argv; throws autosculpt::Error with a one-line message for bad usage.
ViewerOptions parse_viewer_options(int argc, const char* const* argv);

}  // namespace autosculpt::viewer
