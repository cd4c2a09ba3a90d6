// Tests of viewer/tablet_input.h: mouse fallback, and a recorded pen stroke
// through TabletInput (the code path a pressure source feeds). The pressure
// curve is tests/editing/pressure_curve.cpp; XInput2's valuator decoding is
// examples/tablet/tablet_test.cpp.
#include "tablet_input.h"

#include <catch2/catch.hpp>
#include <sstream>

using namespace autosculpt::viewer;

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
    e.raw_pressure = raw;  // as a pressure source decodes it
    e.has_pressure = true;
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
