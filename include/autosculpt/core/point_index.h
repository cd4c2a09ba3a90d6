#pragma once
// PointIndex: a static KD-tree over 3D points for k-nearest and radius queries.
// A small wrapper around nanoflann that keeps its types out of our headers and
// takes real (not squared) radii and returns real distances.
//
// Thread safety: queries on a built index are const and may run concurrently.
#include <cstdint>
#include <memory>
#include <vector>

#include "autosculpt/core/types.h"

namespace autosculpt {

class PointIndex {
public:
  PointIndex();
  /// Builds over a copy of `points` (#P points). Indices returned by queries
  /// are positions in this vector.
  explicit PointIndex(std::vector<Vec3> points);
  ~PointIndex();
  PointIndex(PointIndex&&) noexcept;
  PointIndex& operator=(PointIndex&&) noexcept;
  PointIndex(const PointIndex&) = delete;
  PointIndex& operator=(const PointIndex&) = delete;

  /// Rebuilds the tree over `points`.
  void build(std::vector<Vec3> points);

  std::size_t size() const;
  const std::vector<Vec3>& points() const;

  /// The min(k, size()) points nearest `q`, nearest first (ties among them
  /// by index; of points tied at the k-th distance, the tree picks).
  /// `distances`, when given, receives their Euclidean distances.
  std::vector<int> nearest(const Vec3& q, int k, std::vector<double>* distances = nullptr) const;
  /// The same into `out` (cleared first), reusing its storage: no allocation
  /// once `out` (and `distances`) have room, for query loops.
  void nearest(const Vec3& q, int k, std::vector<int>& out, std::vector<double>* distances = nullptr) const;

  /// The index of the point nearest q, or -1 when empty.
  int nearest_one(const Vec3& q, double* distance = nullptr) const;

  /// All points within Euclidean distance `radius` of `q` (inclusive), nearest first.
  std::vector<int> within(const Vec3& q, double radius,
                          std::vector<double>* distances = nullptr) const;
  /// The same points in no particular order, into `out` (cleared first,
  /// its storage reused): for query loops that need the set, not the order
  /// (sorting was most of a query's time on densely sampled strokes).
  void within_unordered(const Vec3& q, double radius, std::vector<int>& out) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace autosculpt
