#include "mesh_buffers.h"

#include <algorithm>
#include <vector>

#include "gl.h"

namespace autosculpt::viewer {

MeshBuffers::~MeshBuffers() {
  if (vao_) glDeleteVertexArrays(1, &vao_);
  if (vbo_) glDeleteBuffers(1, &vbo_);
  if (ibo_) glDeleteBuffers(1, &ibo_);
}

void MeshBuffers::create() {
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glGenBuffers(1, &ibo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                        reinterpret_cast<const void*>(3 * sizeof(float)));
  glBindVertexArray(0);
}

void MeshBuffers::upload_vertices(const SculptMesh& mesh, int begin, int end) {
  if (end <= begin) return;
  std::vector<float> data(static_cast<std::size_t>(end - begin) * 6);
  const auto& p = mesh.positions();
  const auto& n = mesh.normals();
  for (int v = begin; v < end; ++v) {
    float* d = &data[static_cast<std::size_t>(v - begin) * 6];
    for (int k = 0; k < 3; ++k) {
      d[k] = static_cast<float>(p[static_cast<std::size_t>(v)][k]);
      d[3 + k] = static_cast<float>(n[static_cast<std::size_t>(v)][k]);
    }
  }
  const std::size_t bytes = data.size() * sizeof(float);
  glBufferSubData(GL_ARRAY_BUFFER, static_cast<GLintptr>(static_cast<std::size_t>(begin) * 6 * sizeof(float)),
                  static_cast<GLsizeiptr>(bytes), data.data());
  stats_.bytes += bytes;
  ++stats_.ranges;
}

void MeshBuffers::upload_triangles(const SculptMesh& mesh, int begin, int end) {
  if (end <= begin) return;
  const auto& cv = mesh.corner_vertices();
  std::vector<uint32_t> data(static_cast<std::size_t>(end - begin) * 3);
  for (std::size_t i = 0; i < data.size(); ++i)
    data[i] = static_cast<uint32_t>(std::max(cv[static_cast<std::size_t>(begin) * 3 + i], 0));
  const std::size_t bytes = data.size() * sizeof(uint32_t);
  glBufferSubData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLintptr>(static_cast<std::size_t>(begin) * 3 * sizeof(uint32_t)),
                  static_cast<GLsizeiptr>(bytes), data.data());
  stats_.bytes += bytes;
  ++stats_.ranges;
}

void MeshBuffers::sync(const SculptMesh& mesh, const DirtyRanges& dirty, bool full) {
  if (!vao_) {
    create();
    full = true;
  }
  stats_.bytes = 0;
  stats_.ranges = 0;
  const int nv = mesh.vertex_count(), nt = mesh.triangle_count();
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  if (full || nv > vertex_capacity_ || nt > triangle_capacity_) {
    // Room to grow: dynamic topology adds vertices stroke after stroke.
    vertex_capacity_ = std::max(nv + nv / 4, 16);
    triangle_capacity_ = std::max(nt + nt / 4, 16);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(static_cast<std::size_t>(vertex_capacity_) * 6 * sizeof(float)),
                 nullptr, GL_DYNAMIC_DRAW);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(static_cast<std::size_t>(triangle_capacity_) * 3 * sizeof(uint32_t)), nullptr,
                 GL_DYNAMIC_DRAW);
    upload_vertices(mesh, 0, nv);
    upload_triangles(mesh, 0, nt);
    stats_.full = true;
  } else {
    stats_.full = false;
    for (const auto& [b, e] : dirty.vertices) upload_vertices(mesh, b, std::min(e, nv));
    for (const auto& [b, e] : dirty.triangles) upload_triangles(mesh, b, std::min(e, nt));
    // Grown elements the ranges may not cover.
    if (nv > vertices_) upload_vertices(mesh, vertices_, nv);
    if (nt > triangles_) upload_triangles(mesh, triangles_, nt);
  }
  vertices_ = nv;
  triangles_ = nt;
  stats_.total_bytes += stats_.bytes;
  glBindVertexArray(0);
}

void MeshBuffers::draw() const {
  if (!vao_ || triangles_ == 0) return;
  glBindVertexArray(vao_);
  glDrawElements(GL_TRIANGLES, triangles_ * 3, GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
}

}  // namespace autosculpt::viewer
