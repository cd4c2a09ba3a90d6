#include "autosculpt/similarity/sample_matching.h"

#include <algorithm>
#include <map>

namespace autosculpt {

AUTOSCULPT_INLINE const StrokeCorrespondence* MatchResult::primary(int current_stroke) const {
  for (const StrokeCorrespondence& c : strokes)
    if (c.current == current_stroke && c.primary) return &c;
  return nullptr;
}

AUTOSCULPT_INLINE void match_strokes(MatchResult& r, const std::vector<const Stroke*>& source,
                   const std::vector<const Stroke*>& current, const SimilarityOptions& o) {
  r.strokes.clear();
  // coverage[(source stroke, current stroke)] = source samples matched into it (Eq. 16).
  std::map<std::pair<int, int>, int> matched;
  std::vector<int> source_valid(source.size(), 0);
  for (std::size_t b = 0; b < source.size() && b < r.source.size(); ++b) {
    for (std::size_t i = 0; i < r.source[b].size(); ++i) {
      if (i < source[b]->samples.size() && source[b]->samples[i].p.allFinite()) ++source_valid[b];
      const SampleRef c = r.source[b][i].current;
      if (c.stroke >= 0) ++matched[{static_cast<int>(b), c.stroke}];
    }
  }

  for (std::size_t c = 0; c < current.size() && c < r.current.size(); ++c) {
    int valid = 0;
    std::map<int, std::pair<int, double>> votes;  // source stroke -> (votes, quality sum)
    for (std::size_t j = 0; j < r.current[c].size(); ++j) {
      if (j < current[c]->samples.size() && current[c]->samples[j].p.allFinite()) ++valid;
      const CurrentSampleMatch& m = r.current[c][j];
      if (m.source.stroke < 0) continue;
      auto& v = votes[m.source.stroke];
      ++v.first;
      v.second += m.quality;
    }
    if (votes.empty() || valid == 0) continue;
    std::vector<StrokeCorrespondence> found;
    for (const auto& [b, v] : votes) {
      if (b < 0 || static_cast<std::size_t>(b) >= source.size()) continue;
      StrokeCorrespondence sc;
      sc.current = static_cast<int>(c);
      sc.source = b;
      sc.current_id = current[c]->id;
      sc.source_id = source[static_cast<std::size_t>(b)]->id;
      sc.share = static_cast<double>(v.first) / valid;
      const auto it = matched.find({b, static_cast<int>(c)});
      const int sv = source_valid[static_cast<std::size_t>(b)];
      sc.coverage = it != matched.end() && sv > 0 ? static_cast<double>(it->second) / sv : 0.0;
      sc.quality = v.second / v.first;
      sc.score = std::clamp(sc.quality * std::max(sc.share, sc.coverage), 0.0, 1.0);
      found.push_back(sc);
    }
    std::sort(found.begin(), found.end(), [](const StrokeCorrespondence& a, const StrokeCorrespondence& b) {
      if (a.share != b.share) return a.share > b.share;
      if (a.quality != b.quality) return a.quality > b.quality;
      return a.source < b.source;
    });
    // A stroke whose best correspondence is too weak is reported as unmatched.
    if (found.front().score < o.min_match_score) continue;
    for (std::size_t k = 0; k < found.size(); ++k) {
      StrokeCorrespondence& sc = found[k];
      sc.primary = k == 0;
      if (!sc.primary && (sc.share < o.secondary_share || sc.score < o.min_match_score)) continue;
      r.strokes.push_back(sc);
    }
  }
}

AUTOSCULPT_INLINE std::vector<StrokeMatch> to_stroke_matches(const MatchResult& r, bool primary_only) {
  std::vector<StrokeMatch> out;
  for (const StrokeCorrespondence& c : r.strokes) {
    if (primary_only && !c.primary) continue;
    out.push_back({c.current_id, c.source_id, c.score});
  }
  return out;
}

}  // namespace autosculpt
