#pragma once
// Stroke ribbons: what the viewer draws for a stroke that is not geometry yet
// (a hint, a selected hint, a clone gesture, the stroke being brushed): a band
// along the samples, as wide as the brush and facing the camera, lifted off
// the surface along the sample normals so the surface does not hide it.
// Triangles with a colour per vertex; no OpenGL here.
#include <vector>

#include "autosculpt/core/stroke.h"

namespace autosculpt::viewer {

struct Rgba {
  float r = 1, g = 1, b = 1, a = 1;
};

/// The viewer's colours (the paper's Fig. 3 conventions).
namespace colors {
inline constexpr Rgba kHint{1.0f, 0.86f, 0.05f, 0.6f};        ///< transparent yellow
inline constexpr Rgba kSelectedHint{0.15f, 0.4f, 1.0f, 0.7f}; ///< blue
inline constexpr Rgba kCloneSource{0.95f, 0.15f, 0.1f, 0.6f}; ///< red
inline constexpr Rgba kCloneTarget{0.1f, 0.85f, 0.2f, 0.6f};  ///< green
inline constexpr Rgba kBrushing{1.0f, 1.0f, 1.0f, 0.5f};      ///< the stroke being brushed
inline constexpr Rgba kShape{0.78f, 0.78f, 0.80f, 1.0f};      ///< clay grey
inline constexpr Rgba kInterpolated{0.80f, 0.68f, 0.95f, 1.0f};  ///< light purple
inline constexpr Rgba kOnion{0.62f, 0.62f, 0.62f, 0.35f};     ///< grey, alpha falls with distance
inline constexpr Rgba kBackground{0.20f, 0.21f, 0.23f, 1.0f};
}  // namespace colors

struct RibbonVertex {
  float p[3];
  float c[4];
};

/// Appends the ribbon of `samples` (a band of half width `width_scale` times
/// each sample's radius, or `radius` when a sample has none) seen from
/// direction `view` (unit, from the eye into the scene), lifted by `lift`
/// times the radius along each sample normal. Two triangles per segment; a
/// single sample gives nothing.
void append_ribbon(const std::vector<Sample>& samples, double radius, const Vec3& view, const Rgba& color,
                   std::vector<RibbonVertex>& out, double width_scale = 0.5, double lift = 0.3);

}  // namespace autosculpt::viewer
