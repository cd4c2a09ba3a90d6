#include "autosculpt/mesh/closest_point.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <cmath>
#include <functional>

namespace autosculpt {

// Ericson, Real-Time Collision Detection, 5.1.5: Voronoi regions of the triangle.
AUTOSCULPT_INLINE Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3* bary) {
  auto out = [bary](const Vec3& x, double u, double v, double w) {
    if (bary) *bary = Vec3(u, v, w);
    return x;
  };
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return out(a, 1, 0, 0);
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return out(b, 0, 1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return out(a + v * ab, 1 - v, v, 0);
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return out(c, 0, 0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return out(a + w * ac, 1 - w, 0, w);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return out(b + w * (c - b), 0, 1 - w, w);
  }
  const double sum = va + vb + vc;
  if (!(std::abs(sum) > 0)) return out(a, 1, 0, 0);  // degenerate triangle
  const double v = vb / sum, w = vc / sum;
  return out(a + ab * v + ac * w, 1 - v - w, v, w);
}

struct SurfaceQuery::Impl {
  TriangleMesh mesh;
  struct Node {
    Box3 box;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int begin = 0, end = 0;     // range in `order` for leaves
  };
  std::vector<Node> nodes;
  std::vector<int> order;  // triangle indices
  std::vector<Vec3> corners;  // the corners of triangle order[i] at 3 i .. 3 i + 2 (leaf order: contiguous)
  int refits = 0;

  void fill_corners() {
    const std::size_t nt = order.size();
    corners.resize(3 * nt);
    for (std::size_t i = 0; i < nt; ++i)
      for (int k = 0; k < 3; ++k)
        corners[3 * i + static_cast<std::size_t>(k)] =
            mesh.positions[static_cast<std::size_t>(mesh.triangles[static_cast<std::size_t>(order[i])][k])];
  }

  // Boxes bottom-up from the corners (children come after their parent in
  // build's pre-order): O(n) for the whole tree.
  void fit_boxes() {
    for (std::size_t id = nodes.size(); id-- > 0;) {
      Node& n = nodes[id];
      n.box.setEmpty();
      if (n.left < 0) {
        for (int i = 3 * n.begin; i < 3 * n.end; ++i) n.box.extend(corners[static_cast<std::size_t>(i)]);
      } else {
        n.box.extend(nodes[static_cast<std::size_t>(n.left)].box);
        n.box.extend(nodes[static_cast<std::size_t>(n.right)].box);
      }
    }
  }

  // A triangle's centroid and index, contiguous for the partitioning.
  struct Item {
    Vec3 c;
    int t;
  };

  // The tree over items[begin, end): leaves of at most 4 triangles, split
  // along the longest side of the centroids' box at its middle (a linear
  // partition), or at the median centroid (ties by triangle index) when the
  // middle leaves less than an eighth on one side. Deterministic: the same
  // mesh gives the same tree. Boxes are filled afterwards (fit_boxes).
  int build(int begin, int end, std::vector<Item>& items) {
    const int id = static_cast<int>(nodes.size());
    nodes.push_back(Node{});
    if (end - begin <= 4) {
      nodes[static_cast<std::size_t>(id)].begin = begin;
      nodes[static_cast<std::size_t>(id)].end = end;
      return id;
    }
    Box3 cb;
    for (int i = begin; i < end; ++i) cb.extend(items[static_cast<std::size_t>(i)].c);
    int axis = 0;
    cb.sizes().maxCoeff(&axis);
    const double middle = 0.5 * (cb.min()[axis] + cb.max()[axis]);
    int mid = static_cast<int>(std::partition(items.begin() + begin, items.begin() + end,
                                              [axis, middle](const Item& x) { return x.c[axis] < middle; }) -
                               items.begin());
    if (8 * (mid - begin) < end - begin || 8 * (end - mid) < end - begin) {
      mid = (begin + end) / 2;
      std::nth_element(items.begin() + begin, items.begin() + mid, items.begin() + end, [axis](const Item& x, const Item& y) {
        return x.c[axis] < y.c[axis] || (x.c[axis] == y.c[axis] && x.t < y.t);
      });
    }
    const int l = build(begin, mid, items);
    const int r = build(mid, end, items);
    nodes[static_cast<std::size_t>(id)].left = l;
    nodes[static_cast<std::size_t>(id)].right = r;
    return id;
  }
};

AUTOSCULPT_INLINE SurfaceQuery::SurfaceQuery() : impl_(std::make_unique<Impl>()) {}
AUTOSCULPT_INLINE SurfaceQuery::~SurfaceQuery() = default;
AUTOSCULPT_INLINE SurfaceQuery::SurfaceQuery(SurfaceQuery&&) noexcept = default;
AUTOSCULPT_INLINE SurfaceQuery& SurfaceQuery::operator=(SurfaceQuery&&) noexcept = default;

AUTOSCULPT_INLINE SurfaceQuery::SurfaceQuery(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.mesh = mesh;
  // Keep only triangles with valid indices.
  const int nv = static_cast<int>(s.mesh.positions.size());
  s.mesh.triangles.erase(std::remove_if(s.mesh.triangles.begin(), s.mesh.triangles.end(),
                                        [nv](const std::array<int32_t, 3>& t) {
                                          for (int k = 0; k < 3; ++k)
                                            if (t[k] < 0 || t[k] >= nv) return true;
                                          return false;
                                        }),
                         s.mesh.triangles.end());
  if (s.mesh.normals.size() != s.mesh.positions.size()) s.mesh.compute_vertex_normals();
  const int nt = static_cast<int>(s.mesh.triangles.size());
  if (nt == 0) return;
  std::vector<Impl::Item> items(static_cast<std::size_t>(nt));
  for (int t = 0; t < nt; ++t) {
    const auto& tr = s.mesh.triangles[static_cast<std::size_t>(t)];
    items[static_cast<std::size_t>(t)] = {(s.mesh.positions[static_cast<std::size_t>(tr[0])] +
                                           s.mesh.positions[static_cast<std::size_t>(tr[1])] +
                                           s.mesh.positions[static_cast<std::size_t>(tr[2])]) / 3.0, t};
  }
  s.nodes.reserve(static_cast<std::size_t>(2 * nt / 4 + 2));
  s.build(0, nt, items);
  s.order.resize(static_cast<std::size_t>(nt));
  for (int i = 0; i < nt; ++i) s.order[static_cast<std::size_t>(i)] = items[static_cast<std::size_t>(i)].t;
  s.fill_corners();
  s.fit_boxes();
}

AUTOSCULPT_INLINE bool SurfaceQuery::refit(const TriangleMesh& mesh) {
  Impl& s = *impl_;
  if (mesh.positions.size() != s.mesh.positions.size() || mesh.triangles != s.mesh.triangles) return false;
  s.mesh.positions = mesh.positions;
  if (mesh.normals.size() == mesh.positions.size()) s.mesh.normals = mesh.normals;
  else s.mesh.compute_vertex_normals();
  s.fill_corners();
  s.fit_boxes();
  ++s.refits;
  return true;
}

AUTOSCULPT_INLINE int SurfaceQuery::refits() const { return impl_->refits; }

AUTOSCULPT_INLINE bool SurfaceQuery::empty() const { return impl_->order.empty(); }
AUTOSCULPT_INLINE const TriangleMesh& SurfaceQuery::mesh() const { return impl_->mesh; }

AUTOSCULPT_INLINE SurfacePoint SurfaceQuery::closest(const Vec3& q) const { return closest(q, -1); }

AUTOSCULPT_INLINE SurfacePoint SurfaceQuery::closest(const Vec3& q, int hint_triangle) const {
  const Impl& s = *impl_;
  SurfacePoint best;
  if (s.order.empty() || !q.allFinite()) return best;
  double best_d2 = std::numeric_limits<double>::infinity();
  if (hint_triangle >= 0 && hint_triangle < static_cast<int>(s.mesh.triangles.size())) {
    // Start from the hint: a tight bound prunes most of the tree. Ties are
    // still resolved to the smallest triangle index, so the result is closest(q)'s.
    const auto& tr = s.mesh.triangles[static_cast<std::size_t>(hint_triangle)];
    Vec3 bc;
    const Vec3 p = closest_point_on_triangle(q, s.mesh.positions[static_cast<std::size_t>(tr[0])],
                                             s.mesh.positions[static_cast<std::size_t>(tr[1])],
                                             s.mesh.positions[static_cast<std::size_t>(tr[2])], &bc);
    const double pd2 = (p - q).squaredNorm();
    if (std::isfinite(pd2)) {
      best_d2 = pd2;
      best.point = p;
      best.triangle = hint_triangle;
      best.barycentric = bc;
    }
  }
  // Depth first, the nearer child first, on a stack reused between the
  // queries of a thread: a node is skipped when its box is farther than the
  // best point so far (ties still visited, so the smallest index wins).
  using Item = std::pair<double, int>;  // (squared box distance, node)
  thread_local std::vector<Item> stack;
  stack.clear();
  stack.push_back({s.nodes[0].box.squaredExteriorDistance(q), 0});
  while (!stack.empty()) {
    const auto [d2, id] = stack.back();
    stack.pop_back();
    if (d2 > best_d2) continue;
    const Impl::Node& n = s.nodes[static_cast<std::size_t>(id)];
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const int t = s.order[static_cast<std::size_t>(i)];
        const Vec3* v = &s.corners[3 * static_cast<std::size_t>(i)];
        Vec3 bc;
        const Vec3 p = closest_point_on_triangle(q, v[0], v[1], v[2], &bc);
        const double pd2 = (p - q).squaredNorm();
        // best.triangle < 0: the first candidate is taken even when its
        // squared distance overflows (a query far out), so one is always
        // found; never a NaN one (a triangle with a non-finite vertex).
        if ((best.triangle < 0 && !std::isnan(pd2)) || pd2 < best_d2 || (pd2 == best_d2 && t < best.triangle)) {
          best_d2 = pd2;
          best.point = p;
          best.triangle = t;
          best.barycentric = bc;
        }
      }
    } else {
      const double dl = s.nodes[static_cast<std::size_t>(n.left)].box.squaredExteriorDistance(q);
      const double dr = s.nodes[static_cast<std::size_t>(n.right)].box.squaredExteriorDistance(q);
      // The nearer one on top of the stack: visited first, it tightens the
      // bound for the other. A child is left out only when strictly farther
      // than the best so far (a NaN distance, from a non-finite vertex, is
      // visited, as the heap walk before did).
      const bool left_first = !(dr < dl);
      const Item first{left_first ? dl : dr, left_first ? n.left : n.right};
      const Item second{left_first ? dr : dl, left_first ? n.right : n.left};
      if (!(second.first > best_d2)) stack.push_back(second);
      if (!(first.first > best_d2)) stack.push_back(first);
    }
  }
  if (best.triangle < 0 || !best.point.allFinite()) return SurfacePoint{};
  const auto& tr = s.mesh.triangles[static_cast<std::size_t>(best.triangle)];
  Vec3 nrm = best.barycentric[0] * s.mesh.normals[static_cast<std::size_t>(tr[0])] +
             best.barycentric[1] * s.mesh.normals[static_cast<std::size_t>(tr[1])] +
             best.barycentric[2] * s.mesh.normals[static_cast<std::size_t>(tr[2])];
  if (!(nrm.norm() > 0)) {
    nrm = (s.mesh.positions[static_cast<std::size_t>(tr[1])] - s.mesh.positions[static_cast<std::size_t>(tr[0])])
              .cross(s.mesh.positions[static_cast<std::size_t>(tr[2])] - s.mesh.positions[static_cast<std::size_t>(tr[0])]);
  }
  best.normal = nrm.norm() > 0 ? Vec3(nrm.normalized()) : Vec3::UnitZ();
  best.distance = std::sqrt(best_d2);
  return best;
}

}  // namespace autosculpt
