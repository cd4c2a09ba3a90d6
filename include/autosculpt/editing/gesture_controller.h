#pragma once
// GestureController: the pointer gesture state machine of a sculpting host.
// A host feeds it presses, moves and releases (in its view's pixels) and it
// decides what the drag is and what it does on release, through the Editor:
//
//   - a stroke with the brush (live feedback while dragging: each new segment
//     is applied at once, and on release those preview steps are undone and
//     the whole stroke committed as one operation, so the journal and a replay
//     see exactly one stroke);
//   - the selection brush (accepts the hinted strokes it passes over);
//   - a manipulation of the whole shape (translate, rotate, scale by the drag);
//   - a workflow-clone gesture (the first the source, later ones targets);
//   - a camera drag (orbit, pan): reported back to the host, which owns the camera.
//
// Odd event orders are safe: a release without a press does nothing, a press
// during a drag first finishes the drag (a missed release), finish() ends a
// drag at its last position (a key pressed mid-drag), drop() abandons it.
#include <optional>
#include <vector>

#include "autosculpt/core/stroke.h"
#include "autosculpt/core/types.h"

namespace autosculpt::editing {

class Editor;

enum class PointerButton { Primary, Middle, Secondary };

struct PointerModifiers {
  bool shift = false, alt = false, ctrl = false;
};

/// What the host's view answers about its pixels (top-left origin).
class PointerView {
public:
  virtual ~PointerView() = default;
  /// The ray through pixel (x, y): origin and unit direction, world units.
  virtual void ray(double x, double y, Vec3& origin, Vec3& direction) const = 0;
  /// The point under pixel (x, y) on the view plane through `through`.
  virtual Vec3 unproject_on_plane(double x, double y, const Vec3& through) const = 0;
  /// The unit direction the view looks along.
  virtual Vec3 forward() const = 0;
  virtual double width() const = 0;
  virtual double height() const = 0;
  /// The pressure for the next sample in [0, 1] (1: a mouse).
  virtual double pressure() const { return 1.0; }
};

/// A camera drag for the host to apply (pixels moved since the last event).
struct CameraDrag {
  enum class Kind { Orbit, Pan } kind = Kind::Orbit;
  double dx = 0, dy = 0;
};

class GestureController {
public:
  enum class Kind { None, Stroke, Select, Manipulate, Orbit, Pan, Clone };

  GestureController(Editor& editor, const PointerView& view) : editor_(editor), view_(view) {}

  void press(double x, double y, PointerButton button, PointerModifiers mods = {});
  /// Returns the camera drag to apply, if the gesture is one.
  std::optional<CameraDrag> move(double x, double y);
  /// Ends the gesture at (x, y); nothing when there is none.
  std::optional<CameraDrag> release(double x, double y);
  /// Ends the gesture in progress at its last position.
  void finish();
  /// Abandons the gesture in progress (its preview undone, nothing committed).
  void drop();
  /// Escape: drops a clone gesture being drawn, or with the clone tool and no
  /// drag, clears both clone gestures. True when it did either.
  bool escape();

  /// A stroke through scene points (snapped to the surface), as if drawn:
  /// the selection brush's or the tool's, committed or accepted at once.
  void stroke_through(const std::vector<Vec3>& points);
  /// A clone gesture through view pixels as a drag (source or target by
  /// `source`); refused with a status message when its first point is off the shape.
  void clone_drag(bool source, const std::vector<Vec3>& pixels);

  Kind kind() const { return g_.kind; }
  bool active() const { return g_.kind != Kind::None; }
  /// The samples drawn so far (Stroke, Select, Clone).
  const Stroke& stroke() const { return g_.stroke; }
  bool drawing_clone_source() const { return clone_source_; }
  /// The surface sample under pixel (x, y): position, normal facing the
  /// view, the tools' radius and the view's pressure.
  std::optional<Sample> surface_sample(double x, double y) const;

private:
  Editor& editor_;
  const PointerView& view_;
  struct Gesture {
    Kind kind = Kind::None;
    Stroke stroke;
    Vec3 anchor = Vec3::Zero();
    double x0 = 0, y0 = 0, lx = 0, ly = 0;
    int preview_steps = 0;
  } g_;
  bool clone_source_ = false;
  std::optional<bool> clone_role_;
  void preview_segment();
  void finish_at(double x, double y);
};

}  // namespace autosculpt::editing
