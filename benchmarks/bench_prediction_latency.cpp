// Latency of one prediction update: the user finishes a stroke in F(k) and the
// hints are recomputed (BrushPredictor::predict on the frame with one more
// stroke, warm from the previous update), with N samples in F(k-1).
//
//   build/bin/bench_prediction_latency [--benchmark_filter=...]
//
// Scene: the synthetic creature (similarity/synthetic.h) scaled so that F(k-1)
// holds about N samples (brush radius and stroke count scale with sqrt(N), one
// sample per brush radius, the matcher's resample spacing); F(k) re-brushes
// 60% of its strokes in a shuffled order after a bend of the body, and F(k)'s
// mesh is the bent body (the paper's edit-propagation set-up, the costlier
// path: surface targets come on top of the stroke handles).
//
// Each benchmark iteration replays the whole brushing of F(k), one update per
// stroke, and records every update's time; counters give p50 / p95 over the
// updates after the first (the first also builds the caches of F(k-1):
// "first_ms"), and the mean breakdown (matching, backward pass, forward pass,
// output). Times are the thread's CPU time (the machine is shared).
//
// BM_ColdPredict: predict() on the whole of F(k), as `autosculpt predict` runs it.
//
// BM_Worker{Cold,Warm}/N/R: the viewer's path, the editor's suggestion worker
// (editing/suggestion_worker.h) asked after every stroke (R = 1: F(k)'s mesh
// at another resolution), F(k)'s mesh a new object in every request as the
// editor hands the edited frame over: wall time from the request to its
// result. Cold: a worker computing SuggestionWorker::compute (one predict()
// per request, what the viewer did before session 12); warm: the default
// worker (the predictor kept between requests).
//
// BM_Update_CeresReduced: the same updates with the reduced problem solved by
// Ceres (DeformationBackend::Ceres) instead of the hand-written step.
//
// BM_Update_Reference: the same updates through the naive reference
// configuration (every sample a graph node, the confidences as Ceres
// parameters, Ceres' default solver options, automatic differentiation), run
// in the same process so that the speed-up is a ratio. It replays only the
// first three updates of the sequence, at 500 and 2,000 samples (it is slow).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <ctime>
#include <memory>
#include <vector>

#include "autosculpt/autocomplete/mirror_hint.h"
#include "autosculpt/autocomplete/within_frame_hint.h"
#include "autosculpt/core/session.h"
#include "autosculpt/editing/suggestion_worker.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/mesh/closest_point.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/predict/brush_predictor.h"
#include "autosculpt/predict/predictor.h"
#include "autosculpt/similarity/synthetic.h"
#include "predict/dense_cholesky.h"

using namespace autosculpt;
namespace syn = autosculpt::synthetic;

namespace {

double thread_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Scene {
  Keyframe source;
  Keyframe target;                // with all of F(k)'s strokes
  std::vector<Operation> strokes;  // F(k)'s strokes in brushing order
  std::size_t samples = 0;
};

// other_resolution: F(k)'s mesh is the bent body at another resolution (as
// dynamic topology leaves it): no surface correspondence, F(k)'s surface held
// by point-to-plane targets.
Scene make_scene(int n, bool other_resolution = false) {
  // The default creature with one sample per radius holds about 300 samples;
  // the count grows about as f^1.87 with the factor below (measured).
  const double f = std::pow(std::max(1.0, n / 300.0), 1.0 / 1.87);
  syn::CreatureOptions co;
  co.radius = 0.15 / f;
  co.spacing = 1.0;
  co.strokes_per_cluster = static_cast<int>(std::lround(4 * f));
  co.rings = static_cast<int>(std::lround(3 * f));
  co.dabs = static_cast<int>(std::lround(5 * f));
  co.tentacles = static_cast<int>(std::lround(3 * f));
  syn::FramePairOptions fo;
  fo.motion = syn::Motion::Bend;
  fo.brushed_fraction = 0.6;
  fo.shuffle = true;
  syn::FramePair pair = syn::make_frame_pair(co, fo);
  Scene sc;
  const TriangleMesh body = syn::make_body_mesh(48, 48);
  TriangleMesh bent = other_resolution ? syn::make_body_mesh(37, 41) : body;
  for (Vec3& p : bent.positions) p = syn::move_point(fo.motion, fo.amount, p);
  bent.compute_vertex_normals();
  sc.source = pair.source;
  sc.source.index = 0;
  sc.source.current_mesh = sc.source.start_mesh = std::make_shared<const TriangleMesh>(body);
  sc.target = pair.current;
  sc.target.index = 1;
  sc.target.start_mesh = sc.source.current_mesh;
  sc.target.current_mesh = std::make_shared<const TriangleMesh>(bent);
  sc.strokes = sc.target.operations;
  for (const Stroke* s : static_cast<const Keyframe&>(sc.source).strokes()) sc.samples += s->samples.size();
  return sc;
}

const Scene& scene(int n, bool other_resolution = false) {
  static std::vector<std::pair<std::pair<int, bool>, std::unique_ptr<Scene>>> cache;
  for (auto& [k, s] : cache)
    if (k == std::make_pair(n, other_resolution)) return *s;
  cache.emplace_back(std::make_pair(n, other_resolution), std::make_unique<Scene>(make_scene(n, other_resolution)));
  return *cache.back().second;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double x = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(x);
  const double t = x - static_cast<double>(i);
  return i + 1 < v.size() ? (1 - t) * v[i] + t * v[i + 1] : v[i];
}

BrushPredictorOptions reference_options() {
  BrushPredictorOptions o;
  o.graph.node_spacing_factor = 0.0;  // every sample a node
  o.graph.max_nodes = 0;
  o.solve.reference = true;
  o.solve.max_iterations = 3;  // outer iterations, as the reference column has always run them
  return o;
}

// The bent body of the scene at `rings` x 48 (F(k)'s shape at another topology).
std::shared_ptr<const TriangleMesh> bent_body(int rings) {
  TriangleMesh m = syn::make_body_mesh(rings, 48);
  for (Vec3& p : m.positions) p = syn::move_point(syn::Motion::Bend, syn::FramePairOptions{}.amount, p);
  m.compute_vertex_normals();
  return std::make_shared<const TriangleMesh>(std::move(m));
}

// new_topology_rings > 0: F(k)'s mesh is a new object of another topology in
// every update, as dynamic topology leaves it after each stroke: the bent body
// at new_topology_rings and new_topology_rings + 1 rings, in turn (so its
// surface index is rebuilt every update).
void run_updates(benchmark::State& state, const BrushPredictorOptions& options, std::size_t max_updates,
                 bool other_resolution = false, int new_topology_rings = 0) {
  const Scene& sc = scene(static_cast<int>(state.range(0)), other_resolution);
  const std::size_t updates = std::min(max_updates, sc.strokes.size());
  std::vector<std::shared_ptr<const TriangleMesh>> topologies;
  if (new_topology_rings > 0) topologies = {bent_body(new_topology_rings), bent_body(new_topology_rings + 1)};
  std::vector<double> later, first;
  PredictionTimings sum;
  std::size_t timed = 0, hints = 0;
  for (auto _ : state) {
    BrushPredictor predictor(options);
    predictor.set_source(sc.source);
    Keyframe target = sc.target;
    target.operations.clear();
    double total = 0;
    for (std::size_t k = 0; k < updates; ++k) {
      target.operations.push_back(sc.strokes[k]);
      if (!topologies.empty()) target.current_mesh = topologies[k % 2];
      const double t0 = thread_seconds();
      const Hints h = predictor.predict(target);
      const double dt = 1e3 * (thread_seconds() - t0);
      benchmark::DoNotOptimize(h.hints.data());
      total += dt;
      hints = h.hints.size();
      if (k == 0) {
        first.push_back(dt);
        continue;
      }
      later.push_back(dt);
      const PredictionTimings& t = predictor.timings();
      sum.matching += t.matching;
      sum.alignment += t.alignment;
      sum.backward += t.backward;
      sum.forward += t.forward;
      sum.output += t.output;
      sum.surface += t.surface;
      ++timed;
    }
    state.SetIterationTime(1e-3 * total / static_cast<double>(updates));
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, timed));
  state.counters["samples"] = static_cast<double>(sc.samples);
  state.counters["updates"] = static_cast<double>(updates);
  state.counters["p50_ms"] = percentile(later, 0.5);
  state.counters["p95_ms"] = percentile(later, 0.95);
  state.counters["first_ms"] = percentile(first, 0.5);
  state.counters["match_ms"] = sum.matching / n;
  state.counters["align_ms"] = sum.alignment / n;
  state.counters["backward_ms"] = sum.backward / n;
  state.counters["forward_ms"] = sum.forward / n;
  state.counters["output_ms"] = sum.output / n;
  state.counters["surface_ms"] = sum.surface / n;
  if (!topologies.empty()) state.counters["triangles"] = static_cast<double>(topologies[0]->triangles.size());
  state.counters["hints"] = static_cast<double>(hints);
  state.SetLabel(to_string(resolve_dense_kernel(options.solve.dense_kernel)));
}

// The scene as a session: F(k-1) with its body mesh, F(k) a copy of it with
// every stroke of F(k) brushed and the bent body as its own mesh.
Session scene_session(int n) {
  const Scene& sc = scene(n);
  Session session;
  Keyframe a = sc.source, b = sc.target;
  a.start.kind = StartShape::Kind::Mesh;
  a.start.mesh.kind = MeshRef::Kind::Inline;
  a.start.mesh.mesh = sc.source.current_mesh;
  // Its final shape given too (as the viewer saves it): no replay on load.
  a.mesh.kind = MeshRef::Kind::Inline;
  a.mesh.mesh = sc.source.current_mesh;
  b.start.kind = StartShape::Kind::Copy;
  b.start.copy_of = a.index;
  b.mesh.kind = MeshRef::Kind::Inline;
  b.mesh.mesh = sc.target.current_mesh;
  session.frames = {a, b};
  session.reindex();
  session.resolve_meshes();
  return session;
}

void BM_Update(benchmark::State& state) { run_updates(state, BrushPredictorOptions{}, 1000); }
// The same updates without the analogous change (Registration::analogous_change):
// what it costs.
void BM_Update_NoAnalogous(benchmark::State& state) {
  BrushPredictorOptions o;
  o.registration.analogous_change = false;
  run_updates(state, o, 1000);
}
// F(k)'s mesh at another resolution: its surface as point-to-plane targets
// (the full 12n system), against the same scene without them.
void BM_UpdateOtherResolution(benchmark::State& state) { run_updates(state, BrushPredictorOptions{}, 1000, true); }
void BM_UpdateOtherResolution_NoPlanes(benchmark::State& state) {
  BrushPredictorOptions o;
  o.surface_planes = false;
  run_updates(state, o, 1000, true);
}

// The same updates with the dense factorisation's portable build (no AVX2 +
// FMA; DeformationSolveOptions::dense_kernel): the baseline of that build's
// gain, in the same run. The default (Auto) rows use AVX2 where it runs.
BrushPredictorOptions portable_kernel() {
  BrushPredictorOptions o;
  o.solve.dense_kernel = DenseKernel::Portable;
  return o;
}
void BM_Update_PortableKernel(benchmark::State& state) { run_updates(state, portable_kernel(), 1000); }
void BM_UpdateOtherResolution_PortableKernel(benchmark::State& state) {
  run_updates(state, portable_kernel(), 1000, true);
}

// The warm solve's schedule as it was before session 19 (BrushPredictorOptions::
// warm_skip_steps = 2, two Gauss-Newton steps more per warm update): the
// baseline of that change's gain, in the same run.
BrushPredictorOptions warm_skip_2() {
  BrushPredictorOptions o;
  o.warm_skip_steps = 2;
  return o;
}
void BM_Update_WarmSkip2(benchmark::State& state) { run_updates(state, warm_skip_2(), 1000); }
void BM_UpdateOtherResolution_WarmSkip2(benchmark::State& state) { run_updates(state, warm_skip_2(), 1000, true); }

// F(k)'s mesh of a new topology after every stroke (dynamic topology): the
// second argument is the body's rings (48: about 4,600 triangles, as the
// other benchmarks' meshes; 160: about 15,000).
void BM_UpdateNewTopology(benchmark::State& state) {
  run_updates(state, BrushPredictorOptions{}, 1000, false, static_cast<int>(state.range(1)));
}

// Building F(k)'s surface index (SurfaceQuery) over the bent body at R x 48.
void BM_SurfaceQueryBuild(benchmark::State& state) {
  const std::shared_ptr<const TriangleMesh> m = bent_body(static_cast<int>(state.range(0)));
  std::vector<double> ms;
  for (auto _ : state) {
    const double t0 = thread_seconds();
    SurfaceQuery q(*m);
    const double dt = thread_seconds() - t0;
    benchmark::DoNotOptimize(q.empty());
    ms.push_back(1e3 * dt);
    state.SetIterationTime(dt);
  }
  state.counters["p50_ms"] = percentile(ms, 0.5);
  state.counters["triangles"] = static_cast<double>(m->triangles.size());
}

// The within-frame hint that BrushHintTool runs after every stroke (a row of
// 12 dabs on an icosphere of the given subdivision level: 4, 6, 7 = 5,120,
// 81,920, 327,680 triangles), the frame's mesh a new object (same triangles,
// moved vertices) each update as the editor gives it. Second argument 1: one
// WithinFrameHint kept, its surface query refitted to each new mesh
// (SurfaceCache); 0: a new WithinFrameHint per update (the query built again);
// 2: the query given, refitted outside the timing (BrushHintTool passes its
// predictor's, which the predictor's update indexed already): the hint's own cost.
void BM_WithinFrameHint(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const int mode = static_cast<int>(state.range(1));
  const TriangleMesh sphere = make_icosphere(level);
  Session s;
  Keyframe f;
  f.index = 0;
  f.current_mesh = std::make_shared<const TriangleMesh>(sphere);
  for (int k = 0; k < 12; ++k) {
    Stroke st;
    st.id = static_cast<StrokeId>(k + 1);
    st.brush = BrushType::Draw;
    st.mode = default_mode(st.brush);
    st.radius = 0.08;
    Sample x;
    x.p = Vec3(std::cos(0.2 * k), std::sin(0.2 * k), 0);
    x.n = x.p;
    x.radius = st.radius;
    st.samples = {x};
    f.operations.emplace_back(st);
  }
  s.frames = {f};
  WithinFrameHint hint;
  SurfaceQuery given(sphere);
  std::vector<double> ms;
  int step = 0;
  benchmark::DoNotOptimize(hint.update(s, 0).strokes.size());  // the kept query's first build, untimed
  for (auto _ : state) {
    TriangleMesh moved = sphere;
    const double a = 1.0 + 1e-3 * (++step % 7);
    for (Vec3& p : moved.positions) p.z() *= a;
    moved.compute_vertex_normals();
    s.frames[0].current_mesh = std::make_shared<const TriangleMesh>(std::move(moved));
    if (mode == 2) given.refit(*s.frames[0].current_mesh);
    const double t0 = thread_seconds();
    std::size_t n = 0;
    if (mode == 1) n = hint.update(s, 0).strokes.size();
    else if (mode == 2) n = hint.update(s, 0, &given).strokes.size();
    else n = WithinFrameHint().update(s, 0).strokes.size();
    const double dt = thread_seconds() - t0;
    if (n != 1) state.SkipWithError("the row was not continued");
    ms.push_back(1e3 * dt);
    state.SetIterationTime(dt);
  }
  state.counters["p50_ms"] = percentile(ms, 0.5);
  state.counters["triangles"] = static_cast<double>(sphere.triangles.size());
}

// The mirror hint (mirror_hint.h) on an ellipsoid (mirrored about its three
// axis planes) of 5,120 / 81,920 / 327,680 triangles (first argument: the
// icosphere's level), with the frame's query given, as BrushHintTool passes
// it. Second argument 0: a pair of eyes, then one leg (the common case: one
// pair, one plane tested); 1: twelve mirrored pairs of dabs over the body,
// then a dab (the history's 24 strokes, 276 pairs: the most pairs and planes
// an update reads).
void BM_MirrorHint(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const bool many = state.range(1) != 0;
  TriangleMesh body = make_icosphere(level);
  for (Vec3& p : body.positions) p = p.cwiseProduct(Vec3(1.0, 0.8, 0.7));
  body.compute_vertex_normals();
  const SurfaceQuery query(body);
  auto stroke_at = [&](StrokeId id, BrushType b, const std::vector<Vec3>& dirs) {
    Stroke st;
    st.id = id;
    st.brush = b;
    st.mode = StrokeMode::Surface;
    st.radius = 0.08;
    for (const Vec3& d : dirs) {
      const SurfacePoint sp = query.closest(2.0 * d.normalized());
      Sample x;
      x.p = sp.point;
      x.n = sp.normal;
      x.radius = st.radius;
      st.samples.push_back(x);
    }
    return st;
  };
  Keyframe f;
  f.index = 0;
  f.current_mesh = std::make_shared<const TriangleMesh>(body);
  StrokeId id = 1;
  if (!many) {
    f.operations.emplace_back(stroke_at(id++, BrushType::Draw, {Vec3(0.8, 0.4, 0.5), Vec3(0.8, 0.45, 0.5)}));
    f.operations.emplace_back(stroke_at(id++, BrushType::Draw, {Vec3(0.8, -0.4, 0.5), Vec3(0.8, -0.45, 0.5)}));
    Stroke leg = stroke_at(id++, BrushType::SnakeHook, {Vec3(0.3, 0.8, -0.5)});
    leg.mode = StrokeMode::Freeform;
    for (int i = 1; i <= 4; ++i) {
      Sample x = leg.samples[0];
      x.p += 0.1 * i * Vec3(0.2, 0.6, -0.7).normalized();
      leg.samples.push_back(x);
    }
    f.operations.emplace_back(leg);
  } else {
    for (int k = 0; k < 12; ++k) {
      const double lon = 0.3 + 0.21 * k, lat = -0.6 + 0.1 * k;
      const Vec3 d(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
      f.operations.emplace_back(stroke_at(id++, BrushType::Clay, {d}));
      f.operations.emplace_back(stroke_at(id++, BrushType::Clay, {Vec3(d.x(), -d.y(), d.z())}));
    }
    f.operations.emplace_back(stroke_at(id++, BrushType::Clay, {Vec3(-0.2, 0.5, 0.8)}));
  }
  Session s;
  s.frames = {f};
  std::vector<double> ms;
  for (auto _ : state) {
    const double t0 = thread_seconds();
    const std::size_t n = hint_mirror(s, 0, {}, &query).strokes.size();
    const double dt = thread_seconds() - t0;
    if (n != 1) state.SkipWithError("the mirror image was not hinted");
    ms.push_back(1e3 * dt);
    state.SetIterationTime(dt);
  }
  state.counters["p50_ms"] = percentile(ms, 0.5);
  state.counters["triangles"] = static_cast<double>(body.triangles.size());
}

// One dense factorisation and solve of a Gauss-Newton step's size (12 x
// nodes unknowns with point-to-plane targets, 9 x nodes without; 24 nodes by
// default), by the portable build (second argument 0) and the AVX2 + FMA one (1).
void BM_DenseCholesky(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const DenseKernel kernel = state.range(1) ? DenseKernel::Avx2 : DenseKernel::Portable;
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n);
  const Eigen::MatrixXd H = A * A.transpose() + n * Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
  Eigen::MatrixXd W;
  std::vector<double> ms;
  for (auto _ : state) {
    W = H;
    const double t0 = thread_seconds();
    detail::DenseCholesky llt;
    const bool ok = llt.compute(W, kernel);
    const Eigen::VectorXd x = llt.solve(b);
    const double dt = thread_seconds() - t0;
    benchmark::DoNotOptimize(x.data());
    if (!ok) state.SkipWithError("not positive definite");
    ms.push_back(1e3 * dt);
    state.SetIterationTime(dt);
  }
  state.counters["p50_ms"] = percentile(ms, 0.5);
  state.SetLabel(to_string(resolve_dense_kernel(kernel)));
}

// A cold prediction as `autosculpt predict` runs it (graph build, matching,
// solve, output; the file reading and writing are timed by the CLI benchmark
// in benchmarks/README.md): predict() on the whole frame.
void BM_ColdPredict(benchmark::State& state) {
  const Session session = scene_session(static_cast<int>(state.range(0)));
  std::vector<double> ms;
  for (auto _ : state) {
    const double t0 = thread_seconds();
    const Hints h = predict(session, 1);
    const double dt = thread_seconds() - t0;
    benchmark::DoNotOptimize(h.hints.data());
    ms.push_back(1e3 * dt);
    state.SetIterationTime(dt);
  }
  state.counters["p50_ms"] = percentile(ms, 0.5);
  state.counters["samples"] = static_cast<double>(scene(static_cast<int>(state.range(0))).samples);
}
// The scene as the editor's worker sees it: F(k-1) and F(k) (a copy of it
// with its own mesh), F(k) holding the first `strokes` of its strokes.
std::shared_ptr<const Session> worker_session(const Scene& sc, std::size_t strokes) {
  Session session;
  Keyframe a = sc.source, b = sc.target;
  a.start.kind = StartShape::Kind::Mesh;
  a.start.mesh.kind = MeshRef::Kind::Inline;
  a.start.mesh.mesh = sc.source.current_mesh;
  b.start.kind = StartShape::Kind::Copy;
  b.start.copy_of = a.index;
  b.operations.assign(sc.strokes.begin(), sc.strokes.begin() + static_cast<long>(strokes));
  // A new mesh object, as the edited frame comes in every request.
  b.current_mesh = std::make_shared<const TriangleMesh>(*sc.target.current_mesh);
  session.frames = {a, b};
  return std::make_shared<const Session>(std::move(session));
}

void run_worker(benchmark::State& state, bool warm) {
  const Scene& sc = scene(static_cast<int>(state.range(0)), state.range(1) != 0);
  const std::size_t updates = sc.strokes.size();
  std::vector<double> later, first;
  for (auto _ : state) {
    editing::SuggestionWorker worker(warm ? editing::SuggestionWorker::Compute{}
                                          : editing::SuggestionWorker::Compute(&editing::SuggestionWorker::compute));
    double total = 0;
    for (std::size_t k = 1; k <= updates; ++k) {
      editing::SuggestionRequest r;
      r.session = worker_session(sc, k);
      r.frame_pos = 1;
      r.generation = static_cast<long>(k);
      const auto t0 = std::chrono::steady_clock::now();
      worker.request(std::move(r));
      if (!worker.wait_idle(600000)) state.SkipWithError("the worker did not finish");
      const std::optional<editing::SuggestionResult> res = worker.take();
      const double dt = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (!res || !res->error.empty()) state.SkipWithError(res ? res->error.c_str() : "no result");
      total += dt;
      (k == 1 ? first : later).push_back(dt);
    }
    state.SetIterationTime(1e-3 * total / static_cast<double>(updates));
  }
  state.counters["samples"] = static_cast<double>(sc.samples);
  state.counters["updates"] = static_cast<double>(updates);
  state.counters["p50_ms"] = percentile(later, 0.5);
  state.counters["p95_ms"] = percentile(later, 0.95);
  state.counters["first_ms"] = percentile(first, 0.5);
}
void BM_WorkerCold(benchmark::State& state) { run_worker(state, false); }
void BM_WorkerWarm(benchmark::State& state) { run_worker(state, true); }

void BM_Update_Reference(benchmark::State& state) { run_updates(state, reference_options(), 3); }
// The same reduced problem (R, T folded into the nodes) solved by Ceres
// instead of the hand-written Gauss-Newton step: the side-by-side the solver
// choice rests on.
void BM_Update_CeresReduced(benchmark::State& state) {
  BrushPredictorOptions o;
  o.solve.backend = DeformationBackend::Ceres;
  run_updates(state, o, 1000);
}

}  // namespace

BENCHMARK(BM_Update)->Arg(500)->Arg(2000)->Arg(5000)->Arg(20000)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Update_NoAnalogous)->Arg(2000)->Arg(5000)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UpdateOtherResolution)->Arg(500)->Arg(2000)->Arg(5000)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Update_PortableKernel)->Arg(2000)->Arg(5000)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UpdateOtherResolution_PortableKernel)->Arg(2000)->Arg(5000)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UpdateOtherResolution_NoPlanes)->Arg(500)->Arg(2000)->Arg(5000)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Update_WarmSkip2)->Arg(2000)->Arg(5000)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UpdateOtherResolution_WarmSkip2)->Arg(2000)->Arg(5000)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UpdateNewTopology)->Args({2000, 48})->Args({2000, 160})->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WithinFrameHint)->ArgsProduct({{4, 6, 7}, {0, 1, 2}})->UseManualTime()->Iterations(10)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MirrorHint)->ArgsProduct({{4, 6, 7}, {0, 1}})->UseManualTime()->Iterations(10)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DenseCholesky)->ArgsProduct({{216, 288, 576}, {0, 1}})->UseManualTime()->Iterations(200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SurfaceQueryBuild)->Arg(48)->Arg(160)->Arg(1000)->UseManualTime()->Iterations(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ColdPredict)->Arg(500)->Arg(2000)->Arg(5000)->UseManualTime()->Iterations(5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WorkerCold)->Args({2000, 0})->Args({2000, 1})->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WorkerWarm)->Args({2000, 0})->Args({2000, 1})->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Update_CeresReduced)->Arg(500)->Arg(2000)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Update_Reference)->Arg(500)->Arg(2000)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);

// --write-sessions DIR: also writes the scenes as DIR/scene_<N>.autosculpt.json
// (for timing `autosculpt predict` as a whole process), then runs as usual.
int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--write-sessions") == 0 && i + 1 < argc) {
      const std::string dir = argv[++i];
      for (int n : {500, 2000, 5000}) write_session(scene_session(n), dir + "/scene_" + std::to_string(n) + ".autosculpt.json");
      continue;
    }
    args.push_back(argv[i]);
  }
  bool listing = false;  // --benchmark_list_tests runs nothing: no warm-up either
  for (char* a : args) listing = listing || std::strncmp(a, "--benchmark_list_tests", 22) == 0;
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  // Untimed, one pass of warm updates first: the process's first predictions
  // ran up to a third slower (heap growth, caches), which favoured whichever
  // benchmark came later in comparisons within the run.
  if (!listing) {
    const Scene& sc = scene(2000);
    BrushPredictor warm_up;
    warm_up.set_source(sc.source);
    Keyframe target = sc.target;
    target.operations.clear();
    for (const Operation& op : sc.strokes) {
      target.operations.push_back(op);
      benchmark::DoNotOptimize(warm_up.predict(target).hints.data());
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
