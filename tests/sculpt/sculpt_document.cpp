// Tests of include/autosculpt/sculpt/sculpt_document.h and replay.h: frames
// from base / copy / mesh, replay equals the recorded meshes, undo and redo.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <cstring>
#include <set>
#include <thread>

#include "autosculpt/core/error.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/sculpt/replay.h"
#include "autosculpt/sculpt/sculpt_document.h"
#include "mesh/mesh_test_util.h"
#include "sculpt/sculpt_test_util.h"

using namespace autosculpt;
using namespace autosculpt::test;

namespace {
Manipulation rotate_z(double angle) {
  Manipulation m;
  m.op = ManipulationOp::Rotate;
  m.axis = Vec3::UnitZ();
  m.angle = angle;
  return m;
}

SculptDocument sample_document() {
  SculptDocument doc;
  doc.add_frame_from_base(0);
  doc.apply(arc_stroke(BrushType::Draw, Vec3(1, 0, 0), Vec3(0, 1, 0), 5, 0.3, 0.6, 1.0, 0));
  doc.apply(line_stroke(BrushType::Drag, Vec3(0, 0, 1), Vec3(0.1, 0, 1.6), 4, 0.25, 0.5, 0));
  doc.apply(rotate_z(0.3));
  doc.add_frame_copy(2, 0);
  doc.apply(line_stroke(BrushType::SnakeHook, Vec3(0, 0, -1), Vec3(0, 0.2, -1.5), 3, 0.2, 0.5, 0));
  doc.apply(arc_stroke(BrushType::Smooth, Vec3(1, 0, 0), Vec3(0, 0, 1), 4, 0.4, 0.5, 1.0, 0));
  doc.add_frame_from_mesh(5, make_icosphere(3, 0.5));
  doc.apply(arc_stroke(BrushType::Inflate, Vec3(1, 0, 0), Vec3(0, 1, 0), 4, 0.2, 0.5, 0.5, 0));
  return doc;
}
}  // namespace

TEST_CASE("document: frames from base, copy and mesh, with different topologies", "[document]") {
  SculptDocument doc = sample_document();
  const Session& s = doc.session();
  REQUIRE(s.frames.size() == 3);
  CHECK(s.frames[0].index == 0);
  CHECK(s.frames[1].start.kind == StartShape::Kind::Copy);
  CHECK(*s.frames[1].start_mesh == *s.frames[0].current_mesh);
  CHECK(s.frames[2].start.kind == StartShape::Kind::Mesh);
  CHECK(s.frames[0].operations.size() == 3);
  CHECK(s.frames[0].current_mesh->vertex_count() != s.frames[2].current_mesh->vertex_count());
  // ids are unique and samples indexed
  const std::vector<StrokeId> ids = s.operation_ids();
  CHECK(std::set<StrokeId>(ids.begin(), ids.end()).size() == ids.size());
  CHECK(s.frames[1].strokes()[1]->samples[2].frame == 2);
  CHECK(s.frames[1].strokes()[1]->samples[2].stroke == 1);
  for (const Keyframe& f : s.frames) CHECK(sphere_topology_problem(SculptMesh(*f.current_mesh)) == "");
  CHECK_THROWS_AS(doc.add_frame_from_base(2), Error);
  CHECK_THROWS_AS(doc.add_frame_copy(1, 2), Error);
  CHECK_THROWS_AS(doc.add_frame_copy(7, 3), Error);
}

TEST_CASE("document: replaying the session reproduces every frame bit for bit", "[document][replay]") {
  SculptDocument doc = sample_document();
  Session recorded = doc.session();
  Session replayed = recorded;
  for (Keyframe& f : replayed.frames) {
    f.start_mesh.reset();
    f.current_mesh.reset();
  }
  replay_session(replayed);
  for (std::size_t i = 0; i < recorded.frames.size(); ++i) {
    INFO("frame " << i);
    REQUIRE(replayed.frames[i].current_mesh);
    CHECK(*replayed.frames[i].current_mesh == *recorded.frames[i].current_mesh);
  }
  // and replay_all inside the document gives the same meshes again
  doc.replay_all();
  for (std::size_t i = 0; i < recorded.frames.size(); ++i)
    CHECK(*doc.session().frames[i].current_mesh == *recorded.frames[i].current_mesh);
}

TEST_CASE("document: undo then redo returns the same mesh, and replay still matches", "[document][undo]") {
  SculptDocument doc;
  doc.add_frame_from_base(0);
  doc.apply(arc_stroke(BrushType::Clay, Vec3(1, 0, 0), Vec3(0, 1, 0), 5, 0.3, 0.6, 1.0, 0));
  const TriangleMesh m1 = *doc.session().frames[0].current_mesh;
  doc.apply(line_stroke(BrushType::Drag, Vec3(0, 0, 1), Vec3(0.1, 0, 1.7), 4, 0.25, 0.5, 0));
  const TriangleMesh m2 = *doc.session().frames[0].current_mesh;
  REQUIRE(m2.vertex_count() != m1.vertex_count());
  CHECK(doc.undo());
  CHECK(*doc.session().frames[0].current_mesh == m1);
  CHECK(doc.mesh().check_invariants() == "");
  CHECK(doc.session().frames[0].operations.size() == 1);
  CHECK(doc.redo());
  CHECK(*doc.session().frames[0].current_mesh == m2);
  CHECK_FALSE(doc.redo());
  // undo everything, then redo everything
  CHECK(doc.undo());
  CHECK(doc.undo());
  CHECK_FALSE(doc.undo());
  CHECK(*doc.session().frames[0].current_mesh == *default_base_mesh());
  CHECK(doc.redo());
  CHECK(doc.redo());
  CHECK(*doc.session().frames[0].current_mesh == m2);
  // a new stroke after undo/redo equals the same stroke replayed from scratch
  doc.apply(arc_stroke(BrushType::Flatten, Vec3(0, 0, 1), Vec3(0, 1, 1), 5, 0.3, 0.6, 1.0, 0));
  Session s = doc.session();
  const TriangleMesh live = *s.frames[0].current_mesh;
  s.frames[0].current_mesh.reset();
  replay_session(s);
  CHECK(*s.frames[0].current_mesh == live);
}

TEST_CASE("document: undo steps store only what changed", "[document][undo]") {
  SculptDocument doc;
  doc.add_frame_from_base(0);
  doc.apply(arc_stroke(BrushType::Draw, Vec3(1, 0, 0), Vec3(1, 0.2, 0), 3, 0.1, 0.6, 1.0, 0));
  // a short small stroke touches few of the 10,242 vertices
  const std::size_t small = doc.history_bytes();
  CHECK(small > 0);
  CHECK(small < doc.mesh().memory_bytes() / 20);
  // a manipulation moves every vertex: its step holds them all, still no whole mesh copy
  doc.apply(rotate_z(0.2));
  CHECK(doc.history_bytes() > small);
}

TEST_CASE("document: symmetry records mirrored strokes, undone as one step", "[document][undo]") {
  SculptOptions o;
  o.symmetry = kSymmetryX;
  SculptDocument doc(Session{}, o);
  doc.add_frame_from_base(0);
  const auto ids = doc.apply(arc_stroke(BrushType::Draw, Vec3(0.7, 0.7, 0), Vec3(0.7, 0, 0.7), 4, 0.3, 0.6, 1.0, 0));
  CHECK(ids.size() == 2);
  CHECK(doc.session().frames[0].operations.size() == 2);
  Session s = doc.session();
  const TriangleMesh live = *s.frames[0].current_mesh;
  s.frames[0].current_mesh.reset();
  replay_session(s);  // default options: no symmetry, the copies are explicit
  CHECK(*s.frames[0].current_mesh == live);
  CHECK(doc.undo());
  CHECK(doc.session().frames[0].operations.empty());
}

TEST_CASE("document: editing a frame re-derives the frames that copy it", "[document]") {
  SculptDocument doc;
  doc.add_frame_from_base(0);
  doc.add_frame_copy(1, 0);
  doc.apply(rotate_z(0.5));
  doc.set_current_frame(0);
  doc.apply(arc_stroke(BrushType::Inflate, Vec3(1, 0, 0), Vec3(0, 1, 0), 4, 0.3, 0.6, 1.0, 0));
  const Session& s = doc.session();
  CHECK(*s.frames[1].start_mesh == *s.frames[0].current_mesh);
  Session r = s;
  replay_session(r);
  CHECK(*r.frames[1].current_mesh == *s.frames[1].current_mesh);
}

TEST_CASE("document: bad operations throw and record nothing", "[document]") {
  SculptDocument doc;
  CHECK_THROWS_AS(doc.apply(rotate_z(0.1)), Error);  // no frame yet
  doc.add_frame_from_base(0);
  Stroke bad = arc_stroke(BrushType::Draw, Vec3(1, 0, 0), Vec3(0, 1, 0), 4, 0.3, 0.6, 1.0, 0);
  bad.samples[1].p.x() = std::nan("");
  CHECK_THROWS_AS(doc.apply(bad), Error);
  Manipulation m = rotate_z(std::numeric_limits<double>::infinity());
  CHECK_THROWS_AS(doc.apply(m), Error);
  CHECK(doc.session().frames[0].operations.empty());
  CHECK(*doc.session().frames[0].current_mesh == *default_base_mesh());
  CHECK_FALSE(doc.can_undo());
  CHECK_THROWS_AS(doc.add_frame_from_mesh(3, TriangleMesh{}), Error);
}

TEST_CASE("replay: stored meshes are trusted, bad operations are reported with their path", "[replay]") {
  Session s;
  Keyframe f;
  f.index = 0;
  f.operations.push_back(arc_stroke(BrushType::Draw, Vec3(1, 0, 0), Vec3(0, 1, 0), 4, 0.3, 0.6));
  f.mesh.kind = MeshRef::Kind::Inline;
  f.mesh.mesh = std::make_shared<const TriangleMesh>(make_icosphere(2));
  s.frames.push_back(f);
  replay_session(s);
  CHECK(*s.frames[0].current_mesh == make_icosphere(2));
  ReplayOptions force;
  force.replay_stored_meshes = true;
  replay_session(s, force);
  CHECK(s.frames[0].current_mesh->vertex_count() != make_icosphere(2).vertex_count());

  Session bad;
  Keyframe g;
  g.index = 0;
  Stroke z = arc_stroke(BrushType::Draw, Vec3(1, 0, 0), Vec3(0, 1, 0), 4, 0.3, 0.6);
  g.operations.push_back(rotate_z(0.2));
  z.radius = 0;
  g.operations.push_back(z);
  bad.frames.push_back(g);
  try {
    replay_session(bad);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(e.path() == "frames[0].operations[1]");
  }
  // a document loaded with a stored mesh shows it, and replays on the first edit
  SculptDocument doc(s);
  CHECK(*doc.session().frames[0].current_mesh == make_icosphere(2));
  doc.apply(rotate_z(0.1));
  CHECK_FALSE(doc.session().frames[0].mesh.present());
  Session again = doc.session();
  const TriangleMesh live = *again.frames[0].current_mesh;
  replay_session(again);
  CHECK(*again.frames[0].current_mesh == live);
}

TEST_CASE("document: a group of frames is removed and inserted back as one step, replay still matches",
          "[document][undo][frames]") {
  SculptDocument doc;
  doc.add_frame_from_base(0);
  doc.apply(arc_stroke(BrushType::Draw, Vec3(1, 0, 0), Vec3(0, 1, 0), 5, 0.3, 0.6, 1.0, 0));
  doc.add_frame_copy(8, 0);
  doc.apply(arc_stroke(BrushType::Clay, Vec3(0, 0, 1), Vec3(0, 1, 1), 5, 0.3, 0.6, 1.0, 0));
  const Session before = doc.session();
  // Three in-betweens, copies of frame 0 with an operation each, then frame 0 current again.
  for (int k = 1; k <= 3; ++k) {
    doc.add_frame_copy(2 * k, 0);
    doc.apply(arc_stroke(BrushType::Inflate, Vec3(1, 0, 0), Vec3(1, 0.2 * k, 0), 4, 0.2, 0.5, 1.0, 0));
  }
  doc.set_current_frame(0);
  const Session with = doc.session();
  REQUIRE(with.frames.size() == 5);

  std::vector<Keyframe> removed = doc.remove_frames({2, 4, 6});
  REQUIRE(removed.size() == 3);
  CHECK(removed[0].index == 2);
  CHECK(removed[2].index == 6);
  CHECK(removed[1].operations.size() == 1);
  REQUIRE(doc.frame_count() == 2);
  CHECK(doc.current_frame() == 0);
  CHECK(*doc.session().frames[1].current_mesh == *before.frames[1].current_mesh);
  CHECK(doc.session().operation_ids() == before.operation_ids());

  const std::vector<int> back = doc.insert_frames(removed);
  CHECK(back == std::vector<int>{2, 4, 6});
  REQUIRE(doc.frame_count() == 5);
  CHECK(doc.current_frame() == 0);
  for (int pos = 0; pos < 5; ++pos) {
    CHECK(doc.session().frames[static_cast<std::size_t>(pos)].index == with.frames[static_cast<std::size_t>(pos)].index);
    CHECK(*doc.session().frames[static_cast<std::size_t>(pos)].current_mesh ==
          *with.frames[static_cast<std::size_t>(pos)].current_mesh);
  }
  // The invariant: a replay of the session gives the same meshes.
  Session replayed = doc.session();
  for (Keyframe& f : replayed.frames) {
    f.start_mesh.reset();
    f.current_mesh.reset();
  }
  replay_session(replayed);
  for (int pos = 0; pos < 5; ++pos)
    CHECK(*replayed.frames[static_cast<std::size_t>(pos)].current_mesh ==
          *doc.session().frames[static_cast<std::size_t>(pos)].current_mesh);
  // The inserted frames can be sculpted and removed again.
  doc.set_current_frame(doc.session().find_frame(4));
  doc.apply(arc_stroke(BrushType::Smooth, Vec3(1, 0, 0), Vec3(0, 1, 0), 4, 0.3, 0.5, 1.0, 0));
  CHECK(doc.remove_frames({4}).front().operations.size() == 2);
  CHECK(doc.current_frame() == doc.session().find_frame(2));  // the nearest earlier frame
}

TEST_CASE("document: bad frame removals and insertions throw and change nothing", "[document][frames]") {
  SculptDocument doc;
  doc.add_frame_from_base(0);
  doc.apply(arc_stroke(BrushType::Draw, Vec3(1, 0, 0), Vec3(0, 1, 0), 5, 0.3, 0.6, 1.0, 0));
  doc.add_frame_copy(4, 0);
  const Session s = doc.session();
  CHECK_THROWS_AS(doc.remove_frames({0}), Error);      // frame 4 copies it
  CHECK_THROWS_AS(doc.remove_frames({4, 4}), Error);   // twice
  CHECK_THROWS_AS(doc.remove_frames({3}), Error);      // no such frame
  CHECK(doc.frame_count() == 2);
  Keyframe used;
  used.index = 4;
  CHECK_THROWS_AS(doc.insert_frames({used}), Error);
  Keyframe later_copy;
  later_copy.index = 2;
  later_copy.start.kind = StartShape::Kind::Copy;
  later_copy.start.copy_of = 4;
  CHECK_THROWS_AS(doc.insert_frames({later_copy}), Error);
  Keyframe same_id;
  same_id.index = 6;
  same_id.operations.push_back(s.frames[0].operations[0]);  // its id is in frame 0 already
  CHECK_THROWS_AS(doc.insert_frames({same_id}), Error);
  CHECK(doc.frame_count() == 2);
  CHECK(doc.session().operation_ids() == s.operation_ids());
}

TEST_CASE("document: set_options rebuilds every frame with the new dynamic-topology detail", "[document][dyntopo]") {
  auto triangles_after_stroke = [](double detail) {
    SculptOptions o;
    o.dyntopo.detail = detail;
    SculptDocument doc(Session{}, o);
    doc.add_frame_from_mesh(0, make_icosphere(2, 1.0));  // edges longer than either detail
    doc.apply(arc_stroke(BrushType::Draw, Vec3(1, 0, 0), Vec3(0, 1, 0), 6, 0.3, 0.6, 1.0, 0));
    return doc.mesh().triangle_count();
  };
  const int coarse = triangles_after_stroke(0.5), fine = triangles_after_stroke(0.1);
  CHECK(fine > coarse * 3 / 2);
  // Changing it on a document replays the stroke with it.
  SculptOptions o;
  o.dyntopo.detail = 0.5;
  SculptDocument doc(Session{}, o);
  doc.add_frame_from_mesh(0, make_icosphere(2, 1.0));  // edges longer than either detail
  doc.apply(arc_stroke(BrushType::Draw, Vec3(1, 0, 0), Vec3(0, 1, 0), 6, 0.3, 0.6, 1.0, 0));
  CHECK(doc.mesh().triangle_count() == coarse);
  o.dyntopo.detail = 0.1;
  doc.set_options(o);
  CHECK(doc.mesh().triangle_count() == fine);
  CHECK(replay_operations(*doc.session().frames[0].start_mesh, doc.session().frames[0].operations, o) ==
        *doc.session().frames[0].current_mesh);
}

// ---------------------------------------------------------------- shapes kept in shared blocks (issue 16)

namespace {

using test::bit_identical;
using test::same_bytes;

// Frame 0 from the base with two strokes, frames 1..7 each a copy of the one
// before with a stroke of its own somewhere else on the sphere (dynamic
// topology on: each adds vertices and triangles).
SculptDocument copy_chain(int frames = 8) {
  SculptDocument doc;
  doc.add_frame_from_base(0);
  doc.apply(arc_stroke(BrushType::Draw, Vec3(1, 0, 0), Vec3(0, 1, 0), 5, 0.2, 0.5));
  doc.apply(arc_stroke(BrushType::Clay, Vec3(0, 0, 1), Vec3(0, 1, 1), 4, 0.15, 0.5));
  for (int k = 1; k < frames; ++k) {
    doc.add_frame_copy(k, k - 1);
    const double a = 0.8 * k;
    doc.apply(arc_stroke(k % 2 ? BrushType::Inflate : BrushType::Crease, Vec3(std::cos(a), std::sin(a), 0.3),
                         Vec3(std::cos(a + 0.3), std::sin(a + 0.3), 0.1), 4, 0.12, 0.5));
  }
  return doc;
}

// Every frame's shape as a clean replay of the document's operations gives it.
Session replay_of(const SculptDocument& doc) {
  Session r = doc.structure();
  for (Keyframe& f : r.frames) {
    f.start_mesh.reset();
    f.current_mesh.reset();
  }
  replay_session(r);
  return r;
}

// The frames' shapes as a thread of its own gets them: built_frames with
// shapes, complete_frames on the copy, then the frames not built (edited
// since, or copying an edited one) replayed on it, as the suggestion worker does.
Session worker_view(const SculptDocument& doc) {
  std::vector<FrameShape> shapes;
  Session s = doc.built_frames(&shapes);
  complete_frames(s, shapes);
  std::vector<bool> built;
  for (const Keyframe& f : s.frames) built.push_back(f.start_mesh && f.current_mesh);
  SculptDocument d(std::move(s), doc.options(), built);
  return d.session();
}

}  // namespace

TEST_CASE("document: frames away from the shown one share unchanged blocks and materialise bit for bit",
          "[document][sharing]") {
  SculptDocument doc = copy_chain();
  doc.set_current_frame(7);
  const Session ref = replay_of(doc);
  // Kept in blocks: every frame but the shown one (7) and the one before it, which it copies (6).
  for (int pos = 0; pos < 8; ++pos) {
    INFO("frame " << pos);
    CHECK((doc.kept_shape(pos) != nullptr) == (pos < 6));
  }
  for (int pos = 1; pos < 6; ++pos) {
    INFO("frame " << pos);
    const BlockMesh& b = *doc.kept_shape(pos);
    const std::size_t shared = b.blocks_shared_with(*doc.kept_shape(pos - 1));
    // One stroke of radius 0.12 on a 20k-triangle sphere changes a few blocks, not most.
    CHECK(shared > b.block_count() / 2);
    CHECK(shared < b.block_count());
  }
  std::vector<FrameShape> shapes;
  const Session snap = doc.built_frames(&shapes);
  for (int pos = 0; pos < 8; ++pos) {
    INFO("frame " << pos);
    const Keyframe& f = snap.frames[static_cast<std::size_t>(pos)];
    const FrameShape& b = shapes[static_cast<std::size_t>(pos)];
    CHECK((f.current_mesh == nullptr) == (pos != 6));  // no mesh copied for them: their blocks instead
    CHECK((b.blocks != nullptr) == (pos < 6));
    // The frame just sculpted (7) goes as its engine mesh's arrays, converted by whoever needs it.
    CHECK((b.positions != nullptr) == (pos == 7));
  }
  CHECK(bit_identical(shapes[7].materialise(), *ref.frames[7].current_mesh));
  const Session w = worker_view(doc);
  const Session& s = doc.session();
  for (std::size_t i = 0; i < 8; ++i) {
    INFO("frame " << i);
    REQUIRE(w.frames[i].current_mesh);
    CHECK(bit_identical(*w.frames[i].current_mesh, *ref.frames[i].current_mesh));
    CHECK(bit_identical(*s.frames[i].current_mesh, *ref.frames[i].current_mesh));
    CHECK(bit_identical(*w.frames[i].start_mesh, *ref.frames[i].start_mesh));
    CHECK(bit_identical(*s.frames[i].start_mesh, *ref.frames[i].start_mesh));
  }
  // session() made the full meshes; released, the frames are back to their blocks only.
  CHECK(doc.kept_shape(0) == nullptr);
  doc.release_full_meshes();
  CHECK(doc.kept_shape(0) != nullptr);
  CHECK(doc.session().frames[0].current_mesh != nullptr);  // and made again when asked
  // Another frame shown: the blocks follow it (6 and 7 are kept now, 2 and 3 full).
  doc.set_current_frame(3);
  CHECK(doc.kept_shape(7) != nullptr);
  CHECK(doc.kept_shape(3) == nullptr);
  CHECK(doc.kept_shape(2) == nullptr);
  CHECK(bit_identical(doc.mesh().to_triangle_mesh(), *ref.frames[3].current_mesh));
  const Session w3 = worker_view(doc);
  for (std::size_t i = 0; i < 8; ++i) CHECK(bit_identical(*w3.frames[i].current_mesh, *ref.frames[i].current_mesh));
}

TEST_CASE("document: editing a frame whose blocks others share changes no other frame", "[document][sharing]") {
  SculptDocument doc = copy_chain();
  doc.set_current_frame(7);
  const Session before = worker_view(doc);  // deep: its own meshes
  std::vector<FrameShape> old_shapes;
  (void)doc.built_frames(&old_shapes);
  doc.set_current_frame(3);
  doc.apply(arc_stroke(BrushType::Inflate, Vec3(0, 1, 0), Vec3(0, 1, 0.4), 5, 0.3, 0.8));
  const Session ref = replay_of(doc);
  const Session after = worker_view(doc);
  for (std::size_t i = 0; i < 8; ++i) {
    INFO("frame " << i);
    CHECK(bit_identical(*after.frames[i].current_mesh, *ref.frames[i].current_mesh));
    if (i < 3) CHECK(bit_identical(*after.frames[i].current_mesh, *before.frames[i].current_mesh));
    else CHECK_FALSE(*after.frames[i].current_mesh == *before.frames[i].current_mesh);  // 3 and the frames copying it
  }
  // The blocks handed out before the edit still hold the old shapes (a worker may be reading them).
  for (std::size_t i = 0; i < 6; ++i) {
    REQUIRE(old_shapes[i].blocks);
    CHECK(bit_identical(old_shapes[i].materialise(), *before.frames[i].current_mesh));
  }
  // Undo: every frame as before, bit for bit.
  REQUIRE(doc.undo());
  const Session undone = worker_view(doc);
  for (std::size_t i = 0; i < 8; ++i) CHECK(bit_identical(*undone.frames[i].current_mesh, *before.frames[i].current_mesh));
  // Editing the last frame leaves every kept one as it was.
  doc.set_current_frame(7);
  doc.apply(arc_stroke(BrushType::Draw, Vec3(0, -1, 0), Vec3(0.3, -1, 0), 4, 0.2, 0.5));
  const Session last = worker_view(doc);
  for (std::size_t i = 0; i < 7; ++i) CHECK(bit_identical(*last.frames[i].current_mesh, *before.frames[i].current_mesh));
  CHECK(bit_identical(*last.frames[7].current_mesh, *replay_of(doc).frames[7].current_mesh));
}

TEST_CASE("document: the frames a chain replays on the way to the shown frame are kept in blocks", "[document][sharing]") {
  SculptDocument doc = copy_chain();
  doc.set_current_frame(2);
  doc.apply(arc_stroke(BrushType::Inflate, Vec3(0, 1, 0), Vec3(0, 1, 0.4), 5, 0.3, 0.8));  // 3-7 re-derived when needed
  for (int pos = 3; pos < 8; ++pos) CHECK_FALSE(doc.frame_built(pos));
  doc.set_current_frame(7);
  (void)doc.mesh();  // replays 3, 4, 5 and 6 on the way
  for (int pos = 0; pos < 8; ++pos) {
    INFO("frame " << pos);
    CHECK(doc.frame_built(pos));
    CHECK((doc.kept_shape(pos) != nullptr) == (pos < 6));
  }
  const Session ref = replay_of(doc);
  const Session w = worker_view(doc);
  for (std::size_t i = 0; i < 8; ++i) CHECK(bit_identical(*w.frames[i].current_mesh, *ref.frames[i].current_mesh));
}

TEST_CASE("document: without shape sharing every frame keeps a plain mesh, the same shapes", "[document][sharing]") {
  SculptDocument shared = copy_chain(), plain = copy_chain();
  plain.set_shape_sharing(false);
  shared.set_current_frame(7);
  plain.set_current_frame(7);
  for (int pos = 0; pos < 8; ++pos) CHECK(plain.kept_shape(pos) == nullptr);
  std::vector<FrameShape> shapes;
  Session p = plain.built_frames(&shapes);
  for (const FrameShape& b : shapes) CHECK(b.blocks == nullptr);
  for (std::size_t i = 0; i < 7; ++i) CHECK(p.frames[i].current_mesh != nullptr);
  CHECK(complete_frames(p, shapes) == 1);  // the frame just sculpted (7), from its arrays
  const Session s = worker_view(shared);
  for (std::size_t i = 0; i < 8; ++i) {
    REQUIRE(p.frames[i].current_mesh);
    CHECK(bit_identical(*p.frames[i].current_mesh, *s.frames[i].current_mesh));
  }
  // Turned on again: the blocks come back.
  plain.set_shape_sharing(true);
  CHECK(plain.kept_shape(0) != nullptr);
}

TEST_CASE("document: frames removed and put back, and rebuilt, keep materialising exactly", "[document][sharing]") {
  SculptDocument doc = copy_chain();
  doc.set_current_frame(2);
  const Session ref = replay_of(doc);
  std::vector<Keyframe> gone = doc.remove_frames({7});
  REQUIRE(gone.size() == 1);
  REQUIRE(gone[0].current_mesh);
  CHECK(bit_identical(*gone[0].current_mesh, *ref.frames[7].current_mesh));
  doc.insert_frames(std::move(gone));
  doc.replay_all();
  const Session w = worker_view(doc);
  for (std::size_t i = 0; i < 8; ++i) CHECK(bit_identical(*w.frames[i].current_mesh, *ref.frames[i].current_mesh));
}

TEST_CASE("document: a thread materialising shared blocks while the document is edited", "[document][sharing][threads]") {
  SculptDocument doc = copy_chain(6);
  doc.set_current_frame(5);
  std::vector<FrameShape> shapes;
  const Session snap = doc.built_frames(&shapes);
  const Session expected = worker_view(doc);
  std::atomic<bool> stop{false};
  std::atomic<int> rounds{0}, wrong{0};
  std::thread reader([&] {
    while (!stop || rounds < 3) {
      Session mine = snap;  // the worker's own copy, sharing the blocks
      complete_frames(mine, shapes);
      for (std::size_t i = 0; i < mine.frames.size(); ++i)
        if (!mine.frames[i].current_mesh || !bit_identical(*mine.frames[i].current_mesh, *expected.frames[i].current_mesh))
          ++wrong;
      ++rounds;
    }
  });
  // Meanwhile: edits of frames whose blocks the reader holds, other frames shown (blocks made and dropped).
  for (int k = 0; k < 4; ++k) {
    doc.set_current_frame(k);
    doc.apply(arc_stroke(BrushType::Draw, Vec3(1, 0, 0.2 * k), Vec3(1, 0.3, 0.2 * k), 4, 0.15, 0.5));
    (void)doc.built_frames();
    std::vector<FrameShape> now;
    (void)doc.built_frames(&now);
  }
  stop = true;
  reader.join();
  CHECK(wrong == 0);
  CHECK(rounds >= 3);
}
