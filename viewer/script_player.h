#pragma once
// Scripts: UI actions in a text file, one per line, so a whole session can be
// driven without a person (tests, demos, screenshots). `#` starts a comment.
//
//   brush NAME                  draw clay crease smooth flatten inflate drag grab snake_hook select
//   manipulate translate|rotate|scale   the left button drags the whole shape (until the next brush)
//   radius R                    brush radius relative to the shape's bounding-box diagonal
//   strength S                  [0, 1]
//   symmetry none|x|y|z|xy|...  mirror planes
//   pressure_gamma G            pressure curve exponent (> 0)
//   detail D                    dynamic-topology detail: max edge length / brush radius, in [0.02, 2]
//   stroke screen X Y [P], X Y [P], ...   a stroke through window pixels (optional pen pressure)
//   stroke world X Y Z, X Y Z, ...        a stroke through scene points (snapped to the surface)
//   mouse down|move|up X Y      left-button pointer events, as from the window system
//   pen_axis MIN MAX            the recorded tablet's pressure axis range
//   pen down|move|up X Y RAW    recorded tablet events (the XInput2 module's code path)
//   key KEY                     a key press: a, ctrl+z, ctrl+shift+z, tab, shift+tab, f, w, space, ...
//   frame K                     go to the frame with timeline index K
//   add_frame base|copy|manipulation K [SOURCE]   add a frame at timeline index K
//   play on|off    fps F    inbetweens N
//   onion on|off   onion_count N   wireframe on|off
//   camera orbit DX DY | camera pan DX DY | camera zoom STEPS | camera frame
//   tool NAME                   across | within | manipulation | propagation | clone | interpolation | none
//   gesture source|target screen X Y, X Y, ...   a workflow-clone gesture through window pixels
//   gesture source|target world X Y Z, ...       or through scene points (snapped to the surface);
//                               (with the clone tool, a plain stroke screen / mouse drag is a gesture
//                               too: the first one the source, later ones targets)
//   gesture clear               forget both gestures (as Escape)
//   clone orientation follow|keep   clone size keep|scale   the clone's map options
//   propagate pull              edit propagation pulls the previous keyframe's strokes (the default)
//   propagate push [within] [K ...]   pushes this frame's strokes to the frames with timeline
//                               indices K... and, with `within`, along its similar strokes
//   propagate last N            push only the frame's last N strokes (0: the library's choice)
//   wait_hints                  wait until the suggestion worker is idle and its result shown
//   sleep MS                    wait (while rendering)
//   accept_all | next_alternative | undo | redo
//   save [FILE] | open FILE | export FILE.glb | import FILE
//   screenshot FILE             write the current view as PNG
//   dump_hints FILE             write the hinted samples' screen positions as JSON (tests)
//   quit
//
// A script is parsed whole before anything runs: a bad line is an Error
// "FILE:LINE: what is wrong" and nothing is done.
#include <string>
#include <vector>

#include <optional>

#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/core/types.h"
#include "autosculpt/editing/editor.h"

namespace autosculpt::viewer {

using editing::kMaxDyntopoDetail;
using editing::kMinDyntopoDetail;

struct ScriptAction {
  enum class Verb {
    Brush, Manipulate, Radius, Strength, Symmetry, PressureGamma,
    StrokeScreen, StrokeWorld, Mouse, PenAxis, Pen, Key,
    Frame, AddFrame, Play, Fps, Inbetweens, Onion, OnionCount, Wireframe,
    Camera, Tool, WaitHints, Sleep, AcceptAll, NextAlternative, Undo, Redo,
    Save, Open, Export, Import, Screenshot, DumpHints, Quit,
    Gesture, Clone, Propagate,
    Detail
  };
  Verb verb = Verb::Quit;
  int line = 0;
  std::string word;                 ///< brush/tool/key/camera/mouse/pen/add_frame kind, file
  std::vector<double> numbers;      ///< scalars in order
  std::vector<Vec3> points;         ///< stroke points (screen: x, y, pressure or -1)
  bool on = false;                  ///< play/onion/wireframe; gesture: world points; propagate push: within
};

/// Parses a script; `name` is used in error messages. Throws Error.
std::vector<ScriptAction> parse_script(const std::string& text, const std::string& name);
/// Reads and parses a script file. Throws Error (unreadable file or bad line).
std::vector<ScriptAction> read_script(const std::string& path);

/// A GLFW key code and modifier bits from a script key name ("ctrl+shift+z",
/// "a", "tab", "space", "left"); false for an unknown name.
bool parse_key_name(const std::string& name, int& key, int& mods);
/// The suggestion tool a `tool` line names (across, within, manipulation,
/// propagation, clone, interpolation; anything else, e.g. none: no tool).
std::optional<SuggestionTool> parse_tool_name(const std::string& word);
/// A `clone` line's option ("orientation follow|keep", "size keep|scale").
void apply_clone_option(CloneOptions& options, const std::string& word);
/// A `propagate` line (pull, last N, push [within] [K ...]).
void apply_propagate(editing::PushSettings& push, const ScriptAction& a);

}  // namespace autosculpt::viewer
