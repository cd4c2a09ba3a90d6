#include "autosculpt/autocomplete/mirror_hint.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "autocomplete/surface_placement.h"
#include "autosculpt/autocomplete/shape_distance.h"
#include "autosculpt/core/error.h"
#include "autosculpt/mesh/closest_point.h"

namespace autosculpt {

namespace {

constexpr double kPi = 3.14159265358979323846;

bool usable(const Stroke& s) {
  if (s.samples.empty() || !std::isfinite(s.radius) || !(s.radius > 0)) return false;
  return std::all_of(s.samples.begin(), s.samples.end(), [](const Sample& x) { return x.p.allFinite(); });
}

// A plane {x : n.x = c}, n of unit length with its largest component positive
// (so that two pairs' planes compare whichever way round they were found).
struct Plane {
  Vec3 n = Vec3::UnitX();
  double c = 0;
};

Plane bisector(const Vec3& a, const Vec3& b) {
  Plane p;
  p.n = (b - a).normalized();
  Eigen::Index i = 0;
  p.n.cwiseAbs().maxCoeff(&i);
  if (p.n(i) < 0) p.n = -p.n;
  p.c = p.n.dot(0.5 * (a + b));
  return p;
}

Vec3 reflect(const Vec3& x, const Plane& p) { return x - 2.0 * (p.n.dot(x) - p.c) * p.n; }

Stroke reflected(const Stroke& s, const Plane& p) {
  Stroke r = s;
  for (Sample& x : r.samples) {
    x.p = reflect(x.p, p);
    if (x.n.allFinite()) x.n -= 2.0 * p.n.dot(x.n) * p.n;
  }
  return r;
}

double mirror_distance(const Stroke& a, const Stroke& b) {
  return path_distance(a.samples, b.samples, a.mode == StrokeMode::Surface);
}

struct Pair {
  Plane plane;
  double radius = 0;   // the larger of the pair's radii
  double quality = 0;  // 1 - distance / tolerance, in (0, 1]
};

}  // namespace

Suggestion hint_mirror(const Session& session, int pos, const MirrorHintOptions& o, const SurfaceQuery* surface) {
  if (pos < 0 || pos >= static_cast<int>(session.frames.size()))
    throw Error("mirror hint: frame position " + std::to_string(pos) + " is not in the session (it has " +
                std::to_string(session.frames.size()) + " frames)");
  if (o.history < 2) throw Error("mirror hint: history must be at least 2 strokes (got " + std::to_string(o.history) + ")");
  if (!(o.pair_radii > 0) || !std::isfinite(o.pair_radii))
    throw Error("mirror hint: pair_radii must be finite and > 0");
  if (!(o.plane_offset_radii >= 0) || !std::isfinite(o.plane_offset_radii))
    throw Error("mirror hint: plane_offset_radii must be finite and >= 0");
  if (!(o.plane_angle_deg > 0 && o.plane_angle_deg < 90)) throw Error("mirror hint: plane_angle_deg must be in (0, 90)");
  if (!(o.body_fraction > 0 && o.body_fraction <= 1)) throw Error("mirror hint: body_fraction must be in (0, 1]");
  if (!(o.body_radii >= 0) || !std::isfinite(o.body_radii)) throw Error("mirror hint: body_radii must be finite and >= 0");

  Suggestion out;
  out.tool = SuggestionTool::BrushHintWithin;
  out.frame = pos;
  const Keyframe& frame = session.frames[static_cast<std::size_t>(pos)];
  const std::vector<const Stroke*> all = frame.strokes();
  if (all.size() < 3 || !usable(*all.back())) return out;
  const Stroke& last = *all.back();
  // The earlier strokes read for pairs (the last one is what is mirrored).
  std::vector<const Stroke*> seq;
  for (auto it = all.rbegin() + 1; it != all.rend() && static_cast<int>(seq.size()) < o.history; ++it)
    if (usable(**it)) seq.push_back(*it);
  std::reverse(seq.begin(), seq.end());

  // Each stroke's centroid and resampled path once (a pair's test reflects
  // the 16 points, not the stroke).
  std::vector<Vec3> centroid;
  std::vector<std::vector<Vec3>> path;
  for (const Stroke* st : seq) {
    centroid.push_back(st->centroid());
    path.push_back(resampled_path(st->samples));
  }
  std::vector<Vec3> image;
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < seq.size(); ++i)
    for (std::size_t j = i + 1; j < seq.size(); ++j) {
      const Stroke& a = *seq[i];
      const Stroke& b = *seq[j];
      if (a.brush != b.brush || a.mode != b.mode) continue;
      const double r = std::max(a.radius, b.radius);
      if (r > 1.3 * std::min(a.radius, b.radius)) continue;
      const Vec3& ca = centroid[i];
      const Vec3& cb = centroid[j];
      if (!((cb - ca).norm() >= r)) continue;  // one place (a re-brush), or not finite
      const Plane p = bisector(ca, cb);
      image.clear();
      for (const Vec3& x : path[i]) image.push_back(reflect(x, p));
      const double d = resampled_path_distance(image, path[j], a.mode == StrokeMode::Surface);
      if (d <= o.pair_radii * r) pairs.push_back({p, r, 1.0 - d / (o.pair_radii * r)});
    }
  if (pairs.empty()) return out;

  std::unique_ptr<SurfaceQuery> own;
  if (!surface && frame.current_mesh && !frame.current_mesh->positions.empty()) {
    own = std::make_unique<SurfaceQuery>(*frame.current_mesh);
    surface = own.get();
  }
  if (!surface || surface->empty()) return out;  // no body to be symmetric

  // The plane most pairs propose; none when another is proposed as often.
  const double cos_tol = std::cos(o.plane_angle_deg * kPi / 180.0);
  auto same = [&](const Pair& x, const Pair& y) {
    const double dot = x.plane.n.dot(y.plane.n);
    const double c = dot >= 0 ? y.plane.c : -y.plane.c;
    return std::abs(dot) >= cos_tol && std::abs(x.plane.c - c) <= o.plane_offset_radii * std::max(x.radius, y.radius);
  };
  // A pair of look-alike neighbours in a row (bumps, ribs, branches up a
  // trunk) mirror each other as well as a pair of legs does; what tells them
  // apart is the body: a plane of mirror pairs is one the shape itself is
  // mirrored about. Of up to 256 of its vertices, reflected, body_fraction
  // must lie within body_radii of its surface (not all: a swaying tail or
  // the limb being brushed is no counter-evidence).
  const std::vector<Vec3>& vertices = surface->mesh().positions;
  const std::size_t stride = std::max<std::size_t>(1, vertices.size() / 256);
  auto body_symmetric = [&](const Pair& p) {
    const std::size_t n = (vertices.size() + stride - 1) / stride;
    // Stops as soon as too many are off (or enough are on).
    const std::size_t allowed_off = n - std::min(n, static_cast<std::size_t>(std::ceil(o.body_fraction * static_cast<double>(n))));
    const double tol = o.body_radii * p.radius;
    std::size_t off = 0, on = 0;
    for (std::size_t v = 0; v < vertices.size(); v += stride) {
      const Vec3 x = reflect(vertices[v], p.plane);
      if (surface->closest(x).distance <= tol) ++on;
      else if (++off > allowed_off) return false;
      if (on + allowed_off >= n) return true;
    }
    return off <= allowed_off;
  };
  std::vector<int> support(pairs.size(), 0);
  for (std::size_t i = 0; i < pairs.size(); ++i)
    for (std::size_t j = 0; j < pairs.size(); ++j) support[i] += same(pairs[i], pairs[j]) ? 1 : 0;
  // Distinct planes (a representative pair each), most supported first; the
  // body tested for at most 8 of them.
  std::vector<std::size_t> planes;
  for (std::size_t i = 0; i < pairs.size(); ++i)
    if (std::none_of(planes.begin(), planes.end(), [&](std::size_t k) { return same(pairs[k], pairs[i]); }))
      planes.push_back(i);
  std::stable_sort(planes.begin(), planes.end(), [&](std::size_t a, std::size_t b) { return support[a] > support[b]; });
  if (planes.size() > 8) planes.resize(8);
  std::size_t best = pairs.size();
  for (std::size_t k : planes) {
    if (best < pairs.size() && support[k] < support[best]) break;
    if (!body_symmetric(pairs[k])) continue;
    if (best < pairs.size()) return out;  // two planes of the body, as well supported
    best = k;
  }
  if (best == pairs.size()) return out;
  // The plane: the mean of its pairs' (oriented alike), weighted by quality.
  Plane plane;
  {
    Vec3 n = Vec3::Zero();
    double c = 0, w = 0;
    int count = 0;
    for (const Pair& p : pairs) {
      if (!same(p, pairs[best])) continue;
      const double s = p.plane.n.dot(pairs[best].plane.n) >= 0 ? 1.0 : -1.0;
      n += p.quality * s * p.plane.n;
      c += p.quality * s * p.plane.c;
      w += p.quality;
      ++count;
    }
    if (!(w > 0) || !(n.norm() > 0)) return out;
    plane.n = n / n.norm();
    plane.c = c / n.norm();  // the mean offset, for the normalised normal
    out.score = w / count;
  }

  SuggestedStroke ss;
  ss.stroke = reflected(last, plane);
  // The last stroke on the plane: its image is itself.
  if (mirror_distance(ss.stroke, last) <= o.pair_radii * last.radius) {
    out.score = 0;
    return out;
  }
  ss.stroke.id = 0;
  ss.stroke.origin = StrokeOrigin::Hint;
  ss.stroke.has_origin = true;
  for (Sample& x : ss.stroke.samples) x.frame = frame.index;
  const double moved = detail::place_on_surface(ss.stroke, o.place_on_surface ? surface : nullptr);
  // Already brushed: a stroke of the frame overlaps the image (half its
  // samples within a radius: the partner, mirrored by hand, not exactly).
  std::vector<const Stroke*> existing;
  for (const Stroke* s : all)
    if (usable(*s)) existing.push_back(s);
  if (detail::overlaps_existing(ss.stroke, existing)) {
    out.score = 0;
    return out;
  }
  ss.confidence = std::clamp(out.score, 0.0, 1.0) * detail::placement_confidence(moved);
  ss.provenance.tool = SuggestionTool::BrushHintWithin;
  ss.provenance.source_frame = frame.index;
  ss.provenance.source_strokes = {last.id};
  out.score = ss.confidence;
  out.strokes.push_back(std::move(ss));
  return out;
}

}  // namespace autosculpt
