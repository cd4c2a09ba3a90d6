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

TEST_CASE("path distance on resampled paths: the same numbers, and a reflection moves the points alike",
          "[autocomplete][shape_distance]") {
  std::vector<Sample> a = line(7, Vec3(0, 0, 0), Vec3(3, 1, 0));
  a[3].p.z() = 0.4;  // bent
  const std::vector<Sample> b = line(11, Vec3(0.2, 0, 0.1), Vec3(3.2, 1.5, 0.1));
  const std::vector<Vec3> pa = resampled_path(a), pb = resampled_path(b);
  REQUIRE(pa.size() == 16);
  REQUIRE(pb.size() == 16);
  for (bool either : {false, true})
    CHECK(resampled_path_distance(pa, pb, either) == path_distance(a, b, either));  // bitwise: one implementation
  // Reflecting the samples, then resampling, gives the reflected resampled points
  // (what the mirror hint relies on to resample each stroke once).
  const Vec3 n = Vec3(1, 2, -0.5).normalized();
  const double c = 0.7;
  auto reflect = [&](const Vec3& x) { return Vec3(x - 2.0 * (n.dot(x) - c) * n); };
  std::vector<Sample> ra = a;
  for (Sample& s : ra) s.p = reflect(s.p);
  const std::vector<Vec3> pra = resampled_path(ra);
  REQUIRE(pra.size() == pa.size());
  for (std::size_t k = 0; k < pa.size(); ++k) CHECK((pra[k] - reflect(pa[k])).norm() < 1e-12);
  // Empty or mismatched paths: infinity, never a read past the end.
  CHECK(std::isinf(resampled_path_distance({}, pb)));
  CHECK(std::isinf(resampled_path_distance(pa, std::vector<Vec3>(pb.begin(), pb.end() - 1))));
  std::vector<Sample> bad(2);
  for (Sample& s : bad) s.p = Vec3(NAN, 0, 0);
  CHECK(resampled_path(bad).empty());
}
