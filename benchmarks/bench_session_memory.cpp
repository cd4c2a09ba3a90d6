// Issue 16's memory target: 30 keyframes of 500k triangles each that copy one
// another take <= 1.5 GB once opened in the editor, and the bytes per
// triangle per keyframe that costs.
//
// The session: a torus of 500 x 500 quads (250,000 vertices, 500,000
// triangles) as the base (an inline mesh), frame 0 from it and each later
// frame a copy of the one before with a few strokes of its own (12 samples,
// clay / draw / inflate / smooth, radius 0.03), as a user refines a pose frame
// by frame. Opening it (no mesh cache) shows the last frame, whose chain is
// every frame: all 30 are replayed. Measured: the process's resident memory
// after the open minus before it (malloc_trim first), for 1, 10 and 30 frames
// in the same run; bytes / (frames x triangles) is the cost per triangle per
// keyframe, and the slope between 10 and 30 frames the cost of one more frame.
//
// Second argument: 1 keeps the frames away from the shown one in blocks
// shared with the frame they copy (EditorOptions::share_frame_shapes, the
// default), 0 each as a plain TriangleMesh of its own (what every frame did
// before): both in the same run. Also reported: the peak resident memory
// during the open (VmHWM after resetting it; the replay holds full meshes
// while it runs), the blocks' own bytes (each shared block counted once),
// and the fraction of a kept frame's blocks that are the ones of the frame
// it copies.
//
//   bench_session_memory [--benchmark_...]   (AUTOSCULPT_BENCH_GRID=N: N x N quads, default 500)
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "autosculpt/editing/editor.h"
#include "autosculpt/io/session_io.h"

using namespace autosculpt;
namespace fs = std::filesystem;

namespace {

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

constexpr double kR = 1.0, kr = 0.4;

Vec3 torus_point(double u, double v) {
  return Vec3((kR + kr * std::cos(v)) * std::cos(u), (kR + kr * std::cos(v)) * std::sin(u), kr * std::sin(v));
}
Vec3 torus_normal(double u, double v) { return Vec3(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v)); }

TriangleMesh torus(int n) {
  TriangleMesh m;
  const double tau = 2 * 3.14159265358979323846;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) m.positions.push_back(torus_point(tau * i / n, tau * j / n));
  auto id = [n](int i, int j) { return static_cast<int32_t>((i % n) * n + (j % n)); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  m.compute_vertex_normals();
  return m;
}

Session copied_frames(int frames, int grid) {
  Session s;
  s.base.kind = MeshRef::Kind::Inline;
  s.base.mesh = std::make_shared<const TriangleMesh>(torus(grid));
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> u01(0, 1);
  const BrushType brushes[] = {BrushType::Clay, BrushType::Draw, BrushType::Inflate, BrushType::Smooth};
  StrokeId id = 1;
  for (int f = 0; f < frames; ++f) {
    Keyframe k;
    k.index = f;
    if (f > 0) {
      k.start.kind = StartShape::Kind::Copy;
      k.start.copy_of = f - 1;
    }
    for (int i = 0; i < 4; ++i) {
      Stroke st;
      st.id = id++;
      st.brush = brushes[i % 4];
      st.mode = default_mode(st.brush);
      st.radius = 0.03;
      st.strength = 0.3;
      const double u0 = 6.28 * u01(rng), v0 = 6.28 * u01(rng);
      for (int j = 0; j < 12; ++j) {
        Sample smp;
        smp.p = torus_point(u0 + 0.01 * j, v0);
        smp.n = torus_normal(u0 + 0.01 * j, v0);
        smp.radius = st.radius;
        smp.pressure = 0.8;
        st.samples.push_back(smp);
      }
      k.operations.emplace_back(std::move(st));
    }
    s.frames.push_back(std::move(k));
  }
  return s;
}

// VmHWM (peak resident) in bytes; reset_peak() starts it again from now (Linux >= 4.0).
double peak_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) * 1024.0;
  return 0;
}
void reset_peak() { std::ofstream("/proc/self/clear_refs") << "5"; }

double resident_bytes() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

void BM_OpenCopiedFrames(benchmark::State& state) {
  const int frames = static_cast<int>(state.range(0));
  const bool share = state.range(1) == 1;
  const int grid = env_int("AUTOSCULPT_BENCH_GRID", 500);
  const char* t = std::getenv("AUTOSCULPT_TMP");
  const fs::path dir = fs::path(t && *t ? t : fs::temp_directory_path().string()) /
                       ("autosculpt-bench-memory-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "copies.autosculpt.json").string();
  write_session(copied_frames(frames, grid), path);
  double triangles = 0, bytes = 0, peak = 0, blocks = 0, shared = 0, kept = 0, load_s = 0;
  for (auto _ : state) {
    malloc_trim(0);
    const double before = resident_bytes();
    reset_peak();
    editing::EditorOptions o;
    o.share_frame_shapes = share;
    o.suggestions = false;
    o.autosave_seconds = 0;
    o.log = [](const std::string&) {};
    {
      editing::Editor e(o);
      const auto t0 = std::chrono::steady_clock::now();
      e.load(path);
      triangles = static_cast<double>(e.doc().mesh().triangle_count());
      load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      malloc_trim(0);
      bytes = resident_bytes() - before;
      peak = peak_bytes() - before;
      std::vector<const BlockMesh*> all;
      double n = 0, same = 0;
      for (int pos = 0; pos < e.doc().frame_count(); ++pos) {
        const auto b = e.doc().kept_shape(pos);
        if (!b) continue;
        all.push_back(b.get());
        ++kept;
        if (pos > 0 && e.doc().kept_shape(pos - 1)) {
          n += static_cast<double>(b->block_count());
          same += static_cast<double>(b->blocks_shared_with(*e.doc().kept_shape(pos - 1)));
        }
      }
      blocks = static_cast<double>(BlockMesh::distinct_bytes(all));
      shared = n > 0 ? same / n : 0;
    }
  }
  fs::remove_all(dir);
  state.counters["frames"] = frames;
  state.counters["shared_blocks"] = share;
  state.counters["peak_MB"] = peak / 1e6;
  state.counters["blocks_MB"] = blocks / 1e6;
  state.counters["kept_frames"] = kept;
  state.counters["block_share"] = shared;
  state.counters["open_s"] = load_s;
  state.counters["triangles_per_frame"] = triangles;
  state.counters["resident_MB"] = bytes / 1e6;
  state.counters["bytes_per_tri_per_frame"] = bytes / (frames * triangles);
}
BENCHMARK(BM_OpenCopiedFrames)
    ->ArgNames({"frames", "shared"})
    ->Args({1, 0})->Args({1, 1})->Args({10, 0})->Args({10, 1})->Args({30, 0})->Args({30, 1})
    ->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
