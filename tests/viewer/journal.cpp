// Tests of viewer/journal.h: records round-trip bit for bit, a torn last line
// is ignored, and replaying a journal onto the session it started from
// reproduces the document exactly.
#include "journal.h"

#include <catch2/catch.hpp>
#include <fstream>

#include "autosculpt/core/error.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/sculpt/sculpt_document.h"
#include "viewer_test_util.h"

using namespace autosculpt;
using namespace autosculpt::viewer;

TEST_CASE("records round-trip exactly", "[journal]") {
  Stroke s = viewer_test::sphere_stroke(0.1);
  s.id = 42;
  s.origin = Origin::Hint;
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
  CHECK(t.origin == Origin::Hint);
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
  const std::string dir = viewer_test::scratch_dir("journal_replay");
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
    r.op = viewer_test::sphere_stroke(-0.3 + 0.3 * i);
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
  const std::string dir = viewer_test::scratch_dir("journal_restart");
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
  r.op = viewer_test::sphere_stroke(0);
  c.records.push_back(r);
  try {
    replay_journal(doc, c);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("line 2") != std::string::npos);
  }
}

TEST_CASE("remove_frames and options records round-trip and replay; bad ones are refused", "[journal]") {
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
