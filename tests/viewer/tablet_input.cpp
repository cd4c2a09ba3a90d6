// Tests of viewer/tablet_input.h: XInput2 valuator decoding, the pressure
// curve, mouse fallback, and a recorded pen stroke through TabletInput (the
// code path the XInput2 module feeds).
#include "tablet_input.h"

#include <catch2/catch.hpp>
#include <sstream>

using namespace autosculpt::viewer;

TEST_CASE("valuator_value reads packed values of a sparse mask", "[tablet]") {
  // Valuators 0, 2 and 9 are set: values hold them in that order.
  const unsigned char mask[2] = {0x05, 0x02};
  const double values[3] = {10.0, 20.0, 30.0};
  double v = 0;
  REQUIRE(valuator_value(mask, 2, values, 0, v));
  CHECK(v == 10.0);
  REQUIRE(valuator_value(mask, 2, values, 2, v));
  CHECK(v == 20.0);
  REQUIRE(valuator_value(mask, 2, values, 9, v));
  CHECK(v == 30.0);
  CHECK_FALSE(valuator_value(mask, 2, values, 1, v));
  CHECK_FALSE(valuator_value(mask, 2, values, 16, v));  // beyond the mask
  CHECK_FALSE(valuator_value(mask, 2, values, -1, v));
  CHECK_FALSE(valuator_value(nullptr, 0, values, 0, v));
}

TEST_CASE("pressure is normalised over the axis and shaped by the curve", "[tablet]") {
  const PressureAxis axis{2, 0.0, 1024.0};
  CHECK(normalize_pressure(512, axis) == Approx(0.5));
  CHECK(normalize_pressure(-5, axis) == 0.0);
  CHECK(normalize_pressure(5000, axis) == 1.0);
  CHECK(normalize_pressure(3, PressureAxis{2, 1.0, 1.0}) == 1.0);  // degenerate axis
  PressureCurve c;
  CHECK(c.map(0.25) == Approx(0.25));
  c.gamma = 2.0;
  CHECK(c.map(0.5) == Approx(0.25));
  c.min_pressure = 0.2;
  CHECK(c.map(0.0) == Approx(0.2));
  CHECK(c.map(1.0) == Approx(1.0));
  // Monotone.
  double last = -1;
  for (int i = 0; i <= 20; ++i) {
    const double p = c.map(i / 20.0);
    CHECK(p >= last);
    last = p;
  }
}

TEST_CASE("a recorded pen stroke gives its pressures and the mouse gives 1", "[tablet]") {
  // A recording as the XInput2 module sees it: kind x y raw-pressure.
  const char* recording =
      "down 100 100 100\n"
      "move 104 101 400\n"
      "move 108 102 800\n"
      "move 112 103 1024\n"
      "up 112 103 0\n";
  TabletInput in;
  in.set_axis(7, PressureAxis{2, 0.0, 1024.0});
  CHECK(in.pressure() == 1.0);  // nothing yet: a mouse
  std::istringstream rec(recording);
  std::string kind;
  double x, y, raw;
  std::vector<double> seen;
  while (rec >> kind >> x >> y >> raw) {
    PenEvent e;
    e.kind = kind == "down" ? PenEvent::Kind::Down : kind == "move" ? PenEvent::Kind::Move : PenEvent::Kind::Up;
    e.x = x;
    e.y = y;
    e.device = 7;
    // The module decodes the valuators: x, y, pressure on 0, 1, 2.
    const unsigned char mask[1] = {0x07};
    const double values[3] = {x, y, raw};
    e.has_pressure = valuator_value(mask, 1, values, 2, e.raw_pressure);
    in.on_pen_event(e);
    if (e.kind != PenEvent::Kind::Up) {
      CHECK(in.tip_down());
      seen.push_back(in.pressure());
    }
  }
  REQUIRE(seen.size() == 4);
  CHECK(seen[0] == Approx(100.0 / 1024));
  CHECK(seen[1] == Approx(400.0 / 1024));
  CHECK(seen[2] == Approx(800.0 / 1024));
  CHECK(seen[3] == Approx(1.0));
  CHECK_FALSE(in.tip_down());
  CHECK(in.events() == 5);
  // The core pointer following the pen is still the pen...
  in.on_mouse_move(112.5, 103.2);
  CHECK(in.pen_active());
  // ...a mouse elsewhere is not.
  in.on_mouse_move(300, 40);
  CHECK_FALSE(in.pen_active());
  CHECK(in.pressure() == 1.0);
}
