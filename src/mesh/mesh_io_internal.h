#pragma once
// Helpers shared by the mesh readers and writers (private to src/mesh).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "autosculpt/mesh/triangle_mesh.h"

namespace autosculpt::mesh_detail {

/// Upper bound on any element count (vertices, faces, list items) a reader
/// accepts, so a corrupt count can never drive an absurd allocation; also keeps
/// every vertex index representable as int32.
constexpr std::size_t kMaxElements = std::size_t{1} << 28;

/// The polygons (4 corners or more) a reader fan-triangulated while reading:
/// polygon k has corners corners[first_corner .. first_corner + count) and its
/// count - 2 fan triangles start at mesh.triangles[first_triangle].
struct Polygons {
  struct Entry {
    std::size_t first_triangle;
    std::size_t first_corner;
    std::size_t count;
  };
  std::vector<Entry> entries;
  std::vector<int32_t> corners;

  void add(std::size_t first_triangle, const int32_t* c, std::size_t count) {
    entries.push_back({first_triangle, corners.size(), count});
    corners.insert(corners.end(), c, c + count);
  }
};

/// A fan is only right for convex polygons: an exporter's concave n-gon (an
/// L-shaped or arrow-shaped face) fanned from its first corner gives triangles
/// that overlap and stick out of the polygon. Re-triangulates every concave
/// polygon of `polys` by ear clipping in its best-fit plane, in place (the same
/// count - 2 triangles, same winding). Convex, degenerate or self-intersecting
/// polygons, polygons of more than kMaxEarClipCorners corners and those past
/// the work budget keep their fan. Every index must already be in range.
/// Each polygon's clipping is charged n^3 / 3 against kEarClipBudget, so a
/// file of many large concave polygons cannot take long.
constexpr std::size_t kMaxEarClipCorners = 256;
constexpr double kEarClipBudget = 2e8;
void fix_concave_polygons(TriangleMesh& mesh, const Polygons& polys);

/// Final step of every reader: rejects an empty result or an inconsistent mesh
/// (Error naming `name`), then computes the normals from the geometry.
void finish_read_mesh(TriangleMesh& mesh, const std::string& name);

/// Throws Error naming `name` when `mesh` cannot be written (no triangles, an
/// index out of range, a non-finite coordinate, normals of the wrong size).
void check_writable(const TriangleMesh& mesh, const std::string& name);

/// Lower-case extension including the dot (".obj"), or "" when there is none.
std::string lowercase_extension(const std::string& path);

/// The folder part of `path` ("." when it has none).
std::string parent_folder(const std::string& path);

/// A token of a malformed file for an error message: quoted, at most 40
/// characters (then "..."), non-printable bytes as '?'.
std::string quote(std::string_view s);

}  // namespace autosculpt::mesh_detail
