#include "autosculpt/core/point_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>

namespace autosculpt {

namespace {
struct Cloud {
  std::vector<Vec3> pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return pts[i][static_cast<int>(dim)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3,
                                                 std::size_t>;
}  // namespace

struct PointIndex::Impl {
  Cloud cloud;
  std::unique_ptr<Tree> tree;
};

PointIndex::PointIndex() : impl_(std::make_unique<Impl>()) {}
PointIndex::PointIndex(std::vector<Vec3> points) : PointIndex() { build(std::move(points)); }
PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

void PointIndex::build(std::vector<Vec3> points) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  impl_->tree.reset();
  impl_->cloud.pts = std::move(points);
  if (!impl_->cloud.pts.empty()) {
    impl_->tree = std::make_unique<Tree>(3, impl_->cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    impl_->tree->buildIndex();
  }
}

std::size_t PointIndex::size() const { return impl_ ? impl_->cloud.pts.size() : 0; }

const std::vector<Vec3>& PointIndex::points() const {
  static const std::vector<Vec3> kEmpty;
  return impl_ ? impl_->cloud.pts : kEmpty;
}

namespace {
// The k nearest of q into idx / d2 (squared), nearest first, ties by index;
// returns how many. The caller provides room for k.
std::size_t knn(const Tree& tree, const Vec3& q, std::size_t k, std::size_t* idx, double* d2) {
  const std::size_t found = tree.knnSearch(q.data(), k, idx, d2);
  // Deterministic order for equal distances: by index. nanoflann returns them
  // by distance already: an insertion sort only reorders ties (no allocation).
  for (std::size_t i = 1; i < found; ++i)
    for (std::size_t j = i; j > 0 && (d2[j] < d2[j - 1] || (d2[j] == d2[j - 1] && idx[j] < idx[j - 1])); --j) {
      std::swap(d2[j], d2[j - 1]);
      std::swap(idx[j], idx[j - 1]);
    }
  return found;
}
constexpr std::size_t kStackK = 32;
}  // namespace

std::vector<int> PointIndex::nearest(const Vec3& q, int k, std::vector<double>* distances) const {
  std::vector<int> out;
  nearest(q, k, out, distances);
  return out;
}

void PointIndex::nearest(const Vec3& q, int k, std::vector<int>& out, std::vector<double>* distances) const {
  out.clear();
  if (distances) distances->clear();
  if (!impl_ || !impl_->tree || k <= 0 || !q.allFinite()) return;
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(k), size());
  std::size_t idx_stack[kStackK];
  double d2_stack[kStackK];
  std::vector<std::size_t> idx_heap;
  std::vector<double> d2_heap;
  std::size_t* idx = idx_stack;
  double* d2 = d2_stack;
  if (n > kStackK) {
    idx_heap.resize(n);
    d2_heap.resize(n);
    idx = idx_heap.data();
    d2 = d2_heap.data();
  }
  const std::size_t found = knn(*impl_->tree, q, n, idx, d2);
  out.reserve(found);
  if (distances) distances->reserve(found);
  for (std::size_t i = 0; i < found; ++i) {
    out.push_back(static_cast<int>(idx[i]));
    if (distances) distances->push_back(std::sqrt(d2[i]));
  }
}

int PointIndex::nearest_one(const Vec3& q, double* distance) const {
  if (!impl_ || !impl_->tree || !q.allFinite()) return -1;
  std::size_t i = 0;
  double d2 = 0;
  if (knn(*impl_->tree, q, 1, &i, &d2) == 0) return -1;
  if (distance) *distance = std::sqrt(d2);
  return static_cast<int>(i);
}

std::vector<int> PointIndex::within(const Vec3& q, double radius, std::vector<double>* distances) const {
  std::vector<int> out;
  if (distances) distances->clear();
  within_unordered(q, radius, out);
  // Nearest first, ties by index (a total order: the same result whatever
  // order the tree returned them in).
  std::vector<std::pair<double, int>> kept;
  kept.reserve(out.size());
  for (int i : out) kept.push_back({(impl_->cloud.pts[static_cast<std::size_t>(i)] - q).norm(), i});
  std::sort(kept.begin(), kept.end());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    out[k] = kept[k].second;
    if (distances) distances->push_back(kept[k].first);
  }
  return out;
}

void PointIndex::within_unordered(const Vec3& q, double radius, std::vector<int>& out) const {
  out.clear();
  if (!impl_ || !impl_->tree || !(radius >= 0) || !q.allFinite()) return;
  thread_local std::vector<std::pair<std::size_t, double>> matches;
  matches.clear();
  // Unsorted (callers sort by real distance when they need an order).
  nanoflann::SearchParams params;
  params.sorted = false;
  // nanoflann works in squared distances with a strict bound: search slightly
  // wider, then keep exactly the points whose real distance is <= radius.
  const double r2 = radius * radius * (1.0 + 1e-9) + std::numeric_limits<double>::denorm_min();
  impl_->tree->radiusSearch(q.data(), r2, matches, params);
  for (const auto& m : matches)
    if ((impl_->cloud.pts[m.first] - q).norm() <= radius) out.push_back(static_cast<int>(m.first));
}

}  // namespace autosculpt
