// path_distance: how far a hint's path is from a stroke's.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "autosculpt/autocomplete/shape_distance.h"

using namespace autosculpt;

namespace {

std::vector<Sample> line(int n, const Vec3& from, const Vec3& to) {
  std::vector<Sample> s(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) s[static_cast<std::size_t>(i)].p = from + (to - from) * (double(i) / (n - 1));
  return s;
}

}  // namespace

TEST_CASE("path distance: resampled by arc length, shifted, reversed, degenerate", "[autocomplete][shape_distance]") {
  const std::vector<Sample> a = line(5, Vec3(0, 0, 0), Vec3(4, 0, 0));
  // The same path sampled otherwise: no distance.
  CHECK(path_distance(a, line(13, Vec3(0, 0, 0), Vec3(4, 0, 0))) == Approx(0).margin(1e-12));
  // Shifted sideways by 0.5 (and scaled x1000: scale-free).
  CHECK(path_distance(a, line(9, Vec3(0, 0.5, 0), Vec3(4, 0.5, 0))) == Approx(0.5));
  CHECK(path_distance(line(5, Vec3(0, 0, 0), Vec3(4000, 0, 0)), line(9, Vec3(0, 500, 0), Vec3(4000, 500, 0))) == Approx(500));
  // Brushed the other way: far point to point, nothing either way round.
  const std::vector<Sample> r = line(5, Vec3(4, 0, 0), Vec3(0, 0, 0));
  CHECK(path_distance(a, r) == Approx(32.0 / 15.0));  // mean |4 - 8k/15| over k = 0..15
  CHECK(path_distance(a, r, true) == Approx(0).margin(1e-12));
  // A single sample against a path; no finite sample at all.
  std::vector<Sample> one(1);
  one[0].p = Vec3(2, 0, 0);
  CHECK(std::isfinite(path_distance(one, a)));
  std::vector<Sample> bad(3);
  for (Sample& s : bad) s.p = Vec3(NAN, 0, 0);
  CHECK(std::isinf(path_distance(bad, a)));
  CHECK(std::isinf(path_distance(a, {})));
  // Non-finite samples are skipped, the rest resampled.
  std::vector<Sample> holed = line(5, Vec3(0, 0, 0), Vec3(4, 0, 0));
  holed[2].p = Vec3(NAN, NAN, NAN);
  CHECK(path_distance(a, holed) == Approx(0).margin(1e-12));
}
