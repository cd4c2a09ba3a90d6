#include "autosculpt/similarity/nearest_centroid_matching.h"

#include <cmath>
#include <limits>
#include <optional>

namespace autosculpt {

namespace detail {
AUTOSCULPT_INLINE std::optional<Vec3> finite_centroid(const Stroke& s) {
  Vec3 c = Vec3::Zero();
  int n = 0;
  for (const Sample& x : s.samples)
    if (x.p.allFinite()) { c += x.p; ++n; }
  if (n == 0) return std::nullopt;
  return c / n;
}
}  // namespace

AUTOSCULPT_INLINE std::vector<StrokeCorrespondence> nearest_centroid_matching(const std::vector<const Stroke*>& source,
                                                            const std::vector<const Stroke*>& current) {
  std::vector<std::optional<Vec3>> sc;
  sc.reserve(source.size());
  for (const Stroke* s : source) sc.push_back(detail::finite_centroid(*s));
  std::vector<StrokeCorrespondence> out;
  for (std::size_t c = 0; c < current.size(); ++c) {
    const std::optional<Vec3> cc = detail::finite_centroid(*current[c]);
    if (!cc) continue;
    double best = std::numeric_limits<double>::infinity();
    int bi = -1;
    for (std::size_t i = 0; i < source.size(); ++i) {
      if (source[i]->brush != current[c]->brush || !sc[i]) continue;
      const double d = (*sc[i] - *cc).norm();
      if (d < best) { best = d; bi = static_cast<int>(i); }
    }
    if (bi < 0) continue;
    StrokeCorrespondence m;
    m.current = static_cast<int>(c);
    m.source = bi;
    m.current_id = current[c]->id;
    m.source_id = source[static_cast<std::size_t>(bi)]->id;
    m.share = m.coverage = m.quality = 1.0;
    const double r = current[c]->radius > 0 && std::isfinite(current[c]->radius) ? current[c]->radius : 1.0;
    m.score = 1.0 / (1.0 + best / r);
    m.primary = true;
    out.push_back(m);
  }
  return out;
}

}  // namespace autosculpt
