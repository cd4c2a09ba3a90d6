#include "autosculpt/similarity/local_similarity.h"

#include <cmath>
#include <limits>


namespace autosculpt {

AUTOSCULPT_INLINE double local_neighbourhood_similarity(const std::vector<Differential>& source,
                                      const std::vector<Differential>& target,
                                      std::vector<int>* pairing) {
  const std::size_t ns = source.size(), nt = target.size();
  if (pairing) pairing->assign(nt, -1);
  std::vector<double> d(ns * nt);
  for (std::size_t j = 0; j < nt; ++j)
    for (std::size_t k = 0; k < ns; ++k) d[j * ns + k] = (source[k] - target[j]).squaredNorm();
  std::vector<char> row_used(nt, 0), col_used(ns, 0);
  double sum = 0.0;
  for (std::size_t it = 0; it < std::min(ns, nt); ++it) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t bj = 0, bk = 0;
    for (std::size_t j = 0; j < nt; ++j) {
      if (row_used[j]) continue;
      for (std::size_t k = 0; k < ns; ++k)
        if (!col_used[k] && d[j * ns + k] < best) { best = d[j * ns + k]; bj = j; bk = k; }
    }
    if (!std::isfinite(best)) break;
    row_used[bj] = col_used[bk] = 1;
    if (pairing) (*pairing)[bj] = static_cast<int>(bk);
    sum += std::exp(-best);
  }
  return sum;
}

}  // namespace autosculpt
