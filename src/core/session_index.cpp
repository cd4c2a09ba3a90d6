// Session::frame_index: compiled, not header-only, because FrameIndex sits on
// the nanoflann point index (core/point_index.h), which stays out of the headers.
#include <memory>
#include <string>

#include "autosculpt/core/error.h"
#include "autosculpt/core/session.h"

namespace autosculpt {

const FrameIndex& Session::frame_index(int pos) const {
  if (pos < 0 || pos >= static_cast<int>(frames.size()))
    throw Error("frame position " + std::to_string(pos) + " is not in the session");
  if (index_cache_.v.size() != frames.size()) index_cache_.v.assign(frames.size(), nullptr);
  auto& slot = index_cache_.v[static_cast<std::size_t>(pos)];
  if (!slot) slot = std::make_shared<FrameIndex>(frames[static_cast<std::size_t>(pos)]);
  return *slot;
}

}  // namespace autosculpt
