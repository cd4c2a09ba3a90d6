// Tests of editing/suggestion_worker.h: requests return at once, the newest
// request wins, results carry their generation, failures become messages;
// and the default computation hints the example session's last frame.
#include "autosculpt/editing/suggestion_worker.h"

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "autosculpt/io/session_io.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/predict/brush_predictor.h"
#include "autosculpt/sculpt/sculpt_document.h"

using namespace autosculpt;
using namespace autosculpt::editing;
using Clock = std::chrono::steady_clock;

TEST_CASE("the worker never blocks the caller and computes only the newest request", "[worker]") {
  std::atomic<int> computed{0};
  SuggestionWorker w([&](const SuggestionRequest& r) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ++computed;
    SuggestionResult res;
    Suggestion s;
    s.frame = r.frame_pos;
    s.strokes.resize(static_cast<std::size_t>(r.generation));
    res.suggestions.alternatives.push_back(s);
    return res;
  });
  const auto t0 = Clock::now();
  for (long g = 1; g <= 5; ++g) {
    SuggestionRequest r;
    r.frame_pos = 3;
    r.generation = g;
    w.request(r);
  }
  CHECK(Clock::now() - t0 < std::chrono::milliseconds(100));  // five requests, no wait
  CHECK(w.busy());
  CHECK_FALSE(w.take());  // not ready yet
  REQUIRE(w.wait_idle(5000));
  std::optional<SuggestionResult> r = w.take();
  REQUIRE(r);
  CHECK(r->generation == 5);  // the newest
  CHECK(r->suggestions.active()->strokes.size() == 5);
  CHECK(computed <= 2);  // the first (already running) and the newest; the rest were dropped
  CHECK_FALSE(w.take());
}

TEST_CASE("a failing computation becomes a message", "[worker]") {
  SuggestionWorker w([](const SuggestionRequest&) -> SuggestionResult { throw std::runtime_error("no luck"); });
  SuggestionRequest r;
  r.generation = 9;
  w.request(r);
  REQUIRE(w.wait_idle(5000));
  const auto res = w.take();
  REQUIRE(res);
  CHECK(res->generation == 9);
  CHECK(res->error == "no luck");
  CHECK(res->suggestions.empty());
}

TEST_CASE("the predictor hints the example session's last frame, with the baseline as an alternative", "[worker]") {
  auto s = std::make_shared<const Session>(
      read_session(std::string(AUTOSCULPT_SOURCE_DIR) + "/examples/sessions/demo.autosculpt.json"));
  SuggestionRequest r;
  r.session = s;
  r.frame_pos = static_cast<int>(s->frames.size()) - 1;
  const SuggestionResult res = SuggestionWorker::predict_across(r);
  CHECK(res.error.empty());
  REQUIRE(res.suggestions.alternatives.size() == 2);
  CHECK(res.suggestions.alternatives[0].score > res.suggestions.alternatives[1].score);
  for (const Suggestion& a : res.suggestions.alternatives) {
    CHECK(a.frame == r.frame_pos);
    CHECK_FALSE(a.strokes.empty());
  }
  // The first frame has nothing to predict from: a message, no suggestion.
  r.frame_pos = 0;
  const SuggestionResult none = SuggestionWorker::predict_across(r);
  CHECK(none.suggestions.empty());
  CHECK_FALSE(none.error.empty());
}

TEST_CASE("the across-frame tool in the first frame offers the within-frame repetition, cold and warm", "[worker]") {
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3));
  for (int k = 0; k < 4; ++k) {
    const double phi = 0.4 * k;
    const Vec3 d(std::cos(phi), std::sin(phi), 0);
    const auto hit = doc.mesh().pick(3.0 * d, -d);
    REQUIRE(hit);
    Stroke st;
    st.brush = BrushType::Draw;
    st.mode = default_mode(st.brush);
    st.radius = 0.15;
    Sample x;
    x.p = hit->point;
    x.n = d;
    x.radius = st.radius;
    st.samples = {x};
    doc.apply(st);
  }
  SuggestionRequest r;
  r.session = std::make_shared<const Session>(doc.session());
  r.frame_pos = 0;
  const SuggestionResult cold = SuggestionWorker::predict_across(r);
  CHECK(cold.error.empty());
  REQUIRE(cold.suggestions.alternatives.size() == 1);  // no identity baseline without an earlier frame
  REQUIRE(cold.suggestions.alternatives[0].strokes.size() == 1);
  CHECK(cold.suggestions.alternatives[0].strokes[0].provenance.tool == SuggestionTool::BrushHintWithin);
  SuggestionWorker w;
  w.request(r);
  REQUIRE(w.wait_idle(60000));
  const std::optional<SuggestionResult> warm = w.take();
  REQUIRE(warm);
  CHECK(warm->error.empty());
  REQUIRE(warm->suggestions.alternatives.size() == 1);
  REQUIRE(warm->suggestions.alternatives[0].strokes.size() == 1);
  CHECK(warm->suggestions.alternatives[0].strokes[0].stroke.samples.at(0).p ==
        cold.suggestions.alternatives[0].strokes[0].stroke.samples.at(0).p);
}

TEST_CASE("the default worker keeps the across-frame predictor warm between requests", "[worker]") {
  // The demo's frames with their meshes, as the editor hands them over.
  const Session full =
      SculptDocument(read_session(std::string(AUTOSCULPT_SOURCE_DIR) + "/examples/sessions/demo.autosculpt.json")).session();
  const int pos = static_cast<int>(full.frames.size()) - 1;
  std::vector<std::size_t> stroke_ops;  // positions of the last frame's strokes among its operations
  for (std::size_t i = 0; i < full.frames[static_cast<std::size_t>(pos)].operations.size(); ++i)
    if (std::holds_alternative<Stroke>(full.frames[static_cast<std::size_t>(pos)].operations[i])) stroke_ops.push_back(i);
  REQUIRE(stroke_ops.size() >= 2);
  // The session with the last frame's first m strokes; `edited`: the frame before it lost its last stroke.
  auto snapshot = [&](std::size_t m, bool edited) {
    Session s = full;
    auto& ops = s.frames[static_cast<std::size_t>(pos)].operations;
    for (std::size_t k = stroke_ops.size(); k-- > m;) ops.erase(ops.begin() + static_cast<long>(stroke_ops[k]));
    if (edited) {
      auto& src = s.frames[static_cast<std::size_t>(pos - 1)].operations;
      for (std::size_t k = src.size(); k-- > 0;)
        if (std::holds_alternative<Stroke>(src[k])) {
          src.erase(src.begin() + static_cast<long>(k));
          break;
        }
    }
    return std::make_shared<const Session>(std::move(s));
  };
  SuggestionWorker w;
  long generation = 0;
  auto ask = [&](std::shared_ptr<const Session> s, int frame_pos) {
    SuggestionRequest r;
    r.session = std::move(s);
    r.frame_pos = frame_pos;
    r.generation = ++generation;
    w.request(r);
    REQUIRE(w.wait_idle(60000));
    std::optional<SuggestionResult> res = w.take();
    REQUIRE(res);
    return *res;
  };
  auto cold = [&](std::shared_ptr<const Session> s) {
    SuggestionRequest r;
    r.session = std::move(s);
    r.frame_pos = pos;
    return SuggestionWorker::predict_across(r);
  };
  auto same = [](const SuggestionResult& a, const SuggestionResult& b) {
    if (a.suggestions.alternatives.size() != b.suggestions.alternatives.size()) return false;
    for (std::size_t k = 0; k < a.suggestions.alternatives.size(); ++k) {
      const Suggestion &x = a.suggestions.alternatives[k], &y = b.suggestions.alternatives[k];
      if (x.strokes.size() != y.strokes.size()) return false;
      for (std::size_t i = 0; i < x.strokes.size(); ++i) {
        const Stroke &p = x.strokes[i].stroke, &q = y.strokes[i].stroke;
        if (p.samples.size() != q.samples.size()) return false;
        for (std::size_t j = 0; j < p.samples.size(); ++j)
          if (p.samples[j].p != q.samples[j].p) return false;
      }
    }
    return true;
  };
  auto sound = [](const SuggestionResult& r) {
    bool ok = r.error.empty() && !r.suggestions.empty();
    for (const Suggestion& a : r.suggestions.alternatives)
      for (const SuggestedStroke& st : a.strokes)
        for (const Sample& x : st.stroke.samples) ok = ok && x.p.allFinite();
    return ok;
  };
  // The first request: the state is fresh, so the answer is the cold computation's, bit for bit.
  const auto first = snapshot(1, false);
  const SuggestionResult a = ask(first, pos);
  CHECK(sound(a));
  CHECK(same(a, cold(first)));
  // Strokes added one by one, then all but one undone: warm updates, each a
  // sound answer, bit for bit what one BrushPredictor given the same frames
  // in the same order answers (its source set once).
  BrushPredictor reference;
  reference.set_source(source_as_seen_by(first->frames[static_cast<std::size_t>(pos - 1)], first->frames[static_cast<std::size_t>(pos)]));
  auto warm_reference = [&](const Session& s) {
    SuggestionResult r;
    r.suggestions.alternatives.push_back(suggestion_from_hints(reference.predict(s.frames[static_cast<std::size_t>(pos)]), pos));
    return r;
  };
  auto first_of = [](SuggestionResult r) {
    r.suggestions.alternatives.resize(std::min<std::size_t>(1, r.suggestions.alternatives.size()));
    return r;
  };
  CHECK(same(first_of(a), warm_reference(*first)));
  int differs_from_cold = 0;
  for (std::size_t m = 2; m <= stroke_ops.size(); ++m) {
    const auto s = snapshot(m, false);
    const SuggestionResult r = ask(s, pos);
    CHECK(sound(r));
    CHECK(same(first_of(r), warm_reference(*s)));
    differs_from_cold += !same(r, cold(s));
  }
  const SuggestionResult undone = ask(first, pos);
  CHECK(sound(undone));
  CHECK(same(first_of(undone), warm_reference(*first)));
  differs_from_cold += !same(undone, cold(first));
  // ...which is not what a cold prediction per request gives (on the demo
  // the three warm answers all differ from it): the state was kept.
  CHECK(differs_from_cold > 0);
  // The frame before it edited: the predictor starts afresh, so the cold answer again.
  const auto edited = snapshot(stroke_ops.size(), true);
  CHECK(same(ask(edited, pos), cold(edited)));
  // The first frame has nothing to predict from: a message, no suggestion; and a bad position.
  const SuggestionResult none = ask(first, 0);
  CHECK(none.suggestions.empty());
  CHECK_FALSE(none.error.empty());
  CHECK_FALSE(ask(first, 7).error.empty());
}

namespace {

std::shared_ptr<Session> demo_session() {
  return std::make_shared<Session>(
      read_session(std::string(AUTOSCULPT_SOURCE_DIR) + "/examples/sessions/demo.autosculpt.json"));
}

// A gesture through the samples of `s` turned by `angle` about +Z (the demo's base is a sphere about the origin).
CloneGesture gesture_along(const Stroke& s, int frame, double angle) {
  CloneGesture g;
  g.frame = frame;
  const Eigen::AngleAxisd turn(angle, Vec3::UnitZ());
  for (const Sample& x : s.samples) g.points.push_back(turn * x.p);
  g.radius = s.radius;
  return g;
}

}  // namespace

TEST_CASE("the workflow clone on the worker: marks the strokes under the source, clones them onto the target, says what is missing", "[worker][clone]") {
  auto s = demo_session();
  const Stroke& along = *s->frames[0].strokes().front();
  SuggestionRequest r;
  r.session = s;
  r.frame_pos = 0;
  r.tool = SuggestionTool::Clone;
  // No gesture yet.
  SuggestionResult res = SuggestionWorker::compute(r);
  CHECK(res.suggestions.empty());
  CHECK(res.error.find("source gesture") != std::string::npos);
  // A source gesture along a stroke marks it and asks for the target.
  r.clone_source = gesture_along(along, 0, 0.0);
  res = SuggestionWorker::compute(r);
  CHECK(res.suggestions.empty());
  REQUIRE_FALSE(res.clone_marked.empty());
  CHECK(std::find(res.clone_marked.begin(), res.clone_marked.end(), along.id) != res.clone_marked.end());
  CHECK(res.error.find("now drag the target gesture") != std::string::npos);
  // With the target (the same gesture turned half a radian): one clone per marked stroke, in the target's frame, near it.
  r.clone_target = gesture_along(along, 1, 0.5);
  res = SuggestionWorker::compute(r);
  INFO(res.error);
  CHECK(res.error.empty());
  REQUIRE(res.suggestions.alternatives.size() == 1);
  const Suggestion& c = res.suggestions.alternatives[0];
  CHECK(c.tool == SuggestionTool::Clone);
  CHECK(c.frame == 1);
  CHECK(c.strokes.size() == res.clone_marked.size());
  CHECK(res.summary.find("cloned") != std::string::npos);
  bool near = false;
  for (const SuggestedStroke& st : c.strokes)
    for (const Sample& x : st.stroke.samples)
      for (const Vec3& p : r.clone_target->points) near |= (x.p - p).norm() < 2 * along.radius;
  CHECK(near);
  // Bad gestures: a message, never a throw.
  r.clone_target.reset();
  r.clone_source = gesture_along(along, 0, 3.14159);  // the far side: no stroke of frame 0 there
  r.clone_source->radius = 0.01;
  res = SuggestionWorker::compute(r);
  CHECK(res.error.find("no strokes under the source gesture") != std::string::npos);
  r.clone_source->points.resize(1);
  res = SuggestionWorker::compute(r);
  CHECK(res.error.find("workflow clone: the source gesture: ") == 0);
  r.clone_source = gesture_along(along, 7, 0.0);  // no such frame
  res = SuggestionWorker::compute(r);
  CHECK(res.error.find("workflow clone: the source gesture: ") == 0);
}

TEST_CASE("edit propagation push on the worker: chosen frames get the strokes, copies are skipped with a reason", "[worker][push]") {
  auto s = demo_session();  // frames 0 (base) and 4 (a copy of 0)
  Keyframe k8;
  k8.index = 8;
  s->frames.push_back(k8);  // a fresh frame from the base
  SuggestionRequest r;
  r.session = s;
  r.frame_pos = 1;
  r.tool = SuggestionTool::Propagation;
  r.push = true;
  SuggestionResult res = SuggestionWorker::compute(r);
  CHECK(res.push.empty());
  CHECK(res.error.find("tick the frames") != std::string::npos);
  // Frame 0 is copied by frame 4: skipped; frame 8 gets the last stroke of frame 4.
  r.push_to = {0, 2, 1, 2, 9};  // the frame itself, repeats and positions out of range are ignored
  r.push_strokes = {s->frames[1].strokes().back()->id};
  res = SuggestionWorker::compute(r);
  INFO(res.error << res.summary);
  REQUIRE(res.push.size() == 1);
  CHECK(res.push[0].frame == 2);
  CHECK(res.push[0].tool == SuggestionTool::Propagation);
  CHECK(res.push[0].strokes.size() == 1);
  CHECK(res.summary.find("1 to frame 8") != std::string::npos);
  CHECK(res.summary.find("copies or is copied") != std::string::npos);
  CHECK(res.suggestions.empty());  // nothing within the frame asked for
  // The default choice: every stroke frame 8 lacks.
  r.push_strokes.clear();
  res = SuggestionWorker::compute(r);
  REQUIRE(res.push.size() == 1);
  CHECK(res.push[0].strokes.size() == s->frames[1].strokes().size());
  // Pulling is still the default of the tool.
  r.push = false;
  r.frame_pos = 2;
  res = SuggestionWorker::compute(r);
  CHECK(res.push.empty());
  CHECK_FALSE(res.suggestions.empty());
}
