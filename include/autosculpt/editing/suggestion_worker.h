#pragma once
// SuggestionWorker: computes suggestions on a thread of its own, so the UI
// never waits for the predictor. The UI posts a request (a snapshot of the
// session and the frame) after every change; the worker always works on the
// newest request (older pending ones are dropped) and the UI picks up the
// result when it is ready, discarding results for a document state that has
// changed since (generation numbers).
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "autosculpt/autocomplete/interpolation.h"
#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/autocomplete/workflow_clone.h"
#include "autosculpt/core/session.h"
#include "autosculpt/sculpt/frame_shape.h"
#include "autosculpt/sculpt/apply_stroke.h"
#include "autosculpt/predict/predictor.h"

namespace autosculpt::editing {

/// Which frames the worker gives meshes before computing a request.
enum class FrameCompletion {
  /// The frames the request's tool reads (frames_needed()): their
  /// current_mesh, and the start_mesh of the request's own frames; the
  /// others may have none. What it read (from shared blocks, the mesh cache
  /// or a replay) is kept until the next request, reused while the frame
  /// and the frames it copies are unchanged, then let go.
  Needed,
  /// Every frame, made again for every request (what the worker did before;
  /// for a Compute that reads any frame).
  All
};

struct SuggestionRequest {
  /// Immutable snapshot. Frames without start_mesh / current_mesh (not
  /// built by the editor yet: SculptDocument::built_frames()) are made on
  /// the worker before computing (FrameCompletion): from `shapes`, the mesh
  /// cache of `session_path`, or a replay with `sculpt`.
  std::shared_ptr<const Session> session;
  /// Shapes of the frames that come without meshes (shared blocks, or the
  /// edited frame's arrays: SculptDocument::built_frames(shapes)):
  /// materialised on the worker.
  std::vector<FrameShape> shapes;
  SculptOptions sculpt;
  std::string session_path;  ///< the session's file: missing frames come from its mesh cache where valid
  int frame_pos = -1;                      ///< position in session->frames
  SuggestionTool tool = SuggestionTool::BrushHintAcross;
  PredictMethod method = PredictMethod::SemiCausal;
  int inbetweens = 3;  ///< interpolation: how many in-betweens
  long generation = 0;

  // The workflow clone: the gestures (CloneGesture::frame is a position in
  // session->frames) and the map's options. No source: nothing to clone yet.
  std::optional<CloneGesture> clone_source, clone_target;
  CloneOptions clone;

  // Edit propagation: push the request's frame's strokes (instead of pulling
  // the previous keyframe's) to the frames at positions push_to and, when
  // push_within, along the similar strokes of the frame itself.
  bool push = false;
  std::vector<int> push_to;
  bool push_within = false;
  std::vector<StrokeId> push_strokes;  ///< the strokes pushed (empty: the library's default choice)
};

/// The interpolation tool's result: in-betweens of frames[pos_a] and frames[pos_b].
struct InterpolationSuggestion {
  int pos_a = -1, pos_b = -1;
  InterpolationMethod method = InterpolationMethod::Auto;
  std::vector<InBetween> frames;  ///< at t = k / (count + 1), k = 1..count
};

struct SuggestionResult {
  long generation = 0;
  SuggestionSet suggestions;  ///< empty when the tool has nothing to suggest
  std::string error;          ///< why there is no suggestion (empty when fine)
  double elapsed_ms = 0.0;
  std::optional<InterpolationSuggestion> interpolation;  ///< the interpolation tool's in-betweens
  /// What the panel says when it is more than the counts (clone, push); empty: the default line.
  std::string summary;
  /// The workflow clone: the source strokes the source gesture marked.
  std::vector<StrokeId> clone_marked;
  /// Edit propagation push: one suggestion per frame that gets strokes (the
  /// request's frame too, for the within-frame part), accepted together.
  std::vector<Suggestion> push;
};

/// The positions of the frames whose meshes the request's tool reads: its
/// frame, the ones before and after it (the across-frame predictor, edit
/// propagation, the manipulation hint, interpolation), the push targets and
/// the clone gestures' frames.
std::vector<bool> frames_needed(const SuggestionRequest& r);

class SuggestionWorker {
public:
  /// The function computing a request (compute() by default; tests inject
  /// slow or failing ones).
  using Compute = std::function<SuggestionResult(const SuggestionRequest&)>;
  explicit SuggestionWorker(Compute compute = {}, FrameCompletion frames = FrameCompletion::Needed);
  ~SuggestionWorker();
  SuggestionWorker(const SuggestionWorker&) = delete;
  SuggestionWorker& operator=(const SuggestionWorker&) = delete;

  /// Replaces any pending request; returns at once.
  void request(SuggestionRequest r);
  /// The newest finished result not taken yet.
  std::optional<SuggestionResult> take();
  /// True while a request is pending or being computed.
  bool busy() const;
  /// Blocks until idle or `timeout_ms` passed; true when idle.
  bool wait_idle(int timeout_ms);

  /// The across-frame brush hint on the request's frame, cold (a fresh
  /// BrushHintTool per request: the predictor from the frame before it, or
  /// from an earlier one the frame's strokes repeat, plus the within-frame
  /// element), as the ranked alternatives `method` first, then the identity
  /// baseline (cheap) as an alternative. A worker made without a Compute of its own does not call
  /// this for the across-frame hint: it keeps the predictor warm between
  /// requests (BrushHintTool: the matcher, the caches and the deformation
  /// carried from the last request while the source frame is unchanged), the
  /// same hints for a request computed from scratch as this gives, and an
  /// update per stroke instead of a cold prediction.
  static SuggestionResult predict_across(const SuggestionRequest& r);
  /// The manipulation hint (manipulation_hint.h) for the request's frame.
  static SuggestionResult manipulation(const SuggestionRequest& r);
  /// The brush hint within a frame (within_frame_hint.h), up to 3 alternatives.
  static SuggestionResult within_frame(const SuggestionRequest& r);
  /// Edit propagation (edit_propagation.h): the previous keyframe's strokes
  /// carried onto the request's frame.
  static SuggestionResult propagation(const SuggestionRequest& r);
  /// Edit propagation push (edit_propagation.h): the request's frame's
  /// strokes (push_strokes, or the library's default) onto the frames at
  /// push_to and, when push_within, along the frame's similar strokes.
  static SuggestionResult propagation_push(const SuggestionRequest& r);
  /// The workflow clone (workflow_clone.h): the strokes under clone_source
  /// mapped onto clone_target, through CloneTool (set_source, set_target).
  static SuggestionResult clone(const SuggestionRequest& r);
  /// In-betweens (interpolation.h) of the request's frame and the next one
  /// (the one before it when it is the last).
  static SuggestionResult interpolation(const SuggestionRequest& r);
  /// The request's tool: one of the above (the default computation).
  static SuggestionResult compute(const SuggestionRequest& r);

private:
  bool default_compute_ = false;  ///< no Compute given: the warm across-frame predictor below
  Compute compute_;
  FrameCompletion frames_;
  struct Kept;                  // the frames read for the last request (worker thread only)
  std::unique_ptr<Kept> kept_;
  struct Warm;                  // the warm across-frame predictor (worker thread only)
  std::unique_ptr<Warm> warm_;
  SuggestionResult predict_across_warm(const SuggestionRequest& r);
  mutable std::mutex mu_;
  std::condition_variable cv_, idle_cv_;
  std::optional<SuggestionRequest> pending_;
  std::optional<SuggestionResult> done_;
  bool working_ = false, stop_ = false;
  std::thread thread_;
  void run();
};

}  // namespace autosculpt::editing
