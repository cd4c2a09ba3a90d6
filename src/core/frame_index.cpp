#include "autosculpt/core/frame_index.h"

namespace autosculpt {

FrameIndex::FrameIndex(const Keyframe& frame) : strokes_(frame.strokes()) {
  std::array<std::vector<Vec3>, kBrushTypeCount> pts;
  for (std::size_t s = 0; s < strokes_.size(); ++s) {
    const Stroke& st = *strokes_[s];
    const int b = static_cast<int>(st.brush);
    by_brush_[b].push_back(static_cast<int>(s));
    for (std::size_t i = 0; i < st.samples.size(); ++i) {
      const SampleRef r{static_cast<int>(s), static_cast<int>(i)};
      all_.push_back(r);
      samples_by_brush_[b].push_back(r);
      pts[b].push_back(st.samples[i].p);
    }
  }
  for (int b = 0; b < kBrushTypeCount; ++b) trees_[b].build(std::move(pts[b]));
}

std::vector<SampleRef> FrameIndex::predecessors(SampleRef s) const {
  std::vector<SampleRef> out;
  if (s.stroke < 0 || s.stroke >= static_cast<int>(strokes_.size())) return out;
  const int n = static_cast<int>(stroke(s.stroke).samples.size());
  if (s.sample < 0 || s.sample >= n) return out;
  out.reserve(static_cast<std::size_t>(s.sample) + 1);
  for (int i = s.sample; i >= 0; --i) out.push_back({s.stroke, i});
  return out;
}

std::vector<SampleRef> FrameIndex::nearest(BrushType b, const Vec3& q, int k,
                                           std::vector<double>* distances) const {
  const int bi = static_cast<int>(b);
  std::vector<int> idx = trees_[bi].nearest(q, k, distances);
  std::vector<SampleRef> out;
  out.reserve(idx.size());
  for (int i : idx) out.push_back(samples_by_brush_[bi][static_cast<std::size_t>(i)]);
  return out;
}

void FrameIndex::nearest(BrushType b, const Vec3& q, int k, std::vector<SampleRef>& out, std::vector<int>& scratch,
                         std::vector<double>* distances) const {
  const int bi = static_cast<int>(b);
  trees_[bi].nearest(q, k, scratch, distances);
  out.clear();
  for (int i : scratch) out.push_back(samples_by_brush_[bi][static_cast<std::size_t>(i)]);
}

std::vector<SampleRef> FrameIndex::within(BrushType b, const Vec3& q, double radius,
                                          std::vector<double>* distances) const {
  const int bi = static_cast<int>(b);
  std::vector<int> idx = trees_[bi].within(q, radius, distances);
  std::vector<SampleRef> out;
  out.reserve(idx.size());
  for (int i : idx) out.push_back(samples_by_brush_[bi][static_cast<std::size_t>(i)]);
  return out;
}

}  // namespace autosculpt
