// autosculpt benchmark: the prediction's latency and how much of a session it
// would have autocompleted, measured on the user's own frames, headless.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "autosculpt/autocomplete/shape_distance.h"
#include "autosculpt/core/error.h"
#include "autosculpt/predict/brush_predictor.h"
#include "autosculpt/predict/predictor.h"
#include "autosculpt/sculpt/replay.h"
#include "cli/args.h"
#include "cli/commands.h"

using namespace autosculpt;

namespace {

constexpr const char* kUsage =
    "usage: autosculpt benchmark SESSION [--frame K] [--runs N] [--tolerance R] [--method NAME] [--portable]\n"
    "                            [--json FILE]\n"
    "Measures the brush prediction on the session's own frames: for each frame with\n"
    "an earlier frame (or only frame K), from the frame before it:\n"
    "  cold     what `autosculpt predict` computes (without reading and writing\n"
    "           files), N times: the median and slowest milliseconds;\n"
    "  replay   the frame's operations replayed in their order by the sculpting\n"
    "           engine, and one predictor kept warm and updated before each stroke,\n"
    "           as the viewer does: the first update's milliseconds, then the p50 and\n"
    "           p95 of the others and their mean per stage (matching, alignment,\n"
    "           surface: indexing the frame's new shape, backward, forward, output);\n"
    "  autocompleted  the strokes a hint of the update before them already showed:\n"
    "           a hint of the same brush whose path lies within R radii of the\n"
    "           stroke's (mean distance, both resampled by arc length; a surface\n"
    "           stroke either way round, a freeform one from its root);\n"
    "  hinted again   the strokes over which, right after they were brushed, a hint\n"
    "           still lay (the same test): suggestions repeating the user's work.\n"
    "A frame's strokes that re-brush nothing of the frame before count as not\n"
    "autocompleted: the figure is what this session would have gained.\n"
    "  --frame K        only this frame (a timeline index)\n"
    "  --runs N         cold runs per frame (1 to 1000, default 5)\n"
    "  --tolerance R    in brush radii (finite, > 0; default 0.5)\n"
    "  --method NAME    prediction method: semi-causal, causal, identity (default\n"
    "                   semi-causal; identity is replayed cold at every update)\n"
    "  --portable       the solver's portable build only (as `predict --portable`;\n"
    "                   default: its AVX2 + FMA build where the processor has them)\n"
    "  --json FILE      also write the figures as JSON (atomically)\n"
    "Exit status: 0 success, 2 bad input or usage (one line on stderr), 1 internal error.\n";

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())) - 1));
  return v[k];
}

double mean_radius(const Stroke& s) {
  double r = 0;
  int n = 0;
  for (const Sample& x : s.samples)
    if (std::isfinite(s.sample_radius(x))) r += s.sample_radius(x), ++n;
  return n ? r / n : s.radius;
}

// Whether a hint of `hints` shows `stroke` (same brush and mode, within tol radii).
bool shown(const Hints& hints, const Stroke& stroke, double tol) {
  const double r = mean_radius(stroke);
  if (!(r > 0)) return false;
  for (const StrokeHint& h : hints.hints) {
    if (h.brush != stroke.brush || h.mode != stroke.mode) continue;
    if (path_distance(h.samples, stroke.samples, stroke.mode == StrokeMode::Surface) <= tol * r) return true;
  }
  return false;
}

struct FrameFigures {
  int frame = 0, source_frame = 0;
  std::size_t strokes = 0, source_samples = 0;
  std::vector<double> cold_ms;
  double first_ms = 0;
  std::vector<double> update_ms;  // the updates after the first
  PredictionTimings stage_sum;    // over update_ms's updates
  int autocompleted = 0, hinted_again = 0;
};

FrameFigures measure_frame(const Session& s, int pos, int src_pos, int runs, double tol, const PredictOptions& opt) {
  const Keyframe& target = s.frames[static_cast<std::size_t>(pos)];
  const Keyframe source = source_as_seen_by(s.frames[static_cast<std::size_t>(src_pos)], target);
  FrameFigures f;
  f.frame = target.index;
  f.source_frame = source.index;
  f.strokes = target.strokes().size();
  for (const Stroke* st : source.strokes()) f.source_samples += st->samples.size();
  for (int r = 0; r < runs; ++r) f.cold_ms.push_back(predict(s, target.index, opt).elapsed_ms);

  // Replay: the frame as the user built it, a warm predictor updated before each stroke.
  const BrushPredictorOptions bo = brush_predictor_options(opt);
  std::unique_ptr<BrushPredictor> bp;
  if (opt.method != PredictMethod::Identity) {
    bp = std::make_unique<BrushPredictor>(bo);
    bp->set_source(source);
  }
  Session partial;  // identity: predict() on the frame so far (it keeps no state)
  int partial_pos = -1;
  if (!bp) {
    partial = s;
    partial_pos = pos;
  }
  Keyframe so_far = target;
  so_far.operations.clear();
  so_far.current_mesh = target.start_mesh;
  std::shared_ptr<const TriangleMesh> shape = target.start_mesh;
  int calls = 0;
  auto update = [&]() {
    ++calls;
    const auto t = Clock::now();
    Hints h;
    if (bp) {
      h = bp->predict(so_far);
    } else {
      partial.frames[static_cast<std::size_t>(partial_pos)] = so_far;
      h = predict(partial, target.index, opt);
    }
    const double ms = ms_since(t);
    if (bp && calls > 1) {
      const PredictionTimings& pt = bp->timings();
      f.stage_sum.matching += pt.matching;
      f.stage_sum.alignment += pt.alignment;
      f.stage_sum.surface += pt.surface;
      f.stage_sum.backward += pt.backward;
      f.stage_sum.forward += pt.forward;
      f.stage_sum.output += pt.output;
    }
    return std::make_pair(h, ms);
  };
  bool first = true;
  const Stroke* last = nullptr;
  for (const Operation& op : target.operations) {
    if (const Stroke* st = std::get_if<Stroke>(&op)) {
      auto [h, ms] = update();
      if (first) {
        f.first_ms = ms;
        first = false;
      } else {
        f.update_ms.push_back(ms);
      }
      if (last && shown(h, *last, tol)) ++f.hinted_again;
      if (shown(h, *st, tol)) ++f.autocompleted;
      last = st;
    }
    so_far.operations.push_back(op);
    if (shape) shape = std::make_shared<const TriangleMesh>(replay_operations(*shape, {op}));
    so_far.current_mesh = shape;
  }
  if (last) {  // the last stroke, right after it was brushed
    auto [h, ms] = update();
    if (first) f.first_ms = ms;
    else f.update_ms.push_back(ms);
    if (shown(h, *last, tol)) ++f.hinted_again;
  }
  return f;
}

double median(const std::vector<double>& v) { return percentile(v, 0.5); }
double maximum(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

int run(const std::vector<std::string>& argv) {
  cli::Args a(argv, "benchmark", kUsage);
  if (a.help()) return 0;
  const std::string frame_s = a.value("--frame");
  const std::string runs_s = a.value("--runs");
  const std::string tol_s = a.value("--tolerance");
  const std::string method = a.value("--method");
  const std::string json_out = a.value("--json");
  const bool portable = a.flag("--portable");
  a.expect_positionals(1, "SESSION");
  a.finish();
  int runs = 5;
  if (!runs_s.empty()) {
    runs = cli::parse_int(runs_s, "--runs");
    if (runs < 1 || runs > 1000) throw cli::UsageError("--runs: must be in [1, 1000]");
  }
  double tol = 0.5;
  if (!tol_s.empty()) {
    tol = cli::parse_double(tol_s, "--tolerance");
    if (!(tol > 0)) throw cli::UsageError("--tolerance: must be > 0 (brush radii)");
  }
  PredictOptions opt;
  if (portable) opt.dense_kernel = DenseKernel::Portable;
  if (!method.empty()) {
    const auto m = parse_prediction_method(method);
    if (!m) throw cli::UsageError("--method: unknown method '" + method + "'");
    opt.method = *m;
  }
  const bool one = !frame_s.empty();
  const int frame = one ? cli::parse_int(frame_s, "--frame") : 0;
  // The frame before each measured frame on the timeline.
  auto source_of = [](const Session& read, int pos) {
    int src = -1;
    const int idx = read.frames[static_cast<std::size_t>(pos)].index;
    for (std::size_t i = 0; i < read.frames.size(); ++i)
      if (read.frames[i].index < idx && (src < 0 || read.frames[i].index > read.frames[static_cast<std::size_t>(src)].index))
        src = static_cast<int>(i);
    return src;
  };
  const std::string path = a.positional(0);
  const Session s = cli::load_session(path, nullptr, [&](const Session& read) {
    std::vector<int> need;
    for (std::size_t i = 0; i < read.frames.size(); ++i) {
      const int pos = static_cast<int>(i);
      if (one && read.frames[i].index != frame) continue;
      const int src = source_of(read, pos);
      if (src < 0) continue;
      need.push_back(pos);
      need.push_back(src);
    }
    return need;
  });
  std::vector<std::pair<int, int>> todo;  // (frame position, source position)
  if (one) {
    const int pos = s.find_frame(frame);
    if (pos < 0) throw cli::UsageError("--frame: frame " + std::to_string(frame) + " is not in the session");
    const int src = source_of(s, pos);
    if (src < 0) throw cli::UsageError("--frame: frame " + std::to_string(frame) + " has no earlier frame to predict from");
    todo.push_back({pos, src});
  } else {
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      const int src = source_of(s, static_cast<int>(i));
      if (src >= 0) todo.push_back({static_cast<int>(i), src});
    }
    if (todo.empty()) throw Error(path, "frames", "the benchmark needs two frames (a frame and one before it)");
  }

  const char* kernel = to_string(resolve_dense_kernel(opt.dense_kernel));
  std::printf("autosculpt benchmark %s: method %s, tolerance %.3g radii, %d cold runs per frame, solver kernel %s\n",
              path.c_str(), std::string(to_string(opt.method)).c_str(), tol, runs, kernel);
  std::printf("| frame | from | strokes | source samples | cold median / slowest ms | first update ms | "
              "updates p50 / p95 ms | stages (match / align / surface / backward / forward / output) ms | autocompleted | hinted again |\n");
  std::printf("|---:|---:|---:|---:|---|---:|---|---|---:|---:|\n");
  std::fflush(stdout);
  nlohmann::json j;
  j["session"] = path;
  j["method"] = std::string(to_string(opt.method));
  j["tolerance_radii"] = tol;
  j["cold_runs"] = runs;
  j["dense_kernel"] = kernel;
  j["frames"] = nlohmann::json::array();
  std::vector<double> all_cold, all_updates;
  std::size_t strokes = 0;
  int autocompleted = 0, hinted_again = 0;
  for (std::size_t k = 0; k < todo.size(); ++k) {
    cli::progress("benchmark", "frame", k + 1, todo.size(), /*quiet=*/todo.size() < 2);
    const FrameFigures f = measure_frame(s, todo[k].first, todo[k].second, runs, tol, opt);
    const double n = std::max<double>(1.0, static_cast<double>(f.update_ms.size()));
    const std::array<double, 6> st = {f.stage_sum.matching / n, f.stage_sum.alignment / n, f.stage_sum.surface / n,
                                      f.stage_sum.backward / n, f.stage_sum.forward / n, f.stage_sum.output / n};
    std::printf("| %d | %d | %zu | %zu | %.2f / %.2f | %.2f | %.2f / %.2f | %.2f / %.2f / %.2f / %.2f / %.2f / %.2f | %d (%.0f%%) | %d |\n",
                f.frame, f.source_frame, f.strokes, f.source_samples, median(f.cold_ms), maximum(f.cold_ms), f.first_ms,
                percentile(f.update_ms, 0.5), percentile(f.update_ms, 0.95), st[0], st[1], st[2], st[3], st[4], st[5],
                f.autocompleted, f.strokes ? 100.0 * f.autocompleted / static_cast<double>(f.strokes) : 0.0,
                f.hinted_again);
    nlohmann::json fj;
    fj["frame"] = f.frame;
    fj["source_frame"] = f.source_frame;
    fj["strokes"] = f.strokes;
    fj["source_samples"] = f.source_samples;
    fj["cold_ms"] = {{"median", median(f.cold_ms)}, {"max", maximum(f.cold_ms)}, {"runs", f.cold_ms}};
    fj["first_update_ms"] = f.first_ms;
    fj["updates"] = f.update_ms.size();
    fj["update_ms"] = {{"p50", percentile(f.update_ms, 0.5)}, {"p95", percentile(f.update_ms, 0.95)}};
    fj["stage_mean_ms"] = {{"matching", st[0]}, {"alignment", st[1]}, {"surface", st[2]},
                           {"backward", st[3]},  {"forward", st[4]},   {"output", st[5]}};
    fj["autocompleted"] = f.autocompleted;
    fj["hinted_again"] = f.hinted_again;
    j["frames"].push_back(fj);
    all_cold.insert(all_cold.end(), f.cold_ms.begin(), f.cold_ms.end());
    all_updates.insert(all_updates.end(), f.update_ms.begin(), f.update_ms.end());
    strokes += f.strokes;
    autocompleted += f.autocompleted;
    hinted_again += f.hinted_again;
  }
  std::printf("\nTotal: %zu frames, %zu strokes, %d autocompleted (%.0f%%), %d hinted again; cold median %.2f ms, "
              "updates p50 / p95 %.2f / %.2f ms over %zu updates.\n",
              todo.size(), strokes, autocompleted, strokes ? 100.0 * autocompleted / static_cast<double>(strokes) : 0.0,
              hinted_again, median(all_cold), percentile(all_updates, 0.5), percentile(all_updates, 0.95),
              all_updates.size());
  j["total"] = {{"frames", todo.size()},
                {"strokes", strokes},
                {"autocompleted", autocompleted},
                {"hinted_again", hinted_again},
                {"cold_ms_median", median(all_cold)},
                {"update_ms_p50", percentile(all_updates, 0.5)},
                {"update_ms_p95", percentile(all_updates, 0.95)},
                {"updates", all_updates.size()}};
  if (!json_out.empty()) cli::write_output(j.dump(2) + "\n", json_out);
  return 0;
}

const cli::Registrar reg("benchmark", "SESSION [--frame K] [--runs N] [--tolerance R] [--json FILE]",
                         "latency and autocompleted share of the prediction on the session's own frames", run);

}  // namespace
