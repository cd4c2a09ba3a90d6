#include "autosculpt/similarity/synthetic.h"

#include "autosculpt/core/error.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>

namespace autosculpt::synthetic {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHeight = 4.0;

// Portable random numbers: std::mt19937's output is specified, the standard
// distributions are not.
struct Rng {
  std::mt19937 g;
  explicit Rng(std::uint32_t seed) : g(seed) {}
  double uniform() { return (static_cast<double>(g()) + 0.5) / 4294967296.0; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  int integer(int n) { return std::min(n - 1, static_cast<int>(uniform() * n)); }  // [0, n)
  double normal() { return std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * kPi * uniform()); }
  template <class T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[static_cast<std::size_t>(integer(static_cast<int>(i)))]);
  }
};

// The body: a surface of revolution around the z axis.
double body_radius(double z) { return 1.0 + 0.15 * std::sin(1.3 * z); }
Vec3 body_point(double theta, double z) {
  const double r = body_radius(z);
  return {r * std::cos(theta), r * std::sin(theta), z};
}
Vec3 body_normal(double theta, double z) {
  const double dr = 0.15 * 1.3 * std::cos(1.3 * z);
  return Vec3(std::cos(theta), std::sin(theta), -dr).normalized();
}

// A dense polyline with attributes, sampled by arc length into a stroke.
struct Curve {
  std::vector<Vec3> p, n;
  std::vector<double> pressure;
};

Stroke resample_dense(const Stroke& st, double spacing);

Stroke curve_to_stroke(const Curve& c, StrokeId id, BrushType b, double radius, double spacing) {
  Stroke dense;
  dense.brush = b;
  dense.radius = radius;
  for (std::size_t i = 0; i < c.p.size(); ++i) {
    Sample x;
    x.p = c.p[i];
    x.n = c.n[i];
    x.radius = radius;
    x.pressure = c.pressure[i];
    x.brush = b;
    dense.samples.push_back(x);
  }
  Stroke r = resample_dense(dense, spacing);
  r.id = id;
  r.mode = default_mode(b);
  return r;
}

Curve surface_curve(int n, const std::function<std::pair<double, double>(double)>& theta_z) {
  Curve c;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    const auto [th, z] = theta_z(t);
    c.p.push_back(body_point(th, z));
    c.n.push_back(body_normal(th, z));
    c.pressure.push_back(0.55 + 0.35 * std::sin(kPi * t));
  }
  return c;
}

// Point and attributes at arc length `s` along `st` (extrapolated linearly
// beyond the ends).
Sample sample_at(const Stroke& st, const std::vector<double>& arc, double s) {
  const std::size_t n = st.samples.size();
  if (n == 1) return st.samples[0];
  std::size_t k = static_cast<std::size_t>(std::upper_bound(arc.begin(), arc.end(), s) - arc.begin());
  k = std::clamp<std::size_t>(k, 1, n - 1);
  const double len = arc[k] - arc[k - 1];
  const double t = len > 0 ? (s - arc[k - 1]) / len : 0.0;
  const Sample& a = st.samples[k - 1];
  const Sample& b = st.samples[k];
  return lerp_sample(a, b, t);
}

std::vector<double> arc_lengths(const Stroke& st) {
  std::vector<double> arc(st.samples.size(), 0.0);
  for (std::size_t i = 1; i < st.samples.size(); ++i)
    arc[i] = arc[i - 1] + (st.samples[i].p - st.samples[i - 1].p).norm();
  return arc;
}

// The stroke between arc lengths s0 and s1 (may extend beyond the ends), at `spacing`.
Stroke slice(const Stroke& st, double s0, double s1, double spacing) {
  const std::vector<double> arc = arc_lengths(st);
  Stroke out = st;
  out.samples.clear();
  const int n = std::max(1, static_cast<int>(std::floor((s1 - s0) / spacing)));
  for (int i = 0; i <= n; ++i) out.samples.push_back(sample_at(st, arc, std::min(s1, s0 + i * spacing)));
  if ((s1 - s0) - n * spacing > 0.25 * spacing) out.samples.push_back(sample_at(st, arc, s1));
  return out;
}

Stroke concatenate(const Stroke& a, const Stroke& b) {
  Stroke out = a;
  out.samples.insert(out.samples.end(), b.samples.begin(), b.samples.end());
  return out;
}

Stroke resample_dense(const Stroke& st, double spacing) {
  return slice(st, 0.0, arc_lengths(st).back(), spacing);
}

Mat3 jacobian(Motion m, double amount, const Vec3& p) {
  Mat3 j;
  const double h = 1e-5;
  for (int k = 0; k < 3; ++k) {
    Vec3 e = Vec3::Zero();
    e[k] = h;
    j.col(k) = (move_point(m, amount, p + e) - move_point(m, amount, p - e)) / (2 * h);
  }
  return j;
}

}  // namespace

std::string to_string(Motion m) {
  switch (m) {
    case Motion::Rigid: return "rigid";
    case Motion::Bend: return "bend";
    case Motion::Twist: return "twist";
    case Motion::Growth: return "growth";
    case Motion::Wave: return "wave";
    case Motion::Joint: return "joint";
  }
  return "?";
}

Vec3 move_point(Motion m, double a, const Vec3& p) {
  switch (m) {
    case Motion::Rigid: {
      // 45 degrees about a tilted axis through the body's middle, and a shift
      // of about a body radius and a half.
      const Eigen::AngleAxisd r(a * kPi / 4.0, Vec3(0.3, 1.0, 0.2).normalized());
      const Vec3 c(0, 0, kHeight / 2);
      return r * (p - c) + c + a * Vec3(1.2, -0.6, 0.4);
    }
    case Motion::Bend: {
      // The axis bends into an arc in the x-z plane (about 80 degrees over the body).
      const double kappa = a * 0.35;
      if (std::abs(kappa) < 1e-12) return p;
      const double rho = 1.0 / kappa;
      const double phi = kappa * p.z();
      return {rho - (rho - p.x()) * std::cos(phi), p.y(), (rho - p.x()) * std::sin(phi)};
    }
    case Motion::Twist: {
      const double ang = a * (kPi / 2.0) * p.z() / kHeight;
      const double c = std::cos(ang), s = std::sin(ang);
      return {c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z()};
    }
    case Motion::Growth: {
      // Thicker towards the top and 25% longer: not a similarity transform.
      const double sr = 1.0 + a * 0.5 * p.z() / kHeight;
      return {sr * p.x(), sr * p.y(), p.z() * (1.0 + 0.25 * a)};
    }
    case Motion::Wave: {
      return {p.x() + a * 0.4 * std::sin(2.0 * kPi * p.z() / kHeight), p.y() + a * 0.2 * std::cos(kPi * p.z() / kHeight),
              p.z()};
    }
    case Motion::Joint: {
      // Above the joint's band the body turns rigidly by 60 degrees about a
      // horizontal axis through the joint (half the height); below it, it
      // stays; within +-1 (a body radius) of the joint the angle goes
      // smoothly from one to the other, as skinning blends an elbow (a
      // narrower band folds the inner side over itself).
      const double zj = 0.5 * kHeight, w = 1.0;
      const double t = std::clamp((p.z() - (zj - w)) / (2 * w), 0.0, 1.0);
      const double ang = a * (kPi / 3.0) * t * t * (3 - 2 * t);
      const Eigen::AngleAxisd r(ang, Vec3(0.2, 1.0, 0.0).normalized());
      const Vec3 c(0, 0, zj);
      return r * (p - c) + c;
    }
  }
  return p;
}

void move_stroke(Stroke& s, Motion m, double amount) {
  for (Sample& x : s.samples) {
    const Mat3 j = jacobian(m, amount, x.p);
    const Vec3 n = j.inverse().transpose() * x.n;
    if (n.norm() > 0) x.n = n.normalized();
    x.p = move_point(m, amount, x.p);
  }
}


Stroke resample_stroke(const Stroke& st, double spacing) {
  if (st.samples.size() < 2 || !(spacing > 0)) return st;
  const double len = arc_lengths(st).back();
  return slice(st, 0.0, len, spacing);
}

void reindex(Keyframe& f) {
  int k = 0;
  for (Stroke* s : f.strokes()) {
    for (std::size_t i = 0; i < s->samples.size(); ++i) {
      s->samples[i].frame = f.index;
      s->samples[i].stroke = k;
      s->samples[i].index = static_cast<int>(i);
      s->samples[i].brush = s->brush;
    }
    ++k;
  }
}

namespace {

// F(k-1) as units: a unit is brushed as consecutive strokes (a cluster, a split pair).
struct Creature {
  std::vector<std::vector<Stroke>> units;
  std::vector<int> split_units;  // units holding a stroke brushed in two halves
};

Creature build_creature(const CreatureOptions& o) {
  Rng rng(o.seed * 2654435761u + 17u);
  const double r = o.radius;
  const double h = o.spacing * r;
  Creature c;
  StrokeId id = 1;
  const int dense = 400;

  const double cluster_offset = rng.uniform(0, 2 * kPi);
  for (int k = 0; k < o.clusters; ++k) {
    std::vector<Stroke> unit;
    const double th0 = cluster_offset + 2 * kPi * k / std::max(1, o.clusters) + rng.uniform(-0.3, 0.3);
    const double zc = rng.uniform(1.4, 2.6);
    const BrushType b = k % 2 == 0 ? BrushType::Draw : BrushType::Crease;
    for (int m = 0; m < o.strokes_per_cluster; ++m) {
      const double th = th0 + m * 1.25 * r / body_radius(zc);
      const double len = rng.uniform(1.0, 2.2);
      const double z0 = zc - len / 2 + rng.uniform(-0.3, 0.3);
      const double phase = rng.uniform(0, 2 * kPi);
      const Curve cv = surface_curve(dense, [&](double t) {
        return std::make_pair(th + 0.03 * std::sin(2 * kPi * t + phase), z0 + len * t);
      });
      unit.push_back(curve_to_stroke(cv, id++, b, r, h));
    }
    c.units.push_back(std::move(unit));
  }
  for (int k = 0; k < o.rings; ++k) {
    const double z = 0.5 + (kHeight - 1.0) * (k + rng.uniform(0.1, 0.9)) / std::max(1, o.rings);
    const double th0 = rng.uniform(0, 2 * kPi);
    const double span = rng.uniform(kPi, 1.6 * kPi);
    const Curve cv = surface_curve(dense, [&](double t) { return std::make_pair(th0 + span * t, z + 0.08 * std::sin(3 * kPi * t)); });
    c.units.push_back({curve_to_stroke(cv, id++, BrushType::Clay, r, h)});
  }
  for (int k = 0; k < o.dabs; ++k) {
    const double th = rng.uniform(0, 2 * kPi), z = rng.uniform(0.4, kHeight - 0.4);
    const double dir = rng.uniform(0, 2 * kPi);
    const double len = rng.uniform(2.0, 4.0) * h;
    const Curve cv = surface_curve(40, [&](double t) {
      return std::make_pair(th + len * t * std::cos(dir) / body_radius(z), z + len * t * std::sin(dir));
    });
    c.units.push_back({curve_to_stroke(cv, id++, BrushType::Inflate, r, h)});
  }
  for (int k = 0; k < o.tentacles; ++k) {
    const double th = rng.uniform(0, 2 * kPi), z = rng.uniform(0.8, kHeight - 0.8);
    const Vec3 base = body_point(th, z);
    const Vec3 n0 = body_normal(th, z);
    const Vec3 side = Vec3(-std::sin(th), std::cos(th), 0.0);
    const double len = rng.uniform(0.6, 1.4), bend = rng.uniform(-0.5, 0.5);
    Curve cv;
    for (int i = 0; i <= dense; ++i) {
      const double t = static_cast<double>(i) / dense;
      cv.p.push_back(base + len * t * n0 + bend * len * t * t * side);
      cv.n.push_back(n0);
      cv.pressure.push_back(0.9 - 0.4 * t);
    }
    c.units.push_back({curve_to_stroke(cv, id++, BrushType::SnakeHook, r, h)});
  }
  for (int k = 0; k < o.split_strokes; ++k) {
    const double th = rng.uniform(0, 2 * kPi);
    const double z0 = rng.uniform(0.3, 0.8), z1 = rng.uniform(3.0, 3.6);
    const double zm = 0.5 * (z0 + z1) + rng.uniform(-0.3, 0.3), gap = 0.5 * r;
    std::vector<Stroke> unit;
    for (int half = 0; half < 2; ++half) {
      const double a = half == 0 ? z0 : zm + gap / 2, b = half == 0 ? zm - gap / 2 : z1;
      const Curve cv = surface_curve(dense, [&](double t) { return std::make_pair(th, a + (b - a) * t); });
      unit.push_back(curve_to_stroke(cv, id++, BrushType::Draw, r, h));
    }
    c.split_units.push_back(static_cast<int>(c.units.size()));
    c.units.push_back(std::move(unit));
  }
  // A natural brushing order: units in a random order, strokes of a unit together.
  std::vector<std::size_t> order(c.units.size());
  std::iota(order.begin(), order.end(), 0);
  rng.shuffle(order);
  Creature shuffled;
  std::vector<int> where(c.units.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    where[order[k]] = static_cast<int>(k);
    shuffled.units.push_back(c.units[order[k]]);
  }
  for (int u : c.split_units) shuffled.split_units.push_back(where[static_cast<std::size_t>(u)]);
  return shuffled;
}

}  // namespace

Keyframe make_creature(const CreatureOptions& o) {
  Keyframe f;
  f.index = 0;
  for (const auto& unit : build_creature(o).units)
    for (const Stroke& s : unit) f.operations.emplace_back(s);
  reindex(f);
  return f;
}

FramePair make_frame_pair(const CreatureOptions& co, const FramePairOptions& o) {
  const Creature c = build_creature(co);
  Rng rng(o.seed * 2246822519u + co.seed * 3266489917u + 7u);
  FramePair fp;
  fp.source.index = 0;
  fp.current.index = 1;
  std::vector<const Stroke*> src;
  std::vector<int> unit_first;  // position of each unit's first stroke
  for (const auto& unit : c.units) {
    unit_first.push_back(static_cast<int>(src.size()));
    for (const Stroke& s : unit) {
      fp.source.operations.emplace_back(s);
      src.push_back(&s);
    }
  }
  reindex(fp.source);
  const int n = static_cast<int>(src.size());

  // Items to brush in F(k): one source stroke, or (merge) both halves of a split pair.
  std::vector<std::vector<int>> items;
  std::vector<char> taken(static_cast<std::size_t>(n), 0);
  const int want = std::max(2, static_cast<int>(std::lround(o.brushed_fraction * n)));
  int count = 0;
  if (o.merge)
    for (int u : c.split_units) {
      const int a = unit_first[static_cast<std::size_t>(u)];
      items.push_back({a, a + 1});
      taken[static_cast<std::size_t>(a)] = taken[static_cast<std::size_t>(a) + 1] = 1;
      count += 2;
    }
  std::vector<int> pool;
  for (int i = 0; i < n; ++i)
    if (!taken[static_cast<std::size_t>(i)]) pool.push_back(i);
  rng.shuffle(pool);
  for (int i : pool) {
    if (count >= want) break;
    items.push_back({i});
    ++count;
  }
  // Keep F(k-1)'s order unless shuffling.
  std::sort(items.begin(), items.end());
  if (o.shuffle) rng.shuffle(items);

  const double r = co.radius;
  const double h = co.spacing * r * o.spacing_ratio;
  StrokeId id = 1001;
  for (const auto& item : items) {
    Stroke base = *src[static_cast<std::size_t>(item[0])];
    if (item.size() == 2) base = concatenate(base, *src[static_cast<std::size_t>(item[1])]);
    const double len = arc_lengths(base).back();
    // Where the user starts and stops differs a little from last time.
    const double trim = 4.0 * o.noise * r;
    double s0 = rng.uniform(-trim, trim), s1 = len + rng.uniform(-trim, trim);
    if (s1 - s0 < 0.5 * len) { s0 = 0; s1 = len; }
    if (o.trim > 0) {
      s0 += rng.uniform(-0.5, 0.5) * o.trim * len;
      s1 += rng.uniform(-0.5, 0.5) * o.trim * len;
      if (s1 - s0 < 0.25 * len) { s0 = 0; s1 = len; }
    }
    if (base.samples.size() < 2) { s0 = 0; s1 = 0; }
    Stroke st = base.samples.size() < 2 ? base : slice(base, s0, s1, h);
    const double rs = 1.0 + 0.1 * o.noise * rng.normal();
    st.radius *= rs;
    for (Sample& x : st.samples) {
      x.p += o.noise * r * Vec3(rng.normal(), rng.normal(), rng.normal());
      x.pressure = std::clamp(x.pressure + 0.1 * o.noise * rng.normal(), 0.0, 1.0);
      x.radius *= rs;
    }
    if (o.radius_change > 0) {
      const double f = rng.uniform(1.0 - o.radius_change, 1.0 + o.radius_change);
      const double fp = rng.uniform(1.0 - o.radius_change, 1.0 + o.radius_change);
      st.radius *= f;
      for (Sample& x : st.samples) {
        x.radius *= f;
        x.pressure = std::clamp(x.pressure * fp, 0.0, 1.0);
      }
    }
    if (o.reverse > 0 && rng.uniform() < o.reverse) std::reverse(st.samples.begin(), st.samples.end());
    move_stroke(st, o.motion, o.amount);
    std::vector<Stroke> parts{st};
    if (o.split > 0 && st.samples.size() >= 4 && rng.uniform() < o.split) {
      const std::size_t cut = std::clamp<std::size_t>(
          static_cast<std::size_t>(std::lround(rng.uniform(0.35, 0.65) * static_cast<double>(st.samples.size()))), 2,
          st.samples.size() - 2);
      Stroke a = st, b = st;
      a.samples.assign(st.samples.begin(), st.samples.begin() + static_cast<std::ptrdiff_t>(cut));
      b.samples.assign(st.samples.begin() + static_cast<std::ptrdiff_t>(cut), st.samples.end());
      parts = {a, b};
    }
    for (Stroke& p : parts) {
      p.id = id++;
      fp.current.operations.emplace_back(p);
      fp.truth.push_back(item);
    }
  }
  // New detail: short longitudinal strokes on the body, away from every source stroke.
  for (int k = 0; k < o.new_strokes; ++k) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const double th = rng.uniform(0, 2 * kPi), z0 = rng.uniform(0.3, 3.0), z1 = z0 + rng.uniform(0.4, 0.9);
      const Curve cv = surface_curve(40, [&](double t) { return std::make_pair(th, z0 + (z1 - z0) * t); });
      Stroke st = curve_to_stroke(cv, 0, BrushType::Draw, r, h);
      double d = std::numeric_limits<double>::infinity();
      for (const Sample& x : st.samples)
        for (const Stroke* s : src)
          for (const Sample& y : s->samples) d = std::min(d, (x.p - y.p).norm());
      if (d < 3.0 * r) continue;
      move_stroke(st, o.motion, o.amount);
      st.id = id++;
      // Brushed somewhere among the re-brushed strokes.
      const std::size_t at = static_cast<std::size_t>(rng.integer(static_cast<int>(fp.current.operations.size()) + 1));
      fp.current.operations.insert(fp.current.operations.begin() + static_cast<std::ptrdiff_t>(at), Operation(st));
      fp.truth.insert(fp.truth.begin() + static_cast<std::ptrdiff_t>(at), std::vector<int>{});
      break;
    }
  }
  reindex(fp.current);
  return fp;
}

TriangleMesh make_body_mesh(int rings, int segments) {
  if (rings < 1 || segments < 3) throw Error("make_body_mesh: needs at least 1 ring and 3 segments");
  TriangleMesh m;
  auto r_of = [](double z) { return 1.0 + 0.15 * std::sin(1.3 * z); };
  std::vector<std::pair<double, double>> profile;  // (z, radius)
  const int cap = rings / 6 + 2;
  const double r0 = r_of(0), r1 = r_of(4);
  for (int k = 1; k < cap; ++k) {
    const double a = 0.5 * M_PI * k / cap;
    profile.push_back({-r0 * std::cos(a), r0 * std::sin(a)});
  }
  for (int k = 0; k <= rings; ++k) {
    const double z = 4.0 * k / rings;
    profile.push_back({z, r_of(z)});
  }
  for (int k = cap - 1; k >= 1; --k) {
    const double a = 0.5 * M_PI * k / cap;
    profile.push_back({4.0 + r1 * std::cos(a), r1 * std::sin(a)});
  }
  m.positions.push_back(Vec3(0, 0, -r0));
  for (const auto& [z, r] : profile)
    for (int j = 0; j < segments; ++j) {
      const double t = 2 * M_PI * j / segments;
      m.positions.push_back(Vec3(r * std::cos(t), r * std::sin(t), z));
    }
  m.positions.push_back(Vec3(0, 0, 4.0 + r1));
  const int nr = static_cast<int>(profile.size());
  auto v = [segments](int ring, int j) { return 1 + ring * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) m.triangles.push_back({0, v(0, j + 1), v(0, j)});
  for (int k = 0; k + 1 < nr; ++k)
    for (int j = 0; j < segments; ++j) {
      m.triangles.push_back({v(k, j), v(k, j + 1), v(k + 1, j + 1)});
      m.triangles.push_back({v(k, j), v(k + 1, j + 1), v(k + 1, j)});
    }
  const int top = static_cast<int>(m.positions.size()) - 1;
  for (int j = 0; j < segments; ++j) m.triangles.push_back({v(nr - 1, j), v(nr - 1, j + 1), top});
  m.compute_vertex_normals();
  return m;
}

}  // namespace autosculpt::synthetic
