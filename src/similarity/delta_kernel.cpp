// The dynamic-size packed local similarity of the frame matcher's kernels
// (delta_kernel.h): the greedy pairing of Eq. 14 over packed float features.
#include "delta_kernel.h"

#include <algorithm>
#include <limits>

namespace autosculpt {

namespace detail {

float local_similarity_packed_dynamic(const float* target, int nt, int kt, const float* source, int ns,
                                      int ks) {
  float d[kMaxNeighbourhoodSize][kMaxNeighbourhoodSize];
  for (int j = 0; j < kt; ++j)
    for (int k = 0; k < ks; ++k)
      d[j][k] = packed_sq_distance(target + j * kFeatureStride, source + k * kFeatureStride);
  unsigned rows = 0, cols = 0;
  float sum = 0.0f;
  for (int it = 0; it < std::min(nt, ns); ++it) {
    float bv = std::numeric_limits<float>::infinity();
    int bj = -1, bk = -1;
    for (int j = 0; j < kt; ++j) {
      if (rows >> j & 1u) continue;
      for (int k = 0; k < ks; ++k)
        if (!(cols >> k & 1u) && d[j][k] < bv) { bv = d[j][k]; bj = j; bk = k; }
    }
    if (bj < 0) break;
    rows |= 1u << bj;
    cols |= 1u << bk;
    sum += neg_exp(bv);
  }
  return sum;
}

}  // namespace detail

}  // namespace autosculpt
