// Accuracy of the brush prediction across frames, on frame pairs generated in
// code where the truth is known (similarity/synthetic.h): F(k-1) is a sculpted
// creature, F(k) re-brushes part of its strokes after a motion of the body.
// For each not-yet-brushed source stroke the truth is the stroke moved by the
// body's motion; a hint is a hit when its mean distance to the truth (both
// resampled by arc length) is within 2% of the bounding-box diagonal.
//
//   build/bin/bench_prediction_accuracy [--quick] [--replay] > table.md
//
// Prints one markdown table per motion family: per method, the hit rate and
// the median error (% of the diagonal), plus the best rigid motion fitted to
// the true correspondences as a reference row.
//
// Default (cold): one predict(session, 1) per frame pair, with all of F(k)'s
// strokes brushed. --replay ("semi-causal replay" row): the frame pairs as a
// viewer updates them, one warm BrushPredictor fed F(k)'s strokes one at a
// time in their brushing order, predict() after each (what
// bench_prediction_latency.cpp times), with predict()'s options for the
// default method. The table scores the last update (all strokes brushed) as
// the cold mode does; below it, the mean over the updates after the first of
// each update's hit rate on the source strokes not re-brushed yet at that
// update (per pair.truth).
//
// With ACC_DEBUG set, prints on stderr per frame pair and method how many
// hints were hits and how many of the stroke matches were right (and, for the
// true-handles reference, its hits); ACC_DEBUG=2 adds per current stroke its
// height, the source stroke it re-brushes and the one it was matched to;
// ACC_DEBUG=3 adds per not-yet-brushed source stroke its height and its
// hint's error (and the true-handles reference's).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "autosculpt/core/session.h"
#include "autosculpt/predict/brush_predictor.h"
#include "autosculpt/predict/deformation_graph.h"
#include "autosculpt/predict/predictor.h"
#include "autosculpt/similarity/synthetic.h"

using namespace autosculpt;
namespace syn = autosculpt::synthetic;

namespace {

std::vector<Vec3> resample(const std::vector<Vec3>& pts, int n) {
  std::vector<Vec3> out;
  if (pts.empty()) return out;
  std::vector<double> acc(pts.size(), 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) acc[i] = acc[i - 1] + (pts[i] - pts[i - 1]).norm();
  const double L = acc.back();
  for (int k = 0; k < n; ++k) {
    const double s = L * k / std::max(1, n - 1);
    std::size_t i = 1;
    while (i < pts.size() && acc[i] < s) ++i;
    if (i >= pts.size() || L == 0) {
      out.push_back(pts.back());
      continue;
    }
    const double seg = acc[i] - acc[i - 1];
    const double t = seg > 0 ? (s - acc[i - 1]) / seg : 0.0;
    out.push_back((1 - t) * pts[i - 1] + t * pts[i]);
  }
  return out;
}

double stroke_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  const auto ra = resample(a, 32), rb = resample(b, 32);
  double d = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) d += (ra[i] - rb[i]).norm();
  return d / static_cast<double>(ra.size());
}

std::vector<Vec3> positions(const std::vector<Sample>& s) {
  std::vector<Vec3> p;
  for (const Sample& x : s) p.push_back(x.p);
  return p;
}

// Best rigid motion (Kabsch) mapping src to dst.
Eigen::Affine3d fit_rigid(const std::vector<Vec3>& src, const std::vector<Vec3>& dst) {
  Vec3 cs = Vec3::Zero(), cd = Vec3::Zero();
  for (std::size_t i = 0; i < src.size(); ++i) {
    cs += src[i];
    cd += dst[i];
  }
  cs /= static_cast<double>(src.size());
  cd /= static_cast<double>(src.size());
  Mat3 H = Mat3::Zero();
  for (std::size_t i = 0; i < src.size(); ++i) H += (src[i] - cs) * (dst[i] - cd).transpose();
  Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  const Mat3 R = svd.matrixV() * D * svd.matrixU().transpose();
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  t.linear() = R;
  t.translation() = cd - R * cs;
  return t;
}

struct Tally {
  int hits = 0, total = 0;
  std::vector<double> errors;  // % of diagonal
  void add(double err_pct) {
    ++total;
    hits += err_pct <= 2.0;
    errors.push_back(err_pct);
  }
  double median() {
    if (errors.empty()) return 0;
    std::nth_element(errors.begin(), errors.begin() + static_cast<long>(errors.size() / 2), errors.end());
    return errors[errors.size() / 2];
  }
};

struct Variant {
  const char* name;
  double brushed;
  bool shuffle;
  double split;
  bool merge;
  double noise;
  double spacing;
  double scale;
  int shape;  // 0: F(k) already in its new shape, 1: the same at another resolution, 2: bare copy of F(k-1)
  double trim = 0;  // each end of a re-brushed stroke trimmed or extended by up to trim/2 of its length
};

}  // namespace

int main(int argc, char** argv) {
  // ACC_DEBUG set: level 1 unless it names a higher one (read once).
  const char* debug_env = std::getenv("ACC_DEBUG");
  const int debug = debug_env ? std::max(1, std::atoi(debug_env)) : 0;
  // --quick: one seed; --variant TEXT / --motion NAME / --method TEXT: only the
  // variants (columns) and motions (tables) containing TEXT; --method NAME: that row only;
  // --seeds N: N seeds per cell instead of 3 (the tables in benchmarks/README.md use 3).
  // --no-analogous-change: BrushPredictorOptions::Registration::analogous_change off.
  // --portable-kernel: the solver's portable dense factorisation (DenseKernel::Portable).
  bool quick = false, replay = false, analogous = true;
  DenseKernel kernel = DenseKernel::Auto;
  int seed_count = 3;
  std::string only_variant, only_motion, only_method;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") quick = true;
    else if (a == "--replay") replay = true;
    else if (a == "--no-analogous-change") analogous = false;
    else if (a == "--portable-kernel") kernel = DenseKernel::Portable;
    else if (a == "--variant" && i + 1 < argc) only_variant = argv[++i];
    else if (a == "--motion" && i + 1 < argc) only_motion = argv[++i];
    else if (a == "--method" && i + 1 < argc) only_method = argv[++i];
    else if (a == "--seeds" && i + 1 < argc) seed_count = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: bench_prediction_accuracy [--quick] [--replay] [--no-analogous-change] [--portable-kernel] [--seeds N] [--variant TEXT] [--motion NAME] [--method NAME]\n");
      return 2;
    }
  }
  std::vector<Variant> variants = {
      {"20% brushed", 0.2, false, 0, false, 0, 1, 1, 0},     {"40% brushed", 0.4, false, 0, false, 0, 1, 1, 0},
      {"60% brushed", 0.6, false, 0, false, 0, 1, 1, 0},     {"40% shuffled", 0.4, true, 0, false, 0, 1, 1, 0},
      {"40% split", 0.4, true, 0.5, false, 0, 1, 1, 0},      {"40% merged", 0.4, true, 0, true, 0, 1, 1, 0},
      {"40% noisy", 0.4, true, 0, false, 0.3, 1, 1, 0},      {"40% resampled x2", 0.4, true, 0, false, 0, 2.0, 1, 0},
      {"40% scene x1000", 0.4, true, 0, false, 0, 1, 1000, 0}, {"40% other mesh resolution", 0.4, true, 0, false, 0, 1, 1, 1},
      {"40% F(k) bare", 0.4, true, 0, false, 0, 1, 1, 2},
      {"40% trimmed", 0.4, true, 0, false, 0, 1, 1, 0, 0.5},
      {"40% trimmed, other mesh resolution", 0.4, true, 0, false, 0, 1, 1, 1, 0.5},
      {"40% trimmed, F(k) bare", 0.4, true, 0, false, 0, 1, 1, 2, 0.5},
  };
  std::vector<syn::Motion> motions = {syn::Motion::Rigid, syn::Motion::Bend, syn::Motion::Twist,
                                            syn::Motion::Growth, syn::Motion::Wave, syn::Motion::Joint};
  std::vector<std::string> methods = {"semi-causal", "semi-causal --refine", "causal", "identity",
                                            "rigid fit to truth (reference)", "deformation from true handles (reference)",
                                            "deformation from true handles, re-brushed parts only (reference)"};
  if (replay) methods = {"semi-causal replay"};
  const int seeds = quick ? 1 : seed_count;
  auto keep = [](auto& v, const std::string& text, auto name) {
    if (text.empty()) return;
    v.erase(std::remove_if(v.begin(), v.end(), [&](const auto& x) { return name(x).find(text) == std::string::npos; }),
            v.end());
  };
  keep(variants, only_variant, [](const Variant& v) { return std::string(v.name); });
  keep(motions, only_motion, [](syn::Motion m) { return syn::to_string(m); });
  if (!only_method.empty())  // a method's full name
    methods.erase(std::remove_if(methods.begin(), methods.end(), [&](const std::string& m) { return m != only_method; }),
                  methods.end());

  std::printf("Prediction accuracy: share of not-yet-brushed strokes whose hint lies within 2%% of the\n"
              "bounding-box diagonal of the truth, and the median error (%% of the diagonal). %d seed(s) per cell.\n\n",
              seeds);
  for (syn::Motion m : motions) {
    std::map<std::string, std::map<std::string, Tally>> table;  // method -> variant -> tally
    std::map<std::string, std::pair<int, int>> table_repeat;    // method -> (brushed strokes, hinted anyway)
    std::map<std::string, std::pair<double, int>> replay_rate;  // variant -> (sum of update hit rates, updates)
    for (const Variant& v : variants) {
      for (int seed = 1; seed <= seeds; ++seed) {
        syn::CreatureOptions co;
        co.seed = static_cast<std::uint32_t>(seed);
        syn::FramePairOptions fo;
        fo.motion = m;
        fo.brushed_fraction = v.brushed;
        fo.shuffle = v.shuffle;
        fo.split = v.split;
        fo.merge = v.merge;
        fo.noise = v.noise;
        fo.spacing_ratio = v.spacing;
        fo.trim = v.trim;
        fo.seed = static_cast<std::uint32_t>(100 + seed);
        syn::FramePair pair = syn::make_frame_pair(co, fo);
        Eigen::Affine3d S = Eigen::Affine3d::Identity();
        S.linear() *= v.scale;
        for (Stroke* s : pair.source.strokes()) transform_stroke(*s, S);
        for (Stroke* s : pair.current.strokes()) transform_stroke(*s, S);

        // Truth for every source stroke, and which ones were brushed.
        const std::vector<const Stroke*> src = static_cast<const Keyframe&>(pair.source).strokes();
        std::vector<char> brushed(src.size(), 0);
        for (const auto& t : pair.truth)
          for (int j : t) brushed[static_cast<std::size_t>(j)] = 1;
        std::vector<std::vector<Vec3>> truth;
        Box3 box;
        std::vector<Vec3> all_src, all_dst;
        for (const Stroke* s : src) {
          Stroke moved = *s;
          // Undo the scale, move, redo the scale: the motion is defined at scale 1.
          Eigen::Affine3d Si = S.inverse();
          transform_stroke(moved, Si);
          syn::move_stroke(moved, m, fo.amount);
          transform_stroke(moved, S);
          truth.push_back(positions(moved.samples));
          for (const Sample& x : s->samples) box.extend(x.p), all_src.push_back(x.p);
          for (const Sample& x : moved.samples) box.extend(x.p), all_dst.push_back(x.p);
        }
        const double diag = box.diagonal().norm();

        Session session;
        pair.source.index = 0;
        pair.current.index = 1;
        // Meshes: F(k-1)'s body; F(k) either the moved body or a bare copy.
        TriangleMesh body = syn::make_body_mesh(48, 48);
        for (Vec3& p : body.positions) p = S * p;
        body.compute_vertex_normals();
        pair.source.start.kind = StartShape::Kind::Mesh;
        pair.source.start.mesh.kind = MeshRef::Kind::Inline;
        pair.source.start.mesh.mesh = std::make_shared<const TriangleMesh>(body);
        pair.current.start.kind = StartShape::Kind::Copy;
        pair.current.start.copy_of = 0;
        if (v.shape != 2) {
          TriangleMesh moved = v.shape == 1 ? syn::make_body_mesh(70, 64) : syn::make_body_mesh(48, 48);
          for (Vec3& p : moved.positions) p = S * syn::move_point(m, fo.amount, p);
          moved.compute_vertex_normals();
          pair.current.mesh.kind = MeshRef::Kind::Inline;
          pair.current.mesh.mesh = std::make_shared<const TriangleMesh>(moved);
        }
        session.frames = {pair.source, pair.current};
        session.reindex();
        session.resolve_meshes();
        for (const std::string& method : methods) {
          Tally& tally = table[method][v.name];
          if (method.rfind("deformation from true handles", 0) == 0) {
            // The solver alone: the predictor's graph and energy with the
            // true positions of the brushed strokes' samples as the handles
            // (perfect matching), the paper's schedule to convergence. The
            // "re-brushed parts only" row keeps only the samples whose true
            // position F(k)'s strokes pass over (within a quarter of the
            // radius, plus the variant's jitter): a trimmed re-brush says
            // nothing about the part it left out (where nothing is trimmed,
            // the same handles as the first row).
            const bool covered_only = method.find("re-brushed parts only") != std::string::npos;
            std::vector<std::vector<const Stroke*>> rebrushed_by(src.size());
            {
              const std::vector<const Stroke*> cur_strokes = static_cast<const Keyframe&>(pair.current).strokes();
              for (std::size_t c = 0; c < pair.truth.size() && c < cur_strokes.size(); ++c)
                for (int j : pair.truth[c]) rebrushed_by[static_cast<std::size_t>(j)].push_back(cur_strokes[c]);
            }
            auto covered = [&](std::size_t j, std::size_t k) {
              const Vec3& q = truth[j][k];
              const double tol = (0.25 + 1.5 * v.noise) * src[j]->sample_radius(src[j]->samples[k]);
              for (const Stroke* c : rebrushed_by[j]) {
                const auto& cs = c->samples;
                for (std::size_t i = 0; i < cs.size(); ++i) {
                  if ((cs[i].p - q).norm() <= tol) return true;
                  if (i + 1 == cs.size()) break;
                  const Vec3 e = cs[i + 1].p - cs[i].p;
                  const double t = e.squaredNorm() > 0 ? std::clamp((q - cs[i].p).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
                  if ((cs[i].p + t * e - q).norm() <= tol) return true;
                }
              }
              return false;
            };
            std::vector<Vec3> pts;
            std::vector<int> stroke_of;
            for (std::size_t j = 0; j < src.size(); ++j)
              for (const Sample& x : src[j]->samples) {
                pts.push_back(x.p);
                stroke_of.push_back(static_cast<int>(j));
              }
            DeformationSolver solver;
            solver.set_source(pts, BrushPredictorOptions{}.graph);
            std::vector<PointTarget> handles;
            std::vector<std::size_t> next(src.size(), 0);  // sample index within its stroke
            for (std::size_t i = 0; i < pts.size(); ++i) {
              const std::size_t j = static_cast<std::size_t>(stroke_of[i]);
              const std::size_t k = next[j]++;
              if (brushed[j] && (!covered_only || covered(j, k))) handles.push_back({static_cast<int>(i), truth[j][k]});
            }
            DeformationSolveOptions so;
            so.schedule = WeightSchedule::WhenFlat;
            so.max_iterations = 80;
            solver.solve(handles, {}, so);
            std::vector<std::vector<Vec3>> moved(src.size());
            for (std::size_t i = 0; i < pts.size(); ++i) moved[static_cast<std::size_t>(stroke_of[i])].push_back(solver.deformed_point(static_cast<int>(i)));
            int dn = 0, dok = 0;
            for (std::size_t j = 0; j < src.size(); ++j)
              if (!brushed[j]) {
                tally.add(100.0 * stroke_distance(moved[j], truth[j]) / diag);
                ++dn;
                dok += 100.0 * stroke_distance(moved[j], truth[j]) / diag <= 2.0;
                if (debug >= 3)
                  std::fprintf(stderr, "    true handles: source %ld error %.2f%%\n", static_cast<long>(src[j]->id),
                               100.0 * stroke_distance(moved[j], truth[j]) / diag);
              }
            if (debug) std::fprintf(stderr, "DBG %s | true handles | seed %d: within2 %d/%d\n", v.name, seed, dok, dn);
            continue;
          }
          if (method.rfind("rigid", 0) == 0) {
            const Eigen::Affine3d r = fit_rigid(all_src, all_dst);
            for (std::size_t j = 0; j < src.size(); ++j) {
              if (brushed[j]) continue;
              std::vector<Vec3> p = positions(src[j]->samples);
              for (Vec3& x : p) x = r * x;
              tally.add(100.0 * stroke_distance(p, truth[j]) / diag);
            }
            continue;
          }
          auto error_pct = [&](std::size_t j, const std::map<StrokeId, const StrokeHint*>& by_source) {
            auto it = by_source.find(src[j]->id);
            // A missing hint for an unbrushed stroke counts as a miss.
            return it == by_source.end() ? 100.0 : 100.0 * stroke_distance(positions(it->second->samples), truth[j]) / diag;
          };
          Hints h;
          if (method == "semi-causal replay") {
            const Keyframe& full = session.frames[1];
            // predict()'s options for its default method: the one budget
            // every update uses (BrushPredictorOptions' defaults).
            PredictOptions po;
            po.analogous_change = analogous;
            po.dense_kernel = kernel;
            BrushPredictor bp(brush_predictor_options(po));
            bp.set_source(source_as_seen_by(session.frames[0], full));
            Keyframe target = full;
            target.operations.clear();
            std::vector<char> done(src.size(), 0);  // re-brushed by the strokes so far
            int update = 0;
            std::size_t stroke = 0;  // position among full.strokes(), the index of pair.truth
            for (const Operation& op : full.operations) {
              target.operations.push_back(op);
              if (!std::holds_alternative<Stroke>(op)) continue;
              if (stroke < pair.truth.size())
                for (int j : pair.truth[stroke]) done[static_cast<std::size_t>(j)] = 1;
              ++stroke;
              h = bp.predict(target);
              if (++update == 1) continue;
              std::map<StrokeId, const StrokeHint*> by_source;
              for (const StrokeHint& hint : h.hints) by_source[hint.source] = &hint;
              int n = 0, hits = 0;
              for (std::size_t j = 0; j < src.size(); ++j) {
                if (done[j]) continue;
                ++n;
                hits += error_pct(j, by_source) <= 2.0;
              }
              if (n == 0) continue;
              replay_rate[v.name].first += static_cast<double>(hits) / n;
              ++replay_rate[v.name].second;
            }
          } else {
            PredictOptions po;
            if (method == "semi-causal --refine") {
              po.method = PredictMethod::SemiCausal;
              po.refine = true;
            } else {
              po.method = *parse_prediction_method(method);
            }
            po.analogous_change = analogous;
            po.dense_kernel = kernel;
            h = predict(session, 1, po);
          }
          std::map<StrokeId, const StrokeHint*> by_source;
          for (const StrokeHint& hint : h.hints) by_source[hint.source] = &hint;
          if (debug) {
            int n = 0, ok = 0, good = 0, wrong = 0;
            const std::vector<const Stroke*> cs = static_cast<const Keyframe&>(session.frames[1]).strokes();
            for (std::size_t j = 0; j < src.size(); ++j)
              if (!brushed[j]) ++n, ok += error_pct(j, by_source) <= 2.0;
            for (const StrokeMatch& m : h.matches) {
              std::size_t c = 0;
              while (c < cs.size() && cs[c]->id != m.stroke) ++c;
              if (c >= pair.truth.size()) continue;
              bool right = false;
              for (int j : pair.truth[c]) right = right || src[static_cast<std::size_t>(j)]->id == m.source;
              (right ? good : wrong)++;
            }
            std::fprintf(stderr, "DBG %s | %s | seed %d: within2 %d/%d, matches right %d wrong %d (current strokes %zu)\n",
                         v.name, method.c_str(), seed, ok, n, good, wrong, cs.size());
            if (debug >= 2)
              for (std::size_t c = 0; c < cs.size() && c < pair.truth.size(); ++c) {
                Vec3 cen = Vec3::Zero();
                for (const Sample& x : cs[c]->samples) cen += x.p;
                cen /= std::max<std::size_t>(1, cs[c]->samples.size());
                long got = -1;
                for (const StrokeMatch& m : h.matches)
                  if (m.stroke == cs[c]->id) got = static_cast<long>(m.source);
                long want = pair.truth[c].empty() ? -1 : static_cast<long>(src[static_cast<std::size_t>(pair.truth[c][0])]->id);
                std::fprintf(stderr, "    cur %ld z %.2f r %.2f n %zu: truth %ld got %ld %s\n", static_cast<long>(cs[c]->id), cen.z(),
                             std::hypot(cen.x(), cen.y()), cs[c]->samples.size(), want, got, want == got ? "" : "<<<");
              }
            // ACC_DEBUG=3: each not-yet-brushed source stroke's height and its hint's error.
            if (debug >= 3)
              for (std::size_t j = 0; j < src.size(); ++j) {
                if (brushed[j]) continue;
                Vec3 cen = Vec3::Zero();
                for (const Sample& x : src[j]->samples) cen += x.p;
                cen /= std::max<std::size_t>(1, src[j]->samples.size());
                std::fprintf(stderr, "    source %ld (%s) z %.2f: error %.2f%%\n", static_cast<long>(src[j]->id),
                             std::string(to_string(src[j]->brush)).c_str(), cen.z(), error_pct(j, by_source));
              }
          }
          for (std::size_t j = 0; j < src.size(); ++j) {
            if (brushed[j]) {
              // A hint for a stroke the user has brushed again already repeats their work.
              // (Not counted where the re-brush was trimmed: a hint for the
              // part left unbrushed is what the user should get there.)
              if (v.trim > 0) continue;
              ++table_repeat[method].first;
              table_repeat[method].second += by_source.count(src[j]->id) ? 1 : 0;
              continue;
            }
            tally.add(error_pct(j, by_source));
          }
        }
      }
    }
    std::printf("### %s\n\n| method |", syn::to_string(m).c_str());
    for (const Variant& v : variants) std::printf(" %s |", v.name);
    std::printf(" all |\n|---|");
    for (std::size_t i = 0; i <= variants.size(); ++i) std::printf("---|");
    std::printf("\n");
    for (const std::string& method : methods) {
      std::printf("| %s |", method.c_str());
      Tally all;
      for (const Variant& v : variants) {
        Tally& t = table[method][v.name];
        std::printf(" %.0f%% (%.1f) |", t.total ? 100.0 * t.hits / t.total : 0.0, t.median());
        all.hits += t.hits;
        all.total += t.total;
        all.errors.insert(all.errors.end(), t.errors.begin(), t.errors.end());
      }
      std::printf(" **%.0f%%** (%.1f) |\n", all.total ? 100.0 * all.hits / all.total : 0.0, all.median());
    }
    std::printf("\nBrushed strokes hinted anyway (repeating what the user did), all variants but the trimmed ones:");
    for (const std::string& method : methods) {
      const auto& r = table_repeat[method];
      if (r.first > 0) std::printf(" %s %.0f%%;", method.c_str(), 100.0 * r.second / r.first);
    }
    std::printf("\n");
    if (replay) {
      double sum = 0;
      int n = 0;
      for (const auto& [name, r] : replay_rate) sum += r.first, n += r.second;
      std::printf("\nReplay, mean hit rate over the updates after the first (share of the then-unbrushed strokes\n"
                  "hinted within 2%%): all variants %.0f%% (%d updates);",
                  n ? 100.0 * sum / n : 0.0, n);
      for (const Variant& v : variants) {
        const auto& r = replay_rate[v.name];
        if (r.second > 0) std::printf(" %s %.0f%%;", v.name, 100.0 * r.first / r.second);
      }
      std::printf("\n");
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  return 0;
}
