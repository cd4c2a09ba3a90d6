#include "autosculpt/editing/gesture_controller.h"

#include <algorithm>
#include <cmath>

#include "autosculpt/core/brush.h"
#include "autosculpt/editing/editor.h"

namespace autosculpt::editing {

std::optional<Sample> GestureController::surface_sample(double x, double y) const {
  const SculptDocument& doc = editor_.doc();
  if (doc.current_frame() < 0) return std::nullopt;
  Vec3 origin, direction;
  view_.ray(x, y, origin, direction);
  const SculptMesh& m = doc.mesh();
  const std::optional<RayHit> hit = m.pick(origin, direction);
  if (!hit) return std::nullopt;
  const auto tri = m.triangle(hit->triangle);
  Vec3 n = Vec3::Zero();
  for (int k = 0; k < 3; ++k) n += hit->barycentric[k] * m.normal(tri[static_cast<std::size_t>(k)]);
  if (n.squaredNorm() == 0 || !n.allFinite()) n = -direction;
  n.normalize();
  if (n.dot(direction) > 0) n = -n;  // the side we see
  Sample s;
  s.p = hit->point;
  s.n = n;
  s.radius = editor_.world_radius();
  s.pressure = view_.pressure();
  return s;
}

void GestureController::press(double x, double y, PointerButton button, PointerModifiers mods) {
  if (g_.kind != Kind::None) finish();  // a missed release
  g_ = Gesture();
  g_.x0 = g_.lx = x;
  g_.y0 = g_.ly = y;
  if (button != PointerButton::Primary || mods.alt) {
    g_.kind = mods.shift ? Kind::Pan : Kind::Orbit;
    return;
  }
  const ToolSettings& tools = editor_.tools;
  if (editor_.doc().current_frame() < 0 || editor_.recovery_pending()) return;
  if (tools.pointer == PointerTool::Translate || tools.pointer == PointerTool::Rotate ||
      tools.pointer == PointerTool::Scale) {
    g_.kind = Kind::Manipulate;
    g_.anchor = editor_.doc().mesh().centroid();
    return;
  }
  std::optional<Sample> s = surface_sample(x, y);
  if (!s) {  // off the shape: turn the view, as the sculpting tools of Blender do with a modifier
    if (tools.autocomplete == SuggestionTool::Clone && tools.pointer == PointerTool::Brush)
      editor_.set_status("workflow clone: a gesture starts on the shape (this drag off it turns the view)");
    g_.kind = Kind::Orbit;
    return;
  }
  Stroke& st = g_.stroke;
  if (tools.autocomplete == SuggestionTool::Clone && tools.pointer == PointerTool::Brush) {
    g_.kind = Kind::Clone;
    g_.anchor = s->p;
    // The first drag draws the source, later ones the target; shift+drag a new source.
    clone_source_ = clone_role_ ? *clone_role_ : mods.shift || !editor_.clone_gesture_at(editor_.clone.source);
    st.brush = BrushType::Draw;
    st.mode = StrokeMode::Surface;
    st.radius = editor_.world_radius();
    st.samples.push_back(*s);
    return;
  }
  g_.kind = tools.pointer == PointerTool::Select ? Kind::Select : Kind::Stroke;
  g_.anchor = s->p;
  st.brush = tools.pointer == PointerTool::Select ? BrushType::Draw : tools.brush;
  st.mode = default_mode(st.brush);
  st.radius = editor_.world_radius();
  st.strength = tools.strength;
  st.origin = StrokeOrigin::Manual;
  st.samples.push_back(*s);
}

std::optional<CameraDrag> GestureController::move(double x, double y) {
  const double dx = x - g_.lx, dy = y - g_.ly;
  g_.lx = x;
  g_.ly = y;
  switch (g_.kind) {
    case Kind::Orbit: return CameraDrag{CameraDrag::Kind::Orbit, dx, dy};
    case Kind::Pan: return CameraDrag{CameraDrag::Kind::Pan, dx, dy};
    case Kind::Stroke:
    case Kind::Select:
    case Kind::Clone: {
      Stroke& st = g_.stroke;
      std::optional<Sample> s;
      if (g_.kind == Kind::Stroke && is_freeform_brush(st.brush)) {
        // Freeform: the stroke leaves the surface in the view plane through its first sample.
        Sample f = st.samples.front();
        f.p = view_.unproject_on_plane(x, y, g_.anchor);
        f.pressure = view_.pressure();
        s = f;
      } else {
        s = surface_sample(x, y);
      }
      if (!s) break;
      if ((s->p - st.samples.back().p).norm() < 0.1 * st.radius) break;  // sample spacing
      st.samples.push_back(*s);
      if (g_.kind == Kind::Select) editor_.hover_selection(st);
      else if (g_.kind == Kind::Stroke) preview_segment();
      break;
    }
    default: break;
  }
  return std::nullopt;
}

void GestureController::preview_segment() {
  const Stroke& st = g_.stroke;
  if (st.samples.size() < 2) return;
  if (st.brush == BrushType::Grab) return;  // grab moves by first-to-last: shown on release
  Stroke seg = st;
  seg.id = 0;
  seg.samples.assign(st.samples.end() - 2, st.samples.end());
  if (editor_.apply_preview(seg)) ++g_.preview_steps;
}

std::optional<CameraDrag> GestureController::release(double x, double y) {
  if (g_.kind == Kind::None) return std::nullopt;
  std::optional<CameraDrag> drag = move(x, y);
  finish_at(x, y);
  return drag;
}

void GestureController::finish() {
  if (g_.kind != Kind::None) finish_at(g_.lx, g_.ly);
}

void GestureController::drop() {
  editor_.cancel_preview(g_.preview_steps);
  g_ = Gesture();
}

bool GestureController::escape() {
  if (g_.kind == Kind::Clone) {  // drops the gesture being drawn
    drop();
    editor_.set_status("workflow clone: gesture dropped");
    return true;
  }
  if (g_.kind == Kind::None && editor_.tools.autocomplete == SuggestionTool::Clone) {
    editor_.clear_clone_gestures();
    return true;
  }
  return false;
}

void GestureController::finish_at(double x, double y) {
  editor_.cancel_preview(g_.preview_steps);
  g_.preview_steps = 0;
  Gesture g = std::move(g_);
  g_ = Gesture();
  switch (g.kind) {
    case Kind::Stroke: editor_.commit_stroke(std::move(g.stroke)); return;
    case Kind::Select: editor_.accept_selected(g.stroke); return;
    case Kind::Clone: editor_.set_clone_gesture(clone_source_, g.stroke.samples, g.stroke.radius); return;
    case Kind::Manipulate: {
      const PointerTool pointer = editor_.tools.pointer;
      const double w = std::max(view_.width(), 1.0), h = std::max(view_.height(), 1.0);
      Manipulation m;
      if (pointer == PointerTool::Translate) {
        m.op = ManipulationOp::Translate;
        m.translation = view_.unproject_on_plane(x, y, g.anchor) - view_.unproject_on_plane(g.x0, g.y0, g.anchor);
        if (m.translation.squaredNorm() == 0) return;
      } else if (pointer == PointerTool::Rotate) {
        m.op = ManipulationOp::Rotate;
        m.axis = view_.forward();
        m.angle = (x - g.x0) / w * 2.0 * 3.14159265358979;
        if (m.angle == 0) return;
      } else if (pointer == PointerTool::Scale) {
        m.op = ManipulationOp::Scale;
        m.factor = Vec3::Constant(std::exp(-(y - g.y0) / h * 2.0));
        if (m.factor.x() == 1.0) return;
      } else {
        return;  // the tool changed during the drag
      }
      editor_.commit({m});
      editor_.set_status(std::string("manipulation ") + std::string(to_string(m.op)));
      return;
    }
    default: return;
  }
}

void GestureController::stroke_through(const std::vector<Vec3>& points) {
  if (g_.kind != Kind::None) finish();
  Stroke st = editor_.stroke_through(points);
  if (editor_.tools.pointer == PointerTool::Select) editor_.accept_selected(st);
  else editor_.commit_stroke(std::move(st));
}

void GestureController::clone_drag(bool source, const std::vector<Vec3>& pixels) {
  if (pixels.empty()) return;
  if (!surface_sample(pixels[0].x(), pixels[0].y())) {  // (a drag would turn the view)
    editor_.set_status("workflow clone: a gesture starts on the shape; the gesture's first point is off it, not set");
    return;
  }
  clone_role_ = source;
  const PointerTool pointer = editor_.tools.pointer;
  editor_.tools.pointer = PointerTool::Brush;
  press(pixels[0].x(), pixels[0].y(), PointerButton::Primary);
  for (std::size_t i = 1; i < pixels.size(); ++i) move(pixels[i].x(), pixels[i].y());
  release(pixels.back().x(), pixels.back().y());
  editor_.tools.pointer = pointer;
  clone_role_.reset();
}

}  // namespace autosculpt::editing
