#include "autosculpt/core/brush.h"

#include <array>

namespace autosculpt {
namespace detail {
inline constexpr std::array<std::string_view, kBrushTypeCount> kBrushNames = {
    "draw", "clay", "crease", "smooth", "flatten", "inflate", "drag", "grab", "snake_hook"};
inline constexpr std::array<std::string_view, kOriginCount> kOriginNames = {
    "manual", "hint", "propagation", "clone", "interpolation"};
}  // namespace

AUTOSCULPT_INLINE std::string_view to_string(BrushType b) { return detail::kBrushNames[static_cast<std::size_t>(b)]; }
AUTOSCULPT_INLINE std::string_view to_string(StrokeMode m) {
  return m == StrokeMode::Surface ? "surface" : "freeform";
}
AUTOSCULPT_INLINE std::string_view to_string(StrokeOrigin o) { return detail::kOriginNames[static_cast<std::size_t>(o)]; }

AUTOSCULPT_INLINE std::optional<BrushType> parse_brush_type(std::string_view s) {
  for (std::size_t i = 0; i < detail::kBrushNames.size(); ++i)
    if (detail::kBrushNames[i] == s) return static_cast<BrushType>(i);
  return std::nullopt;
}
AUTOSCULPT_INLINE std::optional<StrokeMode> parse_stroke_mode(std::string_view s) {
  if (s == "surface") return StrokeMode::Surface;
  if (s == "freeform") return StrokeMode::Freeform;
  return std::nullopt;
}
AUTOSCULPT_INLINE std::optional<StrokeOrigin> parse_origin(std::string_view s) {
  for (std::size_t i = 0; i < detail::kOriginNames.size(); ++i)
    if (detail::kOriginNames[i] == s) return static_cast<StrokeOrigin>(i);
  return std::nullopt;
}

}  // namespace autosculpt
