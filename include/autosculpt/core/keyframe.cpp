#include "autosculpt/core/keyframe.h"

namespace autosculpt {

AUTOSCULPT_INLINE std::vector<const Stroke*> Keyframe::strokes() const {
  std::vector<const Stroke*> out;
  out.reserve(operations.size());
  for (const Operation& op : operations)
    if (const Stroke* s = std::get_if<Stroke>(&op)) out.push_back(s);
  return out;
}

AUTOSCULPT_INLINE std::vector<Stroke*> Keyframe::strokes() {
  std::vector<Stroke*> out;
  out.reserve(operations.size());
  for (Operation& op : operations)
    if (Stroke* s = std::get_if<Stroke>(&op)) out.push_back(s);
  return out;
}

AUTOSCULPT_INLINE std::vector<const Manipulation*> Keyframe::manipulations() const {
  std::vector<const Manipulation*> out;
  for (const Operation& op : operations)
    if (const Manipulation* m = std::get_if<Manipulation>(&op)) out.push_back(m);
  return out;
}

}  // namespace autosculpt
