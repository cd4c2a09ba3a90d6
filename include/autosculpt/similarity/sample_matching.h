#pragma once
// Sample matching ("Sample matching": normalisation, candidates, Eq. 16) and
// the stroke-level correspondences derived from it, as computed by
// FrameMatcher (frame_matcher.h).
#include "autosculpt/config.h"
#include <vector>

#include "autosculpt/core/frame_index.h"
#include "autosculpt/core/hints.h"
#include "autosculpt/core/stroke.h"
#include "autosculpt/similarity/similarity_options.h"

namespace autosculpt {

/// Eq. 16 for one sample s' of F(k-1): of the samples s of F(k) that have s'
/// among their candidates, the one with the largest normalised Upsilon(s', s).
/// Several source samples may share one current sample (the forward pass needs them).
struct SourceSampleMatch {
  SampleRef current;        ///< (stroke, sample) in F(k); {-1, -1}: no current sample has s' as a candidate
  double similarity = 0.0;  ///< the normalised similarity of (s', s) (FrameMatcher::normalised_similarity), in [0, 1]
};

/// The best source sample of one sample s of F(k): argmax over s' of Upsilon(s', s).
struct CurrentSampleMatch {
  SampleRef source;         ///< (stroke, sample) in F(k-1); {-1, -1}: no source sample of s's brush
  double similarity = 0.0;  ///< normalised similarity (FrameMatcher::normalised_similarity), in [0, 1]
  /// Upsilon(s', s) / (min(|n(s)|, |n(s')|) sizes * diffusion length): the mean
  /// similarity of a paired neighbour along the diffusion, in [0, 1]; 1 for identical neighbourhoods.
  double quality = 0.0;
  int diffusion_length = 0;  ///< number of Delta terms summed into Upsilon(s', s)
  int candidates = 0;        ///< how many s' reach candidate_threshold * max
};

/// A current stroke b of F(k) and a source stroke b' of F(k-1) it corresponds to.
struct StrokeCorrespondence {
  int current = -1;  ///< position of b among F(k)'s strokes
  int source = -1;   ///< position of b' among F(k-1)'s strokes
  StrokeId current_id = 0;
  StrokeId source_id = 0;
  double share = 0.0;     ///< fraction of b's samples whose best source sample lies on b'
  double coverage = 0.0;  ///< fraction of b''s samples whose Eq. 16 match lies on b
  double quality = 0.0;   ///< mean CurrentSampleMatch::quality of those samples of b
  double score = 0.0;     ///< quality * max(share, coverage), in [0, 1]
  bool primary = false;   ///< b' has the largest share of b
};

/// Everything the matching decided for one pair of frames. Strokes and samples
/// are addressed as in the keyframes (Keyframe::strokes() positions, sample
/// positions); samples with a non-finite position get no match.
struct MatchResult {
  std::vector<std::vector<SourceSampleMatch>> source;    ///< [stroke][sample] of F(k-1), Eq. 16
  std::vector<std::vector<CurrentSampleMatch>> current;  ///< [stroke][sample] of F(k)
  /// Accepted correspondences, by current stroke, the primary one first, then by share.
  std::vector<StrokeCorrespondence> strokes;

  /// The primary correspondence of current stroke `current_stroke`, or nullptr.
  const StrokeCorrespondence* primary(int current_stroke) const;
};

/// Fills result.strokes from result.source and result.current (the sample
/// matches) for the strokes `source` (F(k-1)) and `current` (F(k)):
///  - each current stroke b votes, sample by sample, for the source stroke
///    holding its sample's best source sample; share(b, b') = votes / |b|;
///  - coverage(b', b) = fraction of b''s samples whose Eq. 16 match is on b;
///  - the primary correspondence of b is the b' with the largest share (ties:
///    higher quality, then lower position); another b' is also accepted when
///    share >= options.secondary_share (a long stroke covering two short ones,
///    Fig. 16). Several current strokes may share a source stroke (a source
///    stroke brushed in parts). Correspondences scoring below
///    options.min_match_score are dropped.
void match_strokes(MatchResult& result, const std::vector<const Stroke*>& source,
                   const std::vector<const Stroke*>& current, const SimilarityOptions& options);

/// Hints::matches for a result: one entry (current stroke id, source stroke id,
/// score) per accepted correspondence, or only the primary ones.
std::vector<StrokeMatch> to_stroke_matches(const MatchResult& result, bool primary_only = false);

}  // namespace autosculpt

#ifndef AUTOSCULPT_STATIC_LIBRARY
#include "autosculpt/similarity/sample_matching.cpp"
#endif
