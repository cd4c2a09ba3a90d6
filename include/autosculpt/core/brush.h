#pragma once
// Brush types, stroke modes and stroke origins, with their spec names
// (autosculpt/session-format.md, installed beside these headers; docs/ in the source tree): "draw", "clay", ..., "snake_hook".
#include "autosculpt/config.h"
#include <cstdint>
#include <optional>
#include <string_view>

namespace autosculpt {

enum class BrushType : std::uint8_t {
  Draw, Clay, Crease, Smooth, Flatten, Inflate,  // surface brushes
  Drag, Grab, SnakeHook                          // freeform brushes
};
inline constexpr int kBrushTypeCount = 9;

/// Surface strokes lie on the mesh; freeform strokes start on it and leave it.
enum class StrokeMode : std::uint8_t { Surface, Freeform };

/// Who made an operation: lets a session count manual against autocompleted strokes.
enum class StrokeOrigin : std::uint8_t { Manual, Hint, Propagation, Clone, Interpolation };
inline constexpr int kOriginCount = 5;

/// The spec's name of a brush ("snake_hook" for SnakeHook).
std::string_view to_string(BrushType b);
std::string_view to_string(StrokeMode m);
std::string_view to_string(StrokeOrigin o);

/// Parses a spec name; std::nullopt for anything else (names are case-sensitive).
std::optional<BrushType> parse_brush_type(std::string_view s);
std::optional<StrokeMode> parse_stroke_mode(std::string_view s);
std::optional<StrokeOrigin> parse_origin(std::string_view s);

/// True for drag, grab and snake_hook.
constexpr bool is_freeform_brush(BrushType b) {
  return b == BrushType::Drag || b == BrushType::Grab || b == BrushType::SnakeHook;
}
/// The mode a brush normally works in.
constexpr StrokeMode default_mode(BrushType b) {
  return is_freeform_brush(b) ? StrokeMode::Freeform : StrokeMode::Surface;
}

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/core/brush.cpp"
#endif
