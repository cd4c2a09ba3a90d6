#include "autosculpt/autocomplete/brush_hint.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "autocomplete/surface_cache.h"
#include "autosculpt/autocomplete/mirror_hint.h"
#include "autosculpt/core/error.h"
#include "autosculpt/predict/predictor.h"
#include "autosculpt/sculpt/sculpt_document.h"
#include "predict/stroke_registration.h"

namespace autosculpt {

Keyframe source_for(const Keyframe& source, const Keyframe& target) { return source_as_seen_by(source, target); }

struct BrushHintTool::Impl {
  // One candidate source frame: F(k-1), F(k-2), ...
  struct Source {
    BrushPredictor predictor;
    bool predictor_set = false;
    int pos = -1;
    // What the source frame looked like when it was read.
    std::vector<StrokeId> ops;
    std::shared_ptr<const TriangleMesh> mesh;
    // The source frame's strokes as source_for gives them, carried by the
    // target's manipulations (`carry`): what F(k)'s strokes are compared with.
    std::vector<Stroke> carried;
    Eigen::Matrix4d carry = Eigen::Matrix4d::Constant(std::numeric_limits<double>::quiet_NaN());
    // Per target stroke: how closely it repeats a carried stroke, in radii,
    // with what the stroke looked like (an edited stroke keeps its id).
    struct Repeat {
      double value = 0;
      std::size_t samples = 0;
      Vec3 first = Vec3::Zero(), last = Vec3::Zero();
      double radius = 0;
      bool same_as(const Stroke& s) const {
        return s.samples.size() == samples && !s.samples.empty() && s.samples.front().p == first &&
               s.samples.back().p == last && s.radius == radius;
      }
    };
    std::map<StrokeId, Repeat> repeat;
    explicit Source(const BrushPredictorOptions& o) : predictor(o) {}
    void forget() {
      predictor_set = false;
      pos = -1;
      ops.clear();
      mesh.reset();
      carried.clear();
      carry = Eigen::Matrix4d::Constant(std::numeric_limits<double>::quiet_NaN());
      repeat.clear();
    }
  };
  BrushHintOptions options;
  std::vector<Source> sources;
  std::size_t chosen = 0;
  int target_pos = -1;
  // The target's start kind decides how the source is seen (source_for);
  // its timeline index tells another frame at the same position (a frame
  // inserted or deleted before it).
  StartShape::Kind target_start = StartShape::Kind::Base;
  int target_index = 0;
  // frame_manipulation_transform(target), kept while these are unchanged.
  std::vector<double> target_manip;
  std::shared_ptr<const TriangleMesh> target_start_mesh;
  Eigen::Affine3d target_carry = Eigen::Affine3d::Identity();
  Suggestion suggestion;
  Hints hints;
  WithinFrameHint within;
  detail::SurfaceCache surfaces;  // F(k)'s query when there is no source frame

  explicit Impl(const BrushHintOptions& o) : options(o), within(o.within) {
    for (int c = 0; c < std::max(1, o.period_frames); ++c) sources.emplace_back(o.predictor);
  }
};

BrushHintTool::BrushHintTool(const BrushHintOptions& options) : impl_(std::make_unique<Impl>(options)) {}
BrushHintTool::~BrushHintTool() = default;
BrushHintTool::BrushHintTool(BrushHintTool&&) noexcept = default;
BrushHintTool& BrushHintTool::operator=(BrushHintTool&&) noexcept = default;

const Suggestion& BrushHintTool::suggestion() const { return impl_->suggestion; }
const Hints& BrushHintTool::hints() const { return impl_->hints; }
const PredictionTimings& BrushHintTool::timings() const { return impl_->sources[impl_->chosen].predictor.timings(); }

void BrushHintTool::reset() {
  for (Impl::Source& src : impl_->sources) src.forget();
  impl_->chosen = 0;
  impl_->target_pos = -1;
  impl_->target_manip.clear();
  impl_->target_start_mesh.reset();
  impl_->suggestion = {};
  impl_->hints = {};
}

namespace {
double mean_to_path(const Stroke& a, const Stroke& b, double limit);

// How closely `stroke` repeats one of `carried` (same brush), in the
// stroke's radii, at most `cap`: the smaller of the two mean distances from
// one's samples to the other's path, so that a stroke brushed longer or
// shorter (growth, a trimmed re-brush) repeats the one it extends.
double repeat_distance(const Stroke& stroke, const std::vector<Stroke>& carried, double cap) {
  if (!(stroke.radius > 0) || !std::isfinite(stroke.radius) || stroke.samples.empty()) return cap;
  const double limit = cap * stroke.radius;
  double best = limit;
  for (const Stroke& c : carried) {
    if (c.brush != stroke.brush || c.samples.empty()) continue;
    const double d = std::min(mean_to_path(stroke, c, limit), mean_to_path(c, stroke, limit));
    if (d < best) best = d;
  }
  return best / stroke.radius;
}
}  // namespace

const Suggestion& BrushHintTool::update(const SculptDocument& doc) {
  const int pos = doc.current_frame();
  if (pos < 0) {
    impl_->suggestion = {};
    impl_->suggestion.frame = pos;
    impl_->hints = {};
    return impl_->suggestion;
  }
  return update(doc.session(), pos);
}

const Suggestion& BrushHintTool::update(const Session& s, int pos) {
  Impl& m = *impl_;
  if (pos < 0 || pos >= static_cast<int>(s.frames.size()))
    throw Error("brush hint: frame position " + std::to_string(pos) + " is not in the session (" +
                std::to_string(s.frames.size()) + " frames)");
  m.suggestion = {};
  m.suggestion.frame = pos;
  m.hints = {};
  const Keyframe& target = s.frames[static_cast<std::size_t>(pos)];
  const bool same_target = m.target_pos == pos && target.start.kind == m.target_start && target.index == m.target_index;
  if (!same_target) reset();
  m.target_pos = pos;
  m.target_start = target.start.kind;
  m.target_index = target.index;
  // The candidate source frames before it on the timeline (frames are in
  // timeline order): F(k-1), and for a frame that starts afresh (a copy
  // carries F(k-1)'s shape) the earlier ones once it has strokes.
  const std::vector<const Stroke*> brushed = target.strokes();
  std::size_t candidates = 0;
  for (std::size_t c = 0; c < m.sources.size(); ++c) {
    const int src_pos = pos - 1 - static_cast<int>(c);
    if (src_pos < 0 || (c > 0 && (brushed.empty() || target.start.kind == StartShape::Kind::Copy))) break;
    Impl::Source& src = m.sources[c];
    const Keyframe& source = s.frames[static_cast<std::size_t>(src_pos)];
    std::vector<StrokeId> ops;
    for (const Operation& op : source.operations) ops.push_back(operation_id(op));
    if (src.pos != src_pos || ops != src.ops || source.current_mesh != src.mesh) {
      src.forget();
      src.pos = src_pos;
      src.ops = std::move(ops);
      src.mesh = source.current_mesh;
    }
    ++candidates;
  }
  // Cyclic motion: an earlier frame whose strokes F(k)'s repeat clearly more
  // closely than F(k-1)'s, while F(k-1)'s are not repeated already.
  m.chosen = 0;
  const BrushHintOptions& o = m.options;
  const bool periodic = std::isfinite(o.period_ratio) && std::isfinite(o.period_min) && std::isfinite(o.period_cap) &&
                        o.period_cap > 0;
  if (candidates > 1 && periodic) {
    // The target's composed manipulations (O(vertices) for the centroid):
    // again only when its start shape or its manipulations change.
    std::vector<double> manip;  // every manipulation's parameters, in order
    for (const Manipulation* mp : target.manipulations()) {
      const Vec3 c = mp->center.value_or(Vec3::Zero());
      manip.insert(manip.end(), {static_cast<double>(mp->op), mp->translation.x(), mp->translation.y(), mp->translation.z(),
                                 mp->axis.x(), mp->axis.y(), mp->axis.z(), mp->angle, mp->factor.x(), mp->factor.y(),
                                 mp->factor.z(), mp->center ? 1.0 : 0.0, c.x(), c.y(), c.z()});
    }
    if (manip != m.target_manip || target.start_mesh != m.target_start_mesh) {
      m.target_carry = frame_manipulation_transform(target);
      m.target_manip = std::move(manip);
      m.target_start_mesh = target.start_mesh;
    }
    const Eigen::Affine3d& carry = m.target_carry;
    std::vector<double> sum(candidates, 0.0);
    for (std::size_t c = 0; c < candidates; ++c) {
      Impl::Source& src = m.sources[c];
      if (src.carry != carry.matrix()) {
        // The strokes only: source_for without the mesh (which it would copy).
        Keyframe light = s.frames[static_cast<std::size_t>(src.pos)];
        light.current_mesh.reset();
        const Keyframe seen = source_for(light, target);
        src.carried.clear();
        for (const Stroke* st : seen.strokes()) {
          src.carried.push_back(*st);
          transform_stroke(src.carried.back(), carry);
        }
        src.carry = carry.matrix();
        src.repeat.clear();
      }
      for (const Stroke* b : brushed) {
        Impl::Source::Repeat& r = src.repeat[b->id];
        if (!r.same_as(*b)) {
          r.value = repeat_distance(*b, src.carried, o.period_cap);
          r.samples = b->samples.size();
          r.first = b->samples.empty() ? Vec3::Zero() : b->samples.front().p;
          r.last = b->samples.empty() ? Vec3::Zero() : b->samples.back().p;
          r.radius = b->radius;
        }
        sum[c] += r.value;
      }
    }
    for (std::size_t c = 1; c < candidates; ++c)
      if (sum[c] < o.period_ratio * sum[0] && sum[0] - sum[c] > o.period_min && sum[c] < sum[m.chosen])
        m.chosen = c;
  }
  Impl::Source& src = m.sources[m.chosen];
  if (candidates > 0) {
    const Keyframe& source = s.frames[static_cast<std::size_t>(src.pos)];
    if (!src.predictor_set) {
      src.predictor.set_source(source_for(source, target));
      src.predictor_set = true;
    }
    try {
      m.hints = src.predictor.predict(target);
    } catch (...) {
      reset();  // the next update starts afresh
      throw;
    }
    m.hints.frame = target.index;
    m.hints.source_frame = source.index;
    m.suggestion = suggestion_from_hints(m.hints, pos, SuggestionTool::BrushHintAcross);
  }
  // The within-frame element, snapped with the predictor's query of F(k)'s
  // mesh when it has one (indexing a 300,000-triangle mesh twice per stroke
  // costs about 14 ms more).
  if (!m.options.within_frame) return m.suggestion;
  // Else (the first frame, no predictor; or a mesh the predictor did not
  // index) the tool's own query, kept and refitted, shared with the mirror image.
  const SurfaceQuery* surface = candidates > 0 ? src.predictor.target_surface(target.current_mesh) : nullptr;
  if (!surface) surface = m.surfaces.get(target.current_mesh);
  const Suggestion& row = m.within.update(s, pos, surface);
  merge_within_frame(m.suggestion, row, target, m.options.covered_radii);
  // The last stroke's mirror image where nothing else covers it, unless the
  // stroke continues a row: on a body mirrored about many planes (a sphere)
  // a row's strokes pair up about its middle, and the image of its latest
  // element is the row run backwards.
  if (m.options.mirror && row.empty())
    merge_within_frame(m.suggestion, hint_mirror(s, pos, m.options.mirror_options, surface), target,
                       m.options.covered_radii);
  return m.suggestion;
}

namespace {

double mean_nearest(const Stroke& a, const Stroke& b) {
  double sum = 0;
  for (const Sample& x : a.samples) {
    double best = std::numeric_limits<double>::infinity();
    for (const Sample& y : b.samples) best = std::min(best, (x.p - y.p).norm());
    sum += best;
  }
  return a.samples.empty() ? 0.0 : sum / static_cast<double>(a.samples.size());
}

// The mean distance from a's samples to b's path (its polyline; its point
// when it has one sample), or +inf once it is certain to exceed `limit`
// (bounding boxes farther apart than that).
double mean_to_path(const Stroke& a, const Stroke& b, double limit) {
  Eigen::AlignedBox3d ba, bb;
  for (const Sample& x : a.samples) ba.extend(x.p);
  for (const Sample& y : b.samples) bb.extend(y.p);
  if (ba.exteriorDistance(bb) > limit) return std::numeric_limits<double>::infinity();
  double sum = 0;
  for (const Sample& x : a.samples) {
    double best = (x.p - b.samples.front().p).norm();
    for (std::size_t i = 1; i < b.samples.size(); ++i)
      best = std::min(best, detail::closest_on_segment(b.samples[i - 1].p, b.samples[i].p, x.p).distance);
    sum += best;
  }
  return sum / static_cast<double>(a.samples.size());
}

// Whether a stroke of `others` (same brush) covers x: x's mean distance to
// its path is within `limit(r)`, r the larger of the two radii.
template <class Limit>
bool covered_by_any(const Stroke& x, const std::vector<const Stroke*>& others, Limit limit) {
  for (const Stroke* y : others) {
    if (y->brush != x.brush || y->samples.empty()) continue;
    const double l = limit(std::max(x.radius, y->radius));
    if (mean_to_path(x, *y, l) <= l) return true;
  }
  return false;
}

bool covered_by(const Suggestion& a, const Suggestion& b, double radii) {
  for (const SuggestedStroke& x : a.strokes) {
    bool found = false;
    for (const SuggestedStroke& y : b.strokes) {
      if (x.stroke.brush != y.stroke.brush) continue;
      const double r = std::max(x.stroke.radius, y.stroke.radius);
      if (mean_nearest(x.stroke, y.stroke) <= radii * r) {
        found = true;
        break;
      }
    }
    if (!found) return false;
  }
  return true;
}

bool same_suggestion(const Suggestion& a, const Suggestion& b, double radii) {
  return a.strokes.size() == b.strokes.size() && covered_by(a, b, radii) && covered_by(b, a, radii);
}

}  // namespace

int merge_within_frame(Suggestion& across, const Suggestion& within, const Keyframe& frame, double radii) {
  if (!(radii >= 0) || !std::isfinite(radii)) throw Error("merge_within_frame: covered radii must be finite and >= 0");
  const std::vector<const Stroke*> brushed = frame.strokes();
  // Against the across-frame hints only (the within-frame strokes appended
  // here continue the row, they do not cover one another).
  std::vector<const Stroke*> across_strokes;
  for (const SuggestedStroke& s : across.strokes) across_strokes.push_back(&s.stroke);
  std::vector<SuggestedStroke> appended;
  for (const SuggestedStroke& w : within.strokes) {
    const Stroke& x = w.stroke;
    if (x.samples.empty()) continue;
    // The step from the stroke it continues: the frame's last stroke of its brush.
    double step = std::numeric_limits<double>::infinity();
    for (auto it = brushed.rbegin(); it != brushed.rend(); ++it)
      if ((*it)->brush == x.brush && !(*it)->samples.empty()) {
        step = (x.centroid() - (*it)->centroid()).norm();
        break;
      }
    auto limit = [&](double r) { return std::min(radii * r, 0.5 * step); };
    if (covered_by_any(x, across_strokes, limit) || covered_by_any(x, brushed, limit)) continue;
    appended.push_back(w);
  }
  const int added = static_cast<int>(appended.size());
  for (SuggestedStroke& w : appended) across.strokes.push_back(std::move(w));
  if (added > 0) {
    double sum = 0;
    for (const SuggestedStroke& s : across.strokes) sum += s.confidence;
    across.score = sum / static_cast<double>(across.strokes.size());
  }
  return added;
}

SuggestionSet alternative_brush_hints(const Session& session, int pos, int n, const AlternativeHintOptions& options) {
  if (pos < 0 || pos >= static_cast<int>(session.frames.size()))
    throw Error("alternatives: frame position " + std::to_string(pos) + " is not in the session (" +
                std::to_string(session.frames.size()) + " frames)");
  if (n < 1) throw Error("alternatives: the number of alternatives must be >= 1 (got " + std::to_string(n) + ")");
  SuggestionSet set;
  if (pos < 1) return set;
  const Keyframe& target = session.frames[static_cast<std::size_t>(pos)];
  const std::size_t brushed = target.strokes().size();

  std::vector<Suggestion> candidates;
  auto add = [&](Hints h, int source_pos) {
    if (h.hints.empty()) return;
    h.frame = target.index;
    h.source_frame = session.frames[static_cast<std::size_t>(source_pos)].index;
    Suggestion sg = suggestion_from_hints(h, pos, SuggestionTool::BrushHintAcross);
    const double matched = brushed == 0 ? 1.0 : static_cast<double>(std::min(h.matches.size(), brushed)) /
                                                     static_cast<double>(brushed);
    sg.score *= matched;
    candidates.push_back(std::move(sg));
  };
  auto run = [&](int source_pos, Neighbourhood nb) {
    BrushPredictorOptions o = options.predictor;
    o.similarity.neighbourhood = nb;
    BrushPredictor p(o);
    p.set_source(source_for(session.frames[static_cast<std::size_t>(source_pos)], target));
    add(p.predict(target), source_pos);
  };
  run(pos - 1, Neighbourhood::SemiCausal);
  if (options.include_causal) run(pos - 1, Neighbourhood::Causal);
  for (int k = 2; k <= options.max_earlier_frames + 1 && pos - k >= 0; ++k) run(pos - k, Neighbourhood::SemiCausal);
  if (options.include_identity) {
    PredictOptions po;
    po.method = PredictMethod::Identity;
    add(predict(session, target.index, po), pos - 1);
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Suggestion& a, const Suggestion& b) { return a.score > b.score; });
  for (Suggestion& c : candidates) {
    if (static_cast<int>(set.alternatives.size()) >= n) break;
    bool dup = false;
    for (const Suggestion& kept : set.alternatives) dup = dup || same_suggestion(c, kept, options.duplicate_radii);
    if (!dup) set.alternatives.push_back(std::move(c));
  }
  return set;
}

}  // namespace autosculpt
