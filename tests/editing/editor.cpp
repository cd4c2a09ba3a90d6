// Tests of editing/editor.h: undo groups across frames restore every frame
// exactly and redo after undo restores the edit; the journal replayed onto the
// saved session equals the live document; a stale suggestion cannot be
// accepted; accepting part of a suggestion records the hint origin only for
// the accepted strokes; odd event orders change nothing.
#include "autosculpt/editing/editor.h"

#include <catch2/catch.hpp>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/sculpt/frame_cache.h"
#include "autosculpt/sculpt/replay.h"
#include "editing_test_util.h"

using namespace autosculpt;
using namespace autosculpt::editing;

namespace {

// A session file with frames 0, 4 and 8 from the base sphere; the editor on it.
std::string three_frames(const std::string& name) {
  const std::string dir = editing_test::scratch_dir(name);
  SculptDocument d{Session()};
  for (int k : {0, 4, 8}) d.add_frame_from_base(k);
  const std::string path = dir + "/s.autosculpt.json";
  write_file_atomically(path, serialize_session(d.session()));
  return path;
}

EditorOptions quiet(bool suggestions = false) {
  EditorOptions o;
  o.suggestions = suggestions;
  o.autosave_seconds = 0;
  o.log = [](const std::string&) {};
  return o;
}

// A worker computation that records the session of every request (under `mu`) and computes nothing.
SuggestionWorker::Compute recording(std::mutex& mu, std::vector<std::shared_ptr<const Session>>& seen) {
  return [&mu, &seen](const SuggestionRequest& r) {
    std::lock_guard<std::mutex> l(mu);
    seen.push_back(r.session);
    SuggestionResult res;
    res.generation = r.generation;
    return res;
  };
}

bool fs_exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

std::vector<std::vector<Vec3>> meshes(const Editor& e) {
  std::vector<std::vector<Vec3>> out;
  for (int p = 0; p < e.doc().frame_count(); ++p) {
    const auto& v = e.doc().mesh(p).positions();
    out.emplace_back(v.begin(), v.end());
  }
  return out;
}

void stroke_on(Editor& e, int index, double z) {
  e.go_to_frame(index);
  e.commit({editing_test::sphere_stroke(z)});
}

// The journal replayed onto the session file equals the live document.
void check_journal_replays(const Editor& e, const std::string& path) {
  const std::optional<JournalContents> j = read_journal(journal_path(path));
  REQUIRE(j);
  CHECK(j->bad_lines == 0);
  SculptDocument again(read_session(path));
  replay_journal(again, *j);
  std::string why;
  CHECK(sessions_equal(e.doc().session(), again.session(), &why));
  INFO(why);
  REQUIRE(again.frame_count() == e.doc().frame_count());
  for (int p = 0; p < again.frame_count(); ++p) CHECK(again.mesh(p).positions() == e.doc().mesh(p).positions());
}

}  // namespace

TEST_CASE("a group over three frames is one undo step that restores every frame exactly, redo restores the edit",
          "[editor]") {
  const std::string path = three_frames("editor_group");
  Editor e(quiet());
  e.load(path);
  stroke_on(e, 0, -0.3);
  stroke_on(e, 4, 0.3);
  const auto before = meshes(e);
  e.go_to_frame(0);
  {
    Editor::Group group(e, "three frames");
    stroke_on(e, 0, 0.1);
    stroke_on(e, 4, -0.1);
    stroke_on(e, 8, 0.0);
    e.go_to_frame(0);
  }
  const auto after = meshes(e);
  REQUIRE(after != before);
  e.go_to_frame(8);  // undo on any frame of the group takes it all back
  e.undo();
  CHECK(e.status() == "undo (three frames)");
  CHECK(meshes(e) == before);
  CHECK(e.doc().current_frame() == 2);  // where the user was
  e.go_to_frame(4);
  e.redo();
  CHECK(meshes(e) == after);
  // The single-frame steps under it are still there, one each.
  e.undo();
  e.go_to_frame(4);
  e.undo();
  e.go_to_frame(0);
  e.undo();
  CHECK(e.doc().session().frames[0].operations.empty());
  CHECK(e.doc().session().frames[1].operations.empty());
  check_journal_replays(e, path);
}

TEST_CASE("a group is not undone while one of its frames has newer steps", "[editor]") {
  const std::string path = three_frames("editor_blocked");
  Editor e(quiet());
  e.load(path);
  e.begin_group("pair");
  stroke_on(e, 0, 0.0);
  stroke_on(e, 4, 0.0);
  e.end_group();
  stroke_on(e, 4, 0.3);  // newer, on frame 4 only
  const auto now = meshes(e);
  e.go_to_frame(0);
  e.undo();
  CHECK(meshes(e) == now);
  CHECK(e.status().find("other changes since") != std::string::npos);
  e.go_to_frame(4);
  e.undo();  // the newer step
  e.undo();  // now the group
  for (int p = 0; p < 3; ++p) CHECK(e.doc().session().frames[static_cast<std::size_t>(p)].operations.empty());
  check_journal_replays(e, path);
}

TEST_CASE("redo after undo, and a new edit drops the redo", "[editor]") {
  const std::string path = three_frames("editor_redo");
  Editor e(quiet());
  e.load(path);
  e.tools.symmetry = 1;  // a stroke and its mirror: one step
  e.go_to_frame(4);
  Stroke s = editing_test::sphere_stroke(0.2);
  e.commit_stroke(s);
  REQUIRE(e.doc().session().frames[1].operations.size() == 2);
  const auto after = meshes(e);
  e.undo();
  CHECK(e.doc().session().frames[1].operations.empty());
  e.redo();
  CHECK(meshes(e) == after);
  e.undo();
  e.commit({editing_test::sphere_stroke(-0.2)});
  e.redo();  // nothing to redo any more
  CHECK(e.doc().session().frames[1].operations.size() == 1);
  check_journal_replays(e, path);
}

TEST_CASE("odd event orders change nothing and never crash", "[editor]") {
  const std::string path = three_frames("editor_odd");
  Editor e(quiet());
  e.load(path);
  const auto start = meshes(e);
  e.undo();
  e.redo();
  e.accept_all();  // nothing shown
  e.next_alternative();
  e.accept_selected(editing_test::sphere_stroke(0));
  e.cancel_preview(0);
  CHECK(meshes(e) == start);
  CHECK_THROWS_AS(e.end_group(), Error);
  CHECK_THROWS_AS(e.go_to_frame(5), Error);
  CHECK_THROWS_AS(e.set_dyntopo_detail(10.0), Error);
  CHECK_THROWS_AS(e.add_frame("moon", 12), Error);
  CHECK_THROWS_AS(e.add_frame("base", 4), Error);  // used
  CHECK(meshes(e) == start);
  CHECK_FALSE(read_journal(journal_path(path)));  // nothing was journalled
}

TEST_CASE("undo across a frame that was removed: refused with a message, the journal still replays", "[editor]") {
  const std::string path = three_frames("editor_removed");
  Editor e(quiet());
  e.load(path);
  e.go_to_frame(0);
  e.begin_group();  // frames added together (as the in-betweens)
  e.add_frame("copy", 2, 0);
  e.commit({editing_test::sphere_stroke(0.1)});
  e.end_group();
  e.go_to_frame(0);
  e.begin_group("spans 0 and 2");
  stroke_on(e, 0, -0.2);
  stroke_on(e, 2, 0.2);
  e.end_group();
  e.go_to_frame(0);
  e.undo();  // the spanning group
  e.undo();  // the added frame goes
  CHECK(e.doc().session().find_frame(2) < 0);
  e.redo();  // it comes back
  REQUIRE(e.doc().session().find_frame(2) >= 0);
  CHECK_NOTHROW(e.redo());  // the spanning group's frame 2 lost its history with the frame: refused, no crash
  CHECK(e.status().find("frame 2") != std::string::npos);
  e.go_to_frame(2);
  CHECK_NOTHROW(e.undo());
  check_journal_replays(e, path);
}

TEST_CASE("journal replay equals the live document after a mixed session", "[editor]") {
  const std::string path = three_frames("editor_journal");
  Editor e(quiet());
  e.load(path);
  stroke_on(e, 0, -0.3);
  stroke_on(e, 8, 0.3);
  e.add_frame("copy", 12, 8);
  e.commit({editing_test::sphere_stroke(0.0)});
  Manipulation m;
  m.op = ManipulationOp::Translate;
  m.translation = Vec3(0.1, 0, 0);
  e.commit({m});
  e.undo();
  e.go_to_frame(0);
  e.undo();
  e.redo();
  CHECK(e.unsaved());
  check_journal_replays(e, path);
  // A second editor recovers the same document from the journal.
  Editor again(quiet());
  again.load(path);
  REQUIRE(again.recovery_pending());
  again.recover(true);
  std::string why;
  CHECK(sessions_equal(e.doc().session(), again.doc().session(), &why));
  INFO(why);
  e.save();
  e.wait_saves();
  CHECK_FALSE(e.unsaved());
  CHECK_FALSE(read_journal(journal_path(path)));
}

namespace {

// A worker that answers every request with three hinted strokes on the request's frame.
SuggestionResult three_hints(const SuggestionRequest& r) {
  SuggestionResult out;
  out.generation = r.generation;
  Suggestion s;
  s.tool = SuggestionTool::BrushHintAcross;
  s.frame = r.frame_pos;
  for (double z : {-0.5, 0.0, 0.5}) s.strokes.push_back({editing_test::sphere_stroke(z), {}, 1.0});
  out.suggestions.alternatives.push_back(s);
  return out;
}

}  // namespace

TEST_CASE("a stale suggestion cannot be accepted, a shown one can", "[editor][lifecycle]") {
  const std::string path = three_frames("editor_stale");
  EditorOptions o = quiet(true);
  o.compute = three_hints;
  Editor e(o);
  e.load(path);
  e.request_suggestions();
  e.wait_suggestions();
  REQUIRE(e.lifecycle().state() == SuggestionState::Shown);
  REQUIRE(e.suggestions().active());
  // Nothing polled in between: the shown suggestion was computed before this stroke.
  e.commit({editing_test::sphere_stroke(0.8)});
  CHECK(e.lifecycle().state() == SuggestionState::Stale);
  CHECK(e.suggestions().active());  // still drawn
  e.accept_all();
  CHECK(e.doc().session().frames[2].operations.size() == 1);  // refused
  CHECK(e.status().find("recomputed") != std::string::npos);
  e.wait_suggestions();
  REQUIRE(e.lifecycle().state() == SuggestionState::Shown);
  e.accept_all();
  CHECK(e.lifecycle().counts().accepted_all == 1);
  CHECK(e.doc().session().frames[2].operations.size() == 4);
  e.wait_suggestions();
  check_journal_replays(e, path);
}

TEST_CASE("accepting part of a suggestion records the hint origin only for the accepted strokes", "[editor][lifecycle]") {
  const std::string path = three_frames("editor_part");
  EditorOptions o = quiet(true);
  o.compute = three_hints;
  Editor e(o);
  e.load(path);
  e.go_to_frame(4);
  e.commit({editing_test::sphere_stroke(0.8)});  // a manual stroke
  e.wait_suggestions();
  REQUIRE(e.lifecycle().can_accept());
  // The selection brush over the middle hinted stroke only.
  Stroke sel = e.suggestions().active()->strokes[1].stroke;
  sel.radius = 0.01;
  for (Sample& s : sel.samples) s.has_radius = false;
  e.accept_selected(sel);
  CHECK(e.lifecycle().state() != SuggestionState::Shown);
  CHECK(e.lifecycle().counts().accepted_part == 1);
  const auto strokes = e.doc().session().frames[1].strokes();
  REQUIRE(strokes.size() == 2);
  CHECK(strokes[0]->origin == StrokeOrigin::Manual);
  CHECK(strokes[1]->origin == StrokeOrigin::Hint);
  CHECK(strokes[1]->samples.front().p == e.doc().session().frames[1].strokes()[1]->samples.front().p);
  e.wait_suggestions();
  e.undo();  // the accepted part is one step
  CHECK(e.doc().session().frames[1].strokes().size() == 1);
  check_journal_replays(e, path);
}

TEST_CASE("a session opened without its mesh cache builds only the frame shown; the others when needed", "[editor][lazy]") {
  const std::string dir = editing_test::scratch_dir("editor_lazy_load");
  const std::string path = dir + "/s.autosculpt.json";
  {
    SculptDocument d{Session()};
    for (int k : {0, 4, 8}) {
      d.add_frame_from_base(k);
      d.apply(editing_test::sphere_stroke(-0.2 + 0.02 * k));
    }
    d.add_frame_copy(12, 8);
    d.apply(editing_test::sphere_stroke(0.3));
    write_file_atomically(path, serialize_session(d.session()));
  }
  // Whatever the worker is asked, it gets the meshes of the frames the tool
  // reads (it replays the missing ones); with FrameCompletion::All, every frame's.
  const FrameCompletion mode = GENERATE(FrameCompletion::Needed, FrameCompletion::All);
  std::atomic<int> complete{0}, requests{0};
  EditorOptions o = quiet(true);
  o.worker_frames = mode;
  o.compute = [&](const SuggestionRequest& r) {
    bool all = true;
    const std::vector<bool> need = frames_needed(r);
    for (std::size_t i = 0; i < r.session->frames.size(); ++i) {
      const Keyframe& f = r.session->frames[i];
      if (mode == FrameCompletion::All || need[i]) all = all && f.start_mesh && f.current_mesh;
    }
    complete += all;
    ++requests;
    SuggestionResult res;
    res.generation = r.generation;
    return res;
  };
  Editor e(o);
  e.load(path);
  // Shown: the last frame (12) and the frame it copies (8); not 0 and 4.
  CHECK(e.doc().current_frame() == 3);
  CHECK(e.doc().frame_built(3));
  CHECK(e.doc().frame_built(2));
  CHECK_FALSE(e.doc().frame_built(0));
  CHECK_FALSE(e.doc().frame_built(1));
  e.request_suggestions();
  e.wait_suggestions();
  CHECK(requests > 0);
  CHECK(complete == requests);
  CHECK_FALSE(e.doc().frame_built(0));  // the worker replayed its own copy, not the editor's frames
  // A save writes the same file as a document that built every frame.
  e.commit({editing_test::sphere_stroke(0.1)});
  e.save();
  e.wait_saves();
  CHECK_FALSE(e.doc().frame_built(0));
  SculptDocument all(read_session(path));
  std::string why;
  CHECK(sessions_equal(all.session(), e.doc().session(), &why));
  INFO(why);
  // Shown later: built then, equal to a replay.
  e.go_to_frame(0);
  CHECK(e.doc().mesh(0).positions() == all.mesh(0).positions());
  CHECK(e.doc().frame_built(0));
}

TEST_CASE("the undo history stays within its memory bound: the oldest steps go first and the user is told", "[editor][history]") {
  const std::string path = three_frames("editor_history_bound");
  // One stroke's undo step, measured.
  std::size_t one = 0;
  {
    Editor probe(quiet());
    probe.load(three_frames("editor_history_probe"));
    probe.go_to_frame(0);
    probe.commit({editing_test::sphere_stroke(-0.3)});
    one = probe.doc().history_bytes_all();
    REQUIRE(one > 0);
  }
  std::vector<std::string> told;
  EditorOptions o = quiet();
  o.undo_memory_bytes = one * 5 / 2;  // room for about two strokes' steps
  o.log = [&](const std::string& s) { told.push_back(s); };
  Editor e(o);
  e.load(path);
  e.go_to_frame(0);
  e.commit({editing_test::sphere_stroke(-0.3)});
  e.commit({editing_test::sphere_stroke(-0.1)});
  CHECK(e.history_notice().empty());
  e.go_to_frame(8);  // the oldest step is on frame 0: it goes first, wherever the user is
  e.commit({editing_test::sphere_stroke(0.1)});
  CHECK(e.doc().history_bytes_all() <= o.undo_memory_bytes);
  CHECK(e.history_notice().find("oldest 1 step") != std::string::npos);
  CHECK(e.status().find("undo history over") != std::string::npos);
  CHECK(told.size() == 1);
  e.commit_stroke(editing_test::sphere_stroke(0.3));
  CHECK(e.status().find("undo history over") != std::string::npos);
  CHECK(e.doc().history_bytes_all() <= o.undo_memory_bytes);
  // The two oldest steps (frame 0's) are gone: undo there changes nothing.
  e.go_to_frame(0);
  e.undo();
  CHECK(e.doc().structure().frames[0].operations.size() == 2);
  // The two newest (frame 8's) stay undoable.
  e.go_to_frame(8);
  e.undo();
  CHECK(e.doc().structure().frames[2].operations.size() == 1);
  e.undo();
  CHECK(e.doc().structure().frames[2].operations.empty());
  // Whatever was dropped, the journal still replays to the live document.
  check_journal_replays(e, path);
  Editor again(quiet());
  again.load(path);
  REQUIRE(again.recovery_pending());
  again.recover(true);
  std::string why;
  CHECK(sessions_equal(e.doc().session(), again.doc().session(), &why));
  INFO(why);
}

// ---------------------------------------------------------------- recovery messages (issue 16)

namespace {
std::string load_error(Editor& e, const std::string& path) {
  try {
    e.load(path);
  } catch (const Error& err) {
    return err.what();
  }
  return "";
}
}  // namespace

TEST_CASE("a session written by a newer version: one message naming it, nothing touched", "[editor][recovery]") {
  const std::string path = three_frames("editor_newer_version");
  {
    Editor e(quiet());
    e.load(path);
    stroke_on(e, 0, -0.3);  // an unsaved stroke in the journal
  }
  std::string text = read_file_bytes(path);
  const std::size_t at = text.find("\"version\": 1");
  REQUIRE(at != std::string::npos);
  text.replace(at, 12, "\"version\": 7");
  write_file_atomically(path, text);
  const std::string journal = read_file_bytes(journal_path(path));
  std::vector<std::string> told;
  EditorOptions o = quiet();
  o.log = [&](const std::string& s) { told.push_back(s); };
  Editor e(o);
  const std::string why = load_error(e, path);
  CHECK(why.find(path) != std::string::npos);
  CHECK(why.find("unsupported version 7: written by a newer version") != std::string::npos);
  CHECK(told.empty());  // the one message is the error
  CHECK(read_file_bytes(path) == text);
  CHECK(read_file_bytes(journal_path(path)) == journal);
}

TEST_CASE("a corrupted mesh cache file: one message, that frame replayed, the document right", "[editor][recovery]") {
  const std::string path = three_frames("editor_corrupt_cache");
  {
    Editor e(quiet(false));
    e.load(path);
    stroke_on(e, 0, -0.3);
    stroke_on(e, 4, 0.0);
    stroke_on(e, 8, 0.3);
    e.save();
    e.wait_saves();
  }
  REQUIRE(fs_exists(frame_cache_file(path, 4)));
  std::string bytes = read_file_bytes(frame_cache_file(path, 4));
  bytes[bytes.size() / 2] ^= 0x5a;  // one flipped byte in the middle
  write_file_atomically(frame_cache_file(path, 4), bytes);
  std::vector<std::string> told;
  EditorOptions o = quiet();
  o.log = [&](const std::string& s) { told.push_back(s); };
  Editor e(o);
  e.load(path);
  CHECK(told.empty());  // frame 4 is not shown: its file is not read yet
  CHECK_FALSE(e.doc().frame_built(1));
  e.go_to_frame(4);
  CHECK(e.doc().mesh(1).triangle_count() > 0);
  REQUIRE(told.size() == 1);
  CHECK(told[0].find("frame 4") != std::string::npos);
  CHECK(told[0].find("replayed") != std::string::npos);
  // Frame 0's file is good: it comes from the cache when shown, no message.
  e.go_to_frame(0);
  CHECK(e.doc().mesh(0).triangle_count() > 0);
  CHECK(told.size() == 1);
  SculptDocument plain(read_session(path));
  for (int p = 0; p < 3; ++p) CHECK(e.doc().mesh(p).positions() == plain.mesh(p).positions());
}

TEST_CASE("a half-written autosave: the journal on the last whole one recovers everything; a damaged one is kept aside",
          "[editor][recovery]") {
  const std::string path = three_frames("editor_torn_autosave");
  Session live;
  {
    Editor e(quiet(false));
    e.load(path);
    stroke_on(e, 0, -0.3);
    e.maybe_autosave(true);  // autosave-1, the journal on it
    stroke_on(e, 8, 0.3);
    live = e.doc().session();
  }
  // Killed while writing autosave-2: its temporary file is half there.
  const std::string next = autosave_path(path, 2);
  const std::string whole = read_file_bytes(autosave_path(path, 1));
  write_file_atomically(next + ".tmp-Xy12Ab", whole.substr(0, whole.size() / 2));
  {
    Editor e(quiet());
    e.load(path);
    REQUIRE(e.recovery_pending());
    e.recover(true);
    std::string why;
    CHECK(sessions_equal(e.doc().session(), live, &why));
    INFO(why);
    e.save();
    e.wait_saves();
    CHECK_FALSE(fs_exists(next + ".tmp-Xy12Ab"));  // saving clears what the interrupted write left
  }
  // An autosave damaged after it was written (the journal's base no longer
  // matches): one message, the journal kept aside, the session file as it was.
  {
    Editor e(quiet(false));
    e.load(path);
    stroke_on(e, 4, 0.1);
    e.maybe_autosave(true);
  }
  const std::string saved = read_file_bytes(path);
  const std::string a = autosave_path(path, 1);
  const std::string text = read_file_bytes(a);
  write_file_atomically(a, text.substr(0, text.size() / 2));
  Editor e(quiet());
  e.load(path);
  REQUIRE(e.recovery_pending());
  CHECK(e.recovery_text().find("cannot be replayed") != std::string::npos);
  e.recover(false);
  CHECK(fs_exists(journal_path(path) + ".stale"));
  CHECK(read_file_bytes(path) == saved);
}

TEST_CASE("frames not shown come from the cache when shown, unless their copy chain was edited since", "[editor][lazy]") {
  const std::string dir = editing_test::scratch_dir("editor_lazy_cache");
  const std::string path = dir + "/s.autosculpt.json";
  {
    SculptDocument d{Session()};
    d.add_frame_from_base(0);
    d.apply(editing_test::sphere_stroke(-0.2));
    d.add_frame_from_base(4);
    d.apply(editing_test::sphere_stroke(0.0));
    d.add_frame_copy(8, 0);
    d.apply(editing_test::sphere_stroke(0.2));
    d.add_frame_from_base(12);
    write_file_atomically(path, serialize_session(d.session()));
    write_frame_cache(d.session(), path);
  }
  std::vector<std::string> told;
  EditorOptions o = quiet();
  o.log = [&](const std::string& s) { told.push_back(s); };
  Editor e(o);
  e.load(path);
  CHECK(e.doc().frame_built(3));
  for (int p = 0; p < 3; ++p) CHECK_FALSE(e.doc().frame_built(p));
  // Frame 0 edited: frame 8, which copies it, is replayed on the new shape, not read from its (stale) file.
  e.go_to_frame(0);
  e.commit({editing_test::sphere_stroke(0.4)});
  e.go_to_frame(8);
  e.go_to_frame(4);
  SculptDocument replayed(e.doc().structure());
  replayed.replay_all();
  for (int p = 0; p < 4; ++p) CHECK(e.doc().mesh(p).positions() == replayed.mesh(p).positions());
  CHECK(told.empty());
}

namespace {
// Frames 0..5: 0 from the base sphere, each later one a copy of the one before, a stroke each.
std::string copy_chain_file(const std::string& name) {
  const std::string path = editing_test::scratch_dir(name) + "/s.autosculpt.json";
  SculptDocument d{Session()};
  d.add_frame_from_base(0);
  d.apply(editing_test::sphere_stroke(-0.3));
  for (int k = 1; k < 6; ++k) {
    d.add_frame_copy(k, k - 1);
    d.apply(editing_test::sphere_stroke(-0.3 + 0.12 * k));
  }
  write_file_atomically(path, serialize_session(d.session()));
  return path;
}
Session replayed(const Session& structure) {
  Session r = structure;
  replay_session(r);
  return r;
}
}  // namespace

TEST_CASE("frames kept in shared blocks reach the suggestion worker and the saved cache exactly", "[editor][sharing]") {
  const std::string path = copy_chain_file("editor_shared_blocks");
  std::mutex mu;
  std::vector<std::shared_ptr<const Session>> seen;  // what the worker computed on
  EditorOptions o = quiet(true);
  o.worker_frames = FrameCompletion::All;  // every frame: those kept in blocks too
  o.compute = recording(mu, seen);
  Editor e(o);
  e.load(path);  // no cache: the chain of the last frame (every frame) is replayed
  for (int p = 0; p < 4; ++p) CHECK(e.doc().kept_shape(p) != nullptr);  // away from the shown frame (5) and 4
  auto check_seen = [&](const Session& ref) {
    e.request_suggestions();
    e.wait_suggestions();
    std::lock_guard<std::mutex> l(mu);
    REQUIRE_FALSE(seen.empty());
    const Session& w = *seen.back();
    REQUIRE(w.frames.size() == ref.frames.size());
    for (std::size_t i = 0; i < w.frames.size(); ++i) {
      INFO("frame " << i);
      REQUIRE(w.frames[i].current_mesh);
      REQUIRE(w.frames[i].start_mesh);
      CHECK(*w.frames[i].current_mesh == *ref.frames[i].current_mesh);
      CHECK(*w.frames[i].start_mesh == *ref.frames[i].start_mesh);
    }
  };
  check_seen(replayed(e.doc().structure()));
  // An edit in the middle of the chain: the frames after it are re-derived, the ones before stay shared.
  stroke_on(e, 2, 0.5);
  CHECK(e.doc().kept_shape(0) != nullptr);
  check_seen(replayed(e.doc().structure()));
  // The save writes the cache files of the frames built: 0 from its blocks,
  // 1 and 2 (the shown frame and the one it copies) from their meshes; 3-5
  // copy the edited frame and are not rebuilt until needed. Each equal to a replay.
  REQUIRE(e.doc().kept_shape(0));
  REQUIRE_FALSE(e.doc().kept_shape(1));
  e.save();
  e.wait_saves();
  REQUIRE(e.status().rfind("saved ", 0) == 0);
  const Session ref = replayed(e.doc().structure());
  Session back = read_session(path);
  FrameLoader loader(back, path);
  loader.load_all();
  CHECK(loader.report().from_cache == 3);
  for (int p = 0; p < 3; ++p) CHECK(loader.from_cache(p));
  for (std::size_t i = 0; i < back.frames.size(); ++i) CHECK(*back.frames[i].current_mesh == *ref.frames[i].current_mesh);
}

TEST_CASE("a session opened from its cache: the frames shown keep their shapes, the loader lets go of its copies",
          "[editor][sharing]") {
  const std::string path = copy_chain_file("editor_shared_cache");
  {
    Session s = read_session(path);
    FrameLoader l(s, path, {}, false);
    l.load_all();
    write_frame_cache(s, path);
  }
  Editor e(quiet());
  e.load(path);
  const Session ref = replayed(e.doc().structure());
  // Every frame shown in turn comes from the cache, equal to a replay; the blocks follow the shown frame.
  for (int k = 0; k < 6; ++k) {
    e.go_to_frame(k);
    CHECK(e.doc().mesh(k).to_triangle_mesh() == *ref.frames[static_cast<std::size_t>(k)].current_mesh);
  }
  for (int p = 0; p < 4; ++p) CHECK(e.doc().kept_shape(p) != nullptr);
  const Session& s = e.doc().session();
  for (std::size_t i = 0; i < 6; ++i) CHECK(*s.frames[i].current_mesh == *ref.frames[i].current_mesh);
}

TEST_CASE("the worker keeps the frames it read between requests while they and the frames they copy are unchanged",
          "[editor][sharing][worker]") {
  const std::string path = copy_chain_file("editor_worker_keeps");
  std::mutex mu;
  std::vector<std::shared_ptr<const Session>> seen;
  EditorOptions o = quiet(true);
  o.compute = recording(mu, seen);
  auto ask = [&](Editor& e) {
    e.request_suggestions();
    e.wait_suggestions();
    std::lock_guard<std::mutex> l(mu);
    REQUIRE_FALSE(seen.empty());
    return seen.back();
  };
  SECTION("frames read from the mesh cache") {
    {
      Session s = read_session(path);
      FrameLoader l(s, path, {}, false);
      l.load_all();
      write_frame_cache(s, path);
    }
    Editor e(o);
    e.load(path);  // frame 5 shown, from the cache; 4 not built by the editor
    REQUIRE_FALSE(e.doc().frame_built(4));
    const Session ref = replayed(e.doc().structure());
    const auto a = ask(e);
    REQUIRE(a->frames[4].current_mesh);
    CHECK(*a->frames[4].current_mesh == *ref.frames[4].current_mesh);
    CHECK(*a->frames[5].start_mesh == *ref.frames[5].start_mesh);
    CHECK_FALSE(a->frames[1].current_mesh);  // not read: the tool does not need it
    // Again, and after a stroke on frame 5: frame 4 is the very object read the first time.
    const auto b = ask(e);
    CHECK(b->frames[4].current_mesh == a->frames[4].current_mesh);
    e.commit({editing_test::sphere_stroke(0.45)});
    const auto c = ask(e);
    CHECK(c->frames[4].current_mesh == a->frames[4].current_mesh);
    // Frame 3 edited: 4 copies it, so it is read (replayed) again, equal to a replay of the new operations.
    stroke_on(e, 3, 0.5);
    e.go_to_frame(5);
    const Session ref2 = replayed(e.doc().structure());
    const auto d = ask(e);
    REQUIRE(d->frames[4].current_mesh);
    CHECK(d->frames[4].current_mesh != a->frames[4].current_mesh);
    CHECK(*d->frames[4].current_mesh == *ref2.frames[4].current_mesh);
    CHECK(*d->frames[5].current_mesh == *ref2.frames[5].current_mesh);
  }
  SECTION("frames materialised from shared blocks") {
    Editor e(o);
    e.load(path);  // no cache: every frame replayed, 0-3 kept in blocks
    e.go_to_frame(1);
    REQUIRE(e.doc().kept_shape(2));  // the frame after the shown one (interpolation, the tools' neighbours)
    const Session ref = replayed(e.doc().structure());
    const auto a = ask(e);
    REQUIRE(a->frames[2].current_mesh);
    CHECK(*a->frames[2].current_mesh == *ref.frames[2].current_mesh);
    const auto b = ask(e);
    CHECK(b->frames[2].current_mesh == a->frames[2].current_mesh);
    e.commit({editing_test::sphere_stroke(0.45)});  // frame 2 copies 1: made again
    const Session ref2 = replayed(e.doc().structure());
    const auto c = ask(e);
    REQUIRE(c->frames[2].current_mesh);
    CHECK(*c->frames[2].current_mesh == *ref2.frames[2].current_mesh);
    CHECK_FALSE(*c->frames[2].current_mesh == *a->frames[2].current_mesh);
  }
}

TEST_CASE("a session opened without its cache: a plain copy chain and a branching one give the replay's shapes",
          "[editor][sharing]") {
  const bool branch = GENERATE(false, true);
  const std::string path = editing_test::scratch_dir(branch ? "editor_open_branch" : "editor_open_chain") + "/s.autosculpt.json";
  {
    SculptDocument d{Session()};
    d.add_frame_from_base(0);
    d.apply(editing_test::sphere_stroke(-0.3));
    for (int k = 1; k < 6; ++k) {
      d.add_frame_copy(k, branch && k == 3 ? 1 : k - 1);  // branch: frames 2 and 3 both copy frame 1
      d.apply(editing_test::sphere_stroke(-0.3 + 0.12 * k));
    }
    write_file_atomically(path, serialize_session(d.session()));
  }
  Editor e(quiet());
  e.load(path);
  const Session ref = replayed(e.doc().structure());
  std::vector<FrameShape> shapes;
  Session s = e.doc().built_frames(&shapes);
  complete_frames(s, shapes);
  for (std::size_t i = 0; i < 6; ++i) {
    INFO("frame " << i);
    if (!s.frames[i].current_mesh) continue;  // not on the shown frame's chain (the branch)
    CHECK(*s.frames[i].current_mesh == *ref.frames[i].current_mesh);
    CHECK(*s.frames[i].start_mesh == *ref.frames[i].start_mesh);
  }
  CHECK(e.doc().mesh().to_triangle_mesh() == *ref.frames[5].current_mesh);
  const Session& all = e.doc().session();
  for (std::size_t i = 0; i < 6; ++i) CHECK(*all.frames[i].current_mesh == *ref.frames[i].current_mesh);
}
