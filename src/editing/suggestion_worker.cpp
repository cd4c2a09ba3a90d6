#include "autosculpt/editing/suggestion_worker.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <functional>
#include <map>

#include "autosculpt/autocomplete/brush_hint.h"
#include "autosculpt/autocomplete/edit_propagation.h"
#include "autosculpt/autocomplete/manipulation_hint.h"
#include "autosculpt/autocomplete/within_frame_hint.h"
#include "autosculpt/predict/predictor.h"
#include "autosculpt/editing/accept_suggestion.h"
#include "autosculpt/sculpt/frame_cache.h"
#include "autosculpt/sculpt/sculpt_document.h"

namespace autosculpt::editing {

namespace {

int copy_source_of(const Session& s, std::size_t i) {
  const Keyframe& f = s.frames[i];
  if (f.start.kind != StartShape::Kind::Copy) return -1;
  for (std::size_t j = 0; j < i; ++j)
    if (s.frames[j].index == f.start.copy_of) return static_cast<int>(j);
  return -1;
}

// FrameCompletion::All: every frame the editor had not built, replayed or
// read from the cache on this thread, for every request.
void complete_all(SuggestionRequest& r) {
  bool shapes = false;
  for (const FrameShape& b : r.shapes) shapes = shapes || b.present();
  if (shapes) {
    Session copy = *r.session;
    complete_frames(copy, r.shapes);
    r.session = std::make_shared<const Session>(std::move(copy));
    r.shapes.clear();
  }
  std::vector<bool> built;
  bool missing = false;
  for (const Keyframe& f : r.session->frames) {
    built.push_back(f.start_mesh && f.current_mesh);
    missing = missing || !built.back();
  }
  if (!missing) return;
  Session copy = *r.session;
  if (!r.session_path.empty()) {
    // From the mesh cache where it is valid (its keys come from this copy's
    // operations, so an edited frame misses and is replayed).
    ReplayOptions ro;
    ro.sculpt = r.sculpt;
    FrameLoader loader(copy, r.session_path, ro);
    for (std::size_t i = 0; i < built.size(); ++i)
      if (built[i]) {
        copy.frames[i].start_mesh = r.session->frames[i].start_mesh;
        copy.frames[i].current_mesh = r.session->frames[i].current_mesh;
        loader.mark_loaded(static_cast<int>(i));
      }
    for (std::size_t i = 0; i < built.size(); ++i)
      if (!built[i]) loader.load(static_cast<int>(i));
    r.session = std::make_shared<const Session>(std::move(copy));
    return;
  }
  SculptDocument doc(std::move(copy), r.sculpt, built);
  r.session = std::make_shared<const Session>(doc.session());
}

}  // namespace

std::vector<bool> frames_needed(const SuggestionRequest& r) {
  const int n = r.session ? static_cast<int>(r.session->frames.size()) : 0;
  std::vector<bool> need(static_cast<std::size_t>(n), false);
  auto add = [&](int p) {
    if (p >= 0 && p < n) need[static_cast<std::size_t>(p)] = true;
  };
  if (r.frame_pos >= 0 && r.frame_pos < n) {
    add(r.frame_pos);
    add(r.frame_pos - 1);
    add(r.frame_pos + 1);
  }
  for (int p : r.push_to) add(p);
  if (r.clone_source) add(r.clone_source->frame);
  if (r.clone_target) add(r.clone_target->frame);
  return need;
}

// What the worker read for its last request, reused by the next one: meshes
// materialised from shared blocks (by the blocks, held here so their
// address is not reused), and frames read from the cache or replayed (by the
// frame's cache key: its operations, its start chain's and the engine's).
struct SuggestionWorker::Kept {
  std::map<const BlockMesh*, std::pair<std::shared_ptr<const BlockMesh>, std::shared_ptr<const TriangleMesh>>> blocks;
  std::string path;
  std::map<std::uint64_t, std::shared_ptr<const TriangleMesh>> by_key;
};

namespace {

// FrameCompletion::Needed: only the frames the tool reads, reusing what the
// last request read while it is unchanged.
template <class Kept>
void complete_needed(SuggestionRequest& r, Kept& kept) {
  const Session& in = *r.session;
  const std::size_t n = in.frames.size();
  const std::vector<bool> need = frames_needed(r);
  std::vector<bool> need_current = need;  // the frames they copy give their start
  for (std::size_t i = 0; i < n; ++i) {
    const int q = need[i] ? copy_source_of(in, i) : -1;
    if (q >= 0) need_current[static_cast<std::size_t>(q)] = true;
  }
  Kept next;
  next.path = r.session_path;
  bool missing = false;
  for (std::size_t i = 0; i < n; ++i)
    missing = missing || (need_current[i] && !in.frames[i].current_mesh) || (need[i] && !in.frames[i].start_mesh);
  if (!missing) {
    kept = std::move(next);
    return;
  }
  Session copy = in;
  // 1. From the shapes the editor handed over (shared blocks, the frame being sculpted).
  for (std::size_t i = 0; i < n && i < r.shapes.size(); ++i) {
    Keyframe& f = copy.frames[i];
    const FrameShape& shape = r.shapes[i];
    if (!need_current[i] || f.current_mesh || !shape.present()) continue;
    if (shape.blocks) {
      auto it = kept.blocks.find(shape.blocks.get());
      std::shared_ptr<const TriangleMesh> m =
          it != kept.blocks.end() ? it->second.second : std::make_shared<const TriangleMesh>(shape.materialise());
      next.blocks[shape.blocks.get()] = {shape.blocks, m};
      f.current_mesh = std::move(m);
    } else {
      f.current_mesh = std::make_shared<const TriangleMesh>(shape.materialise());
    }
  }
  // 2. Frames the editor had not built: kept from the last request, else the cache or a replay.
  bool unbuilt = false;
  for (std::size_t i = 0; i < n; ++i) unbuilt = unbuilt || (need_current[i] && !copy.frames[i].current_mesh);
  if (unbuilt && r.session_path.empty()) {
    // No file, no cache: replay on a document of the copy (every frame it needs).
    std::vector<bool> built;
    for (const Keyframe& f : copy.frames) built.push_back(f.start_mesh && f.current_mesh);
    SculptDocument doc(std::move(copy), r.sculpt, built);
    copy = doc.session();
    unbuilt = false;
  }
  if (unbuilt) {
    const std::vector<std::uint64_t> keys = frame_cache_keys(copy, r.sculpt);
    const bool same_file = kept.path == r.session_path;
    for (std::size_t i = 0; i < n; ++i) {
      if (!need_current[i] || copy.frames[i].current_mesh || !same_file) continue;
      auto it = kept.by_key.find(keys[i]);
      if (it != kept.by_key.end()) copy.frames[i].current_mesh = it->second;
    }
    bool read = false;  // anything the last request did not read already
    for (std::size_t i = 0; i < n; ++i) read = read || (need_current[i] && !copy.frames[i].current_mesh);
    if (read) {
      Session work = copy;  // the loader clears its session's meshes: its own copy
      ReplayOptions ro;
      ro.sculpt = r.sculpt;
      FrameLoader loader(work, r.session_path, ro);
      for (std::size_t i = 0; i < n; ++i) {
        work.frames[i].start_mesh = copy.frames[i].start_mesh;
        work.frames[i].current_mesh = copy.frames[i].current_mesh;
        if (copy.frames[i].current_mesh) loader.mark_current_loaded(static_cast<int>(i));
        if (copy.frames[i].current_mesh && copy.frames[i].start_mesh) loader.mark_loaded(static_cast<int>(i));
      }
      for (std::size_t i = 0; i < n; ++i)
        if (need_current[i] && !copy.frames[i].current_mesh) {
          loader.load_current(static_cast<int>(i));
          copy.frames[i].current_mesh = work.frames[i].current_mesh;
        }
    }
    for (std::size_t i = 0; i < n; ++i)
      if (need_current[i]) next.by_key[keys[i]] = copy.frames[i].current_mesh;
  }
  // 3. The starts of the frames the tool reads.
  for (std::size_t i = 0; i < n; ++i) {
    Keyframe& f = copy.frames[i];
    if (!need[i] || f.start_mesh) continue;
    switch (f.start.kind) {
      case StartShape::Kind::Base: f.start_mesh = copy.base_mesh(); break;
      case StartShape::Kind::Mesh: f.start_mesh = f.start.mesh.mesh; break;
      case StartShape::Kind::Copy: {
        const int q = copy_source_of(copy, i);
        if (q >= 0) f.start_mesh = copy.frames[static_cast<std::size_t>(q)].current_mesh;
        break;
      }
    }
  }
  kept = std::move(next);
  r.session = std::make_shared<const Session>(std::move(copy));
  r.shapes.clear();
}

}  // namespace

// The across-frame predictor kept between requests, for the method it was made with.
struct SuggestionWorker::Warm {
  PredictMethod method = PredictMethod::SemiCausal;
  std::unique_ptr<BrushHintTool> tool;
};

SuggestionWorker::SuggestionWorker(Compute compute, FrameCompletion frames)
    : default_compute_(!compute),
      compute_(compute ? std::move(compute) : Compute(&SuggestionWorker::compute)),
      frames_(frames),
      kept_(std::make_unique<Kept>()),
      warm_(std::make_unique<Warm>()),
      thread_([this] { run(); }) {}

SuggestionWorker::~SuggestionWorker() {
  {
    std::lock_guard<std::mutex> l(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void SuggestionWorker::request(SuggestionRequest r) {
  {
    std::lock_guard<std::mutex> l(mu_);
    pending_ = std::move(r);
  }
  cv_.notify_all();
}

std::optional<SuggestionResult> SuggestionWorker::take() {
  std::lock_guard<std::mutex> l(mu_);
  std::optional<SuggestionResult> r = std::move(done_);
  done_.reset();
  return r;
}

bool SuggestionWorker::busy() const {
  std::lock_guard<std::mutex> l(mu_);
  return working_ || pending_.has_value();
}

bool SuggestionWorker::wait_idle(int timeout_ms) {
  std::unique_lock<std::mutex> l(mu_);
  return idle_cv_.wait_for(l, std::chrono::milliseconds(timeout_ms), [&] { return !working_ && !pending_; });
}

void SuggestionWorker::run() {
  for (;;) {
    SuggestionRequest r;
    {
      std::unique_lock<std::mutex> l(mu_);
      cv_.wait(l, [&] { return stop_ || pending_.has_value(); });
      if (stop_) return;
      r = std::move(*pending_);
      pending_.reset();
      working_ = true;
    }
    SuggestionResult res;
    try {
      if (r.session) {
        if (frames_ == FrameCompletion::All) complete_all(r);
        else complete_needed(r, *kept_);
      }
      const bool warm = default_compute_ && r.tool == SuggestionTool::BrushHintAcross && r.method != PredictMethod::Identity;
      res = warm ? predict_across_warm(r) : compute_(r);
    } catch (const std::exception& e) {
      res = SuggestionResult();
      res.error = e.what();
    }
    res.generation = r.generation;
    {
      std::lock_guard<std::mutex> l(mu_);
      done_ = std::move(res);
      working_ = false;
    }
    idle_cv_.notify_all();
  }
}

namespace {

// The across-frame tool's result for r: the method's suggestion (`best`,
// called once the request is checked) ranked first, the identity baseline
// (cheap) as the alternative.
SuggestionResult across_result(const SuggestionRequest& r, const std::function<Suggestion()>& best) {
  SuggestionResult res;
  if (!r.session || r.frame_pos < 0 || r.frame_pos >= static_cast<int>(r.session->frames.size())) {
    res.error = "no frame to suggest for";
    return res;
  }
  if (r.tool != SuggestionTool::BrushHintAcross) {
    res.error = std::string(to_string(r.tool)) + " is not in this build";
    return res;
  }
  const auto t0 = std::chrono::steady_clock::now();
  // In the first frame only the within-frame repetition (BrushHintTool's
  // merge) has something to offer.
  Suggestion first = best();
  first.score = 1.0;
  if (!first.empty()) res.suggestions.alternatives.push_back(std::move(first));
  if (r.frame_pos == 0) {
    if (res.suggestions.empty())
      res.error = "the first frame has no earlier frame to predict from (and no repeated pattern yet)";
    res.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }
  if (r.method != PredictMethod::Identity) {
    PredictOptions o;
    o.method = PredictMethod::Identity;
    const int index = r.session->frames[static_cast<std::size_t>(r.frame_pos)].index;
    Suggestion alt = suggestion_from_hints(predict(*r.session, index, o), r.frame_pos, r.tool);
    alt.score = 0.5;
    if (!alt.empty()) res.suggestions.alternatives.push_back(std::move(alt));
  }
  res.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace

namespace {
// The brush hint's options for a request's method (the identity baseline has no tool).
BrushHintOptions hint_options(PredictMethod method) {
  BrushHintOptions o;
  o.predictor.similarity.neighbourhood = method == PredictMethod::Causal ? Neighbourhood::Causal : Neighbourhood::SemiCausal;
  return o;
}
}  // namespace

SuggestionResult SuggestionWorker::predict_across(const SuggestionRequest& r) {
  return across_result(r, [&r] {
    // What BrushHintTool gives from scratch (the across-frame hints, the
    // source frame chosen among the earlier ones, the within-frame element
    // where they do not cover it); the identity baseline by predict().
    if (r.method != PredictMethod::Identity) return BrushHintTool(hint_options(r.method)).update(*r.session, r.frame_pos);
    const BrushHintOptions defaults;
    Suggestion sg;
    sg.tool = r.tool;
    sg.frame = r.frame_pos;
    if (r.frame_pos > 0) {
      PredictOptions o;
      o.method = r.method;
      const int index = r.session->frames[static_cast<std::size_t>(r.frame_pos)].index;
      sg = suggestion_from_hints(predict(*r.session, index, o), r.frame_pos, r.tool);
    }
    if (defaults.within_frame)
      merge_within_frame(sg, hint_within_frame(*r.session, r.frame_pos, defaults.within),
                         r.session->frames[static_cast<std::size_t>(r.frame_pos)], defaults.covered_radii);
    return sg;
  });
}

SuggestionResult SuggestionWorker::predict_across_warm(const SuggestionRequest& r) {
  return across_result(r, [&] {
    Warm& w = *warm_;
    if (!w.tool || w.method != r.method) {
      w.tool = std::make_unique<BrushHintTool>(hint_options(r.method));
      w.method = r.method;
    }
    return w.tool->update(*r.session, r.frame_pos);
  });
}

namespace {
bool valid_frame(const SuggestionRequest& r) {
  return r.session && r.frame_pos >= 0 && r.frame_pos < static_cast<int>(r.session->frames.size());
}
double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

SuggestionResult SuggestionWorker::manipulation(const SuggestionRequest& r) {
  SuggestionResult res;
  if (!valid_frame(r)) {
    res.error = "no frame to suggest for";
    return res;
  }
  const auto t0 = std::chrono::steady_clock::now();
  Session s = *r.session;  // the hint needs resolved start meshes
  s.resolve_meshes();
  ManipulationHintResult h = manipulation_hint(s, r.frame_pos);
  if (h.suggestion.empty())
    res.error = h.frames_used < 2 ? "manipulation hint: needs two earlier frames" : "manipulation hint: nothing moves";
  else res.suggestions.alternatives.push_back(std::move(h.suggestion));
  res.elapsed_ms = ms_since(t0);
  return res;
}

SuggestionResult SuggestionWorker::within_frame(const SuggestionRequest& r) {
  SuggestionResult res;
  if (!valid_frame(r)) {
    res.error = "no frame to suggest for";
    return res;
  }
  const auto t0 = std::chrono::steady_clock::now();
  Session s = *r.session;
  s.resolve_meshes();
  WithinFrameHint hint;
  res.suggestions = hint.alternatives(s, r.frame_pos, 3);
  if (res.suggestions.empty())
    res.error = "brush hint within a frame: no repeated pattern yet (needs " +
                std::to_string(hint.options().min_elements) + " similar strokes in a row)";
  res.elapsed_ms = ms_since(t0);
  return res;
}

SuggestionResult SuggestionWorker::propagation(const SuggestionRequest& r) {
  SuggestionResult res;
  if (!valid_frame(r)) {
    res.error = "no frame to suggest for";
    return res;
  }
  if (r.frame_pos == 0) {
    res.error = "edit propagation: the first frame has no earlier frame to propagate from";
    return res;
  }
  const auto t0 = std::chrono::steady_clock::now();
  Session s = *r.session;
  s.resolve_meshes();
  const int from = r.frame_pos - 1;
  if (copied_ancestor(s, r.frame_pos, {from}) == from) {
    res.error = "edit propagation: this frame copies frame " +
                std::to_string(s.frames[static_cast<std::size_t>(from)].index) + ", so its strokes are here already";
    return res;
  }
  Suggestion p = propagate_to_frame(s, from, r.frame_pos);
  if (p.empty()) res.error = "edit propagation: nothing to carry over";
  else res.suggestions.alternatives.push_back(std::move(p));
  res.elapsed_ms = ms_since(t0);
  return res;
}

SuggestionResult SuggestionWorker::propagation_push(const SuggestionRequest& r) {
  SuggestionResult res;
  if (!valid_frame(r)) {
    res.error = "no frame to suggest for";
    return res;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const int n = static_cast<int>(r.session->frames.size());
  std::vector<int> to;
  for (int p : r.push_to)
    if (p >= 0 && p < n && p != r.frame_pos && std::find(to.begin(), to.end(), p) == to.end()) to.push_back(p);
  if (to.empty() && !r.push_within) {
    res.error = "edit propagation (push): tick the frames to push this frame's strokes to, or 'within this frame'";
    return res;
  }
  const auto& frames = r.session->frames;
  const auto& own = frames[static_cast<std::size_t>(r.frame_pos)].strokes();
  if (own.empty()) {
    res.error = "edit propagation (push): this frame has no strokes to push";
    return res;
  }
  Session s = *r.session;
  s.resolve_meshes();
  PropagationOptions o;
  o.strokes = r.push_strokes;
  std::string parts, skipped;
  std::size_t total = 0;
  if (!to.empty()) {
    const std::vector<Suggestion> across = propagate_to_frames(s, r.frame_pos, to, o);
    for (std::size_t i = 0; i < across.size() && i < to.size(); ++i) {
      const std::string name = std::to_string(frames[static_cast<std::size_t>(to[i])].index);
      if (across[i].strokes.empty()) {
        const bool copies = copied_ancestor(s, to[i], {r.frame_pos}) == r.frame_pos ||
                            copied_ancestor(s, r.frame_pos, {to[i]}) == to[i];
        skipped += (skipped.empty() ? "" : ", ") + name + (copies ? " (copies or is copied by this frame)" : " (has them)");
        continue;
      }
      total += across[i].strokes.size();
      parts += (parts.empty() ? "" : ", ") + std::to_string(across[i].strokes.size()) + " to frame " + name;
      res.push.push_back(across[i]);
    }
  }
  if (r.push_within) {
    Suggestion w = propagate_within_frame(s, r.frame_pos, o);
    if (w.strokes.empty()) {
      skipped += std::string(skipped.empty() ? "" : ", ") + "this frame (no similar strokes along the details)";
    } else {
      total += w.strokes.size();
      parts += (parts.empty() ? "" : ", ") + std::to_string(w.strokes.size()) + " within this frame";
      res.push.push_back(w);
      res.suggestions.alternatives.push_back(std::move(w));  // shown in yellow here
    }
  }
  if (res.push.empty()) {
    res.error = "edit propagation (push): nothing to push" + (skipped.empty() ? std::string() : " to " + skipped);
  } else {
    res.summary = "push " + std::to_string(total) + " strokes: " + parts +
                  (skipped.empty() ? std::string() : "; nothing to " + skipped) + ". A applies them all (one undo)";
  }
  res.elapsed_ms = ms_since(t0);
  return res;
}

SuggestionResult SuggestionWorker::clone(const SuggestionRequest& r) {
  SuggestionResult res;
  if (!r.session) {
    res.error = "no frame to suggest for";
    return res;
  }
  if (!r.clone_source) {
    res.error = "workflow clone: drag over the strokes to clone (the source gesture, red), then where they go (the "
                "target gesture, green)";
    return res;
  }
  const auto t0 = std::chrono::steady_clock::now();
  Session s = *r.session;
  s.resolve_meshes();
  CloneTool tool(r.clone);
  try {
    tool.set_source(s, *r.clone_source);
  } catch (const std::exception& e) {
    res.error = std::string("workflow clone: the source gesture: ") + e.what();
    return res;
  }
  res.clone_marked = tool.marked();
  if (res.clone_marked.empty()) {
    res.error = "workflow clone: no strokes under the source gesture; draw it along the strokes to clone (shift+drag "
                "draws a new source)";
    return res;
  }
  const std::string marked = std::to_string(res.clone_marked.size()) + " strokes under the source gesture";
  if (!r.clone_target) {
    res.error = "workflow clone: " + marked + "; now drag the target gesture where they should go";
    res.elapsed_ms = ms_since(t0);
    return res;
  }
  try {
    const Suggestion& p = tool.set_target(s, *r.clone_target);
    if (p.strokes.empty()) {
      res.error = "workflow clone: " + marked + ", but none could be cloned onto the target gesture";
      return res;
    }
    res.suggestions.alternatives.push_back(p);
  } catch (const std::exception& e) {
    res.error = std::string("workflow clone: the target gesture: ") + e.what();
    return res;
  }
  res.summary = "workflow clone: " + std::to_string(res.suggestions.alternatives[0].strokes.size()) + " cloned from " +
                marked + ". A accepts, the select brush accepts part, a new drag moves the target";
  res.elapsed_ms = ms_since(t0);
  return res;
}

SuggestionResult SuggestionWorker::interpolation(const SuggestionRequest& r) {
  SuggestionResult res;
  if (!valid_frame(r)) {
    res.error = "no frame to suggest for";
    return res;
  }
  const int n = static_cast<int>(r.session->frames.size());
  if (n < 2) {
    res.error = "interpolation: needs two keyframes";
    return res;
  }
  if (r.inbetweens < 1) {
    res.error = "interpolation: set the in-betweens slider to 1 or more";
    return res;
  }
  const auto t0 = std::chrono::steady_clock::now();
  InterpolationSuggestion out;
  out.pos_a = r.frame_pos + 1 < n ? r.frame_pos : r.frame_pos - 1;
  out.pos_b = out.pos_a + 1;
  const int ia = r.session->frames[static_cast<std::size_t>(out.pos_a)].index;
  const int ib = r.session->frames[static_cast<std::size_t>(out.pos_b)].index;
  if (ib - ia - 1 < r.inbetweens) {
    res.error = "interpolation: frames " + std::to_string(ia) + " and " + std::to_string(ib) + " leave room for " +
                std::to_string(ib - ia - 1) + " in-betweens on the timeline, not " + std::to_string(r.inbetweens);
    return res;
  }
  Session s = *r.session;
  s.resolve_meshes();
  try {
    const WorkflowInterpolator interp(s, out.pos_a, out.pos_b);
    out.method = interp.method();
    for (int k = 1; k <= r.inbetweens; ++k) out.frames.push_back(interp.at(static_cast<double>(k) / (r.inbetweens + 1)));
  } catch (const std::exception& e) {
    res.error = std::string("interpolation: ") + e.what();
    return res;
  }
  res.interpolation = std::move(out);
  res.elapsed_ms = ms_since(t0);
  return res;
}

SuggestionResult SuggestionWorker::compute(const SuggestionRequest& r) {
  switch (r.tool) {
    case SuggestionTool::ManipulationHint: return manipulation(r);
    case SuggestionTool::Interpolation: return interpolation(r);
    case SuggestionTool::BrushHintWithin: return within_frame(r);
    case SuggestionTool::Propagation: return r.push ? propagation_push(r) : propagation(r);
    case SuggestionTool::Clone: return clone(r);
    default: return predict_across(r);
  }
}

}  // namespace autosculpt::editing
