#pragma once
// SurfaceCache (internal to the autocomplete tools): one SurfaceQuery per
// frame mesh, kept while the tool lives, so repeated previews do not rebuild
// the AABB tree. Keyed by the shared mesh itself (held, so a freed mesh's
// address is never mistaken for a new one's).
#include <memory>
#include <utility>
#include <vector>

#include "autosculpt/mesh/closest_point.h"

namespace autosculpt::detail {

class SurfaceCache {
public:
  /// The query over `mesh`, or null for a null or empty mesh.
  const SurfaceQuery* get(const std::shared_ptr<const TriangleMesh>& mesh) {
    if (!mesh || mesh->empty()) return nullptr;
    for (auto& e : entries_)
      if (e.first == mesh) return e.second.get();
    if (entries_.size() >= kMaxEntries) entries_.erase(entries_.begin());
    entries_.emplace_back(mesh, std::make_unique<SurfaceQuery>(*mesh));
    return entries_.back().second.get();
  }

private:
  static constexpr std::size_t kMaxEntries = 16;
  std::vector<std::pair<std::shared_ptr<const TriangleMesh>, std::unique_ptr<SurfaceQuery>>> entries_;
};

}  // namespace autosculpt::detail
