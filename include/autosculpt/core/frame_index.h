#pragma once
// FrameIndex: the queries the similarity and prediction code needs on one
// frame's strokes, precomputed: every sample flattened with a SampleRef, the
// strokes by brush type, predecessor samples v(s), and KD-trees over the
// samples of each brush type.
#include <array>
#include <vector>

#include "autosculpt/core/keyframe.h"
#include "autosculpt/core/point_index.h"

namespace autosculpt {

/// A sample addressed by (stroke position in the frame, sample position in the stroke).
struct SampleRef {
  int stroke = -1;
  int sample = -1;
  bool operator==(const SampleRef& o) const { return stroke == o.stroke && sample == o.sample; }
  bool operator!=(const SampleRef& o) const { return !(*this == o); }
};

class FrameIndex {
public:
  FrameIndex() = default;
  /// Indexes the strokes of `frame` (pointers into it: the frame must outlive
  /// this index and not change its strokes while it is used).
  explicit FrameIndex(const Keyframe& frame);

  const std::vector<const Stroke*>& strokes() const { return strokes_; }
  const Stroke& stroke(int s) const { return *strokes_[static_cast<std::size_t>(s)]; }
  const Sample& sample(SampleRef r) const {
    return strokes_[static_cast<std::size_t>(r.stroke)]->samples[static_cast<std::size_t>(r.sample)];
  }

  /// Every sample of the frame, strokes in operation order, samples in brushing order.
  const std::vector<SampleRef>& samples() const { return all_; }
  std::size_t sample_count() const { return all_.size(); }

  /// Positions (in strokes()) of the strokes brushed with `b`.
  const std::vector<int>& strokes_of(BrushType b) const { return by_brush_[static_cast<int>(b)]; }
  /// Samples of strokes brushed with `b`, in the order of samples().
  const std::vector<SampleRef>& samples_of(BrushType b) const {
    return samples_by_brush_[static_cast<int>(b)];
  }

  /// Predecessor samples v(s): s and the samples before it along its stroke,
  /// nearest first (s, s-1, ..., first sample). |v(s)| = s.sample + 1.
  std::vector<SampleRef> predecessors(SampleRef s) const;

  /// The k samples of brush `b` nearest `q` (real distances in `distances`).
  std::vector<SampleRef> nearest(BrushType b, const Vec3& q, int k,
                                 std::vector<double>* distances = nullptr) const;
  /// The same into `out` (cleared first), reusing its storage (and that of
  /// `scratch`, the tree's indices): no allocation in query loops once warm.
  void nearest(BrushType b, const Vec3& q, int k, std::vector<SampleRef>& out, std::vector<int>& scratch,
               std::vector<double>* distances = nullptr) const;
  /// The samples of brush `b` within `radius` of `q`, nearest first.
  std::vector<SampleRef> within(BrushType b, const Vec3& q, double radius,
                                std::vector<double>* distances = nullptr) const;

private:
  std::vector<const Stroke*> strokes_;
  std::vector<SampleRef> all_;
  std::array<std::vector<int>, kBrushTypeCount> by_brush_;
  std::array<std::vector<SampleRef>, kBrushTypeCount> samples_by_brush_;
  std::array<PointIndex, kBrushTypeCount> trees_;
};

}  // namespace autosculpt

