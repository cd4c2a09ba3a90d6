// Tests of examples/tablet/tablet_xi2.h: XInput2 valuator decoding, and the
// module on a real X server (Xvfb has no tablet: it finds none and the mouse
// keeps pressure 1).
#include "tablet_xi2.h"

#include <catch2/catch.hpp>
// After Catch: Xlib's macros (None, Always) break its enums.
#include <X11/Xlib.h>

using namespace autosculpt;
using tablet::valuator_value;

TEST_CASE("valuator_value reads packed values of a sparse mask", "[valuators]") {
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

TEST_CASE("decoded valuators drive TabletInput as the module feeds it", "[valuators]") {
  viewer::TabletInput in;
  in.set_axis(3, editing::PressureAxis{2, 0.0, 1024.0});
  const unsigned char mask[1] = {0x07};  // x, y, pressure on valuators 0, 1, 2
  const double values[3] = {10.0, 20.0, 512.0};
  viewer::PenEvent e;
  e.kind = viewer::PenEvent::Kind::Down;
  e.device = 3;
  e.has_pressure = valuator_value(mask, 1, values, 2, e.raw_pressure);
  in.on_pen_event(e);
  CHECK(in.pressure() == Approx(0.5));
}

TEST_CASE("the XInput2 module opens on a real X server, finds no tablet on Xvfb and leaves the mouse at 1", "[xi2]") {
  Display* d = XOpenDisplay(nullptr);
  REQUIRE(d != nullptr);
  const Window w = XCreateSimpleWindow(d, DefaultRootWindow(d), 0, 0, 16, 16, 0, 0, 0);
  XMapWindow(d, w);
  XFlush(d);
  viewer::TabletInput in;
  tablet::Xi2Tablet tablet;
  CHECK_FALSE(tablet.open(w, in));  // Xvfb's pointers have no pressure valuator
  CHECK(tablet.devices() == 0);
  CHECK(tablet.poll(in) == 0);
  CHECK(in.pressure() == 1.0);
  XDestroyWindow(d, w);
  XCloseDisplay(d);
}
