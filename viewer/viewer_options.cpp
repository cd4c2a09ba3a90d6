#include "viewer_options.h"

#include <cmath>
#include <cstdlib>

#include "autosculpt/core/error.h"
#include "autosculpt/predict/predictor.h"

namespace autosculpt::viewer {

const char* viewer_usage() {
  return "usage: autosculpt-viewer SESSION [options]\n"
         "  --screenshot FILE     render, write a PNG and exit (headless)\n"
         "  --frames N            frames to render before the screenshot (default 3)\n"
         "  --script FILE         play UI actions from FILE (headless; see viewer/script_player.h)\n"
         "  --recover             replay the journal of an unfinished session\n"
         "  --discard-journal     drop the journal of an unfinished session\n"
         "  --size WxH            window size in pixels (default 1280x800)\n"
         "  --hide-ui             no panels, only the canvas\n"
         "  --autosave SECONDS    autosave period (default 60, 0: off)\n"
         "  --method NAME         prediction method (semi-causal, causal, identity)\n";
}

ViewerOptions parse_viewer_options(int argc, const char* const* argv) {
  ViewerOptions o;
  auto value = [&](int& i) -> std::string {
    if (i + 1 >= argc) throw Error(std::string(argv[i]) + " needs a value");
    return argv[++i];
  };
  auto integer = [&](const std::string& s, const std::string& what, int lo, int hi) {
    char* end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end || v < lo || v > hi)
      throw Error(what + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + s + "'");
    return static_cast<int>(v);
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") o.help = true;
    else if (a == "--screenshot") o.screenshot = value(i);
    else if (a == "--frames") o.frames = integer(value(i), "--frames", 1, 10000);
    else if (a == "--script") o.script = value(i);
    else if (a == "--recover") o.recover = true;
    else if (a == "--discard-journal") o.discard_journal = true;
    else if (a == "--hide-ui") o.hide_ui = true;
    else if (a == "--method") {
      const std::string s = value(i);
      const auto m = parse_prediction_method(s);
      if (!m) throw Error("--method must be semi-causal, causal or identity, got '" + s + "'");
      o.method = *m;
    }
    else if (a == "--autosave") {
      const std::string s = value(i);
      char* end = nullptr;
      o.autosave_seconds = std::strtod(s.c_str(), &end);
      if (s.empty() || *end || !std::isfinite(o.autosave_seconds) || o.autosave_seconds < 0)
        throw Error("--autosave must be a number of seconds >= 0, got '" + s + "'");
    } else if (a == "--size") {
      const std::string s = value(i);
      const std::size_t x = s.find('x');
      if (x == std::string::npos) throw Error("--size must be WxH, got '" + s + "'");
      o.width = integer(s.substr(0, x), "--size width", 64, 8192);
      o.height = integer(s.substr(x + 1), "--size height", 64, 8192);
    } else if (!a.empty() && a[0] == '-') {
      throw Error("unknown option '" + a + "'");
    } else if (o.session.empty()) {
      o.session = a;
    } else {
      throw Error("unexpected argument '" + a + "' (one session only)");
    }
  }
  if (o.help) return o;
  if (o.session.empty()) throw Error("missing the SESSION argument");
  if (o.recover && o.discard_journal) throw Error("--recover and --discard-journal exclude each other");
  return o;
}

}  // namespace autosculpt::viewer
