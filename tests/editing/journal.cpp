// Tests of editing/journal.h: records round-trip bit for bit, a torn last line
// is ignored, and replaying a journal onto the session it started from
// reproduces the document exactly.
#include "autosculpt/editing/journal.h"

#include <catch2/catch.hpp>
#include <fstream>

#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/sculpt/sculpt_document.h"
#include "editing_test_util.h"

using namespace autosculpt;
using namespace autosculpt::editing;

TEST_CASE("records round-trip exactly", "[journal]") {
  Stroke s = editing_test::sphere_stroke(0.1);
  s.id = 42;
  s.origin = StrokeOrigin::Hint;
  s.samples[3].p.x() = 0.1 + 0.2;  // not representable in few digits
  s.samples[2].has_pressure = false;
  JournalRecord r;
  r.type = JournalRecord::Type::Op;
  r.frame = 4;
  r.op = s;
  const JournalRecord back = decode_record(encode_record(r));
  REQUIRE(back.op);
  const Stroke& t = std::get<Stroke>(*back.op);
  CHECK(back.frame == 4);
  CHECK(t.id == 42);
  CHECK(t.origin == StrokeOrigin::Hint);
  REQUIRE(t.samples.size() == s.samples.size());
  for (std::size_t i = 0; i < s.samples.size(); ++i) {
    CHECK(t.samples[i].p == s.samples[i].p);
    CHECK(t.samples[i].n == s.samples[i].n);
    CHECK(t.samples[i].pressure == s.samples[i].pressure);
    CHECK(t.samples[i].has_pressure == s.samples[i].has_pressure);
  }
  Manipulation m;
  m.id = 7;
  m.op = ManipulationOp::Rotate;
  m.axis = Vec3(0, 0.6, 0.8);
  m.angle = 1.0 / 3.0;
  m.center = Vec3(1e-17, -2, 3);
  r.op = m;
  const JournalRecord mr = decode_record(encode_record(r));
  const Manipulation& n = std::get<Manipulation>(*mr.op);
  CHECK(n.angle == m.angle);
  CHECK(n.axis == m.axis);
  REQUIRE(n.center);
  CHECK(*n.center == *m.center);

  JournalRecord f;
  f.type = JournalRecord::Type::AddFrame;
  f.frame = 8;
  f.start = "copy";
  f.copy_of = 4;
  const JournalRecord g = decode_record(encode_record(f));
  CHECK(g.type == JournalRecord::Type::AddFrame);
  CHECK(g.copy_of == 4);
}

TEST_CASE("bad records are errors", "[journal]") {
  CHECK_THROWS_AS(decode_record("{"), Error);
  CHECK_THROWS_AS(decode_record("[1,2]"), Error);
  CHECK_THROWS_AS(decode_record(R"({"type":"op","frame":0})"), Error);
  CHECK_THROWS_AS(decode_record(R"({"type":"teleport","frame":0})"), Error);
  CHECK_THROWS_AS(decode_record(R"({"type":"add_frame","frame":0,"start":"moon"})"), Error);
}

TEST_CASE("a journal replayed onto its base reproduces the document and a torn last line is ignored", "[journal]") {
  const std::string dir = editing_test::scratch_dir("journal_replay");
  const std::string jpath = dir + "/s.autosculpt.json.journal";
  SculptDocument doc{Session()};
  Journal j(jpath);
  j.set_base("session", "hash-1");
  auto add = [&](JournalRecord r) {
    j.append(r);
    replay_journal(doc, JournalContents{"session", "hash-1", {r}, 0, {}});
  };
  JournalRecord fr;
  fr.type = JournalRecord::Type::AddFrame;
  fr.frame = 0;
  fr.start = "base";
  add(fr);
  for (int i = 0; i < 3; ++i) {
    JournalRecord r;
    r.type = JournalRecord::Type::Op;
    r.frame = 0;
    r.op = editing_test::sphere_stroke(-0.3 + 0.3 * i);
    add(r);
  }
  add(JournalRecord{JournalRecord::Type::Undo, 0, std::nullopt, {}, -1, {}});
  fr.frame = 4;
  fr.start = "copy";
  fr.copy_of = 0;
  add(fr);
  CHECK(j.records() == 6);

  // A crash in the middle of the next write leaves a partial line.
  {
    std::ofstream out(jpath, std::ios::app | std::ios::binary);
    out << R"({"type":"op","frame":4,"op":{"type":"str)";
  }
  const std::optional<JournalContents> c = read_journal(jpath);
  REQUIRE(c);
  CHECK(c->base == "session");
  CHECK(c->base_hash == "hash-1");
  CHECK(c->records.size() == 6);
  CHECK(c->bad_lines == 1);

  SculptDocument again{Session()};
  replay_journal(again, *c);
  std::string why;
  CHECK(sessions_equal(doc.session(), again.session(), &why));
  INFO(why);
  REQUIRE(again.frame_count() == 2);
  CHECK(again.session().frames[0].strokes().size() == 2);  // three strokes, one undone
  CHECK(again.mesh(0).positions() == doc.mesh(0).positions());
  CHECK(again.mesh(1).positions() == doc.mesh(1).positions());
}

TEST_CASE("restart and remove", "[journal]") {
  const std::string dir = editing_test::scratch_dir("journal_restart");
  const std::string jpath = dir + "/s.journal";
  CHECK_FALSE(read_journal(jpath));
  Journal j(jpath);
  JournalRecord r{JournalRecord::Type::Undo, 0, std::nullopt, {}, -1, {}};
  j.append(r);
  j.restart("s.autosculpt.json.autosave-3.json", "abc");
  auto c = read_journal(jpath);
  REQUIRE(c);
  CHECK(c->base == "s.autosculpt.json.autosave-3.json");
  CHECK(base_path("/a/b/s.autosculpt.json", c->base) == "/a/b/s.autosculpt.json.autosave-3.json");
  CHECK(base_path("/a/b/s.autosculpt.json", "session") == "/a/b/s.autosculpt.json");
  // A base that would leave the folder is refused.
  j.restart("../x.autosave-1.json", "abc");
  CHECK_THROWS_AS(read_journal(jpath), Error);
  j.restart("s.autosculpt.json.autosave-3.json", "abc");
  CHECK(c->base_hash == "abc");
  CHECK(c->records.empty());
  j.append(r);
  CHECK(read_journal(jpath)->records.size() == 1);
  j.remove("session", "def");
  CHECK_FALSE(read_journal(jpath));
  // Not a journal at all.
  { std::ofstream(jpath) << "hello\n"; }
  CHECK_THROWS_AS(read_journal(jpath), Error);
}

TEST_CASE("replaying a record that does not fit the document names its line", "[journal]") {
  SculptDocument doc{Session()};
  JournalContents c;
  JournalRecord r;
  r.type = JournalRecord::Type::Op;
  r.frame = 3;  // no such frame
  r.op = editing_test::sphere_stroke(0);
  c.records.push_back(r);
  try {
    replay_journal(doc, c);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("line 2") != std::string::npos);
  }
}

TEST_CASE("remove_frames and options records round-trip and replay, bad ones are refused", "[journal]") {
  JournalRecord rm;
  rm.type = JournalRecord::Type::RemoveFrames;
  rm.frame = 0;
  rm.frames = {1, 2, 3};
  const JournalRecord rm2 = decode_record(encode_record(rm));
  CHECK(rm2.type == JournalRecord::Type::RemoveFrames);
  CHECK(rm2.frames == rm.frames);
  JournalRecord opt;
  opt.type = JournalRecord::Type::Options;
  opt.dyntopo_detail = 0.125;
  const JournalRecord opt2 = decode_record(encode_record(opt));
  CHECK(opt2.type == JournalRecord::Type::Options);
  CHECK(opt2.dyntopo_detail == 0.125);
  CHECK_THROWS_AS(decode_record(R"({"type":"remove_frames","frame":0,"frames":[]})"), Error);
  CHECK_THROWS_AS(decode_record(R"({"type":"remove_frames","frame":0,"frames":"x"})"), Error);
  CHECK_THROWS_AS(decode_record(R"({"type":"options","frame":-1,"dyntopo_detail":-1})"), Error);
  CHECK_THROWS_AS(decode_record(R"({"type":"options","frame":-1})"), Error);

  SculptDocument doc{Session()};
  JournalContents c;
  for (int index : {0, 2, 4}) {
    JournalRecord a;
    a.type = JournalRecord::Type::AddFrame;
    a.frame = index;
    a.start = "base";
    c.records.push_back(a);
  }
  rm.frames = {2, 4};
  c.records.push_back(rm);
  opt.dyntopo_detail = 0.1;
  c.records.push_back(opt);
  replay_journal(doc, c);
  REQUIRE(doc.frame_count() == 1);
  CHECK(doc.session().frames[0].index == 0);
  CHECK(doc.options().dyntopo.detail == 0.1);
}

namespace {
// A journal of an added frame and n strokes; returns its path.
std::string journal_of(const std::string& name, int n) {
  const std::string dir = editing_test::scratch_dir(name);
  const std::string jpath = dir + "/s.autosculpt.json.journal";
  std::remove(jpath.c_str());
  Journal j(jpath);
  j.set_base("session", "h");
  JournalRecord fr;
  fr.type = JournalRecord::Type::AddFrame;
  fr.frame = 0;
  fr.start = "base";
  j.append(fr);
  for (int i = 0; i < n; ++i) {
    JournalRecord r;
    r.type = JournalRecord::Type::Op;
    r.frame = 0;
    r.op = editing_test::sphere_stroke(-0.5 + 0.2 * i);
    j.append(r);
  }
  return jpath;
}
}  // namespace

TEST_CASE("a journal torn at any byte of its last record recovers every record before it and says what was dropped", "[journal][torn]") {
  const std::string jpath = journal_of("journal_torn_any", 3);
  const std::string full = read_file_bytes(jpath);
  const std::size_t last_start = full.rfind('\n', full.size() - 2) + 1;
  for (std::size_t cut = last_start; cut < full.size(); ++cut) {
    INFO("cut at " << cut << " of " << full.size());
    write_file_atomically(jpath, full.substr(0, cut));
    const std::optional<JournalContents> c = read_journal(jpath);
    REQUIRE(c);
    CHECK(c->records.size() == 3);  // the frame and two of the three strokes
    if (cut == last_start) {
      CHECK(c->bad_lines == 0);
      CHECK(c->problem.empty());
    } else {
      CHECK(c->bad_lines == 1);
      CHECK(c->dropped_bytes == cut - last_start);
      CHECK(c->problem.find("is incomplete") != std::string::npos);
      CHECK(c->problem.find(std::to_string(cut - last_start) + " bytes") != std::string::npos);
    }
  }
}

TEST_CASE("after a torn record is repaired, new records append after the last good one", "[journal][torn]") {
  const std::string jpath = journal_of("journal_repair", 2);
  std::string bytes = read_file_bytes(jpath);
  const std::string torn = R"({"type":"op","frame":0,"op":{"type":"str)";
  write_file_atomically(jpath, bytes + torn);
  std::optional<JournalContents> c = read_journal(jpath);
  REQUIRE(c);
  REQUIRE(c->records.size() == 3);
  repair_journal(jpath, *c);
  CHECK(read_file_bytes(jpath) == bytes);
  CHECK(read_file_bytes(jpath + ".dropped") == torn);
  // Without the repair this record would be glued to the torn line and lost.
  Journal j(jpath);
  JournalRecord u{JournalRecord::Type::Undo, 0, std::nullopt, {}, -1, {}};
  j.append(u);
  c = read_journal(jpath);
  REQUIRE(c);
  CHECK(c->bad_lines == 0);
  REQUIRE(c->records.size() == 4);
  CHECK(c->records.back().type == JournalRecord::Type::Undo);
}

TEST_CASE("a damaged line in the middle drops it and the lines after it, and says how many", "[journal][torn]") {
  const std::string jpath = journal_of("journal_middle", 4);
  std::string bytes = read_file_bytes(jpath);
  // Line 4 (the third stroke) gets a flipped byte inside its JSON.
  std::size_t at = 0;
  for (int i = 0; i < 3; ++i) at = bytes.find('\n', at) + 1;
  bytes[at + 1] = '#';
  write_file_atomically(jpath, bytes);
  const std::optional<JournalContents> c = read_journal(jpath);
  REQUIRE(c);
  CHECK(c->records.size() == 2);
  CHECK(c->bad_lines == 3);
  CHECK(c->problem.find("line 4 is not a journal record") != std::string::npos);
  CHECK(c->problem.find("the 2 lines after it are dropped") != std::string::npos);
  CHECK(c->dropped_bytes == bytes.size() - at);
}

TEST_CASE("a journal of a newer version, or with a malformed header, is refused by name, never a crash", "[journal][torn]") {
  const std::string dir = editing_test::scratch_dir("journal_header");
  const std::string jpath = dir + "/x.journal";
  auto why = [&](const std::string& text) {
    write_file_atomically(jpath, text);
    try {
      read_journal(jpath);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(why("{\"journal\":\"autosculpt\",\"version\":2,\"base\":\"session\"}\n").find("newer version (journal version 2") !=
        std::string::npos);
  CHECK(why("{\"journal\":\"autosculpt\",\"version\":1,\"base\":7}\n").find("not a string") != std::string::npos);
  CHECK(!why("{\"journal\":3,\"version\":1}\n").empty());
  CHECK(!why("{\"journal\":\"autosculpt\",\"version\":\"1\"}\n").empty());
  CHECK(!why("").empty());
  // A torn header (the crash came while the journal was being started): no records, no error.
  write_file_atomically(jpath, "{\"journal\":\"autos");
  CHECK(why("{\"journal\":\"autos").find("empty journal") != std::string::npos);
}

TEST_CASE("a journal on a full disk fails the append with one clear error and counts nothing", "[journal][torn]") {
  // /dev/full takes the open and refuses every write with ENOSPC.
  Journal j("/dev/full");
  JournalRecord u{JournalRecord::Type::Undo, 0, std::nullopt, {}, -1, {}};
  try {
    j.append(u);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("No space left on device") != std::string::npos);
    CHECK(std::string(e.what()).find("/dev/full") != std::string::npos);
  }
  CHECK(j.records() == 0);
}

TEST_CASE("integers out of range in a record are errors, not wrapped values", "[journal][torn]") {
  // Found by fuzz_journal_reader: a frame of 8.9e43 was converted to int (undefined behaviour).
  CHECK_THROWS_AS(decode_record(R"({"type":"undo","frame":88888888888888888888888888888888888888888880})"), Error);
  CHECK_THROWS_AS(decode_record(R"({"type":"undo","frame":1099511627776})"), Error);
  CHECK_THROWS_AS(decode_record(R"({"type":"undo","frame":1.5})"), Error);
  CHECK_THROWS_AS(decode_record(R"({"type":"remove_frames","frame":1,"frames":[1,4294967296]})"), Error);
  CHECK(decode_record(R"({"type":"undo","frame":-3})").frame == -3);
}

TEST_CASE("an undo journalled after an autosave replays onto the autosave, which holds no history", "[journal][torn]") {
  // Found while writing viewer_soak: the autosave restarts the journal on a file without
  // undo history, so a later "undo" of an earlier step could not be replayed
  // and the whole recovery failed. The record carries the step's size now.
  const std::string dir = editing_test::scratch_dir("journal_undo_autosave");
  SculptDocument doc{Session()};
  doc.add_frame_from_base(0);
  doc.apply(editing_test::sphere_stroke(-0.2));
  doc.apply(editing_test::sphere_stroke(0.2));
  doc.add_frame_copy(3, 0);
  doc.set_current_frame(0);
  // The autosave: the document as it is, no history.
  const std::string autosave = serialize_session(doc.session());
  std::vector<JournalRecord> after;
  for (int k = 0; k < 2; ++k) {
    JournalRecord u{JournalRecord::Type::Undo, 0, std::nullopt, {}, -1, {}};
    u.undo_ops = static_cast<int>(doc.undo_size());
    CHECK(u.undo_ops == 1);
    REQUIRE(doc.undo());
    after.push_back(decode_record(encode_record(u)));  // through the journal's text
  }
  REQUIRE(doc.redo());
  after.push_back(JournalRecord{JournalRecord::Type::Redo, 0, std::nullopt, {}, -1, {}});
  SculptDocument recovered(parse_session(autosave, "autosave", dir));
  replay_journal(recovered, JournalContents{"autosave", "", after, 0, {}});
  std::string why;
  CHECK(sessions_equal(recovered.session(), doc.session(), &why));
  INFO(why);
  for (int p = 0; p < 2; ++p)
    CHECK(*recovered.session().frames[static_cast<std::size_t>(p)].current_mesh ==
          *doc.session().frames[static_cast<std::size_t>(p)].current_mesh);
  // A journal of before this change (no "ops") still says which line cannot be replayed.
  SculptDocument old(parse_session(autosave, "autosave", dir));
  JournalRecord bare{JournalRecord::Type::Undo, 0, std::nullopt, {}, -1, {}};
  CHECK_THROWS_AS(replay_journal(old, JournalContents{"autosave", "", {bare}, 0, {}}), Error);
}
