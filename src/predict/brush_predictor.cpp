#include "autosculpt/predict/brush_predictor.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <tuple>
#include <cstdlib>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include "autosculpt/core/error.h"
#include "autosculpt/core/frame_index.h"
#include "autosculpt/core/point_index.h"
#include "autosculpt/mesh/closest_point.h"
#include "autosculpt/predict/predictor.h"
#include "autosculpt/similarity/frame_matcher.h"
#include "predict/robust_alignment.h"
#include "predict/stroke_registration.h"

namespace autosculpt {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

bool same_topology(const TriangleMesh& a, const TriangleMesh& b) {
  return a.positions.size() == b.positions.size() && a.triangles == b.triangles;
}

bool affine_equal(const Eigen::Affine3d& a, const Eigen::Affine3d& b) { return a.matrix() == b.matrix(); }

// The unit direction of a stroke at sample i (central difference; one-sided
// at the ends), zero where it has none.
Vec3 sample_direction(const std::vector<Sample>& sm, std::size_t i) {
  const std::size_t a = i > 0 ? i - 1 : i, b = i + 1 < sm.size() ? i + 1 : i;
  const Vec3 e = sm[b].p - sm[a].p;
  return e.allFinite() && e.norm() > 0 ? Vec3(e.normalized()) : Vec3(Vec3::Zero());
}


// The normal of a plane target at surface point `sp`: the interpolated vertex
// normal (continuous across edges: a closest point on an edge gives the same
// plane whichever triangle holds it), unless the file's vertex normals there
// are missing, cancel out or disagree with the triangle by more than 70
// degrees: then the triangle's own normal. Zero (a point target) when neither
// is usable (a degenerate triangle without usable normals). Sign-free.
Vec3 plane_normal(const TriangleMesh& mesh, const SurfacePoint& sp) {
  if (sp.triangle < 0 || static_cast<std::size_t>(sp.triangle) >= mesh.triangles.size()) return Vec3::Zero();
  const auto& t = mesh.triangles[static_cast<std::size_t>(sp.triangle)];
  Vec3 face = Vec3::Zero();
  const Vec3& a = mesh.positions[static_cast<std::size_t>(t[0])];
  const Vec3 e1 = mesh.positions[static_cast<std::size_t>(t[1])] - a, e2 = mesh.positions[static_cast<std::size_t>(t[2])] - a;
  const Vec3 n = e1.cross(e2);
  const double flen = n.norm();
  // Degenerate when the sine of its angle at a is below 1e-9 (scale-free).
  if (std::isfinite(flen) && flen > 1e-9 * e1.norm() * e2.norm()) face = n / flen;
  // Interpolated here from the mesh's own normals (SurfacePoint::normal falls
  // back to an arbitrary unit vector on a degenerate triangle).
  Vec3 interp = Vec3::Zero();
  for (int k = 0; k < 3; ++k)
    if (static_cast<std::size_t>(t[k]) < mesh.normals.size())
      interp += sp.barycentric[k] * mesh.normals[static_cast<std::size_t>(t[k])];
  const double len = interp.norm();
  const bool usable = std::isfinite(len) && len > 0.5;  // interpolated unit normals that did not cancel
  if (usable && (face.isZero(0.0) || std::abs(face.dot(interp / len)) >= 0.34)) return interp / len;
  return face;
}

// Whether the surface is where the strokes brushed on it are: three quarters
// of (up to 64, evenly spread) samples of the surface strokes lie within one
// brush radius of the surface (a stroke displaces the surface it was brushed
// on by about its strength times its radius). Not the median: a frame still
// in its start shape while part of the body moved has the strokes of the
// parts that did not move on it (bench_prediction_accuracy, F(k) bare: the
// median passed 6 of 15 bare frames, wrongly, the 75th percentile none; its
// lowest there was 1.3 radii, 0.5 on strokes jittered by 0.3 radii). Freeform strokes pull their start
// away with them, so their first samples are probed only when there is no
// surface stroke. True when there is nothing to check.
bool strokes_lie_on(const SurfaceQuery& surface, const std::vector<const Stroke*>& strokes) {
  std::vector<std::pair<const Sample*, double>> probe;  // sample, its radius
  bool any_surface = false;
  for (const Stroke* st : strokes) any_surface = any_surface || (st->mode == StrokeMode::Surface && !st->samples.empty());
  for (const Stroke* st : strokes) {
    if (st->samples.empty() || (any_surface && st->mode != StrokeMode::Surface)) continue;
    const std::size_t n = st->mode == StrokeMode::Surface ? st->samples.size() : 1;
    for (std::size_t i = 0; i < n; ++i) {
      const Sample& x = st->samples[i];
      if (!x.p.allFinite()) continue;
      probe.push_back({&x, st->sample_radius(x)});
    }
  }
  if (probe.empty()) return true;
  const std::size_t stride = std::max<std::size_t>(1, probe.size() / 64);
  std::vector<double> ratio;
  for (std::size_t i = 0; i < probe.size(); i += stride) {
    const SurfacePoint sp = surface.closest(probe[i].first->p);
    if (sp.triangle < 0) continue;
    const double r = probe[i].second;
    ratio.push_back(r > 0 ? sp.distance / r : (sp.distance > 0 ? std::numeric_limits<double>::infinity() : 0.0));
  }
  if (ratio.empty()) return false;
  const std::size_t q = ratio.size() * 3 / 4;
  std::nth_element(ratio.begin(), ratio.begin() + static_cast<long>(q), ratio.end());
  return ratio[q] <= 1.0;
}

}  // namespace

struct BrushPredictor::Impl {
  BrushPredictorOptions opt;
  PredictionTimings timings;
  std::vector<StrokeMatch> pairs;  // stroke_pairs()

  // Source frame F(k-1).
  Keyframe source;
  std::vector<const Stroke*> src_strokes;
  std::vector<std::vector<int>> src_point;  // [stroke][sample] -> index into src_pts
  std::vector<Vec3> src_pts;                // in F(k-1)'s coordinates
  std::vector<SampleRef> point_ref;         // inverse of src_point
  std::vector<std::vector<Vec3>> src_direction;  // [stroke][sample]: sample_direction, for alignment_residual
  std::unique_ptr<FrameIndex> src_index;    // per-brush KD-trees of F(k-1)
  std::unique_ptr<SurfaceQuery> src_surface;
  // Closest points of the source samples on F(k-1)'s own surface: they do
  // not depend on F(k), so they are computed once per source frame, on demand.
  std::vector<SurfacePoint> src_closest;
  std::vector<char> src_closest_done;
  // Per source point, the triangle of F(k)'s surface nearest its deformed
  // position at the last query: a search hint only (any value gives the exact answer).
  std::vector<int> tgt_tri;
  // Per source point, its last projection onto F(k)'s surface for a plane
  // target and where it was made from: a tangent plane stays a good model
  // while the point moves less than a fraction of its radius, so it is reused
  // (within an update's solve and across updates). Cleared with F(k)'s mesh.
  struct Projection {
    Vec3 from = Vec3::Zero();
    SurfacePoint sp;
    bool valid = false;
  };
  std::vector<Projection> tgt_proj;
  const SurfacePoint& project(int point, const Vec3& q, double reuse_within) {
    Projection& pr = tgt_proj[static_cast<std::size_t>(point)];
    if (pr.valid && (q - pr.from).norm() <= reuse_within) return pr.sp;
    int& last = tgt_tri[static_cast<std::size_t>(point)];
    pr.sp = tgt_surface->closest(q, last);
    last = pr.sp.triangle;
    pr.from = q;
    pr.valid = true;
    return pr.sp;
  }
  const SurfacePoint& source_closest(int point) {
    const std::size_t k = static_cast<std::size_t>(point);
    if (!src_closest_done[k]) {
      src_closest[k] = src_surface->closest(src_pts[k]);
      src_closest_done[k] = 1;
    }
    return src_closest[k];
  }
  double scene_length = 1.0;                // RMS distance of the source samples to their centroid

  FrameMatcher matcher;

  // Forward deformation over the source samples, built once per source frame
  // and warm-started from update to update; initialised from the robust
  // pre-alignment at the first update and whenever the frame's manipulations change.
  DeformationSolver forward;
  Eigen::Affine3d forward_manip = Eigen::Affine3d::Identity();
  bool forward_ready = false;
  std::size_t cold_strokes = 0;  // F(k)'s stroke count at the last registration from scratch

  // Backward deformation F(k) -> F(k-1), kept while F(k)'s strokes are appended.
  DeformationSolver backward;
  std::vector<Vec3> backward_pts;
  std::vector<int> backward_closest;  // per backward point: its closest source point (ICP)
  bool backward_ready = false;

  // Target frame F(k) surface (rebuilt when its mesh changes).
  std::shared_ptr<const TriangleMesh> tgt_mesh;
  std::unique_ptr<SurfaceQuery> tgt_surface;

  explicit Impl(const BrushPredictorOptions& o) : opt(o), matcher(o.similarity) {}

  bool forward_ready_for(const Eigen::Affine3d& manip) const {
    return forward_ready && affine_equal(manip, forward_manip) && opt.solve.warm_start;
  }

  // How far F(k)'s samples are from F(k-1)'s under the alignment T (F(k-1) ->
  // F(k)), direction included: per current sample, among the 4 source
  // samples of its brush nearest T^-1 q, the least distance plus one stroke
  // radius per unit of 1 - |cos| between the two strokes' directions there
  // (strokes are dense on a sculpture: a wrong pose finds some sample near
  // most points, rarely one running the same way); the median (over at most
  // about 256 of F(k)'s samples), in F(k)'s
  // units, +inf for none. With `pairs`, the (source sample, current sample)
  // of each current sample within 2.5 medians; with `explained`, how many of
  // F(k)'s strokes have the median distance (direction aside) of their
  // probed samples within their radius; with `median_radius`, the median
  // radius of the probed samples.
  double alignment_residual(const Eigen::Affine3d& T, const std::vector<const Stroke*>& cur,
                            std::pair<std::vector<Vec3>, std::vector<Vec3>>* pairs = nullptr,
                            int* explained = nullptr, double* median_radius = nullptr) const {
    const Eigen::Affine3d inv = T.inverse();
    if (!inv.matrix().allFinite()) return std::numeric_limits<double>::infinity();
    const double scale = std::cbrt(std::abs(T.linear().determinant()));
    std::vector<double> d;
    std::vector<std::pair<const Vec3*, const Vec3*>> match;
    // At most about 256 samples, evenly spread over F(k)'s strokes.
    std::size_t total = 0;
    for (const Stroke* st : cur) total += st->samples.size();
    const std::size_t stride = std::max<std::size_t>(1, total / 256);
    std::size_t counter = 0;
    std::vector<double> radii, dist;
    std::vector<SampleRef> hits;
    std::vector<int> scratch;
    if (explained) *explained = 0;
    for (const Stroke* st : cur) {
      const std::size_t first = d.size();
      for (std::size_t i = 0; i < st->samples.size(); ++i) {
        const Sample& x = st->samples[i];
        if (counter++ % stride != 0 || !x.p.allFinite()) continue;
        const Vec3 q = inv * x.p;
        Vec3 t = inv.linear() * sample_direction(st->samples, i);
        if (t.norm() > 0) t.normalize();
        const double r = st->sample_radius(x) / (scale > 0 ? scale : 1.0);
        double best = std::numeric_limits<double>::infinity(), raw = best;
        const Vec3* at = nullptr;
        src_index->nearest(st->brush, q, 4, hits, scratch);
        for (const SampleRef& nr : hits) {
          const Vec3& u = src_direction[static_cast<std::size_t>(nr.stroke)][static_cast<std::size_t>(nr.sample)];
          const double c = (t.norm() > 0 && u.norm() > 0) ? std::abs(t.dot(u)) : 1.0;
          const double e = (source_sample(nr) - q).norm() + r * (1.0 - c);
          if (e < best) best = e, at = &source_sample(nr), raw = (source_sample(nr) - q).norm();
        }
        if (!std::isfinite(best)) continue;
        d.push_back(best * scale);
        dist.push_back(raw * scale);
        match.push_back({at, &x.p});
        radii.push_back(r * scale);
      }
      // The stroke is explained when its samples' median lies within its radius.
      if (explained && d.size() > first) {
        std::vector<double> mine(dist.begin() + static_cast<long>(first), dist.end());
        const std::size_t h = mine.size() / 2;
        std::nth_element(mine.begin(), mine.begin() + static_cast<long>(h), mine.end());
        if (mine[h] <= radii[first]) ++*explained;
      }
    }
    if (median_radius) {
      std::vector<double> rr = radii;
      *median_radius = 0;
      if (!rr.empty()) {
        std::nth_element(rr.begin(), rr.begin() + static_cast<long>(rr.size() / 2), rr.end());
        *median_radius = rr[rr.size() / 2];
      }
    }
    if (d.empty()) return std::numeric_limits<double>::infinity();
    std::vector<double> sorted = d;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    const double med = sorted[sorted.size() / 2];
    if (pairs) {
      pairs->first.clear();
      pairs->second.clear();
      for (std::size_t k = 0; k < d.size(); ++k)
        if (d[k] <= 2.5 * med) {
          pairs->first.push_back(*match[k].first);
          pairs->second.push_back(*match[k].second);
        }
    }
    return med;
  }
  const Vec3& source_sample(const SampleRef& r) const {
    return src_strokes[static_cast<std::size_t>(r.stroke)]->samples[static_cast<std::size_t>(r.sample)].p;
  }

  const SurfaceQuery* target_surface(const Keyframe& target) {
    if (!target.current_mesh || target.current_mesh->empty()) return nullptr;
    if (target.current_mesh != tgt_mesh) {
      tgt_mesh = target.current_mesh;
      // A new mesh object after every stroke (the editor's frame): the same
      // triangles with moved vertices refit the tree (exact queries, O(n));
      // rebuilt for another topology (dynamic topology) and every 16 refits.
      if (!tgt_surface || tgt_surface->refits() >= 16 || !tgt_surface->refit(*tgt_mesh))
        tgt_surface = std::make_unique<SurfaceQuery>(*tgt_mesh);
      tgt_proj.assign(tgt_proj.size(), Projection{});
    }
    return tgt_surface.get();
  }
};

BrushPredictor::BrushPredictor(const BrushPredictorOptions& options) : impl_(std::make_unique<Impl>(options)) {}
BrushPredictor::~BrushPredictor() = default;
BrushPredictor::BrushPredictor(BrushPredictor&&) noexcept = default;
BrushPredictor& BrushPredictor::operator=(BrushPredictor&&) noexcept = default;

const PredictionTimings& BrushPredictor::timings() const { return impl_->timings; }

const SurfaceQuery* BrushPredictor::target_surface(const std::shared_ptr<const TriangleMesh>& mesh) const {
  return mesh && mesh == impl_->tgt_mesh ? impl_->tgt_surface.get() : nullptr;
}
const BrushPredictorOptions& BrushPredictor::options() const { return impl_->opt; }
const DeformationSolver& BrushPredictor::forward_deformation() const { return impl_->forward; }
const std::vector<StrokeMatch>& BrushPredictor::stroke_pairs() const { return impl_->pairs; }

void BrushPredictor::set_source(const Keyframe& source) {
  Impl& s = *impl_;
  s.source = source;
  s.src_strokes = static_cast<const Keyframe&>(s.source).strokes();
  s.src_point.assign(s.src_strokes.size(), {});
  s.src_pts.clear();
  s.point_ref.clear();
  for (std::size_t j = 0; j < s.src_strokes.size(); ++j)
    for (std::size_t i = 0; i < s.src_strokes[j]->samples.size(); ++i) {
      const Vec3& p = s.src_strokes[j]->samples[i].p;
      if (!p.allFinite()) {
        s.src_point[j].push_back(-1);
        continue;
      }
      s.src_point[j].push_back(static_cast<int>(s.src_pts.size()));
      s.src_pts.push_back(p);
      s.point_ref.push_back({static_cast<int>(j), static_cast<int>(i)});
    }
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : s.src_pts) c += p;
  if (!s.src_pts.empty()) c /= static_cast<double>(s.src_pts.size());
  double rms = 0;
  for (const Vec3& p : s.src_pts) rms += (p - c).squaredNorm();
  rms = s.src_pts.empty() ? 0.0 : std::sqrt(rms / static_cast<double>(s.src_pts.size()));
  double rmax = 0;
  for (const Stroke* st : s.src_strokes) rmax = std::max(rmax, st->radius);
  s.scene_length = rms > 0 ? rms : (rmax > 0 ? rmax : 1.0);
  s.src_direction.assign(s.src_strokes.size(), {});
  for (std::size_t j = 0; j < s.src_strokes.size(); ++j)
    for (std::size_t i = 0; i < s.src_strokes[j]->samples.size(); ++i)
      s.src_direction[j].push_back(sample_direction(s.src_strokes[j]->samples, i));
  s.src_index = std::make_unique<FrameIndex>(s.source);
  s.src_surface.reset();  // built on first use (a surface transfer needs it)
  s.src_closest.assign(s.src_pts.size(), SurfacePoint{});
  s.src_closest_done.assign(s.src_pts.size(), 0);
  s.tgt_tri.assign(s.src_pts.size(), -1);
  s.tgt_proj.assign(s.src_pts.size(), Impl::Projection{});
  s.matcher.set_source(s.src_strokes);
  s.forward.set_source(s.src_pts, s.opt.graph);
  s.forward_ready = false;
  s.backward_ready = false;
  s.backward_pts.clear();
  s.backward_closest.clear();
  s.tgt_mesh.reset();
  s.tgt_surface.reset();
}

Hints BrushPredictor::predict(const Keyframe& target) {
  Impl& s = *impl_;
  const auto t_start = Clock::now();
  s.timings = {};
  s.pairs.clear();
  Hints h;
  h.frame = target.index;
  h.source_frame = s.source.index;

  const std::vector<const Stroke*> cur = target.strokes();
  const Eigen::Affine3d manip = frame_manipulation_transform(target);
  const Mat3 manip_normals = manip.linear().inverse().transpose();
  const double manip_scale = std::cbrt(std::abs(manip.linear().determinant()));
  const BrushPredictorOptions::Registration& ro = s.opt.registration;
  const bool registration = ro.rounds > 0;

  // 1. Matching.
  auto t = Clock::now();
  s.matcher.set_current(cur);
  const MatchResult& match = s.matcher.result();
  h.matches = to_stroke_matches(match, /*primary_only=*/true);
  std::vector<char> src_matched(s.src_strokes.size(), 0);
  std::set<std::pair<int, int>> accepted;  // (current stroke, source stroke)
  for (const StrokeCorrespondence& c : match.strokes) {
    if (c.source >= 0 && c.source < static_cast<int>(src_matched.size())) src_matched[static_cast<std::size_t>(c.source)] = 1;
    accepted.insert({c.current, c.source});
  }
  s.timings.matching = ms_since(t);

  // 2. Fitness targets from Eq. 16 on the accepted stroke correspondences,
  // grouped by correspondence.
  std::vector<PointTarget> fitness;
  std::vector<int> fit_group;
  std::vector<Vec3> fit_reversed;
  std::vector<char> has_target(s.src_pts.size(), 0);
  std::map<std::pair<int, int>, int> group_of;
  for (std::size_t j = 0; j < s.src_strokes.size(); ++j) {
    if (!src_matched[j] || j >= match.source.size()) continue;
    for (std::size_t i = 0; i < match.source[j].size() && i < s.src_point[j].size(); ++i) {
      const SourceSampleMatch& m = match.source[j][i];
      const int pi = s.src_point[j][i];
      if (pi < 0 || m.current.stroke < 0 || m.current.stroke >= static_cast<int>(cur.size())) continue;
      const std::pair<int, int> key{m.current.stroke, static_cast<int>(j)};
      if (!accepted.count(key)) continue;
      const Stroke& cs = *cur[static_cast<std::size_t>(m.current.stroke)];
      if (m.current.sample < 0 || m.current.sample >= static_cast<int>(cs.samples.size())) continue;
      const Vec3& q = cs.samples[static_cast<std::size_t>(m.current.sample)].p;
      if (!q.allFinite()) continue;
      auto g = group_of.emplace(key, static_cast<int>(group_of.size())).first->second;
      fitness.push_back({pi, q});
      fit_group.push_back(g);
      // The same sample of the current stroke counted from its other end
      // (for alignment hypotheses of strokes brushed the other way).
      fit_reversed.push_back(cs.samples[cs.samples.size() - 1 - static_cast<std::size_t>(m.current.sample)].p);
      has_target[static_cast<std::size_t>(pi)] = 1;
    }
  }

  // 3. A robust global alignment (manipulations, then a similarity fitted to
  // the handles) before the deformation: the deformation then only has to
  // explain what is not rigid, and wrongly matched strokes are dropped.
  t = Clock::now();
  Eigen::Affine3d align = manip;
  // Verified against the strokes themselves: of the alignment and the other
  // candidates (and the manipulations alone), the one that puts F(k)'s
  // samples nearest F(k-1)'s samples of their brush (the similarity picks
  // look-alike strokes, so its best fit can be a wrong one).
  std::vector<Eigen::Affine3d> align_hypotheses;
  std::vector<Eigen::Affine3d> ranked;  // verify_alignment's hypotheses, best first
  std::function<void()> add_reversed;
  auto verify_alignment = [&]() {
    if (add_reversed) {
      add_reversed();
      add_reversed = nullptr;
    }
    // The hypothesis of least residual, except when at most one of F(k)'s
    // strokes is explained by any (a stroke's median sample within its radius
    // of F(k-1)'s): one stroke fits a similarity and its flip equally well (a
    // straight one exactly), so of the hypotheses explaining it, those within
    // half a radius of the least residual are equally good and the one moving
    // F(k-1) least from where the manipulations put it is kept (a limb that
    // grew is no reason to move the body). The manipulations alone compete
    // unrefined too: ICP on one stroke's samples can slide and scale the
    // body, as a similarity fitted to one stroke that grew or shrank does.
    struct Hyp {
      Eigen::Affine3d T;
      double r;
      int explained;
    };
    std::vector<Hyp> hyps;
    double radius = 0;
    std::pair<std::vector<Vec3>, std::vector<Vec3>> pairs;
    for (Eigen::Affine3d T : align_hypotheses) {
      // Each hypothesis refined by a few steps of ICP (a similarity fitted to
      // the nearest, like-directed samples): the similarity's candidates only
      // need to start in the right basin.
      int explained = 0;
      double r = s.alignment_residual(T, cur, &pairs, &explained, &radius);
      for (int it = 0; it < ro.alignment_icp_steps && pairs.first.size() >= 3; ++it) {
        const Eigen::Affine3d U = detail::fit_similarity(pairs.first, pairs.second, std::vector<double>(pairs.first.size(), 1.0));
        std::pair<std::vector<Vec3>, std::vector<Vec3>> next;
        int en = 0;
        const double rn = s.alignment_residual(U, cur, &next, &en);
        if (!(rn < r)) break;
        r = rn;
        T = U;
        explained = en;
        pairs.swap(next);
      }
      if (std::isfinite(r)) hyps.push_back({T, r, explained});
    }
    // The manipulations alone, unrefined.
    {
      int explained = 0;
      const double r = s.alignment_residual(manip, cur, nullptr, &explained);
      if (std::isfinite(r)) hyps.push_back({manip, r, explained});
    }
    if (hyps.empty()) return std::numeric_limits<double>::infinity();
    int most = 0;
    for (const Hyp& h : hyps) most = std::max(most, h.explained);
    double rmin = std::numeric_limits<double>::infinity();
    for (const Hyp& h : hyps)
      if (h.explained == most) rmin = std::min(rmin, h.r);
    const std::size_t stride = std::max<std::size_t>(1, s.src_pts.size() / 256);
    auto motion = [&](const Eigen::Affine3d& T) {
      double m = 0;
      for (std::size_t i = 0; i < s.src_pts.size(); i += stride) m += (T * s.src_pts[i] - manip * s.src_pts[i]).squaredNorm();
      return m;
    };
    // The hypotheses explaining the most strokes, least residual first: the
    // starts a registration that goes wrong from the chosen one is redone from.
    {
      std::vector<const Hyp*> order;
      for (const Hyp& h : hyps)
        if (h.explained == most) order.push_back(&h);
      std::stable_sort(order.begin(), order.end(), [](const Hyp* a, const Hyp* b) { return a->r < b->r; });
      ranked.clear();
      for (const Hyp* h : order) ranked.push_back(h->T);
    }
    double best = std::numeric_limits<double>::infinity(), least = best;
    for (const Hyp& h : hyps) {
      if (most != 1) {
        if (h.r < best) best = h.r, align = h.T;
        continue;
      }
      if (h.explained != most || h.r > rmin + 0.5 * radius) continue;
      const double m = motion(h.T);
      if (m < least) least = m, best = h.r, align = h.T;
    }
    return best;
  };
  if (!fitness.empty()) {
    std::vector<Vec3> a, b;
    for (const PointTarget& f : fitness) {
      a.push_back(manip * s.src_pts[static_cast<std::size_t>(f.point)]);
      b.push_back(f.target);
    }
    const double tau = 0.1 * s.scene_length * manip_scale;
    const int group_count = static_cast<int>(group_of.size());
    const detail::RobustAlignmentResult ra = detail::robust_similarity(a, b, fit_group, group_count, tau);
    // The similarity's sample order follows the brushing direction: for the
    // verification, also the candidates of every correspondence brushed the
    // other way (a frame re-brushed mostly backwards); computed when verifying.
    add_reversed = [&, a, tau, group_count]() {
      const detail::RobustAlignmentResult rb = detail::robust_similarity(a, fit_reversed, fit_group, group_count, tau);
      align_hypotheses.push_back(rb.transform * manip);
      for (const Eigen::Affine3d& c : rb.candidates) align_hypotheses.push_back(c * manip);
    };
    const std::vector<double>& gres = ra.group_residual;
    // A similarity fitted to one stroke correspondence has nothing to confirm
    // it (it fits that stroke by construction, a limb that grew included):
    // the manipulations stay the pre-alignment until a second stroke agrees.
    align = group_count >= 2 ? ra.transform * manip : manip;
    align_hypotheses = {align, manip};
    for (const Eigen::Affine3d& c : ra.candidates) align_hypotheses.push_back(c * manip);
    if (registration && !s.forward_ready_for(manip)) verify_alignment();
    // Drop correspondences the alignment cannot explain at all.
    std::vector<PointTarget> kept;
    for (std::size_t c = 0; c < fitness.size(); ++c) {
      if (gres[static_cast<std::size_t>(fit_group[c])] > 4 * tau) {
        has_target[static_cast<std::size_t>(fitness[c].point)] = 0;
        continue;
      }
      kept.push_back(fitness[c]);
    }
    fitness.swap(kept);
  }
  const double align_scale = std::cbrt(std::abs(align.linear().determinant()));
  DeformationSolveOptions fo = s.opt.solve;
  if (s.opt.refine) {
    fo.schedule = WeightSchedule::WhenFlat;
    fo.max_iterations = std::max(fo.max_iterations, s.opt.refine_iterations);
  }
  bool forward_warm = true;
  if (!s.forward_ready || !affine_equal(manip, s.forward_manip) || !fo.warm_start) {
    s.forward.set_similarity(align);
    s.forward_manip = manip;
    s.forward_ready = true;
    forward_warm = false;
  }
  s.timings.alignment = ms_since(t);

  // F(k)'s surface is evidence only where F(k)'s own strokes lie on it: a
  // frame still in its start shape while the strokes already show the new
  // pose (re-sculpted from a copy or the base) would pull hints back.
  t = Clock::now();
  const SurfaceQuery* tsurf = s.target_surface(target);
  s.timings.surface = ms_since(t);
  // Before F(k)'s first stroke: evidence where F(k-1)'s strokes, aligned, lie
  // on it (a copy of F(k-1), posed or imported), not where F(k) was started
  // afresh from a base shape the strokes have not shaped yet.
  if (tsurf && cur.empty()) {
    std::vector<Stroke> moved;
    moved.reserve(s.src_strokes.size());
    for (const Stroke* st : s.src_strokes) {
      moved.push_back(*st);
      transform_stroke(moved.back(), align);
    }
    std::vector<const Stroke*> view;
    for (const Stroke& st : moved) view.push_back(&st);
    if (!strokes_lie_on(*tsurf, view)) tsurf = nullptr;
  } else if (tsurf && !strokes_lie_on(*tsurf, cur)) {
    tsurf = nullptr;
  }
  const bool own_shape = s.opt.use_target_shape && tsurf && target.start_mesh &&
                         target.current_mesh != target.start_mesh;
  const bool has_src_mesh = s.source.current_mesh && !s.source.current_mesh->empty();
  const bool transfer = tsurf && has_src_mesh && same_topology(*s.source.current_mesh, tsurf->mesh());
  if (transfer && !s.src_surface) s.src_surface = std::make_unique<SurfaceQuery>(*s.source.current_mesh);
  // A plane target's projection is reused while its point stays within this
  // many radii of where it was made.
  const double plane_reuse = 0.25;
  auto registered = [&](int point, const Vec3& p_mapped, Vec3* out, Vec3* normal = nullptr) {
    if (transfer) {
      const SurfacePoint& sp = s.source_closest(point);
      if (sp.triangle < 0) return false;
      const auto& tr = tsurf->mesh().triangles[static_cast<std::size_t>(sp.triangle)];
      const auto& P = tsurf->mesh().positions;
      *out = sp.barycentric[0] * P[static_cast<std::size_t>(tr[0])] + sp.barycentric[1] * P[static_cast<std::size_t>(tr[1])] +
             sp.barycentric[2] * P[static_cast<std::size_t>(tr[2])];
      return true;
    }
    if (!tsurf) return false;
    const SampleRef ref = s.point_ref[static_cast<std::size_t>(point)];
    const Stroke& st = *s.src_strokes[static_cast<std::size_t>(ref.stroke)];
    const double rad = st.sample_radius(st.samples[static_cast<std::size_t>(ref.sample)]);
    const SurfacePoint sp = normal ? s.project(point, p_mapped, plane_reuse * rad * align_scale) : tsurf->closest(p_mapped);
    if (sp.triangle < 0) return false;
    // Not evidence where F(k)'s surface is more than a brush radius from
    // where the pre-alignment puts the sample: that part of the shape is not
    // there (yet) in F(k), e.g. a branch root on a trunk F(k) has not grown.
    if (!(sp.distance <= rad * align_scale)) return false;
    *out = sp.point;
    if (normal) *normal = plane_normal(tsurf->mesh(), sp);
    return true;
  };

  // The forward solve: the handles in `fit` (the first `handles` of them),
  // plus surface targets from F(k)'s own shape for the source strokes not
  // re-brushed, and E_sculpt targets for the freeform ones.
  bool solved = false;
  std::size_t handle_count = 0;
  std::vector<PointTarget> fit_used;  // the fitness targets of the last solve
  // Annealing levels of the registration loop: weights x 1/4 per level from
  // the initial ones; the last level reaches the paper's final weights.
  auto final_weight = [&](double w) {
    if (!(w > 0)) return w;
    while (w >= fo.min_weight) w *= 0.5;
    return w;
  };
  const double level_decay = 0.25;
  const int final_level = std::max(0, static_cast<int>(std::ceil(
      std::log(final_weight(fo.weights.alpha) / fo.weights.alpha) / std::log(level_decay) - 1e-9)));
  // level < 0: the update's usual solve (careful when cold, the per-step
  // schedule when warm); level >= 0: a few steps at the weights of that level.
  auto forward_solve = [&](std::vector<PointTarget> fit, std::vector<char> has, const std::vector<char>& matched,
                           bool warm, int level = -1) {
    handle_count = fit.size();
    std::vector<int> surface_prior;  // indices into fit updated by projection (no transfer)
    // Without a surface correspondence (F(k) at another resolution) only the
    // paper's pass uses closest points as targets: they pull along the
    // surface towards wherever the pre-alignment left a stroke (measured with
    // the registration loop, bench_prediction_accuracy "other mesh resolution":
    // within 2% 31/8/31/19% -> 67/33/52/73% on bend/twist/growth/wave).
    // Point-to-plane targets instead (surface_planes) do not slide: the
    // tangent plane at the closest point to where the forward state puts the
    // sample, in every solve of the registration loop.
    const bool planes = !transfer && s.opt.surface_planes;
    if (own_shape && (transfer || !registration || planes)) {
      for (std::size_t j = 0; j < s.src_strokes.size(); ++j) {
        if (s.src_strokes[j]->mode != StrokeMode::Surface || matched[j]) continue;
        for (int pi : s.src_point[j]) {
          if (pi < 0 || has[static_cast<std::size_t>(pi)]) continue;
          Vec3 q, nrm = Vec3::Zero();
          const Vec3& p = s.src_pts[static_cast<std::size_t>(pi)];
          // Planes: from where the forward state (the pre-alignment when cold) puts the point.
          const Vec3 at = planes ? s.forward.deformed_point(pi) : align * p;
          if (!registered(pi, at, &q, planes ? &nrm : nullptr)) continue;
          if (!transfer && !planes) surface_prior.push_back(static_cast<int>(fit.size()));  // re-projected in the solve
          fit.push_back({pi, q, nrm});
        }
      }
    }
    std::vector<PointTarget> sculpt;
    if (tsurf && (handle_count > 0 || own_shape)) {
      for (std::size_t j = 0; j < s.src_strokes.size(); ++j) {
        if (s.src_strokes[j]->mode != StrokeMode::Freeform || matched[j] || s.src_point[j].empty()) continue;
        const int pi = s.src_point[j][0];
        if (pi < 0) continue;
        Vec3 q;
        const Vec3& p = s.src_pts[static_cast<std::size_t>(pi)];
        if (registered(pi, align * p, &q)) sculpt.push_back({pi, q});
      }
    }
    DeformationSolveOptions fwd = fo;
    fwd.warm_start = true;
    if (!warm && s.opt.careful_cold_start) {
      // The first solve from the pre-alignment: the paper's schedule, which
      // stays stiff until the wrong correspondences have lost their confidence.
      fwd.schedule = WeightSchedule::WhenFlat;
      fwd.max_iterations = std::max(fwd.max_iterations, s.opt.refine_iterations);
    }
    if (level >= 0) {
      const double f = std::pow(level_decay, level);
      fwd.schedule = WeightSchedule::PerStep;
      fwd.weights.alpha = std::max(fo.weights.alpha * f, final_weight(fo.weights.alpha));
      fwd.weights.beta = std::max(fo.weights.beta * f, final_weight(fo.weights.beta));
      fwd.weights.eta = std::max(fo.weights.eta * f, final_weight(fo.weights.eta));
      if (level < final_level) {
        fwd.weight_decay = 1.0;
        fwd.max_iterations = ro.steps_per_level;
      } else if (s.opt.refine) {
        // --refine: the last level run to convergence (the per-step schedule
        // stops once a step gains under 0.3%; without this, refine changed
        // nothing on the registration loop's path).
        fwd.schedule = WeightSchedule::WhenFlat;
        fwd.convergence_tolerance = std::min(fwd.convergence_tolerance, DeformationSolveOptions{}.convergence_tolerance);
      }
    } else if (warm && !s.opt.refine && fwd.schedule == WeightSchedule::PerStep) {
      // Warm from the previous solve: the stiffest steps of the schedule only
      // re-find the rigid part the state already has.
      const double f = std::pow(std::clamp(fwd.weight_decay, 0.0, 1.0), std::max(0, s.opt.warm_skip_steps));
      fwd.weights.alpha *= f;
      fwd.weights.beta *= f;
      fwd.weights.eta *= f;
    }
    DeformationSolver::CorrespondenceUpdate update;
    // Plane targets are re-projected between solves (each round and update
    // projects anew what has left its tangent plane's neighbourhood), not
    // within one: re-projecting every other step too changed no hint on
    // bench_prediction_accuracy's other-resolution frames beyond noise
    // (replay growth 82 vs 86% without) and cost 8% of the update.
    if (!surface_prior.empty()) {
      update = [&](const DeformationSolver& solver, std::vector<PointTarget>& targets) {
        for (int k : surface_prior) {
          PointTarget& pt = targets[static_cast<std::size_t>(k)];
          // The point moved little since the last query: its triangle then bounds the search.
          int& last = s.tgt_tri[static_cast<std::size_t>(pt.point)];
          const SurfacePoint sp = tsurf->closest(solver.deformed_point(pt.point), last);
          last = sp.triangle;
          if (sp.triangle >= 0) pt.target = sp.point;
        }
        return false;  // the residual set is unchanged; only targets moved
      };
    }
    fit_used.assign(fit.begin(), fit.begin() + static_cast<long>(handle_count));
    if (fit.empty() && sculpt.empty()) return;
    s.forward.solve(fit, sculpt, fwd, update);
    solved = true;
    if (!transfer && !sculpt.empty()) {
      // Without a surface correspondence, E_sculpt's targets are the surface
      // points nearest the deformed starts: refine once from there, when a
      // target moved (by a tenth of its stroke's radius), as a continuation:
      // at the weights the first solve ended at (the final ones, unless it
      // was a stiff level of the annealing), not the schedule again.
      double moved = 0;
      for (PointTarget& st : sculpt) {
        const SurfacePoint sp = tsurf->closest(s.forward.deformed_point(st.point));
        if (sp.triangle < 0) continue;
        const SampleRef ref = s.point_ref[static_cast<std::size_t>(st.point)];
        const Stroke& src = *s.src_strokes[static_cast<std::size_t>(ref.stroke)];
        const double rad = src.sample_radius(src.samples[static_cast<std::size_t>(ref.sample)]) * align_scale;
        moved = std::max(moved, (sp.point - st.target).norm() / rad);
        st.target = sp.point;
      }
      if (!(moved <= 0.1)) {
        DeformationSolveOptions cont = fwd;
        if (level < 0 || level >= final_level) {
          cont.schedule = WeightSchedule::PerStep;
          cont.weights.alpha = final_weight(fo.weights.alpha);
          cont.weights.beta = final_weight(fo.weights.beta);
          cont.weights.eta = final_weight(fo.weights.eta);
        }
        s.forward.solve(fit, sculpt, cont, update);
      }
    }
  };

  // 4. The paper's passes from the similarity's correspondences: on the first
  // update of a frame pair (and always without the registration loop).
  if (!registration) {
    // Backward pass: F(k)'s samples onto F(k-1)'s (ICP), for the samples of
    // matched source strokes that Eq. 16 left without a target.
    t = Clock::now();
    if (s.opt.backward_pass && !fitness.empty()) {
    std::vector<Vec3> cur_pts;
    std::vector<BrushType> cur_brush;
    for (const Stroke* cs : cur)
      for (const Sample& smp : cs->samples)
        if (smp.p.allFinite()) {
          cur_pts.push_back(smp.p);
          cur_brush.push_back(cs->brush);
        }
    const Eigen::Affine3d inv = align.inverse();
    auto closest_source = [&](const Vec3& p_in_src, BrushType b) {
      const std::vector<SampleRef> nn = s.src_index->nearest(b, p_in_src, 1);
      if (nn.empty()) return -1;
      return s.src_point[static_cast<std::size_t>(nn[0].stroke)][static_cast<std::size_t>(nn[0].sample)];
    };
    // The backward graph lives over F(k)'s samples in F(k)'s coordinates and is
    // kept from update to update: a new stroke's samples are appended (new
    // nodes where they reach beyond the graph) and the last solution is the
    // warm start; rebuilt, from the inverse pre-alignment, when F(k)'s earlier
    // samples changed (another frame, an undo) or the graph outgrew its budget.
    DeformationSolver& backward = s.backward;
    const bool appended = s.backward_ready && cur_pts.size() >= s.backward_pts.size() &&
                          std::equal(s.backward_pts.begin(), s.backward_pts.end(), cur_pts.begin());
    bool rebuilt = !appended;
    if (appended && cur_pts.size() > s.backward_pts.size())
      rebuilt = !backward.add_points(std::vector<Vec3>(cur_pts.begin() + static_cast<long>(s.backward_pts.size()), cur_pts.end()));
    if (rebuilt) {
      backward.set_source(cur_pts, s.opt.graph);
      backward.set_similarity(inv);
    }
    s.backward_pts = cur_pts;
    s.backward_ready = true;
    // The closest source samples of the samples the last update left there
    // are still those of the warm state: only the new samples are queried.
    std::vector<int>& closest = s.backward_closest;
    const std::size_t known = rebuilt ? 0 : std::min(closest.size(), cur_pts.size());
    closest.resize(known);
    for (std::size_t k = known; k < cur_pts.size(); ++k)
      closest.push_back(closest_source(backward.deformed_point(static_cast<int>(k)), cur_brush[k]));
    // ICP: each current sample's closest source sample of its brush where the
    // backward deformation puts it; a change only when one of them changed.
    auto icp = [&](const DeformationSolver& solver, std::vector<PointTarget>& targets) {
      bool changed = false;
      for (std::size_t k = 0; k < cur_pts.size(); ++k) {
        const int src = closest_source(solver.deformed_point(static_cast<int>(k)), cur_brush[k]);
        changed |= src != closest[k];
        closest[k] = src;
      }
      if (!changed) return false;
      targets.clear();
      for (std::size_t k = 0; k < cur_pts.size(); ++k)
        if (closest[k] >= 0) targets.push_back({static_cast<int>(k), s.src_pts[static_cast<std::size_t>(closest[k])]});
      return true;
    };
    std::vector<PointTarget> bt;
    for (std::size_t k = 0; k < cur_pts.size(); ++k)
      if (closest[k] >= 0) bt.push_back({static_cast<int>(k), s.src_pts[static_cast<std::size_t>(closest[k])]});
    DeformationSolveOptions bo = s.opt.solve;
    bo.max_iterations = s.opt.backward_iterations;
    bo.update_interval = std::max(1, s.opt.backward_iterations - 1);  // and after the last step
    backward.solve(bt, {}, bo, [&](const DeformationSolver& sv, std::vector<PointTarget>& tg) { return icp(sv, tg); });
    // Each current sample's closest source sample after the backward pass
    // (the callback ran after the last step: `closest` is up to date).
    for (std::size_t k = 0; k < cur_pts.size(); ++k) {
      const int src = closest[k];
      if (src < 0 || has_target[static_cast<std::size_t>(src)]) continue;
      const SampleRef r = s.point_ref[static_cast<std::size_t>(src)];
      if (!src_matched[static_cast<std::size_t>(r.stroke)]) continue;
      fitness.push_back({src, cur_pts[k]});
      has_target[static_cast<std::size_t>(src)] = 1;
    }
    }
    s.timings.backward = ms_since(t);
    t = Clock::now();
    forward_solve(fitness, has_target, src_matched, forward_warm);
    s.timings.forward = ms_since(t);
  }

  // 5. Matching and registration in one loop.
  std::vector<detail::StrokePairing> pairs;
  std::vector<detail::Polyline> cur_lines, src_lines;
  std::vector<std::vector<int>> src_line_point;  // [source stroke][polyline point] -> source point
  auto make_source_lines = [&]() {
    src_lines.assign(s.src_strokes.size(), {});
    src_line_point.assign(s.src_strokes.size(), {});
    for (std::size_t j = 0; j < s.src_strokes.size(); ++j) {
      std::vector<Vec3> p;
      std::vector<double> r;
      const Stroke& st = *s.src_strokes[j];
      for (std::size_t i = 0; i < st.samples.size(); ++i) {
        const int pi = s.src_point[j][i];
        if (pi < 0) continue;
        // Where F(k)'s registered surface puts a surface stroke, when F(k)
        // shares F(k-1)'s topology; else where the deformation puts it.
        Vec3 q = s.forward.deformed_point(pi);
        if (!q.allFinite()) q = align * s.src_pts[static_cast<std::size_t>(pi)];  // never a NaN in the KD-tree
        if (transfer && own_shape && st.mode == StrokeMode::Surface) registered(pi, q, &q);
        p.push_back(q);
        r.push_back(st.sample_radius(st.samples[i]) * align_scale);
        src_line_point[j].push_back(pi);
      }
      src_lines[j] = detail::make_polyline(std::move(p), std::move(r), static_cast<int>(st.brush));
    }
  };
  if (registration) {
    auto tm = Clock::now();
    cur_lines.resize(cur.size());
    for (std::size_t c = 0; c < cur.size(); ++c) {
      std::vector<Vec3> p;
      std::vector<double> r;
      for (const Sample& x : cur[c]->samples)
        if (x.p.allFinite()) {
          p.push_back(x.p);
          r.push_back(cur[c]->sample_radius(x));
        }
      cur_lines[c] = detail::make_polyline(std::move(p), std::move(r), static_cast<int>(cur[c]->brush));
    }
    detail::StrokePrior prior(cur.size());
    for (const StrokeCorrespondence& c : match.strokes)
      if (c.current >= 0 && c.current < static_cast<int>(cur.size()) && c.source >= 0 &&
          c.source < static_cast<int>(s.src_strokes.size()) && c.score > 0)  // no score (or NaN): absent, 0
        prior[static_cast<std::size_t>(c.current)].push_back({c.source, c.score});
    for (auto& row : prior) {
      // Sorted by source stroke, one entry each (the best score).
      std::sort(row.begin(), row.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first < b.first : a.second > b.second;
      });
      row.erase(std::unique(row.begin(), row.end(), [](const auto& a, const auto& b) { return a.first == b.first; }), row.end());
    }
    detail::StrokeRegistrationOptions so;
    so.inlier_radius = ro.inlier_radius;
    so.residual_factor = ro.residual_factor;
    so.direction_weight = ro.direction_weight;
    so.extent_weight = ro.extent_weight;
    so.prior_weight = ro.prior_weight;
    so.min_inliers = ro.min_inliers;
    so.max_overlap = ro.max_overlap;
    so.tail_ratio = ro.tail_ratio;
    so.end_to_end_share = ro.end_to_end_share;
    so.crossing_current = ro.crossing_current;
    so.crossing_source = ro.crossing_source;
    s.timings.matching += ms_since(tm);
    bool warm = solved || forward_warm;
    // Cold (from the pre-alignment): the weights are lowered one level per
    // round, each round's pairs pinning the next (coarse to fine: look-alike
    // strokes are told apart once the rest is registered); warm: the state is
    // registered already.
    int level = warm ? -1 : 0;
    if (!warm) s.cold_strokes = cur.size();
    int max_rounds = warm ? ro.rounds : final_level + ro.rounds;
    std::vector<std::pair<int, int>> last;  // the (current, source) pairs of the last solve
    std::vector<double> radii;
    for (const detail::Polyline& c : cur_lines)
      for (double r : c.radius) radii.push_back(r);
    double median_radius = 0;
    if (!radii.empty()) {
      std::nth_element(radii.begin(), radii.begin() + static_cast<long>(radii.size() / 2), radii.end());
      median_radius = radii[radii.size() / 2];
    }
    std::vector<Vec3> paired_at;  // the deformed source points the last pairs were found on
    // A fresh registration (cold, or restarted) that leaves more than a
    // quarter of F(k)'s strokes unpaired is redone from the next alignment
    // hypotheses (Registration::starts); of those runs, the fine ones (the
    // radii, not the residual, set their inlier distance) first, then the most
    // strokes paired, then the least residual; the best is run again when it
    // was not the last (runs are deterministic).
    bool fresh = !warm;
    struct Outcome {
      Eigen::Affine3d T;
      bool fine;
      int paired;
      double residual;
    };
    std::vector<Outcome> outcomes;
    bool rerun_best = false;
    // A fresh, annealed registration from T (the pairs of the run before it
    // are forgotten: a run compares its pairs only from its second round on).
    auto start_from = [&](const Eigen::Affine3d& T) {
      align = T;
      s.forward.set_similarity(align);
      warm = false;
      level = 0;
      max_rounds = final_level + ro.rounds;
      s.cold_strokes = cur.size();
      last.clear();
    };
    auto next_start = [&]() -> const Eigen::Affine3d* {
      for (const Eigen::Affine3d& T : ranked) {
        bool tried = false;
        for (const Outcome& o : outcomes) tried = tried || affine_equal(o.T, T);
        if (!tried) return &T;
      }
      return nullptr;
    };
    for (;;) {  // one registration run per alignment start (the loop's body is not indented again)
    for (int round = 0; round <= max_rounds; ++round) {
      tm = Clock::now();
      make_source_lines();
      const bool fine = level < 0 || level >= final_level;
      if (level < 0 && round > 0) {
        // Warm: the last solve barely moved the source strokes, the pairs stand.
        double moved = 0;
        std::size_t k = 0;
        for (const detail::Polyline& l : src_lines)
          for (const Vec3& q : l.p) moved = std::max(moved, (q - paired_at[k++]).norm());
        if (moved < ro.settled * median_radius) {
          s.timings.matching += ms_since(tm);
          break;
        }
      }
      // While coarse, the tolerance follows the worse-registered parts (the
      // registration error varies over the shape), then the median.
      const bool coarse_level = level >= 0 && level < final_level;
      const detail::PolylineIndex src_index(src_lines);
      const double residual =
          detail::registration_residual(src_lines, src_index, cur_lines, coarse_level ? ro.coarse_quantile : 0.5);
      std::vector<detail::StrokePairing> next =
          detail::register_strokes(src_lines, src_index, cur_lines, prior, residual, so);
      // The warm state was registered on fewer strokes: register afresh when
      // it is now worse than a plain similarity fitted to them all, or still
      // coarse while the strokes have grown by half since the last time, or
      // (not yet settled) the strokes have doubled since the last time.
      const bool coarse_now = ro.residual_factor * residual > ro.inlier_radius * median_radius;
      if (level < 0 && round == 0 && !align_hypotheses.empty() && residual > ro.settled * median_radius &&
          ((coarse_now && static_cast<double>(cur.size()) >= 1.5 * static_cast<double>(s.cold_strokes)) ||
           (ro.restart_growth > 0 && static_cast<double>(cur.size()) >= ro.restart_growth * static_cast<double>(s.cold_strokes)) ||
           s.alignment_residual(align_hypotheses.front(), cur) < ro.restart_ratio * residual)) {
        verify_alignment();
        fresh = true;
        start_from(align);
        round = -1;
        s.timings.matching += ms_since(tm);
        continue;
      }
      std::vector<std::pair<int, int>> key;
      for (const detail::StrokePairing& p : next) key.push_back({p.current, p.source});
      s.timings.matching += ms_since(tm);
      if (round == max_rounds || (fine && round > 0 && key == last)) break;  // the last solve used `pairs`
      pairs = std::move(next);
      last = key;
      paired_at.clear();
      for (const detail::Polyline& l : src_lines) paired_at.insert(paired_at.end(), l.p.begin(), l.p.end());
      // Fitness targets: each pair's covered part of the source stroke mapped
      // by arc length onto the current stroke.
      tm = Clock::now();
      std::vector<PointTarget> fit;
      std::vector<char> has(s.src_pts.size(), 0);
      std::vector<char> matched(s.src_strokes.size(), 0);
      // Coarse: the residual tolerance exceeds the inlier radius of most strokes.
      const bool coarse = ro.residual_factor * residual > ro.inlier_radius * median_radius;
      for (const detail::StrokePairing& p : pairs) {
        const std::size_t j = static_cast<std::size_t>(p.source);
        matched[j] = 1;
        if (coarse && p.margin < ro.ambiguity_margin) continue;
        if (level >= 0 && level < final_level && own_shape && p.cosine < ro.partial_pair_cosine) {
          const double c_len = cur_lines[static_cast<std::size_t>(p.current)].length();
          const bool partial = p.u0 > 0 || p.u1 < src_lines[j].length() || std::min(p.c_at_u0, p.c_at_u1) > 0 ||
                               std::max(p.c_at_u0, p.c_at_u1) < c_len;
          if (partial) continue;
        }
        const detail::Polyline& L = src_lines[j];
        for (std::size_t k = 0; k < L.p.size(); ++k) {
          const int pi = src_line_point[j][k];
          if (has[static_cast<std::size_t>(pi)] || L.s[k] < p.u0 || L.s[k] > p.u1) continue;
          fit.push_back({pi, detail::pairing_target(p, cur_lines[static_cast<std::size_t>(p.current)], L.s[k], L.p[k])});
          has[static_cast<std::size_t>(pi)] = 1;
        }
      }
      forward_solve(std::move(fit), std::move(has), matched, warm, level);
      warm = true;
      if (level >= 0 && level < final_level) ++level;
      s.timings.forward += ms_since(tm);
    }
    if (!fresh || rerun_best || ro.starts <= 1) break;
    {
      std::vector<char> is_paired(cur.size(), 0);
      for (const detail::StrokePairing& p : pairs) is_paired[static_cast<std::size_t>(p.current)] = 1;
      const int paired = static_cast<int>(std::count(is_paired.begin(), is_paired.end(), 1));
      make_source_lines();
      const double residual = detail::registration_residual(src_lines, detail::PolylineIndex(src_lines), cur_lines, 0.5);
      outcomes.push_back({align, ro.residual_factor * residual <= ro.inlier_radius * median_radius, paired, residual});
      const Eigen::Affine3d* next = next_start();
      if (4 * (static_cast<int>(cur.size()) - paired) > static_cast<int>(cur.size()) &&
          static_cast<int>(outcomes.size()) < ro.starts && next) {
        start_from(*next);
        continue;
      }
    }
    if (outcomes.size() < 2) break;
    auto key = [](const Outcome& o) { return std::make_tuple(o.fine, o.fine ? o.paired : 0, -o.residual); };
    std::size_t b = 0;
    for (std::size_t i = 1; i < outcomes.size(); ++i)
      if (key(outcomes[i]) > key(outcomes[b])) b = i;
    if (b + 1 == outcomes.size()) break;
    rerun_best = true;
    start_from(outcomes[b].T);
    }  // the alignment starts
    // The stroke correspondences are the pairs; per current stroke the one
    // explaining most of it first (ties: lower cost, then source position).
    std::stable_sort(pairs.begin(), pairs.end(), [](const detail::StrokePairing& a, const detail::StrokePairing& b) {
      return std::tie(a.current, b.inliers, a.cost, a.source) < std::tie(b.current, a.inliers, b.cost, b.source);
    });
    h.matches.clear();
    std::fill(src_matched.begin(), src_matched.end(), 0);
    for (const detail::StrokePairing& p : pairs) {
      const StrokeMatch m{cur[static_cast<std::size_t>(p.current)]->id, s.src_strokes[static_cast<std::size_t>(p.source)]->id,
                          std::clamp(std::exp(-p.cost), 0.0, 1.0)};
      s.pairs.push_back(m);
      if (h.matches.empty() || h.matches.back().stroke != m.stroke) h.matches.push_back(m);
    }
  } else {
    std::vector<const StrokeCorrespondence*> v;
    for (const StrokeCorrespondence& c : match.strokes) v.push_back(&c);
    std::stable_sort(v.begin(), v.end(), [](const StrokeCorrespondence* a, const StrokeCorrespondence* b) {
      return std::make_pair(a->current, !a->primary) < std::make_pair(b->current, !b->primary);
    });
    for (const StrokeCorrespondence* c : v) s.pairs.push_back({c->current_id, c->source_id, c->score});
  }

  // 6. Output.
  t = Clock::now();
  double phi_mean = 0;
  const std::vector<double>& phi = s.forward.confidences();
  for (std::size_t c = 0; c < handle_count && c < phi.size(); ++c) phi_mean += phi[c];
  if (handle_count > 0) phi_mean /= static_cast<double>(handle_count);
  PointIndex handle_index;
  {
    std::vector<Vec3> hp;
    for (const PointTarget& f : fit_used) hp.push_back(f.target);
    handle_index.build(std::move(hp));
  }
  const double L = s.scene_length * align_scale;
  const bool project = solved && tsurf;

  // Per source stroke, the samples a hint may hold: [first, last) of its samples.
  std::vector<std::pair<int, int>> part(s.src_strokes.size());
  for (std::size_t j = 0; j < s.src_strokes.size(); ++j) part[j] = {0, static_cast<int>(s.src_strokes[j]->samples.size())};

  // Current strokes by brush: points and the polyline distance to them.
  std::array<std::vector<Vec3>, kBrushTypeCount> cp;
  std::array<std::vector<std::pair<int, int>>, kBrushTypeCount> cref;  // (current stroke, sample)
  for (std::size_t c = 0; c < cur.size(); ++c) {
    const int b = static_cast<int>(cur[c]->brush);
    if (b < 0 || b >= kBrushTypeCount) continue;
    for (std::size_t i = 0; i < cur[c]->samples.size(); ++i)
      if (cur[c]->samples[i].p.allFinite()) {
        cp[static_cast<std::size_t>(b)].push_back(cur[c]->samples[i].p);
        cref[static_cast<std::size_t>(b)].push_back({static_cast<int>(c), static_cast<int>(i)});
      }
  }
  std::array<PointIndex, kBrushTypeCount> cidx;
  for (int b = 0; b < kBrushTypeCount; ++b) cidx[static_cast<std::size_t>(b)].build(cp[static_cast<std::size_t>(b)]);
  // Distance from q to the current polyline through the nearest sample.
  auto polyline_distance = [&](int b, const Vec3& q, double* radius) {
    double d = std::numeric_limits<double>::infinity();
    const int k = cidx[static_cast<std::size_t>(b)].nearest_one(q, &d);
    if (k < 0) return d;
    const auto [c, i] = cref[static_cast<std::size_t>(b)][static_cast<std::size_t>(k)];
    const std::vector<Sample>& sm = cur[static_cast<std::size_t>(c)]->samples;
    *radius = cur[static_cast<std::size_t>(c)]->sample_radius(sm[static_cast<std::size_t>(i)]);
    for (int o : {i - 1, i + 1}) {
      if (o < 0 || o >= static_cast<int>(sm.size()) || !sm[static_cast<std::size_t>(o)].p.allFinite()) continue;
      d = std::min(d, detail::closest_on_segment(sm[static_cast<std::size_t>(i)].p, sm[static_cast<std::size_t>(o)].p, q).distance);
    }
    return d;
  };
  // Per source sample: its deformed position and radius.
  auto deformed = [&](int pi, double r0, double* r) {
    double rs = solved ? std::cbrt(std::abs(s.forward.point_jacobian(pi).determinant())) : manip_scale;
    if (!(std::isfinite(rs) && rs > 0)) rs = align_scale;
    *r = r0 * rs;
    return solved ? s.forward.deformed_point(pi) : Vec3(manip * s.src_pts[static_cast<std::size_t>(pi)]);
  };

  if (registration) {
    // A source stroke is re-brushed where F(k)'s strokes cover it: the parts
    // its pairs cover, or all of it when most of it lies on F(k)'s strokes of
    // its brush (whatever the pairs say: two source strokes on one path).
    std::vector<std::vector<const detail::StrokePairing*>> pairs_of(s.src_strokes.size());
    for (const detail::StrokePairing& p : pairs) pairs_of[static_cast<std::size_t>(p.source)].push_back(&p);
    if (src_lines.size() != s.src_strokes.size()) make_source_lines();
    for (std::size_t j = 0; j < s.src_strokes.size(); ++j) {
      const Stroke& src = *s.src_strokes[j];
      const int b = static_cast<int>(src.brush);
      const int n = static_cast<int>(src.samples.size());
      std::vector<char> covered(static_cast<std::size_t>(n), 0);
      int valid = 0, near = 0;
      for (int i = 0; i < n; ++i) {
        const int pi = s.src_point[j][static_cast<std::size_t>(i)];
        if (pi < 0) continue;
        ++valid;
        double r_src = 0, r_cur = 0;
        const Vec3 q = deformed(pi, src.sample_radius(src.samples[static_cast<std::size_t>(i)]), &r_src);
        if (b >= 0 && b < kBrushTypeCount) near += polyline_distance(b, q, &r_cur) <= ro.inlier_radius * std::max(r_src, r_cur);
      }
      if (valid == 0) continue;
      if (near >= ro.covered_fraction * valid) {
        src_matched[j] = 1;
        continue;
      }
      if (pairs_of[j].empty()) continue;
      // The parts the pairs cover (arc lengths along the deformed stroke, as paired).
      const detail::Polyline& line = src_lines[j];
      int k = 0;
      for (int i = 0; i < n; ++i) {
        if (s.src_point[j][static_cast<std::size_t>(i)] < 0) continue;
        const double u = line.s[static_cast<std::size_t>(k++)];
        for (const detail::StrokePairing* p : pairs_of[j]) {
          const double margin = ro.inlier_radius * line.radius[0];
          if (u >= p->u0 - margin && u <= p->u1 + margin) covered[static_cast<std::size_t>(i)] = 1;
        }
      }
      // The longest uncovered run of valid samples.
      int best0 = 0, best1 = 0;
      double best_len = -1;
      for (int i = 0; i < n;) {
        if (covered[static_cast<std::size_t>(i)] || s.src_point[j][static_cast<std::size_t>(i)] < 0) {
          ++i;
          continue;
        }
        int e = i;
        while (e < n && !covered[static_cast<std::size_t>(e)]) ++e;
        double len = 0;
        for (int a = i + 1; a < e; ++a) len += (src.samples[static_cast<std::size_t>(a)].p - src.samples[static_cast<std::size_t>(a - 1)].p).norm();
        if (len > best_len) best0 = i, best1 = e, best_len = len;
        i = e;
      }
      double total = 0;
      for (int a = 1; a < n; ++a) total += (src.samples[static_cast<std::size_t>(a)].p - src.samples[static_cast<std::size_t>(a - 1)].p).norm();
      if (best_len >= 0 && best_len >= ro.min_hint_part * total && best_len >= 2.0 * src.radius && best1 - best0 >= 2) {
        part[j] = {best0, best1};  // a hint for the part still missing
        // The source stroke gets a hint: report it unmatched (the hints file's rule).
        const StrokeId id = src.id;
        h.matches.erase(std::remove_if(h.matches.begin(), h.matches.end(), [id](const StrokeMatch& m) { return m.source == id; }),
                        h.matches.end());
      } else {
        src_matched[j] = 1;
      }
    }
  } else if (s.opt.coverage_fraction > 0) {
    // A source stroke counts as re-brushed only when F(k)'s strokes of its brush
    // cover it where the deformation puts it: the matcher's correspondences
    // include secondary ones (one current stroke re-brushing two source
    // strokes), and jittery strokes scatter their best matches over the
    // parallel strokes of a cluster; without this check those never re-brushed
    // neighbours would get no hint at all.
    for (std::size_t j = 0; j < s.src_strokes.size(); ++j) {
      if (!src_matched[j]) continue;
      const Stroke& src = *s.src_strokes[j];
      const int b = static_cast<int>(src.brush);
      if (b < 0 || b >= kBrushTypeCount) continue;
      int n = 0, near = 0;
      for (std::size_t i = 0; i < src.samples.size(); ++i) {
        const int pi = s.src_point[j][i];
        if (pi < 0) continue;
        double r_src = 0, r_cur = 0;
        const Vec3 q = deformed(pi, src.sample_radius(src.samples[i]), &r_src);
        const double d = polyline_distance(b, q, &r_cur);
        ++n;
        near += d <= s.opt.coverage_radius * std::max(r_src, r_cur);
      }
      if (n > 0 && near < s.opt.coverage_fraction * n) {
        src_matched[j] = 0;  // hinted, so no longer reported as matched either
        const StrokeId id = src.id;
        h.matches.erase(std::remove_if(h.matches.begin(), h.matches.end(),
                                       [id](const StrokeMatch& m) { return m.source == id; }),
                        h.matches.end());
      }
    }
  }

  // Analogous change (Registration::analogous_change). A stroke's base is
  // where the deformation alone puts it: a surface stroke deformed; a
  // freeform stroke (a limb pulled from its root) carried by the
  // deformation's local affine map at its root, so its own bend and growth are
  // the change (the graph, smooth over the shape, would spread one limb's
  // swing to its neighbours in world space). Per hinted source stroke j, the
  // offset to add to each deformed sample i (t its normalised arc length along
  // the base): F * Lambda * (F^T (base_i - deformed_i) + mean(t)), F the
  // base's frame, Lambda the per-row shrink, mean the analogous pairs'
  // change as coefficients of 1, t, t^2.
  struct Analogous {
    Mat3 F = Mat3::Zero(), mean = Mat3::Zero();
    Vec3 shrink = Vec3::Zero();
    std::vector<double> t;
    std::vector<Vec3> base;  // per sample (freeform: the root-carried position)
  };
  std::vector<Analogous> analogous(s.src_strokes.size());
  std::vector<char> has_change(s.src_strokes.size(), 0);
  if (registration && solved && ro.analogous_change && ro.analogous_ratio > 1 && !pairs.empty()) {
    if (src_lines.size() != s.src_strokes.size()) make_source_lines();  // current: made after the last solve
    // The base polyline of source stroke j and, per polyline point, its sample.
    auto base_line = [&](std::size_t j, std::vector<int>* sample_of) {
      const Stroke& st = *s.src_strokes[j];
      if (st.mode != StrokeMode::Freeform) {
        if (sample_of) {
          sample_of->clear();
          for (std::size_t i = 0; i < st.samples.size(); ++i)
            if (s.src_point[j][i] >= 0) sample_of->push_back(static_cast<int>(i));
        }
        return src_lines[j];
      }
      std::vector<Vec3> p;
      std::vector<double> r;
      int root = -1;
      Mat3 J = Mat3::Identity();
      Vec3 d0 = Vec3::Zero();
      if (sample_of) sample_of->clear();
      for (std::size_t i = 0; i < st.samples.size(); ++i) {
        const int pi = s.src_point[j][i];
        if (pi < 0) continue;
        if (root < 0) {
          root = pi;
          J = s.forward.point_jacobian(pi);
          d0 = s.forward.deformed_point(pi);
          if (!(J.allFinite() && d0.allFinite())) return detail::Polyline{};
        }
        p.push_back(d0 + J * (s.src_pts[static_cast<std::size_t>(pi)] - s.src_pts[static_cast<std::size_t>(root)]));
        r.push_back(st.sample_radius(st.samples[i]) * align_scale);
        if (sample_of) sample_of->push_back(static_cast<int>(i));
      }
      return detail::make_polyline(std::move(p), std::move(r), static_cast<int>(st.brush));
    };
    // The frame of a base polyline: its chord; the direction from the centre
    // of F(k-1)'s deformed strokes to it, made orthogonal to the chord (the
    // same for strokes set around a body, as a limb's own normal is not when
    // the limb points out of the surface), or when that runs along the chord
    // the strokes' axis of least spread; across. `lateral` false when neither
    // is well off the chord.
    Vec3 centre = Vec3::Zero();
    std::size_t count = 0;
    for (const detail::Polyline& l : src_lines)
      for (const Vec3& q : l.p) centre += q, ++count;
    centre /= static_cast<double>(std::max<std::size_t>(count, 1));
    // The strokes' axis of least spread, when it is one (a ring of limbs: the
    // ring's axis): the reference for strokes pointing away from the centre.
    Vec3 axis = Vec3::Zero();
    {
      Mat3 C = Mat3::Zero();
      for (const detail::Polyline& l : src_lines)
        for (const Vec3& q : l.p) C += (q - centre) * (q - centre).transpose();
      const Eigen::SelfAdjointEigenSolver<Mat3> es(C);
      if (es.info() == Eigen::Success && es.eigenvalues()(0) < 0.5 * es.eigenvalues()(1)) axis = es.eigenvectors().col(0);
    }
    auto frame_of = [&](const detail::Polyline& l, bool* lateral) {
      Mat3 F = Mat3::Zero();
      *lateral = false;
      if (l.p.size() < 2 || !(l.length() > 0)) return F;
      Vec3 T = l.p.back() - l.p.front();
      if (!(T.allFinite() && T.norm() > 0)) return F;
      T.normalize();
      Vec3 n = Vec3::Zero();
      for (const Vec3& q : l.p) n += q;
      n = n / static_cast<double>(l.p.size()) - centre;
      F.col(0) = T;
      for (const Vec3& m : {n, axis}) {
        const Vec3 mt = m - m.dot(T) * T;
        if (m.norm() > 0 && mt.norm() >= 0.5 * m.norm()) {
          F.col(1) = mt.normalized();
          F.col(2) = T.cross(F.col(1));
          *lateral = true;
          break;
        }
      }
      return F;
    };
    auto mean_radius = [](const detail::Polyline& l) {
      double r = 0;
      for (double x : l.radius) r += x;
      return l.radius.empty() ? 0.0 : r / static_cast<double>(l.radius.size());
    };
    constexpr int kGrid = 16;
    // Least squares onto 1, t, t^2 over the grid: coef = P * values.
    Eigen::Matrix<double, kGrid, 3> V;
    for (int k = 0; k < kGrid; ++k) {
      const double tk = static_cast<double>(k) / (kGrid - 1);
      V(k, 0) = 1, V(k, 1) = tk, V(k, 2) = tk * tk;
    }
    const Eigen::Matrix<double, 3, kGrid> P = (V.transpose() * V).inverse() * V.transpose();
    struct Change {
      std::size_t source;
      double length, radius;
      bool lateral;
      Mat3 coef;  // rows: along the chord, the normal, across; columns: 1, t, t^2
      bool anchored;  // a freeform stroke re-brushed from where its root is
    };
    std::vector<Change> seen;
    std::vector<double> jitter_energy;
    std::vector<int> pairs_of_current(cur.size(), 0), pairs_of_source(s.src_strokes.size(), 0);
    for (const detail::StrokePairing& p : pairs)
      ++pairs_of_current[static_cast<std::size_t>(p.current)], ++pairs_of_source[static_cast<std::size_t>(p.source)];
    for (const detail::StrokePairing& p : pairs) {
      const std::size_t j = static_cast<std::size_t>(p.source);
      const detail::Polyline& lc = cur_lines[static_cast<std::size_t>(p.current)];
      // Wholly re-brushed (no hint left for a part of it), one to one (no split or merge).
      if (pairs_of_current[static_cast<std::size_t>(p.current)] != 1 || pairs_of_source[j] != 1 || !src_matched[j] ||
          lc.p.size() < 2 || !(lc.length() > 0))
        continue;
      const detail::Polyline ls = base_line(j, nullptr);
      bool lateral = false;
      const Mat3 F = frame_of(ls, &lateral);
      if (F.col(0).squaredNorm() == 0) continue;
      const bool reversed = p.c_at_u0 > p.c_at_u1;
      Eigen::Matrix<double, kGrid, 3> r;
      for (int k = 0; k < kGrid; ++k) {
        const double tk = static_cast<double>(k) / (kGrid - 1);
        const Vec3 d = detail::point_at(lc, (reversed ? 1 - tk : tk) * lc.length()) - detail::point_at(ls, tk * ls.length());
        r.row(k) = (F.transpose() * d).transpose();
      }
      const double rr = mean_radius(ls);
      const Change c{j, ls.length(), rr, lateral, (P * r).transpose(),
                     s.src_strokes[j]->mode == StrokeMode::Freeform && r.row(0).norm() <= 0.25 * rr};
      if (c.coef.allFinite() && c.radius > 0) {
        seen.push_back(c);
        jitter_energy.push_back((r - V * c.coef.transpose()).squaredNorm());
      }
    }
    const double scale = std::log(ro.analogous_ratio);
    // Jitter: what the quadratic leaves of a pair's change gives the noise
    // variance per component and grid point (median over the pairs; 3
    // components of kGrid - 3 residual degrees of freedom each); a fitted
    // curve holds 3 of them: its expected noise energy per component.
    double jitter = 0;
    if (!jitter_energy.empty()) {
      std::vector<double> e = jitter_energy;
      std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2), e.end());
      const double sigma2 = e[e.size() / 2] / (3.0 * (kGrid - 3));
      jitter = 3.0 * sigma2;
    }
    for (std::size_t j = 0; j < s.src_strokes.size() && !seen.empty(); ++j) {
      if (src_matched[j] || part[j].first != 0 || part[j].second != static_cast<int>(s.src_strokes[j]->samples.size()))
        continue;  // a hint for a part: its stroke was re-brushed otherwise
      std::vector<int> sample_of;
      const detail::Polyline l = base_line(j, &sample_of);
      Analogous& a = analogous[j];
      bool lateral = false;
      a.F = frame_of(l, &lateral);
      if (a.F.col(0).squaredNorm() == 0) continue;
      const double radius = mean_radius(l);
      const Stroke& st = *s.src_strokes[j];
      // Two groups of rows: along the chord (every pair), and the normal and
      // across (the pairs whose frame has them, when this stroke's has them).
      for (int g = 0; g < 2; ++g) {
        if (g == 1 && !lateral) break;
        Mat3 rows = Mat3::Zero();  // selects the group's rows
        if (g == 0) rows(0, 0) = 1;
        else rows(1, 1) = rows(2, 2) = 1;
        const int nr = g == 0 ? 1 : 2;
        double W = 0;
        Mat3 mean = Mat3::Zero();
        std::vector<std::pair<double, const Change*>> used;
        for (const Change& c : seen) {
          const Stroke& o = *s.src_strokes[c.source];
          if (o.brush != st.brush || o.mode != st.mode || (g == 1 && !c.lateral)) continue;
          const double x = std::log(l.length() / c.length) / scale, y = std::log(radius / c.radius) / scale;
          const double w = std::exp(-x * x - y * y);
          if (!(w > 1e-3)) continue;
          W += w;
          mean += w * (rows * c.coef);
          used.push_back({w, &c});
        }
        if (!(W > 0)) continue;
        mean /= W;
        double w2 = 0;
        for (const auto& u : used) w2 += u.first * u.first;
        const double n_eff = W * W / w2;
        // Agreement: the weighted spread of the pairs' change curves about the mean one.
        const Eigen::Matrix<double, kGrid, 3> mc = V * mean.transpose();
        const double m2 = mc.squaredNorm();
        double spread = 0;
        for (const auto& [w, c] : used) spread += w * (V * (rows * c->coef).transpose() - mc).squaredNorm();
        spread /= W;
        bool anchored = true;
        for (const auto& u : used) anchored = anchored && u.second->anchored;
        if (!(m2 > 0) || (n_eff < ro.analogous_min_pairs && !anchored)) continue;
        // The mean change stands out of the pairs' spread and their jitter
        // (its own variance is their sum / n_eff).
        const double noise = (spread + static_cast<double>(nr) * jitter) / n_eff;
        const double shrink = W / (W + ro.analogous_prior) * std::max(0.0, 1.0 - ro.analogous_significance * noise / m2);
        a.mean += mean;
        if (g == 0) a.shrink[0] = shrink;
        else a.shrink[1] = a.shrink[2] = shrink;
      }
      if (a.shrink.isZero() || !a.mean.allFinite()) continue;
      a.t.assign(st.samples.size(), 0.0);
      a.base.assign(st.samples.size(), Vec3::Zero());
      for (std::size_t k = 0; k < sample_of.size(); ++k) {
        a.t[static_cast<std::size_t>(sample_of[k])] = l.s[k] / l.length();
        a.base[static_cast<std::size_t>(sample_of[k])] = l.p[k];
      }
      has_change[j] = 1;
    }
  }

  for (std::size_t j = 0; j < s.src_strokes.size(); ++j) {
    if (src_matched[j]) continue;
    const Stroke& src = *s.src_strokes[j];
    StrokeHint hint;
    hint.source = src.id;
    hint.brush = src.brush;
    hint.mode = src.mode;
    hint.strength = src.strength;
    std::vector<Sample> out;
    std::vector<int> out_point;  // the source point of each output sample
    Vec3 centroid = Vec3::Zero();
    double radius_scale_sum = 0;
    int n = 0;
    for (std::size_t i = static_cast<std::size_t>(part[j].first); i < static_cast<std::size_t>(part[j].second); ++i) {
      const int pi = s.src_point[j][i];
      if (pi < 0) continue;
      Sample o = src.samples[i];
      o.frame = target.index;
      o.has_normal = o.has_pressure = o.has_radius = true;
      if (solved) {
        o.p = s.forward.deformed_point(pi);
        if (has_change[j]) {
          const Analogous& a = analogous[j];
          const double u = a.t[i];
          const Vec3 rel = src.mode == StrokeMode::Freeform ? Vec3(a.F.transpose() * (a.base[i] - o.p)) : Vec3::Zero();
          o.p += a.F * a.shrink.cwiseProduct(rel + a.mean * Vec3(1, u, u * u)).eval();
        }
        const Mat3 J = s.forward.point_jacobian(pi);
        const double rs = std::cbrt(std::abs(J.determinant()));
        o.radius = src.samples[i].radius * (std::isfinite(rs) && rs > 0 ? rs : align_scale);
        const Vec3 nn = J.inverse().transpose() * src.samples[i].n;
        o.n = nn.allFinite() && nn.norm() > 0 ? Vec3(nn.normalized()) : src.samples[i].n;
        radius_scale_sum += o.radius / std::max(src.samples[i].radius, std::numeric_limits<double>::min());
      } else {
        o.p = manip * s.src_pts[static_cast<std::size_t>(pi)];
        const Vec3 nn = manip_normals * src.samples[i].n;
        o.n = nn.norm() > 0 ? Vec3(nn.normalized()) : src.samples[i].n;
        o.radius = src.samples[i].radius * manip_scale;
        radius_scale_sum += manip_scale;
      }
      centroid += o.p;
      ++n;
      out.push_back(o);
      out_point.push_back(pi);
    }
    if (out.empty()) continue;
    centroid /= n;
    hint.radius = src.radius * radius_scale_sum / n;
    if (project) {
      // Snap to F(k)'s surface only what the deformation brought near it: a
      // surface far away (F(k) not shaped yet) would only pull hints astray.
      if (src.mode == StrokeMode::Surface) {
        // Each sample's triangle of the previous update (it moved little) or
        // the previous sample's bounds the search.
        int tri = -1;
        for (std::size_t k = 0; k < out.size(); ++k) {
          Sample& o = out[k];
          int& last = s.tgt_tri[static_cast<std::size_t>(out_point[k])];
          const SurfacePoint sp = tsurf->closest(o.p, last >= 0 ? last : tri);
          tri = last = sp.triangle;
          if (sp.triangle < 0 || sp.distance > 2.0 * o.radius) continue;
          o.p = sp.point;
          o.n = sp.normal;
        }
      } else {
        // Freeform: the stroke starts on the surface; the rest keeps its shape.
        const SurfacePoint sp = tsurf->closest(out[0].p);
        if (sp.triangle >= 0 && sp.distance <= 2.0 * out[0].radius) {
          const Vec3 shift = sp.point - out[0].p;
          for (Sample& o : out) o.p += shift;
          out[0].n = sp.normal;
        }
      }
    }
    // Confidence: how well the handles were fitted, fading with the distance
    // to the nearest handle relative to the scene's size.
    if (handle_count > 0) {
      double d = 0;
      handle_index.nearest_one(centroid, &d);
      hint.confidence = std::clamp(phi_mean * std::exp(-(d / L) * (d / L)), 0.0, 1.0);
    } else {
      hint.confidence = own_shape ? 0.5 : 0.25;
    }
    hint.samples = std::move(out);
    h.hints.push_back(std::move(hint));
  }
  s.timings.output = ms_since(t);
  s.timings.total = ms_since(t_start);
  h.elapsed_ms = s.timings.total;
  return h;
}

}  // namespace autosculpt
