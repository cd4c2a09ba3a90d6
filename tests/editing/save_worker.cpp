// Tests of editing/save_worker.h and the Editor's saves in the background:
// a save in flight while the user keeps sculpting writes exactly the
// snapshot's document, and the changes made meanwhile stay in the journal in
// order; a crash between replacing the session file and restarting the
// journal loses nothing (the journal's checkpoint); a save that cannot be
// written (full or read-only disk) gives one message, leaves the previous
// file as it was and loses nothing.
#include "autosculpt/editing/save_worker.h"

#include <catch2/catch.hpp>
#include <sys/mount.h>
#include <unistd.h>

#include <filesystem>

#include "autosculpt/core/error.h"
#include "autosculpt/editing/editor.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/io/session_io.h"
#include "editing_test_util.h"

using namespace autosculpt;
using namespace autosculpt::editing;
namespace fs = std::filesystem;

namespace {

std::string two_frames(const std::string& dir) {
  SculptDocument d{Session()};
  for (int k : {0, 4}) d.add_frame_from_base(k);
  const std::string path = dir + "/s.autosculpt.json";
  write_file_atomically(path, serialize_session(d.session()));
  return path;
}

struct Quiet {
  std::vector<std::string> messages;
  EditorOptions options(bool background = true) {
    EditorOptions o;
    o.suggestions = false;
    o.autosave_seconds = 0;
    o.background_saves = background;
    o.log = [this](const std::string& s) { messages.push_back(s); };
    return o;
  }
};

EditorOptions silent(bool background = true) {
  EditorOptions o;
  o.suggestions = false;
  o.autosave_seconds = 0;
  o.background_saves = background;
  o.log = [](const std::string&) {};
  return o;
}

bool same(const Session& a, const Session& b) {
  std::string why;
  const bool eq = sessions_equal(a, b, &why);
  INFO(why);
  return eq;
}

int op_records(const std::string& journal) {
  const auto j = read_journal(journal);
  if (!j) return 0;
  int n = 0;
  for (const auto& r : j->records) n += r.type == JournalRecord::Type::Op;
  return n;
}

// A tmpfs of its own (root only; CI runs as root): a full or read-only disk.
struct SmallDisk {
  std::string dir;
  bool mounted = false;
  explicit SmallDisk(const std::string& name) {
    dir = editing_test::scratch_dir(name);
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=512k") == 0;
  }
  ~SmallDisk() {
    if (mounted) ::umount2(dir.c_str(), MNT_DETACH);
  }
};

}  // namespace

TEST_CASE("a save job writes its snapshot and keeps the journal records appended after it", "[save]") {
  const std::string dir = editing_test::scratch_dir("save_job_snapshot");
  const std::string path = two_frames(dir);
  SculptDocument doc(read_session(path));
  Journal j(journal_path(path));
  j.set_base("session", fingerprint(read_file_bytes(path)));
  auto op = [&](double z) {
    doc.set_current_frame(0);
    doc.apply(editing_test::sphere_stroke(z));
    JournalRecord r;
    r.frame = 0;
    r.op = doc.session().frames[0].operations.back();
    j.append(r);
  };
  op(-0.3);
  op(-0.1);
  // The snapshot, then two more changes before the job runs (as while it is in flight).
  SaveJob job;
  job.target = path;
  job.session_path = path;
  job.snapshot = std::make_shared<const Session>(doc.session());
  job.write_cache = false;
  job.journal = &j;
  job.journal_position = j.position();
  op(0.1);
  op(0.3);
  const SaveOutcome o = run_save_job(job);
  REQUIRE(o.ok);
  CHECK(o.rebased);
  CHECK(o.kept_records == 2);
  // The file is exactly the snapshot (two strokes), not the document now (four).
  CHECK(same(read_session(path), *job.snapshot));
  CHECK(read_session(path).frames[0].operations.size() == 2);
  // The journal: on the new file, the two later strokes in order, nothing else.
  const auto c = read_journal(journal_path(path));
  REQUIRE(c);
  CHECK(c->base == "session");
  CHECK(c->base_hash == fingerprint(read_file_bytes(path)));
  REQUIRE(c->records.size() == 2);
  CHECK(operation_id(*c->records[0].op) == operation_id(doc.session().frames[0].operations[2]));
  CHECK(operation_id(*c->records[1].op) == operation_id(doc.session().frames[0].operations[3]));
  SculptDocument again(read_session(path));
  replay_journal(again, *c);
  CHECK(same(again.session(), doc.session()));
  // Appending goes on after the kept records.
  op(0.5);
  CHECK(op_records(journal_path(path)) == 3);
  // Nothing after the snapshot: the journal goes.
  job.snapshot = std::make_shared<const Session>(doc.session());
  job.journal_position = j.position();
  REQUIRE(run_save_job(job).ok);
  CHECK_FALSE(read_journal(journal_path(path)));
}

TEST_CASE("the editor's save in the background writes the snapshot while sculpting goes on", "[save][editor]") {
  const std::string dir = editing_test::scratch_dir("save_background");
  const std::string path = two_frames(dir);
  Quiet q;
  Editor e(q.options());
  e.load(path);
  e.go_to_frame(0);
  for (double z : {-0.4, -0.2, 0.0}) e.commit({editing_test::sphere_stroke(z)});
  const Session at_save = e.doc().session();
  e.save();
  // Sculpting goes on whether or not the save has finished.
  e.go_to_frame(4);
  for (double z : {0.2, 0.4}) e.commit({editing_test::sphere_stroke(z)});
  e.wait_saves();
  CHECK(e.saves_pending() == 0);
  CHECK(e.status().find("saved " + path) == 0);
  CHECK(same(read_session(path), at_save));
  // The two later strokes are in the journal on the saved file: unsaved, and recovered exactly.
  CHECK(e.unsaved());
  CHECK(op_records(journal_path(path)) == 2);
  Quiet q2;
  Editor again(q2.options());
  again.load(path);
  REQUIRE(again.recovery_pending());
  again.recover(true);
  CHECK(same(again.doc().session(), e.doc().session()));
  // The recovered editor's save holds every recovered record: its journal goes.
  const Session recovered = again.doc().session();
  again.save();
  again.wait_saves();
  CHECK_FALSE(again.unsaved());
  CHECK_FALSE(read_journal(journal_path(path)));
  CHECK(same(read_session(path), recovered));
  // Saving again with nothing new: nothing left over.
  e.save();
  e.wait_saves();
  CHECK_FALSE(e.unsaved());
  CHECK_FALSE(read_journal(journal_path(path)));
  CHECK(q.messages.empty());
}

TEST_CASE("autosaves in the background: the journal moves to each new autosave with the later records", "[save][editor]") {
  const std::string dir = editing_test::scratch_dir("save_autosave_background");
  const std::string path = two_frames(dir);
  Quiet q;
  Editor e(q.options());
  e.load(path);
  e.go_to_frame(0);
  for (int round = 0; round < 3; ++round) {
    e.commit({editing_test::sphere_stroke(-0.3 + 0.2 * round)});
    e.maybe_autosave(true);
    e.commit({editing_test::sphere_stroke(-0.2 + 0.2 * round)});  // while the autosave may be in flight
  }
  e.wait_saves();
  const auto c = read_journal(journal_path(path));
  REQUIRE(c);
  CHECK(c->base == "s.autosculpt.json.autosave-3.json");
  CHECK(fs::exists(autosave_path(path, 3)));
  CHECK_FALSE(fs::exists(autosave_path(path, 1)));
  CHECK_FALSE(fs::exists(autosave_path(path, 2)));
  CHECK(op_records(journal_path(path)) == 1);
  Editor again(silent());
  again.load(path);
  REQUIRE(again.recovery_pending());
  again.recover(true);
  CHECK(same(again.doc().session(), e.doc().session()));
}

TEST_CASE("a crash after the session file was replaced but before the journal restarted loses nothing", "[save][torn]") {
  const std::string dir = editing_test::scratch_dir("save_checkpoint");
  const std::string path = two_frames(dir);
  Session live;
  {
    Editor e(silent(false));
    e.load(path);
    e.go_to_frame(0);
    e.commit({editing_test::sphere_stroke(-0.3)});
    e.commit({editing_test::sphere_stroke(-0.1)});
    // What the save does up to the rename, by hand: snapshot, two more strokes, checkpoint, rename.
    const std::uint64_t position = e.journal().position();
    const std::string bytes = serialize_session(e.doc().session());
    e.commit({editing_test::sphere_stroke(0.1)});
    e.commit({editing_test::sphere_stroke(0.3)});
    const_cast<Journal&>(e.journal()).checkpoint(fingerprint(bytes), position);
    write_file_atomically(path, bytes);
    live = e.doc().session();
  }  // killed here: the journal still names the old file
  Editor again(silent());
  again.load(path);
  REQUIRE(again.recovery_pending());
  CHECK(again.recovery_text().find("2 operations") != std::string::npos);
  again.recover(true);
  CHECK(same(again.doc().session(), live));
}

TEST_CASE("a save on a full disk: one message, the previous file intact, nothing lost", "[save][disk]") {
  SmallDisk d("save_full_disk");
  if (!d.mounted) {
    WARN("cannot mount a small tmpfs here (needs root): the full-disk save test checks nothing");
    return;
  }
  const std::string path = two_frames(d.dir);
  const std::string before = read_file_bytes(path);
  Quiet q;
  Editor e(q.options());
  e.load(path);
  e.go_to_frame(0);
  for (double z : {-0.3, 0.0, 0.3}) e.commit({editing_test::sphere_stroke(z)});
  // Fill the disk: the journal's next records and the session's new bytes do not fit.
  {
    std::FILE* f = std::fopen((d.dir + "/filler").c_str(), "wb");
    REQUIRE(f);
    const std::string chunk(4096, 'x');
    while (std::fwrite(chunk.data(), 1, chunk.size(), f) == chunk.size() && std::fflush(f) == 0) {
    }
    std::fclose(f);
  }
  e.save();
  e.wait_saves();
  CHECK(e.status().find("save failed: ") == 0);
  CHECK(e.status().find(path) != std::string::npos);
  CHECK(e.status().find("No space left on device") != std::string::npos);
  CHECK(e.status().find("nothing is lost") != std::string::npos);
  CHECK(q.messages.size() == 1);
  CHECK(read_file_bytes(path) == before);
  CHECK(e.unsaved());
  for (const auto& f : fs::directory_iterator(d.dir)) CHECK(f.path().string().find(".tmp-") == std::string::npos);
  // Every change is still in the journal: a new editor recovers all of it.
  const Session live = e.doc().session();
  Editor again(silent());
  again.load(path);
  REQUIRE(again.recovery_pending());
  again.recover(true);
  CHECK(same(again.doc().session(), live));
  // Room again: the save goes through.
  fs::remove(d.dir + "/filler");
  e.save();
  e.wait_saves();
  CHECK(e.status().find("saved " + path) == 0);
  CHECK(same(read_session(path), live));
}

TEST_CASE("a save on a read-only disk: one message, the previous file intact, nothing lost", "[save][disk]") {
  SmallDisk d("save_readonly_disk");
  if (!d.mounted) {
    WARN("cannot mount a small tmpfs here (needs root): the read-only save test checks nothing");
    return;
  }
  const std::string path = two_frames(d.dir);
  const std::string before = read_file_bytes(path);
  Session live;
  {
    Editor first(silent());
    first.load(path);
    first.go_to_frame(0);
    for (double z : {-0.3, 0.3}) first.commit({editing_test::sphere_stroke(z)});
    live = first.doc().session();
  }  // its journal closed: the disk can become read-only (Linux refuses while a file is open for writing)
  const std::string journal = read_file_bytes(journal_path(path));
  REQUIRE(::mount("tmpfs", d.dir.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, "size=512k") == 0);
  Quiet q;
  Editor e(q.options());
  e.load(path);
  REQUIRE(e.recovery_pending());
  e.recover(true);
  q.messages.clear();
  e.save();
  e.wait_saves();
  CHECK(e.status().find("save failed: ") == 0);
  CHECK(e.status().find("Read-only file system") != std::string::npos);
  CHECK(q.messages.size() == 1);
  e.maybe_autosave(true);
  e.wait_saves();
  CHECK(e.status().find("autosave failed: ") == 0);
  CHECK(q.messages.size() == 2);
  CHECK(read_file_bytes(path) == before);
  CHECK(read_file_bytes(journal_path(path)) == journal);
  CHECK(e.unsaved());
  CHECK(same(e.doc().session(), live));
  // Without background saves, save() throws the same error and changes nothing either.
  Editor sync(silent(false));
  sync.load(path);
  REQUIRE(sync.recovery_pending());
  sync.recover(true);
  CHECK(same(sync.doc().session(), live));
  CHECK_THROWS_WITH(sync.save(), Catch::Contains("Read-only file system"));
  CHECK(read_file_bytes(path) == before);
}
