// Opening a long session with and without the keyframe mesh cache
// (include/autosculpt/sculpt/frame_cache.h). Issue 16's target: a 5,000-stroke,
// 30-keyframe session opens (`autosculpt info`) in <= 1 s with its cache.
//
// The session is generated here: 30 keyframes on the default sphere, frame 0
// from the base and each later one a copy of the one before, strokes of 12
// samples on the unit sphere with surface brushes (draw, clay, inflate,
// crease, flatten, smooth) of radius 0.05-0.12 and a few drags, spread over
// the frames as a user adds detail frame by frame.
//
//   bench_session_cache [--benchmark_...]      Google Benchmark, on a
//       smaller session (AUTOSCULPT_BENCH_STROKES strokes, default 600) so a
//       run takes about a minute: replaying every frame (the baseline, one
//       iteration) against loading every frame from the cache, same run.
//   bench_session_cache --make-session DIR [STROKES] [FRAMES] [copy|base]
//       writes DIR/long.autosculpt.json (default 5000 strokes, 30 frames,
//       each frame a copy of the one before; `base`: every frame from the
//       base shape) and exits: time `autosculpt info` or the viewer's first
//       frame on it with and without `autosculpt cache`.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <random>
#include <string>
#include <unistd.h>

#include "autosculpt/editing/editor.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/sculpt/frame_cache.h"

using namespace autosculpt;
namespace fs = std::filesystem;

namespace {

Session make_long_session(int strokes, int frames, bool copies = true) {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> u(-1, 1), u01(0, 1);
  const BrushType surface[] = {BrushType::Draw, BrushType::Clay, BrushType::Inflate,
                               BrushType::Crease, BrushType::Flatten, BrushType::Smooth};
  Session s;
  StrokeId id = 1;
  // The first frame gets 3x the strokes of each later one (blocking out, then details).
  const double per = static_cast<double>(strokes) / (frames + 2);
  int made = 0;
  for (int f = 0; f < frames; ++f) {
    Keyframe k;
    k.index = f;
    if (f > 0 && copies) {
      k.start.kind = StartShape::Kind::Copy;
      k.start.copy_of = f - 1;
    }
    const int want = f == frames - 1 ? strokes - made : static_cast<int>((f == 0 ? 3 : 1) * per);
    for (int i = 0; i < want; ++i, ++made) {
      Stroke st;
      st.id = id++;
      const bool drag = i % 25 == 24;
      st.brush = drag ? BrushType::Drag : surface[static_cast<std::size_t>(i) % 6];
      st.mode = default_mode(st.brush);
      st.radius = 0.05 + 0.07 * u01(rng);
      st.strength = 0.3 + 0.4 * u01(rng);
      const Vec3 a = Vec3(u(rng), u(rng), u(rng)).normalized();
      const Vec3 step = Vec3(u(rng), u(rng), u(rng)).cross(a).normalized() * (drag ? 0.02 : 0.03);
      for (int j = 0; j < 12; ++j) {
        Sample smp;
        const Vec3 d = drag ? a : (a + j * step).normalized();
        smp.p = drag ? a * (1.0 + 0.01 * j) : d;
        smp.n = d;
        smp.pressure = 0.6 + 0.4 * u01(rng);
        smp.radius = st.radius;
        st.samples.push_back(smp);
      }
      k.operations.emplace_back(std::move(st));
    }
    s.frames.push_back(std::move(k));
  }
  return s;
}

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

struct Fixture {
  std::string dir, path;
  Fixture() {
    const char* env = std::getenv("AUTOSCULPT_TMP");
    const fs::path root = env && *env ? fs::path(env) : fs::temp_directory_path();
    dir = (root / ("autosculpt-bench-cache-" + std::to_string(::getpid()))).string();
    fs::create_directories(dir);
    path = dir + "/long.autosculpt.json";
    write_session(make_long_session(env_int("AUTOSCULPT_BENCH_STROKES", 600), 30), path);
    Session s = read_session(path);
    FrameLoader l(s, path, {}, false);
    l.load_all();
    write_frame_cache(s, path);
  }
  ~Fixture() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void count_triangles(benchmark::State& state, const Session& s) {
  double tris = 0;
  for (const Keyframe& k : s.frames) tris += k.current_mesh ? static_cast<double>(k.current_mesh->triangle_count()) : 0;
  state.counters["triangles"] = tris;
}

// The baseline: read the session, replay every frame (what every load did before the cache).
void BM_OpenReplayAll(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) {
    Session s = read_session(f.path);
    FrameLoader l(s, f.path, {}, false);
    l.load_all();
    benchmark::DoNotOptimize(s.frames.back().current_mesh);
    state.PauseTiming();
    count_triangles(state, s);
    state.ResumeTiming();
  }
}
BENCHMARK(BM_OpenReplayAll)->Unit(benchmark::kMillisecond)->Iterations(1);

// Read the session, every frame from its cache file (keys, integrity checks included).
void BM_OpenFromCache(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) {
    Session s = read_session(f.path);
    FrameLoader l(s, f.path);
    l.load_all();
    if (l.report().from_cache != static_cast<int>(s.frames.size())) state.SkipWithError("cache missed");
    benchmark::DoNotOptimize(s.frames.back().current_mesh);
  }
}
BENCHMARK(BM_OpenFromCache)->Unit(benchmark::kMillisecond);

// Only the last frame (what a viewer shows first, or predict --frame K needs).
void BM_OpenLastFrameFromCache(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) {
    Session s = read_session(f.path);
    FrameLoader l(s, f.path);
    l.load(static_cast<int>(s.frames.size()) - 1);
    benchmark::DoNotOptimize(s.frames.back().current_mesh);
  }
}
BENCHMARK(BM_OpenLastFrameFromCache)->Unit(benchmark::kMillisecond);

// The parse alone, for scale.
void BM_ReadSessionOnly(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(read_session(f.path));
}
BENCHMARK(BM_ReadSessionOnly)->Unit(benchmark::kMillisecond);

// Issue 16's save target: the UI thread's stall when saving (Ctrl+S) a long
// session that was just sculpted. Arg 0: the synchronous save (serialise,
// write, verify and write the mesh cache, all before save() returns: what
// every save did before the save worker); arg 1: the save in the background
// (save() takes the snapshot and returns; the worker writes). Each iteration
// first commits a stroke on the last frame (not timed), so there is always
// something to save and the shown frame's mesh must be converted for the
// snapshot; the background save is waited for outside the timing. Second
// arg 0: as opened (only the shown frame built, so only its cache file is
// written); 1: every frame built first (as after visiting them all: the
// save then checks and writes the cache of all 30).
// A short clay stroke on the side of the unit sphere at height z; z then moves
// on (a band of strokes, each on fresh surface).
Stroke next_dab_stroke(double& z) {
  Stroke st;
  st.brush = BrushType::Clay;
  st.radius = 0.08;
  st.strength = 0.4;
  for (int j = 0; j < 12; ++j) {
    Sample smp;
    smp.p = Vec3(1, 0.02 * j - 0.1, z).normalized();
    smp.n = smp.p;
    smp.radius = st.radius;
    st.samples.push_back(smp);
  }
  z = z > 0.5 ? -0.5 : z + 0.05;
  return st;
}

void BM_SaveUiStall(benchmark::State& state) {
  const Fixture& f = fixture();
  const bool background = state.range(0) == 1;
  const std::string path = f.dir + (background ? "/save-bg.autosculpt.json" : "/save-sync.autosculpt.json");
  fs::copy_file(f.path, path, fs::copy_options::overwrite_existing);
  fs::remove_all(frame_cache_dir(path));
  fs::copy(frame_cache_dir(f.path), frame_cache_dir(path), fs::copy_options::recursive);
  editing::EditorOptions o;
  o.suggestions = false;
  o.autosave_seconds = 0;
  o.background_saves = background;
  o.log = [](const std::string&) {};
  editing::Editor e(o);
  e.load(path);
  if (state.range(1) == 1) (void)e.doc().session();  // every frame built (as after visiting them all)
  double z = -0.5;
  for (auto _ : state) {
    state.PauseTiming();
    e.commit({next_dab_stroke(z)});
    state.ResumeTiming();
    e.save();
    state.PauseTiming();
    e.wait_saves();
    if (e.status().rfind("saved ", 0) != 0) state.SkipWithError(e.status().c_str());
    state.ResumeTiming();
  }
  state.counters["worker_ms"] = e.last_save().serialize_ms + e.last_save().write_ms + e.last_save().cache_ms;
  state.counters["file_MB"] = static_cast<double>(e.last_save().bytes) / 1e6;
}
BENCHMARK(BM_SaveUiStall)
    ->Args({0, 0})->Args({1, 0})->Args({0, 1})->Args({1, 1})
    ->Unit(benchmark::kMillisecond)->Iterations(10);

// Issue 16, third part: what the suggestion worker does before it can
// compute, after the session was opened from its cache (only the shown
// frame built by the editor). Arg 0: FrameCompletion::All, every frame the
// editor has not built read from the cache again for every request (what
// the worker did before); 1: FrameCompletion::Needed, only the frames the
// tool reads (the shown frame and the one before it), kept between requests
// while unchanged. Each iteration commits a stroke on the shown frame (not
// timed), then asks for suggestions; the time is from the request to the
// moment the worker starts computing (the compute itself is a no-op here,
// so the predictor's time is not in it).
void BM_SuggestionFrames(benchmark::State& state) {
  const Fixture& f = fixture();
  // One file per run: an editor leaves its journal (unsaved strokes) next to it.
  const std::string path = f.dir + "/suggest-" + std::to_string(state.range(0)) + ".autosculpt.json";
  fs::copy_file(f.path, path, fs::copy_options::overwrite_existing);
  fs::remove_all(frame_cache_dir(path));
  fs::copy(frame_cache_dir(f.path), frame_cache_dir(path), fs::copy_options::recursive);
  std::mutex mu;
  std::chrono::steady_clock::time_point started;
  int meshes = 0;
  editing::EditorOptions o;
  o.autosave_seconds = 0;
  o.log = [](const std::string&) {};
  o.worker_frames = state.range(0) == 1 ? editing::FrameCompletion::Needed : editing::FrameCompletion::All;
  o.compute = [&](const editing::SuggestionRequest& r) {
    std::lock_guard<std::mutex> l(mu);
    started = std::chrono::steady_clock::now();
    meshes = 0;
    for (const Keyframe& k : r.session->frames) meshes += k.current_mesh != nullptr;
    editing::SuggestionResult res;
    res.generation = r.generation;
    return res;
  };
  editing::Editor e(o);
  e.load(path);
  e.wait_suggestions();
  double z = -0.5, total_ms = 0;
  for (auto _ : state) {
    state.PauseTiming();
    e.commit({next_dab_stroke(z)});
    e.wait_suggestions();  // the request commit() made
    const auto t0 = std::chrono::steady_clock::now();
    state.ResumeTiming();
    e.request_suggestions();
    e.wait_suggestions();
    state.PauseTiming();
    {
      std::lock_guard<std::mutex> l(mu);
      const double ms = std::chrono::duration<double, std::milli>(started - t0).count();
      total_ms += ms;
      state.SetIterationTime(ms / 1000.0);
    }
    state.ResumeTiming();
  }
  state.counters["frames_with_meshes"] = meshes;
  state.counters["to_compute_ms"] = total_ms / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SuggestionFrames)->Arg(0)->Arg(1)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(10);

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::strcmp(argv[1], "--make-session") == 0) {
    const int strokes = argc >= 4 ? std::atoi(argv[3]) : 5000;
    const int frames = argc >= 5 ? std::atoi(argv[4]) : 30;
    const std::string start = argc >= 6 ? argv[5] : "copy";
    if (strokes < 1 || frames < 1 || (start != "copy" && start != "base")) {
      std::fprintf(stderr, "bench_session_cache: STROKES and FRAMES must be >= 1, the start copy or base\n");
      return 2;
    }
    fs::create_directories(argv[2]);
    const std::string path = std::string(argv[2]) + "/long.autosculpt.json";
    write_session(make_long_session(strokes, frames, start == "copy"), path);
    std::printf("wrote %s: %d strokes over %d frames (%s)\n", path.c_str(), strokes, frames, start.c_str());
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
