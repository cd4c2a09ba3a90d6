#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>

#include "autosculpt/similarity/synthetic.h"

using namespace autosculpt;
namespace syn = autosculpt::synthetic;

TEST_CASE("synthetic frame pairs carry a consistent ground truth", "[similarity][synthetic]") {
  for (syn::Motion m : {syn::Motion::Rigid, syn::Motion::Bend, syn::Motion::Twist, syn::Motion::Growth, syn::Motion::Wave,
                        syn::Motion::Joint}) {
    syn::CreatureOptions co;
    co.seed = 4;
    syn::FramePairOptions fo;
    fo.motion = m;
    fo.brushed_fraction = 0.5;
    fo.shuffle = true;
    fo.split = 0.5;
    fo.merge = true;
    fo.noise = 0.2;
    const syn::FramePair fp = syn::make_frame_pair(co, fo);
    const auto src = fp.source.strokes();
    const auto cur = fp.current.strokes();
    CAPTURE(syn::to_string(m));
    REQUIRE(fp.truth.size() == cur.size());
    int merged = 0;
    std::set<StrokeId> ids;
    for (std::size_t c = 0; c < cur.size(); ++c) {
      REQUIRE(!fp.truth[c].empty());
      merged += fp.truth[c].size() == 2;
      for (int t : fp.truth[c]) CHECK(src[static_cast<std::size_t>(t)]->brush == cur[c]->brush);
      CHECK(ids.insert(cur[c]->id).second);
      CHECK(cur[c]->samples.size() >= 1);
      for (const Sample& s : cur[c]->samples) {
        CHECK(s.p.allFinite());
        CHECK(s.n.norm() == Approx(1.0));
        CHECK(s.frame == 1);
      }
    }
    CHECK(merged >= co.split_strokes);  // a merged stroke may be split again
    CHECK(cur.size() >= src.size() / 2);
    // Deterministic.
    const syn::FramePair again = syn::make_frame_pair(co, fo);
    REQUIRE(again.current.strokes().size() == cur.size());
    CHECK(again.current.strokes().back()->samples.back().p == cur.back()->samples.back().p);
  }
}

TEST_CASE("synthetic motions: rigid keeps distances, the others do not", "[similarity][synthetic]") {
  const Vec3 a(0.3, 0.9, 0.5), b(-0.8, 0.2, 3.1);
  CHECK((syn::move_point(syn::Motion::Rigid, 1.0, a) - syn::move_point(syn::Motion::Rigid, 1.0, b)).norm() ==
        Approx((a - b).norm()));
  for (syn::Motion m : {syn::Motion::Bend, syn::Motion::Twist, syn::Motion::Growth, syn::Motion::Wave, syn::Motion::Joint}) {
    CHECK(syn::move_point(m, 0.0, a).isApprox(a));
    CHECK((syn::move_point(m, 1.0, b) - b).norm() > 0.05);
  }
}

TEST_CASE("synthetic joint motion: still below the band, rigid above it, no fold within it", "[similarity][synthetic]") {
  auto move = [](const Vec3& p) { return syn::move_point(syn::Motion::Joint, 1.0, p); };
  // Below the band (z < 1): unmoved.
  for (const Vec3& p : {Vec3(0.9, 0.3, 0.2), Vec3(-0.7, 0.6, 0.95)}) CHECK((move(p) - p).norm() < 1e-12);
  // Above it (z > 3): one rigid motion, 60 degrees.
  const Vec3 a(0.8, -0.5, 3.2), b(-0.9, 0.4, 3.9), c(0.1, 1.0, 3.5);
  CHECK((move(a) - move(b)).norm() == Approx((a - b).norm()));
  CHECK((move(a) - move(c)).norm() == Approx((a - c).norm()));
  const Vec3 u = b - a, v = move(b) - move(a);
  CHECK(std::acos(std::clamp(u.dot(v) / (u.norm() * v.norm()), -1.0, 1.0)) > 0.2);
  // Within the band, on the body's surface (radius <= 1.15): the map keeps its
  // orientation (a positive Jacobian determinant), so strokes do not fold.
  double det_min = 1e9;
  for (int i = 0; i < 48; ++i)
    for (int k = 0; k <= 40; ++k) {
      const double th = 2 * 3.14159265358979 * i / 48, z = 0.9 + 2.2 * k / 40.0, r = 1.15;
      const Vec3 p(r * std::cos(th), r * std::sin(th), z);
      Mat3 j;
      for (int d = 0; d < 3; ++d) {
        Vec3 e = Vec3::Zero();
        e[d] = 1e-5;
        j.col(d) = (move(p + e) - move(p - e)) / 2e-5;
      }
      det_min = std::min(det_min, j.determinant());
    }
  CHECK(det_min > 0.0);
}

TEST_CASE("resample_stroke keeps the ends and the spacing", "[similarity][synthetic]") {
  Stroke s;
  s.radius = 1;
  for (int i = 0; i < 5; ++i) {
    Sample x;
    x.p = Vec3(2.0 * i, 0, 0);
    x.pressure = 0.1 * i;
    s.samples.push_back(x);
  }
  const Stroke r = syn::resample_stroke(s, 0.5);
  REQUIRE(r.samples.size() == 17);
  CHECK(r.samples.front().p.isApprox(Vec3::Zero()));
  CHECK(r.samples.back().p.isApprox(Vec3(8, 0, 0)));
  CHECK(r.samples[3].pressure == Approx(0.075));
  CHECK((r.samples[5].p - r.samples[4].p).norm() == Approx(0.5));
}
