#include "autosculpt/sculpt/mesh_measures.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace autosculpt {

namespace detail {
inline std::size_t z(int32_t i) { return static_cast<std::size_t>(i); }
}  // namespace

AUTOSCULPT_INLINE double enclosed_volume(const TriangleMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles) {
    const Vec3& a = m.positions[detail::z(t[0])];
    const Vec3& b = m.positions[detail::z(t[1])];
    const Vec3& c = m.positions[detail::z(t[2])];
    v += a.dot(b.cross(c));
  }
  return v / 6.0;
}

AUTOSCULPT_INLINE std::string TopologyReport::summary() const {
  return "V " + std::to_string(vertices) + " E " + std::to_string(edges) + " F " +
         std::to_string(faces) + " chi " + std::to_string(euler()) + " boundary " +
         std::to_string(boundary_edges) + " nonmanifold edges " + std::to_string(nonmanifold_edges) +
         " inconsistent " + std::to_string(inconsistent_edges) + " nonmanifold vertices " +
         std::to_string(nonmanifold_vertices) + " degenerate " + std::to_string(degenerate_triangles);
}

AUTOSCULPT_INLINE TopologyReport topology_report(const TriangleMesh& m) {
  TopologyReport r;
  r.faces = static_cast<int>(m.triangles.size());
  const std::size_t nv = m.positions.size();
  struct E {
    uint64_t key;
    int dir;
  };
  std::vector<E> e;
  e.reserve(m.triangles.size() * 3);
  std::vector<uint8_t> used(nv, 0);
  for (const auto& t : m.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) ++r.degenerate_triangles;
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = static_cast<uint32_t>(t[detail::z(k)]), b = static_cast<uint32_t>(t[detail::z((k + 1) % 3)]);
      used[a] = 1;
      e.push_back({(static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b), a < b ? 1 : -1});
    }
  }
  for (uint8_t u : used) r.vertices += u;
  std::sort(e.begin(), e.end(), [](const E& x, const E& y) { return x.key < y.key; });
  for (std::size_t i = 0; i < e.size();) {
    std::size_t j = i;
    int sum = 0;
    while (j < e.size() && e[j].key == e[i].key) sum += e[j++].dir;
    ++r.edges;
    const std::size_t n = j - i;
    if (n == 1) ++r.boundary_edges;
    else if (n > 2) ++r.nonmanifold_edges;
    else if (sum != 0) ++r.inconsistent_edges;
    i = j;
  }
  // fans: for each vertex, link the "next" and "prev" neighbours of its corners
  // and count connected pieces with a union-find over the corners.
  std::vector<int32_t> start(nv + 1, 0);
  for (const auto& t : m.triangles)
    for (int32_t v : t) ++start[detail::z(v) + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<int32_t> fill(start.begin(), start.end() - 1);
  std::vector<int32_t> corner_tri(m.triangles.size() * 3), corner_k(m.triangles.size() * 3);
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int32_t v = m.triangles[t][detail::z(k)];
      const int32_t slot = fill[detail::z(v)]++;
      corner_tri[detail::z(slot)] = static_cast<int32_t>(t);
      corner_k[detail::z(slot)] = k;
    }
  std::vector<int32_t> parent;
  for (std::size_t v = 0; v < nv; ++v) {
    const int32_t b = start[v], n = start[v + 1] - b;
    if (n <= 1) continue;
    parent.resize(detail::z(n));
    for (int32_t i = 0; i < n; ++i) parent[detail::z(i)] = i;
    auto find = [&](int32_t x) {
      while (parent[detail::z(x)] != x) x = parent[detail::z(x)] = parent[detail::z(parent[detail::z(x)])];
      return x;
    };
    // two corners of v are in one fan when their triangles share an edge at v
    std::vector<std::pair<int32_t, int32_t>> nb;  // (neighbour vertex, corner)
    for (int32_t i = 0; i < n; ++i) {
      const auto& t = m.triangles[detail::z(corner_tri[detail::z(b + i)])];
      const int k = corner_k[detail::z(b + i)];
      nb.push_back({t[detail::z((k + 1) % 3)], i});
      nb.push_back({t[detail::z((k + 2) % 3)], i});
    }
    std::sort(nb.begin(), nb.end());
    for (std::size_t i = 1; i < nb.size(); ++i)
      if (nb[i].first == nb[i - 1].first) parent[detail::z(find(nb[i].second))] = find(nb[i - 1].second);
    int roots = 0;
    for (int32_t i = 0; i < n; ++i) roots += find(i) == i ? 1 : 0;
    if (roots > 1) ++r.nonmanifold_vertices;
  }
  return r;
}

AUTOSCULPT_INLINE QualityReport quality_report(const TriangleMesh& m) {
  QualityReport q;
  q.min_edge = std::numeric_limits<double>::infinity();
  q.min_quality = 1.0;
  double sum = 0.0, min_cos_angle = 1.0;
  std::size_t ne = 0, below = 0;
  for (const Vec3& p : m.positions) q.all_finite = q.all_finite && p.allFinite();
  for (const auto& t : m.triangles) {
    const Vec3 p[3] = {m.positions[detail::z(t[0])], m.positions[detail::z(t[1])], m.positions[detail::z(t[2])]};
    double s2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double l = (p[(k + 1) % 3] - p[k]).norm();
      q.min_edge = std::min(q.min_edge, l);
      q.max_edge = std::max(q.max_edge, l);
      sum += l;
      s2 += l * l;
      ++ne;
      const Vec3 a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
      const double d = a.norm() * b.norm();
      const double c = d > 0 ? a.dot(b) / d : 1.0;
      min_cos_angle = std::min(min_cos_angle, -c);  // track the max cosine via -c
    }
    const double qual = s2 > 0 ? 3.4641016151377544 * (p[1] - p[0]).cross(p[2] - p[0]).norm() / s2 : 0.0;
    q.min_quality = std::min(q.min_quality, qual);
    if (qual < 0.2) ++below;
  }
  q.mean_edge = ne ? sum / static_cast<double>(ne) : 0.0;
  q.fraction_below_02 = m.triangles.empty() ? 0.0 : static_cast<double>(below) / static_cast<double>(m.triangles.size());
  const double maxcos = std::clamp(-min_cos_angle, -1.0, 1.0);
  q.min_angle_deg = std::acos(maxcos) * 180.0 / 3.14159265358979323846;
  if (m.triangles.empty()) q.min_edge = 0.0;
  return q;
}

namespace detail {
AUTOSCULPT_INLINE double roughness_impl(const TriangleMesh& m, const std::vector<int>* only) {
  const std::size_t nv = m.positions.size();
  std::vector<Vec3> sum(nv, Vec3::Zero());
  std::vector<int> cnt(nv, 0);
  double elen = 0.0;
  std::size_t ne = 0;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = t[z(k)], b = t[z((k + 1) % 3)];
      // each interior edge is seen twice (once per direction): both ends gain the other
      sum[z(a)] += m.positions[z(b)];
      ++cnt[z(a)];
      sum[z(b)] += m.positions[z(a)];
      ++cnt[z(b)];
      elen += (m.positions[z(a)] - m.positions[z(b)]).norm();
      ++ne;
    }
  if (ne == 0) return 0.0;
  const double mean_edge = elen / static_cast<double>(ne);
  double r = 0.0;
  std::size_t n = 0;
  auto add = [&](std::size_t v) {
    if (v >= nv || !cnt[v]) return;
    r += (m.positions[v] - sum[v] / cnt[v]).norm();
    ++n;
  };
  if (only) {
    for (int v : *only) add(static_cast<std::size_t>(v));
  } else {
    for (std::size_t v = 0; v < nv; ++v) add(v);
  }
  return n && mean_edge > 0 ? r / static_cast<double>(n) / mean_edge : 0.0;
}
}  // namespace

AUTOSCULPT_INLINE double roughness(const TriangleMesh& m) { return detail::roughness_impl(m, nullptr); }
AUTOSCULPT_INLINE double roughness(const TriangleMesh& m, const std::vector<int>& vertices) {
  return detail::roughness_impl(m, &vertices);
}

}  // namespace autosculpt
