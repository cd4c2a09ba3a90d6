// Tests of editing/undo_history.h: a group sits on every frame it touched and
// is undoable only while it is the newest step on each; a group that added
// frames can be undone from one of them; empty groups leave no step.
#include "autosculpt/editing/undo_history.h"

#include <catch2/catch.hpp>

using namespace autosculpt;
using namespace autosculpt::editing;

TEST_CASE("a group over two frames is undoable from either, only while it is the newest on both", "[undo]") {
  UndoHistory h;
  const auto g = h.open(0, "the push to 2 frames");
  h.add_steps(g, 0, 1);
  h.add_steps(g, 4, 2);
  h.close(g);
  CHECK(h.undo_candidate(0) == g);
  CHECK(h.undo_candidate(4) == g);
  CHECK(h.blocking_frame(g, true) == -1);
  // A later step on frame 4 blocks the group on frame 0.
  const auto later = h.open(4);
  h.add_steps(later, 4, 1);
  h.close(later);
  CHECK(h.undo_candidate(0) == g);
  CHECK(h.blocking_frame(g, true) == 4);
  h.mark_undone(later);
  CHECK(h.blocking_frame(g, true) == -1);
  h.mark_undone(g);
  CHECK(h.undo_depth(0) == 0);
  CHECK(h.undo_depth(4) == 0);
  CHECK(h.redo_candidate(0) == g);
  CHECK(h.redo_candidate(4) == g);  // newest redo on 4 (after `later`)
  CHECK(h.blocking_frame(g, false) == -1);
  h.mark_redone(g);
  CHECK(h.undo_candidate(4) == g);
  CHECK(h.redo_candidate(4) == later);
  CHECK(h.group(g).steps_on(4) == 2);
}

TEST_CASE("a new group clears redo on its frames, an empty group leaves nothing", "[undo]") {
  UndoHistory h;
  const auto a = h.open(0);
  h.add_steps(a, 0, 1);
  h.close(a);
  h.mark_undone(a);
  CHECK(h.redo_depth(0) == 1);
  h.close(h.open(0));  // nothing done
  CHECK(h.redo_depth(0) == 1);
  CHECK(h.undo_depth(0) == 0);
  const auto b = h.open(0);
  h.add_steps(b, 0, 1);
  h.close(b);
  CHECK(h.redo_depth(0) == 0);
  // A group cut short by an error keeps redo.
  h.mark_undone(b);
  const auto c = h.open(0);
  h.add_steps(c, 0, 1);
  h.close(c, false);
  CHECK(h.redo_depth(0) == 1);
}

TEST_CASE("frames added by a group: undone from their home or from an added frame with no steps", "[undo]") {
  UndoHistory h;
  const auto g = h.open(0);
  h.add_frame(g, 1);
  h.add_frame(g, 2);
  h.add_steps(g, 1, 3);
  h.close(g);
  CHECK(h.group(g).frames() == std::vector<int>{0});
  CHECK(h.undo_candidate(0) == g);
  CHECK(h.undo_candidate(1) == g);  // no steps of its own
  CHECK(h.undo_candidate(3) == -1);
  const auto own = h.open(2);
  h.add_steps(own, 2, 1);
  h.close(own);
  CHECK(h.undo_candidate(2) == own);
  h.mark_undone(g);
  CHECK(h.undo_candidate(1) == -1);  // undone already
  CHECK(h.redo_candidate(0) == g);
  h.forget_frames({1, 2});
  CHECK(h.undo_depth(2) == 0);
  h.clear();
  CHECK(h.redo_candidate(0) == -1);
}
