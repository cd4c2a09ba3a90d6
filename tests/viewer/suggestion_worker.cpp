// Tests of viewer/suggestion_worker.h: requests return at once, the newest
// request wins, results carry their generation, failures become messages;
// and the default computation hints the example session's last frame.
#include "suggestion_worker.h"

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "autosculpt/io/session_io.h"

using namespace autosculpt;
using namespace autosculpt::viewer;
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
