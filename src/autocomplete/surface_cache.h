#pragma once
// SurfaceCache (internal to the autocomplete tools): one SurfaceQuery per
// frame mesh, kept while the tool lives, so repeated previews do not rebuild
// the AABB tree. Keyed by the shared mesh itself (held, so a freed mesh's
// address is never mistaken for a new one's); the tree of a mesh that was
// replaced is refitted to its successor.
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
    // A mesh no one else holds any more was replaced (the editor gives a
    // frame a new mesh object after every stroke): its tree is refitted to
    // the new one when the triangles are the same (O(n), exact queries)
    // instead of built again; rebuilt after 16 refits, as queries slow down
    // while the shape drifts from the one the tree was built for.
    for (auto& e : entries_)
      if (e.first.use_count() == 1 && e.second->refits() < kMaxRefits && e.second->refit(*mesh)) {
        e.first = mesh;
        return e.second.get();
      }
    if (entries_.size() >= kMaxEntries) entries_.erase(entries_.begin());
    entries_.emplace_back(mesh, std::make_unique<SurfaceQuery>(*mesh));
    return entries_.back().second.get();
  }

private:
  static constexpr std::size_t kMaxEntries = 16;
  static constexpr int kMaxRefits = 16;
  std::vector<std::pair<std::shared_ptr<const TriangleMesh>, std::unique_ptr<SurfaceQuery>>> entries_;
};

}  // namespace autosculpt::detail
