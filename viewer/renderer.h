#pragma once
// Renderer: the OpenGL 3.3 core drawing of the canvas: lit shapes (per-vertex
// normals, a head light and a key light), wireframe overlay, transparent
// shapes (onion skins), and transparent ribbons (hints). Also an offscreen
// framebuffer for screenshots, and reading pixels back.
#include <cstdint>
#include <string>
#include <vector>

#include "camera.h"
#include "mesh_buffers.h"
#include "stroke_ribbons.h"

namespace autosculpt::viewer {

/// A framebuffer object with colour and depth renderbuffers.
class OffscreenTarget {
public:
  ~OffscreenTarget();
  /// (Re)creates at this size when it differs; throws Error when incomplete.
  void ensure(int width, int height);
  void bind() const;
  static void bind_default();
  int width() const { return w_; }
  int height() const { return h_; }

private:
  unsigned fbo_ = 0, color_ = 0, depth_ = 0;
  int w_ = 0, h_ = 0;
  void destroy();
};

class Renderer {
public:
  ~Renderer();
  /// Compiles the shaders; throws Error with the driver's log on failure.
  void init();

  /// Clears the framebuffer (fb_width x fb_height) to the background colour,
  /// then sets the viewport (x, y from the bottom-left, width x height) and
  /// the camera's matrices for it.
  void begin(int x, int y, int width, int height, int fb_width, int fb_height, const Camera& camera);
  /// An opaque lit shape.
  void draw_shape(const MeshBuffers& mesh, const Rgba& color);
  /// The shape's edges over it.
  void draw_wireframe(const MeshBuffers& mesh);
  /// A transparent lit shape drawn over everything (no depth test, front faces only).
  void draw_ghost(const MeshBuffers& mesh, const Rgba& color);
  /// Transparent triangles (depth-tested against the shapes, not written).
  void draw_ribbons(const std::vector<RibbonVertex>& triangles);

  /// RGBA rows of the bound framebuffer, top row first.
  static std::vector<uint8_t> read_pixels(int width, int height);

private:
  unsigned shape_prog_ = 0, ribbon_prog_ = 0;
  unsigned ribbon_vao_ = 0, ribbon_vbo_ = 0;
  float mvp_[16] = {}, view_[16] = {};
  void draw_lit(const MeshBuffers& mesh, const Rgba& color, float lit);
};

/// Writes RGBA rows (top first) as a PNG; throws Error when it cannot.
void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba);

}  // namespace autosculpt::viewer
