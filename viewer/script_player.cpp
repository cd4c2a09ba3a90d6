#include "script_player.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>  // key codes only

#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include "autosculpt/core/brush.h"
#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"

namespace autosculpt::viewer {

namespace {

using Verb = ScriptAction::Verb;

std::vector<std::string> split_words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> w;
  std::string x;
  while (in >> x) w.push_back(x);
  return w;
}

struct LineParser {
  std::string name;
  int line;
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(name + ":" + std::to_string(line) + ": " + what);
  }
  double number(const std::string& s) const {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) fail("'" + s + "' is not a finite number");
    return v;
  }
  void count(const std::vector<std::string>& w, std::size_t lo, std::size_t hi) const {
    if (w.size() - 1 < lo || w.size() - 1 > hi) {
      if (lo == hi) fail("'" + w[0] + "' takes " + std::to_string(lo) + " argument(s)");
      fail("'" + w[0] + "' takes " + std::to_string(lo) + " to " + std::to_string(hi) + " arguments");
    }
  }
  bool on_off(const std::string& s) const {
    if (s == "on") return true;
    if (s == "off") return false;
    fail("expected on or off, got '" + s + "'");
  }
};

// gesture / clone / propagate (the workflow clone's and edit propagation's actions).
void parse_clone_or_push(const LineParser& p, const std::vector<std::string>& w, const std::string& raw, ScriptAction& a) {
  if (a.verb == Verb::Gesture) {
    if (w.size() == 2 && w[1] == "clear") {
      a.word = "clear";
      return;
    }
    if (w.size() < 3 || (w[1] != "source" && w[1] != "target") || (w[2] != "screen" && w[2] != "world"))
      p.fail("expected 'gesture source|target screen|world POINTS' or 'gesture clear'");
    a.word = w[1];
    a.on = w[2] == "world";
    const std::size_t at = raw.find(w[2], raw.find(w[1]) + w[1].size()) + w[2].size();
    std::istringstream pts(raw.substr(at));
    std::string chunk;
    while (std::getline(pts, chunk, ',')) {
      std::vector<std::string> n = split_words(chunk);
      if (n.size() != (a.on ? 3u : 2u)) p.fail(a.on ? "a world point has 3 numbers: X Y Z" : "a screen point is X Y");
      a.points.emplace_back(p.number(n[0]), p.number(n[1]), a.on ? p.number(n[2]) : -1.0);
    }
    if (a.points.size() < 2) p.fail("a gesture needs at least two points");
    return;
  }
  if (a.verb == Verb::Clone) {
    p.count(w, 2, 2);
    if (!((w[1] == "orientation" && (w[2] == "follow" || w[2] == "keep")) ||
          (w[1] == "size" && (w[2] == "keep" || w[2] == "scale"))))
      p.fail("expected 'clone orientation follow|keep' or 'clone size keep|scale'");
    a.word = w[1] + " " + w[2];
    return;
  }
  if (w.size() < 2 || (w[1] != "pull" && w[1] != "push" && w[1] != "last"))
    p.fail("expected 'propagate pull', 'propagate push [within] [K ...]' or 'propagate last N'");
  a.word = w[1];
  if (w[1] == "pull") p.count(w, 1, 1);
  if (w[1] == "last") p.count(w, 2, 2);
  for (std::size_t i = 2; i < w.size(); ++i) {
    if (w[1] == "push" && w[i] == "within") {
      a.on = true;
      continue;
    }
    const double v = p.number(w[i]);
    if (v != std::floor(v) || v < 0) p.fail(w[1] == "last" ? "'propagate last' takes an integer >= 0" : "frame indices are integers >= 0");
    a.numbers.push_back(v);
  }
}

}  // namespace

std::vector<ScriptAction> parse_script(const std::string& text, const std::string& name) {
  static const std::map<std::string, Verb> verbs = {
      {"brush", Verb::Brush}, {"manipulate", Verb::Manipulate}, {"radius", Verb::Radius}, {"strength", Verb::Strength},
      {"symmetry", Verb::Symmetry}, {"pressure_gamma", Verb::PressureGamma}, {"stroke", Verb::StrokeScreen},
      {"mouse", Verb::Mouse}, {"pen_axis", Verb::PenAxis}, {"pen", Verb::Pen}, {"key", Verb::Key},
      {"frame", Verb::Frame}, {"add_frame", Verb::AddFrame}, {"play", Verb::Play}, {"fps", Verb::Fps},
      {"inbetweens", Verb::Inbetweens}, {"onion", Verb::Onion}, {"onion_count", Verb::OnionCount},
      {"wireframe", Verb::Wireframe}, {"camera", Verb::Camera}, {"tool", Verb::Tool},
      {"wait_hints", Verb::WaitHints}, {"sleep", Verb::Sleep}, {"accept_all", Verb::AcceptAll},
      {"next_alternative", Verb::NextAlternative}, {"undo", Verb::Undo}, {"redo", Verb::Redo},
      {"save", Verb::Save}, {"export", Verb::Export}, {"open", Verb::Open}, {"import", Verb::Import},
      {"screenshot", Verb::Screenshot}, {"dump_hints", Verb::DumpHints}, {"quit", Verb::Quit},
      {"gesture", Verb::Gesture}, {"clone", Verb::Clone}, {"propagate", Verb::Propagate},

      {"detail", Verb::Detail}};
  static const char* tools[] = {"across", "within", "manipulation", "propagation", "clone", "interpolation", "none"};

  std::vector<ScriptAction> out;
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::size_t hash = raw.find('#');
    if (hash != std::string::npos) raw.resize(hash);
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    std::vector<std::string> w = split_words(raw);
    if (w.empty()) continue;
    LineParser p{name, line_no};
    auto it = verbs.find(w[0]);
    if (it == verbs.end()) p.fail("unknown action '" + w[0] + "'");
    ScriptAction a;
    a.verb = it->second;
    a.line = line_no;
    switch (a.verb) {
      case Verb::Brush:
        p.count(w, 1, 1);
        if (w[1] != "select" && !parse_brush_type(w[1])) p.fail("unknown brush '" + w[1] + "'");
        a.word = w[1];
        break;
      case Verb::Manipulate:
        p.count(w, 1, 1);
        if (w[1] != "translate" && w[1] != "rotate" && w[1] != "scale") p.fail("manipulate takes translate, rotate or scale");
        a.word = w[1];
        break;
      case Verb::Detail: {
        p.count(w, 1, 1);
        const double v = p.number(w[1]);
        if (!(v >= kMinDyntopoDetail && v <= kMaxDyntopoDetail))
          p.fail("detail must be in [0.02, 2] (the longest edge a stroke leaves, relative to the brush radius)");
        a.numbers.push_back(v);
        break;
      }
      case Verb::Radius:
      case Verb::Strength:
      case Verb::PressureGamma:
      case Verb::Fps:
      case Verb::Sleep:
      case Verb::Frame:
      case Verb::Inbetweens:
      case Verb::OnionCount: {
        p.count(w, 1, 1);
        const double v = p.number(w[1]);
        const bool integral = a.verb == Verb::Frame || a.verb == Verb::Inbetweens || a.verb == Verb::OnionCount;
        if (integral && v != std::floor(v)) p.fail("'" + w[0] + "' takes an integer");
        if (a.verb == Verb::Radius && !(v > 0 && v <= 1)) p.fail("radius must be in (0, 1] (relative to the shape's size)");
        if (a.verb == Verb::Strength && !(v >= 0 && v <= 1)) p.fail("strength must be in [0, 1]");
        if ((a.verb == Verb::PressureGamma || a.verb == Verb::Fps) && !(v > 0)) p.fail("'" + w[0] + "' must be > 0");
        if ((a.verb == Verb::Sleep || a.verb == Verb::Inbetweens || a.verb == Verb::OnionCount || a.verb == Verb::Frame) && v < 0)
          p.fail("'" + w[0] + "' must be >= 0");
        a.numbers.push_back(v);
        break;
      }
      case Verb::Symmetry: {
        p.count(w, 1, 1);
        if (w[1] != "none")
          for (char c : w[1])
            if (c != 'x' && c != 'y' && c != 'z') p.fail("symmetry is none or a combination of x, y, z");
        a.word = w[1];
        break;
      }
      case Verb::StrokeScreen: {
        if (w.size() < 2 || (w[1] != "screen" && w[1] != "world")) p.fail("expected 'stroke screen ...' or 'stroke world ...'");
        const bool world = w[1] == "world";
        a.verb = world ? Verb::StrokeWorld : Verb::StrokeScreen;
        // The rest of the line, points separated by commas.
        const std::size_t at = raw.find(w[1]) + w[1].size();
        std::string rest = raw.substr(at);
        std::istringstream pts(rest);
        std::string chunk;
        while (std::getline(pts, chunk, ',')) {
          std::vector<std::string> n = split_words(chunk);
          if (n.empty()) p.fail("an empty point in the stroke");
          if (world ? n.size() != 3 : (n.size() < 2 || n.size() > 3))
            p.fail(world ? "a world point has 3 numbers: X Y Z" : "a screen point is X Y or X Y PRESSURE");
          Vec3 v(p.number(n[0]), p.number(n[1]), world ? p.number(n[2]) : (n.size() == 3 ? p.number(n[2]) : -1.0));
          if (!world && n.size() == 3 && !(v.z() >= 0 && v.z() <= 1)) p.fail("pressure must be in [0, 1]");
          a.points.push_back(v);
        }
        if (a.points.size() < 2) p.fail("a stroke needs at least two points");
        break;
      }
      case Verb::Mouse:
      case Verb::Pen: {
        const bool pen = a.verb == Verb::Pen;
        p.count(w, pen ? 3 : 3, pen ? 4 : 3);
        if (w[1] != "down" && w[1] != "move" && w[1] != "up") p.fail("expected down, move or up");
        a.word = w[1];
        for (std::size_t i = 2; i < w.size(); ++i) a.numbers.push_back(p.number(w[i]));
        if (pen && a.numbers.size() < 3) a.numbers.push_back(0.0);
        break;
      }
      case Verb::PenAxis:
        p.count(w, 2, 2);
        a.numbers = {p.number(w[1]), p.number(w[2])};
        if (!(a.numbers[1] > a.numbers[0])) p.fail("pen_axis needs MIN < MAX");
        break;
      case Verb::Key:
        p.count(w, 1, 1);
        a.word = w[1];
        break;
      case Verb::AddFrame:
        p.count(w, 2, 3);
        if (w[1] != "base" && w[1] != "copy" && w[1] != "manipulation") p.fail("add_frame takes base, copy or manipulation");
        a.word = w[1];
        for (std::size_t i = 2; i < w.size(); ++i) {
          const double v = p.number(w[i]);
          if (v != std::floor(v) || v < 0) p.fail("frame indices are integers >= 0");
          a.numbers.push_back(v);
        }
        break;
      case Verb::Play:
      case Verb::Onion:
      case Verb::Wireframe:
        p.count(w, 1, 1);
        a.on = p.on_off(w[1]);
        break;
      case Verb::Camera:
        if (w.size() < 2) p.fail("camera takes orbit, pan, zoom or frame");
        a.word = w[1];
        if (w[1] == "orbit" || w[1] == "pan") {
          p.count(w, 3, 3);
          a.numbers = {p.number(w[2]), p.number(w[3])};
        } else if (w[1] == "zoom") {
          p.count(w, 2, 2);
          a.numbers = {p.number(w[2])};
        } else if (w[1] == "frame") {
          p.count(w, 1, 1);
        } else {
          p.fail("camera takes orbit, pan, zoom or frame");
        }
        break;
      case Verb::Tool: {
        p.count(w, 1, 1);
        bool known = false;
        for (const char* t : tools) known |= w[1] == t;
        if (!known) p.fail("unknown tool '" + w[1] + "'");
        a.word = w[1];
        break;
      }
      case Verb::Save:
        p.count(w, 0, 1);
        if (w.size() == 2) a.word = w[1];
        break;
      case Verb::Export:
      case Verb::Open:
      case Verb::Import:
      case Verb::Screenshot:
      case Verb::DumpHints:
        p.count(w, 1, 1);
        a.word = w[1];
        break;
      case Verb::Gesture:
      case Verb::Clone:
      case Verb::Propagate:
        parse_clone_or_push(p, w, raw, a);
        break;
      default:
        p.count(w, 0, 0);
        break;
    }
    out.push_back(std::move(a));
  }
  return out;
}

std::vector<ScriptAction> read_script(const std::string& path) {
  return parse_script(read_file_bytes(path), path);
}

std::optional<SuggestionTool> parse_tool_name(const std::string& word) {
  static const std::pair<const char*, SuggestionTool> names[] = {
      {"across", SuggestionTool::BrushHintAcross}, {"within", SuggestionTool::BrushHintWithin},
      {"manipulation", SuggestionTool::ManipulationHint}, {"propagation", SuggestionTool::Propagation},
      {"clone", SuggestionTool::Clone}, {"interpolation", SuggestionTool::Interpolation}};
  for (const auto& [n, v] : names)
    if (word == n) return v;
  return std::nullopt;
}

void apply_clone_option(CloneOptions& options, const std::string& word) {
  if (word == "orientation follow") options.orientation = CloneOrientation::FollowGesture;
  else if (word == "orientation keep") options.orientation = CloneOrientation::Keep;
  else if (word == "size keep") options.size = CloneSize::Keep;
  else options.size = CloneSize::ScaleWithLength;
}

void apply_propagate(editing::PushSettings& push, const ScriptAction& a) {
  if (a.word == "pull") {
    push.push = false;
  } else if (a.word == "last") {
    push.last = static_cast<int>(a.numbers[0]);
  } else {
    push.push = true;
    push.within = a.on;
    push.frames.clear();
    for (double k : a.numbers) push.frames.push_back(static_cast<int>(k));
  }
}

bool parse_key_name(const std::string& name, int& key, int& mods) {
  mods = 0;
  std::string rest = name;
  for (;;) {
    const std::size_t plus = rest.find('+');
    if (plus == std::string::npos || plus + 1 == rest.size()) break;
    const std::string m = rest.substr(0, plus);
    if (m == "ctrl") mods |= GLFW_MOD_CONTROL;
    else if (m == "shift") mods |= GLFW_MOD_SHIFT;
    else if (m == "alt") mods |= GLFW_MOD_ALT;
    else return false;
    rest = rest.substr(plus + 1);
  }
  if (rest.size() == 1 && rest[0] >= 'a' && rest[0] <= 'z') { key = GLFW_KEY_A + (rest[0] - 'a'); return true; }
  if (rest.size() == 1 && rest[0] >= 'A' && rest[0] <= 'Z') { key = GLFW_KEY_A + (rest[0] - 'A'); return true; }
  if (rest.size() == 1 && rest[0] >= '0' && rest[0] <= '9') { key = GLFW_KEY_0 + (rest[0] - '0'); return true; }
  static const std::pair<const char*, int> named[] = {
      {"tab", GLFW_KEY_TAB}, {"space", GLFW_KEY_SPACE}, {"left", GLFW_KEY_LEFT}, {"right", GLFW_KEY_RIGHT},
      {"up", GLFW_KEY_UP}, {"down", GLFW_KEY_DOWN}, {"home", GLFW_KEY_HOME}, {"escape", GLFW_KEY_ESCAPE},
      {"delete", GLFW_KEY_DELETE}};
  for (const auto& [n, k] : named)
    if (rest == n) { key = k; return true; }
  return false;
}

}  // namespace autosculpt::viewer
