#pragma once
// Editor: the editing layer a host tool (the viewer, a Python binding, a
// Blender add-on) puts between its input and a SculptDocument. It takes every
// editing decision, so a host only maps its events to these calls and draws:
//
//  - the session on disk: load, save, save as, open, autosave, and the
//    journal (journal.h) that every change is appended to (fsync) before the
//    call returns, with recovery of an unfinished one;
//  - undo groups across frames: begin_group() / end_group() (or the Group
//    guard) make every document step in between one undo step, whichever
//    frames they touch and whichever frames they add (undo_history.h);
//  - the suggestions: the worker thread (suggestion_worker.h) asked after
//    every change, the lifecycle of what is shown (suggestion_lifecycle.h),
//    accepting all or part of it, the alternatives, the interpolation
//    tool's in-betweens, the workflow clone's gestures and the push of edit
//    propagation.
//
// Every path that changes the document goes through the Editor, which
// journals each operation as it is applied; nothing else may write to doc().
// Errors (bad input, a failed write) are autosculpt::Error; events that make
// no sense now (undo with nothing to undo, accept with nothing shown, a
// stale suggestion) change nothing and say why in status().
//
// Threads: the Editor is used from one thread; the suggestion worker
// computes on its own and is read by poll_suggestions(); the save worker
// (save_worker.h) writes saves and autosaves from snapshots and is read by
// poll_saves(). The Journal is shared with the save worker (its own lock).
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/autocomplete/workflow_clone.h"
#include "autosculpt/core/brush.h"
#include "autosculpt/editing/journal.h"
#include "autosculpt/editing/save_worker.h"
#include "autosculpt/editing/suggestion_lifecycle.h"
#include "autosculpt/editing/suggestion_worker.h"
#include "autosculpt/editing/undo_history.h"
#include "autosculpt/mesh/triangle_mesh.h"
#include "autosculpt/sculpt/sculpt_document.h"

namespace autosculpt::editing {

/// The dynamic-topology detail the editor accepts (DyntopoOptions::detail,
/// relative to the brush radius).
inline constexpr double kMinDyntopoDetail = 0.02, kMaxDyntopoDetail = 2.0;

/// What the pointer's primary button does on the shape.
enum class PointerTool { Brush, Select, Translate, Rotate, Scale };

struct ToolSettings {
  PointerTool pointer = PointerTool::Brush;
  BrushType brush = BrushType::Clay;
  double radius = 0.06;   ///< relative to the shape's bounding-box diagonal
  double strength = 0.5;
  uint8_t symmetry = 0;   ///< SymmetryAxis bits: each combination of mirror planes adds a mirrored stroke
  std::optional<SuggestionTool> autocomplete = SuggestionTool::BrushHintAcross;  ///< one active at a time, or none
  int inbetweens = 3;     ///< the interpolation tool's in-betweens
};

/// The workflow clone's gestures as the user drew them (frames by timeline
/// index, so adding frames does not move them) and the map's options.
struct CloneGestures {
  std::optional<CloneGesture> source, target;  ///< CloneGesture::frame holds a timeline index here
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

struct EditorOptions {
  bool suggestions = true;          ///< run the suggestion worker (off: no thread, no suggestions)
  double autosave_seconds = 60.0;   ///< maybe_autosave() writes at most this often (<= 0: only when forced)
  /// save() and maybe_autosave() take a snapshot and write it on a thread of
  /// their own (SaveWorker), so a host's frame never waits for the disk;
  /// poll_saves() takes their outcome. false: they write before returning
  /// (and save() throws Error when it cannot).
  bool background_saves = true;
  /// The undo history's memory bound (every frame's steps together): past
  /// it, the oldest steps are dropped first and history_notice() says so.
  std::size_t undo_memory_bytes = std::size_t(256) << 20;
  /// Frames away from the shown one keep their shapes in blocks shared with
  /// the frame they copy (SculptDocument::set_shape_sharing); false: each a
  /// plain mesh of its own (more memory; for comparison).
  bool share_frame_shapes = true;
  PredictMethod method = PredictMethod::SemiCausal;
  /// What the worker computes (SuggestionWorker::compute when empty; tests inject their own).
  SuggestionWorker::Compute compute;
  /// Which frames the worker gives meshes (the ones the tool reads, kept
  /// between requests; All: every frame, every request).
  FrameCompletion worker_frames = FrameCompletion::Needed;
  /// Diagnostics a person should see (a mesh cache not written, a recovery);
  /// standard error with the prefix "autosculpt: " when not set.
  std::function<void(const std::string&)> log;
};

/// Stable fingerprint (FNV-1a, hex, and the length) of bytes, for the journal's base check.
std::string fingerprint(const std::string& bytes);

class Editor {
public:
  explicit Editor(EditorOptions options = {});
  ~Editor();
  Editor(const Editor&) = delete;
  Editor& operator=(const Editor&) = delete;

  // ---------------------------------------------------------------- session files
  /// Loads a session file (its mesh cache where valid) and looks for its
  /// unfinished journal: recovery_pending() then says whether there is one
  /// to offer. Throws Error for a missing or malformed file.
  void load(const std::string& session_path);
  /// Opens another session; the current one's unsaved work stays in its
  /// journal. A bad file throws, changing nothing.
  void open_session(const std::string& path);
  bool recovery_pending() const { return recovery_.has_value(); }
  const std::string& recovery_text() const { return recovery_text_; }
  /// Replays the unfinished journal (yes) or discards it (a stale one is kept aside).
  void recover(bool yes);
  /// Saves to `path` (default: the session being edited; another path writes
  /// a copy). With background saves (the default) this takes a snapshot of
  /// the document and returns; the file written is exactly that snapshot,
  /// whatever is done meanwhile, and the changes made while it is written
  /// stay in the journal. The outcome comes with poll_saves(): status() says
  /// "saved ..." or, when the file cannot be written (disk full, read-only
  /// folder), one sentence naming it and the reason; the previous file is
  /// then as it was and the journal still holds every change.
  void save(const std::string& path = {});
  /// Saves to `path` and makes it the session being edited (waits for the
  /// saves in flight, then writes before returning; throws Error when it cannot).
  void save_as(const std::string& path);
  /// Writes an autosave and restarts the journal on it when due (or forced);
  /// in the background like save() (not while another save is in flight, unless forced).
  void maybe_autosave(bool force = false);
  /// Takes the outcome of the saves that finished (a host calls it every frame).
  void poll_saves();
  /// Blocks until every save in flight is written, and takes their outcomes;
  /// `tick` runs every 20 ms while waiting (a host keeps drawing).
  void wait_saves(const std::function<void()>& tick = {});
  /// Saves submitted whose outcome has not been taken yet.
  int saves_pending() const { return saver_ ? saver_->pending() : 0; }
  /// Timings of the last save taken (serialise, write, mesh cache: on the worker).
  const SaveOutcome& last_save() const { return last_save_; }
  void export_gltf(const std::string& path, double frame_rate);
  /// Adds a frame (at next_free_index()) from a mesh file.
  void import_mesh(const std::string& path);
  const std::string& session_path() const { return session_path_; }
  bool unsaved() const { return unsaved_; }
  const Journal& journal() const { return journal_; }

  // ---------------------------------------------------------------- the document
  SculptDocument& doc() { return *doc_; }
  const SculptDocument& doc() const { return *doc_; }
  /// Timeline index of the current frame (-1 when there is none).
  int current_index() const;
  /// Applies operations to the current frame as one undo step (journalled one by one).
  void commit(std::vector<Operation> ops);
  /// A drawn stroke with the tools' symmetry (its mirrored copies in the same undo step).
  void commit_stroke(Stroke stroke);
  void undo();
  void redo();
  /// Every document step between begin_group() and the matching end_group()
  /// is one undo step (nesting: the outermost pair counts). `label` names it
  /// on the status line ("undo (LABEL)").
  void begin_group(std::string label = {});
  void end_group();
  class Group {
  public:
    explicit Group(Editor& e, std::string label = {}) : e_(e) { e_.begin_group(std::move(label)); }
    ~Group() { e_.end_group(); }
    Group(const Group&) = delete;
    Group& operator=(const Group&) = delete;
  private:
    Editor& e_;
  };
  const UndoHistory& history() const { return history_; }
  /// What the last change dropped from the undo history to stay within
  /// EditorOptions::undo_memory_bytes ("" when nothing); also on the status line.
  const std::string& history_notice() const { return history_notice_; }

  void go_to_frame(int timeline_index);
  /// Makes frames[pos] current without asking for suggestions (playback).
  void show_frame(int pos);
  /// Adds a frame at timeline `index`: start "base", "copy" (of source_index,
  /// default the current frame) or "manipulation" (a copy, then the
  /// manipulation hint applied when the worker has it).
  void add_frame(const std::string& start, int index, int source_index = -1);
  /// A timeline index after every frame.
  int next_free_index() const;
  /// Throws Error outside [kMinDyntopoDetail, kMaxDyntopoDetail]. Rebuilds
  /// every frame (and drops the undo history).
  void set_dyntopo_detail(double detail);
  double dyntopo_detail() const { return doc_->options().dyntopo.detail; }

  /// Live feedback while brushing: applies a stroke segment as a document
  /// step that is neither journalled nor undoable; false when the engine
  /// refuses it. cancel_preview(n) takes n such steps back.
  bool apply_preview(const Stroke& segment);
  void cancel_preview(int steps);

  /// The tools' radius in world units (relative to the shape's bounding-box diagonal).
  double world_radius() const;
  Box3 shape_box() const;
  /// A stroke with the current tools through scene points, snapped to the
  /// surface (a freeform brush keeps all but the first point where it is).
  Stroke stroke_through(const std::vector<Vec3>& points) const;
  /// Bumped when frame positions or meshes may change wholesale (a host's GPU buffers).
  long layout_epoch() const { return epoch_; }

  // ---------------------------------------------------------------- suggestions
  ToolSettings tools;
  void set_autocomplete(std::optional<SuggestionTool> tool);
  /// Asks the worker for the current state (after settings changed).
  void request_suggestions();
  /// Takes the worker's newest result if it answers the newest request.
  void poll_suggestions();
  /// Waits until the worker is idle and its result is shown; `tick` runs
  /// while waiting (a host keeps drawing). Throws after 120 s.
  void wait_suggestions(const std::function<void()>& tick = {});
  bool suggestions_busy() const;
  /// Starts (or stops) the suggestion worker thread (EditorOptions::suggestions at construction).
  void enable_suggestions(bool on);
  const SuggestionSet& suggestions() const { return suggestions_; }
  const SuggestionLifecycle& lifecycle() const { return lifecycle_; }
  /// Per stroke of the active suggestion: under the selection brush.
  const std::vector<bool>& selected() const { return selected_; }
  void hover_selection(const Stroke& selection);
  void accept_all();
  /// The selection brush's stroke accepts the hinted strokes it passed over.
  void accept_selected(const Stroke& selection);
  void next_alternative(bool forward = true);
  /// The interpolation tool's in-betweens for the current state (nullptr when none).
  const InterpolationSuggestion* inbetweens() const;
  /// How many in-betweens are ready for the current frame, and the timeline index the k-th would get.
  int inbetween_count() const;
  int inbetween_index(int k) const;

  // ---------------------------------------------------------------- workflow clone and edit propagation push
  CloneGestures clone;
  PushSettings push;
  void clear_clone_gestures();
  /// Sets the source (or target) gesture from samples on the current frame;
  /// a bad gesture (too short) only sets status().
  void set_clone_gesture(bool source, const std::vector<Sample>& samples, double radius);
  /// The same through scene points, snapped to the surface (refused when a point is far off it).
  void set_clone_gesture_through(bool source, const std::vector<Vec3>& points);
  /// A gesture with its frame as a position in the session (nullopt when the frame is gone).
  std::optional<CloneGesture> clone_gesture_at(const std::optional<CloneGesture>& g) const;
  const std::vector<StrokeId>& clone_marked() const { return clone_marked_; }
  /// Strokes of the pushed suggestions ready for each timeline index.
  std::vector<std::pair<int, std::size_t>> pushed_counts() const;

  // ---------------------------------------------------------------- what a host shows
  const std::string& status() const { return status_; }
  void set_status(std::string s) { status_ = std::move(s); }
  const std::string& suggestion_status() const { return suggestion_status_; }
  struct Timing {
    double last_commit_ms = 0, last_suggestion_ms = 0, last_preview_ms = 0;
  };
  const Timing& timing() const { return timing_; }

private:
  EditorOptions opt_;
  std::string session_path_;
  std::unique_ptr<SculptDocument> doc_;
  Journal journal_;
  std::string base_hash_;
  bool unsaved_ = false;
  std::chrono::steady_clock::time_point last_autosave_;
  int ops_since_autosave_ = 0;
  int autosave_seq_ = 0;
  std::string current_autosave_;
  double settings_detail_;
  std::optional<JournalContents> recovery_;
  std::string recovery_text_;
  long epoch_ = 0;

  UndoHistory history_;
  int group_depth_ = 0;
  UndoHistory::Id group_ = -1;
  bool group_failed_ = false;

  std::unique_ptr<SaveWorker> saver_;
  long save_id_ = 0;
  SaveOutcome last_save_;
  SaveJob snapshot_job(SaveJob::Kind kind, const std::string& target);
  void submit_save(SaveJob job);
  void finish_save(const SaveOutcome& o, bool throw_on_error);

  std::unique_ptr<SuggestionWorker> worker_;
  SuggestionLifecycle lifecycle_;
  SuggestionSet suggestions_;
  std::vector<bool> selected_;
  std::optional<int> manipulation_pending_;
  std::optional<InterpolationSuggestion> interpolation_;
  long interpolation_generation_ = -1;
  std::vector<StrokeId> clone_marked_;
  std::vector<Suggestion> push_;
  long push_generation_ = -1;
  std::string status_, suggestion_status_, history_notice_;
  std::size_t history_dropped_ = 0;
  void bound_history();
  Timing timing_;

  void log(const std::string& s) const;
  void require_no_recovery() const;
  SculptOptions session_options() const;
  void read_settings();
  void journal_append(const JournalRecord& r);
  void journal_applied_op(int frame_index, const Operation& op);
  void record_steps(int index, int n);
  void clear_suggestions();
  void accept_indices(const Suggestion& s, const std::vector<std::size_t>& indices, bool with_manipulations);
  void accept_interpolation();
  void accept_push();
  void undo_group(UndoHistory::Id id);
  void redo_group(UndoHistory::Id id);
  void forget_clone_and_push();
};

}  // namespace autosculpt::editing
