#include "autosculpt/similarity/similarity_options.h"

#include <cmath>

#include "autosculpt/core/error.h"

namespace autosculpt {

namespace detail {
AUTOSCULPT_INLINE void check_weight(double w, const char* name) {
  if (!std::isfinite(w) || w < 0.0)
    throw Error(std::string("SimilarityOptions::") + name + ": expected a finite weight >= 0");
}
AUTOSCULPT_INLINE void check_fraction(double f, const char* name) {
  if (!(f >= 0.0 && f <= 1.0))
    throw Error(std::string("SimilarityOptions::") + name + ": expected a number in [0, 1]");
}
AUTOSCULPT_INLINE void check_size(int k, const char* name) {
  if (k < 1 || k > kMaxNeighbourhoodSize)
    throw Error(std::string("SimilarityOptions::") + name + ": expected a size in [1, " +
                std::to_string(kMaxNeighbourhoodSize) + "]");
}
}  // namespace

AUTOSCULPT_INLINE void SimilarityOptions::validate() const {
  detail::check_weight(omega_p, "omega_p");
  detail::check_weight(omega_a, "omega_a");
  detail::check_weight(omega_t_same_stroke, "omega_t_same_stroke");
  detail::check_weight(omega_t_other_stroke, "omega_t_other_stroke");
  detail::check_weight(omega_m, "omega_m");
  detail::check_size(source_neighbourhood_size, "source_neighbourhood_size");
  detail::check_size(target_neighbourhood_size, "target_neighbourhood_size");
  detail::check_fraction(candidate_threshold, "candidate_threshold");
  detail::check_fraction(secondary_share, "secondary_share");
  detail::check_fraction(min_match_score, "min_match_score");
  if (!(resample_spacing == 0.0 || (resample_spacing >= 0.05 && resample_spacing <= 100.0)))
    throw Error("SimilarityOptions::resample_spacing: expected 0 or a number in [0.05, 100]");
  if (neighbourhood != Neighbourhood::SemiCausal && neighbourhood != Neighbourhood::Causal)
    throw Error("SimilarityOptions::neighbourhood: unknown value");
}

AUTOSCULPT_INLINE std::string to_string(Neighbourhood n) { return n == Neighbourhood::Causal ? "causal" : "semi-causal"; }

}  // namespace autosculpt
