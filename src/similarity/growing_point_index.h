#pragma once
// Private: k-nearest queries over a point set that only grows (the samples of
// the frame being brushed). Bentley-Saxe logarithmic method over static
// PointIndex blocks: adding a point costs O(log^2 n) amortised instead of a
// full rebuild, and a query visits O(log n) blocks plus a short unindexed tail.
#include <cstdint>
#include <utility>
#include <vector>

#include "autosculpt/core/point_index.h"

namespace autosculpt::detail {

class GrowingPointIndex {
public:
  /// A neighbour: (Euclidean distance, id given to add()).
  using Hit = std::pair<double, int>;

  void clear();
  /// Adds a point with id `id`; ids must increase from call to call.
  void add(const Vec3& p, int id);
  /// Adds the points `p` with ids `ids` (as many, increasing) at once: one
  /// block for them all instead of the merges of adding them one by one.
  void add(const std::vector<Vec3>& p, const std::vector<int>& ids);
  std::size_t size() const { return size_; }

  /// The min(k, size) points nearest q (excluding id `exclude`), ordered by
  /// (distance, id), in `out` (replaced).
  void nearest(const Vec3& q, int k, std::vector<Hit>& out, int exclude = -1) const;

private:
  void flush();  // the tail becomes a block (merged with the smaller ones)
  struct Block {
    PointIndex tree;
    std::vector<int> ids;
  };
  static constexpr std::size_t kTail = 32;
  std::vector<Block> blocks_;
  std::vector<Vec3> tail_;
  std::vector<int> tail_ids_;
  std::size_t size_ = 0;
};

}  // namespace autosculpt::detail
