#include <catch2/catch.hpp>

#include "autosculpt/core/brush.h"

using namespace autosculpt;

TEST_CASE("brush names round-trip through the spec's names", "[core][brush]") {
  for (int i = 0; i < kBrushTypeCount; ++i) {
    const auto b = static_cast<BrushType>(i);
    const auto parsed = parse_brush_type(to_string(b));
    REQUIRE(parsed.has_value());
    CHECK(*parsed == b);
  }
  CHECK(to_string(BrushType::SnakeHook) == "snake_hook");
  CHECK_FALSE(parse_brush_type("Draw").has_value());
  CHECK_FALSE(parse_brush_type("snakehook").has_value());
  CHECK_FALSE(parse_brush_type("").has_value());
}

TEST_CASE("freeform brushes are drag, grab and snake_hook", "[core][brush]") {
  int freeform = 0;
  for (int i = 0; i < kBrushTypeCount; ++i) freeform += is_freeform_brush(static_cast<BrushType>(i));
  CHECK(freeform == 3);
  CHECK(is_freeform_brush(BrushType::Drag));
  CHECK(default_mode(BrushType::Clay) == StrokeMode::Surface);
  CHECK(default_mode(BrushType::Grab) == StrokeMode::Freeform);
}

TEST_CASE("origins and modes round-trip", "[core][brush]") {
  for (int i = 0; i < kOriginCount; ++i) {
    const auto o = static_cast<StrokeOrigin>(i);
    CHECK(parse_origin(to_string(o)) == o);
  }
  CHECK(parse_stroke_mode("surface") == StrokeMode::Surface);
  CHECK(parse_stroke_mode("freeform") == StrokeMode::Freeform);
  CHECK_FALSE(parse_stroke_mode("free").has_value());
  CHECK_FALSE(parse_origin("auto").has_value());
}
