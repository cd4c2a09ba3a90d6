// autosculpt: the headless command-line tool over libautosculpt.
//
// Exit codes: 0 success, 2 bad input or bad usage (one line on stderr),
// 1 an internal error (a bug: please report it).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <variant>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <map>
#include <new>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "autosculpt/core/error.h"
#include "autosculpt/io/hints_io.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/predict/predictor.h"
#include "autosculpt/sculpt/animation_export.h"
#include "autosculpt/sculpt/frame_cache.h"
#include "autosculpt/sculpt/replay.h"
#include "cli/args.h"
#include "cli/commands.h"

using namespace autosculpt;

namespace {

constexpr const char* kMainUsage =
    "usage: autosculpt <command> [options]\n"
    "\n"
    "commands:\n"
    "  info SESSION        frames, strokes per brush and per origin, samples, meshes\n"
    "  validate SESSION    check a session file against the format; exit 0 if valid\n"
    "  predict SESSION --frame K [--output FILE] [--method NAME]\n"
    "                      predict the strokes still missing from frame K\n"
    "  replay SESSION -o OUT.glb [--obj-dir DIR] [--fps F]\n"
    "                      replay every frame and export the animation (glTF 2.0)\n"
    "  demo SESSION        predict the last frame and print what was predicted\n"
    "  cache SESSION [--clear]\n"
    "                      write (or delete) the keyframe mesh cache SESSION.cache/\n";
constexpr const char* kMainUsageTail =
    "\n"
    "Run 'autosculpt <command> --help' for a command's options.\n"
    "Exit status: 0 success, 2 bad input or usage, 1 internal error.\n";

// The built-in commands above, then every command registered through cli::Registrar.
std::string main_usage() {
  std::string u = kMainUsage;
  for (const cli::Command& c : cli::commands()) {
    std::string head = "  " + c.name + " " + c.synopsis;
    u += head + "\n                      " + c.summary + "\n";
  }
  return u + kMainUsageTail;
}

Session load(const std::string& path) { return cli::load_session(path); }

// Every frame replayed, the cache not consulted: what `validate` checks.
Session load_without_cache(const std::string& path) {
  Session s = read_session(path);
  try {
    replay_session(s);
  } catch (const Error& e) {
    if (!e.file().empty()) throw;
    throw Error(path, e.path(), e.message());
  }
  return s;
}

std::string method_list() {
  std::string s;
  for (const std::string& m : prediction_methods()) s += (s.empty() ? "" : ", ") + m;
  return s;
}

PredictMethod parse_method_or_throw(const std::string& name) {
  if (const auto m = parse_prediction_method(name)) return *m;
  throw cli::UsageError("--method: unknown method '" + name + "' (available: " + method_list() + ")");
}

// ------------------------------------------------------------------ info
int cmd_info(const std::vector<std::string>& argv) {
  cli::Args a(argv, "info", "usage: autosculpt info SESSION\n"
                            "Prints the frames, strokes per brush type and per origin, samples,\n"
                            "and meshes with their vertex and triangle counts.\n");
  if (a.help()) return 0;
  a.expect_positionals(1, "SESSION");
  a.finish();
  const Session s = load(a.positional(0));

  std::map<BrushType, int> by_brush;
  std::map<StrokeOrigin, int> by_origin;
  std::size_t strokes = 0, samples = 0, manips = 0;
  std::printf("session: %s\n", a.positional(0).c_str());
  const auto base = s.base_mesh();
  std::printf("base: %s, %zu vertices, %zu triangles\n",
              s.base.present() ? "given" : "default icosphere", base->vertex_count(),
              base->triangle_count());
  for (const auto& [name, ref] : s.meshes)
    if (ref.mesh)
      std::printf("mesh '%s': %zu vertices, %zu triangles\n", name.c_str(), ref.mesh->vertex_count(),
                  ref.mesh->triangle_count());
  std::printf("frames: %zu\n", s.frames.size());
  for (const Keyframe& f : s.frames) {
    std::size_t fs = 0, fm = 0, fsmp = 0, manual = 0, auto_ = 0;
    for (const Operation& op : f.operations) {
      if (const Stroke* st = std::get_if<Stroke>(&op)) {
        ++fs;
        fsmp += st->samples.size();
        ++by_brush[st->brush];
        ++by_origin[st->origin];
        (st->origin == StrokeOrigin::Manual ? manual : auto_)++;
      } else {
        ++fm;
      }
    }
    strokes += fs;
    manips += fm;
    samples += fsmp;
    std::string start = "base";
    if (f.start.kind == StartShape::Kind::Copy) start = "copy of frame " + std::to_string(f.start.copy_of);
    if (f.start.kind == StartShape::Kind::Mesh) start = "mesh";
    std::printf("  frame %d: start %s, %zu strokes (%zu manual, %zu autocomplete), %zu manipulations, "
                "%zu samples",
                f.index, start.c_str(), fs, manual, auto_, fm, fsmp);
    if (f.current_mesh)
      std::printf(", mesh %zu vertices %zu triangles", f.current_mesh->vertex_count(),
                  f.current_mesh->triangle_count());
    std::printf("\n");
  }
  std::printf("strokes: %zu, manipulations: %zu, samples: %zu\n", strokes, manips, samples);
  std::printf("strokes per brush:");
  for (const auto& [b, n] : by_brush) std::printf(" %s=%d", std::string(to_string(b)).c_str(), n);
  std::printf("\nstrokes per origin:");
  for (const auto& [o, n] : by_origin) std::printf(" %s=%d", std::string(to_string(o)).c_str(), n);
  const int manual = by_origin.count(StrokeOrigin::Manual) ? by_origin[StrokeOrigin::Manual] : 0;
  std::printf("\nmanual/autocomplete strokes: %d/%zu\n", manual, strokes - static_cast<std::size_t>(manual));
  return 0;
}

// ------------------------------------------------------------------ validate
int cmd_validate(const std::vector<std::string>& argv) {
  cli::Args a(argv, "validate",
              "usage: autosculpt validate SESSION\n"
              "Reads SESSION with every rule of the session format checked, including\n"
              "its mesh files. Prints 'valid: ...' and exits 0, or prints the first\n"
              "problem (file, JSON path, what is wrong) on stderr and exits 2.\n");
  if (a.help()) return 0;
  a.expect_positionals(1, "SESSION");
  a.finish();
  const Session s = load_without_cache(a.positional(0));
  std::size_t strokes = 0;
  for (const Keyframe& f : s.frames) strokes += f.strokes().size();
  std::printf("valid: %s (%zu frames, %zu strokes)\n", a.positional(0).c_str(), s.frames.size(), strokes);
  return 0;
}

// ------------------------------------------------------------------ predict
int cmd_predict(const std::vector<std::string>& argv) {
  cli::Args a(argv, "predict",
              "usage: autosculpt predict SESSION --frame K [--output FILE] [--method NAME]\n"
              "Predicts the strokes still missing from frame K (a timeline index) from the\n"
              "frame before it, and writes a hints file (standard output without --output).\n"
              "  --frame K        the frame to predict (required)\n"
              "  --output FILE    write the hints here (atomically: never a partial file)\n"
              "  --method NAME    prediction method: " +
                  method_list() + " (default: " + std::string(to_string(PredictOptions{}.method)) + ")\n"
              "  --refine         the paper's weight schedule (halve when flat) to convergence\n                   instead of the per-step schedule every update uses\n"
              "  --portable       the solver's portable build only (no AVX2 + FMA): bitwise the\n"
              "                   same hints on every x86-64 processor\n");
  if (a.help()) return 0;
  const std::string frame_s = a.value("--frame", /*required=*/true);
  const std::string output = a.value("--output");
  PredictOptions opt;
  const std::string method = a.value("--method");
  opt.refine = a.flag("--refine");
  if (a.flag("--portable")) opt.dense_kernel = DenseKernel::Portable;
  a.expect_positionals(1, "SESSION");
  a.finish();
  const int frame = cli::parse_int(frame_s, "--frame");
  if (!method.empty()) opt.method = parse_method_or_throw(method);
  // Only frame K and the frame before it (and what they start from) are loaded.
  const Session s = cli::load_session(a.positional(0), nullptr, [frame](const Session& read) {
    std::vector<int> need;
    const int pos = read.find_frame(frame);
    if (pos < 0) return need;  // predict() says so
    need.push_back(pos);
    int src = -1;
    for (std::size_t i = 0; i < read.frames.size(); ++i)
      if (read.frames[i].index < frame && (src < 0 || read.frames[i].index > read.frames[static_cast<std::size_t>(src)].index))
        src = static_cast<int>(i);
    if (src >= 0) need.push_back(src);
    return need;
  });
  const Hints h = predict(s, frame, opt);
  const std::string text = serialize_hints(h);
  cli::write_output(text, output);
  return 0;
}

// ------------------------------------------------------------------ replay
int cmd_replay(const std::vector<std::string>& argv) {
  cli::Args a(argv, "replay",
              "usage: autosculpt replay SESSION -o OUT.glb [--obj-dir DIR] [--fps F]\n"
              "Rebuilds every frame from its start shape and recorded operations and\n"
              "exports the animation as binary glTF 2.0: one mesh with a morph target per\n"
              "keyframe when all frames share topology, otherwise one node per keyframe.\n"
              "  -o, --output OUT.glb   the animation (written atomically)\n"
              "  --obj-dir DIR          also write one OBJ per frame into DIR\n"
              "  --fps F                timeline frames per second (default 24)\n");
  if (a.help()) return 0;
  std::string out = a.value("-o");
  const std::string out_long = a.value("--output");
  if (out.empty()) out = out_long;
  if (out.empty()) throw cli::UsageError("replay: -o OUT.glb is required (see --help)");
  const std::string obj_dir = a.value("--obj-dir");
  const std::string fps = a.value("--fps");
  a.expect_positionals(1, "SESSION");
  a.finish();
  AnimationExportOptions o;
  o.frame_rate = cli::parse_fps(fps, o.frame_rate);
  const auto t0 = std::chrono::steady_clock::now();
  cli::LoadInfo info;
  const Session s = cli::load_session(a.positional(0), &info);
  if (s.frames.empty()) throw Error(a.positional(0), "frames", "the session has no frames to export");
  write_animation_glb(s, out, o);
  // The frames just replayed go to the mesh cache, so the next load is fast.
  if (info.replayed > 0) cli::save_mesh_cache(s, a.positional(0), info);
  std::size_t objs = 0;
  if (!obj_dir.empty()) objs = write_frame_objs(s, obj_dir).size();
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("replayed %zu frames in %.0f ms: wrote %s", s.frames.size(), ms, out.c_str());
  if (!obj_dir.empty()) std::printf(" and %zu OBJ files in %s", objs, obj_dir.c_str());
  std::printf("\n");
  return 0;
}

// ------------------------------------------------------------------ cache
int cmd_cache(const std::vector<std::string>& argv) {
  cli::Args a(argv, "cache",
              "usage: autosculpt cache SESSION [--clear]\n"
              "Replays the frames of SESSION whose mesh is not cached yet (or whose cache is\n"
              "out of date or damaged) and writes each frame's final mesh to SESSION.cache/,\n"
              "so that later loads (info, predict, the viewer) skip the replay. The session\n"
              "file is never changed; deleting SESSION.cache/ is always safe.\n"
              "  --clear   delete SESSION.cache/ instead\n");
  if (a.help()) return 0;
  const bool clear = a.flag("--clear");
  a.expect_positionals(1, "SESSION");
  a.finish();
  const std::string path = a.positional(0);
  if (clear) {
    const int n = clear_frame_cache(path);
    std::printf("removed %s (%d files)\n", frame_cache_dir(path).c_str(), n);
    return 0;
  }
  const auto t0 = std::chrono::steady_clock::now();
  cli::LoadInfo info;
  const Session s = cli::load_session(path, &info);
  const FrameCacheWriteResult r = write_frame_cache(s, path, {}, info.from_cache);  // errors: exit 2
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("cache %s: %d frames written (%.1f MB), %d up to date, %d removed, %d replayed, in %.0f ms\n",
              frame_cache_dir(path).c_str(), r.written, static_cast<double>(r.bytes) / 1e6, r.up_to_date, r.removed,
              info.replayed, ms);
  return 0;
}

// ------------------------------------------------------------------ demo
int cmd_demo(const std::vector<std::string>& argv) {
  cli::Args a(argv, "demo",
              "usage: autosculpt demo SESSION [--method NAME]\n"
              "Loads SESSION, predicts its last frame from the one before, and prints\n"
              "what was predicted and how long it took.\n");
  if (a.help()) return 0;
  PredictOptions opt;
  const std::string method = a.value("--method");
  if (!method.empty()) opt.method = parse_method_or_throw(method);
  a.expect_positionals(1, "SESSION");
  a.finish();
  const auto t0 = std::chrono::steady_clock::now();
  const Session s = load(a.positional(0));
  const double load_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (s.frames.size() < 2) throw Error(a.positional(0), "frames", "the demo needs at least two frames");
  const Keyframe& last = s.frames.back();
  std::printf("loaded %s: %zu frames in %.1f ms\n", a.positional(0).c_str(), s.frames.size(), load_ms);
  const Hints h = predict(s, last.index, opt);
  std::printf("predicted frame %d from frame %d with method '%s' in %.3f ms\n", h.frame, h.source_frame,
              h.method.c_str(), h.elapsed_ms);
  std::printf("  %zu strokes already in frame %d, %zu matched to source strokes\n", last.strokes().size(),
              last.index, h.matches.size());
  for (const StrokeMatch& m : h.matches)
    std::printf("    stroke %lld <- source %lld (score %.2f)\n", static_cast<long long>(m.stroke),
                static_cast<long long>(m.source), m.score);
  std::printf("  %zu hints:\n", h.hints.size());
  for (const StrokeHint& hint : h.hints)
    std::printf("    %-10s from source stroke %lld: %zu samples, radius %.4g, confidence %.2f\n",
                std::string(to_string(hint.brush)).c_str(), static_cast<long long>(hint.source),
                hint.samples.size(), hint.radius, hint.confidence);

  // As if the user had brushed only the first half of the last frame's
  // strokes: how close do the hints come to the strokes actually brushed next?
  const std::vector<const Stroke*> strokes = last.strokes();
  if (strokes.size() >= 2) {
    Session partial = s;
    Keyframe& f = partial.frames.back();
    const std::size_t keep = strokes.size() / 2;
    std::size_t seen = 0;
    std::vector<Operation> ops;
    for (const Operation& op : f.operations) {
      if (std::holds_alternative<Stroke>(op) && seen++ >= keep) continue;
      ops.push_back(op);
    }
    f.operations = ops;
    partial.reindex();
    const Hints hp = predict(partial, last.index, opt);
    const Box3 box = last.current_mesh ? last.current_mesh->bounding_box() : Box3();
    const double diag = box.isEmpty() ? 1.0 : box.diagonal().norm();
    auto mean_distance = [](const std::vector<Sample>& a, const std::vector<Sample>& b) {
      // Mean distance from each sample of a to the nearest sample of b.
      double d = 0;
      for (const Sample& x : a) {
        double best = std::numeric_limits<double>::infinity();
        for (const Sample& y : b) best = std::min(best, (x.p - y.p).norm());
        d += best;
      }
      return a.empty() ? 0.0 : d / static_cast<double>(a.size());
    };
    std::printf("with only the first %zu of its %zu strokes brushed: %zu hints in %.3f ms\n", keep, strokes.size(),
                hp.hints.size(), hp.elapsed_ms);
    for (std::size_t k = keep; k < strokes.size(); ++k) {
      double best = std::numeric_limits<double>::infinity();
      for (const StrokeHint& hint : hp.hints)
        if (hint.brush == strokes[k]->brush) best = std::min(best, mean_distance(strokes[k]->samples, hint.samples));
      if (std::isfinite(best))
        std::printf("    next stroke %lld (%s): nearest hint %.2f%% of the shape's diagonal away\n",
                    static_cast<long long>(strokes[k]->id), std::string(to_string(strokes[k]->brush)).c_str(),
                    100.0 * best / diag);
      else
        std::printf("    next stroke %lld (%s): no hint of that brush\n", static_cast<long long>(strokes[k]->id),
                    std::string(to_string(strokes[k]->brush)).c_str());
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.empty()) {
      std::fputs(main_usage().c_str(), stderr);
      return 2;
    }
    const std::string cmd = args[0];
    args.erase(args.begin());
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      std::fputs(main_usage().c_str(), stdout);
      return 0;
    }
    std::map<std::string, std::function<int(const std::vector<std::string>&)>> commands = {
        {"info", cmd_info}, {"validate", cmd_validate}, {"predict", cmd_predict}, {"replay", cmd_replay}, {"demo", cmd_demo},
        {"cache", cmd_cache}};
    for (const cli::Command& c : cli::commands()) commands.emplace(c.name, c.run);
    auto it = commands.find(cmd);
    if (it == commands.end()) throw cli::UsageError("unknown command '" + cmd + "' (try autosculpt --help)");
    const int code = it->second(args);
    if (code == 0 && !cli::pending_note().empty())
      std::fprintf(stderr, "autosculpt: %s\n", cli::pending_note().c_str());
    return code;
  } catch (const cli::UsageError& e) {
    std::fprintf(stderr, "autosculpt: %s\n", e.what());
    return 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "autosculpt: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "autosculpt: out of memory\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "autosculpt: internal error: %s\n", e.what());
    return 1;
  }
}
