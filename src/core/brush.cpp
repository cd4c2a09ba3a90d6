#include "autosculpt/core/brush.h"

#include <array>

namespace autosculpt {
namespace {
constexpr std::array<std::string_view, kBrushTypeCount> kBrushNames = {
    "draw", "clay", "crease", "smooth", "flatten", "inflate", "drag", "grab", "snake_hook"};
constexpr std::array<std::string_view, kOriginCount> kOriginNames = {
    "manual", "hint", "propagation", "clone", "interpolation"};
}  // namespace

std::string_view to_string(BrushType b) { return kBrushNames[static_cast<std::size_t>(b)]; }
std::string_view to_string(StrokeMode m) {
  return m == StrokeMode::Surface ? "surface" : "freeform";
}
std::string_view to_string(StrokeOrigin o) { return kOriginNames[static_cast<std::size_t>(o)]; }

std::optional<BrushType> parse_brush_type(std::string_view s) {
  for (std::size_t i = 0; i < kBrushNames.size(); ++i)
    if (kBrushNames[i] == s) return static_cast<BrushType>(i);
  return std::nullopt;
}
std::optional<StrokeMode> parse_stroke_mode(std::string_view s) {
  if (s == "surface") return StrokeMode::Surface;
  if (s == "freeform") return StrokeMode::Freeform;
  return std::nullopt;
}
std::optional<StrokeOrigin> parse_origin(std::string_view s) {
  for (std::size_t i = 0; i < kOriginNames.size(); ++i)
    if (kOriginNames[i] == s) return static_cast<StrokeOrigin>(i);
  return std::nullopt;
}

}  // namespace autosculpt
