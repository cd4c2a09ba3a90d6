#include "predict/stroke_registration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "autosculpt/core/point_index.h"

namespace autosculpt::detail {

Polyline make_polyline(std::vector<Vec3> points, std::vector<double> radius, int brush) {
  Polyline l;
  l.p = std::move(points);
  l.radius = std::move(radius);
  l.radius.resize(l.p.size(), 0.0);
  l.brush = brush;
  l.s.assign(l.p.size(), 0.0);
  for (std::size_t i = 1; i < l.p.size(); ++i) l.s[i] = l.s[i - 1] + (l.p[i] - l.p[i - 1]).norm();
  return l;
}

SegmentPoint closest_on_segment(const Vec3& a, const Vec3& b, const Vec3& q) {
  const Vec3 e = b - a;
  const double e2 = e.squaredNorm();
  SegmentPoint sp;
  sp.t = e2 > 0 ? std::clamp((q - a).dot(e) / e2, 0.0, 1.0) : 0.0;
  sp.distance = (a + sp.t * e - q).norm();
  return sp;
}

PolylineProjection project(const Polyline& line, const Vec3& q) {
  PolylineProjection best;
  best.distance = (line.p[0] - q).norm();
  best.s = 0;
  for (std::size_t i = 1; i < line.p.size(); ++i) {
    const SegmentPoint sp = closest_on_segment(line.p[i - 1], line.p[i], q);
    if (sp.distance < best.distance) {
      best.distance = sp.distance;
      best.s = line.s[i - 1] + sp.t * (line.s[i] - line.s[i - 1]);
    }
  }
  return best;
}

Vec3 point_at(const Polyline& line, double s) {
  if (line.p.size() == 1 || s <= 0) return line.p.front();
  if (s >= line.s.back()) return line.p.back();
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(line.s.begin(), line.s.end(), s) - line.s.begin());
  const double len = line.s[k] - line.s[k - 1];
  const double t = len > 0 ? (s - line.s[k - 1]) / len : 0.0;
  return line.p[k - 1] + t * (line.p[k] - line.p[k - 1]);
}

PolylineIndex::PolylineIndex(const std::vector<Polyline>& lines) {
  std::map<int, std::vector<Vec3>> pts;
  for (std::size_t j = 0; j < lines.size(); ++j)
    for (std::size_t k = 0; k < lines[j].p.size(); ++k) {
      pts[lines[j].brush].push_back(lines[j].p[k]);
      by_brush[lines[j].brush].ref.push_back({static_cast<int>(j), static_cast<int>(k)});
      if (k > 0) max_segment = std::max(max_segment, lines[j].s[k] - lines[j].s[k - 1]);
    }
  for (auto& [b, p] : pts) by_brush[b].index.build(std::move(p));
}

namespace {

double mean_radius(const Polyline& l) {
  double r = 0;
  for (double x : l.radius) r += x;
  return l.radius.empty() ? 0.0 : r / static_cast<double>(l.radius.size());
}


// Overlap of [a0, a1] and [b0, b1] relative to the shorter one (1 for two
// points at the same place, 0 when apart).
double overlap(double a0, double a1, double b0, double b1) {
  const double inter = std::min(a1, b1) - std::max(a0, b0);
  const double shorter = std::min(a1 - a0, b1 - b0);
  if (shorter <= 0) return inter >= 0 ? 1.0 : 0.0;
  return std::max(0.0, inter) / shorter;
}

}  // namespace

double prior_score(const StrokePrior& prior, int c, int j) {
  if (c < 0 || static_cast<std::size_t>(c) >= prior.size()) return 0.0;
  const auto& row = prior[static_cast<std::size_t>(c)];
  const auto it = std::lower_bound(row.begin(), row.end(), j, [](const std::pair<int, double>& e, int v) { return e.first < v; });
  return it != row.end() && it->first == j ? it->second : 0.0;
}

std::vector<StrokePairing> register_strokes(const std::vector<Polyline>& source, const PolylineIndex& sindex,
                                            const std::vector<Polyline>& current, const StrokePrior& prior,
                                            double residual, const StrokeRegistrationOptions& o) {
  std::vector<double> src_radius(source.size());
  for (std::size_t j = 0; j < source.size(); ++j) src_radius[j] = mean_radius(source[j]);
  const double res_tol = o.residual_factor * (std::isfinite(residual) ? std::max(0.0, residual) : 0.0);

  // A current sample's candidates are the source strokes of its brush with a
  // point within reach, each projected onto the two segments at its nearest
  // point (not the whole polyline).
  double max_src_radius = 0;
  for (double r : src_radius) max_src_radius = std::max(max_src_radius, r);
  const double max_seg = sindex.max_segment;
  struct Hit {
    int sample;
    double d2;  // (distance / tolerance)^2
    double s;   // source arc length
  };
  std::vector<std::vector<Hit>> hits(source.size());
  std::vector<int> touched;
  std::vector<long> seen(source.size(), -1);
  long stamp = -1;
  struct NearestOf {
    double d;
    int id;
  };
  std::vector<NearestOf> nearest_of(source.size(), {0.0, -1});
  std::vector<int> found, near_j;

  std::vector<StrokePairing> pairs;
  std::vector<std::pair<int, double>> in;  // (sample, source arc length) of the inliers
  for (std::size_t c = 0; c < current.size(); ++c) {
    const Polyline& C = current[c];
    const int n = static_cast<int>(C.p.size());
    if (n == 0) continue;
    double c_radius_max = 0;
    for (double r : C.radius) c_radius_max = std::max(c_radius_max, r);
    const int need = std::max(1, static_cast<int>(std::ceil(o.min_inliers * n - 1e-9)));
    for (int j : touched) hits[static_cast<std::size_t>(j)].clear();
    touched.clear();
    const auto bi = sindex.by_brush.find(C.brush);
    if (bi == sindex.by_brush.end()) continue;
    const PolylineIndex::Brush& B = bi->second;
    for (int i = 0; i < n; ++i) {
      const Vec3& q = C.p[static_cast<std::size_t>(i)];
      const double rq = C.radius[static_cast<std::size_t>(i)];
      const double reach = std::max(o.inlier_radius * std::max(rq, max_src_radius), res_tol) + 0.5 * max_seg;
      if (!(reach > 0) || !std::isfinite(reach)) continue;
      ++stamp;  // one per current sample: each source stroke once, at its nearest point
      // Each source stroke's nearest point within reach (ties: the lower index).
      B.index.within_unordered(q, reach, found);
      near_j.clear();
      for (int id : found) {
        const int j = B.ref[static_cast<std::size_t>(id)].first;
        const double d = (source[static_cast<std::size_t>(j)].p[static_cast<std::size_t>(B.ref[static_cast<std::size_t>(id)].second)] - q).norm();
        NearestOf& nj = nearest_of[static_cast<std::size_t>(j)];
        if (seen[static_cast<std::size_t>(j)] != stamp) {
          seen[static_cast<std::size_t>(j)] = stamp;
          nj = {d, id};
          near_j.push_back(j);
        } else if (d < nj.d || (d == nj.d && id < nj.id)) {
          nj = {d, id};
        }
      }
      for (int j : near_j) {
        const auto k = B.ref[static_cast<std::size_t>(nearest_of[static_cast<std::size_t>(j)].id)].second;
        const Polyline& J = source[static_cast<std::size_t>(j)];
        double best = nearest_of[static_cast<std::size_t>(j)].d, best_s = J.s[static_cast<std::size_t>(k)];
        for (int o2 : {k - 1, k}) {
          if (o2 < 0 || o2 + 1 >= static_cast<int>(J.p.size())) continue;
          const std::size_t a = static_cast<std::size_t>(o2);
          const SegmentPoint sp = closest_on_segment(J.p[a], J.p[a + 1], q);
          if (sp.distance < best) {
            best = sp.distance;
            best_s = J.s[a] + sp.t * (J.s[a + 1] - J.s[a]);
          }
        }
        const double tol = std::max(o.inlier_radius * std::max(rq, src_radius[static_cast<std::size_t>(j)]), res_tol);
        if (!(tol > 0) || !(best <= tol)) continue;
        if (hits[static_cast<std::size_t>(j)].empty()) touched.push_back(j);
        hits[static_cast<std::size_t>(j)].push_back({i, (best / tol) * (best / tol), best_s});
      }
    }
    std::sort(touched.begin(), touched.end());
    for (int jj : touched) {
      const std::size_t j = static_cast<std::size_t>(jj);
      const Polyline& J = source[j];
      const double tol_max = std::max(o.inlier_radius * std::max(c_radius_max, src_radius[j]), res_tol);
      in.clear();
      double cost_d = 0;
      for (const Hit& h : hits[j]) {
        cost_d += h.d2;
        in.push_back({h.sample, h.s});
      }
      const int k = static_cast<int>(in.size());
      if (k < need) continue;
      StrokePairing p;
      p.current = static_cast<int>(c);
      p.source = static_cast<int>(j);
      p.inliers = k;
      p.c_first = in.front().first;
      p.c_last = in.back().first;
      const double s_first = in.front().second, s_last = in.back().second;
      const double ca = C.s[static_cast<std::size_t>(p.c_first)], cb = C.s[static_cast<std::size_t>(p.c_last)];
      p.u0 = std::min(s_first, s_last);
      p.u1 = std::max(s_first, s_last);
      // An end of the source within the inlier distance of the part's end is
      // where that part ends (a whole stroke re-brushed maps end to end).
      const double tol_end = tol_max;
      if (p.u0 <= tol_end) p.u0 = 0;
      if (p.u1 >= J.length() - tol_end) p.u1 = J.length();
      // The current stroke's first inlier meets u0 unless it was brushed the other way.
      const bool first_at_u0 = s_first <= s_last;
      p.c_at_u0 = first_at_u0 ? ca : cb;
      p.c_at_u1 = first_at_u0 ? cb : ca;
      // Chords over the same part of both.
      const Vec3 cc = C.p[static_cast<std::size_t>(p.c_last)] - C.p[static_cast<std::size_t>(p.c_first)];
      const Vec3 cj = point_at(J, s_last) - point_at(J, s_first);
      const double rr = std::max(c_radius_max, src_radius[j]);
      p.along = p.u1 - p.u0 > 0.5 * rr && std::abs(cb - ca) > 0.5 * rr;
      double cosine = 1.0;
      if (cc.norm() > 0.5 * rr && cj.norm() > 0.5 * rr) cosine = std::abs(cc.dot(cj)) / (cc.norm() * cj.norm());
      const double share_c = static_cast<double>(k) / n;
      const double share_j = J.length() > 0 ? std::clamp((p.u1 - p.u0) / J.length(), 0.0, 1.0) : 1.0;
      const double pr = std::clamp(prior_score(prior, static_cast<int>(c), static_cast<int>(j)), 0.0, 1.0);
      p.share_current = share_c;
      p.share_source = share_j;
      p.cosine = cosine;
      // An end where both strokes run on beyond their inliers is one end of
      // one stroke re-brushed: the deformation still falls short there (a
      // bend not bent far enough) and the tails are where it will go. Mapping
      // only the inlier part would pin the source stroke to the part of the
      // current one it already reaches, a fixed point the loop never leaves.
      // A tail on one side only is a trimmed or extended re-brush: kept.
      {
        const double c_len = C.length(), j_len = J.length();
        const double c_tail0 = first_at_u0 ? ca : c_len - cb;  // current tail at the source's start side
        const double c_tail1 = first_at_u0 ? c_len - cb : ca;
        auto similar = [&](double a, double b) { return a <= o.tail_ratio * b && b <= o.tail_ratio * a; };
        // While the registration is coarse (the tolerance follows its residual,
        // not the radii) every sample is an inlier and the projection of one
        // stroke's ends onto the other says nothing: a pair explaining most of
        // both is mapped end to end.
        const bool coarse = res_tol > o.inlier_radius * rr;
        if (coarse && share_c >= o.end_to_end_share && share_j >= o.end_to_end_share) {
          p.u0 = 0;
          p.u1 = j_len;
          p.c_at_u0 = first_at_u0 ? 0.0 : c_len;
          p.c_at_u1 = first_at_u0 ? c_len : 0.0;
        }
        if (p.u0 > 0 && c_tail0 > 0.5 * rr && similar(p.u0, c_tail0)) {
          p.u0 = 0;
          p.c_at_u0 = first_at_u0 ? 0.0 : c_len;
        }
        if (p.u1 < j_len && c_tail1 > 0.5 * rr && similar(j_len - p.u1, c_tail1)) {
          p.u1 = j_len;
          p.c_at_u1 = first_at_u0 ? c_len : 0.0;
        }
        p.along = p.u1 - p.u0 > 0.5 * rr && std::abs(p.c_at_u1 - p.c_at_u0) > 0.5 * rr;
      }
      // Explaining little of the current stroke and touching little of the
      // source: the strokes cross or graze, one does not re-brush the other.
      if (share_c < o.crossing_current && share_j < o.crossing_source) continue;
      p.cost = cost_d / k + o.direction_weight * (1.0 - cosine) + o.extent_weight * (1.0 - std::max(share_c, share_j)) +
               o.prior_weight * (1.0 - pr);
      pairs.push_back(p);
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const StrokePairing& a, const StrokePairing& b) {
    return std::tie(a.cost, a.current, a.source) < std::tie(b.cost, b.current, b.source);
  });
  std::vector<std::vector<const StrokePairing*>> by_current(current.size()), by_source(source.size());
  // Every candidate pair of each current stroke, cheapest first (for the margins).
  std::vector<std::vector<const StrokePairing*>> candidates_of(current.size());
  for (const StrokePairing& q : pairs) candidates_of[static_cast<std::size_t>(q.current)].push_back(&q);
  std::vector<StrokePairing> out;
  out.reserve(pairs.size());
  for (const StrokePairing& p : pairs) {
    bool ok = by_current[static_cast<std::size_t>(p.current)].empty() || (p.share_source >= 0.5 && p.cosine >= 0.7);
    for (const StrokePairing* q : by_current[static_cast<std::size_t>(p.current)])
      ok = ok && overlap(p.c_first, p.c_last + 1, q->c_first, q->c_last + 1) <= o.max_overlap;
    for (const StrokePairing* q : by_source[static_cast<std::size_t>(p.source)])
      ok = ok && overlap(p.u0, p.u1, q->u0, q->u1) <= o.max_overlap;
    if (!ok) continue;
    out.push_back(p);
    StrokePairing& a = out.back();
    a.margin = std::numeric_limits<double>::infinity();
    for (const StrokePairing* q : candidates_of[static_cast<std::size_t>(p.current)])
      if (q->source != p.source && overlap(p.c_first, p.c_last + 1, q->c_first, q->c_last + 1) > o.max_overlap)
        a.margin = std::min(a.margin, q->cost - p.cost);
    by_current[static_cast<std::size_t>(p.current)].push_back(&p);
    by_source[static_cast<std::size_t>(p.source)].push_back(&p);
  }
  std::sort(out.begin(), out.end(), [](const StrokePairing& a, const StrokePairing& b) {
    return std::tie(a.current, a.source) < std::tie(b.current, b.source);
  });
  return out;
}

double registration_residual(const std::vector<Polyline>& source, const PolylineIndex& index,
                             const std::vector<Polyline>& current, double quantile) {
  using BrushIndex = PolylineIndex::Brush;
  const auto& by_brush = index.by_brush;
  std::vector<double> d;
  for (const Polyline& c : current) {
    const auto it = by_brush.find(c.brush);
    if (it == by_brush.end()) continue;
    const BrushIndex& b = it->second;
    for (const Vec3& q : c.p) {
      double best = std::numeric_limits<double>::infinity();
      const int k = b.index.nearest_one(q, &best);
      if (k < 0) continue;
      const auto [j, i] = b.ref[static_cast<std::size_t>(k)];
      const std::vector<Vec3>& P = source[static_cast<std::size_t>(j)].p;
      for (int o : {i - 1, i + 1}) {
        if (o < 0 || o >= static_cast<int>(P.size())) continue;
        best = std::min(best, closest_on_segment(P[static_cast<std::size_t>(i)], P[static_cast<std::size_t>(o)], q).distance);
      }
      d.push_back(best);
    }
  }
  if (d.empty()) return 0.0;
  const std::size_t at = std::min(d.size() - 1, static_cast<std::size_t>(std::clamp(quantile, 0.0, 1.0) * static_cast<double>(d.size())));
  std::nth_element(d.begin(), d.begin() + static_cast<long>(at), d.end());
  return d[at];
}

Vec3 pairing_target(const StrokePairing& p, const Polyline& current, double u, const Vec3& fallback) {
  const double span = p.u1 - p.u0;
  if (!p.along || !(span > 0) || current.p.size() < 2) {
    if (current.p.size() == 1) return current.p[0];
    return point_at(current, project(current, fallback).s);
  }
  const double t = std::clamp((u - p.u0) / span, 0.0, 1.0);
  return point_at(current, p.c_at_u0 + t * (p.c_at_u1 - p.c_at_u0));
}

}  // namespace autosculpt::detail
