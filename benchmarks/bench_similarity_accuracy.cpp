// Stroke-match accuracy of the global similarity (Eq. 13-16) on synthetic
// frame pairs with known correspondence (autosculpt/similarity/synthetic.h):
// semi-causal (the paper), causal ([53]) and a nearest-centroid baseline.
// Prints Markdown: one table per motion family, then an ablation table (the
// tables in benchmarks/README.md come from `bench_similarity_accuracy`).
//
//   bench_similarity_accuracy [--seeds N] [--family rigid|bend|twist|growth|wave|joint]
//
// Accuracy: the fraction of F(k)'s strokes whose primary correspondence is one
// of the source strokes it re-brushes (an unmatched stroke counts as wrong;
// a stroke that re-brushes nothing, the "new strokes" rows, is right only
// when left unmatched). "semi-causal + registration" is the predictor's
// matching (BrushPredictor::stroke_pairs after one cold update), the others
// the similarity alone.
// Each cell pools N frame pairs (creature seed s, frame-pair seed 1000 + s).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "autosculpt/predict/brush_predictor.h"
#include "autosculpt/similarity/frame_matcher.h"
#include "autosculpt/similarity/nearest_centroid_matching.h"
#include "autosculpt/similarity/synthetic.h"

using namespace autosculpt;
namespace syn = autosculpt::synthetic;

namespace {

struct Variant {
  const char* name;
  double fraction;
  bool shuffle;
  double noise;
  double split;
  bool merge;
  double spacing_ratio;
  double reverse = 0;        // share of strokes brushed the other way
  double trim = 0;           // ends trimmed or extended, up to trim/2 of the length each
  double radius_change = 0;  // radius and pressure x [1 - x, 1 + x]
  int new_strokes = 0;       // strokes that re-brush nothing
};

const Variant kVariants[] = {
    {"same order, 20% brushed", 0.2, false, 0.0, 0.0, false, 1.0},
    {"same order, 60% brushed", 0.6, false, 0.0, 0.0, false, 1.0},
    {"shuffled, 20% brushed", 0.2, true, 0.0, 0.0, false, 1.0},
    {"shuffled, 40% brushed", 0.4, true, 0.0, 0.0, false, 1.0},
    {"shuffled, 60% brushed", 0.6, true, 0.0, 0.0, false, 1.0},
    {"shuffled, 40%, noise 0.1 r", 0.4, true, 0.1, 0.0, false, 1.0},
    {"shuffled, 40%, noise 0.3 r", 0.4, true, 0.3, 0.0, false, 1.0},
    {"shuffled, 40%, 30% split + halves merged", 0.4, true, 0.0, 0.3, true, 1.0},
    {"shuffled, 40%, resampled at 0.6x spacing", 0.4, true, 0.0, 0.0, false, 0.6},
    {"shuffled, 40%, noise 0.1 r + split/merge + 0.6x", 0.4, true, 0.1, 0.3, true, 0.6},
    {"shuffled, 40%, half brushed the other way", 0.4, true, 0.0, 0.0, false, 1.0, 0.5},
    {"shuffled, 40%, ends trimmed/extended (up to 1/2 the length)", 0.4, true, 0.0, 0.0, false, 1.0, 0, 0.5},
    {"shuffled, 40%, radius and pressure +-30%", 0.4, true, 0.0, 0.0, false, 1.0, 0, 0, 0.3},
    {"shuffled, 40%, 4 new strokes", 0.4, true, 0.0, 0.0, false, 1.0, 0, 0, 0, 4},
    {"shuffled, 40%, all four above + noise 0.1 r", 0.4, true, 0.1, 0.0, false, 1.0, 0.5, 0.5, 0.3, 4},
};

const syn::Motion kMotions[] = {syn::Motion::Rigid, syn::Motion::Bend, syn::Motion::Twist, syn::Motion::Growth,
                                syn::Motion::Wave, syn::Motion::Joint};

// A stroke that re-brushes nothing (empty truth) is right when left unmatched.
bool correct(const std::vector<int>& truth, int source) {
  if (truth.empty()) return source < 0;
  for (int t : truth)
    if (t == source) return true;
  return false;
}

struct Tally {
  long ok = 0, total = 0;
  void add(bool c) {
    ok += c;
    ++total;
  }
  void add(const Tally& t) {
    ok += t.ok;
    total += t.total;
  }
  double pct() const { return total ? 100.0 * static_cast<double>(ok) / static_cast<double>(total) : 0.0; }
};

syn::FramePair make_pair(syn::Motion m, const Variant& v, int seed) {
  syn::CreatureOptions co;
  co.seed = static_cast<std::uint32_t>(seed);
  syn::FramePairOptions fo;
  fo.motion = m;
  fo.brushed_fraction = v.fraction;
  fo.shuffle = v.shuffle;
  fo.noise = v.noise;
  fo.split = v.split;
  fo.merge = v.merge;
  fo.spacing_ratio = v.spacing_ratio;
  fo.reverse = v.reverse;
  fo.trim = v.trim;
  fo.radius_change = v.radius_change;
  fo.new_strokes = v.new_strokes;
  fo.seed = static_cast<std::uint32_t>(1000 + seed);
  return syn::make_frame_pair(co, fo);
}

// A matcher: the source stroke position of each current stroke's primary match (-1: none).
using Method = std::function<std::vector<int>(const std::vector<const Stroke*>&, const std::vector<const Stroke*>&)>;

Method similarity_method(const SimilarityOptions& o) {
  return [o](const std::vector<const Stroke*>& src, const std::vector<const Stroke*>& cur) {
    const MatchResult r = match_frames(src, cur, o);
    std::vector<int> out(cur.size(), -1);
    for (std::size_t c = 0; c < cur.size(); ++c)
      if (const StrokeCorrespondence* p = r.primary(static_cast<int>(c))) out[c] = p->source;
    return out;
  };
}

// The predictor's matching: the similarity as the prior, then pairs by
// registration (BrushPredictorOptions::registration), one cold update with all
// of F(k)'s strokes; the primary pair of each current stroke.
Method registration_method(const BrushPredictorOptions& o) {
  return [o](const std::vector<const Stroke*>& src, const std::vector<const Stroke*>& cur) {
    Keyframe a, b;
    a.index = 0;
    b.index = 1;
    for (const Stroke* x : src) a.operations.emplace_back(*x);
    for (const Stroke* x : cur) b.operations.emplace_back(*x);
    BrushPredictor bp(o);
    bp.set_source(a);
    bp.predict(b);
    std::vector<int> out(cur.size(), -1);
    std::map<StrokeId, int> src_pos, cur_pos;
    for (std::size_t j = 0; j < src.size(); ++j) src_pos[src[j]->id] = static_cast<int>(j);
    for (std::size_t c = 0; c < cur.size(); ++c) cur_pos[cur[c]->id] = static_cast<int>(c);
    for (const StrokeMatch& m : bp.stroke_pairs()) {
      int& o2 = out[static_cast<std::size_t>(cur_pos.at(m.stroke))];
      if (o2 < 0) o2 = src_pos.at(m.source);  // the primary pair comes first
    }
    return out;
  };
}

Method centroid_method() {
  return [](const std::vector<const Stroke*>& src, const std::vector<const Stroke*>& cur) {
    std::vector<int> out(cur.size(), -1);
    for (const StrokeCorrespondence& x : nearest_centroid_matching(src, cur)) out[static_cast<std::size_t>(x.current)] = x.source;
    return out;
  };
}

// `fresh` (optional, one per method): the strokes that re-brush nothing, right when unmatched.
std::vector<Tally> evaluate(syn::Motion m, const Variant& v, int seeds, const std::vector<Method>& methods,
                            long* strokes, std::vector<Tally>* fresh = nullptr) {
  std::vector<Tally> t(methods.size());
  if (fresh) fresh->resize(methods.size());
  for (int seed = 1; seed <= seeds; ++seed) {
    const syn::FramePair fp = make_pair(m, v, seed);
    const auto src = fp.source.strokes();
    const auto cur = fp.current.strokes();
    if (strokes) *strokes += static_cast<long>(cur.size());
    for (std::size_t k = 0; k < methods.size(); ++k) {
      const std::vector<int> primary = methods[k](src, cur);
      for (std::size_t c = 0; c < cur.size(); ++c) {
        t[k].add(correct(fp.truth[c], primary[c]));
        if (fresh && fp.truth[c].empty()) (*fresh)[k].add(primary[c] < 0);
      }
    }
  }
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 20;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--family") && i + 1 < argc) {
      only = argv[++i];
    } else {
      std::fprintf(stderr, "usage: %s [--seeds N] [--family rigid|bend|twist|growth|wave|joint]\n", argv[0]);
      return 2;
    }
  }
  SimilarityOptions semi;
  SimilarityOptions causal;
  causal.neighbourhood = Neighbourhood::Causal;
  BrushPredictorOptions reg;  // the predictor's defaults: semi-causal prior, registration on
  const std::vector<Method> methods = {registration_method(reg), similarity_method(semi), similarity_method(causal),
                                       centroid_method()};

  std::printf("Stroke-match accuracy, %% of F(k)'s strokes whose primary match is right; %d frame pairs per row.\n\n",
              seeds);
  for (syn::Motion m : kMotions) {
    if (!only.empty() && only != syn::to_string(m)) continue;
    std::printf("#### %s\n\n", syn::to_string(m).c_str());
    std::printf("| F(k) | strokes | semi-causal + registration | semi-causal | causal | nearest centroid |\n"
                "|---|---:|---:|---:|---:|---:|\n");
    std::vector<Tally> all(methods.size()), fresh_all(methods.size());
    long total = 0;
    for (const Variant& v : kVariants) {
      long strokes = 0;
      std::vector<Tally> fresh;
      const std::vector<Tally> t = evaluate(m, v, seeds, methods, &strokes, &fresh);
      for (std::size_t k = 0; k < fresh.size(); ++k) fresh_all[k].add(fresh[k]);
      total += strokes;
      std::printf("| %s | %ld | %.1f | %.1f | %.1f | %.1f |\n", v.name, strokes, t[0].pct(), t[1].pct(), t[2].pct(),
                  t[3].pct());
      for (std::size_t k = 0; k < t.size(); ++k) all[k].add(t[k]);
    }
    std::printf("| **all rows** | %ld | **%.1f** | **%.1f** | **%.1f** | **%.1f** |\n\n", total, all[0].pct(),
                all[1].pct(), all[2].pct(), all[3].pct());
    std::printf("Strokes that re-brush nothing left unmatched (%ld strokes): %.1f / %.1f / %.1f / %.1f%%\n\n",
                fresh_all[0].total, fresh_all[0].pct(), fresh_all[1].pct(), fresh_all[2].pct(), fresh_all[3].pct());
    std::fflush(stdout);
  }

  // Ablation of the two departures from the paper's letter (similarity_options.h):
  // all rows of all families pooled.
  SimilarityOptions literal = semi;
  literal.mean_diffusion = false;
  SimilarityOptions as_given = semi;
  as_given.resample_spacing = 0.0;
  SimilarityOptions both = literal;
  both.resample_spacing = 0.0;
  const std::vector<Method> ablation = {similarity_method(semi), similarity_method(literal),
                                        similarity_method(as_given), similarity_method(both)};
  std::printf("#### ablation (semi-causal, all rows)\n\n");
  std::printf("| family | default | Eq. 15 sum compared as is | samples as given | both |\n|---|---:|---:|---:|---:|\n");
  for (syn::Motion m : kMotions) {
    if (!only.empty() && only != syn::to_string(m)) continue;
    std::vector<Tally> all(ablation.size());
    for (const Variant& v : kVariants) {
      const std::vector<Tally> t = evaluate(m, v, seeds, ablation, nullptr);
      for (std::size_t k = 0; k < t.size(); ++k) all[k].add(t[k]);
    }
    std::printf("| %s | %.1f | %.1f | %.1f | %.1f |\n", syn::to_string(m).c_str(), all[0].pct(), all[1].pct(),
                all[2].pct(), all[3].pct());
  }
  return 0;
}
