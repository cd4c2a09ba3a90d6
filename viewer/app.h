#pragma once
// App: the viewer application. It owns the document being sculpted, the
// journal, the camera and renderer, the suggestion worker and the tool
// settings; turns pointer and key events (from GLFW, from the tablet module
// or from a script) into library calls; and runs either interactively or
// headless (a script, then a screenshot).
//
// Every path that changes the document goes through commit(), which applies
// the operations, appends them to the journal (fsync) and asks the worker for
// new suggestions; nothing else writes to the document.
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/sculpt/sculpt_document.h"
#include "camera.h"
#include "journal.h"
#include "mesh_buffers.h"
#include "renderer.h"
#include "script_player.h"
#include "suggestion_worker.h"
#include "tablet_input.h"
#include "tablet_xi2.h"
#include "viewer_options.h"

struct GLFWwindow;

namespace autosculpt::viewer {

/// What the left button does on the shape.
enum class PointerTool { Brush, Select, Translate, Rotate, Scale };

struct ToolSettings {
  PointerTool pointer = PointerTool::Brush;
  BrushType brush = BrushType::Clay;
  double radius = 0.06;   ///< relative to the shape's bounding-box diagonal
  double strength = 0.5;
  uint8_t symmetry = 0;   ///< SymmetryAxis bits
  std::optional<SuggestionTool> autocomplete = SuggestionTool::BrushHintAcross;  ///< one active at a time, or none
};

/// The workflow clone's gestures as the user drew them (frames by timeline
/// index, so adding frames does not move them) and the map's options.
struct CloneGestures {
  std::optional<autosculpt::CloneGesture> source, target;  ///< CloneGesture::frame holds a timeline index here
  CloneOptions options;
};

/// Edit propagation: pull the previous keyframe's strokes (default) or push
/// this frame's strokes to other frames and along similar strokes.
struct PushSettings {
  bool push = false;
  std::vector<int> frames;  ///< timeline indices to push to
  bool within = false;      ///< also along the similar strokes of this frame
  int last = 0;             ///< push only the frame's last N strokes (0: the library's choice)
};

struct TimelineSettings {
  bool playing = false;
  double fps = 12.0;
  int inbetweens = 3;     ///< for the interpolation tool
  bool onion = false;
  int onion_count = 1;
  bool wireframe = false;
  double play_time = 0.0;
};

class App {
public:
  explicit App(ViewerOptions options);
  ~App();
  /// Runs to the end; returns the exit code (0, or 2 for bad input).
  int run();

  // ---------------------------------------------------------------- state the UI shows
  SculptDocument& doc() { return *doc_; }
  ToolSettings tools;
  TimelineSettings timeline;
  TabletInput tablet;
  const SuggestionSet& suggestions() const { return suggestions_; }
  const std::string& status() const { return status_; }
  const std::string& suggestion_status() const { return suggestion_status_; }
  bool suggestions_busy() const { return worker_ && worker_->busy(); }
  bool unsaved() const { return unsaved_; }
  const std::string& session_path() const { return session_path_; }
  const UploadStats* current_upload_stats() const;
  bool recovery_pending() const { return recovery_.has_value(); }
  const std::string& recovery_text() const { return recovery_text_; }
  int tablets() const { return xi2_ ? xi2_->devices() : 0; }

  // ---------------------------------------------------------------- actions (UI, keys, scripts)
  void go_to_frame(int timeline_index);
  void add_frame(const std::string& start, int index, int source_index);
  void accept_all();
  void next_alternative(bool forward = true);
  void undo();
  void redo();
  void save(const std::string& path = {});
  /// Saves to `path` and makes it the session being edited (its journal and
  /// autosaves from then on; the old file's journal and autosaves go, since
  /// the new file holds their work). save(path) writes a copy instead.
  void save_as(const std::string& path);
  /// Opens another session (its unfinished journal, if any, is offered for recovery).
  void open_session(const std::string& path);
  void export_gltf(const std::string& path);
  void import_mesh(const std::string& path);
  void frame_selected();
  void set_autocomplete(std::optional<SuggestionTool> tool);
  /// The dynamic-topology detail the brushes use (the longest edge a stroke
  /// leaves, relative to the brush radius: scale-free). The session format
  /// stores no engine settings, so it lives in SESSION + ".viewer.json"
  /// (written on save) and in the journal; changing it rebuilds every frame
  /// with it (a session replays with one setting) and drops the undo history.
  /// Throws Error outside [kMinDyntopoDetail, kMaxDyntopoDetail].
  void set_dyntopo_detail(double detail);
  double dyntopo_detail() const { return doc_->options().dyntopo.detail; }
  /// The interpolation tool's in-betweens before A adds them (drawn as light-purple
  /// ghosts): how many are ready for the current frame (0: none), the timeline
  /// index the k-th would get, and which one is previewed (-1: all).
  int inbetween_preview_count() const;
  int inbetween_preview_index(int k) const;
  int inbetween_preview() const { return inbetween_preview_; }
  void set_inbetween_preview(int k) { inbetween_preview_ = k; }
  void recover(bool yes);
  void request_suggestions();
  int next_free_index() const;

  // ---------------------------------------------------------------- workflow clone and edit propagation push
  CloneGestures clone;
  PushSettings push;
  /// Forgets both clone gestures (Escape, the panel's button, `gesture clear`).
  void clear_clone_gestures();
  /// Sets the source (or target) gesture from samples on the current frame's
  /// surface; a bad gesture (too short) only sets a status message.
  void set_clone_gesture(bool source, const std::vector<Sample>& samples, double radius);
  /// Strokes of the pushed suggestions ready for each timeline index (for the panel).
  std::vector<std::pair<int, std::size_t>> pushed_counts() const;

  // ---------------------------------------------------------------- input (framebuffer pixels)
  void pointer_down(double x, double y, int button, int mods);
  void pointer_move(double x, double y);
  void pointer_up(double x, double y, int button);
  void scroll(double dy);
  void key(int key, int mods);
  void pen(const PenEvent& e);

private:
  ViewerOptions opt_;
  std::string session_path_;
  std::unique_ptr<SculptDocument> doc_;
  Journal journal_;
  std::string base_hash_;  // fingerprint of the file the journal's records apply to
  bool unsaved_ = false;
  std::chrono::steady_clock::time_point last_autosave_;
  int ops_since_autosave_ = 0;
  int autosave_seq_ = 0;
  std::string current_autosave_;  // the autosave the journal is based on (empty: the session)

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
  long epoch_ = 0;                        // bumped when frame positions or meshes may change wholesale
  UploadStats last_partial_;
  std::chrono::steady_clock::time_point last_draw_{};  // playback advances by the time between frames
  double last_frame_ms_ = 0, last_commit_ms_ = 0, last_suggestion_ms_ = 0;  // measured, for dump_hints
  double last_preview_ms_ = 0;  // the last brushing segment applied as live feedback (dump_hints)

  std::unique_ptr<SuggestionWorker> worker_;
  long generation_ = 0;
  SuggestionSet suggestions_;
  std::vector<bool> selected_;  // per stroke of the active suggestion (selection brush hover)
  std::string suggestion_status_, status_;

  std::unique_ptr<Xi2Tablet> xi2_;

  // undo groups: viewer actions that made several document steps (symmetry, accept all)
  std::map<int, std::vector<int>> undo_groups_, redo_groups_;  // by timeline index

  // the gesture in progress
  struct PointerGesture {
    enum class Kind { None, Stroke, Select, Manipulate, Orbit, Pan, Clone } kind = Kind::None;
    Stroke stroke;
    Vec3 anchor = Vec3::Zero();
    double x0 = 0, y0 = 0, lx = 0, ly = 0;
    int preview_steps = 0;  // document steps applied as live feedback, undone at the end
  } gesture_;
  void preview_segment();
  void cancel_preview();

  // Timeline index of a frame added "from the manipulation hint" whose hint
  // the worker is computing; applied when the result arrives.
  std::optional<int> manipulation_pending_;
  // The interpolation tool's in-betweens, for document generation interpolation_generation_.
  std::optional<InterpolationSuggestion> interpolation_;
  long interpolation_generation_ = -1;
  void accept_interpolation();
  // The in-betweens' ghosts on the GPU (for interpolation_generation_), and which one is shown.
  std::vector<std::unique_ptr<MeshBuffers>> inbetween_buffers_;
  long inbetween_buffers_generation_ = -1;
  int inbetween_preview_ = -1;
  void draw_inbetween_preview(int pos);
  // Frames added together (the in-betweens): one undo step, kept in undo_groups_
  // of the frame they were added from as the marker -(group + 1).
  struct FrameGroup {
    int anchor = -1;            // timeline index of the frame the group's undo step belongs to
    std::vector<int> indices;   // the frames added
    std::vector<Keyframe> removed;  // while undone: the frames as they were
  };
  std::vector<FrameGroup> frame_groups_;
  // The detail SESSION.viewer.json gives (what a document loaded from the session or its autosave starts with).
  double settings_detail_ = DyntopoOptions().detail;
  SculptOptions session_options() const;
  void read_settings();
  void write_settings(const std::string& session_path);
  void undo_frame_group(int group);
  void redo_frame_group(int group);

  // Workflow clone: the strokes the source gesture marked (from the worker),
  // whether the gesture being drawn is a source, and a script's forced choice.
  std::vector<StrokeId> clone_marked_;
  bool clone_drawing_source_ = false;
  std::optional<bool> clone_role_override_;
  bool start_clone_gesture(const Sample& first, int mods);
  void finish_clone_gesture(const Stroke& drawn);
  void append_clone_ribbons(std::vector<RibbonVertex>& ribbons) const;
  std::optional<autosculpt::CloneGesture> clone_gesture_at(const std::optional<autosculpt::CloneGesture>& g) const;
  // Edit propagation push: the worker's per-frame suggestions for generation push_generation_.
  std::vector<Suggestion> push_;
  long push_generation_ = -1;
  void accept_push();
  // Undo groups over several frames (a push): an entry kMultiFrameGroup + k in
  // a frame's undo_groups_ / redo_groups_ (far above any step count) stands for
  // multi_groups_[k], (timeline index, steps) per frame; it sits on every frame
  // the push touched, so undo on any of them takes the whole push back.
  static constexpr int kMultiFrameGroup = 1 << 24;
  std::map<int, std::vector<std::pair<int, int>>> multi_groups_;
  int next_multi_group_ = 1;
  void undo_redo_multi(int index, bool undo);
  void run_clone_action(const ScriptAction& a);  // gesture, clone, propagate
  void forget_clone_and_push();

  std::optional<JournalContents> recovery_;
  std::string recovery_text_;

  // script playback
  std::vector<ScriptAction> script_;

  void load();
  void init_window();
  void shutdown_window();
  void commit(std::vector<Operation> ops);
  void accept_indices(const Suggestion& s, const std::vector<std::size_t>& indices, bool with_manipulations);
  void journal_append(const JournalRecord& r);
  /// Journals an operation just applied to the frame with timeline index
  /// `frame_index`; when the write fails, undoes it in the document and rethrows.
  void journal_applied_op(int frame_index, const Operation& op);
  void maybe_autosave(bool force = false);
  double world_radius() const;
  Box3 shape_box() const;
  std::optional<Sample> surface_sample(double x, double y) const;
  void finish_gesture(double x, double y);
  void poll_suggestions();
  void update_selection_hover();
  void render(bool offscreen);
  void render_scene();
  void update_canvas();
  void draw_frame(bool offscreen);
  void screenshot(const std::string& path);
  std::string screenshot_request_;  // F12 in the interactive viewer: written after the frame
  int screenshot_seq_ = 0;
  void dump_hints(const std::string& path);
  void play_script();
  void run_action(const ScriptAction& a);
  void wait_hints();
  void tick_playback(double dt);
  bool interpolated_frame(int pos) const;
  friend void draw_ui(App& app);
};

/// Stable fingerprint (FNV-1a, hex) of bytes, for the journal's base check.
std::string fingerprint(const std::string& bytes);

/// A GLFW key code and modifier bits from a script key name ("ctrl+shift+z",
/// "a", "tab", "space", "left"); false for an unknown name.
bool parse_key_name(const std::string& name, int& key, int& mods);

}  // namespace autosculpt::viewer
