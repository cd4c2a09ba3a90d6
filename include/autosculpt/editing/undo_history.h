#pragma once
// UndoHistory: the host's undo steps over a SculptDocument's per-frame
// histories. SculptDocument undoes one operation at a time on the current
// frame; a user's action may make several (a stroke and its mirrored copies,
// accepting a suggestion stroke by stroke), on several frames (a push of edit
// propagation), or add frames (interpolated in-betweens). An UndoGroup records
// one such action: the document steps it made on each frame (timeline
// indices, which adding frames does not move) and the frames it added.
//
// A group sits on the undo stack of every frame it touched (the frame it was
// made on, its `home`, and each frame it stepped that it did not add), so
// undo on any of them takes the whole action back; it can be undone only
// while it is the newest step on each of them. A group that added frames is
// undone by removing them (their own steps go with them) and can also be
// undone from one of the frames it added, while that frame has no steps of
// its own since.
//
// This class is the bookkeeping only (no document): Editor (editor.h) opens a
// group with begin_group(), counts the steps it applies, and performs the
// undo and redo the history hands it.
#include <map>
#include <string>
#include <vector>

#include "autosculpt/core/keyframe.h"

namespace autosculpt::editing {

struct UndoGroup {
  int home = -1;  ///< timeline index of the frame the action was made on
  /// (timeline index, document steps) in the order the frames were first
  /// touched; the home frame is always first (with 0 steps when it has none).
  std::vector<std::pair<int, int>> steps;
  std::vector<int> added_frames;  ///< timeline indices of the frames the action added
  std::vector<Keyframe> removed;  ///< while undone: the added frames as they were
  std::string label;              ///< for the status line ("the push to 3 frames"); "" for plain steps
  bool undone = false;

  /// Steps recorded on frame `index` (0 when none).
  int steps_on(int index) const;
  bool added(int index) const;
  /// The frames whose stacks hold this group: home, then the stepped frames it did not add.
  std::vector<int> frames() const;
};

class UndoHistory {
public:
  using Id = int;

  /// Starts a group made on frame `home`; returns its id. Groups do not nest
  /// (Editor's begin_group() counts nesting and opens one).
  Id open(int home, std::string label = {});
  /// `n` document steps applied to frame `index` inside group `id`.
  void add_steps(Id id, int index, int n = 1);
  /// Frame `index` was added inside group `id`.
  void add_frame(Id id, int index);
  /// Ends group `id`: an empty group (no steps, no frames) is forgotten;
  /// otherwise it goes on the undo stack of each of its frames, the stacks
  /// of the frames it added are dropped, and (when `clear_redo`) the redo
  /// stacks of its frames are cleared, as a new action makes redo meaningless.
  void close(Id id, bool clear_redo = true);

  /// The group undo() on frame `index` would take back: the top of its undo
  /// stack, or, when that stack is empty, a group that added the frame and is
  /// still on its home frame's undo stack. -1 when none.
  Id undo_candidate(int index) const;
  /// The top of frame `index`'s redo stack (-1 when none).
  Id redo_candidate(int index) const;
  /// A frame (other than those it added) on which group `id` is not the
  /// newest undo (or redo) step; -1 when it is the newest on all of them.
  int blocking_frame(Id id, bool undo) const;
  /// Moves group `id` from the undo stacks of its frames to their redo
  /// stacks (undone) or back (redone).
  void mark_undone(Id id);
  void mark_redone(Id id);

  /// A plain document step undone with no group of the host's (e.g. a step
  /// replayed from a journal): recorded as a one-frame group on the redo stack.
  void record_undone_steps(int index, int n);

  UndoGroup& group(Id id);
  const UndoGroup& group(Id id) const;
  /// Forgets the stacks of these frames (removed, or rebuilt without history).
  void forget_frames(const std::vector<int>& indices);
  void clear_redo(int index);
  /// Forgets everything (another session, or every frame rebuilt).
  void clear();
  bool empty(int index) const;
  std::size_t undo_depth(int index) const;
  std::size_t redo_depth(int index) const;

private:
  std::map<Id, UndoGroup> groups_;
  std::map<int, std::vector<Id>> undo_, redo_;  // by timeline index, newest last
  Id next_ = 1;
  static void remove_from(std::vector<Id>& stack, Id id);
};

}  // namespace autosculpt::editing
