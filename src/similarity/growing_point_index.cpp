#include "growing_point_index.h"

#include <algorithm>

namespace autosculpt::detail {

void GrowingPointIndex::clear() {
  blocks_.clear();
  tail_.clear();
  tail_ids_.clear();
  size_ = 0;
}

void GrowingPointIndex::add(const Vec3& p, int id) {
  tail_.push_back(p);
  tail_ids_.push_back(id);
  ++size_;
  if (tail_.size() >= kTail) flush();
}

void GrowingPointIndex::add(const std::vector<Vec3>& p, const std::vector<int>& ids) {
  tail_.insert(tail_.end(), p.begin(), p.end());
  tail_ids_.insert(tail_ids_.end(), ids.begin(), ids.begin() + static_cast<std::ptrdiff_t>(p.size()));
  size_ += p.size();
  if (tail_.size() >= kTail) flush();
}

void GrowingPointIndex::flush() {
  Block b;
  b.ids = std::move(tail_ids_);
  std::vector<Vec3> pts = std::move(tail_);
  tail_.clear();
  tail_ids_.clear();
  // Merge equal-sized blocks so that there are O(log n) of them, sizes decreasing.
  while (!blocks_.empty() && blocks_.back().ids.size() <= b.ids.size()) {
    Block& last = blocks_.back();
    std::vector<Vec3> merged = last.tree.points();
    merged.insert(merged.end(), pts.begin(), pts.end());
    last.ids.insert(last.ids.end(), b.ids.begin(), b.ids.end());
    b.ids = std::move(last.ids);
    pts = std::move(merged);
    blocks_.pop_back();
  }
  b.tree.build(std::move(pts));
  blocks_.push_back(std::move(b));
}

void GrowingPointIndex::nearest(const Vec3& q, int k, std::vector<Hit>& out, int exclude) const {
  out.clear();
  if (k <= 0 || size_ == 0) return;
  const std::size_t want = static_cast<std::size_t>(k) + (exclude >= 0 ? 1 : 0);
  // Scratch kept per thread: this runs per sample in the similarity's loops.
  thread_local std::vector<int> idx;
  thread_local std::vector<Hit> mine;
  for (const Block& b : blocks_) {
    // One more than needed: a tie at the cut is then seen, and all points at
    // that distance are taken, so that the (distance, id) order decides and
    // not how the points were split into blocks (added at once or one by one).
    b.tree.nearest(q, static_cast<int>(want + 1), idx);
    const std::vector<Vec3>& P = b.tree.points();
    mine.clear();
    for (int i : idx) mine.emplace_back((P[static_cast<std::size_t>(i)] - q).norm(), i);
    std::sort(mine.begin(), mine.end());
    if (mine.size() > want) {
      if (mine[want].first == mine[want - 1].first) {
        idx = b.tree.within(q, mine[want - 1].first * (1.0 + 1e-9));
        mine.clear();
        for (int i : idx) mine.emplace_back((P[static_cast<std::size_t>(i)] - q).norm(), i);
      } else {
        mine.resize(want);
      }
    }
    for (const Hit& h : mine) {
      const int id = b.ids[static_cast<std::size_t>(h.second)];
      if (id != exclude) out.emplace_back(h.first, id);
    }
  }
  for (std::size_t i = 0; i < tail_.size(); ++i)
    if (tail_ids_[i] != exclude) out.emplace_back((tail_[i] - q).norm(), tail_ids_[i]);
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(k), out.size());
  std::partial_sort(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n), out.end());
  out.resize(n);
}

}  // namespace autosculpt::detail
