#include "autosculpt/editing/undo_history.h"

#include <algorithm>

#include "autosculpt/core/error.h"

namespace autosculpt::editing {

int UndoGroup::steps_on(int index) const {
  for (const auto& [i, n] : steps)
    if (i == index) return n;
  return 0;
}

bool UndoGroup::added(int index) const {
  return std::find(added_frames.begin(), added_frames.end(), index) != added_frames.end();
}

std::vector<int> UndoGroup::frames() const {
  std::vector<int> out;
  for (const auto& [i, n] : steps)
    if ((i == home || n > 0) && !added(i) && std::find(out.begin(), out.end(), i) == out.end()) out.push_back(i);
  return out;
}

UndoHistory::Id UndoHistory::open(int home, std::string label) {
  const Id id = next_++;
  UndoGroup& g = groups_[id];
  g.home = home;
  g.steps.push_back({home, 0});
  g.label = std::move(label);
  return id;
}

UndoGroup& UndoHistory::group(Id id) {
  auto it = groups_.find(id);
  if (it == groups_.end()) throw Error("undo history: no group " + std::to_string(id));
  return it->second;
}

const UndoGroup& UndoHistory::group(Id id) const { return const_cast<UndoHistory*>(this)->group(id); }

void UndoHistory::add_steps(Id id, int index, int n) {
  UndoGroup& g = group(id);
  for (auto& [i, k] : g.steps)
    if (i == index) {
      k += n;
      return;
    }
  g.steps.push_back({index, n});
}

void UndoHistory::add_frame(Id id, int index) {
  UndoGroup& g = group(id);
  if (!g.added(index)) g.added_frames.push_back(index);
}

void UndoHistory::close(Id id, bool clear_redo) {
  UndoGroup& g = group(id);
  bool any = !g.added_frames.empty();
  for (const auto& [i, n] : g.steps) any = any || n > 0;
  if (!any) {
    groups_.erase(id);
    return;
  }
  forget_frames(g.added_frames);
  for (int index : g.frames()) {
    undo_[index].push_back(id);
    if (clear_redo) redo_[index].clear();
  }
}

UndoHistory::Id UndoHistory::undo_candidate(int index) const {
  auto it = undo_.find(index);
  if (it != undo_.end() && !it->second.empty()) return it->second.back();
  // An added frame with no steps of its own: the group that added it.
  for (auto g = groups_.rbegin(); g != groups_.rend(); ++g) {
    if (g->second.undone || !g->second.added(index)) continue;
    auto h = undo_.find(g->second.home);
    if (h != undo_.end() && std::find(h->second.begin(), h->second.end(), g->first) != h->second.end()) return g->first;
    return -1;  // not undoable as a group any more
  }
  return -1;
}

UndoHistory::Id UndoHistory::redo_candidate(int index) const {
  auto it = redo_.find(index);
  return it == redo_.end() || it->second.empty() ? -1 : it->second.back();
}

int UndoHistory::blocking_frame(Id id, bool undo) const {
  const auto& stacks = undo ? undo_ : redo_;
  const UndoGroup& g = group(id);
  if (!g.added_frames.empty()) return -1;  // undone by removing its frames
  for (int index : g.frames()) {
    auto it = stacks.find(index);
    if (it == stacks.end() || it->second.empty() || it->second.back() != id) return index;
  }
  return -1;
}

void UndoHistory::remove_from(std::vector<Id>& stack, Id id) {
  auto it = std::find(stack.rbegin(), stack.rend(), id);
  if (it != stack.rend()) stack.erase(std::next(it).base());
}

void UndoHistory::mark_undone(Id id) {
  UndoGroup& g = group(id);
  g.undone = true;
  for (int index : g.frames()) {
    remove_from(undo_[index], id);
    redo_[index].push_back(id);
  }
}

void UndoHistory::mark_redone(Id id) {
  UndoGroup& g = group(id);
  g.undone = false;
  for (int index : g.frames()) {
    remove_from(redo_[index], id);
    undo_[index].push_back(id);
  }
}

void UndoHistory::record_undone_steps(int index, int n) {
  const Id id = next_++;
  UndoGroup& g = groups_[id];
  g.home = index;
  g.steps.push_back({index, n});
  g.undone = true;
  redo_[index].push_back(id);
}

void UndoHistory::forget_frames(const std::vector<int>& indices) {
  for (int index : indices) {
    undo_.erase(index);
    redo_.erase(index);
  }
}

void UndoHistory::clear_redo(int index) { redo_[index].clear(); }

void UndoHistory::clear() {
  groups_.clear();
  undo_.clear();
  redo_.clear();
}

bool UndoHistory::empty(int index) const { return undo_depth(index) == 0; }

std::size_t UndoHistory::undo_depth(int index) const {
  auto it = undo_.find(index);
  return it == undo_.end() ? 0 : it->second.size();
}

std::size_t UndoHistory::redo_depth(int index) const {
  auto it = redo_.find(index);
  return it == redo_.end() ? 0 : it->second.size();
}

}  // namespace autosculpt::editing
