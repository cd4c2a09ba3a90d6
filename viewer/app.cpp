#include "app.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "gl.h"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include "autosculpt/core/error.h"
#include "ui_panels.h"

namespace autosculpt::viewer {

namespace {

App* app_of(GLFWwindow* w) { return static_cast<App*>(glfwGetWindowUserPointer(w)); }

bool imgui_wants_mouse() { return ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureMouse; }
bool imgui_wants_keyboard() { return ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureKeyboard; }

double cursor_scale(GLFWwindow* w) {
  int ww = 0, wh = 0, fw = 0, fh = 0;
  glfwGetWindowSize(w, &ww, &wh);
  glfwGetFramebufferSize(w, &fw, &fh);
  return ww > 0 ? static_cast<double>(fw) / ww : 1.0;
}

editing::EditorOptions editor_options(const ViewerOptions& o) {
  editing::EditorOptions e;
  e.autosave_seconds = o.autosave_seconds;
  e.method = o.method;
  e.suggestions = false;  // started once the window is up (App::run)
  e.log = [](const std::string& s) { std::cerr << "autosculpt-viewer: " << s << "\n"; };
  return e;
}

}  // namespace

App::App(ViewerOptions options, std::unique_ptr<PressureSource> pressure)
    : tools(editor_.tools), clone(editor_.clone), push(editor_.push), opt_(std::move(options)),
      editor_(editor_options(opt_)), gesture_(editor_, *this), pressure_(std::move(pressure)) {}

App::~App() {
  editor_.enable_suggestions(false);
  shutdown_window();
}

// ====================================================================== actions that also move the view

void App::open_session(const std::string& path) {
  if (recovery_pending()) throw Error("recover or discard the unfinished session first");
  gesture_.finish();
  editor_.open_session(path);
  buffers_.clear();
  frame_selected();
}

void App::recover(bool yes) {
  const bool replay = yes && recovery_pending();
  editor_.recover(yes);
  if (replay) frame_selected();
}

void App::import_mesh(const std::string& path) {
  editor_.import_mesh(path);
  frame_selected();
}

void App::save_as(const std::string& path) {
  editor_.save_as(path);
  if (window_) glfwSetWindowTitle(window_, ("autosculpt viewer - " + session_path()).c_str());
}

void App::set_dyntopo_detail(double detail) {
  if (detail >= editing::kMinDyntopoDetail && detail <= editing::kMaxDyntopoDetail &&
      detail != editor_.dyntopo_detail() && !recovery_pending())
    gesture_.finish();
  editor_.set_dyntopo_detail(detail);
}

void App::frame_selected() {
  camera_.frame(editor_.shape_box(), static_cast<double>(std::max(width_, 1)) / std::max(height_, 1));
}

// ====================================================================== input

void App::ray(double x, double y, Vec3& origin, Vec3& direction) const {
  const Ray r = camera_.ray(x, y, width_, height_);
  origin = r.origin;
  direction = r.direction;
}

Vec3 App::unproject_on_plane(double x, double y, const Vec3& through) const {
  return camera_.unproject_on_plane(x, y, width_, height_, through);
}

void App::camera_drag(const std::optional<editing::CameraDrag>& d) {
  if (!d) return;
  if (d->kind == editing::CameraDrag::Kind::Orbit) camera_.orbit(d->dx, d->dy);
  else camera_.pan(d->dx, d->dy, height_);
}

void App::pointer_down(double x, double y, int button, int mods) {
  tablet.on_mouse_move(x, y);
  const editing::PointerButton b = button == GLFW_MOUSE_BUTTON_LEFT     ? editing::PointerButton::Primary
                                   : button == GLFW_MOUSE_BUTTON_MIDDLE ? editing::PointerButton::Middle
                                                                        : editing::PointerButton::Secondary;
  if (button != GLFW_MOUSE_BUTTON_LEFT && button != GLFW_MOUSE_BUTTON_MIDDLE && button != GLFW_MOUSE_BUTTON_RIGHT) {
    gesture_.finish();  // other buttons do nothing but end a drag whose release was missed
    return;
  }
  gesture_.press(x - canvas_x_, y - canvas_y_, b,
                 {(mods & GLFW_MOD_SHIFT) != 0, (mods & GLFW_MOD_ALT) != 0, (mods & GLFW_MOD_CONTROL) != 0});
}

void App::pointer_move(double x, double y) {
  if (!tablet.tip_down()) tablet.on_mouse_move(x, y);
  camera_drag(gesture_.move(x - canvas_x_, y - canvas_y_));
}

void App::pointer_up(double x, double y, int) {
  if (!gesture_.active()) return;
  if (!tablet.tip_down()) tablet.on_mouse_move(x, y);
  camera_drag(gesture_.release(x - canvas_x_, y - canvas_y_));
}

void App::scroll(double dy) { camera_.zoom(dy); }

void App::pen(const PenEvent& e) {
  // The tablet drives the pointer too (a recorded pen gives the whole gesture).
  if (e.kind == PenEvent::Kind::Up) {
    // Finish with the pressure the tip had, then lift it.
    if (tablet.tip_down()) pointer_up(e.x, e.y, GLFW_MOUSE_BUTTON_LEFT);
    tablet.on_pen_event(e);
    return;
  }
  const bool was_down = tablet.tip_down();
  tablet.on_pen_event(e);
  if (e.kind == PenEvent::Kind::Down && !was_down) pointer_down(e.x, e.y, GLFW_MOUSE_BUTTON_LEFT, 0);
  else if (e.kind == PenEvent::Kind::Move && tablet.tip_down()) pointer_move(e.x, e.y);
}

void App::key(int k, int mods) {
  if (k == GLFW_KEY_ESCAPE && gesture_.escape()) return;
  // A key during a drag ends the drag first (as a release), so nothing acts on a half-made stroke.
  gesture_.finish();
  const bool ctrl = mods & GLFW_MOD_CONTROL, shift = mods & GLFW_MOD_SHIFT;
  switch (k) {
    case GLFW_KEY_A: if (!ctrl) accept_all(); break;
    case GLFW_KEY_Z: if (ctrl) { shift ? redo() : undo(); } break;
    case GLFW_KEY_Y: if (ctrl) redo(); break;
    case GLFW_KEY_S: if (ctrl && !shift) save(); break;  // ctrl+shift+s: the save-as dialog (ui_panels.cpp)
    case GLFW_KEY_TAB: next_alternative(!shift); break;
    case GLFW_KEY_F:
    case GLFW_KEY_HOME: frame_selected(); break;
    case GLFW_KEY_W: timeline.wireframe = !timeline.wireframe; break;
    case GLFW_KEY_O: if (!ctrl) timeline.onion = !timeline.onion; break;  // ctrl+o: the open dialog
    case GLFW_KEY_SPACE: timeline.playing = !timeline.playing; break;
    case GLFW_KEY_F12:  // a screenshot next to the session (written after this frame)
      screenshot_request_ = session_path() + ".screenshot-" + std::to_string(++screenshot_seq_) + ".png";
      break;
    case GLFW_KEY_LEFT:
    case GLFW_KEY_RIGHT: {
      const int pos = doc().current_frame() + (k == GLFW_KEY_LEFT ? -1 : 1);
      if (pos >= 0 && pos < doc().frame_count()) go_to_frame(doc().structure().frames[static_cast<std::size_t>(pos)].index);
      break;
    }
    default: break;
  }
}

void App::tick_playback(double dt) {
  if (!timeline.playing || doc().frame_count() < 2 || gesture_.active()) return;
  const auto& f = doc().structure().frames;
  const double span = f.back().index + 1;
  timeline.play_time = std::fmod(timeline.play_time + dt * timeline.fps, span);
  int pos = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f[i].index <= timeline.play_time) pos = static_cast<int>(i);
  editor_.show_frame(pos);
}

bool App::interpolated_frame(int pos) const {
  const Keyframe& f = editor_.doc().structure().frames[static_cast<std::size_t>(pos)];
  if (f.operations.empty()) return false;
  for (const Operation& op : f.operations) {
    const StrokeOrigin o = std::visit([](const auto& x) { return x.origin; }, op);
    if (o != StrokeOrigin::Interpolation) return false;
  }
  return true;
}

// ====================================================================== drawing

const UploadStats* App::current_upload_stats() const {
  auto it = buffers_.find(editor_.doc().current_frame());
  return it == buffers_.end() || !it->second.buffers ? nullptr : &it->second.buffers->stats();
}

void App::update_canvas() {
  glfwGetFramebufferSize(window_, &win_w_, &win_h_);
  // The canvas is the part of the window the panels leave free.
  const int left = imgui_ ? kCanvasLeft : 0, top = imgui_ ? kCanvasTop : 0, bottom = imgui_ ? kCanvasBottom : 0;
  canvas_x_ = std::min(left, std::max(win_w_ - 64, 0));
  canvas_y_ = std::min(top, std::max(win_h_ - 64, 0));
  width_ = std::max(win_w_ - canvas_x_, 1);
  height_ = std::max(win_h_ - canvas_y_ - std::min(bottom, std::max(win_h_ - canvas_y_ - 64, 0)), 1);
}

void App::render_scene() {
  renderer_->begin(canvas_x_, win_h_ - canvas_y_ - height_, width_, height_, win_w_, win_h_, camera_);
  const int pos = editor_.doc().current_frame();
  if (pos < 0) return;
  auto sync = [&](int p) -> MeshBuffers& {
    FrameBuffers& fb = buffers_[p];
    const SculptMesh* m = &editor_.doc().mesh(p);
    const bool full = fb.mesh != m || fb.epoch != editor_.layout_epoch() || !fb.buffers;
    if (!fb.buffers) fb.buffers = std::make_unique<MeshBuffers>();
    const DirtyRanges d = editor_.doc().take_dirty(p);
    if (full || !d.empty()) {
      fb.buffers->sync(*m, d, full);
      if (!fb.buffers->stats().full && fb.buffers->stats().ranges > 0) last_partial_ = fb.buffers->stats();
    }
    fb.mesh = m;
    fb.epoch = editor_.layout_epoch();
    return *fb.buffers;
  };
  MeshBuffers& cur = sync(pos);
  renderer_->draw_shape(cur, interpolated_frame(pos) ? colors::kInterpolated : colors::kShape);
  if (timeline.wireframe) renderer_->draw_wireframe(cur);
  if (timeline.onion) {
    for (int d = 1; d <= timeline.onion_count && pos - d >= 0; ++d) {
      Rgba c = colors::kOnion;
      c.a *= static_cast<float>(1.0 - 0.7 * (d - 1) / std::max(timeline.onion_count, 1));
      renderer_->draw_ghost(sync(pos - d), c);
    }
  }
  draw_inbetween_preview();
  std::vector<RibbonVertex> ribbons;
  const Vec3 view = camera_.forward();
  if (const Suggestion* s = editor_.suggestions().active(); s && s->frame == pos) {
    for (std::size_t i = 0; i < s->strokes.size(); ++i) {
      const Stroke& st = s->strokes[i].stroke;
      const bool sel = i < editor_.selected().size() && editor_.selected()[i];
      Rgba c = colors::kHint;  // the clone's preview too (the paper's Fig. 7): green and red are its gestures
      if (sel) c = colors::kSelectedHint;
      append_ribbon(st.samples, st.radius, view, c, ribbons);
      if (s->tool == SuggestionTool::Clone) {  // the gesture's source strokes in red
        const int src = editor_.doc().structure().find_frame(s->strokes[i].provenance.source_frame);
        if (src >= 0)
          for (const Stroke* o : editor_.doc().structure().frames[static_cast<std::size_t>(src)].strokes())
            for (StrokeId id : s->strokes[i].provenance.source_strokes)
              if (o->id == id) append_ribbon(o->samples, o->radius, view, colors::kCloneSource, ribbons);
      }
    }
  }
  if (gesture_.kind() == editing::GestureController::Kind::Stroke || gesture_.kind() == editing::GestureController::Kind::Select)
    append_ribbon(gesture_.stroke().samples, gesture_.stroke().radius, view, colors::kBrushing, ribbons, 0.25, 0.3);
  append_clone_ribbons(ribbons);
  renderer_->draw_ribbons(ribbons);
}

void App::draw_inbetween_preview() {
  const int n = editor_.inbetween_count();
  if (n == 0) return;
  const editing::InterpolationSuggestion* in = editor_.inbetweens();
  if (in != inbetween_buffers_for_ || inbetween_buffers_generation_ != editor_.lifecycle().generation()) {
    inbetween_buffers_.clear();
    for (const InBetween& b : in->frames) {
      auto buf = std::make_unique<MeshBuffers>();
      if (!b.mesh.empty()) buf->sync(SculptMesh(b.mesh), DirtyRanges(), true);
      inbetween_buffers_.push_back(std::move(buf));
    }
    inbetween_buffers_for_ = in;
    inbetween_buffers_generation_ = editor_.lifecycle().generation();
    if (inbetween_preview_ >= n) inbetween_preview_ = -1;
  }
  for (int k = 0; k < n; ++k) {
    if (inbetween_preview_ >= 0 && k != inbetween_preview_) continue;
    if (in->frames[static_cast<std::size_t>(k)].mesh.empty()) continue;
    Rgba c = colors::kInterpolated;
    c.a = inbetween_preview_ >= 0 ? 0.6f : 0.45f;
    renderer_->draw_ghost(*inbetween_buffers_[static_cast<std::size_t>(k)], c);
  }
}

void App::append_clone_ribbons(std::vector<RibbonVertex>& ribbons) const {
  const int pos = editor_.doc().current_frame();
  if (tools.autocomplete != SuggestionTool::Clone || pos < 0) return;
  const Keyframe& frame = editor_.doc().structure().frames[static_cast<std::size_t>(pos)];
  const Vec3 view = camera_.forward();
  auto draw = [&](const autosculpt::CloneGesture& g, const Rgba& c) {
    std::vector<Sample> samples(g.points.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      samples[i].p = g.points[i];
      samples[i].n = i < g.normals.size() ? g.normals[i] : -view;
    }
    append_ribbon(samples, g.radius, view, c, ribbons, 0.3, 0.35);
  };
  if (clone.source && clone.source->frame == frame.index) {
    draw(*clone.source, colors::kCloneSource);
    for (const Stroke* o : frame.strokes())  // the strokes the source gesture marked
      if (std::find(editor_.clone_marked().begin(), editor_.clone_marked().end(), o->id) != editor_.clone_marked().end())
        append_ribbon(o->samples, o->radius, view, colors::kCloneSource, ribbons, 0.25);
  }
  if (clone.target && clone.target->frame == frame.index) draw(*clone.target, colors::kCloneTarget);
  if (gesture_.kind() == editing::GestureController::Kind::Clone)  // the gesture being drawn
    append_ribbon(gesture_.stroke().samples, gesture_.stroke().radius, view,
                  gesture_.drawing_clone_source() ? colors::kCloneSource : colors::kCloneTarget, ribbons, 0.3, 0.35);
}

void App::draw_frame(bool offscreen) {
  const auto t0 = std::chrono::steady_clock::now();
  if (last_draw_.time_since_epoch().count() != 0)
    tick_playback(std::chrono::duration<double>(t0 - last_draw_).count());
  last_draw_ = t0;
  glfwPollEvents();
  if (pressure_) pressure_->poll(tablet);
  editor_.poll_suggestions();
  editor_.poll_saves();  // a save or autosave written on the save worker: its outcome on the status line
  update_canvas();
  if (offscreen) {
    offscreen_->ensure(win_w_, win_h_);
    offscreen_->bind();
  } else {
    OffscreenTarget::bind_default();
  }
  render_scene();
  if (imgui_) {
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    draw_ui(*this);
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  }
  if (!offscreen) glfwSwapBuffers(window_);
  else glFinish();
  last_frame_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!first_drawn_) {
    first_drawn_ = true;
    if (std::getenv("AUTOSCULPT_VIEWER_TIMING"))
      std::fprintf(stderr, "autosculpt-viewer: first frame drawn %.0f ms after start (%d of %d frames built)\n",
                   std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started_).count(),
                   [&] {
                     int n = 0;
                     for (int p = 0; p < editor_.doc().frame_count(); ++p) n += editor_.doc().frame_built(p);
                     return n;
                   }(),
                   editor_.doc().frame_count());
  }
}

void App::screenshot(const std::string& path) {
  draw_frame(true);
  write_png(path, win_w_, win_h_, Renderer::read_pixels(win_w_, win_h_));
  std::cerr << "autosculpt-viewer: wrote " << path << " (" << win_w_ << "x" << win_h_ << ")\n";
}

// ====================================================================== window

void App::init_window() {
  glfwSetErrorCallback([](int code, const char* what) {
    std::cerr << "autosculpt-viewer: GLFW error " << code << ": " << what << "\n";
  });
  if (!glfwInit())
    throw Error("cannot open a display (is DISPLAY set? for a headless run use: xvfb-run -a autosculpt-viewer ...)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, opt_.headless() ? GLFW_FALSE : GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, opt_.headless() ? 0 : 4);
  window_ = glfwCreateWindow(opt_.width, opt_.height, ("autosculpt viewer - " + session_path()).c_str(), nullptr, nullptr);
  if (!window_) {
    glfwTerminate();
    throw Error("cannot create an OpenGL 3.3 core window (no GPU driver? install libgl1-mesa-dri)");
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(1);
  glfwSetWindowUserPointer(window_, this);
  // Ours first: ImGui's backend chains to the callbacks installed before it.
  glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int button, int action, int mods) {
    if (action == GLFW_PRESS && imgui_wants_mouse()) return;  // a release always ends the gesture
    double x, y;
    glfwGetCursorPos(w, &x, &y);
    const double s = cursor_scale(w);
    try {
      if (action == GLFW_PRESS) app_of(w)->pointer_down(x * s, y * s, button, mods);
      else app_of(w)->pointer_up(x * s, y * s, button);
    } catch (const std::exception& e) {
      app_of(w)->editor_.set_status(e.what());
    }
  });
  glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double x, double y) {
    const double s = cursor_scale(w);
    app_of(w)->pointer_move(x * s, y * s);
  });
  glfwSetScrollCallback(window_, [](GLFWwindow* w, double, double dy) {
    if (!imgui_wants_mouse()) app_of(w)->scroll(dy);
  });
  glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int mods) {
    if (action != GLFW_PRESS || imgui_wants_keyboard()) return;
    try {
      app_of(w)->key(key, mods);
    } catch (const std::exception& e) {
      app_of(w)->editor_.set_status(e.what());
    }
  });
  renderer_ = std::make_unique<Renderer>();
  renderer_->init();
  offscreen_ = std::make_unique<OffscreenTarget>();
  if (!opt_.hide_ui) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini next to the user's files
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window_, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    imgui_ = true;
  }
  update_canvas();
  if (pressure_ && (opt_.headless() || !pressure_->attach(window_, tablet))) pressure_.reset();
}

void App::shutdown_window() {
  if (!window_) return;
  if (imgui_) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    imgui_ = false;
  }
  buffers_.clear();
  renderer_.reset();
  offscreen_.reset();
  glfwDestroyWindow(window_);
  glfwTerminate();
  window_ = nullptr;
}

// ====================================================================== scripts

void App::run_action(const ScriptAction& a) {
  using V = ScriptAction::Verb;
  // Anything but pointer, pen, camera and waiting ends a drag the script left open.
  if (a.verb != V::Mouse && a.verb != V::Pen && a.verb != V::Camera && a.verb != V::Sleep && a.verb != V::PenAxis &&
      a.verb != V::Screenshot && a.verb != V::DumpHints)
    gesture_.finish();
  switch (a.verb) {
    case V::Brush:
      tools.pointer = a.word == "select" ? PointerTool::Select : PointerTool::Brush;
      if (a.word != "select") tools.brush = *parse_brush_type(a.word);
      break;
    case V::Manipulate:
      tools.pointer = a.word == "translate" ? PointerTool::Translate
                      : a.word == "rotate"  ? PointerTool::Rotate : PointerTool::Scale;
      break;
    case V::Radius: tools.radius = a.numbers[0]; break;
    case V::Strength: tools.strength = a.numbers[0]; break;
    case V::Symmetry:
      tools.symmetry = 0;
      for (char c : a.word) tools.symmetry |= c == 'x' ? 1 : c == 'y' ? 2 : c == 'z' ? 4 : 0;
      break;
    case V::PressureGamma: tablet.curve.gamma = a.numbers[0]; break;
    case V::StrokeScreen: {
      // Through the pointer handlers, as the window system would call them;
      // points with a pressure come from a recorded pen.
      const bool pen_stroke = a.points.front().z() >= 0;
      if (pen_stroke) tablet.set_axis(-2, PressureAxis{0, 0.0, 1.0});
      for (std::size_t i = 0; i <= a.points.size(); ++i) {
        const bool up = i == a.points.size();
        const Vec3& p = up ? a.points.back() : a.points[i];
        if (pen_stroke) {
          PenEvent e;
          e.kind = up ? PenEvent::Kind::Up : i == 0 ? PenEvent::Kind::Down : PenEvent::Kind::Move;
          e.x = p.x();
          e.y = p.y();
          e.raw_pressure = up ? 0.0 : std::max(p.z(), 0.0);
          e.has_pressure = !up;
          e.device = -2;
          pen(e);
        } else if (up) {
          pointer_up(p.x(), p.y(), GLFW_MOUSE_BUTTON_LEFT);
        } else if (i == 0) {
          pointer_down(p.x(), p.y(), GLFW_MOUSE_BUTTON_LEFT, 0);
        } else {
          pointer_move(p.x(), p.y());
        }
      }
      break;
    }
    case V::StrokeWorld: gesture_.stroke_through(a.points); break;
    case V::Mouse: {
      const double x = a.numbers[0], y = a.numbers[1];
      if (a.word == "down") pointer_down(x, y, GLFW_MOUSE_BUTTON_LEFT, 0);
      else if (a.word == "move") pointer_move(x, y);
      else pointer_up(x, y, GLFW_MOUSE_BUTTON_LEFT);
      break;
    }
    case V::PenAxis: tablet.set_axis(1, PressureAxis{2, a.numbers[0], a.numbers[1]}); break;
    case V::Pen: {
      PenEvent e;  // a recorded event, as a pressure source decodes it: the pressure axis is valuator 2
      e.kind = a.word == "down" ? PenEvent::Kind::Down : a.word == "move" ? PenEvent::Kind::Move : PenEvent::Kind::Up;
      e.x = a.numbers[0];
      e.y = a.numbers[1];
      e.raw_pressure = a.numbers[2];
      e.has_pressure = true;
      e.device = 1;
      pen(e);
      break;
    }
    case V::Key: {
      int k = 0, m = 0;
      if (!parse_key_name(a.word, k, m)) throw Error("unknown key '" + a.word + "'");
      key(k, m);
      break;
    }
    case V::Frame: go_to_frame(static_cast<int>(a.numbers[0])); break;
    case V::AddFrame:
      add_frame(a.word, static_cast<int>(a.numbers[0]), a.numbers.size() > 1 ? static_cast<int>(a.numbers[1]) : -1);
      break;
    case V::Play: timeline.playing = a.on; break;
    case V::Fps: timeline.fps = a.numbers[0]; break;
    case V::Inbetweens:
      tools.inbetweens = static_cast<int>(a.numbers[0]);
      request_suggestions();
      break;
    case V::Onion: timeline.onion = a.on; break;
    case V::OnionCount: timeline.onion_count = std::max(1, static_cast<int>(a.numbers[0])); break;
    case V::Wireframe: timeline.wireframe = a.on; break;
    case V::Camera:
      if (a.word == "orbit") camera_.orbit(a.numbers[0], a.numbers[1]);
      else if (a.word == "pan") camera_.pan(a.numbers[0], a.numbers[1], height_);
      else if (a.word == "zoom") camera_.zoom(a.numbers[0]);
      else frame_selected();
      break;
    case V::Tool: set_autocomplete(parse_tool_name(a.word)); break;
    case V::WaitHints: editor_.wait_suggestions([this] { draw_frame(true); }); break;
    case V::Sleep: {
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(a.numbers[0]));
      while (std::chrono::steady_clock::now() < until) {
        draw_frame(true);
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      break;
    }
    case V::AcceptAll: accept_all(); break;
    case V::NextAlternative: next_alternative(true); break;
    case V::Undo: undo(); break;
    case V::Redo: redo(); break;
    case V::Save:
      save(a.word);
      editor_.wait_saves([this] { draw_frame(true); });  // a script's next line may read the file
      if (!editor_.last_save().ok) throw Error(editor_.last_save().error);
      break;
    case V::Export: export_gltf(a.word); break;
    case V::Open: open_session(a.word); break;
    case V::Import: import_mesh(a.word); break;
    case V::Screenshot: screenshot(a.word); break;
    case V::DumpHints: draw_frame(true); dump_hints(a.word); break;
    case V::Quit: break;
    case V::Detail: set_dyntopo_detail(a.numbers[0]); break;
    case V::Clone: apply_clone_option(editor_.clone.options, a.word); request_suggestions(); break;
    case V::Propagate: apply_propagate(editor_.push, a); request_suggestions(); break;
    case V::Gesture:
      if (a.word == "clear") clear_clone_gestures();
      else if (tools.autocomplete != SuggestionTool::Clone) throw Error("gesture: choose the clone tool first (tool clone)");
      else if (a.on) editor_.set_clone_gesture_through(a.word == "source", a.points);
      else {
        std::vector<Vec3> pixels = a.points;  // through the pointer handlers, as a drag in the window
        for (Vec3& p : pixels) p = Vec3(p.x() - canvas_x_, p.y() - canvas_y_, p.z());
        gesture_.clone_drag(a.word == "source", pixels);
      }
      break;
  }
}

void App::play_script() {
  for (const ScriptAction& a : script_) {
    if (a.verb == ScriptAction::Verb::Quit) return;
    try {
      run_action(a);
    } catch (const Error& e) {
      throw Error(opt_.script + ":" + std::to_string(a.line) + ": " + e.what());
    }
    editor_.maybe_autosave();
    draw_frame(true);
  }
}

// ====================================================================== run

int App::run() {
  if (!opt_.script.empty()) script_ = read_script(opt_.script);  // bad lines fail before anything runs
  editor_.load(opt_.session);
  if (recovery_pending() && (opt_.headless() || opt_.hide_ui)) {
    if (opt_.recover || opt_.discard_journal) editor_.recover(opt_.recover);
    else throw Error(recovery_text() + " Pass --recover to replay it or --discard-journal to drop it.");
  } else if (recovery_pending() && (opt_.recover || opt_.discard_journal)) {
    editor_.recover(opt_.recover);
  }
  init_window();
  editor_.enable_suggestions(true);
  frame_selected();
  request_suggestions();

  if (opt_.headless()) {
    play_script();
    editor_.wait_saves();
    if (!opt_.screenshot.empty()) {
      if (opt_.script.empty()) editor_.wait_suggestions([this] { draw_frame(true); });  // a screenshot of a session shows its hints
      for (int i = 0; i < opt_.frames; ++i) draw_frame(true);
      screenshot(opt_.screenshot);
    }
    return 0;
  }
  while (!glfwWindowShouldClose(window_)) {
    try {
      editor_.maybe_autosave();
    } catch (const std::exception& e) {
      editor_.set_status(std::string("autosave failed: ") + e.what());
    }
    draw_frame(false);
    if (!screenshot_request_.empty()) {
      const std::string path = std::move(screenshot_request_);
      screenshot_request_.clear();
      try {
        screenshot(path);
        editor_.set_status("wrote " + path);
      } catch (const std::exception& e) {
        editor_.set_status(std::string("screenshot failed: ") + e.what());
      }
    }
  }
  editor_.wait_saves();
  if (unsaved()) {
    // Nothing is lost: the journal (and autosave) stay, and the next start offers them.
    try {
      editor_.maybe_autosave(true);
      editor_.wait_saves();
    } catch (const std::exception& e) {
      std::cerr << "autosculpt-viewer: autosave failed: " << e.what() << "\n";
    }
    std::cerr << "autosculpt-viewer: unsaved changes are in " << editor_.journal().path()
              << "; the next start offers to recover them\n";
  }
  return 0;
}

int run_viewer(int argc, char** argv, std::unique_ptr<PressureSource> pressure) {
  ViewerOptions options;
  try {
    options = parse_viewer_options(argc, argv);
  } catch (const Error& e) {
    std::cerr << "autosculpt-viewer: " << e.what() << "\n" << viewer_usage();
    return 2;
  }
  if (options.help) {
    std::cout << viewer_usage();
    return 0;
  }
  try {
    App app(options, std::move(pressure));
    return app.run();
  } catch (const Error& e) {
    std::cerr << "autosculpt-viewer: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "autosculpt-viewer: internal error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace autosculpt::viewer
