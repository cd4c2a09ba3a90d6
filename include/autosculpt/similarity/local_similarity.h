#pragma once
// The local neighbourhood similarity Delta(s', s) of Eq. 14.
#include "autosculpt/config.h"
#include <vector>

#include "autosculpt/similarity/sample_differential.h"

namespace autosculpt {

/// Delta(s', s) = sum over s_j in n(s) of exp(-|u-hat(s'_j, s') - u-hat(s_j, s)|^2)
/// (Eq. 14), with the paper's greedy pairing: take the pair (s'_j, s_j) with
/// the largest similarity, remove both, repeat until n(s) (or n(s')) runs out.
///
/// source  |n(s')| differentials u-hat(s'_j, s') (Eq. 13), s'_j in n(s')
/// target  |n(s)| differentials u-hat(s_j, s), s_j in n(s)
/// pairing if given, receives for each target differential the index of the
///         source differential it was paired with, or -1
/// Returns a value in [0, min(|n(s)|, |n(s')|)]. Ties go to the lowest target
/// index, then the lowest source index.
double local_neighbourhood_similarity(const std::vector<Differential>& source,
                                      const std::vector<Differential>& target,
                                      std::vector<int>* pairing = nullptr);

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/similarity/local_similarity.cpp"
#endif
