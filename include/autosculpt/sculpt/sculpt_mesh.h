#pragma once
// SculptMesh: the editable triangle mesh the brushes work on.
//
// Storage is a corner table (Rossignac's): triangle t owns corners 3t, 3t+1,
// 3t+2; corner c sits at vertex corner_vertex(c) and faces the edge between the
// two other corners of its triangle; opposite_corner(c) is the corner facing the
// same edge in the neighbouring triangle (-1 on a boundary). Every array is
// contiguous and indexed by vertex or triangle, so deleting an element is O(1):
// the last element moves into its slot (compact()).
//
// Alongside the mesh it keeps
//  - per-vertex normals (area-weighted, recomputed only where an edit touched),
//  - a loose octree over the triangles (by centroid) for ray picking and
//    "all vertices within r of p", refreshed locally by refresh(): touched leaves
//    are refit, triangles whose centroid left their leaf's cell move, full
//    leaves split, and the whole tree is rebuilt only when a triangle leaves the
//    root cell,
//  - dirty flags a renderer reads with take_dirty(),
//  - an optional change record for undo (begin_change() / end_change()).
//
// Conventions: triangles are counter-clockwise seen from outside; lengths are
// in scene units and nothing depends on the scene's scale. A non-manifold input
// vertex (more than one fan of triangles) is split into one vertex per fan at
// the same position, degenerate triangles (a repeated index) are dropped, and an
// edge shared by more than two triangles (or by two of opposite winding) is
// treated as a boundary; everything else round-trips through TriangleMesh
// unchanged.
//
// Thread safety: none. Even the const queries use internal scratch marks.
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "autosculpt/core/types.h"
#include "autosculpt/mesh/triangle_mesh.h"

namespace autosculpt {

/// Where a ray first meets the surface.
struct RayHit {
  int triangle = -1;
  double t = 0.0;                    ///< ray parameter: point = origin + t * direction
  Vec3 point = Vec3::Zero();
  Vec3 barycentric = Vec3::Zero();   ///< weights of the triangle's three corners
};

/// What changed since the renderer last looked: sorted, disjoint [begin, end)
/// index ranges (neighbouring ranges closer than a small gap are merged).
struct DirtyRanges {
  std::vector<std::pair<int, int>> vertices;   ///< positions or normals changed
  std::vector<std::pair<int, int>> triangles;  ///< corner indices changed
  bool counts_changed = false;  ///< vertex or triangle count differs from the last take
  int vertex_count = 0;
  int triangle_count = 0;
  bool empty() const { return vertices.empty() && triangles.empty() && !counts_changed; }
};

/// The state a change overwrote, enough to restore the mesh exactly
/// (SculptMesh::undo). Holds only the touched vertices and triangles.
struct MeshChange {
  struct VertexState {
    int32_t index;
    Vec3 position, normal;
    int32_t corner;
    uint8_t flags;
  };
  struct TriangleState {
    int32_t index;
    std::array<int32_t, 3> v, o;
  };
  int old_vertex_count = 0, old_triangle_count = 0;
  int new_vertex_count = 0, new_triangle_count = 0;
  std::vector<VertexState> vertices;
  std::vector<TriangleState> triangles;
  bool empty() const {
    return vertices.empty() && triangles.empty() && old_vertex_count == new_vertex_count &&
           old_triangle_count == new_triangle_count;
  }
  std::size_t memory_bytes() const {
    return vertices.capacity() * sizeof(VertexState) + triangles.capacity() * sizeof(TriangleState);
  }
};

class SculptMesh {
public:
  SculptMesh() = default;
  /// Builds from an exchange mesh. Throws Error when mesh.check() finds a
  /// problem (index out of range, non-finite coordinate). Normals are computed.
  explicit SculptMesh(const TriangleMesh& mesh);
  SculptMesh(SculptMesh&&) noexcept = default;
  SculptMesh& operator=(SculptMesh&&) noexcept = default;
  SculptMesh(const SculptMesh&) = default;
  SculptMesh& operator=(const SculptMesh&) = default;

  /// The exchange mesh: positions and triangles in this mesh's order, normals
  /// computed by TriangleMesh::compute_vertex_normals (so it compares equal to
  /// the same mesh written and read back).
  TriangleMesh to_triangle_mesh() const;
  /// The same from copies of positions() and corner_vertices() (what another
  /// thread gets of this mesh): bit for bit what to_triangle_mesh() gave then.
  static TriangleMesh to_triangle_mesh(std::vector<Vec3> positions, const std::vector<int32_t>& corner_vertices);

  // ------------------------------------------------------------ access
  int vertex_count() const { return static_cast<int>(pos_.size()); }
  int triangle_count() const { return static_cast<int>(cv_.size() / 3); }
  const Vec3& position(int v) const { return pos_[static_cast<std::size_t>(v)]; }
  const Vec3& normal(int v) const { return nrm_[static_cast<std::size_t>(v)]; }
  /// #V positions and #V unit normals.
  const std::vector<Vec3>& positions() const { return pos_; }
  const std::vector<Vec3>& normals() const { return nrm_; }
  /// 3 * #F vertex indices, triangle t at [3t, 3t+3).
  const std::vector<int32_t>& corner_vertices() const { return cv_; }
  std::array<int, 3> triangle(int t) const {
    const std::size_t c = 3 * static_cast<std::size_t>(t);
    return {cv_[c], cv_[c + 1], cv_[c + 2]};
  }

  // ------------------------------------------------------------ adjacency
  static int next(int c) { return c % 3 == 2 ? c - 2 : c + 1; }
  static int prev(int c) { return c % 3 == 0 ? c + 2 : c - 1; }
  int corner_vertex(int c) const { return cv_[static_cast<std::size_t>(c)]; }
  int opposite_corner(int c) const { return oc_[static_cast<std::size_t>(c)]; }
  /// A corner at v (-1 for a vertex no triangle uses). On a boundary vertex it
  /// is the first corner of the fan in clockwise order.
  int vertex_corner(int v) const { return vc_[static_cast<std::size_t>(v)]; }
  bool is_boundary_vertex(int v) const { return (vf_[static_cast<std::size_t>(v)] & kBoundary) != 0; }
  /// Corners at v, one per incident triangle, in fan order from vertex_corner(v).
  void vertex_fan(int v, std::vector<int>& corners) const;
  /// Vertices sharing an edge with v, in fan order (boundary: both ends included).
  void vertex_ring(int v, std::vector<int>& ring) const;
  /// Number of edges at v.
  int valence(int v) const;

  // ------------------------------------------------------------ queries
  /// The nearest intersection of the ray origin + t * direction, t in
  /// [0, max_t], with the surface (both sides); ties go to the lower triangle.
  /// std::nullopt when it misses or the direction is zero or not finite.
  std::optional<RayHit> pick(const Vec3& origin, const Vec3& direction,
                             double max_t = std::numeric_limits<double>::infinity()) const;
  /// Appends to `out` every vertex used by a triangle and within Euclidean
  /// distance `radius` of `center` (inclusive). The order is the tree's:
  /// callers that sum over the result must not depend on it.
  void vertices_within(const Vec3& center, double radius, std::vector<int>& out) const;
  /// Appends every triangle with a vertex within `radius` of `center`.
  void triangles_within(const Vec3& center, double radius, std::vector<int>& out) const;
  /// The bounding box of the vertices used by triangles (the octree root's box).
  Box3 bounds() const;
  /// Mean of all positions (the pivot of manipulations without a center).
  Vec3 centroid() const;

  // ------------------------------------------------------------ editing
  /// Moves a vertex. Normals and the octree follow at the next refresh().
  void set_position(int v, const Vec3& p);
  /// Recomputes normals and refits the octree where anything changed since the
  /// last refresh. Brushes call it after every dab.
  void refresh();
  /// Applies an affine map to every vertex, then recomputes every normal and
  /// rebuilds the octree.
  void transform(const Eigen::Affine3d& map);

  // Topology operations (dynamic topology). Indices stay stable while they run:
  // deleted elements are only marked, until compact() moves the last elements
  // into the freed slots. Each returns false (and changes nothing) when the
  // operation would break manifoldness; geometric checks are the caller's.
  /// Splits the edge faced by corner c at `point`; returns the new vertex or -1.
  int split_edge(int c, const Vec3& point);
  /// Collapses the edge faced by corner c (interior edge, neither end on a
  /// boundary, link condition holds) into its first end (corner_vertex(next(c)))
  /// placed at `point`; the second end and the two triangles are deleted.
  bool collapse_edge(int c, const Vec3& point);
  /// True when collapse_edge(c, ...) would keep the mesh manifold.
  bool can_collapse_edge(int c) const;
  /// Replaces the interior edge faced by corner c with the other diagonal of
  /// its two triangles.
  bool flip_edge(int c);
  bool can_flip_edge(int c) const;
  bool triangle_deleted(int t) const { return cv_[3 * static_cast<std::size_t>(t)] < 0; }
  bool vertex_deleted(int v) const { return (vf_[static_cast<std::size_t>(v)] & kDeleted) != 0; }
  /// Removes deleted vertices and triangles by moving the last live ones into
  /// their slots, highest slot first (deterministic). Calls refresh() first.
  void compact();

  // ------------------------------------------------------------ renderer
  /// Dirty ranges since the last call (or construction), then clears them.
  DirtyRanges take_dirty();
  /// Dirty tracking costs a little per edit; replay turns it off.
  void set_dirty_tracking(bool on);

  // ------------------------------------------------------------ undo
  /// Starts recording the state every later edit overwrites.
  void begin_change();
  /// Stops recording and returns what was recorded.
  MeshChange end_change();
  bool recording() const { return recording_; }
  /// Restores the state before `change` (which must be the last change made,
  /// or the last not undone). Normals and octree are restored too.
  void undo(const MeshChange& change);

  // ------------------------------------------------------------ diagnostics
  /// Bytes held by every structure (capacities, not sizes).
  std::size_t memory_bytes() const;
  /// Empty when every internal invariant holds (adjacency symmetric, corner
  /// table consistent, octree holds every live triangle once, leaf boxes
  /// contain their triangles, normals up to date), else the first problem.
  std::string check_invariants() const;
  /// Octree leaf count, for tests and benchmarks.
  int octree_leaf_count() const;
  /// How many times the octree was rebuilt from scratch (tests, benchmarks).
  int octree_rebuild_count() const { return rebuilds_; }

private:
  static constexpr uint8_t kBoundary = 1, kDeleted = 2;

  struct Node {
    Box3 box;             // refit bounds of the triangles below
    Vec3 center;          // cell centre
    double half = 0.0;    // cell half size
    int32_t child = -1;   // first of 8 consecutive children; -1 for a leaf
    int32_t parent = -1;
    int32_t depth = 0;
    uint8_t dirty = 0;     // box must be recomputed from the triangles / children
    uint8_t extended = 0;  // box grew this refresh: ancestors must follow
    uint8_t touches = 0;   // refreshes since the box was last recomputed
    std::vector<int32_t> tris;  // leaf only
  };

  // mesh
  std::vector<Vec3> pos_, nrm_;
  std::vector<int32_t> vc_;   // vertex -> corner
  std::vector<uint8_t> vf_;   // vertex flags
  std::vector<int32_t> cv_;   // corner -> vertex (-1: deleted triangle)
  std::vector<int32_t> oc_;   // corner -> opposite corner

  // octree
  std::vector<Node> nodes_;
  std::vector<int32_t> tleaf_, tslot_;
  std::vector<int32_t> dirty_nodes_;
  bool needs_rebuild_ = false;
  int rebuilds_ = 0;
  static constexpr int kLeafMax = 96;
  static constexpr int kMaxDepth = 24;

  // pending work for refresh()
  std::vector<int32_t> moved_;           // vertices moved since refresh
  std::vector<int32_t> pending_tris_;    // triangles whose geometry/topology changed
  std::vector<uint8_t> vpend_;           // in moved_
  std::vector<int32_t> tpend_;           // in pending_tris_; < 0: face normal cached (refresh)
  std::vector<int32_t> deleted_tris_, deleted_verts_;
  std::vector<int32_t> normal_scratch_, extended_;
  std::vector<Vec3> face_scratch_;
  // dedup stamps for queries and local passes (see new_vertex_stamp())
  mutable std::vector<uint32_t> vstamp_, tstamp_;
  mutable uint32_t vstamp_gen_ = 0, tstamp_gen_ = 0;

  // dirty tracking
  bool track_dirty_ = true;
  std::vector<uint8_t> vdirty_, tdirty_;
  std::vector<int32_t> vdirty_list_, tdirty_list_;
  int last_vcount_ = 0, last_tcount_ = 0;

  // undo recording
  bool recording_ = false;
  uint32_t rec_gen_ = 0;
  std::vector<uint32_t> vrec_, trec_;
  MeshChange rec_;

  void build_adjacency();
  void split_nonmanifold_vertices();
  void compute_all_normals();
  void update_vertex_normal(int v);
  void touch_vertex(int v);
  void touch_triangle(int t);
  void queue_triangle(int t);
  void queue_moved(int v);
  void set_corner(int c, int v);
  void set_opposite(int c, int o);
  void link(int a, int b);
  int add_vertex(const Vec3& p);
  int add_triangle(int a, int b, int c);
  void fix_vertex_corner(int v);
  void rewind_boundary_corner(int v);
  int swing_forward(int c) const {
    const int o = oc_[static_cast<std::size_t>(next(c))];
    return o < 0 ? -1 : next(o);
  }
  int swing_back(int c) const {
    const int o = oc_[static_cast<std::size_t>(prev(c))];
    return o < 0 ? -1 : prev(o);
  }

public:
  /// Scratch marks shared by the engine's local passes: a fresh stamp value
  /// and the per-vertex / per-triangle stamp arrays (size #V / #F).
  uint32_t new_vertex_stamp() const;
  uint32_t new_triangle_stamp() const;
  std::vector<uint32_t>& vertex_stamps() const { return vstamp_; }
  std::vector<uint32_t>& triangle_stamps() const { return tstamp_; }

private:

  // octree
  void rebuild_octree();
  void octree_insert(int t);
  void octree_remove(int t);
  int octree_locate(const Vec3& p) const;
  void octree_split(int leaf);
  void octree_refit_dirty();
  Vec3 tri_centroid(int t) const;
  bool in_cell(const Node& n, const Vec3& p) const;
  void mark_node_dirty(int n);
};

}  // namespace autosculpt
