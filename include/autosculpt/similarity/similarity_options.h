#pragma once
// SimilarityOptions: the knobs of the global similarity and sample matching
// ("Sample similarity measurement" and "Sample matching", Eq. 13-16), with the
// paper's values ("Implementation") as defaults and the paper's names.
#include "autosculpt/config.h"
#include <string>

namespace autosculpt {

/// Which local neighbourhood n(s) and global diffusion to use.
enum class Neighbourhood {
  /// The paper's: n(s) holds the nearest samples of the same brush type in the
  /// same frame, brushed before or after s (Fig. 12c); the global similarity
  /// diffuses only along s's own stroke, over min(|v(s)|, |v(s')|) samples (Eq. 15).
  SemiCausal,
  /// The 2015 hand-drawn animation method ([53], Fig. 12b): n(s) holds only
  /// samples brushed before s, and the global similarity diffuses recursively
  /// along the brushing order across strokes (the previous sample of the first
  /// sample of a stroke is the last sample of the stroke brushed before it).
  Causal,
};

struct SimilarityOptions {
  // Eq. 13 weights.
  double omega_p = 1.0;                ///< position differential p-hat
  double omega_a = 1.0;                ///< appearance differential a-hat
  double omega_t_same_stroke = 10.0;   ///< temporal differential t-hat, same stroke
  double omega_t_other_stroke = 0.0;   ///< temporal differential t-hat, other strokes
  double omega_m = 1.0;                ///< deformation differential m-hat

  // Neighbourhood sizes (Eq. 14, "Implementation: Neighborhood").
  int source_neighbourhood_size = 6;   ///< |n(s')| for samples of F(k-1)
  int target_neighbourhood_size = 4;   ///< |n(s)| for samples of F(k)

  /// Candidates of s: the s' with normalised global similarity at least this
  /// fraction of the largest ("Candidate matching samples": 35%).
  double candidate_threshold = 0.35;

  Neighbourhood neighbourhood = Neighbourhood::SemiCausal;

  /// Not in the paper: strokes are resampled by arc length at this spacing, in
  /// brush radii, before the similarity is measured; 0 uses the samples as
  /// given. The paper's samples come from its own brushing at one spacing;
  /// ours come from files at any spacing, and the diffusion length of Eq. 15
  /// counts samples, so without this a stroke sampled twice as densely
  /// accumulates twice the similarity. One radius is about the spacing of the
  /// paper's Fig. 12, where n(s) reaches the neighbouring strokes. Matches
  /// are reported for the given samples (nearest by arc length).
  double resample_spacing = 1.0;

  /// Departs from the paper's letter: normalise, choose candidates and match
  /// (Eq. 16) on Upsilon(s', s) divided by its diffusion length
  /// min(|v(s)|, |v(s')|). The paper divides by the sum over s' only, "to fall
  /// within (0, 1) without being affected by the diffusion depth"; that sum
  /// does not remove the depth from the comparison between s' of different
  /// depths, and a long source stroke then outbids two short ones (Fig. 16
  /// fails: tests/similarity/frame_matcher_figures.cpp). false: Eq. 15's sum
  /// as it is. Upsilon itself (global_similarity()) is always the sum.
  bool mean_diffusion = true;

  // Stroke-level matching (not in the paper; see sample_matching.h).
  /// A source stroke other than the primary one is also reported for a current
  /// stroke when at least this fraction of the current stroke's samples have
  /// their best match in it (Fig. 16: one long stroke covering two short ones).
  double secondary_share = 0.25;
  /// Correspondences with a score below this are dropped (0: keep every primary).
  double min_match_score = 0.0;

  /// Throws Error naming the first invalid field (weights must be finite and
  /// >= 0, sizes in [1, kMaxNeighbourhoodSize], fractions in [0, 1],
  /// resample_spacing 0 or in [0.05, 100]).
  void validate() const;
};

/// Upper bound for both neighbourhood sizes.
inline constexpr int kMaxNeighbourhoodSize = 16;

/// "semi-causal" or "causal".
std::string to_string(Neighbourhood n);

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/similarity/similarity_options.cpp"
#endif
