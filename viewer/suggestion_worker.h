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
#include "autosculpt/core/session.h"

namespace autosculpt::viewer {

struct SuggestionRequest {
  std::shared_ptr<const Session> session;  ///< immutable snapshot
  int frame_pos = -1;                      ///< position in session->frames
  Tool tool = Tool::BrushHintAcross;
  std::string method = "semi-causal";
  int inbetweens = 3;  ///< interpolation: how many in-betweens
  long generation = 0;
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
};

class SuggestionWorker {
public:
  /// The function computing a request (compute() by default; tests inject
  /// slow or failing ones).
  using Compute = std::function<SuggestionResult(const SuggestionRequest&)>;
  explicit SuggestionWorker(Compute compute = {});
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

  /// The default computation: the across-frame predictor (predict.h) on the
  /// request's frame from the frame before it, as the ranked alternatives
  /// `method` first, then the identity baseline (cheap) as an alternative.
  static SuggestionResult predict_across(const SuggestionRequest& r);
  /// The manipulation hint (manipulation_hint.h) for the request's frame.
  static SuggestionResult manipulation(const SuggestionRequest& r);
  /// The brush hint within a frame (within_frame_hint.h), up to 3 alternatives.
  static SuggestionResult within_frame(const SuggestionRequest& r);
  /// Edit propagation (edit_propagation.h): the previous keyframe's strokes
  /// carried onto the request's frame.
  static SuggestionResult propagation(const SuggestionRequest& r);
  /// In-betweens (interpolation.h) of the request's frame and the next one
  /// (the one before it when it is the last).
  static SuggestionResult interpolation(const SuggestionRequest& r);
  /// The request's tool: one of the above (the default computation).
  static SuggestionResult compute(const SuggestionRequest& r);

private:
  Compute compute_;
  mutable std::mutex mu_;
  std::condition_variable cv_, idle_cv_;
  std::optional<SuggestionRequest> pending_;
  std::optional<SuggestionResult> done_;
  bool working_ = false, stop_ = false;
  std::thread thread_;
  void run();
};

}  // namespace autosculpt::viewer
