#include "autosculpt/autocomplete/within_frame_hint.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "autocomplete/polyline_frame.h"
#include "autocomplete/surface_cache.h"
#include "autocomplete/surface_placement.h"
#include "autosculpt/core/error.h"

namespace autosculpt {

namespace {

// One element of the pattern: a stroke with its local frame on the surface.
struct Element {
  Stroke stroke;       // the stroke (a copy: predicted elements have no Keyframe)
  StrokeId id = 0;     // 0 for predicted elements
  StrokeId shape_of = 0;  // the user stroke whose shape it carries (itself for user strokes)
  Vec3 o = Vec3::Zero();
  Vec3 n = Vec3::UnitZ();
  bool own_direction = false;
  Vec3 direction = Vec3::Zero();
  bool has_frame = false;
  Mat3 F = Mat3::Identity();
  std::vector<Vec3> q, qn;  // samples and normals in F
  double radius = 0, length = 0;
};

Element make_element(const Stroke& s, const Element* previous) {
  Element e;
  e.stroke = s;
  e.id = s.id;
  e.shape_of = s.id;
  e.radius = s.radius;
  e.length = s.arc_length();
  Vec3 nsum = Vec3::Zero();
  int count = 0;
  for (const Sample& smp : s.samples) {
    if (!smp.p.allFinite()) continue;
    e.o += smp.p;
    if (smp.n.allFinite()) nsum += smp.n;
    ++count;
  }
  if (count == 0) return e;
  e.o /= count;
  e.n = nsum.norm() > 0 ? Vec3(nsum.normalized()) : Vec3::UnitZ();
  const Vec3 span = s.samples.back().p - s.samples.front().p;
  if (span.allFinite() && span.norm() >= s.radius && span.norm() > 0) {
    e.own_direction = true;
    e.direction = span;
  }
  if (e.own_direction) {
    e.F = detail::orthonormal_frame(e.direction, e.n);
    e.has_frame = true;
  } else if (previous && (e.o - previous->o).norm() > 0) {
    e.F = detail::orthonormal_frame(e.o - previous->o, e.n);
    e.has_frame = true;
  }
  if (e.has_frame)
    for (const Sample& smp : s.samples) {
      e.q.push_back(e.F.transpose() * (smp.p - e.o));
      e.qn.push_back(e.F.transpose() * smp.n);
    }
  return e;
}

bool usable(const Stroke& s) {
  if (s.samples.empty() || !std::isfinite(s.radius) || !(s.radius > 0)) return false;
  return std::all_of(s.samples.begin(), s.samples.end(), [](const Sample& x) { return x.p.allFinite(); });
}

// Where the two previous elements lie in e's frame (in spacings), and the
// previous one's own direction when it has one (ribs, scales; a dab's
// tangent comes from the positions already counted). Element k's context
// needs k >= 1; the second position needs k >= 2.
struct Context {
  Vec3 a = Vec3::Zero(), t = Vec3::Zero(), b = Vec3::Zero();
  bool has_b = false;
};

Context context(const std::vector<Element>& el, std::size_t k, double h) {
  const Element& e = el[k];
  const Element& previous = el[k - 1];
  Context c;
  c.a = e.F.transpose() * (previous.o - e.o) / h;
  if (previous.own_direction) c.t = e.F.transpose() * previous.F.col(0);
  if (k >= 2) {
    c.b = e.F.transpose() * (el[k - 2].o - e.o) / h;
    c.has_b = true;
  }
  return c;
}

double context_distance2(const Context& x, const Context& y) {
  double d = (x.a - y.a).squaredNorm() + (x.t - y.t).squaredNorm();
  if (x.has_b && y.has_b) d += (x.b - y.b).squaredNorm();
  return d;
}

// The extent an element's length is compared by (a dab's is its radius).
double extent(const Element& e) { return std::max(e.length, e.radius); }

// How well element n's size fits the pattern seen at element j, in [0, 1]:
// the same brush radius, and the same change of length from the element
// before (n from n-1 as j from j-1), so that a row whose elements lengthen
// or shorten steadily (branches up a trunk, spikes along a back) is still
// read as one pattern.
double size_similarity(const std::vector<Element>& el, std::size_t j, std::size_t n) {
  const double lr = std::log(el[n].radius / el[j].radius);
  const double dl = std::log(extent(el[n]) / extent(el[n - 1])) - std::log(extent(el[j]) / extent(el[j - 1]));
  return std::exp(-(lr * lr) / (0.3 * 0.3) - (dl * dl) / (0.5 * 0.5));
}

}  // namespace

struct WithinFrameHint::Impl {
  WithinFrameHintOptions opt;
  detail::SurfaceCache surfaces;
  Suggestion suggestion;

  // The hint whose first step follows the rank-th best matching context
  // (snapped to `given` when not null, else to the cached query).
  Suggestion compute(const Session& session, int frame, int rank, const SurfaceQuery* given = nullptr);
};

WithinFrameHint::WithinFrameHint(const WithinFrameHintOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->opt = options;
  impl_->suggestion.tool = SuggestionTool::BrushHintWithin;
}
WithinFrameHint::~WithinFrameHint() = default;
WithinFrameHint::WithinFrameHint(WithinFrameHint&&) noexcept = default;
WithinFrameHint& WithinFrameHint::operator=(WithinFrameHint&&) noexcept = default;

const Suggestion& WithinFrameHint::suggestion() const { return impl_->suggestion; }
const WithinFrameHintOptions& WithinFrameHint::options() const { return impl_->opt; }

Suggestion WithinFrameHint::Impl::compute(const Session& session, int frame, int rank, const SurfaceQuery* given) {
  Impl& s = *this;
  if (frame < 0 || frame >= static_cast<int>(session.frames.size()))
    throw Error("brush hint: frame position " + std::to_string(frame) + " is not in the session (it has " +
                std::to_string(session.frames.size()) + " frames)");
  const Keyframe& f = session.frames[static_cast<std::size_t>(frame)];
  Suggestion out;
  out.tool = SuggestionTool::BrushHintWithin;
  out.frame = frame;

  // The recent strokes of the last stroke's brush and mode, in brushing order.
  const std::vector<const Stroke*> all = f.strokes();
  if (all.empty()) return out;
  const Stroke& last = *all.back();
  std::vector<const Stroke*> seq;
  for (auto it = all.rbegin(); it != all.rend() && static_cast<int>(seq.size()) < std::max(1, s.opt.history); ++it)
    if ((*it)->brush == last.brush && (*it)->mode == last.mode && usable(**it)) seq.push_back(*it);
  std::reverse(seq.begin(), seq.end());
  if (static_cast<int>(seq.size()) < std::max(3, s.opt.min_elements)) return out;

  std::vector<Element> el;
  for (const Stroke* st : seq) el.push_back(make_element(*st, el.empty() ? nullptr : &el.back()));
  // The pattern's spacing: the median step between consecutive elements.
  std::vector<double> steps;
  for (std::size_t k = 1; k < el.size(); ++k) steps.push_back((el[k].o - el[k - 1].o).norm());
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  const double h = steps[steps.size() / 2];
  if (!(h > 0) || !std::isfinite(h) || h > s.opt.max_spacing * el.back().radius) return out;

  const SurfaceQuery* surface = !s.opt.place_on_surface ? nullptr : given ? given : s.surfaces.get(f.current_mesh);
  const double sigma2 = s.opt.sigma * s.opt.sigma;

  for (int c = 0; c < s.opt.count; ++c) {
    const std::size_t n = el.size() - 1;  // the latest element
    if (!el[n].has_frame) break;
    const Context cn = context(el, n, h);
    std::vector<std::pair<double, std::size_t>> ranked;  // (similarity, j)
    for (std::size_t j = 1; j < n; ++j) {
      if (!el[j].has_frame || !el[j + 1].has_frame) continue;
      if (el[j].id == 0 && el[j + 1].id == 0) continue;  // learn only from what the user brushed
      const Context cj = context(el, j, h);
      // With three elements only the step can be compared; from four on, the
      // turn too, and a candidate must show both.
      if (n >= 3 && !cj.has_b) continue;
      const double sim = std::exp(-context_distance2(cj, cn) / sigma2) * size_similarity(el, j, n);
      if (sim >= s.opt.min_similarity) ranked.emplace_back(sim, j);
    }
    // Best first (ties: the most recent j); the first step may take the
    // rank-th candidate instead (alternatives), later steps the best.
    std::sort(ranked.begin(), ranked.end(), [](const auto& x, const auto& y) {
      return x.first != y.first ? x.first > y.first : x.second > y.second;
    });
    const std::size_t pick = c == 0 ? static_cast<std::size_t>(std::max(0, rank)) : 0;
    if (pick >= ranked.size()) break;
    const double best = ranked[pick].first;
    const std::size_t bj = ranked[pick].second;
    const Element& ej = el[bj];
    const Element& next = el[bj + 1];
    const Element& cur = el[n];
    const Vec3 d = ej.F.transpose() * (next.o - ej.o);
    const Mat3 turn = ej.F.transpose() * next.F;
    const double g = cur.radius / ej.radius;  // a pattern that grows keeps growing
    // ...and one whose elements lengthen or shorten keeps doing so: the
    // repeated shape is stretched along its own direction by the length
    // change from j to the latest element (beyond the radius change g).
    const double stretch = next.own_direction ? (extent(cur) / extent(ej)) / g : 1.0;
    const Vec3 o = cur.o + g * (cur.F * d);
    Mat3 F = cur.F * turn;
    Vec3 normal = F.col(1);
    if (surface) {
      const SurfacePoint sp = surface->closest(o);
      if (sp.triangle >= 0) normal = sp.normal;
    }
    F = detail::orthonormal_frame(next.own_direction ? Vec3(F.col(0)) : Vec3(o - cur.o), normal);

    SuggestedStroke ss;
    ss.stroke = next.stroke;
    ss.stroke.id = 0;
    ss.stroke.origin = StrokeOrigin::Hint;
    ss.stroke.has_origin = true;
    ss.stroke.radius = next.stroke.radius * g;
    for (std::size_t i = 0; i < ss.stroke.samples.size(); ++i) {
      Sample& smp = ss.stroke.samples[i];
      smp.p = o + g * (F * Vec3(stretch * next.q[i].x(), next.q[i].y(), next.q[i].z()));
      smp.n = (F * next.qn[i]).normalized();
      smp.radius *= g;
      smp.frame = f.index;
      smp.has_normal = smp.has_pressure = smp.has_radius = true;
    }
    const double moved = detail::place_on_surface(ss.stroke, surface);
    ss.confidence = std::clamp(best, 0.0, 1.0) * detail::placement_confidence(moved);
    ss.provenance.tool = SuggestionTool::BrushHintWithin;
    ss.provenance.source_frame = f.index;
    // Sources: the stroke whose shape is repeated, then the one it is placed from.
    for (StrokeId id : {next.shape_of, cur.id})
      if (id != 0 && std::find(ss.provenance.source_strokes.begin(), ss.provenance.source_strokes.end(), id) ==
                         ss.provenance.source_strokes.end())
        ss.provenance.source_strokes.push_back(id);
    Element predicted = make_element(ss.stroke, &cur);
    predicted.id = 0;
    predicted.shape_of = next.shape_of;
    out.strokes.push_back(std::move(ss));
    el.push_back(std::move(predicted));
  }
  double sum = 0;
  for (const SuggestedStroke& ss : out.strokes) sum += ss.confidence;
  out.score = out.strokes.empty() ? 0.0 : sum / static_cast<double>(out.strokes.size());
  return out;
}

const Suggestion& WithinFrameHint::update(const Session& session, int frame) { return update(session, frame, nullptr); }

const Suggestion& WithinFrameHint::update(const Session& session, int frame, const SurfaceQuery* surface) {
  impl_->suggestion = impl_->compute(session, frame, 0, surface);
  return impl_->suggestion;
}

SuggestionSet WithinFrameHint::alternatives(const Session& session, int frame, int n) {
  SuggestionSet set;
  for (int r = 0; r < n; ++r) {
    Suggestion a = impl_->compute(session, frame, r);
    if (a.empty()) break;
    set.alternatives.push_back(std::move(a));
  }
  // Ranked by score (the candidates' order already is, up to placement).
  std::stable_sort(set.alternatives.begin(), set.alternatives.end(),
                   [](const Suggestion& x, const Suggestion& y) { return x.score > y.score; });
  return set;
}

Suggestion hint_within_frame(const Session& session, int frame, const WithinFrameHintOptions& options) {
  WithinFrameHint h(options);
  return h.update(session, frame);
}

}  // namespace autosculpt
