#include "autosculpt/mesh/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"
#include "mesh/mesh_io_internal.h"

namespace autosculpt {

namespace mesh_detail {

namespace {

using Vec2 = Eigen::Vector2d;

double cross2(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b - a).x() * (c - b).y() - (b - a).y() * (c - b).x();
}

// Ear-clips the polygon `c` (n corners) into `out` (n - 2 triangles). Returns
// false, leaving `out` unspecified, when the fan should be kept: the polygon is
// convex, has no usable plane, no ear can be found (self-intersecting), or its
// n^3 / 3 cost exceeds what is left of `budget`.
bool ear_clip(const std::vector<Vec3>& pos, const int32_t* c, std::size_t n,
              std::vector<std::array<int32_t, 3>>& out, double& budget) {
  // Newell's normal: robust for non-planar and concave polygons.
  Vec3 normal = Vec3::Zero();
  Box3 box;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& a = pos[static_cast<std::size_t>(c[i])];
    const Vec3& b = pos[static_cast<std::size_t>(c[(i + 1) % n])];
    normal += Vec3((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                   (a.x() - b.x()) * (a.y() + b.y()));
    box.extend(a);
  }
  const double scale2 = box.diagonal().squaredNorm();
  const double len = normal.norm();
  if (!(len > 1e-12 * scale2) || !std::isfinite(len)) return false;
  normal /= len;
  // A basis (u, v) of the polygon's plane with u x v = normal: the polygon
  // winds counter-clockwise in it.
  const Vec3 helper = std::abs(normal.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 u = normal.cross(helper).normalized();
  const Vec3 v = normal.cross(u);
  std::vector<Vec2> p(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& q = pos[static_cast<std::size_t>(c[i])];
    p[i] = Vec2(q.dot(u), q.dot(v));
  }
  const double eps = 1e-12 * scale2;
  bool convex = true;
  for (std::size_t i = 0; i < n && convex; ++i)
    if (cross2(p[(i + n - 1) % n], p[i], p[(i + 1) % n]) < -eps) convex = false;
  if (convex) return false;
  const double cost = static_cast<double>(n) * static_cast<double>(n) * static_cast<double>(n) / 3.0;
  if (cost > budget) return false;
  budget -= cost;

  std::vector<std::size_t> ring(n);
  for (std::size_t i = 0; i < n; ++i) ring[i] = i;
  out.clear();
  auto inside = [&](const Vec2& q, const Vec2& a, const Vec2& b, const Vec2& d) {
    // Inside or on the counter-clockwise triangle a b d: a corner on the
    // new diagonal would leave a folded remainder, so it blocks the ear.
    return cross2(a, b, q) >= -eps && cross2(b, d, q) >= -eps && cross2(d, a, q) >= -eps;
  };
  while (ring.size() > 3) {
    const std::size_t m = ring.size();
    bool clipped = false;
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t ia = ring[(k + m - 1) % m], ib = ring[k], id = ring[(k + 1) % m];
      if (cross2(p[ia], p[ib], p[id]) <= eps) continue;  // reflex or flat corner
      bool ear = true;
      for (std::size_t j = 0; j < m && ear; ++j) {
        const std::size_t ij = ring[j];
        if (ij == ia || ij == ib || ij == id) continue;
        if (inside(p[ij], p[ia], p[ib], p[id])) ear = false;
      }
      if (!ear) continue;
      out.push_back({c[ia], c[ib], c[id]});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
      break;
    }
    if (!clipped) return false;
  }
  if (cross2(p[ring[0]], p[ring[1]], p[ring[2]]) <= eps) return false;
  out.push_back({c[ring[0]], c[ring[1]], c[ring[2]]});
  return true;
}

}  // namespace

void fix_concave_polygons(TriangleMesh& mesh, const Polygons& polys) {
  std::vector<std::array<int32_t, 3>> tris;
  // Ear clipping costs up to n^3 / 3 point tests for n corners: a file of
  // many large concave polygons could take minutes. Past this budget (well
  // under a second) the remaining polygons keep their fan.
  double budget = kEarClipBudget;
  for (const Polygons::Entry& e : polys.entries) {
    if (e.count < 4 || e.count > kMaxEarClipCorners) continue;
    if (!ear_clip(mesh.positions, polys.corners.data() + e.first_corner, e.count, tris, budget))
      continue;
    std::copy(tris.begin(), tris.end(),
              mesh.triangles.begin() + static_cast<std::ptrdiff_t>(e.first_triangle));
  }
}

void finish_read_mesh(TriangleMesh& mesh, const std::string& name) {
  if (mesh.triangles.empty()) throw Error(name, "", "the file contains no triangles");
  mesh.normals.clear();
  const std::string problem = mesh.check();
  if (!problem.empty()) throw Error(name, "", problem);
  mesh.compute_vertex_normals();
}

void check_writable(const TriangleMesh& mesh, const std::string& name) {
  if (mesh.triangles.empty()) throw Error(name, "", "cannot write a mesh with no triangles");
  const std::string problem = mesh.check();
  if (!problem.empty()) throw Error(name, "", "cannot write mesh: " + problem);
}

std::string lowercase_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string quote(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string q = "'";
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    q += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (s.size() > kMax) q += "...";
  return q + "'";
}

std::string parent_folder(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

}  // namespace mesh_detail

TriangleMesh read_mesh(const std::string& path) {
  const std::string ext = mesh_detail::lowercase_extension(path);
  if (ext == ".obj") return read_obj(path);
  if (ext == ".ply") return read_ply(path);
  if (ext == ".gltf" || ext == ".glb") return read_gltf(path);
  throw Error(path, "",
              "unknown mesh format '" + ext + "' (expected .obj, .ply, .gltf or .glb)");
}

TriangleMesh read_obj(const std::string& path) { return parse_obj(read_file_bytes(path), path); }

TriangleMesh read_ply(const std::string& path) { return parse_ply(read_file_bytes(path), path); }

TriangleMesh read_gltf(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  // The magic decides, not the extension: a .gltf that is really a GLB (or the
  // reverse) still reads.
  const bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  return parse_gltf(bytes, path, mesh_detail::parent_folder(path), binary);
}

void write_mesh(const TriangleMesh& mesh, const std::string& path) {
  const std::string ext = mesh_detail::lowercase_extension(path);
  if (ext == ".obj") return write_obj(mesh, path);
  if (ext == ".glb") return write_glb(mesh, path);
  throw Error(path, "", "cannot write mesh format '" + ext + "' (expected .obj or .glb)");
}

void write_obj(const TriangleMesh& mesh, const std::string& path) {
  mesh_detail::check_writable(mesh, path);
  write_file_atomically(path, serialize_obj(mesh));
}

void write_glb(const TriangleMesh& mesh, const std::string& path) {
  mesh_detail::check_writable(mesh, path);
  std::string bytes;
  try {
    bytes = serialize_glb(mesh);
  } catch (const Error& e) {
    throw Error(path, e.path(), e.message());
  }
  write_file_atomically(path, bytes);
}

}  // namespace autosculpt
