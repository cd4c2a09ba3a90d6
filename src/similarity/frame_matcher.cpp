#include "autosculpt/similarity/frame_matcher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include "autosculpt/core/error.h"
#include "autosculpt/similarity/sample_differential.h"
#include "batch_kernel.h"
#include "delta_kernel.h"
#include "growing_point_index.h"

namespace autosculpt {

namespace {

using detail::kFeatureStride;
using Hits = std::vector<detail::GrowingPointIndex::Hit>;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Bound on the samples one stroke is resampled into (guards against tiny radii).
constexpr int kMaxResampledSamples = 20000;

// The samples of one brush type in one frame, strokes contiguous in brushing
// order. Sample copies are sanitised: radius is the scale used (> 0), index
// the position in the (resampled) stroke, stroke the group stroke.
struct Group {
  int K = 0;             // neighbourhood size in this frame
  float pad = 0.0f;      // sentinel of unused feature slots
  std::vector<Sample> s;
  std::vector<Vec3> tangent;
  std::vector<int> begin{0};      // group stroke -> first sample (size strokes + 1)
  std::vector<int> frame_stroke;  // group stroke -> position in the frame
  std::vector<int> orig_index;    // sample -> nearest given sample of its stroke
  std::vector<int> nb;            // K neighbour ids per sample, nearest first (-1: unused)
  std::vector<std::uint8_t> nb_count;
  std::vector<double> kth;        // distance of the K-th neighbour, kInf when fewer
  // Packed u-hat, K slots per sample: same-stroke neighbours first by index
  // offset (`offset`), then the others nearest first (delta_kernel.h).
  std::vector<float> feat;
  std::vector<int> offset;
  std::vector<std::uint8_t> n_same;
  std::vector<std::uint8_t> has_m;  // some slot's m-hat is not zero
  detail::GrowingPointIndex index;
  detail::SourceBatch batch;  // source frames: the neighbourhoods for batch_kernel.h

  int size() const { return static_cast<int>(s.size()); }
  int stroke_count() const { return static_cast<int>(frame_stroke.size()); }
  int stroke_of(int i) const { return s[i].stroke; }
  detail::PackedNeighbourhood packed(int i) const {
    return {feat.data() + std::size_t(i) * K * kFeatureStride, offset.data() + std::size_t(i) * K, nb_count[i],
            n_same[i]};
  }
};

struct StrokeInfo {
  Stroke stroke;                  // the copy given
  std::vector<int> group_sample;  // given sample -> nearest group sample, or -1 (non-finite)
};

struct Frame {
  std::array<Group, kBrushTypeCount> groups;
  std::vector<StrokeInfo> strokes;

  void reset(int K, float pad) {
    strokes.clear();
    for (Group& g : groups) {
      g = Group();
      g.K = K;
      g.pad = pad;
    }
  }
};

bool same_samples(const Stroke& a, const Stroke& b) {
  auto eq = [](double u, double v) { return u == v || (std::isnan(u) && std::isnan(v)); };
  if (a.id != b.id || a.brush != b.brush || !eq(a.radius, b.radius) || a.samples.size() != b.samples.size())
    return false;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const Sample& x = a.samples[i];
    const Sample& y = b.samples[i];
    for (int k = 0; k < 3; ++k)
      if (!eq(x.p[k], y.p[k]) || !eq(x.n[k], y.n[k]) || !eq(x.delta[k], y.delta[k])) return false;
    for (int k = 0; k < 9; ++k)
      if (!eq(x.A(k), y.A(k))) return false;
    if (!eq(x.radius, y.radius) || !eq(x.pressure, y.pressure)) return false;
  }
  return true;
}


// Position in `arc` (sorted) nearest `s` (the first of equals).
int nearest_arc(const std::vector<double>& arc, double s) {
  const auto it = std::lower_bound(arc.begin(), arc.end(), s);
  if (it == arc.begin()) return 0;
  if (it == arc.end()) return static_cast<int>(arc.size()) - 1;
  const int k = static_cast<int>(it - arc.begin());
  return s - arc[k - 1] <= arc[k] - s ? k - 1 : k;
}

// Appends the finite samples of `st` to its brush's group, resampled by arc
// length at `spacing_factor` brush radii when it is > 0.
void append_stroke(Frame& f, const Stroke& st, double spacing_factor) {
  StrokeInfo info;
  info.stroke = st;
  info.group_sample.assign(st.samples.size(), -1);
  const int pos = static_cast<int>(f.strokes.size());
  const int brush = static_cast<int>(st.brush);
  std::vector<int> valid;
  if (brush >= 0 && brush < kBrushTypeCount)  // an out-of-range enum value: no sample is used
    for (std::size_t i = 0; i < st.samples.size(); ++i)
      if (st.samples[i].p.allFinite()) valid.push_back(static_cast<int>(i));
  if (valid.empty()) {
    f.strokes.push_back(std::move(info));
    return;
  }
  std::vector<double> arc(valid.size(), 0.0);
  for (std::size_t i = 1; i < valid.size(); ++i)
    arc[i] = arc[i - 1] + (st.samples[valid[i]].p - st.samples[valid[i - 1]].p).norm();
  // Scale of strokes without a usable radius: their mean spacing.
  double mean_spacing = valid.size() > 1 ? arc.back() / static_cast<double>(valid.size() - 1) : 0.0;
  if (!(mean_spacing > 0.0) || !std::isfinite(mean_spacing)) mean_spacing = 1.0;

  Group& g = f.groups[brush];
  const int gs = g.stroke_count();
  std::vector<Sample> clean;
  clean.reserve(valid.size());
  double mean_radius = 0.0;
  for (int v : valid) {
    Sample x = st.samples[v];
    x.radius = sample_scale(x, st.radius, mean_spacing);
    if (!x.n.allFinite()) x.n = Vec3::Zero();  // make_local_frame copes with a zero normal
    if (!std::isfinite(x.pressure)) x.pressure = 1.0;
    if (!x.A.allFinite()) x.A = Mat3::Identity();
    if (!x.delta.allFinite()) x.delta = Vec3::Zero();
    x.brush = st.brush;
    x.stroke = gs;
    mean_radius += x.radius;
    clean.push_back(x);
  }
  mean_radius /= static_cast<double>(clean.size());

  // The samples the similarity works on, and their arc lengths.
  std::vector<Sample> out;
  std::vector<double> out_arc;
  const double len = arc.back();
  if (spacing_factor > 0.0 && clean.size() > 1 && len > 0.0 && std::isfinite(len)) {
    const double steps =
        std::clamp(std::round(len / (spacing_factor * mean_radius)), 1.0, double(kMaxResampledSamples - 1));
    const int m = static_cast<int>(steps);
    for (int k = 0; k <= m; ++k) {
      const double sk = len * k / m;
      std::size_t j = static_cast<std::size_t>(std::upper_bound(arc.begin(), arc.end(), sk) - arc.begin());
      j = std::clamp<std::size_t>(j, 1, arc.size() - 1);
      const double seg = arc[j] - arc[j - 1];
      const double t = seg > 0.0 ? std::clamp((sk - arc[j - 1]) / seg, 0.0, 1.0) : 0.0;
      out.push_back(lerp_sample(clean[j - 1], clean[j], t));
      out_arc.push_back(sk);
    }
  } else if (spacing_factor > 0.0) {
    out.push_back(clean.front());  // one point, or all samples coincident
    out_arc.push_back(0.0);
  } else {
    out = clean;
    out_arc = arc;
  }

  std::vector<Vec3> pts;
  pts.reserve(out.size());
  const int first = g.size();
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k].index = static_cast<int>(k);
    g.s.push_back(out[k]);
    g.orig_index.push_back(valid[nearest_arc(arc, out_arc[k])]);
    pts.push_back(out[k].p);
  }
  for (std::size_t i = 0; i < valid.size(); ++i) info.group_sample[valid[i]] = first + nearest_arc(out_arc, arc[i]);
  for (std::size_t k = 0; k < pts.size(); ++k) g.tangent.push_back(stroke_tangent(pts, static_cast<int>(k)));
  g.frame_stroke.push_back(pos);
  g.begin.push_back(g.size());
  const std::size_t n = g.s.size(), K = static_cast<std::size_t>(g.K);
  g.nb.resize(n * K, -1);
  g.nb_count.resize(n, 0);
  g.kth.resize(n, kInf);
  g.feat.resize(n * K * kFeatureStride, g.pad);
  g.offset.resize(n * K, 0);
  g.n_same.resize(n, 0);
  g.has_m.resize(n, 0);
  f.strokes.push_back(std::move(info));
}

void set_neighbours(Group& g, int i, const Hits& hits) {
  int* nb = g.nb.data() + std::size_t(i) * g.K;
  std::fill(nb, nb + g.K, -1);
  for (std::size_t j = 0; j < hits.size(); ++j) nb[j] = hits[j].second;
  g.nb_count[i] = static_cast<std::uint8_t>(hits.size());
  g.kth[i] = static_cast<int>(hits.size()) == g.K ? hits.back().first : kInf;
}

// u-hat(s_j, s_i) (Eq. 13) for the neighbours s_j of s_i, packed as floats.
void compute_features(Group& g, int i, const SimilarityOptions& o) {
  const Sample& b = g.s[i];
  const int cnt = g.nb_count[i];
  const int* nb = g.nb.data() + std::size_t(i) * g.K;
  const Vec3 fallback = cnt > 0 ? Vec3(g.s[nb[0]].p - b.p) : Vec3::Zero();
  const LocalFrame frame = make_local_frame(g.tangent[i], b.n, b.radius, fallback);
  // Slot order: same-stroke neighbours by index offset, then the others nearest first.
  std::array<int, kMaxNeighbourhoodSize> order;
  int n_same = 0;
  for (int j = 0; j < cnt; ++j)
    if (g.s[nb[j]].stroke == b.stroke) order[n_same++] = nb[j];
  std::sort(order.begin(), order.begin() + n_same, [&](int x, int y) { return g.s[x].index < g.s[y].index; });
  int k = n_same;
  for (int j = 0; j < cnt; ++j)
    if (g.s[nb[j]].stroke != b.stroke) order[k++] = nb[j];

  float* out = g.feat.data() + std::size_t(i) * g.K * kFeatureStride;
  int* off = g.offset.data() + std::size_t(i) * g.K;
  std::fill(out, out + std::size_t(g.K) * kFeatureStride, g.pad);
  std::fill(off, off + g.K, 0);
  bool has_m = false;
  for (int j = 0; j < cnt; ++j) {
    const Sample& a = g.s[order[j]];
    const bool same = j < n_same;
    const Differential u = sample_differential(a, b, frame, same, o);
    float* slot = out + std::size_t(j) * kFeatureStride;
    for (int d = 0; d < kDifferentialSize; ++d) slot[d] = static_cast<float>(u[detail::kPackOrder[d]]);
    for (int d = kDifferentialSize; d < kFeatureStride; ++d) slot[d] = 0.0f;
    has_m = has_m || slot[detail::kPackedM] != 0.0f || slot[detail::kPackedM + 1] != 0.0f;
    off[j] = same ? a.index - b.index : 0;
  }
  g.n_same[i] = static_cast<std::uint8_t>(n_same);
  g.has_m[i] = has_m;
}

enum class KernelKind { Structured, Fixed46, Dynamic };

}  // namespace

struct FrameMatcher::Impl {
  SimilarityOptions opt;
  bool causal = false;
  KernelKind kernel = KernelKind::Dynamic;
  Frame src, cur;
  Stats stats;

  // Per brush type: the Upsilon columns of the current samples, one block per
  // current stroke (column c of the stroke at (c - begin) * n_source).
  struct Columns {
    std::vector<std::unique_ptr<float[]>> block;  // every entry is written before it is read
    std::vector<double> sum;   // per column: sum over s' of the matching value
    std::vector<float> max;    // per column: its maximum
    std::vector<int> arg;      // per column: argmax (first), -1 when sum == 0
    std::vector<int> cand;     // per column: number of candidates
    // Eq. 16 within each current stroke: per source sample, the best
    // normalised candidate value among the stroke's columns, and its column.
    std::vector<std::vector<float>> stroke_val;
    std::vector<std::vector<int>> stroke_col;
  };
  std::array<Columns, kBrushTypeCount> cols;
  // Per brush type, per source sample: Eq. 16 (normalised value, column).
  struct Best {
    std::vector<float> val;
    std::vector<int> col;
  };
  std::array<Best, kBrushTypeCount> best;

  bool result_dirty = true;
  MatchResult res;

  float delta(const Group& t, int c, const Group& s, int i) const {
    switch (kernel) {
      case KernelKind::Structured:
        return detail::local_similarity_structured(t.packed(c), s.packed(i), t.has_m[c] || s.has_m[i]);
      case KernelKind::Fixed46:
        return detail::local_similarity_packed<4, 6>(t.packed(c).features, t.nb_count[c], s.packed(i).features,
                                                     s.nb_count[i]);
      case KernelKind::Dynamic: break;
    }
    return detail::local_similarity_packed_dynamic(t.packed(c).features, t.nb_count[c], t.K, s.packed(i).features,
                                                   s.nb_count[i], s.K);
  }

  int diffusion_length(const Group& t, int c, const Group& s, int i) const {
    return causal ? std::min(c, i) + 1 : std::min(t.s[c].index, s.s[i].index) + 1;
  }

  std::size_t column_offset(int b, int c) const {
    return std::size_t(c - cur.groups[b].begin[cur.groups[b].stroke_of(c)]) * src.groups[b].s.size();
  }
  float* column(int b, int c) { return cols[b].block[cur.groups[b].stroke_of(c)].get() + column_offset(b, c); }
  const float* column(int b, int c) const {
    return cols[b].block[cur.groups[b].stroke_of(c)].get() + column_offset(b, c);
  }

  // 1 / L for diffusion lengths L = 1, 2, ... (index L - 1), grown on demand.
  std::vector<float> inv_length;
  float inv_len(int L) {
    if (L > static_cast<int>(inv_length.size())) {
      const int from = static_cast<int>(inv_length.size());
      inv_length.resize(std::max<std::size_t>(std::size_t(L), 2 * inv_length.size()));
      for (int k = from; k < static_cast<int>(inv_length.size()); ++k) inv_length[k] = 1.0f / static_cast<float>(k + 1);
    }
    return inv_length[L - 1];
  }
  std::vector<float> scratch;    // matching values of one column
  std::vector<float> delta_buf;  // Delta of one column (batch kernel)

  // The values of column c that are normalised and matched on (Upsilon, or
  // Upsilon per diffusion step), into `scratch`.
  const float* column_values(int b, int c) {
    const Group& t = cur.groups[b];
    const Group& s = src.groups[b];
    const float* col = column(b, c);
    if (!opt.mean_diffusion) return col;
    scratch.resize(s.s.size());
    if (causal) {
      for (int i = 0; i < s.size(); ++i) scratch[i] = col[i] * inv_len(std::min(c, i) + 1);
      return scratch.data();
    }
    const int j = t.s[c].index;
    inv_len(j + 1);
    const float inv_j = inv_length[j];
    for (int bs = 0; bs < s.stroke_count(); ++bs) {
      const int beg = s.begin[bs], end = s.begin[bs + 1];
      const int split = std::min(end, beg + j);  // local index < j: L = index + 1
      inv_len(split - beg + 1);
      for (int i = beg; i < split; ++i) scratch[i] = col[i] * inv_length[i - beg];
      for (int i = split; i < end; ++i) scratch[i] = col[i] * inv_j;
    }
    return scratch.data();
  }
  float value(int b, int c, int i) const {
    const float raw = column(b, c)[i];
    if (!opt.mean_diffusion) return raw;
    return raw / static_cast<float>(diffusion_length(cur.groups[b], c, src.groups[b], i));
  }

  void build_source() {
    Hits hits;
    for (Group& g : src.groups) {
      const int n = g.size();
      if (causal) {
        for (int i = 0; i < n; ++i) {
          g.index.nearest(g.s[i].p, g.K, hits);
          set_neighbours(g, i, hits);
          g.index.add(g.s[i].p, i);
        }
      } else {
        add_points(g, 0, n);
        for (int i = 0; i < n; ++i) {
          g.index.nearest(g.s[i].p, g.K, hits, i);
          set_neighbours(g, i, hits);
        }
      }
      for (int i = 0; i < n; ++i) compute_features(g, i, opt);
      if (kernel == KernelKind::Structured && detail::batch_available()) {
        std::vector<detail::PackedNeighbourhood> packed;
        bool any_m = false;
        for (int i = 0; i < n; ++i) {
          packed.push_back(g.packed(i));
          any_m = any_m || g.has_m[i];
        }
        g.batch.build(n, packed, any_m);
      }
    }
  }

  // Samples [from, to) of group g into its index, at once.
  static void add_points(Group& g, int from, int to) {
    std::vector<Vec3> p;
    std::vector<int> ids;
    for (int i = from; i < to; ++i) {
      p.push_back(g.s[i].p);
      ids.push_back(i);
    }
    g.index.add(p, ids);
  }

  // Computes column c of brush b (its predecessor column must be up to date).
  void compute_column(int b, int c) {
    const Group& t = cur.groups[b];
    const Group& s = src.groups[b];
    Columns& C = cols[b];
    float* out = column(b, c);
    const float* prev = nullptr;
    if (causal ? c > 0 : t.s[c].index > 0) prev = column(b, c - 1);
    auto fill = [&](auto&& delta_of) {
      for (int bs = 0; bs < s.stroke_count(); ++bs) {
        const int beg = s.begin[bs], end = s.begin[bs + 1];
        for (int i = beg; i < end; ++i) {
          float v = delta_of(i);
          // Upsilon(i, j) = Delta(i, j) + Upsilon(i-1, j-1): the semi-causal
          // diagonal stays within both strokes; the causal one runs along the
          // brushing order across strokes.
          if (prev && (causal ? i > 0 : i > beg)) v += prev[i - 1];
          out[i] = v;
        }
      }
    };
    detail::BatchTarget bt;
    if (kernel == KernelKind::Structured && detail::batch_available() && s.batch.n == s.size() &&
        bt.set(t.packed(c), t.has_m[c] != 0, s.batch.any_m)) {
      // Four source samples at a time; the irregular ones one by one.
      delta_buf.resize(std::size_t(s.batch.npad));
      detail::batch_local_similarity(bt, s.batch, delta_buf.data());
      const detail::PackedNeighbourhood pt = t.packed(c);
      for (int i = 0; i < s.size(); ++i)
        if (s.batch.irregular[i])
          delta_buf[i] = detail::local_similarity_structured(pt, s.packed(i), t.has_m[c] || s.has_m[i]);
      fill([&](int i) { return delta_buf[i]; });
    } else if (kernel == KernelKind::Structured) {
      const detail::PackedNeighbourhood pt = t.packed(c);
      fill([&](int i) { return detail::local_similarity_structured(pt, s.packed(i), t.has_m[c] || s.has_m[i]); });
    } else {
      fill([&](int i) { return delta(t, c, s, i); });
    }
    const float* v = column_values(b, c);
    const int n = s.size();
    // Sum and maximum with independent accumulators (no serial dependency chain).
    float acc[4] = {0, 0, 0, 0}, top[4] = {0, 0, 0, 0};
    int i = 0;
    for (; i + 4 <= n; i += 4)
      for (int k = 0; k < 4; ++k) {
        acc[k] += v[i + k];
        top[k] = std::max(top[k], v[i + k]);
      }
    for (; i < n; ++i) {
      acc[0] += v[i];
      top[0] = std::max(top[0], v[i]);
    }
    const double sum = (double(acc[0]) + acc[1]) + (double(acc[2]) + acc[3]);
    const float mx = std::max(std::max(top[0], top[1]), std::max(top[2], top[3]));
    int arg = -1, cand = 0;
    if (mx > 0.0f) {
      // Candidates (Eq. 16: they compete for their source samples, first
      // within the column's stroke) and the first maximum.
      const int gs = t.stroke_of(c);
      float* bv = C.stroke_val[gs].data();
      int* bc = C.stroke_col[gs].data();
      const float thr = static_cast<float>(opt.candidate_threshold) * mx;
      const float inv = static_cast<float>(1.0 / sum);
      for (int k = 0; k < n; ++k) {
        if (!(v[k] >= thr) || !(v[k] > 0.0f)) continue;
        if (arg < 0 && v[k] == mx) arg = k;
        ++cand;
        consider_match(bv[k], bc[k], c, v[k] * inv);
      }
    }
    C.sum[c] = arg >= 0 ? sum : 0.0;
    C.max[c] = mx;
    C.arg[c] = arg;
    C.cand[c] = cand;
    stats.delta_evaluations += s.s.size();
    ++stats.columns_computed;
  }

  // Keeps the larger value; equal values go to the lower column (the order a
  // full scan would find them in).
  static void consider_match(float& val, int& col, int c, float v) {
    if (col < 0 || v > val || (v == val && c < col)) {
      val = v;
      col = c;
    }
  }

  // Eq. 16 within stroke gs from its columns [from, to) (the unchanged head of
  // a stroke whose tail is recomputed).
  void rescan_stroke_head(int b, int from, int to) {
    const Group& t = cur.groups[b];
    Columns& C = cols[b];
    for (int c = from; c < to; ++c) {
      if (C.arg[c] < 0) continue;
      const float* v = column_values(b, c);
      const int gs = t.stroke_of(c);
      float* bv = C.stroke_val[gs].data();
      int* bc = C.stroke_col[gs].data();
      const float thr = static_cast<float>(opt.candidate_threshold) * C.max[c];
      const float inv = static_cast<float>(1.0 / C.sum[c]);
      for (int i = 0; i < src.groups[b].size(); ++i)
        if (v[i] >= thr && v[i] > 0.0f) consider_match(bv[i], bc[i], c, v[i] * inv);
    }
  }

  // Eq. 16 over all current strokes after the strokes flagged in
  // `stroke_changed` got new per-stroke bests.
  void update_best(int b, const std::vector<char>& stroke_changed) {
    const Group& t = cur.groups[b];
    const Columns& C = cols[b];
    Best& B = best[b];
    const int n = src.groups[b].size();
    B.val.resize(n, 0.0f);
    B.col.resize(n, -1);
    std::vector<int> changed_strokes;
    for (int gs = 0; gs < static_cast<int>(stroke_changed.size()); ++gs)
      if (stroke_changed[gs]) changed_strokes.push_back(gs);
    for (int i = 0; i < n; ++i) {
      if (B.col[i] >= 0 && stroke_changed[t.stroke_of(B.col[i])]) {
        // The best was in a changed stroke: take the best over all strokes.
        B.col[i] = -1;
        B.val[i] = 0.0f;
        for (int gs = 0; gs < t.stroke_count(); ++gs)
          if (C.stroke_col[gs][i] >= 0) consider_match(B.val[i], B.col[i], C.stroke_col[gs][i], C.stroke_val[gs][i]);
      } else {
        for (int gs : changed_strokes)
          if (C.stroke_col[gs][i] >= 0) consider_match(B.val[i], B.col[i], C.stroke_col[gs][i], C.stroke_val[gs][i]);
      }
    }
  }

  void add_strokes(const std::vector<const Stroke*>& strokes) {
    if (strokes.empty()) return;
    std::array<int, kBrushTypeCount> first_new;
    for (int b = 0; b < kBrushTypeCount; ++b) first_new[b] = cur.groups[b].size();
    for (const Stroke* st : strokes) append_stroke(cur, *st, opt.resample_spacing);
    result_dirty = true;

    Hits hits;
    for (int b = 0; b < kBrushTypeCount; ++b) {
      Group& g = cur.groups[b];
      const int f0 = first_new[b];
      const int n = g.size();
      if (n == f0) continue;
      // Per group stroke: the first sample (along it) whose column must be recomputed.
      std::vector<int> dirty_from(g.stroke_count(), std::numeric_limits<int>::max());
      for (int i = f0; i < n; ++i) dirty_from[g.stroke_of(i)] = std::min(dirty_from[g.stroke_of(i)], g.s[i].index);
      if (causal) {
        // n(s) holds only earlier samples: earlier neighbourhoods never change.
        for (int i = f0; i < n; ++i) {
          g.index.nearest(g.s[i].p, g.K, hits);
          set_neighbours(g, i, hits);
          g.index.add(g.s[i].p, i);
          compute_features(g, i, opt);
        }
      } else {
        add_points(g, f0, n);
        for (int i = f0; i < n; ++i) {
          g.index.nearest(g.s[i].p, g.K, hits, i);
          set_neighbours(g, i, hits);
        }
        update_earlier_neighbourhoods(g, f0, dirty_from);
        for (int i = f0; i < n; ++i) compute_features(g, i, opt);
      }

      // Upsilon columns: new ones, and (semi-causal) the changed tails of earlier strokes.
      Columns& C = cols[b];
      const std::size_t ns = src.groups[b].s.size();
      for (int gs = static_cast<int>(C.block.size()); gs < g.stroke_count(); ++gs)
        C.block.emplace_back(new float[std::max<std::size_t>(1, std::size_t(g.begin[gs + 1] - g.begin[gs]) * ns)]);
      C.sum.resize(n, 0.0);
      C.max.resize(n, 0.0f);
      C.arg.resize(n, -1);
      C.cand.resize(n, 0);
      C.stroke_val.resize(g.stroke_count());
      C.stroke_col.resize(g.stroke_count());
      std::vector<char> changed(n, 0), stroke_changed(g.stroke_count(), 0);
      for (int gs = 0; gs < g.stroke_count(); ++gs) {
        if (dirty_from[gs] == std::numeric_limits<int>::max()) continue;
        stroke_changed[gs] = 1;
        const int c0 = g.begin[gs] + dirty_from[gs];
        for (int c = c0; c < g.begin[gs + 1]; ++c) changed[c] = 1;
        // Eq. 16 within the stroke starts again: from its unchanged head, then
        // from the recomputed columns as they come.
        C.stroke_val[gs].assign(ns, 0.0f);
        C.stroke_col[gs].assign(ns, -1);
        rescan_stroke_head(b, g.begin[gs], c0);
      }
      // In increasing order: every column's predecessor is computed before it.
      for (int c = 0; c < n; ++c)
        if (changed[c]) compute_column(b, c);
      update_best(b, stroke_changed);
    }
  }

  // Semi-causal: the earlier samples e of group g (ids < f0) whose K nearest
  // now include a new sample get n(e) and u-hat again; dirty_from records
  // where their strokes' columns must be recomputed.
  void update_earlier_neighbourhoods(Group& g, int f0, std::vector<int>& dirty_from) {
    struct Sphere {
      Vec3 c;
      double r;
      int beg, end;
    };
    std::vector<Sphere> spheres;  // bounding spheres of the new strokes prune most of them
    for (int gs = g.stroke_of(f0); gs < g.stroke_count(); ++gs) {
      Sphere sp{Vec3::Zero(), 0.0, g.begin[gs], g.begin[gs + 1]};
      for (int i = sp.beg; i < sp.end; ++i) sp.c += g.s[i].p;
      sp.c /= static_cast<double>(sp.end - sp.beg);
      for (int i = sp.beg; i < sp.end; ++i) sp.r = std::max(sp.r, (g.s[i].p - sp.c).norm());
      spheres.push_back(sp);
    }
    Hits hits;
    for (int e = 0; e < f0; ++e) {
      const Vec3& p = g.s[e].p;
      // Conservative: a tie at the K-th distance also recomputes (harmlessly).
      const double lim = g.kth[e] * (1.0 + 1e-9) + 1e-300;
      bool affected = !std::isfinite(g.kth[e]);
      for (std::size_t k = 0; k < spheres.size() && !affected; ++k) {
        const Sphere& sp = spheres[k];
        if ((p - sp.c).norm() - sp.r > lim) continue;
        for (int i = sp.beg; i < sp.end && !affected; ++i) affected = (g.s[i].p - p).norm() <= lim;
      }
      if (!affected) continue;
      g.index.nearest(p, g.K, hits, e);
      set_neighbours(g, e, hits);
      compute_features(g, e, opt);
      ++stats.neighbourhood_updates;
      dirty_from[g.stroke_of(e)] = std::min(dirty_from[g.stroke_of(e)], g.s[e].index);
    }
  }

  void build_result() {
    res = MatchResult();
    res.source.resize(src.strokes.size());
    for (std::size_t k = 0; k < src.strokes.size(); ++k) {
      const StrokeInfo& si = src.strokes[k];
      res.source[k].resize(si.stroke.samples.size());
      const int b = static_cast<int>(si.stroke.brush);
      if (b < 0 || b >= kBrushTypeCount) continue;
      const Best& B = best[b];
      const Group& t = cur.groups[b];
      for (std::size_t i = 0; i < si.group_sample.size(); ++i) {
        const int gi = si.group_sample[i];
        if (gi < 0 || gi >= static_cast<int>(B.col.size()) || B.col[gi] < 0) continue;
        const int c = B.col[gi];
        res.source[k][i].current = {t.frame_stroke[t.stroke_of(c)], t.orig_index[c]};
        res.source[k][i].similarity = B.val[gi];
      }
    }
    res.current.resize(cur.strokes.size());
    for (std::size_t k = 0; k < cur.strokes.size(); ++k) {
      const StrokeInfo& si = cur.strokes[k];
      res.current[k].resize(si.stroke.samples.size());
      const int b = static_cast<int>(si.stroke.brush);
      if (b < 0 || b >= kBrushTypeCount) continue;
      const Columns& C = cols[b];
      const Group& t = cur.groups[b];
      const Group& s = src.groups[b];
      for (std::size_t j = 0; j < si.group_sample.size(); ++j) {
        const int c = si.group_sample[j];
        if (c < 0 || C.arg[c] < 0) continue;
        const int i = C.arg[c];
        CurrentSampleMatch& m = res.current[k][j];
        m.source = {s.frame_stroke[s.stroke_of(i)], s.orig_index[i]};
        m.similarity = C.max[c] / C.sum[c];
        m.diffusion_length = diffusion_length(t, c, s, i);
        const int pairs = std::min<int>(t.nb_count[c], s.K);
        m.quality = pairs > 0 ? std::min(1.0, column(b, c)[i] / (double(pairs) * m.diffusion_length)) : 0.0;
        m.candidates = C.cand[c];
      }
    }
    std::vector<const Stroke*> sp, cp;
    for (const StrokeInfo& si : src.strokes) sp.push_back(&si.stroke);
    for (const StrokeInfo& si : cur.strokes) cp.push_back(&si.stroke);
    match_strokes(res, sp, cp, opt);
    result_dirty = false;
  }

  // (brush, group id) of a sample, or (-1, -1).
  std::pair<int, int> locate(const Frame& f, SampleRef r) const {
    if (r.stroke < 0 || r.stroke >= static_cast<int>(f.strokes.size())) return {-1, -1};
    const StrokeInfo& si = f.strokes[r.stroke];
    if (r.sample < 0 || r.sample >= static_cast<int>(si.group_sample.size())) return {-1, -1};
    const int g = si.group_sample[r.sample];
    if (g < 0) return {-1, -1};
    return {static_cast<int>(si.stroke.brush), g};
  }

  std::vector<SampleRef> neighbourhood(const Frame& f, SampleRef r) const {
    std::vector<SampleRef> out;
    const auto [b, i] = locate(f, r);
    if (b < 0) return out;
    const Group& g = f.groups[b];
    for (int j = 0; j < g.nb_count[i]; ++j) {
      const int k = g.nb[std::size_t(i) * g.K + j];
      out.push_back({g.frame_stroke[g.stroke_of(k)], g.orig_index[k]});
    }
    return out;
  }
};

FrameMatcher::FrameMatcher(const SimilarityOptions& options) : impl_(std::make_unique<Impl>()) {
  options.validate();
  Impl& m = *impl_;
  m.opt = options;
  m.causal = options.neighbourhood == Neighbourhood::Causal;
  // exp(-d^2) is exactly 0 in single precision beyond d^2 = 87 (neg_exp).
  if (options.omega_t_other_stroke == 0.0 && options.omega_t_same_stroke * options.omega_t_same_stroke > 87.0)
    m.kernel = KernelKind::Structured;
  else if (options.target_neighbourhood_size == 4 && options.source_neighbourhood_size == 6)
    m.kernel = KernelKind::Fixed46;
  m.src.reset(options.source_neighbourhood_size, detail::kSourcePad);
  m.cur.reset(options.target_neighbourhood_size, detail::kTargetPad);
}

FrameMatcher::~FrameMatcher() = default;
FrameMatcher::FrameMatcher(FrameMatcher&&) noexcept = default;
FrameMatcher& FrameMatcher::operator=(FrameMatcher&&) noexcept = default;

const SimilarityOptions& FrameMatcher::options() const { return impl_->opt; }

void FrameMatcher::set_source(const Keyframe& frame) { set_source(frame.strokes()); }

void FrameMatcher::set_source(const std::vector<const Stroke*>& strokes) {
  Impl& m = *impl_;
  m.src.reset(m.opt.source_neighbourhood_size, detail::kSourcePad);
  for (const Stroke* s : strokes) append_stroke(m.src, *s, m.opt.resample_spacing);
  m.build_source();
  m.stats = Stats();
  clear_current();
}

void FrameMatcher::clear_current() {
  Impl& m = *impl_;
  m.cur.reset(m.opt.target_neighbourhood_size, detail::kTargetPad);
  for (auto& c : m.cols) c = Impl::Columns();
  for (int b = 0; b < kBrushTypeCount; ++b) {
    m.best[b].val.assign(m.src.groups[b].s.size(), 0.0f);
    m.best[b].col.assign(m.src.groups[b].s.size(), -1);
  }
  m.result_dirty = true;
}

int FrameMatcher::add_stroke(const Stroke& stroke) {
  impl_->add_strokes({&stroke});
  return current_stroke_count() - 1;
}

void FrameMatcher::set_current(const Keyframe& frame) { set_current(frame.strokes()); }

void FrameMatcher::set_current(const std::vector<const Stroke*>& strokes) {
  Impl& m = *impl_;
  const std::size_t have = m.cur.strokes.size();
  bool prefix = have <= strokes.size();
  for (std::size_t i = 0; prefix && i < have; ++i) prefix = same_samples(m.cur.strokes[i].stroke, *strokes[i]);
  if (!prefix) {
    clear_current();
    m.add_strokes(strokes);
    return;
  }
  m.add_strokes(std::vector<const Stroke*>(strokes.begin() + static_cast<std::ptrdiff_t>(have), strokes.end()));
}

int FrameMatcher::source_stroke_count() const { return static_cast<int>(impl_->src.strokes.size()); }
int FrameMatcher::current_stroke_count() const { return static_cast<int>(impl_->cur.strokes.size()); }

const MatchResult& FrameMatcher::result() {
  if (impl_->result_dirty) impl_->build_result();
  return impl_->res;
}

double FrameMatcher::local_similarity(SampleRef source, SampleRef current) const {
  const Impl& m = *impl_;
  const auto [bs, i] = m.locate(m.src, source);
  const auto [bc, c] = m.locate(m.cur, current);
  if (bs < 0 || bs != bc) return 0.0;
  return m.delta(m.cur.groups[bc], c, m.src.groups[bs], i);
}

double FrameMatcher::global_similarity(SampleRef source, SampleRef current) const {
  const Impl& m = *impl_;
  const auto [bs, i] = m.locate(m.src, source);
  const auto [bc, c] = m.locate(m.cur, current);
  if (bs < 0 || bs != bc) return 0.0;
  return m.column(bc, c)[i];
}

double FrameMatcher::normalised_similarity(SampleRef source, SampleRef current) const {
  const Impl& m = *impl_;
  const auto [bs, i] = m.locate(m.src, source);
  const auto [bc, c] = m.locate(m.cur, current);
  if (bs < 0 || bs != bc) return 0.0;
  const double sum = m.cols[bc].sum[c];
  return sum > 0.0 ? m.value(bc, c, i) / sum : 0.0;
}

std::vector<SampleRef> FrameMatcher::source_neighbourhood(SampleRef source) const {
  return impl_->neighbourhood(impl_->src, source);
}
std::vector<SampleRef> FrameMatcher::current_neighbourhood(SampleRef current) const {
  return impl_->neighbourhood(impl_->cur, current);
}

const FrameMatcher::Stats& FrameMatcher::stats() const { return impl_->stats; }

MatchResult match_frames(const Keyframe& source, const Keyframe& current, const SimilarityOptions& options) {
  return match_frames(source.strokes(), current.strokes(), options);
}

MatchResult match_frames(const std::vector<const Stroke*>& source, const std::vector<const Stroke*>& current,
                         const SimilarityOptions& options) {
  FrameMatcher m(options);
  m.set_source(source);
  m.set_current(current);
  return m.result();
}

}  // namespace autosculpt
