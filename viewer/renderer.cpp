#include "renderer.h"

#include <stb/stb_image_write.h>

#include "autosculpt/core/error.h"
#include "gl.h"

namespace autosculpt::viewer {

namespace {

const char* kShapeVs = R"(#version 330 core
layout(location = 0) in vec3 in_pos;
layout(location = 1) in vec3 in_nrm;
uniform mat4 u_mvp;
uniform mat4 u_view;
out vec3 v_nrm;
out vec3 v_pos;
void main() {
  v_nrm = mat3(u_view) * in_nrm;
  v_pos = (u_view * vec4(in_pos, 1.0)).xyz;
  gl_Position = u_mvp * vec4(in_pos, 1.0);
}
)";

const char* kShapeFs = R"(#version 330 core
in vec3 v_nrm;
in vec3 v_pos;
uniform vec4 u_color;
uniform float u_lit;
out vec4 out_color;
void main() {
  vec3 n = normalize(v_nrm);
  if (!gl_FrontFacing) n = -n;
  vec3 to_eye = normalize(-v_pos);
  vec3 key = normalize(vec3(-0.45, 0.65, 0.6));
  float head = max(dot(n, to_eye), 0.0);
  float k = max(dot(n, key), 0.0);
  float spec = pow(max(dot(reflect(-key, n), to_eye), 0.0), 24.0);
  vec3 lit = u_color.rgb * (0.22 + 0.55 * head + 0.3 * k) + vec3(0.12 * spec);
  out_color = vec4(mix(u_color.rgb, lit, u_lit), u_color.a);
}
)";

const char* kRibbonVs = R"(#version 330 core
layout(location = 0) in vec3 in_pos;
layout(location = 1) in vec4 in_col;
uniform mat4 u_mvp;
out vec4 v_col;
void main() {
  v_col = in_col;
  gl_Position = u_mvp * vec4(in_pos, 1.0);
}
)";

const char* kRibbonFs = R"(#version 330 core
in vec4 v_col;
out vec4 out_color;
void main() { out_color = v_col; }
)";

unsigned compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw Error(std::string("viewer: a shader does not compile: ") + log);
  }
  return s;
}

unsigned link(const char* vs, const char* fs) {
  const GLuint p = glCreateProgram();
  const GLuint a = compile(GL_VERTEX_SHADER, vs), b = compile(GL_FRAGMENT_SHADER, fs);
  glAttachShader(p, a);
  glAttachShader(p, b);
  glLinkProgram(p);
  glDeleteShader(a);
  glDeleteShader(b);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    throw Error(std::string("viewer: a shader program does not link: ") + log);
  }
  return p;
}

void to_float(const Mat4& m, float* out) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) out[c * 4 + r] = static_cast<float>(m(r, c));
}

}  // namespace

OffscreenTarget::~OffscreenTarget() { destroy(); }

void OffscreenTarget::destroy() {
  if (fbo_) glDeleteFramebuffers(1, &fbo_);
  if (color_) glDeleteRenderbuffers(1, &color_);
  if (depth_) glDeleteRenderbuffers(1, &depth_);
  fbo_ = color_ = depth_ = 0;
}

void OffscreenTarget::ensure(int width, int height) {
  if (fbo_ && width == w_ && height == h_) return;
  destroy();
  w_ = width;
  h_ = height;
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glGenRenderbuffers(1, &color_);
  glBindRenderbuffer(GL_RENDERBUFFER, color_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
  glGenRenderbuffers(1, &depth_);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("viewer: the offscreen framebuffer is incomplete");
}

void OffscreenTarget::bind() const { glBindFramebuffer(GL_FRAMEBUFFER, fbo_); }
void OffscreenTarget::bind_default() { glBindFramebuffer(GL_FRAMEBUFFER, 0); }

Renderer::~Renderer() {
  if (shape_prog_) glDeleteProgram(shape_prog_);
  if (ribbon_prog_) glDeleteProgram(ribbon_prog_);
  if (ribbon_vao_) glDeleteVertexArrays(1, &ribbon_vao_);
  if (ribbon_vbo_) glDeleteBuffers(1, &ribbon_vbo_);
}

void Renderer::init() {
  shape_prog_ = link(kShapeVs, kShapeFs);
  ribbon_prog_ = link(kRibbonVs, kRibbonFs);
  glGenVertexArrays(1, &ribbon_vao_);
  glGenBuffers(1, &ribbon_vbo_);
  glBindVertexArray(ribbon_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, ribbon_vbo_);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(RibbonVertex), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(RibbonVertex),
                        reinterpret_cast<const void*>(offsetof(RibbonVertex, c)));
  glBindVertexArray(0);
}

void Renderer::begin(int x, int y, int width, int height, int fb_width, int fb_height, const Camera& camera) {
  glViewport(0, 0, fb_width, fb_height);
  const double aspect = static_cast<double>(width) / std::max(height, 1);
  to_float(camera.projection(aspect) * camera.view(), mvp_);
  to_float(camera.view(), view_);
  const Rgba& bg = colors::kBackground;
  glClearColor(bg.r, bg.g, bg.b, 1.0f);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glViewport(x, y, width, height);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
}

void Renderer::draw_lit(const MeshBuffers& mesh, const Rgba& color, float lit) {
  glUseProgram(shape_prog_);
  glUniformMatrix4fv(glGetUniformLocation(shape_prog_, "u_mvp"), 1, GL_FALSE, mvp_);
  glUniformMatrix4fv(glGetUniformLocation(shape_prog_, "u_view"), 1, GL_FALSE, view_);
  glUniform4f(glGetUniformLocation(shape_prog_, "u_color"), color.r, color.g, color.b, color.a);
  glUniform1f(glGetUniformLocation(shape_prog_, "u_lit"), lit);
  mesh.draw();
}

void Renderer::draw_shape(const MeshBuffers& mesh, const Rgba& color) {
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0f, 1.0f);  // lets the wireframe and ribbons sit on top
  draw_lit(mesh, color, 1.0f);
  glDisable(GL_POLYGON_OFFSET_FILL);
}

void Renderer::draw_wireframe(const MeshBuffers& mesh) {
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
  draw_lit(mesh, Rgba{0.08f, 0.08f, 0.1f, 1.0f}, 0.0f);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  glDepthMask(GL_TRUE);
}

void Renderer::draw_ghost(const MeshBuffers& mesh, const Rgba& color) {
  glDisable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  draw_lit(mesh, color, 0.6f);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  glEnable(GL_DEPTH_TEST);
}

void Renderer::draw_ribbons(const std::vector<RibbonVertex>& tris) {
  if (tris.empty()) return;
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glUseProgram(ribbon_prog_);
  glUniformMatrix4fv(glGetUniformLocation(ribbon_prog_, "u_mvp"), 1, GL_FALSE, mvp_);
  glBindVertexArray(ribbon_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, ribbon_vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(tris.size() * sizeof(RibbonVertex)), tris.data(),
               GL_STREAM_DRAW);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(tris.size()));
  glBindVertexArray(0);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
}

std::vector<uint8_t> Renderer::read_pixels(int width, int height) {
  std::vector<uint8_t> rows(static_cast<std::size_t>(width) * height * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
  // OpenGL's first row is the bottom one.
  std::vector<uint8_t> out(rows.size());
  const std::size_t stride = static_cast<std::size_t>(width) * 4;
  for (int y = 0; y < height; ++y)
    std::copy_n(&rows[static_cast<std::size_t>(height - 1 - y) * stride], stride, &out[static_cast<std::size_t>(y) * stride]);
  for (std::size_t i = 3; i < out.size(); i += 4) out[i] = 255;  // opaque picture
  return out;
}

void write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba) {
  if (rgba.size() != static_cast<std::size_t>(width) * height * 4) throw Error("write_png: wrong pixel count");
  const std::string tmp = path + ".tmp-png";
  if (!stbi_write_png(tmp.c_str(), width, height, 4, rgba.data(), width * 4))
    throw Error(path, "", "cannot write the PNG");
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw Error(path, "", "cannot write the PNG (rename failed)");
  }
}

}  // namespace autosculpt::viewer
