#pragma once
// App: the viewer application over the editing layer (autosculpt/editing/).
// The Editor owns the document, the journal, the undo groups and the
// suggestions; the GestureController turns pointer drags into editing calls.
// App owns the window, camera, renderer and pen input; it maps pointer and
// key events (from GLFW, a pressure source or a script) to those calls and
// draws. It runs either interactively or headless (a script, then a screenshot).
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "autosculpt/editing/editor.h"
#include "autosculpt/editing/gesture_controller.h"
#include "camera.h"
#include "mesh_buffers.h"
#include "pressure_source.h"
#include "renderer.h"
#include "script_player.h"
#include "stroke_ribbons.h"
#include "tablet_input.h"
#include "viewer_options.h"

struct GLFWwindow;

namespace autosculpt::viewer {

using editing::CloneGestures;
using editing::PointerTool;
using editing::PushSettings;
using editing::ToolSettings;

struct TimelineSettings {
  bool playing = false;
  double fps = 12.0;
  bool onion = false;
  int onion_count = 1;
  bool wireframe = false;
  double play_time = 0.0;
};

class App : private editing::PointerView {
public:
  /// `pressure` (optional) gives pen pressure in interactive runs (examples/tablet/).
  explicit App(ViewerOptions options, std::unique_ptr<PressureSource> pressure = nullptr);
  ~App() override;
  /// Runs to the end; returns the exit code (0, or 2 for bad input).
  int run();

  // ---------------------------------------------------------------- what the panels show and change
  editing::Editor& editor() { return editor_; }
  /// Read-only: every change goes through editor().
  const SculptDocument& doc() const { return editor_.doc(); }
  ToolSettings& tools;
  CloneGestures& clone;
  PushSettings& push;
  TimelineSettings timeline;
  TabletInput tablet;
  const std::string& status() const { return editor_.status(); }
  const std::string& suggestion_status() const { return editor_.suggestion_status(); }
  bool suggestions_busy() const { return editor_.suggestions_busy(); }
  bool unsaved() const { return editor_.unsaved(); }
  const std::string& session_path() const { return editor_.session_path(); }
  const UploadStats* current_upload_stats() const;
  bool recovery_pending() const { return editor_.recovery_pending(); }
  const std::string& recovery_text() const { return editor_.recovery_text(); }
  int tablets() const { return pressure_ ? pressure_->devices() : 0; }
  double dyntopo_detail() const { return editor_.dyntopo_detail(); }
  int inbetween_preview_count() const { return editor_.inbetween_count(); }
  int inbetween_preview_index(int k) const { return editor_.inbetween_index(k); }
  int inbetween_preview() const { return inbetween_preview_; }
  void set_inbetween_preview(int k) { inbetween_preview_ = k; }
  std::vector<std::pair<int, std::size_t>> pushed_counts() const { return editor_.pushed_counts(); }
  int next_free_index() const { return editor_.next_free_index(); }

  // ---------------------------------------------------------------- actions (UI, keys, scripts)
  void go_to_frame(int timeline_index) { editor_.go_to_frame(timeline_index); }
  void add_frame(const std::string& start, int index, int source_index) { editor_.add_frame(start, index, source_index); }
  void accept_all() { editor_.accept_all(); }
  void next_alternative(bool forward = true) { editor_.next_alternative(forward); }
  void undo() { editor_.undo(); }
  void redo() { editor_.redo(); }
  void save(const std::string& path = {}) { editor_.save(path); }
  void save_as(const std::string& path);
  void open_session(const std::string& path);
  void export_gltf(const std::string& path) { editor_.export_gltf(path, timeline.fps); }
  void import_mesh(const std::string& path);
  void frame_selected();
  void set_autocomplete(std::optional<SuggestionTool> tool) { editor_.set_autocomplete(tool); }
  void set_dyntopo_detail(double detail);
  void recover(bool yes);
  void request_suggestions() { editor_.request_suggestions(); }
  void clear_clone_gestures() { editor_.clear_clone_gestures(); }

  // ---------------------------------------------------------------- input (framebuffer pixels)
  void pointer_down(double x, double y, int button, int mods);
  void pointer_move(double x, double y);
  void pointer_up(double x, double y, int button);
  void scroll(double dy);
  void key(int key, int mods);
  void pen(const PenEvent& e);

private:
  ViewerOptions opt_;
  editing::Editor editor_;
  editing::GestureController gesture_;
  std::unique_ptr<PressureSource> pressure_;

  GLFWwindow* window_ = nullptr;
  bool imgui_ = false;
  int win_w_ = 0, win_h_ = 0;         // framebuffer
  int canvas_x_ = 0, canvas_y_ = 0;   // canvas top-left in the framebuffer (pixels, y down)
  int width_ = 1, height_ = 1;        // canvas size
  static constexpr int kCanvasLeft = 306, kCanvasTop = 22, kCanvasBottom = 144;  // the panels' places (ui_panels.cpp)
  Camera camera_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<OffscreenTarget> offscreen_;
  struct FrameBuffers {
    const SculptMesh* mesh = nullptr;
    long epoch = -1;
    std::unique_ptr<MeshBuffers> buffers;
  };
  std::map<int, FrameBuffers> buffers_;  // by frame position
  UploadStats last_partial_;
  std::chrono::steady_clock::time_point last_draw_{};  // playback advances by the time between frames
  double last_frame_ms_ = 0;
  // AUTOSCULPT_VIEWER_TIMING set: the time from the App's construction to the first frame drawn, on stderr.
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  bool first_drawn_ = false;
  // The in-betweens' ghosts on the GPU, and which one is shown (-1: all).
  std::vector<std::unique_ptr<MeshBuffers>> inbetween_buffers_;
  const editing::InterpolationSuggestion* inbetween_buffers_for_ = nullptr;
  long inbetween_buffers_generation_ = -1;
  int inbetween_preview_ = -1;
  std::vector<ScriptAction> script_;
  std::string screenshot_request_;  // F12 in the interactive viewer: written after the frame
  int screenshot_seq_ = 0;

  // editing::PointerView, over the camera and the canvas
  void ray(double x, double y, Vec3& origin, Vec3& direction) const override;
  Vec3 unproject_on_plane(double x, double y, const Vec3& through) const override;
  Vec3 forward() const override { return camera_.forward(); }
  double width() const override { return width_; }
  double height() const override { return height_; }
  double pressure() const override { return tablet.pressure(); }

  void init_window();
  void shutdown_window();
  void camera_drag(const std::optional<editing::CameraDrag>& d);
  void render_scene();
  void draw_inbetween_preview();
  void append_clone_ribbons(std::vector<RibbonVertex>& ribbons) const;
  void update_canvas();
  void draw_frame(bool offscreen);
  void screenshot(const std::string& path);
  void dump_hints(const std::string& path);
  void play_script();
  void run_action(const ScriptAction& a);
  void tick_playback(double dt);
  bool interpolated_frame(int pos) const;
  friend void draw_ui(App& app);
};

/// The viewer's main: parses the command line, runs the App with `pressure`
/// (none: the mouse gives pressure 1). Exit codes: 0 done, 2 bad input with one
/// line on standard error, 1 an internal error. The tablet example calls it too.
int run_viewer(int argc, char** argv, std::unique_ptr<PressureSource> pressure = nullptr);

}  // namespace autosculpt::viewer
