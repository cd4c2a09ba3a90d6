#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

#include "autosculpt/core/point_index.h"

using namespace autosculpt;

namespace {
std::vector<Vec3> random_points(int n, unsigned seed, double scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  return pts;
}
}  // namespace

TEST_CASE("nearest and within agree with brute force, with real distances", "[core][point_index]") {
  for (double scale : {1e-3, 1.0, 1e3}) {
    const auto pts = random_points(500, 7, scale);
    PointIndex idx(pts);
    REQUIRE(idx.size() == pts.size());
    const Vec3 q(0.1 * scale, -0.2 * scale, 0.05 * scale);
    std::vector<double> d;
    const auto nn = idx.nearest(q, 6, &d);
    REQUIRE(nn.size() == 6);
    std::vector<std::pair<double, int>> brute;
    for (int i = 0; i < static_cast<int>(pts.size()); ++i) brute.push_back({(pts[static_cast<std::size_t>(i)] - q).norm(), i});
    std::sort(brute.begin(), brute.end());
    for (int i = 0; i < 6; ++i) {
      CHECK(nn[static_cast<std::size_t>(i)] == brute[static_cast<std::size_t>(i)].second);
      CHECK(d[static_cast<std::size_t>(i)] == Approx(brute[static_cast<std::size_t>(i)].first));
    }
    const double r = brute[20].first;  // a real radius, not squared
    const auto in = idx.within(q, r, &d);
    CHECK(in.size() == 21);
    for (double x : d) CHECK(x <= r * (1 + 1e-12));
  }
}

TEST_CASE("within_unordered: the same set as within, into a reused vector", "[core][point_index]") {
  std::vector<Vec3> pts = random_points(400, 5, 1.0);
  for (int i = 0; i < 30; ++i) pts.push_back(pts[static_cast<std::size_t>(i)]);  // exact duplicates
  const PointIndex idx(pts);
  std::vector<int> out = {7, 7, 7};  // stale content is replaced
  for (double r : {0.0, 0.05, 0.3, 1.0, 10.0}) {
    for (int k = 0; k < 20; ++k) {
      const Vec3 q = pts[static_cast<std::size_t>(k * 13)] + Vec3(0.01, -0.02, 0.005) * k;
      std::vector<int> sorted = idx.within(q, r);
      idx.within_unordered(q, r, out);
      std::vector<int> got = out;
      std::sort(sorted.begin(), sorted.end());
      std::sort(got.begin(), got.end());
      CHECK(got == sorted);
    }
  }
  idx.within_unordered(Vec3(NAN, 0, 0), 1.0, out);
  CHECK(out.empty());
  idx.within_unordered(Vec3::Zero(), -1.0, out);
  CHECK(out.empty());
  PointIndex empty;
  empty.within_unordered(Vec3::Zero(), 1.0, out);
  CHECK(out.empty());
}

TEST_CASE("empty index and degenerate queries return nothing", "[core][point_index]") {
  PointIndex idx;
  CHECK(idx.nearest(Vec3::Zero(), 3).empty());
  CHECK(idx.nearest_one(Vec3::Zero()) == -1);
  PointIndex one({Vec3(1, 2, 3)});
  CHECK(one.nearest(Vec3::Zero(), 10).size() == 1);
  CHECK(one.nearest(Vec3(NAN, 0, 0), 1).empty());
  CHECK(one.within(Vec3::Zero(), -1.0).empty());
}

TEST_CASE("nearest into a reused vector: the same neighbours, ties by index, any k", "[core][point_index]") {
  // Duplicated points make exact ties: they must come in index order.
  std::vector<Vec3> pts = random_points(300, 11, 2.0);
  for (int i = 0; i < 40; ++i) pts.push_back(pts[static_cast<std::size_t>(i)]);
  PointIndex idx(pts);
  std::vector<int> out = {99, 98};  // stale content is replaced
  std::vector<double> d;
  for (int k : {1, 4, 32, 33, 100, 400}) {
    for (int qi : {0, 5, 17, 123}) {
      const Vec3 q = pts[static_cast<std::size_t>(qi)];
      std::vector<double> dref;
      const std::vector<int> ref = idx.nearest(q, k, &dref);
      idx.nearest(q, k, out, &d);
      CHECK(out == ref);
      CHECK(d == dref);
      REQUIRE(out.size() == std::min<std::size_t>(static_cast<std::size_t>(k), pts.size()));
      for (std::size_t i = 1; i < out.size(); ++i) {
        CHECK(d[i - 1] <= d[i]);
        if (d[i - 1] == d[i]) CHECK(out[i - 1] < out[i]);
      }
      // The query point and its duplicate first, in index order.
      if (qi < 40 && k >= 2) {
        CHECK(out[0] == qi);
        CHECK(out[1] == qi + 300);
      }
    }
  }
  idx.nearest(Vec3(NAN, 0, 0), 3, out, &d);
  CHECK(out.empty());
  CHECK(d.empty());
  // One of two equally near points (which one at the cut is the tree's choice).
  double dist = -1;
  const int one = idx.nearest_one(pts[7], &dist);
  CHECK((one == 7 || one == 307));
  CHECK(dist == 0.0);
}
