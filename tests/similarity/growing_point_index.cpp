// The private growing index of the similarity (src/similarity/growing_point_index.h).
#include "similarity/growing_point_index.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

using namespace autosculpt;
using detail::GrowingPointIndex;

namespace {
std::vector<GrowingPointIndex::Hit> brute(const std::vector<Vec3>& pts, const Vec3& q, int k, int exclude) {
  std::vector<GrowingPointIndex::Hit> all;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i)
    if (i != exclude) all.emplace_back((pts[static_cast<std::size_t>(i)] - q).norm(), i);
  std::sort(all.begin(), all.end());
  all.resize(std::min<std::size_t>(all.size(), static_cast<std::size_t>(k)));
  return all;
}
}  // namespace

TEST_CASE("growing index: points added at once or one by one give the brute-force neighbours",
          "[similarity][growing_point_index]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < 700; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  // One by one; in batches of uneven sizes (a stroke at a time), appended to what is there.
  GrowingPointIndex single, batched;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) single.add(pts[static_cast<std::size_t>(i)], i);
  for (int from = 0, step = 1; from < static_cast<int>(pts.size()); from += step, step = step * 3 + 1) {
    const int to = std::min<int>(static_cast<int>(pts.size()), from + step);
    std::vector<Vec3> p(pts.begin() + from, pts.begin() + to);
    std::vector<int> ids;
    for (int i = from; i < to; ++i) ids.push_back(i);
    batched.add(p, ids);
  }
  REQUIRE(single.size() == pts.size());
  REQUIRE(batched.size() == pts.size());
  std::vector<GrowingPointIndex::Hit> a, b;
  for (int qi : {0, 31, 32, 333, 699}) {
    for (int k : {1, 8, 40}) {
      const Vec3& q = pts[static_cast<std::size_t>(qi)];
      single.nearest(q, k, a, qi);
      batched.nearest(q, k, b, qi);
      const auto ref = brute(pts, q, k, qi);
      CHECK(a == ref);
      CHECK(b == ref);
    }
  }
  // An empty batch changes nothing.
  batched.add(std::vector<Vec3>{}, std::vector<int>{});
  CHECK(batched.size() == pts.size());
}
