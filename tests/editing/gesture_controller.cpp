// Tests of editing/gesture_controller.h with a view that looks down -z onto
// the unit sphere (pixel (100, 100) is the origin, 100 pixels a unit): a drag
// commits exactly one stroke whatever its live preview did, events out of
// order change nothing, camera drags are handed back, manipulations commit.
#include "autosculpt/editing/gesture_controller.h"

#include <catch2/catch.hpp>

#include "autosculpt/editing/editor.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/io/session_io.h"
#include "editing_test_util.h"

using namespace autosculpt;
using namespace autosculpt::editing;
using Kind = GestureController::Kind;

namespace {

struct TopView : PointerView {
  double pen = 1.0;
  static Vec3 world(double x, double y) { return Vec3(x / 100.0 - 1.0, 1.0 - y / 100.0, 0.0); }
  void ray(double x, double y, Vec3& o, Vec3& d) const override {
    o = world(x, y) + Vec3(0, 0, 5);
    d = Vec3(0, 0, -1);
  }
  Vec3 unproject_on_plane(double x, double y, const Vec3& through) const override {
    Vec3 p = world(x, y);
    p.z() = through.z();
    return p;
  }
  Vec3 forward() const override { return Vec3(0, 0, -1); }
  double width() const override { return 200; }
  double height() const override { return 200; }
  double pressure() const override { return pen; }
};

struct Fixture {
  std::string path;
  EditorOptions options;
  std::unique_ptr<Editor> editor;
  TopView view;
  std::unique_ptr<GestureController> g;
  explicit Fixture(const std::string& name) {
    const std::string dir = editing_test::scratch_dir(name);
    SculptDocument d{Session()};
    d.add_frame_from_base(0);
    path = dir + "/s.autosculpt.json";
    write_file_atomically(path, serialize_session(d.session()));
    options.suggestions = false;
    options.log = [](const std::string&) {};
    editor = std::make_unique<Editor>(options);
    editor->load(path);
    editor->tools.radius = 0.02;
    g = std::make_unique<GestureController>(*editor, view);
  }
  std::size_t ops() const { return editor->doc().session().frames[0].operations.size(); }
  void drag(double x0, double x1, double y = 100, int n = 10) {
    g->press(x0, y, PointerButton::Primary);
    for (int i = 1; i <= n; ++i) g->move(x0 + (x1 - x0) * i / n, y);
    g->release(x1, y);
  }
};

}  // namespace

TEST_CASE("a drag commits one stroke, its live preview leaves no trace", "[gesture]") {
  Fixture f("gesture_stroke");
  const auto before = f.editor->doc().mesh().positions();
  f.view.pen = 0.5;
  f.g->press(80, 100, PointerButton::Primary);
  CHECK(f.g->kind() == Kind::Stroke);
  for (int i = 1; i <= 10; ++i) f.g->move(80 + 4 * i, 100);
  CHECK(f.editor->doc().mesh().positions() != before);  // the preview shows at once
  CHECK(f.ops() == 10);                                  // as unjournalled steps
  f.g->release(120, 100);
  CHECK_FALSE(f.g->active());
  REQUIRE(f.ops() == 1);
  const Stroke& s = std::get<Stroke>(f.editor->doc().session().frames[0].operations[0]);
  CHECK(s.samples.size() >= 2);
  CHECK(s.samples.front().pressure == 0.5);
  CHECK(s.origin == StrokeOrigin::Manual);
  // The preview is not redoable, the stroke is one undo step.
  f.editor->redo();
  CHECK(f.ops() == 1);
  f.editor->undo();
  CHECK(f.ops() == 0);
  CHECK(f.editor->doc().mesh().positions() == before);
  const auto j = read_journal(journal_path(f.path));
  REQUIRE(j);
  CHECK(j->records.size() == 2);  // the stroke and its undo: no preview segment
}

TEST_CASE("out-of-order events: release or move without press, press during a drag, drop, escape", "[gesture]") {
  Fixture f("gesture_order");
  const auto before = f.editor->doc().mesh().positions();
  CHECK_FALSE(f.g->release(100, 100));
  CHECK_FALSE(f.g->move(110, 100));
  f.g->finish();
  f.g->drop();
  CHECK_FALSE(f.g->escape());
  CHECK(f.ops() == 0);
  // A press while a drag is open: the missed release ends the first drag.
  f.g->press(80, 100, PointerButton::Primary);
  for (int i = 1; i <= 5; ++i) f.g->move(80 + 4 * i, 100);
  f.g->press(80, 120, PointerButton::Primary);
  CHECK(f.ops() == 1);
  // Dropping the second: its preview is undone, nothing committed.
  for (int i = 1; i <= 5; ++i) f.g->move(80 + 4 * i, 120);
  f.g->drop();
  CHECK(f.ops() == 1);
  f.editor->undo();
  CHECK(f.editor->doc().mesh().positions() == before);
  // A click (no drag) commits nothing.
  f.g->press(100, 100, PointerButton::Primary);
  f.g->release(100, 100);
  CHECK(f.ops() == 0);
}

TEST_CASE("camera drags are handed back, off the shape the primary button turns the view", "[gesture]") {
  Fixture f("gesture_camera");
  f.g->press(5, 5, PointerButton::Primary);  // off the sphere
  CHECK(f.g->kind() == Kind::Orbit);
  const auto d = f.g->move(15, 2);
  REQUIRE(d);
  CHECK(d->kind == CameraDrag::Kind::Orbit);
  CHECK(d->dx == 10);
  CHECK(d->dy == -3);
  f.g->release(15, 2);
  f.g->press(100, 100, PointerButton::Middle, {true, false, false});
  CHECK(f.g->kind() == Kind::Pan);
  f.g->release(100, 100);
  CHECK(f.ops() == 0);
}

TEST_CASE("a manipulation drag commits one manipulation, a clone gesture needs its tool", "[gesture]") {
  Fixture f("gesture_manipulate");
  f.editor->tools.pointer = PointerTool::Translate;
  f.drag(100, 150);
  REQUIRE(f.ops() == 1);
  const Manipulation& m = std::get<Manipulation>(f.editor->doc().session().frames[0].operations[0]);
  CHECK(m.op == ManipulationOp::Translate);
  CHECK(m.translation.x() == Approx(0.5));
  f.editor->tools.pointer = PointerTool::Brush;
  f.editor->tools.autocomplete = SuggestionTool::Clone;
  f.drag(60, 140);
  CHECK(f.ops() == 1);  // a gesture, not a stroke
  REQUIRE(f.editor->clone.source);
  CHECK(f.editor->clone.source->points.size() >= 2);
  CHECK(f.g->escape());  // no drag: clears the gestures
  CHECK_FALSE(f.editor->clone.source);
}
