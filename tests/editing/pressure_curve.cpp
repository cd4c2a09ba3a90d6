// Tests of editing/pressure_curve.h: the curve is monotone, stays in
// [min_pressure, 1] for any input, refuses NaN, and normalises over the axis.
#include "autosculpt/editing/pressure_curve.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "autosculpt/core/error.h"

using namespace autosculpt;
using namespace autosculpt::editing;

TEST_CASE("pressure is normalised over the axis and clamped", "[pressure]") {
  const PressureAxis axis{2, 0.0, 1024.0};
  CHECK(normalize_pressure(512, axis) == Approx(0.5));
  CHECK(normalize_pressure(-5, axis) == 0.0);
  CHECK(normalize_pressure(5000, axis) == 1.0);
  CHECK(normalize_pressure(3, PressureAxis{2, 1.0, 1.0}) == 1.0);  // degenerate axis
  CHECK(normalize_pressure(std::nan(""), axis) == 1.0);            // a device that cannot say: full
}

TEST_CASE("the curve is monotone and clamped to [min_pressure, 1] for every gamma", "[pressure]") {
  for (double gamma : {0.25, 0.5, 1.0, 2.0, 4.0})
    for (double lo : {0.0, 0.2, 0.9}) {
      PressureCurve c;
      c.gamma = gamma;
      c.min_pressure = lo;
      REQUIRE_NOTHROW(c.validate());
      double last = -1;
      for (int i = -10; i <= 30; ++i) {  // beyond [0, 1] on both sides
        const double p = c.map(i / 20.0);
        CHECK(p >= last);
        CHECK(p >= lo);
        CHECK(p <= 1.0);
        last = p;
      }
      CHECK(c.map(0.0) == Approx(lo));
      CHECK(c.map(1.0) == Approx(1.0));
      CHECK(c.map(std::numeric_limits<double>::infinity()) == 1.0);
    }
  PressureCurve c;
  c.gamma = 2.0;
  CHECK(c.map(0.5) == Approx(0.25));
}

TEST_CASE("NaN is refused: as a pressure and as a setting", "[pressure]") {
  PressureCurve c;
  CHECK_THROWS_AS(c.map(std::nan("")), Error);
  c.gamma = std::nan("");
  CHECK_THROWS_AS(c.validate(), Error);
  CHECK(c.map(0.5) == Approx(0.5));  // a bad setting maps as gamma 1 rather than poisoning the stroke
  c.gamma = 0.0;
  CHECK_THROWS_AS(c.validate(), Error);
  c.gamma = 1.0;
  c.min_pressure = std::nan("");
  CHECK_THROWS_AS(c.validate(), Error);
  CHECK(std::isfinite(c.map(0.5)));
  c.min_pressure = 1.5;
  CHECK_THROWS_AS(c.validate(), Error);
  CHECK(c.map(0.0) == 1.0);
}
