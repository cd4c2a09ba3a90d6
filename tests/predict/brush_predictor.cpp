// The semi-causal brush predictor (brush_predictor.h, predictor.h) on frame
// pairs where the truth is known (similarity/synthetic.h).
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <set>

#include "autosculpt/mesh/closest_point.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/predict/brush_predictor.h"
#include "autosculpt/predict/deformation_graph.h"
#include "autosculpt/predict/predictor.h"
#include "autosculpt/similarity/synthetic.h"

using namespace autosculpt;
namespace syn = autosculpt::synthetic;

namespace {

// A two-frame session from a synthetic pair: F(k-1) on the body, F(k) on the
// moved body (own shape) or on a bare copy of F(k-1)'s shape.
Session pair_session(syn::Motion motion, double brushed, bool own_shape, double scale = 1.0,
                     std::uint32_t seed = 3, int own_rings = 32) {
  syn::CreatureOptions co;
  co.seed = seed;
  syn::FramePairOptions fo;
  fo.motion = motion;
  fo.brushed_fraction = brushed;
  fo.shuffle = true;
  fo.seed = seed + 100;
  syn::FramePair pair = syn::make_frame_pair(co, fo);
  Eigen::Affine3d S = Eigen::Affine3d::Identity();
  S.linear() *= scale;
  for (Stroke* s : pair.source.strokes()) transform_stroke(*s, S);
  for (Stroke* s : pair.current.strokes()) transform_stroke(*s, S);
  TriangleMesh body = syn::make_body_mesh(32, 32);
  for (Vec3& p : body.positions) p = S * p;
  body.compute_vertex_normals();
  pair.source.index = 0;
  pair.current.index = 1;
  pair.source.start.kind = StartShape::Kind::Mesh;
  pair.source.start.mesh.kind = MeshRef::Kind::Inline;
  pair.source.start.mesh.mesh = std::make_shared<const TriangleMesh>(body);
  pair.current.start.kind = StartShape::Kind::Copy;
  pair.current.start.copy_of = 0;
  if (own_shape) {
    TriangleMesh moved = syn::make_body_mesh(own_rings, own_rings);
    for (Vec3& p : moved.positions) p = S * syn::move_point(motion, fo.amount, p);
    moved.compute_vertex_normals();
    pair.current.mesh.kind = MeshRef::Kind::Inline;
    pair.current.mesh.mesh = std::make_shared<const TriangleMesh>(moved);
  }
  Session s;
  s.frames = {pair.source, pair.current};
  s.reindex();
  s.resolve_meshes();
  return s;
}

// Mean distance of each hint to its source stroke moved by the true motion,
// relative to the scene's extent.
double mean_error(const Session& s, const Hints& h, syn::Motion motion) {
  Box3 box;
  for (const Stroke* st : s.frames[0].strokes())
    for (const Sample& x : st->samples) box.extend(x.p);
  double sum = 0;
  int n = 0;
  for (const StrokeHint& hint : h.hints) {
    const Stroke* src = nullptr;
    for (const Stroke* st : s.frames[0].strokes())
      if (st->id == hint.source) src = st;
    REQUIRE(src != nullptr);
    // A hint is the source stroke or (the part F(k) has not covered yet) a
    // run of its samples: compared at the offset that fits best.
    REQUIRE(!hint.samples.empty());
    REQUIRE(hint.samples.size() <= src->samples.size());
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + hint.samples.size() <= src->samples.size(); ++k) {
      double e = 0;
      for (std::size_t i = 0; i < hint.samples.size(); ++i)
        e += (hint.samples[i].p - syn::move_point(motion, 1.0, src->samples[k + i].p)).norm();
      best = std::min(best, e);
    }
    sum += best;
    n += static_cast<int>(hint.samples.size());
  }
  return n ? sum / n / box.diagonal().norm() : 0.0;
}

}  // namespace

TEST_CASE("semi-causal: no hint for a source stroke already matched, every hint well formed", "[predict]") {
  const Session s = pair_session(syn::Motion::Bend, 0.4, true);
  const Hints h = predict(s, 1);
  CHECK(h.method == "semi-causal");
  REQUIRE(!h.matches.empty());
  REQUIRE(!h.hints.empty());
  std::set<StrokeId> matched;
  for (const StrokeMatch& m : h.matches) matched.insert(m.source);
  std::set<StrokeId> hinted;
  for (const StrokeHint& hint : h.hints) {
    CHECK(matched.count(hint.source) == 0);
    CHECK(hinted.insert(hint.source).second);  // one hint per source stroke
    CHECK(hint.confidence >= 0.0);
    CHECK(hint.confidence <= 1.0);
    CHECK(hint.radius > 0.0);
    for (const Sample& x : hint.samples) {
      CHECK(x.p.allFinite());
      CHECK(x.frame == 1);
    }
  }
  // Every source stroke is hinted, or re-brushed by a stroke of F(k) (as its
  // primary match, listed, or as the second half of a merge, not listed: a
  // hints file lists one match per stroke).
  const std::size_t total = s.frames[0].strokes().size(), current = s.frames[1].strokes().size();
  CHECK(matched.size() + hinted.size() <= total);
  CHECK(hinted.size() + 2 * current >= total);
}

TEST_CASE("semi-causal: surface hints lie on F(k)'s surface, freeform hints start on it", "[predict]") {
  const Session s = pair_session(syn::Motion::Bend, 0.4, true);
  const Hints h = predict(s, 1);
  const SurfaceQuery surface(*s.frames[1].current_mesh);
  int freeform = 0;
  for (const StrokeHint& hint : h.hints) {
    if (hint.mode == StrokeMode::Surface) {
      for (const Sample& x : hint.samples) CHECK(surface.closest(x.p).distance <= 1e-3 * x.radius);
    } else {
      ++freeform;
      CHECK(surface.closest(hint.samples.front().p).distance <= 1e-3 * hint.samples.front().radius);
    }
  }
  CHECK(freeform > 0);
}

TEST_CASE("BrushPredictor::target_surface: the query of the mesh the last update indexed, no other", "[predict]") {
  const Session s = pair_session(syn::Motion::Bend, 0.4, true);
  BrushPredictor p;
  p.set_source(s.frames[0]);
  const std::shared_ptr<const TriangleMesh>& mesh = s.frames[1].current_mesh;
  CHECK(p.target_surface(mesh) == nullptr);  // nothing predicted yet
  p.predict(s.frames[1]);
  const SurfaceQuery* q = p.target_surface(mesh);
  REQUIRE(q != nullptr);
  CHECK(q->mesh().triangles == mesh->triangles);
  CHECK(q->mesh().positions == mesh->positions);
  // Another mesh object (even with the same contents) is not the one indexed.
  CHECK(p.target_surface(std::make_shared<const TriangleMesh>(*mesh)) == nullptr);
  CHECK(p.target_surface(nullptr) == nullptr);
  p.set_source(s.frames[0]);
  CHECK(p.target_surface(mesh) == nullptr);  // forgotten with the state
}

TEST_CASE("E_sculpt alone pulls a point onto its target within 1e-3 of the radius", "[predict][deformation]") {
  // A freeform stroke leaving a surface; its first sample must land on a point
  // 0.3 away; nothing else is constrained.
  std::vector<Vec3> pts;
  for (int i = 0; i < 30; ++i) pts.push_back(Vec3(0.05 * i, 0.02 * std::sin(0.4 * i), 0.1 * i));
  const double radius = 0.1;
  DeformationSolver solver;
  solver.set_source(pts);
  DeformationSolveOptions o;  // converged schedule
  const Vec3 target = pts[0] + Vec3(0.3, -0.1, 0.05);
  solver.solve({}, {{0, target}}, o);
  CHECK((solver.deformed_point(0) - target).norm() <= 1e-3 * radius);
  // The rest of the stroke follows rigidly (E_rigid, E_reg): it keeps its length.
  CHECK((solver.deformed_point(29) - solver.deformed_point(0)).norm() ==
        Approx((pts[29] - pts[0]).norm()).epsilon(1e-3));
}

TEST_CASE("semi-causal: deterministic output", "[predict]") {
  const Session s = pair_session(syn::Motion::Twist, 0.4, true);
  const Hints a = predict(s, 1);
  const Hints b = predict(s, 1);
  REQUIRE(a.hints.size() == b.hints.size());
  for (std::size_t k = 0; k < a.hints.size(); ++k) {
    CHECK(a.hints[k].source == b.hints[k].source);
    CHECK(a.hints[k].confidence == b.hints[k].confidence);
    REQUIRE(a.hints[k].samples.size() == b.hints[k].samples.size());
    for (std::size_t i = 0; i < a.hints[k].samples.size(); ++i) CHECK(a.hints[k].samples[i].p == b.hints[k].samples[i].p);
  }
}

TEST_CASE("semi-causal: a x1000 scene gives x1000 hints", "[predict]") {
  for (bool own : {true, false}) {
    const Session s1 = pair_session(syn::Motion::Bend, 0.4, own, 1.0);
    const Session sk = pair_session(syn::Motion::Bend, 0.4, own, 1000.0);
    const Hints a = predict(s1, 1);
    const Hints b = predict(sk, 1);
    REQUIRE(a.hints.size() == b.hints.size());
    REQUIRE(!a.hints.empty());
    double worst = 0;
    for (std::size_t k = 0; k < a.hints.size(); ++k) {
      REQUIRE(a.hints[k].source == b.hints[k].source);
      CHECK(b.hints[k].radius == Approx(1000.0 * a.hints[k].radius).epsilon(1e-6));
      for (std::size_t i = 0; i < a.hints[k].samples.size(); ++i)
        worst = std::max(worst, (1000.0 * a.hints[k].samples[i].p - b.hints[k].samples[i].p).norm());
    }
    // Relative to the scene's size (the body is about 6 units across).
    CHECK(worst <= 1e-6 * 1000.0 * 6.0);
  }
}

TEST_CASE("semi-causal: an empty F(k) gets F(k-1)'s strokes moved by its manipulation", "[predict]") {
  Session s;
  Keyframe a;
  a.index = 0;
  a.start.kind = StartShape::Kind::Base;
  const TriangleMesh sphere = make_icosphere(3);
  // Surface strokes through mesh vertices (exactly on the surface).
  StrokeId id = 1;
  for (int k = 0; k < 4; ++k) {
    Stroke st;
    st.id = id++;
    st.brush = k % 2 ? BrushType::Clay : BrushType::Draw;
    st.radius = 0.1;
    for (int i = 0; i < 8; ++i) {
      Sample x;
      const double th = 0.3 * i + 1.2 * k, ph = 0.4 + 0.25 * k;
      x.p = Vec3(std::cos(th) * std::sin(ph), std::sin(th) * std::sin(ph), std::cos(ph));
      x.p = SurfaceQuery(sphere).closest(x.p).point;
      x.n = x.p.normalized();
      x.radius = 0.1;
      st.samples.push_back(x);
    }
    a.operations.emplace_back(st);
  }
  Keyframe b;
  b.index = 1;
  b.start.kind = StartShape::Kind::Copy;
  b.start.copy_of = 0;
  Manipulation m;
  m.id = 100;
  m.op = ManipulationOp::Rotate;
  m.axis = Vec3(0.3, 1.0, 0.2).normalized();
  m.angle = 0.7;
  m.center = Vec3(0.2, 0, 0);
  b.operations.emplace_back(m);
  s.base.kind = MeshRef::Kind::Inline;
  s.base.mesh = std::make_shared<const TriangleMesh>(sphere);
  s.frames = {a, b};
  s.reindex();
  s.resolve_meshes();
  const Eigen::Affine3d M = m.transform(Vec3::Zero());
  for (const char* method : {"semi-causal", "causal", "identity"}) {
    PredictOptions o;
    o.method = *parse_prediction_method(method);
    const Hints h = predict(s, 1, o);
    INFO(method);
    REQUIRE(h.hints.size() == 4);
    CHECK(h.matches.empty());
    for (const StrokeHint& hint : h.hints) {
      const Stroke* src = s.frames[0].strokes()[static_cast<std::size_t>(hint.source - 1)];
      for (std::size_t i = 0; i < hint.samples.size(); ++i)
        CHECK((hint.samples[i].p - M * src->samples[i].p).norm() <= 1e-3 * src->radius);
    }
  }
}

TEST_CASE("semi-causal: one-sample strokes, one brush type and degenerate meshes", "[predict]") {
  SECTION("one-sample strokes") {
    Session s = pair_session(syn::Motion::Rigid, 0.4, true);
    for (Keyframe& f : s.frames)
      for (Operation& op : f.operations)
        if (auto* st = std::get_if<Stroke>(&op)) st->samples.resize(1);
    s.reindex();
    const Hints h = predict(s, 1);
    for (const StrokeHint& hint : h.hints) {
      REQUIRE(hint.samples.size() == 1);
      CHECK(hint.samples[0].p.allFinite());
    }
  }
  SECTION("one brush type") {
    Session s = pair_session(syn::Motion::Bend, 0.4, true);
    for (Keyframe& f : s.frames)
      for (Operation& op : f.operations)
        if (auto* st = std::get_if<Stroke>(&op)) {
          st->brush = BrushType::Draw;
          st->mode = StrokeMode::Surface;
          for (Sample& x : st->samples) x.brush = BrushType::Draw;
        }
    s.reindex();
    const Hints h = predict(s, 1);
    CHECK(!h.matches.empty());
    CHECK(h.matches.size() + h.hints.size() <= s.frames[0].strokes().size());
    CHECK(h.hints.size() + 2 * s.frames[1].strokes().size() >= s.frames[0].strokes().size());
  }
  SECTION("empty and collapsed meshes") {
    Session s = pair_session(syn::Motion::Bend, 0.4, true);
    TriangleMesh flat = *s.frames[1].current_mesh;
    for (Vec3& p : flat.positions) p = Vec3(p.x(), 0, 0);  // every triangle degenerate
    s.frames[1].current_mesh = std::make_shared<const TriangleMesh>(flat);
    Hints h = predict(s, 1);
    for (const StrokeHint& hint : h.hints)
      for (const Sample& x : hint.samples) CHECK(x.p.allFinite());
    s.frames[1].current_mesh = std::make_shared<const TriangleMesh>();
    s.frames[0].current_mesh = std::make_shared<const TriangleMesh>();
    h = predict(s, 1);
    for (const StrokeHint& hint : h.hints)
      for (const Sample& x : hint.samples) CHECK(x.p.allFinite());
  }
  SECTION("F(k) at another resolution, partly collapsed, with zero and flipped normals") {
    // The plane targets' normals come from this mesh: zero ones fall back to
    // point targets, flipped ones are the same planes.
    Session s = pair_session(syn::Motion::Bend, 0.4, true, 1.0, 3, 23);
    TriangleMesh m = *s.frames[1].current_mesh;
    for (std::size_t t = 0; t < m.triangles.size(); t += 3) {
      const auto& tri = m.triangles[t];
      m.positions[static_cast<std::size_t>(tri[1])] = m.positions[static_cast<std::size_t>(tri[0])];
    }
    m.compute_vertex_normals();
    for (std::size_t v = 0; v < m.normals.size(); v += 2) m.normals[v] = v % 4 ? Vec3::Zero() : Vec3(-m.normals[v]);
    s.frames[1].current_mesh = std::make_shared<const TriangleMesh>(m);
    const Hints h = predict(s, 1);
    CHECK(!h.hints.empty());
    for (const StrokeHint& hint : h.hints)
      for (const Sample& x : hint.samples) CHECK(x.p.allFinite());
  }
}

TEST_CASE("F(k)'s own shape helps the prediction, and a bare F(k) changes nothing", "[predict]") {
  // Few strokes brushed: the registration of F(k-1)'s surface onto F(k)'s
  // carries the motion where the user has not brushed yet.
  for (syn::Motion motion : {syn::Motion::Bend, syn::Motion::Growth}) {
    const Session s = pair_session(motion, 0.2, true);
    BrushPredictorOptions with, without;
    without.use_target_shape = false;
    BrushPredictor pw(with), po(without);
    pw.set_source(s.frames[0]);
    po.set_source(s.frames[0]);
    const double e_with = mean_error(s, pw.predict(s.frames[1]), motion);
    const double e_without = mean_error(s, po.predict(s.frames[1]), motion);
    INFO(syn::to_string(motion) << ": with " << e_with << ", without " << e_without);
    CHECK(e_with < e_without);
  }
  // Bare F(k): the option has nothing to use, the hints are the same.
  const Session bare = pair_session(syn::Motion::Bend, 0.4, false);
  BrushPredictorOptions with, without;
  without.use_target_shape = false;
  BrushPredictor pw(with), po(without);
  pw.set_source(bare.frames[0]);
  po.set_source(bare.frames[0]);
  const Hints a = pw.predict(bare.frames[1]), b = po.predict(bare.frames[1]);
  REQUIRE(a.hints.size() == b.hints.size());
  for (std::size_t k = 0; k < a.hints.size(); ++k)
    for (std::size_t i = 0; i < a.hints[k].samples.size(); ++i) CHECK(a.hints[k].samples[i].p == b.hints[k].samples[i].p);
}

TEST_CASE("F(k) at another resolution: its surface held by plane targets helps, finite, deterministic, scale-free",
          "[predict]") {
  // No surface correspondence (other triangles): without the plane targets
  // the unbrushed strokes follow the handles only.
  for (syn::Motion motion : {syn::Motion::Bend, syn::Motion::Growth, syn::Motion::Wave}) {
    double with_sum = 0, without_sum = 0;
    for (std::uint32_t seed : {3u, 4u, 5u}) {
      const Session s = pair_session(motion, 0.4, true, 1.0, seed, 23);
      BrushPredictorOptions with, without;
      without.surface_planes = false;
      BrushPredictor pw(with), po(without);
      pw.set_source(s.frames[0]);
      po.set_source(s.frames[0]);
      const Hints hw = pw.predict(s.frames[1]);
      for (const StrokeHint& hint : hw.hints)
        for (const Sample& x : hint.samples) REQUIRE(x.p.allFinite());
      with_sum += mean_error(s, hw, motion);
      without_sum += mean_error(s, po.predict(s.frames[1]), motion);
    }
    INFO(syn::to_string(motion) << ": with " << with_sum / 3 << ", without " << without_sum / 3);
    CHECK(with_sum < without_sum);
  }
  const Session s = pair_session(syn::Motion::Bend, 0.4, true, 1.0, 3, 23);
  const Session big = pair_session(syn::Motion::Bend, 0.4, true, 1000.0, 3, 23);
  const Hints a = predict(s, 1), b = predict(s, 1), c = predict(big, 1);
  REQUIRE(a.hints.size() == b.hints.size());
  REQUIRE(a.hints.size() == c.hints.size());
  REQUIRE(!a.hints.empty());
  for (std::size_t k = 0; k < a.hints.size(); ++k) {
    REQUIRE(a.hints[k].samples.size() == c.hints[k].samples.size());
    for (std::size_t i = 0; i < a.hints[k].samples.size(); ++i) {
      CHECK(a.hints[k].samples[i].p == b.hints[k].samples[i].p);
      CHECK((c.hints[k].samples[i].p - 1000.0 * a.hints[k].samples[i].p).norm() <= 1e-6 * 1000.0 * (1.0 + a.hints[k].samples[i].p.norm()));
    }
  }
}

TEST_CASE("partial pairs wait for the final level only where F(k)'s surface is evidence", "[predict][registration]") {
  auto hints_with = [](const Session& s, double cosine) {
    BrushPredictorOptions o;
    o.registration.partial_pair_cosine = cosine;
    BrushPredictor bp(o);
    bp.set_source(s.frames[0]);
    return bp.predict(s.frames[1]);
  };
  auto same = [](const Hints& a, const Hints& b) {
    if (a.hints.size() != b.hints.size()) return false;
    for (std::size_t k = 0; k < a.hints.size(); ++k) {
      if (a.hints[k].samples.size() != b.hints[k].samples.size()) return false;
      for (std::size_t i = 0; i < a.hints[k].samples.size(); ++i)
        if (a.hints[k].samples[i].p != b.hints[k].samples[i].p) return false;
    }
    return true;
  };
  // F(k) bare (no surface of its own): the option changes nothing.
  for (std::uint32_t seed : {3u, 4u}) {
    const Session bare = pair_session(syn::Motion::Twist, 0.4, false, 1.0, seed);
    CHECK(same(hints_with(bare, 0.95), hints_with(bare, 0.0)));
  }
  // F(k) at another resolution, twist: pooled over seeds, no worse, and it acts.
  double with_sum = 0, without_sum = 0;
  int changed = 0;
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    const Session s = pair_session(syn::Motion::Twist, 0.4, true, 1.0, seed, 23);
    const Hints w = hints_with(s, 0.95), wo = hints_with(s, 0.0);
    for (const StrokeHint& hint : w.hints)
      for (const Sample& x : hint.samples) REQUIRE(x.p.allFinite());
    changed += !same(w, wo);
    with_sum += mean_error(s, w, syn::Motion::Twist);
    without_sum += mean_error(s, wo, syn::Motion::Twist);
  }
  INFO("twist, other resolution, mean error: with " << with_sum / 6 << ", without " << without_sum / 6 << "; "
                                                    << changed << " of 6 seeds changed");
  CHECK(changed > 0);
  CHECK(with_sum <= without_sum);
}

TEST_CASE("frames posed afresh from the base: hints carry the relative pose, not the whole pose", "[predict]") {
  // F(k-1) and F(k) both start from the base; each holds its pose in its own
  // rotation. F(k-1)'s strokes were brushed on its posed shape.
  const TriangleMesh sphere = make_icosphere(3);
  Session s;
  s.base.kind = MeshRef::Kind::Inline;
  s.base.mesh = std::make_shared<const TriangleMesh>(sphere);
  auto rotation = [](StrokeId id, double angle) {
    Manipulation m;
    m.id = id;
    m.op = ManipulationOp::Rotate;
    m.axis = Vec3(0.2, 0.1, 1.0).normalized();
    m.angle = angle;
    m.center = Vec3::Zero();
    return m;
  };
  Keyframe a, b;
  a.index = 0;
  b.index = 1;
  const Manipulation ra = rotation(50, 0.4), rb = rotation(51, 0.9);
  a.operations.emplace_back(ra);
  const Eigen::Affine3d Ma = ra.transform(Vec3::Zero()), Mb = rb.transform(Vec3::Zero());
  const SurfaceQuery body(sphere);
  for (int k = 0; k < 3; ++k) {
    Stroke st;
    st.id = k + 1;
    st.radius = 0.1;
    for (int i = 0; i < 8; ++i) {
      Sample x;
      const double th = 0.3 * i + 2.0 * k, ph = 0.6 + 0.4 * k;
      const Vec3 p = body.closest(Vec3(std::cos(th) * std::sin(ph), std::sin(th) * std::sin(ph), std::cos(ph))).point;
      x.p = Ma * p;  // brushed on the posed shape
      x.n = (Ma.linear() * p).normalized();
      x.radius = 0.1;
      st.samples.push_back(x);
    }
    a.operations.emplace_back(st);
  }
  b.operations.emplace_back(rb);
  s.frames = {a, b};
  s.reindex();
  s.resolve_meshes();
  const Eigen::Affine3d relative = Mb * Ma.inverse();
  for (const char* method : {"semi-causal", "identity"}) {
    PredictOptions o;
    o.method = *parse_prediction_method(method);
    const Hints h = predict(s, 1, o);
    INFO(method);
    REQUIRE(h.hints.size() == 3);
    for (const StrokeHint& hint : h.hints) {
      const Stroke* src = s.frames[0].strokes()[static_cast<std::size_t>(hint.source - 1)];
      for (std::size_t i = 0; i < hint.samples.size(); ++i)
        CHECK((hint.samples[i].p - relative * src->samples[i].p).norm() <= 1e-3 * src->radius);
    }
  }
}

TEST_CASE("brush predictor: a source stroke without a hint is one F(k) has covered", "[brush_predictor]") {
  // Jittery re-brushed strokes scatter their best matches over the parallel
  // strokes of a cluster, so the matcher pairs strokes the user never brushed
  // again. A source stroke may go without a hint only when F(k)'s strokes of
  // its brush cover it where the deformation puts it.
  auto uncovered_without_hint = [](double coverage_fraction) {
    int uncovered = 0, without = 0;
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
      syn::CreatureOptions co;
      co.seed = seed;
      syn::FramePairOptions fo;
      fo.motion = syn::Motion::Rigid;
      fo.shuffle = true;
      fo.noise = 0.3;
      fo.seed = 100 + seed;
      syn::FramePair pair = syn::make_frame_pair(co, fo);
      pair.source.index = 0;
      pair.current.index = 1;
      BrushPredictorOptions o;
      o.registration.rounds = 0;  // the similarity's matching and its coverage check
      o.coverage_fraction = coverage_fraction;
      BrushPredictor bp(o);
      bp.set_source(pair.source);
      const Hints h = bp.predict(pair.current);
      std::set<StrokeId> hinted;
      for (const StrokeHint& x : h.hints) hinted.insert(x.source);
      const std::vector<const Stroke*> cur = static_cast<const Keyframe&>(pair.current).strokes();
      for (const Stroke* st : static_cast<const Keyframe&>(pair.source).strokes()) {
        if (hinted.count(st->id)) continue;
        ++without;
        int near = 0, n = 0;
        for (const Sample& x : st->samples) {
          const Vec3 q = bp.forward_deformation().deform(x.p);
          double best = 1e300;
          for (const Stroke* c : cur)
            if (c->brush == st->brush)
              for (const Sample& y : c->samples) best = std::min(best, (y.p - q).norm());
          ++n;
          // Sample distance, not the polyline's: half a spacing of slack.
          near += best <= 1.0 * std::max(x.radius, st->radius) + 0.5 * co.spacing * co.radius;
        }
        if (near < n / 2) ++uncovered;
      }
    }
    return std::pair<int, int>{uncovered, without};
  };
  const auto [trusting, without_trusting] = uncovered_without_hint(0.0);
  const auto [checked, without_checked] = uncovered_without_hint(0.5);
  CAPTURE(trusting, without_trusting, checked, without_checked);
  CHECK(trusting > 0);  // trusting the matcher alone leaves strokes without a hint that nobody brushed
  CHECK(checked == 0);
  CHECK(without_checked > 0);  // still no hint for the strokes that were brushed again
}

TEST_CASE("warm updates stroke by stroke end as accurate as one cold prediction", "[predict]") {
  // What the viewer does (one update per stroke, each warm from the last)
  // against what `autosculpt predict` does (one cold prediction of the whole
  // frame): both must be close to the truth, the warm path not worse by much.
  for (syn::Motion motion : {syn::Motion::Rigid, syn::Motion::Bend, syn::Motion::Twist}) {
    const Session s = pair_session(motion, 0.6, true);
    const Keyframe& full = s.frames[1];
    BrushPredictor cold;
    cold.set_source(s.frames[0]);
    const double e_cold = mean_error(s, cold.predict(full), motion);

    BrushPredictor warm;
    warm.set_source(s.frames[0]);
    Keyframe target = full;
    target.operations.clear();
    Hints last;
    int updates = 0;
    for (const Operation& op : full.operations) {
      target.operations.push_back(op);
      last = warm.predict(target);
      ++updates;
      for (const StrokeHint& h : last.hints)
        for (const Sample& x : h.samples) REQUIRE(x.p.allFinite());
    }
    REQUIRE(updates > 3);
    const double e_warm = mean_error(s, last, motion);
    INFO(syn::to_string(motion) << ": cold " << e_cold << ", warm " << e_warm << " (of the diagonal)");
    CHECK(e_cold < 0.02);
    CHECK(e_warm < 0.02);
    CHECK(e_warm < 1.5 * e_cold + 0.002);
  }
}

namespace {

// The frame pair of `fo` (creature seed `seed`), F(k-1) at timeline 0 and F(k) at 1.
syn::FramePair noisy_pair(syn::FramePairOptions fo, std::uint32_t seed) {
  syn::CreatureOptions co;
  co.seed = seed;
  fo.shuffle = true;
  fo.seed = 100 + seed;
  syn::FramePair pair = syn::make_frame_pair(co, fo);
  pair.source.index = 0;
  pair.current.index = 1;
  return pair;
}

struct PairScore {
  int right = 0, strokes = 0;     // F(k) strokes whose primary pair is one they re-brush
  int new_unpaired = 0, news = 0;  // strokes that re-brush nothing, left without a pair
};

PairScore score_pairs(const syn::FramePair& pair, const BrushPredictor& bp) {
  const auto src = static_cast<const Keyframe&>(pair.source).strokes();
  const auto cur = static_cast<const Keyframe&>(pair.current).strokes();
  PairScore sc;
  for (std::size_t c = 0; c < cur.size(); ++c) {
    int primary = -1;
    for (const StrokeMatch& m : bp.stroke_pairs())
      if (m.stroke == cur[c]->id) {
        for (std::size_t j = 0; j < src.size(); ++j)
          if (src[j]->id == m.source) primary = static_cast<int>(j);
        break;  // the primary pair comes first
      }
    const std::vector<int>& truth = pair.truth[c];
    if (truth.empty()) {
      ++sc.news;
      sc.new_unpaired += primary < 0;
      continue;
    }
    ++sc.strokes;
    for (int t : truth) sc.right += t == primary;
  }
  return sc;
}

}  // namespace

TEST_CASE("registration: reversed, trimmed, jittered, split and merged strokes pair with what they re-brush",
          "[predict][registration]") {
  struct Case {
    const char* name;
    syn::FramePairOptions fo;
    double min_share;
  };
  std::vector<Case> cases;
  syn::FramePairOptions a;
  a.reverse = 1.0;
  cases.push_back({"all brushed the other way", a, 0.95});
  syn::FramePairOptions b;
  b.trim = 0.5;
  cases.push_back({"ends trimmed or extended", b, 0.9});
  syn::FramePairOptions c;
  c.noise = 0.1;
  cases.push_back({"0.1-radius jitter", c, 0.9});
  syn::FramePairOptions d;
  d.split = 0.3;
  d.merge = true;
  cases.push_back({"split and merged", d, 0.95});
  syn::FramePairOptions e;
  e.radius_change = 0.3;
  cases.push_back({"radius and pressure +-30%", e, 0.95});
  for (const Case& k : cases) {
    PairScore total;
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
      const syn::FramePair pair = noisy_pair(k.fo, seed);
      BrushPredictor bp;
      bp.set_source(pair.source);
      bp.predict(pair.current);
      const PairScore sc = score_pairs(pair, bp);
      total.right += sc.right;
      total.strokes += sc.strokes;
    }
    INFO(k.name << ": " << total.right << " of " << total.strokes << " strokes paired right (rigid motion)");
    REQUIRE(total.strokes > 20);
    CHECK(total.right >= k.min_share * total.strokes);
  }
}

TEST_CASE("registration: strokes that re-brush nothing pull no handle", "[predict][registration]") {
  syn::FramePairOptions fo;
  fo.new_strokes = 4;
  PairScore total;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const syn::FramePair pair = noisy_pair(fo, seed);
    BrushPredictor bp;
    bp.set_source(pair.source);
    const Hints h = bp.predict(pair.current);
    const PairScore sc = score_pairs(pair, bp);
    total.new_unpaired += sc.new_unpaired;
    total.news += sc.news;
    // Hints::matches never names a new stroke either.
    const auto cur = static_cast<const Keyframe&>(pair.current).strokes();
    for (std::size_t c = 0; c < cur.size(); ++c)
      if (pair.truth[c].empty())
        for (const StrokeMatch& m : h.matches) CHECK(m.stroke != cur[c]->id);
  }
  INFO(total.new_unpaired << " of " << total.news << " new strokes without a pair");
  REQUIRE(total.news >= 10);
  CHECK(total.new_unpaired == total.news);
}

TEST_CASE("registration: no hint lies over a stroke the user has brushed, a half-brushed stroke gets its other half",
          "[predict][registration]") {
  // 0.3-radius jitter: the hard case for coverage.
  syn::FramePairOptions fo;
  fo.noise = 0.3;
  int over = 0, hints = 0;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const syn::FramePair pair = noisy_pair(fo, seed);
    BrushPredictor bp;
    bp.set_source(pair.source);
    const Hints h = bp.predict(pair.current);
    const auto cur = static_cast<const Keyframe&>(pair.current).strokes();
    for (const StrokeHint& hint : h.hints) {
      ++hints;
      int near = 0;
      for (const Sample& x : hint.samples) {
        double best = std::numeric_limits<double>::infinity();
        for (const Stroke* c : cur)
          if (c->brush == hint.brush)
            for (const Sample& y : c->samples) best = std::min(best, (x.p - y.p).norm());
        near += best <= 0.5 * hint.radius;
      }
      over += near * 2 > static_cast<int>(hint.samples.size());
    }
  }
  INFO(over << " of " << hints << " hints mostly over F(k)'s strokes");
  REQUIRE(hints > 30);
  CHECK(over == 0);

  // One long stroke of F(k-1) brushed again over its first half only.
  Keyframe a, b;
  a.index = 0;
  b.index = 1;
  for (int k = 0; k < 4; ++k) {
    Stroke s;
    s.id = static_cast<StrokeId>(k + 1);
    s.radius = 0.1;
    for (int i = 0; i <= 40; ++i) {
      Sample x;
      x.p = Vec3(0.05 * i, 0.4 * k, 0.05 * k * k);
      x.n = Vec3(0, 0, 1);
      x.radius = 0.1;
      s.samples.push_back(x);
    }
    a.operations.emplace_back(s);
    if (k == 0) continue;  // never brushed again
    Stroke t = s;
    t.id = static_cast<StrokeId>(k + 100);
    if (k == 2) t.samples.resize(21);  // its first half
    b.operations.emplace_back(t);
  }
  BrushPredictor bp;
  bp.set_source(a);
  const Hints h = bp.predict(b);
  const StrokeHint* half = nullptr;
  const StrokeHint* whole = nullptr;
  for (const StrokeHint& x : h.hints) {
    if (x.source == 3) half = &x;
    if (x.source == 1) whole = &x;
    CHECK(x.source != 2);
    CHECK(x.source != 4);
  }
  REQUIRE(whole != nullptr);
  CHECK(whole->samples.size() == 41);
  REQUIRE(half != nullptr);
  INFO("the hint for the half-brushed stroke has " << half->samples.size() << " samples");
  CHECK(half->samples.size() >= 15);
  CHECK(half->samples.size() <= 22);
  for (const Sample& x : half->samples) CHECK(x.p.x() >= 0.9);  // the second half, not the first
  for (const StrokeMatch& m : h.matches) CHECK(m.source != 3);  // a source with a hint is not reported matched
}

TEST_CASE("registration: the same input gives the same pairs and hints", "[predict][registration]") {
  syn::FramePairOptions fo;
  fo.motion = syn::Motion::Bend;
  fo.noise = 0.1;
  fo.reverse = 0.5;
  const syn::FramePair pair = noisy_pair(fo, 2);
  BrushPredictor p1, p2;
  p1.set_source(pair.source);
  p2.set_source(pair.source);
  const Hints h1 = p1.predict(pair.current), h2 = p2.predict(pair.current);
  REQUIRE(h1.hints.size() == h2.hints.size());
  for (std::size_t i = 0; i < h1.hints.size(); ++i) {
    CHECK(h1.hints[i].source == h2.hints[i].source);
    REQUIRE(h1.hints[i].samples.size() == h2.hints[i].samples.size());
    for (std::size_t k = 0; k < h1.hints[i].samples.size(); ++k) CHECK(h1.hints[i].samples[k].p == h2.hints[i].samples[k].p);
  }
  REQUIRE(p1.stroke_pairs().size() == p2.stroke_pairs().size());
  for (std::size_t i = 0; i < p1.stroke_pairs().size(); ++i) {
    CHECK(p1.stroke_pairs()[i].stroke == p2.stroke_pairs()[i].stroke);
    CHECK(p1.stroke_pairs()[i].source == p2.stroke_pairs()[i].source);
  }
}

TEST_CASE("registration: a fresh registration that leaves strokes unpaired is redone from the other alignments",
          "[predict][registration]") {
  // F(k) bare (no surface evidence), twisted: from the alignment of least
  // residual the registration can settle with a quarter or more of F(k)'s
  // strokes unpaired (seed 10: 8 of 11); redone from the runners-up, the
  // run pairing most strokes wins. Never notably worse, much better at least once.
  int better = 0;
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    CAPTURE(seed);
    const Session s = pair_session(syn::Motion::Twist, 0.4, false, 1.0, seed);
    BrushPredictorOptions one, three;
    one.registration.starts = 1;
    three.registration.starts = 3;
    BrushPredictor p1(one), p3(three);
    p1.set_source(s.frames[0]);
    p3.set_source(s.frames[0]);
    const double e1 = mean_error(s, p1.predict(s.frames[1]), syn::Motion::Twist);
    const double e3 = mean_error(s, p3.predict(s.frames[1]), syn::Motion::Twist);
    CHECK(e3 <= 1.01 * e1);
    better += e3 < 0.5 * e1 && p3.stroke_pairs().size() > p1.stroke_pairs().size();
  }
  CHECK(better >= 1);
}

namespace {

// Six limbs (freeform pulls) around a ball's equator and four surface strokes
// across it. limb(k, length, sway): limb k pulled `length` out of the
// surface, its tip swung `sway` around the ball's axis (quadratically along it).
Stroke limb(int k, double length, double sway, StrokeId id, double scale = 1.0) {
  const double phi = k * M_PI / 3;
  const Vec3 root(std::cos(phi), std::sin(phi), 0);
  const Vec3 out = Vec3(std::cos(phi), std::sin(phi), 0.3).normalized();
  const Vec3 around(-std::sin(phi), std::cos(phi), 0);
  Stroke s;
  s.id = id;
  s.brush = BrushType::Drag;
  s.mode = StrokeMode::Freeform;
  s.radius = 0.15 * scale;
  for (int i = 0; i <= 6; ++i) {
    const double f = i / 6.0;
    Sample x;
    x.p = scale * (root + f * length * out + f * f * sway * around);
    x.n = root;
    x.radius = s.radius;
    s.samples.push_back(x);
  }
  return s;
}

Stroke band(int k, StrokeId id, double scale = 1.0) {
  Stroke s;
  s.id = id;
  s.brush = BrushType::Clay;
  s.mode = StrokeMode::Surface;
  s.radius = 0.12 * scale;
  for (int i = 0; i <= 10; ++i) {
    const double a = 0.25 + 0.5 * k, b = -0.6 + 0.12 * i;
    Sample x;
    x.n = Vec3(std::cos(a) * std::cos(b), std::sin(a) * std::cos(b), std::sin(b));
    x.p = scale * x.n;
    x.radius = s.radius;
    s.samples.push_back(x);
  }
  return s;
}

// F(k-1): the six limbs (length 0.6, no sway) and the four bands; F(k): the
// bands again and limbs 0, 2, 4 re-brushed with the given lengths and sways.
std::pair<Keyframe, Keyframe> limbs_pair(const std::array<double, 3>& length, const std::array<double, 3>& sway,
                                         double scale = 1.0) {
  Keyframe a, b;
  a.index = 0;
  b.index = 1;
  for (int k = 0; k < 4; ++k) {
    a.operations.emplace_back(band(k, static_cast<StrokeId>(k + 1), scale));
    b.operations.emplace_back(band(k, static_cast<StrokeId>(k + 101), scale));
  }
  for (int k = 0; k < 6; ++k) a.operations.emplace_back(limb(k, 0.6, 0.0, static_cast<StrokeId>(k + 11), scale));
  for (int k = 0; k < 3; ++k)
    b.operations.emplace_back(limb(2 * k, length[static_cast<std::size_t>(k)], sway[static_cast<std::size_t>(k)],
                                   static_cast<StrokeId>(2 * k + 111), scale));
  return {a, b};
}

// Mean distance of the hints for limbs 1, 3, 5 (ids 12, 14, 16) to `truth`
// (limb k as it should be), in limb radii; every one of them must be hinted.
double limb_hint_error(const Hints& h, const std::function<Stroke(int)>& truth) {
  double sum = 0;
  int n = 0;
  for (int k : {1, 3, 5}) {
    const StrokeHint* hint = nullptr;
    for (const StrokeHint& x : h.hints)
      if (x.source == static_cast<StrokeId>(k + 11)) hint = &x;
    REQUIRE(hint != nullptr);
    const Stroke t = truth(k);
    REQUIRE(hint->samples.size() == t.samples.size());
    for (std::size_t i = 0; i < t.samples.size(); ++i) sum += (hint->samples[i].p - t.samples[i].p).norm() / t.radius;
    n += static_cast<int>(t.samples.size());
  }
  return sum / n;
}

}  // namespace

namespace {

// One cold prediction of b from a with the analogous change and one without.
std::pair<Hints, Hints> with_and_without(const Keyframe& a, const Keyframe& b) {
  BrushPredictorOptions off;
  off.registration.analogous_change = false;
  BrushPredictor on_p, off_p(off);
  on_p.set_source(a);
  off_p.set_source(a);
  return {on_p.predict(b), off_p.predict(b)};
}

// The largest distance between the samples of two predictions' hints (the
// same hints, in the same order), in each hint's radii.
double largest_move(const Hints& x, const Hints& y) {
  REQUIRE(x.hints.size() == y.hints.size());
  double moved = 0;
  for (std::size_t i = 0; i < x.hints.size(); ++i) {
    REQUIRE(x.hints[i].samples.size() == y.hints[i].samples.size());
    for (std::size_t k = 0; k < x.hints[i].samples.size(); ++k)
      moved = std::max(moved, (x.hints[i].samples[k].p - y.hints[i].samples[k].p).norm() / y.hints[i].radius);
  }
  return moved;
}

}  // namespace

TEST_CASE("analogous change: limbs re-brushed alike carry their change to the limbs not re-brushed yet",
          "[predict][registration]") {
  SECTION("grown and swung alike: the other limbs' hints grow and swing too") {
    const auto [a, b] = limbs_pair({0.9, 0.9, 0.9}, {0.25, 0.25, 0.25});
    const auto truth = [](int k) { return limb(k, 0.9, 0.25, 0); };
    const auto [h_on, h_off] = with_and_without(a, b);
    const double e_on = limb_hint_error(h_on, truth), e_off = limb_hint_error(h_off, truth);
    INFO("mean hint error " << e_on << " radii with the analogous change, " << e_off << " without");
    CHECK(e_off > 0.5);  // the deformation alone cannot tell (limbs 60 degrees apart)
    CHECK(e_on < 0.5 * e_off);
    CHECK(e_on < 0.6);
    // Scale-free: the same scene x1000 gives the same hints x1000.
    const auto [a3, b3] = limbs_pair({0.9, 0.9, 0.9}, {0.25, 0.25, 0.25}, 1000.0);
    BrushPredictor big;
    big.set_source(a3);
    const Hints h3 = big.predict(b3);
    REQUIRE(h_on.hints.size() == h3.hints.size());
    for (std::size_t i = 0; i < h_on.hints.size(); ++i)
      for (std::size_t k = 0; k < h_on.hints[i].samples.size(); ++k)
        CHECK((h3.hints[i].samples[k].p - 1000.0 * h_on.hints[i].samples[k].p).norm() <= 1e-6 * 1000.0);
  }
  SECTION("one limb re-brushed grown from its root: the others' hints grow (a limb keeps its root)") {
    auto [a, b] = limbs_pair({0.9, 0.9, 0.9}, {0.0, 0.0, 0.0});
    b.operations.resize(b.operations.size() - 2);  // limb 0 only
    const auto truth = [](int k) { return limb(k, 0.9, 0.0, 0); };
    const auto [h_on, h_off] = with_and_without(a, b);
    const double e_on = limb_hint_error(h_on, truth), e_off = limb_hint_error(h_off, truth);
    INFO("mean hint error " << e_on << " radii with the analogous change, " << e_off << " without");
    CHECK(e_off > 0.5);
    CHECK(e_on < 0.5 * e_off);
  }
  SECTION("one band re-brushed with its ends trimmed: a surface stroke's trim carries nothing") {
    auto [a, b] = limbs_pair({0.6, 0.6, 0.6}, {0.0, 0.0, 0.0});
    Stroke& band0 = std::get<Stroke>(b.operations[0]);
    band0.samples = std::vector<Sample>(band0.samples.begin() + 2, band0.samples.end() - 2);
    const auto [h_on, h_off] = with_and_without(a, b);
    CHECK(largest_move(h_on, h_off) <= 1e-9);
  }
  SECTION("re-brushed each its own way (one trimmed, one extended, one swung back): nothing carried over") {
    const auto [a, b] = limbs_pair({0.45, 0.75, 0.6}, {0.0, 0.0, -0.1});
    const auto [h_on, h_off] = with_and_without(a, b);
    const double moved = largest_move(h_on, h_off);
    INFO("largest hint sample moved by the analogous change: " << moved << " radii");
    CHECK(moved < 0.1);
  }
}
