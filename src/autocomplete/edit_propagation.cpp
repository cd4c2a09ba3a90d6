#include "autosculpt/autocomplete/edit_propagation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/SVD>

#include "autocomplete/polyline_frame.h"
#include "autocomplete/surface_cache.h"
#include "autocomplete/surface_placement.h"
#include "autosculpt/autocomplete/workflow_clone.h"
#include "autosculpt/core/error.h"
#include "autosculpt/similarity/frame_matcher.h"

namespace autosculpt {

namespace {

void require_position(const Session& session, int pos, const char* what) {
  if (pos < 0 || pos >= static_cast<int>(session.frames.size()))
    throw Error(std::string(what) + ": frame position " + std::to_string(pos) + " is not in the session (it has " +
                std::to_string(session.frames.size()) + " frames)");
}

bool contains(const std::vector<StrokeId>& v, StrokeId id) { return std::find(v.begin(), v.end(), id) != v.end(); }

void require_ids(const Keyframe& f, const std::vector<StrokeId>& ids) {
  const std::vector<const Stroke*> strokes = f.strokes();
  for (StrokeId id : ids)
    if (std::none_of(strokes.begin(), strokes.end(), [&](const Stroke* s) { return s->id == id; }))
      throw Error("propagation: stroke " + std::to_string(id) + " is not in frame " + std::to_string(f.index));
}


const Stroke* find_stroke(const Keyframe& f, StrokeId id) {
  for (const Stroke* s : f.strokes())
    if (s->id == id) return s;
  return nullptr;
}

// The similarity (rotation, uniform scale, translation) best mapping a to b
// in the weighted least-squares sense (Umeyama's method with weights). False
// when the points do not fix a rotation (fewer than three non-collinear ones).
bool fit_similarity(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const std::vector<double>& w,
                    Eigen::Affine3d* out) {
  double W = 0;
  Vec3 ca = Vec3::Zero(), cb = Vec3::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    W += w[i];
    ca += w[i] * a[i];
    cb += w[i] * b[i];
  }
  if (!(W > 0)) return false;
  ca /= W;
  cb /= W;
  Mat3 H = Mat3::Zero();
  double var = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    H += w[i] * (a[i] - ca) * (b[i] - cb).transpose();
    var += w[i] * (a[i] - ca).squaredNorm();
  }
  if (!(var > 0)) return false;
  const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec3 sv = svd.singularValues();
  if (!(sv[1] > 1e-9 * sv[0])) return false;
  Mat3 D = Mat3::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  const Mat3 R = svd.matrixV() * D * svd.matrixU().transpose();
  const double scale = (sv.asDiagonal() * D).trace() / var;
  if (!(scale > 0) || !std::isfinite(scale)) return false;
  out->linear() = scale * R;
  out->translation() = cb - scale * R * ca;
  return out->matrix().allFinite();
}

// Point pairs (source frame -> target frame) from the matched strokes: the
// samples of the source stroke paired with the points of the target stroke
// at the same normalised arc length, in the brushing direction that agrees
// better with a global fit of all pairs.
struct Pairs {
  std::vector<Vec3> src, dst;
  std::vector<int> group;      // the matched stroke each pair comes from
  std::vector<double> radius;  // that source stroke's brush radius
};

// Leaves out the matched strokes the others contradict (a wrong match, or a
// stroke re-brushed differently): each stroke's pairs are predicted by the
// moving-least-squares fit of the other strokes' pairs, at three of its
// samples; the stroke missed worst is dropped while its mean miss exceeds
// both twice its radius and three times the median miss, and the misses are
// measured again without it (one wrong match skews its neighbours' misses).
Pairs consistent_pairs(const Pairs& p, int groups) {
  std::vector<std::vector<std::size_t>> members(static_cast<std::size_t>(groups));
  for (std::size_t k = 0; k < p.src.size(); ++k) members[static_cast<std::size_t>(p.group[k])].push_back(k);
  std::vector<char> active(static_cast<std::size_t>(groups), 1);
  std::vector<double> w(p.src.size());
  for (int left = groups; left > 3; --left) {
    std::vector<double> miss(static_cast<std::size_t>(groups), 0.0), misses;
    for (int g = 0; g < groups; ++g) {
      const auto& m = members[static_cast<std::size_t>(g)];
      if (m.empty() || !active[static_cast<std::size_t>(g)]) continue;
      const std::size_t probes[] = {m.front(), m[m.size() / 2], m.back()};
      double sum = 0;
      int n = 0;
      for (std::size_t k : probes) {
        for (std::size_t i = 0; i < p.src.size(); ++i)
          w[i] = p.group[i] == g || !active[static_cast<std::size_t>(p.group[i])]
                     ? 0.0
                     : 1.0 / ((p.src[i] - p.src[k]).squaredNorm() + p.radius[k] * p.radius[k]);
        Eigen::Affine3d t;
        if (!fit_similarity(p.src, p.dst, w, &t)) continue;
        sum += (t * p.src[k] - p.dst[k]).norm();
        ++n;
      }
      miss[static_cast<std::size_t>(g)] = n ? sum / n : 0.0;
      misses.push_back(miss[static_cast<std::size_t>(g)]);
    }
    if (misses.empty()) break;
    std::nth_element(misses.begin(), misses.begin() + static_cast<std::ptrdiff_t>(misses.size() / 2), misses.end());
    const double median = misses[misses.size() / 2];
    int worst = -1;
    for (int g = 0; g < groups; ++g) {
      if (!active[static_cast<std::size_t>(g)] || members[static_cast<std::size_t>(g)].empty()) continue;
      const double r = p.radius[members[static_cast<std::size_t>(g)].front()];
      const double m = miss[static_cast<std::size_t>(g)];
      if (m > 2 * r && m > 3 * median && (worst < 0 || m > miss[static_cast<std::size_t>(worst)])) worst = g;
    }
    if (worst < 0) break;
    active[static_cast<std::size_t>(worst)] = 0;
  }
  Pairs out;
  for (std::size_t k = 0; k < p.src.size(); ++k) {
    if (!active[static_cast<std::size_t>(p.group[k])]) continue;
    out.src.push_back(p.src[k]);
    out.dst.push_back(p.dst[k]);
    out.group.push_back(p.group[k]);
    out.radius.push_back(p.radius[k]);
  }
  return out;
}

Pairs matched_pairs(const Keyframe& src, const Keyframe& dst, const std::vector<StrokeMatch>& matches) {
  struct Candidate {
    std::vector<Vec3> a, fwd, rev;
    double radius = 0;
  };
  std::vector<Candidate> cands;
  for (const StrokeMatch& m : matches) {
    const Stroke* ss = find_stroke(src, m.source);
    const Stroke* ts = find_stroke(dst, m.stroke);
    if (!ss || !ts || ss->samples.empty() || ts->samples.empty()) continue;
    std::vector<Vec3> tp;
    for (const Sample& x : ts->samples)
      if (x.p.allFinite()) tp.push_back(x.p);
    const detail::PolylineFrame line(tp, std::vector<Vec3>(tp.size(), Vec3::Zero()));
    Candidate c;
    c.radius = ss->radius;
    double arc = 0;
    const double ls = ss->arc_length();
    for (std::size_t i = 0; i < ss->samples.size(); ++i) {
      const Vec3& p = ss->samples[i].p;
      if (i > 0) arc += (p - ss->samples[i - 1].p).norm();
      if (!p.allFinite()) continue;
      Vec3 f = ts->centroid(), r = f;
      if (line.valid() && ls > 0) {
        const double tau = std::clamp(arc / ls, 0.0, 1.0);
        line.frame_at(tau * line.length(), &f);
        line.frame_at((1 - tau) * line.length(), &r);
      }
      c.a.push_back(p);
      c.fwd.push_back(f);
      c.rev.push_back(r);
    }
    if (!c.a.empty()) cands.push_back(std::move(c));
  }
  Pairs out;
  std::vector<Vec3> a, b;
  for (const Candidate& c : cands) {
    a.insert(a.end(), c.a.begin(), c.a.end());
    b.insert(b.end(), c.fwd.begin(), c.fwd.end());
  }
  Eigen::Affine3d g = Eigen::Affine3d::Identity();
  const bool fitted = fit_similarity(a, b, std::vector<double>(a.size(), 1.0), &g);
  for (const Candidate& c : cands) {
    double ef = 0, er = 0;
    if (fitted)
      for (std::size_t i = 0; i < c.a.size(); ++i) {
        ef += (g * c.a[i] - c.fwd[i]).squaredNorm();
        er += (g * c.a[i] - c.rev[i]).squaredNorm();
      }
    const std::vector<Vec3>& chosen = er < ef ? c.rev : c.fwd;
    const int g = static_cast<int>(&c - cands.data());
    out.src.insert(out.src.end(), c.a.begin(), c.a.end());
    out.dst.insert(out.dst.end(), chosen.begin(), chosen.end());
    out.group.insert(out.group.end(), c.a.size(), g);
    out.radius.insert(out.radius.end(), c.a.size(), c.radius);
  }
  return consistent_pairs(out, static_cast<int>(cands.size()));
}

// The stroke moved by the moving-least-squares similarity of `pairs`; false
// when a sample's fit is degenerate. `residual` receives the mean over the
// samples of the fit's weighted RMS residual, in brush radii: how far a
// similarity is from explaining the correspondences around the stroke.
bool deform_by_pairs(const Stroke& source, const Pairs& pairs, Stroke* out, double* residual) {
  *out = source;
  std::vector<double> w(pairs.src.size());
  double scale_sum = 0, res_sum = 0;
  for (Sample& x : out->samples) {
    if (!x.p.allFinite()) return false;
    const double r = source.sample_radius(x);
    for (std::size_t k = 0; k < pairs.src.size(); ++k) w[k] = 1.0 / ((pairs.src[k] - x.p).squaredNorm() + r * r);
    Eigen::Affine3d t;
    if (!fit_similarity(pairs.src, pairs.dst, w, &t)) return false;
    double e = 0, W = 0;
    for (std::size_t k = 0; k < pairs.src.size(); ++k) {
      e += w[k] * (t * pairs.src[k] - pairs.dst[k]).squaredNorm();
      W += w[k];
    }
    res_sum += std::sqrt(e / W) / r;
    const double k = std::cbrt(std::abs(t.linear().determinant()));
    x.p = t * x.p;
    const Vec3 n = t.linear() * x.n;
    if (n.norm() > 0) x.n = n.normalized();
    x.radius *= k;
    scale_sum += k;
  }
  out->radius = source.radius * scale_sum / static_cast<double>(out->samples.size());
  *residual = res_sum / static_cast<double>(out->samples.size());
  return true;
}

Suggestion propagate_one(const Session& session, int from, int to, const PropagationOptions& o,
                         detail::SurfaceCache& surfaces) {
  require_position(session, from, "propagation source");
  require_position(session, to, "propagation target");
  if (from == to) throw Error("propagation: the source and target frames are the same frame");
  const Keyframe& src = session.frames[static_cast<std::size_t>(from)];
  const Keyframe& dst = session.frames[static_cast<std::size_t>(to)];
  require_ids(src, o.strokes);

  const bool local = o.deformation == PropagationOptions::Deformation::LocalSimilarity;
  // The predictor runs only when its deformation is wanted (or needed as the
  // fallback): the local similarity needs only its matching.
  Hints hints;
  bool predicted = false;
  auto predictor_hints = [&]() -> const Hints& {
    if (!predicted) {
      BrushPredictor predictor(o.predictor);
      predictor.set_source(src);
      hints = predictor.predict(dst);
      predicted = true;
    }
    return hints;
  };
  // The source strokes the target lacks, in operation order.
  std::vector<StrokeId> lacking;
  Pairs pairs;
  if (local) {
    const MatchResult m = match_frames(src, dst, o.predictor.similarity);
    std::vector<StrokeId> matched;
    for (const StrokeCorrespondence& c : m.strokes) matched.push_back(c.source_id);
    for (const Stroke* st : src.strokes())
      if (!contains(matched, st->id)) lacking.push_back(st->id);
    pairs = matched_pairs(src, dst, to_stroke_matches(m, /*primary_only=*/true));
  } else {
    for (const StrokeHint& h : predictor_hints().hints) lacking.push_back(h.source);
  }
  const SurfaceQuery* surface = o.place_on_surface ? surfaces.get(dst.current_mesh) : nullptr;

  const std::vector<const Stroke*> target_strokes = dst.strokes();
  Suggestion out;
  out.tool = SuggestionTool::Propagation;
  out.frame = to;
  for (StrokeId id : lacking) {
    if (!o.strokes.empty() && !contains(o.strokes, id)) continue;
    const Stroke* source = find_stroke(src, id);
    if (!source) continue;
    SuggestedStroke ss;
    Stroke moved;
    double residual = 0, confidence = 0;
    if (local && !pairs.src.empty() && deform_by_pairs(*source, pairs, &moved, &residual)) {
      ss.stroke = moved;
      confidence = std::exp(-residual * residual);
    } else {
      const Hints& h = predictor_hints();
      const auto it = std::find_if(h.hints.begin(), h.hints.end(), [&](const StrokeHint& x) { return x.source == id; });
      if (it == h.hints.end()) continue;
      ss.stroke = *source;
      ss.stroke.radius = it->radius;
      ss.stroke.samples = it->samples;
      confidence = it->confidence;
      // The predictor writes every field; keep what the source file gave.
      for (std::size_t i = 0; i < ss.stroke.samples.size() && i < source->samples.size(); ++i)
        ss.stroke.samples[i].has_pressure = source->samples[i].has_pressure;
    }
    ss.stroke.id = 0;
    ss.stroke.origin = StrokeOrigin::Propagation;
    ss.stroke.has_origin = true;
    for (Sample& x : ss.stroke.samples) {
      x.frame = dst.index;
      x.has_radius = x.has_normal = true;
    }
    if (!std::isfinite(ss.stroke.radius) || !(ss.stroke.radius > 0)) continue;
    const double moved_by = detail::place_on_surface(ss.stroke, surface);
    if (detail::overlaps_existing(ss.stroke, target_strokes)) continue;  // already brushed there
    ss.confidence = std::clamp(confidence, 0.0, 1.0) * detail::placement_confidence(moved_by);
    ss.provenance.tool = SuggestionTool::Propagation;
    ss.provenance.source_frame = src.index;
    ss.provenance.source_strokes = {id};
    out.strokes.push_back(std::move(ss));
  }
  double sum = 0;
  for (const SuggestedStroke& ss : out.strokes) sum += ss.confidence;
  out.score = out.strokes.empty() ? 0.0 : sum / static_cast<double>(out.strokes.size());
  return out;
}

double mean_distance_to(const detail::PolylineFrame& line, const Stroke& s) {
  double d = 0;
  int n = 0;
  for (const Sample& smp : s.samples)
    if (smp.p.allFinite()) {
      d += line.distance(smp.p);
      ++n;
    }
  return n ? d / n : std::numeric_limits<double>::infinity();
}

detail::PolylineFrame stroke_line(const Stroke& s) {
  std::vector<Vec3> p, n;
  for (const Sample& smp : s.samples) {
    p.push_back(smp.p);
    n.push_back(smp.n);
  }
  return detail::PolylineFrame(p, n);
}

CloneGesture stroke_gesture(const Stroke& s, int frame) {
  CloneGesture g;
  g.frame = frame;
  for (const Sample& smp : s.samples)
    if (smp.p.allFinite()) {
      g.points.push_back(smp.p);
      g.normals.push_back(smp.n.allFinite() && smp.n.norm() > 0 ? smp.n : Vec3::UnitZ());
    }
  g.radius = s.radius;
  return g;
}

bool within_tolerance(double a, double b, double tol) {
  if (!(a > 0) || !(b > 0)) return false;
  const double r = a > b ? a / b : b / a;
  return r <= 1.0 + tol;
}

}  // namespace

Suggestion propagate_to_frame(const Session& session, int from, int to, const PropagationOptions& options) {
  detail::SurfaceCache surfaces;
  return propagate_one(session, from, to, options, surfaces);
}

int copied_ancestor(const Session& session, int pos, const std::vector<int>& candidates) {
  require_position(session, pos, "propagation");
  // Copies name earlier frames only, so the chain ends.
  for (int p = pos; p >= 0;) {
    const Keyframe& f = session.frames[static_cast<std::size_t>(p)];
    if (f.start.kind != StartShape::Kind::Copy) return -1;
    const int q = session.find_frame(f.start.copy_of);
    if (q < 0 || q >= p) return -1;
    if (std::find(candidates.begin(), candidates.end(), q) != candidates.end()) return q;
    p = q;
  }
  return -1;
}

std::vector<Suggestion> propagate_to_frames(const Session& session, int from, const std::vector<int>& to,
                                            const PropagationOptions& options) {
  detail::SurfaceCache surfaces;
  require_position(session, from, "propagation source");
  std::vector<Suggestion> out(to.size());
  // In timeline order (a copy names an earlier frame), collecting the frames
  // that hold the strokes once done.
  std::vector<std::size_t> order(to.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return to[a] < to[b]; });
  std::vector<int> givers = {from};
  for (std::size_t i : order) {
    const int t = to[i];
    require_position(session, t, "propagation target");
    if (copied_ancestor(session, t, givers) >= 0 || copied_ancestor(session, from, {t}) >= 0) {
      out[i].tool = SuggestionTool::Propagation;
      out[i].frame = t;
      continue;
    }
    out[i] = propagate_one(session, from, t, options, surfaces);
    givers.push_back(t);
  }
  return out;
}

Suggestion propagate_within_frame(const Session& session, int frame, const PropagationOptions& o) {
  require_position(session, frame, "propagation");
  const Keyframe& f = session.frames[static_cast<std::size_t>(frame)];
  const std::vector<const Stroke*> strokes = f.strokes();
  Suggestion out;
  out.tool = SuggestionTool::Propagation;
  out.frame = frame;
  if (strokes.empty()) return out;
  require_ids(f, o.strokes);

  std::vector<StrokeId> details = o.strokes;
  if (details.empty()) {
    const BrushType b = strokes.back()->brush;
    for (auto it = strokes.rbegin(); it != strokes.rend() && (*it)->brush == b; ++it) details.push_back((*it)->id);
    std::reverse(details.begin(), details.end());
  }
  std::vector<const Stroke*> detail_strokes;
  double detail_radius = 0;
  for (const Stroke* s : strokes)
    if (contains(details, s->id)) {
      detail_strokes.push_back(s);
      detail_radius = std::max(detail_radius, s->radius);
    }

  // The anchor: the stroke (not a detail) the details lie along.
  const Stroke* anchor = nullptr;
  double best = std::numeric_limits<double>::infinity();
  for (const Stroke* s : strokes) {
    if (contains(details, s->id)) continue;
    const detail::PolylineFrame line = stroke_line(*s);
    if (!line.valid()) continue;
    double d = 0;
    for (const Stroke* ds : detail_strokes) d += mean_distance_to(line, *ds);
    d /= static_cast<double>(detail_strokes.size());
    if (d <= o.anchor_distance_factor * (s->radius + detail_radius) && d < best) {
      best = d;
      anchor = s;
    }
  }
  if (!anchor) return out;
  const double anchor_length = anchor->arc_length();

  CloneOptions co;
  co.orientation = CloneOrientation::FollowGesture;
  co.size = CloneSize::Keep;
  co.place_on_surface = o.place_on_surface;
  CloneTool clone(co);
  clone.set_source(session, stroke_gesture(*anchor, frame), details);

  for (const Stroke* s : strokes) {
    if (s == anchor || contains(details, s->id)) continue;
    if (s->brush != anchor->brush || s->mode != anchor->mode) continue;
    if (!within_tolerance(s->arc_length(), anchor_length, o.similar_tolerance) ||
        !within_tolerance(s->radius, anchor->radius, o.similar_tolerance))
      continue;
    if (!stroke_line(*s).valid()) continue;
    const Suggestion& p = clone.set_target(session, stroke_gesture(*s, frame));
    for (const SuggestedStroke& ss : p.strokes) {
      if (detail::overlaps_existing(ss.stroke, strokes)) continue;
      SuggestedStroke t = ss;
      t.stroke.origin = StrokeOrigin::Propagation;
      t.provenance.tool = SuggestionTool::Propagation;
      out.strokes.push_back(std::move(t));
    }
  }
  double sum = 0;
  for (const SuggestedStroke& ss : out.strokes) sum += ss.confidence;
  out.score = out.strokes.empty() ? 0.0 : sum / static_cast<double>(out.strokes.size());
  return out;
}

}  // namespace autosculpt
