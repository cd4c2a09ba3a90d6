#include "autosculpt/sculpt/sculpt_mesh.h"

#include <algorithm>
#include <cmath>

#include "autosculpt/core/error.h"

namespace autosculpt {

namespace {

inline std::size_t z(int i) { return static_cast<std::size_t>(i); }

double box_distance_sq(const Box3& b, const Vec3& p) {
  double d = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double lo = b.min()[k], hi = b.max()[k];
    if (lo > hi) return std::numeric_limits<double>::infinity();  // empty box
    const double x = p[k];
    if (x < lo) d += (lo - x) * (lo - x);
    else if (x > hi) d += (x - hi) * (x - hi);
  }
  return d;
}

// Slab test; returns the entry parameter or +inf when the ray misses.
double ray_box(const Box3& b, const Vec3& o, const Vec3& inv, double max_t) {
  double t0 = 0.0, t1 = max_t;
  for (int k = 0; k < 3; ++k) {
    const double lo = b.min()[k], hi = b.max()[k];
    if (lo > hi) return std::numeric_limits<double>::infinity();
    double a = (lo - o[k]) * inv[k], c = (hi - o[k]) * inv[k];
    if (std::isnan(a) || std::isnan(c)) {  // direction 0 along k and origin on a slab plane
      if (o[k] < lo || o[k] > hi) return std::numeric_limits<double>::infinity();
      continue;
    }
    if (a > c) std::swap(a, c);
    // Widened by a few ulps so rounding never culls a box whose triangle the
    // (exact-edged) triangle test would hit on the box's face.
    t0 = std::max(t0, a * (a > 0 ? 1.0 - 1e-12 : 1.0 + 1e-12));
    t1 = std::min(t1, c * (c > 0 ? 1.0 + 1e-12 : 1.0 - 1e-12));
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0;
}

// The (area-weighted) face normal: the one formula every normal uses, so a
// cached face normal and a recomputed one agree bit for bit.
inline void face_normal(const double* a, const double* b, const double* d, double* f) {
  const double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
  const double wx = d[0] - a[0], wy = d[1] - a[1], wz = d[2] - a[2];
  f[0] = uy * wz - uz * wy;
  f[1] = uz * wx - ux * wz;
  f[2] = ux * wy - uy * wx;
}

}  // namespace

// ====================================================================== build

SculptMesh::SculptMesh(const TriangleMesh& mesh) {
  const std::string problem = mesh.check();
  if (!problem.empty()) throw Error("", "", "sculpt mesh: " + problem);
  pos_ = mesh.positions;
  cv_.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // degenerate by index
    cv_.insert(cv_.end(), {t[0], t[1], t[2]});
  }
  build_adjacency();
  split_nonmanifold_vertices();
  const std::size_t nv = pos_.size(), nt = cv_.size() / 3;
  nrm_.assign(nv, Vec3::UnitZ());
  vpend_.assign(nv, 0);
  vstamp_.assign(nv, 0);
  vdirty_.assign(nv, 0);
  vrec_.assign(nv, 0);
  tpend_.assign(nt, 0);
  tstamp_.assign(nt, 0);
  tdirty_.assign(nt, 0);
  trec_.assign(nt, 0);
  tleaf_.assign(nt, -1);
  tslot_.assign(nt, -1);
  compute_all_normals();
  rebuild_octree();
  rebuilds_ = 0;
  // A renderer's first take_dirty() sees counts_changed and uploads everything.
  vdirty_list_.clear();
  std::fill(vdirty_.begin(), vdirty_.end(), 0);
}

void SculptMesh::build_adjacency() {
  const std::size_t n = cv_.size();
  struct E {
    uint64_t key;
    int32_t corner;
  };
  std::vector<E> e(n);
  for (std::size_t c = 0; c < n; ++c) {
    const int ci = static_cast<int>(c);
    const uint32_t a = static_cast<uint32_t>(cv_[z(next(ci))]);
    const uint32_t b = static_cast<uint32_t>(cv_[z(prev(ci))]);
    const uint64_t lo = std::min(a, b), hi = std::max(a, b);
    e[c] = {(lo << 32) | hi, static_cast<int32_t>(c)};
  }
  std::sort(e.begin(), e.end(), [](const E& x, const E& y) {
    return x.key != y.key ? x.key < y.key : x.corner < y.corner;
  });
  oc_.assign(n, -1);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && e[j].key == e[i].key) ++j;
    if (j - i == 2) {
      const int c1 = e[i].corner, c2 = e[i + 1].corner;
      // Pair only when the two triangles traverse the edge in opposite directions.
      if (cv_[z(next(c1))] == cv_[z(prev(c2))] && cv_[z(prev(c1))] == cv_[z(next(c2))]) {
        oc_[z(c1)] = c2;
        oc_[z(c2)] = c1;
      }
    }
    i = j;
  }
}

void SculptMesh::split_nonmanifold_vertices() {
  const std::size_t nv = pos_.size(), nc = cv_.size();
  // vertex -> corners, in corner order (CSR)
  std::vector<int32_t> start(nv + 1, 0), list(nc);
  for (int32_t v : cv_) ++start[z(v) + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  {
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t c = 0; c < nc; ++c) list[z(fill[z(cv_[c])]++)] = static_cast<int32_t>(c);
  }
  vc_.assign(nv, -1);
  vf_.assign(nv, 0);
  std::vector<uint8_t> seen(nc, 0);
  std::vector<int> fan;
  for (std::size_t v = 0; v < nv; ++v) {
    bool first = true;
    for (int32_t k = start[v]; k < start[v + 1]; ++k) {
      const int c0 = list[z(k)];
      if (seen[z(c0)]) continue;
      // rewind to the start of this fan (or back to c0 on a closed fan)
      int s = c0;
      bool open = false;
      for (;;) {
        const int b = swing_back(s);
        if (b < 0) { open = true; break; }
        if (b == c0) break;
        s = b;
      }
      fan.clear();
      int c = s;
      do {
        fan.push_back(c);
        seen[z(c)] = 1;
        c = swing_forward(c);
      } while (c >= 0 && c != s);
      int target = static_cast<int>(v);
      if (!first) {
        target = static_cast<int>(pos_.size());
        pos_.push_back(pos_[v]);
        vc_.push_back(-1);
        vf_.push_back(0);
        for (int fc : fan) cv_[z(fc)] = target;
      }
      first = false;
      vc_[z(target)] = s;
      if (open) vf_[z(target)] |= kBoundary;
    }
  }
}

// ====================================================================== adjacency

void SculptMesh::vertex_fan(int v, std::vector<int>& corners) const {
  corners.clear();
  const int s = vc_[z(v)];
  if (s < 0) return;
  int c = s;
  do {
    corners.push_back(c);
    c = swing_forward(c);
  } while (c >= 0 && c != s && corners.size() < cv_.size());
}

void SculptMesh::vertex_ring(int v, std::vector<int>& ring) const {
  ring.clear();
  const int s = vc_[z(v)];
  if (s < 0) return;
  int c = s;
  int last = -1;
  do {
    ring.push_back(cv_[z(next(c))]);
    last = c;
    c = swing_forward(c);
  } while (c >= 0 && c != s && ring.size() < cv_.size());
  if (c < 0) ring.push_back(cv_[z(prev(last))]);  // open fan: the far end
}

int SculptMesh::valence(int v) const {
  const int s = vc_[z(v)];
  if (s < 0) return 0;
  int n = 0, c = s;
  do {
    ++n;
    c = swing_forward(c);
  } while (c >= 0 && c != s && n <= static_cast<int>(cv_.size()));
  return c < 0 ? n + 1 : n;
}

void SculptMesh::rewind_boundary_corner(int v) {
  if (!(vf_[z(v)] & kBoundary)) return;
  int s = vc_[z(v)];
  if (s < 0) return;
  const int c0 = s;
  for (;;) {
    const int b = swing_back(s);
    if (b < 0 || b == c0) break;
    s = b;
  }
  if (s != vc_[z(v)]) {
    touch_vertex(v);
    vc_[z(v)] = s;
  }
}

void SculptMesh::fix_vertex_corner(int v) { rewind_boundary_corner(v); }

uint32_t SculptMesh::new_vertex_stamp() const {
  if (vstamp_.size() != pos_.size()) vstamp_.resize(pos_.size(), 0);
  if (++vstamp_gen_ == 0) {
    std::fill(vstamp_.begin(), vstamp_.end(), 0);
    vstamp_gen_ = 1;
  }
  return vstamp_gen_;
}

uint32_t SculptMesh::new_triangle_stamp() const {
  if (tstamp_.size() != cv_.size() / 3) tstamp_.resize(cv_.size() / 3, 0);
  if (++tstamp_gen_ == 0) {
    std::fill(tstamp_.begin(), tstamp_.end(), 0);
    tstamp_gen_ = 1;
  }
  return tstamp_gen_;
}

// ====================================================================== normals

void SculptMesh::update_vertex_normal(int v) {
  double sx = 0.0, sy = 0.0, sz = 0.0;
  const int s = vc_[z(v)];
  if (s >= 0) {
    int c = s, guard = 0;
    do {
      const std::size_t t = z(c / 3);
      double f[3];
      const int32_t cached = tpend_[t];
      if (cached < 0) {
        const Vec3& fc = face_scratch_[z(-cached - 1)];
        f[0] = fc[0];
        f[1] = fc[1];
        f[2] = fc[2];
      } else {
        face_normal(pos_[z(cv_[3 * t])].data(), pos_[z(cv_[3 * t + 1])].data(),
                    pos_[z(cv_[3 * t + 2])].data(), f);
      }
      if (std::isfinite(f[0]) && std::isfinite(f[1]) && std::isfinite(f[2])) {
        sx += f[0];
        sy += f[1];
        sz += f[2];
      }
      c = swing_forward(c);
    } while (c >= 0 && c != s && ++guard < 1 << 20);
  }
  const double len = std::sqrt(sx * sx + sy * sy + sz * sz);
  const Vec3 n = (len > 0.0 && std::isfinite(len)) ? Vec3(sx / len, sy / len, sz / len) : Vec3::UnitZ();
  if (n != nrm_[z(v)]) {
    touch_vertex(v);
    nrm_[z(v)] = n;
  }
}

void SculptMesh::compute_all_normals() {
  for (int v = 0; v < vertex_count(); ++v)
    if (!vertex_deleted(v)) update_vertex_normal(v);
}

// ====================================================================== bookkeeping

void SculptMesh::touch_vertex(int v) {
  if (recording_ && v < rec_.old_vertex_count && vrec_[z(v)] != rec_gen_) {
    vrec_[z(v)] = rec_gen_;
    rec_.vertices.push_back({v, pos_[z(v)], nrm_[z(v)], vc_[z(v)], vf_[z(v)]});
  }
  if (track_dirty_ && !vdirty_[z(v)]) {
    vdirty_[z(v)] = 1;
    vdirty_list_.push_back(v);
  }
}

void SculptMesh::touch_triangle(int t) {
  if (recording_ && t < rec_.old_triangle_count && trec_[z(t)] != rec_gen_) {
    trec_[z(t)] = rec_gen_;
    const std::size_t c = 3 * z(t);
    rec_.triangles.push_back({t, {cv_[c], cv_[c + 1], cv_[c + 2]}, {oc_[c], oc_[c + 1], oc_[c + 2]}});
  }
  if (track_dirty_ && !tdirty_[z(t)]) {
    tdirty_[z(t)] = 1;
    tdirty_list_.push_back(t);
  }
}

void SculptMesh::queue_triangle(int t) {
  if (!tpend_[z(t)]) {
    tpend_[z(t)] = 1;
    pending_tris_.push_back(t);
  }
}

void SculptMesh::queue_moved(int v) {
  if (!vpend_[z(v)]) {
    vpend_[z(v)] = 1;
    moved_.push_back(v);
  }
}

void SculptMesh::set_corner(int c, int v) {
  touch_triangle(c / 3);
  cv_[z(c)] = v;
  queue_triangle(c / 3);
}

void SculptMesh::set_opposite(int c, int o) {
  if (oc_[z(c)] == o) return;
  touch_triangle(c / 3);
  oc_[z(c)] = o;
}

void SculptMesh::link(int a, int b) {
  if (a >= 0) set_opposite(a, b);
  if (b >= 0) set_opposite(b, a);
}

// Arrays grow by a quarter (not the usual doubling) so that a mesh grown by
// dynamic topology keeps well under 150 bytes per triangle.
template <class V>
static void grow(V& v, std::size_t extra) {
  if (v.size() + extra > v.capacity()) v.reserve(v.size() + extra + v.size() / 4 + 64);
}

int SculptMesh::add_vertex(const Vec3& p) {
  const int v = vertex_count();
  grow(pos_, 1);
  grow(nrm_, 1);
  grow(vc_, 1);
  grow(vf_, 1);
  grow(vpend_, 1);
  grow(vstamp_, 1);
  grow(vdirty_, 1);
  grow(vrec_, 1);
  pos_.push_back(p);
  nrm_.push_back(Vec3::UnitZ());
  vc_.push_back(-1);
  vf_.push_back(0);
  vpend_.push_back(0);
  vstamp_.push_back(0);
  vdirty_.push_back(0);
  vrec_.push_back(0);
  touch_vertex(v);
  return v;
}

int SculptMesh::add_triangle(int a, int b, int c) {
  const int t = triangle_count();
  grow(cv_, 3);
  grow(oc_, 3);
  grow(tleaf_, 1);
  grow(tslot_, 1);
  grow(tpend_, 1);
  grow(tstamp_, 1);
  grow(tdirty_, 1);
  grow(trec_, 1);
  cv_.insert(cv_.end(), {a, b, c});
  oc_.insert(oc_.end(), {-1, -1, -1});
  tleaf_.push_back(-1);
  tslot_.push_back(-1);
  tpend_.push_back(0);
  tstamp_.push_back(0);
  tdirty_.push_back(0);
  trec_.push_back(0);
  touch_triangle(t);
  queue_triangle(t);
  return t;
}

void SculptMesh::set_position(int v, const Vec3& p) {
  touch_vertex(v);
  pos_[z(v)] = p;
  queue_moved(v);
}

Vec3 SculptMesh::tri_centroid(int t) const {
  const std::size_t c = 3 * z(t);
  return (pos_[z(cv_[c])] + pos_[z(cv_[c + 1])] + pos_[z(cv_[c + 2])]) / 3.0;
}

void SculptMesh::refresh() {
  for (int v : moved_) {
    vpend_[z(v)] = 0;
    if (vertex_deleted(v)) continue;
    const int s0 = vc_[z(v)];
    if (s0 < 0) continue;
    int c = s0;
    do {
      queue_triangle(c / 3);
      c = swing_forward(c);
    } while (c >= 0 && c != s0);
  }
  moved_.clear();
  if (pending_tris_.empty()) {
    if (needs_rebuild_) rebuild_octree();
    return;
  }
  const uint32_t stamp = new_vertex_stamp();
  std::vector<int32_t>& verts = normal_scratch_;
  verts.clear();
  face_scratch_.clear();
  for (int t : pending_tris_) {
    if (t >= triangle_count() || triangle_deleted(t)) {
      if (t < triangle_count()) tpend_[z(t)] = 0;
      continue;
    }
    const std::size_t c = 3 * z(t);
    const Vec3& p0 = pos_[z(cv_[c])];
    const Vec3& p1 = pos_[z(cv_[c + 1])];
    const Vec3& p2 = pos_[z(cv_[c + 2])];
    Vec3 f;
    face_normal(p0.data(), p1.data(), p2.data(), f.data());
    face_scratch_.push_back(f);
    tpend_[z(t)] = -static_cast<int32_t>(face_scratch_.size());
    const Vec3 cen = (p0 + p1 + p2) / 3.0;
    const int leaf = tleaf_[z(t)];
    if (leaf < 0) {
      octree_insert(t);
    } else if (!in_cell(nodes_[z(leaf)], cen)) {
      octree_remove(t);
      octree_insert(t);
    } else {
      // The triangle stays: grow its leaf's box (tightened now and then below).
      Node& nd = nodes_[z(leaf)];
      nd.box.extend(p0);
      nd.box.extend(p1);
      nd.box.extend(p2);
      if (!nd.extended) {
        nd.extended = 1;
        extended_.push_back(leaf);
      }
    }
    for (std::size_t k = 0; k < 3; ++k) {
      const int v = cv_[c + k];
      if (vstamp_[z(v)] != stamp) {
        vstamp_[z(v)] = stamp;
        verts.push_back(v);
      }
    }
  }
  for (int leaf : extended_) {
    Node& nd = nodes_[z(leaf)];
    nd.extended = 0;
    if (++nd.touches >= 16 || nd.dirty) {
      mark_node_dirty(leaf);
      continue;
    }
    for (int ch = leaf, p = nd.parent; p >= 0; ch = p, p = nodes_[z(p)].parent) {
      const Box3& cb = nodes_[z(ch)].box;
      if (nodes_[z(p)].box.contains(cb)) break;
      nodes_[z(p)].box.extend(cb);
    }
  }
  extended_.clear();
  if (needs_rebuild_) rebuild_octree();
  else octree_refit_dirty();
  for (int v : verts) update_vertex_normal(v);
  for (int t : pending_tris_)
    if (t < triangle_count()) tpend_[z(t)] = 0;
  pending_tris_.clear();
}

void SculptMesh::transform(const Eigen::Affine3d& map) {
  refresh();
  for (int v = 0; v < vertex_count(); ++v) {
    if (vertex_deleted(v)) continue;
    touch_vertex(v);
    pos_[z(v)] = map * pos_[z(v)];
  }
  compute_all_normals();
  rebuild_octree();
}

Box3 SculptMesh::bounds() const {
  if (nodes_.empty()) return Box3();
  return nodes_[0].box;
}

Vec3 SculptMesh::centroid() const {
  Vec3 c = Vec3::Zero();
  std::size_t n = 0;
  for (int v = 0; v < vertex_count(); ++v) {
    if (vertex_deleted(v)) continue;
    c += pos_[z(v)];
    ++n;
  }
  return n ? Vec3(c / static_cast<double>(n)) : c;
}

// ====================================================================== octree

bool SculptMesh::in_cell(const Node& n, const Vec3& p) const {
  // Loose: a triangle moves to another leaf only once its centroid is a
  // quarter cell outside its own, so small brush moves do not churn the tree.
  const double h = n.half * 1.25;
  return std::abs(p.x() - n.center.x()) <= h && std::abs(p.y() - n.center.y()) <= h &&
         std::abs(p.z() - n.center.z()) <= h;
}

void SculptMesh::mark_node_dirty(int n) {
  if (!nodes_[z(n)].dirty) {
    nodes_[z(n)].dirty = 1;
    dirty_nodes_.push_back(n);
  }
}

void SculptMesh::rebuild_octree() {
  ++rebuilds_;
  needs_rebuild_ = false;
  nodes_.clear();
  dirty_nodes_.clear();
  Box3 box;
  const int nt = triangle_count();
  for (int t = 0; t < nt; ++t) {
    tleaf_[z(t)] = -1;
    tslot_[z(t)] = -1;
    if (triangle_deleted(t)) continue;
    box.extend(tri_centroid(t));
  }
  Node root;
  if (box.isEmpty()) {
    root.center = Vec3::Zero();
    root.half = 1.0;
  } else {
    root.center = box.center();
    const double ext = box.sizes().maxCoeff();
    // A margin so that growing shapes rarely leave the root cell. A mesh whose
    // centroids all coincide gets a cell relative to its coordinates.
    root.half = ext > 0.0 ? 0.75 * ext : std::max(1e-300, root.center.cwiseAbs().maxCoeff());
    if (!(root.half > 0.0) || !std::isfinite(root.half)) root.half = 1.0;
  }
  nodes_.push_back(std::move(root));
  for (int t = 0; t < nt; ++t)
    if (!triangle_deleted(t)) octree_insert(t);
  needs_rebuild_ = false;
  dirty_nodes_.clear();
  for (std::size_t n = 0; n < nodes_.size(); ++n) {
    nodes_[n].dirty = 1;
    dirty_nodes_.push_back(static_cast<int32_t>(n));
  }
  octree_refit_dirty();
}

int SculptMesh::octree_locate(const Vec3& p) const {
  int n = 0;
  while (nodes_[z(n)].child >= 0) {
    const Node& nd = nodes_[z(n)];
    const int idx = (p.x() >= nd.center.x() ? 1 : 0) | (p.y() >= nd.center.y() ? 2 : 0) |
                    (p.z() >= nd.center.z() ? 4 : 0);
    n = nd.child + idx;
  }
  return n;
}

void SculptMesh::octree_insert(int t) {
  const Vec3 cen = tri_centroid(t);
  const Node& root = nodes_[0];
  if (std::abs(cen.x() - root.center.x()) > root.half || std::abs(cen.y() - root.center.y()) > root.half ||
      std::abs(cen.z() - root.center.z()) > root.half)
    needs_rebuild_ = true;
  const int leaf = octree_locate(cen);
  Node& nd = nodes_[z(leaf)];
  tleaf_[z(t)] = leaf;
  tslot_[z(t)] = static_cast<int32_t>(nd.tris.size());
  nd.tris.push_back(t);
  const std::size_t c = 3 * z(t);
  for (int k = 0; k < 3; ++k) nd.box.extend(pos_[z(cv_[c + z(k)])]);
  mark_node_dirty(leaf);
  if (static_cast<int>(nd.tris.size()) > kLeafMax && nd.depth < kMaxDepth) octree_split(leaf);
}

void SculptMesh::octree_remove(int t) {
  const int leaf = tleaf_[z(t)];
  if (leaf < 0) return;
  Node& nd = nodes_[z(leaf)];
  const int slot = tslot_[z(t)];
  const int last = nd.tris.back();
  nd.tris[z(slot)] = last;
  tslot_[z(last)] = slot;
  nd.tris.pop_back();
  tleaf_[z(t)] = -1;
  tslot_[z(t)] = -1;
  mark_node_dirty(leaf);
}

void SculptMesh::octree_split(int leaf) {
  const int first = static_cast<int>(nodes_.size());
  {
    const Node& p = nodes_[z(leaf)];
    const double h = p.half / 2;
    const Vec3 c = p.center;
    const int depth = p.depth + 1;
    for (int i = 0; i < 8; ++i) {
      Node ch;
      ch.center = c + Vec3((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h);
      ch.half = h;
      ch.parent = leaf;
      ch.depth = depth;
      nodes_.push_back(std::move(ch));
      mark_node_dirty(static_cast<int>(nodes_.size()) - 1);
    }
  }
  std::vector<int32_t> tris;
  tris.swap(nodes_[z(leaf)].tris);
  nodes_[z(leaf)].child = first;
  mark_node_dirty(leaf);
  // Into the child whose cell holds the centroid, clamped to this subtree: a
  // loose triangle's centroid may lie a little outside the splitting cell.
  const Vec3 pc = nodes_[z(leaf)].center;
  for (int t : tris) {
    const Vec3 cen = tri_centroid(t);
    const int n = first + ((cen.x() >= pc.x() ? 1 : 0) | (cen.y() >= pc.y() ? 2 : 0) |
                           (cen.z() >= pc.z() ? 4 : 0));
    Node& nd = nodes_[z(n)];
    tleaf_[z(t)] = n;
    tslot_[z(t)] = static_cast<int32_t>(nd.tris.size());
    nd.tris.push_back(t);
  }
  for (int i = 0; i < 8; ++i) {
    Node& nd = nodes_[z(first + i)];
    nd.box.setEmpty();
    for (int t : nd.tris)
      for (int k = 0; k < 3; ++k) nd.box.extend(pos_[z(cv_[3 * z(t) + z(k)])]);
  }
  for (int i = 0; i < 8; ++i)
    if (static_cast<int>(nodes_[z(first + i)].tris.size()) > kLeafMax &&
        nodes_[z(first + i)].depth < kMaxDepth)
      octree_split(first + i);
}

void SculptMesh::octree_refit_dirty() {
  // Dirty leaves are refit from their triangles; then every ancestor of a
  // dirty node, deepest first, from its children.
  std::vector<int32_t> inner;
  std::vector<int32_t> work;
  work.swap(dirty_nodes_);
  std::sort(work.begin(), work.end());
  for (int n : work) {
    Node& nd = nodes_[z(n)];
    if (!nd.dirty) continue;
    if (nd.child < 0) {
      nd.box.setEmpty();
      for (int t : nd.tris) {
        const std::size_t c = 3 * z(t);
        nd.box.extend(pos_[z(cv_[c])]);
        nd.box.extend(pos_[z(cv_[c + 1])]);
        nd.box.extend(pos_[z(cv_[c + 2])]);
      }
      nd.dirty = 0;
      nd.touches = 0;
      for (int p = nd.parent; p >= 0; p = nodes_[z(p)].parent) {
        if (nodes_[z(p)].dirty == 2) break;
        nodes_[z(p)].dirty = 2;
        inner.push_back(p);
      }
    } else if (nd.dirty == 1) {
      nd.dirty = 2;
      inner.push_back(n);
      for (int p = nd.parent; p >= 0; p = nodes_[z(p)].parent) {
        if (nodes_[z(p)].dirty == 2) break;
        nodes_[z(p)].dirty = 2;
        inner.push_back(p);
      }
    }
  }
  std::sort(inner.begin(), inner.end(), [&](int a, int b) {
    return nodes_[z(a)].depth != nodes_[z(b)].depth ? nodes_[z(a)].depth > nodes_[z(b)].depth : a < b;
  });
  for (int n : inner) {
    Node& nd = nodes_[z(n)];
    nd.box.setEmpty();
    for (int i = 0; i < 8; ++i) {
      const Box3& cb = nodes_[z(nd.child + i)].box;
      if (!cb.isEmpty()) nd.box.extend(cb);
    }
    nd.dirty = 0;
  }
}

int SculptMesh::octree_leaf_count() const {
  int n = 0;
  for (const Node& nd : nodes_) n += nd.child < 0 ? 1 : 0;
  return n;
}

// ====================================================================== queries

std::optional<RayHit> SculptMesh::pick(const Vec3& origin, const Vec3& direction,
                                       double max_t) const {
  if (nodes_.empty() || !origin.allFinite() || !direction.allFinite() ||
      direction.squaredNorm() == 0.0 || std::isnan(max_t))
    return std::nullopt;
  const Vec3 inv(1.0 / direction.x(), 1.0 / direction.y(), 1.0 / direction.z());
  // Watertight ray-triangle test (after Woop, Benthin and Wald, "Watertight
  // Ray/Triangle Intersection", JCGT 2013): the vertices are moved into a
  // frame where the ray is the +z axis, and each edge's side is decided from
  // those moved vertices alone. A shared edge gets the same value (negated)
  // in both triangles, so a ray through an edge or a vertex of a closed mesh
  // cannot slip between its triangles, as it can with Moller-Trumbore.
  int kz = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(direction[k]) > std::abs(direction[kz])) kz = k;
  const int kx = (kz + 1) % 3, ky = (kz + 2) % 3;
  const double sz = 1.0 / direction[kz];
  const double sx = direction[kx] * sz, sy = direction[ky] * sz;
  RayHit best;
  double best_t = max_t;
  std::vector<std::pair<double, int>> stack;
  stack.push_back({ray_box(nodes_[0].box, origin, inv, max_t), 0});
  while (!stack.empty()) {
    const auto [tn, n] = stack.back();
    stack.pop_back();
    if (!(tn <= best_t)) continue;
    const Node& nd = nodes_[z(n)];
    if (nd.child >= 0) {
      for (int i = 0; i < 8; ++i) {
        const double tc = ray_box(nodes_[z(nd.child + i)].box, origin, inv, best_t);
        if (tc <= best_t) stack.push_back({tc, nd.child + i});
      }
      continue;
    }
    for (int t : nd.tris) {
      const std::size_t c = 3 * z(t);
      const Vec3 a = pos_[z(cv_[c])] - origin, b = pos_[z(cv_[c + 1])] - origin,
                 d = pos_[z(cv_[c + 2])] - origin;
      const double ax = a[kx] - sx * a[kz], ay = a[ky] - sy * a[kz];
      const double bx = b[kx] - sx * b[kz], by = b[ky] - sy * b[kz];
      const double dx = d[kx] - sx * d[kz], dy = d[ky] - sy * d[kz];
      const double eu = dx * by - dy * bx;  // edge b-d: a's weight
      const double ev = ax * dy - ay * dx;  // edge d-a: b's weight
      const double ew = bx * ay - by * ax;  // edge a-b: d's weight
      if ((eu < 0.0 || ev < 0.0 || ew < 0.0) && (eu > 0.0 || ev > 0.0 || ew > 0.0)) continue;
      const double det = eu + ev + ew;
      if (det == 0.0 || !std::isfinite(det)) continue;
      const double tt = (eu * a[kz] + ev * b[kz] + ew * d[kz]) * sz / det;
      if (!(tt >= 0.0) || tt > best_t) continue;
      if (tt == best_t && best.triangle >= 0 && t > best.triangle) continue;
      best_t = tt;
      best.triangle = t;
      best.t = tt;
      best.barycentric = Vec3(eu / det, ev / det, ew / det);
    }
  }
  if (best.triangle < 0) return std::nullopt;
  best.point = origin + best.t * direction;
  return best;
}

// Calls leaf(tris) for every octree leaf whose box comes within sqrt(r2) of
// `center`, depth first, children in order (the one walk both range queries use).
namespace {
template <class Nodes, class Leaf>
void for_each_leaf_near(const Nodes& nodes, const Vec3& center, double r2, Leaf&& leaf) {
  std::vector<int32_t> stack{0};
  while (!stack.empty()) {
    const auto& nd = nodes[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    if (box_distance_sq(nd.box, center) > r2) continue;
    if (nd.child >= 0) {
      for (int i = 7; i >= 0; --i) stack.push_back(nd.child + i);
      continue;
    }
    leaf(nd.tris);
  }
}
}  // namespace

void SculptMesh::vertices_within(const Vec3& center, double radius, std::vector<int>& out) const {
  if (nodes_.empty() || !(radius >= 0.0) || !center.allFinite()) return;
  const double r2 = radius * radius;
  const uint32_t stamp = new_vertex_stamp();
  for_each_leaf_near(nodes_, center, r2, [&](const std::vector<int32_t>& tris) {
    for (int t : tris) {
      const std::size_t c = 3 * z(t);
      for (std::size_t k = 0; k < 3; ++k) {
        const int v = cv_[c + k];
        if (vstamp_[z(v)] == stamp) continue;
        vstamp_[z(v)] = stamp;
        if ((pos_[z(v)] - center).squaredNorm() <= r2) out.push_back(v);
      }
    }
  });
}

void SculptMesh::triangles_within(const Vec3& center, double radius, std::vector<int>& out) const {
  if (nodes_.empty() || !(radius >= 0.0) || !center.allFinite()) return;
  const double r2 = radius * radius;
  for_each_leaf_near(nodes_, center, r2, [&](const std::vector<int32_t>& tris) {
    for (int t : tris) {
      const std::size_t c = 3 * z(t);
      if ((pos_[z(cv_[c])] - center).squaredNorm() <= r2 ||
          (pos_[z(cv_[c + 1])] - center).squaredNorm() <= r2 ||
          (pos_[z(cv_[c + 2])] - center).squaredNorm() <= r2)
        out.push_back(t);
    }
  });
}

// ====================================================================== topology

int SculptMesh::split_edge(int c, const Vec3& p) {
  if (c < 0 || c >= static_cast<int>(cv_.size()) || triangle_deleted(c / 3) || !p.allFinite())
    return -1;
  const int cn = next(c), cp = prev(c);
  const int x = cv_[z(c)], a = cv_[z(cn)], b = cv_[z(cp)];
  const int o = oc_[z(c)];
  const int old_on = oc_[z(cn)];  // outer across b->x
  const int m = add_vertex(p);
  // t0 (x,a,b) -> (x,a,m); t2 = (x,m,b)
  const int t2 = add_triangle(x, m, b);
  const int k0 = 3 * t2, k1 = k0 + 1, k2 = k0 + 2;
  set_corner(cp, m);
  if (o >= 0) {
    const int on = next(o), op = prev(o);
    const int y = cv_[z(o)];
    const int old_onn = oc_[z(on)];  // outer across a->y
    // t1 (y,b,a) -> (y,b,m); t3 = (y,m,a)
    const int t3 = add_triangle(y, m, a);
    const int j0 = 3 * t3, j1 = j0 + 1, j2 = j0 + 2;
    set_corner(op, m);
    link(c, j0);
    link(cn, k2);
    link(k0, o);
    link(k1, old_on);
    link(on, j2);
    link(j1, old_onn);
    touch_vertex(m);
    vc_[z(m)] = cp;
    if (vc_[z(b)] == cp) { touch_vertex(b); vc_[z(b)] = k2; }
    if (vc_[z(a)] == op) { touch_vertex(a); vc_[z(a)] = j2; }
    rewind_boundary_corner(a);
    rewind_boundary_corner(b);
    rewind_boundary_corner(x);
    rewind_boundary_corner(y);
  } else {
    set_opposite(c, -1);
    link(cn, k2);
    set_opposite(k0, -1);
    link(k1, old_on);
    touch_vertex(m);
    vc_[z(m)] = cp;
    vf_[z(m)] |= kBoundary;
    if (vc_[z(b)] == cp) { touch_vertex(b); vc_[z(b)] = k2; }
    rewind_boundary_corner(m);
    rewind_boundary_corner(a);
    rewind_boundary_corner(b);
    rewind_boundary_corner(x);
  }
  queue_triangle(c / 3);
  if (o >= 0) queue_triangle(o / 3);
  return m;
}

bool SculptMesh::can_collapse_edge(int c) const {
  if (c < 0 || c >= static_cast<int>(cv_.size()) || triangle_deleted(c / 3)) return false;
  const int o = oc_[z(c)];
  if (o < 0) return false;
  const int a = cv_[z(next(c))], b = cv_[z(prev(c))], x = cv_[z(c)], y = cv_[z(o)];
  if (x == y || is_boundary_vertex(a) || is_boundary_vertex(b)) return false;
  if (valence(x) <= 3 || valence(y) <= 3) return false;
  // link condition: the rings of a and b share exactly x and y
  std::vector<int> ra, rb;
  vertex_ring(a, ra);
  vertex_ring(b, rb);
  const uint32_t s = new_vertex_stamp();
  for (int v : ra) vstamp_[z(v)] = s;
  int shared = 0;
  for (int v : rb)
    if (vstamp_[z(v)] == s) ++shared;
  if (shared != 2) return false;
  // x and y must not already be joined (the tetrahedron case)
  std::vector<int> rx;
  vertex_ring(x, rx);
  for (int v : rx)
    if (v == y) return false;
  return true;
}

bool SculptMesh::collapse_edge(int c, const Vec3& p) {
  if (!p.allFinite() || !can_collapse_edge(c)) return false;
  const int o = oc_[z(c)];
  const int cn = next(c), cp = prev(c), on = next(o), op = prev(o);
  const int a = cv_[z(cn)], b = cv_[z(cp)], x = cv_[z(c)], y = cv_[z(o)];
  const int t0 = c / 3, t1 = o / 3;
  const int o1 = oc_[z(cp)];  // outer across x->a
  const int o2 = oc_[z(cn)];  // outer across b->x
  const int p1 = oc_[z(op)];  // outer across y->b
  const int p2 = oc_[z(on)];  // outer across a->y
  std::vector<int> fan;
  vertex_fan(b, fan);
  for (int k : fan)
    if (k / 3 != t0 && k / 3 != t1) set_corner(k, a);
  link(o1, o2);
  link(p1, p2);
  // delete t0, t1
  for (int t : {t0, t1}) {
    octree_remove(t);
    touch_triangle(t);
    for (int k = 0; k < 3; ++k) {
      cv_[3 * z(t) + z(k)] = -1;
      oc_[3 * z(t) + z(k)] = -1;
    }
    deleted_tris_.push_back(t);
  }
  touch_vertex(b);
  vf_[z(b)] |= kDeleted;
  vc_[z(b)] = -1;
  deleted_verts_.push_back(b);
  touch_vertex(a);
  pos_[z(a)] = p;
  vc_[z(a)] = next(o1);
  if (vc_[z(x)] / 3 == t0 || vc_[z(x)] / 3 == t1) { touch_vertex(x); vc_[z(x)] = prev(o1); }
  if (vc_[z(y)] / 3 == t0 || vc_[z(y)] / 3 == t1) { touch_vertex(y); vc_[z(y)] = prev(p1); }
  rewind_boundary_corner(x);
  rewind_boundary_corner(y);
  queue_moved(a);
  return true;
}

bool SculptMesh::can_flip_edge(int c) const {
  if (c < 0 || c >= static_cast<int>(cv_.size()) || triangle_deleted(c / 3)) return false;
  const int o = oc_[z(c)];
  if (o < 0) return false;
  const int a = cv_[z(next(c))], b = cv_[z(prev(c))], x = cv_[z(c)], y = cv_[z(o)];
  if (x == y) return false;
  if (valence(a) <= 3 || valence(b) <= 3) return false;
  std::vector<int> rx;
  vertex_ring(x, rx);
  for (int v : rx)
    if (v == y) return false;
  return true;
}

bool SculptMesh::flip_edge(int c) {
  if (!can_flip_edge(c)) return false;
  const int o = oc_[z(c)];
  const int cn = next(c), cp = prev(c), on = next(o), op = prev(o);
  const int a = cv_[z(cn)], b = cv_[z(cp)], x = cv_[z(c)], y = cv_[z(o)];
  const int e2 = oc_[z(cn)];  // outer across b->x
  const int e4 = oc_[z(on)];  // outer across a->y
  // t0 (x,a,b) -> (x,a,y); t1 (y,b,a) -> (y,b,x)
  set_corner(cp, y);
  set_corner(op, x);
  link(c, e4);
  link(o, e2);
  link(cn, on);
  if (vc_[z(a)] == op) { touch_vertex(a); vc_[z(a)] = cn; }
  if (vc_[z(b)] == cp) { touch_vertex(b); vc_[z(b)] = on; }
  rewind_boundary_corner(a);
  rewind_boundary_corner(b);
  rewind_boundary_corner(x);
  rewind_boundary_corner(y);
  return true;
}

void SculptMesh::compact() {
  refresh();
  if (deleted_tris_.empty() && deleted_verts_.empty()) return;
  // triangles: highest freed slot first, each filled by the current last triangle
  std::sort(deleted_tris_.begin(), deleted_tris_.end(), std::greater<int32_t>());
  deleted_tris_.erase(std::unique(deleted_tris_.begin(), deleted_tris_.end()), deleted_tris_.end());
  for (int i : deleted_tris_) {
    const int last = triangle_count() - 1;
    if (i != last) {
      touch_triangle(i);
      touch_triangle(last);
      const std::size_t ci = 3 * z(i), cl = 3 * z(last);
      for (std::size_t k = 0; k < 3; ++k) {
        cv_[ci + k] = cv_[cl + k];
        oc_[ci + k] = oc_[cl + k];
      }
      for (int k = 0; k < 3; ++k) {
        const int opp = oc_[ci + z(k)];
        if (opp >= 0) {
          touch_triangle(opp / 3);
          oc_[z(opp)] = static_cast<int32_t>(ci) + k;
        }
        const int v = cv_[ci + z(k)];
        if (vc_[z(v)] == static_cast<int32_t>(cl) + k) {
          touch_vertex(v);
          vc_[z(v)] = static_cast<int32_t>(ci) + k;
        }
      }
      tleaf_[z(i)] = tleaf_[z(last)];
      tslot_[z(i)] = tslot_[z(last)];
      if (tleaf_[z(i)] >= 0) nodes_[z(tleaf_[z(i)])].tris[z(tslot_[z(i)])] = i;
    } else {
      touch_triangle(last);
    }
    const std::size_t nt = z(last);
    cv_.resize(3 * nt);
    oc_.resize(3 * nt);
    tleaf_.resize(nt);
    tslot_.resize(nt);
    tpend_.resize(nt);
    tstamp_.resize(nt);
    tdirty_.resize(nt);
    trec_.resize(nt);
  }
  deleted_tris_.clear();
  std::sort(deleted_verts_.begin(), deleted_verts_.end(), std::greater<int32_t>());
  deleted_verts_.erase(std::unique(deleted_verts_.begin(), deleted_verts_.end()), deleted_verts_.end());
  std::vector<int> fan;
  for (int i : deleted_verts_) {
    const int last = vertex_count() - 1;
    touch_vertex(last);
    if (i != last) {
      touch_vertex(i);
      vertex_fan(last, fan);
      for (int k : fan) {
        touch_triangle(k / 3);
        cv_[z(k)] = i;
      }
      pos_[z(i)] = pos_[z(last)];
      nrm_[z(i)] = nrm_[z(last)];
      vc_[z(i)] = vc_[z(last)];
      vf_[z(i)] = vf_[z(last)];
    }
    const std::size_t nv = z(last);
    pos_.resize(nv);
    nrm_.resize(nv);
    vc_.resize(nv);
    vf_.resize(nv);
    vpend_.resize(nv);
    vstamp_.resize(nv);
    vdirty_.resize(nv);
    vrec_.resize(nv);
  }
  deleted_verts_.clear();
}

// ====================================================================== dirty

void SculptMesh::set_dirty_tracking(bool on) {
  track_dirty_ = on;
  if (!on) {
    for (int v : vdirty_list_)
      if (v < vertex_count()) vdirty_[z(v)] = 0;
    for (int t : tdirty_list_)
      if (t < triangle_count()) tdirty_[z(t)] = 0;
    vdirty_list_.clear();
    tdirty_list_.clear();
    vdirty_list_.shrink_to_fit();
    tdirty_list_.shrink_to_fit();
  }
}

DirtyRanges SculptMesh::take_dirty() {
  DirtyRanges r;
  r.vertex_count = vertex_count();
  r.triangle_count = triangle_count();
  r.counts_changed = r.vertex_count != last_vcount_ || r.triangle_count != last_tcount_;
  last_vcount_ = r.vertex_count;
  last_tcount_ = r.triangle_count;
  constexpr int kGap = 16;
  auto ranges = [&](std::vector<int32_t>& list, std::vector<uint8_t>& flags, int count,
                    std::vector<std::pair<int, int>>& out) {
    std::sort(list.begin(), list.end());
    for (int i : list) {
      if (i >= count) continue;
      flags[z(i)] = 0;
      if (!out.empty() && i <= out.back().second + kGap) out.back().second = std::max(out.back().second, i + 1);
      else out.push_back({i, i + 1});
    }
    list.clear();
  };
  ranges(vdirty_list_, vdirty_, r.vertex_count, r.vertices);
  ranges(tdirty_list_, tdirty_, r.triangle_count, r.triangles);
  return r;
}

// ====================================================================== undo

void SculptMesh::begin_change() {
  refresh();
  recording_ = true;
  rec_ = MeshChange();
  rec_.old_vertex_count = vertex_count();
  rec_.old_triangle_count = triangle_count();
  if (++rec_gen_ == 0) {
    std::fill(vrec_.begin(), vrec_.end(), 0);
    std::fill(trec_.begin(), trec_.end(), 0);
    rec_gen_ = 1;
  }
}

MeshChange SculptMesh::end_change() {
  refresh();
  recording_ = false;
  rec_.new_vertex_count = vertex_count();
  rec_.new_triangle_count = triangle_count();
  rec_.vertices.shrink_to_fit();
  rec_.triangles.shrink_to_fit();
  MeshChange out = std::move(rec_);
  rec_ = MeshChange();
  return out;
}

void SculptMesh::undo(const MeshChange& ch) {
  if (recording_) throw Error("sculpt mesh: undo while recording a change");
  compact();
  if (vertex_count() != ch.new_vertex_count || triangle_count() != ch.new_triangle_count)
    throw Error("sculpt mesh: undo of a change that is not the mesh's last one");
  const int nt_now = triangle_count();
  for (const auto& r : ch.triangles)
    if (r.index < nt_now) octree_remove(r.index);
  for (int t = ch.old_triangle_count; t < nt_now; ++t) octree_remove(t);
  // resize to the old counts
  const std::size_t nt = z(ch.old_triangle_count), nv = z(ch.old_vertex_count);
  cv_.resize(3 * nt, -1);
  oc_.resize(3 * nt, -1);
  tleaf_.resize(nt, -1);
  tslot_.resize(nt, -1);
  tpend_.resize(nt, 0);
  tstamp_.resize(nt, 0);
  tdirty_.resize(nt, 0);
  trec_.resize(nt, 0);
  pos_.resize(nv, Vec3::Zero());
  nrm_.resize(nv, Vec3::UnitZ());
  vc_.resize(nv, -1);
  vf_.resize(nv, 0);
  vpend_.resize(nv, 0);
  vstamp_.resize(nv, 0);
  vdirty_.resize(nv, 0);
  vrec_.resize(nv, 0);
  // A slot popped and grown again during the change is recorded twice; the
  // earliest record holds the state before the change, so it is applied last.
  for (auto it = ch.vertices.rbegin(); it != ch.vertices.rend(); ++it) {
    const auto& r = *it;
    touch_vertex(r.index);
    pos_[z(r.index)] = r.position;
    nrm_[z(r.index)] = r.normal;
    vc_[z(r.index)] = r.corner;
    vf_[z(r.index)] = r.flags;
  }
  for (auto it = ch.triangles.rbegin(); it != ch.triangles.rend(); ++it) {
    const auto& r = *it;
    touch_triangle(r.index);
    for (std::size_t k = 0; k < 3; ++k) {
      cv_[3 * z(r.index) + k] = r.v[k];
      oc_[3 * z(r.index) + k] = r.o[k];
    }
  }
  for (const auto& r : ch.triangles)
    if (!triangle_deleted(r.index) && tleaf_[z(r.index)] < 0) octree_insert(r.index);
  // vertices that moved but kept their triangles: their leaves need a refit
  for (const auto& r : ch.vertices) {
    const int s = vc_[z(r.index)];
    if (s < 0) continue;
    int c = s;
    do {
      const int leaf = tleaf_[z(c / 3)];
      if (leaf >= 0) mark_node_dirty(leaf);
      c = swing_forward(c);
    } while (c >= 0 && c != s);
  }
  if (needs_rebuild_) rebuild_octree();
  else octree_refit_dirty();
}

// ====================================================================== conversion

TriangleMesh SculptMesh::to_triangle_mesh() const { return to_triangle_mesh(pos_, cv_); }

TriangleMesh SculptMesh::to_triangle_mesh(std::vector<Vec3> positions, const std::vector<int32_t>& cv) {
  TriangleMesh m;
  m.positions = std::move(positions);
  m.triangles.reserve(cv.size() / 3);
  for (std::size_t c = 0; c + 2 < cv.size(); c += 3) {
    if (cv[c] < 0) continue;
    m.triangles.push_back({cv[c], cv[c + 1], cv[c + 2]});
  }
  m.compute_vertex_normals();
  return m;
}

std::size_t SculptMesh::memory_bytes() const {
  auto cap = [](const auto& v) { return v.capacity() * sizeof(typename std::decay_t<decltype(v)>::value_type); };
  std::size_t b = sizeof(*this);
  b += cap(pos_) + cap(nrm_) + cap(vc_) + cap(vf_) + cap(cv_) + cap(oc_);
  b += cap(nodes_) + cap(tleaf_) + cap(tslot_);
  for (const Node& n : nodes_) b += cap(n.tris);
  b += cap(normal_scratch_) + cap(extended_) + cap(face_scratch_) + cap(moved_) + cap(pending_tris_) + cap(vpend_) + cap(tpend_) + cap(deleted_tris_) +
       cap(deleted_verts_) + cap(vstamp_) + cap(tstamp_);
  b += cap(vdirty_) + cap(tdirty_) + cap(vdirty_list_) + cap(tdirty_list_);
  b += cap(vrec_) + cap(trec_) + rec_.memory_bytes();
  return b;
}

std::string SculptMesh::check_invariants() const {
  const int nv = vertex_count(), nt = triangle_count();
  auto S = [](auto x) { return std::to_string(x); };
  if (nrm_.size() != z(nv) || vc_.size() != z(nv) || vf_.size() != z(nv) || oc_.size() != cv_.size() ||
      tleaf_.size() != z(nt))
    return "array sizes disagree";
  if (!moved_.empty() || !pending_tris_.empty()) return "refresh() is pending";
  std::vector<int> incident(z(nv), 0);
  int live = 0;
  for (int t = 0; t < nt; ++t) {
    if (triangle_deleted(t)) continue;
    ++live;
    for (int k = 0; k < 3; ++k) {
      const int c = 3 * t + k;
      const int v = cv_[z(c)];
      if (v < 0 || v >= nv) return "triangle " + S(t) + " has vertex " + S(v) + " out of range";
      if (vertex_deleted(v)) return "triangle " + S(t) + " uses deleted vertex " + S(v);
      ++incident[z(v)];
      const int o = oc_[z(c)];
      if (o >= 0) {
        if (o >= static_cast<int>(cv_.size()) || triangle_deleted(o / 3))
          return "corner " + S(c) + " faces a deleted triangle";
        if (oc_[z(o)] != c) return "corner " + S(c) + ": opposite is not symmetric";
        if (cv_[z(next(c))] != cv_[z(prev(o))] || cv_[z(prev(c))] != cv_[z(next(o))])
          return "corner " + S(c) + ": opposite edge does not match";
      }
    }
    const std::size_t c = 3 * z(t);
    if (cv_[c] == cv_[c + 1] || cv_[c + 1] == cv_[c + 2] || cv_[c] == cv_[c + 2])
      return "triangle " + S(t) + " repeats a vertex";
  }
  std::vector<int> fan;
  for (int v = 0; v < nv; ++v) {
    if (vertex_deleted(v)) continue;
    const int s = vc_[z(v)];
    if (s < 0) {
      if (incident[z(v)] != 0) return "vertex " + S(v) + " has no corner but is used";
      continue;
    }
    if (cv_[z(s)] != v) return "vertex " + S(v) + ": its corner is at another vertex";
    vertex_fan(v, fan);
    if (static_cast<int>(fan.size()) != incident[z(v)])
      return "vertex " + S(v) + ": fan of " + S(fan.size()) + " triangles, " + S(incident[z(v)]) +
             " incident (non-manifold)";
    const bool open = swing_back(s) < 0;
    if (open != is_boundary_vertex(v)) return "vertex " + S(v) + ": boundary flag is wrong";
    if (is_boundary_vertex(v) && swing_forward(fan.back()) >= 0)
      return "vertex " + S(v) + ": boundary fan does not start at the boundary";
  }
  // octree
  if (nodes_.empty()) return "no octree";
  int in_tree = 0;
  for (std::size_t n = 0; n < nodes_.size(); ++n) {
    const Node& nd = nodes_[n];
    if (nd.child >= 0) {
      if (!nd.tris.empty()) return "inner octree node holds triangles";
      for (int i = 0; i < 8; ++i) {
        const Box3& cb = nodes_[z(nd.child + i)].box;
        if (!cb.isEmpty() && !nd.box.contains(cb)) return "octree node box does not contain a child";
      }
      continue;
    }
    for (std::size_t s = 0; s < nd.tris.size(); ++s) {
      const int t = nd.tris[s];
      if (t < 0 || t >= nt || triangle_deleted(t)) return "octree holds a dead triangle";
      if (tleaf_[z(t)] != static_cast<int>(n) || tslot_[z(t)] != static_cast<int>(s))
        return "octree back-reference of triangle " + S(t) + " is wrong";
      for (int k = 0; k < 3; ++k)
        if (!nd.box.contains(pos_[z(cv_[3 * z(t) + z(k)])]))
          return "octree leaf box does not contain triangle " + S(t);
      ++in_tree;
    }
  }
  if (in_tree != live) return "octree holds " + S(in_tree) + " of " + S(live) + " triangles";
  // normals
  SculptMesh& self = const_cast<SculptMesh&>(*this);
  for (int v = 0; v < nv; ++v) {
    if (vertex_deleted(v) || vc_[z(v)] < 0) continue;
    const Vec3 keep = nrm_[z(v)];
    const bool rec = self.recording_, dirty = self.track_dirty_;
    self.recording_ = false;
    self.track_dirty_ = false;
    self.update_vertex_normal(v);
    const Vec3 fresh = nrm_[z(v)];
    self.nrm_[z(v)] = keep;
    self.recording_ = rec;
    self.track_dirty_ = dirty;
    if (fresh != keep) return "normal of vertex " + S(v) + " is stale";
  }
  return {};
}

}  // namespace autosculpt
