#include "autosculpt/core/stroke.h"

namespace autosculpt {

AUTOSCULPT_INLINE double Stroke::arc_length() const {
  double len = 0.0;
  for (std::size_t i = 1; i < samples.size(); ++i) len += (samples[i].p - samples[i - 1].p).norm();
  return len;
}

AUTOSCULPT_INLINE Vec3 Stroke::centroid() const {
  Vec3 c = Vec3::Zero();
  if (samples.empty()) return c;
  for (const Sample& s : samples) c += s.p;
  return c / static_cast<double>(samples.size());
}

}  // namespace autosculpt
