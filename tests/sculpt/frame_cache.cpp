// Tests of include/autosculpt/sculpt/frame_cache.h: a cache hit equals a
// replay bit for bit; an edited operation, a changed start or setting, a
// corrupted, truncated or newer-format file each make that frame replay (with
// the reason said); deleting the cache is always safe; loads are lazy.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/io/mesh_cache_file.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/sculpt/frame_cache.h"
#include "autosculpt/sculpt/sculpt_document.h"
#include "sculpt/sculpt_test_util.h"

using namespace autosculpt;
using namespace autosculpt::test;
namespace fs = std::filesystem;

namespace {

std::string scratch(const std::string& name) {
  const char* t = std::getenv("AUTOSCULPT_TMP");
  fs::path p = t ? fs::path(t) : fs::temp_directory_path() / "autosculpt_test";
  p /= "frame-cache-" + std::to_string(::getpid()) + "-" + name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

// Frame 0 from the base, 2 a copy of 0, 5 from an inline mesh, 6 a copy of 2
// without operations, 8 a copy of 6: a copy chain through an empty frame.
Session sample_session() {
  SculptDocument doc;
  doc.add_frame_from_base(0);
  doc.apply(arc_stroke(BrushType::Draw, Vec3(1, 0, 0), Vec3(0, 1, 0), 5, 0.3, 0.6, 1.0, 0));
  doc.apply(line_stroke(BrushType::Drag, Vec3(0, 0, 1), Vec3(0.1, 0, 1.6), 4, 0.25, 0.5, 0));
  doc.add_frame_copy(2, 0);
  doc.apply(arc_stroke(BrushType::Clay, Vec3(0, 1, 0), Vec3(0, 0, 1), 4, 0.3, 0.5, 1.0, 0));
  doc.add_frame_from_mesh(5, make_icosphere(3, 0.5));
  doc.apply(arc_stroke(BrushType::Inflate, Vec3(1, 0, 0), Vec3(0, 1, 0), 4, 0.2, 0.5, 0.5, 0));
  doc.add_frame_copy(6, 2);
  doc.add_frame_copy(8, 6);
  doc.apply(arc_stroke(BrushType::Crease, Vec3(0, 0, 1), Vec3(1, 0, 0), 4, 0.3, 0.5, 1.0, 0));
  Session s = doc.session();
  for (Keyframe& f : s.frames)
    if (f.start.kind == StartShape::Kind::Mesh) f.start.mesh.kind = MeshRef::Kind::Inline;
  return s;
}

struct Fixture {
  std::string dir, path;
  explicit Fixture(const std::string& name) : dir(scratch(name)), path(dir + "/s.autosculpt.json") {
    write_session(sample_session(), path);
  }
  // Read + load every frame, through the cache (when present) or not.
  Session load(FrameCacheReport* report = nullptr, bool use_cache = true) const {
    Session s = read_session(path);
    FrameLoader l(s, path, {}, use_cache);
    l.load_all();
    if (report) *report = l.report();
    return s;
  }
  void write_cache() const {
    Session s = load(nullptr, false);
    const FrameCacheWriteResult r = write_frame_cache(s, path);
    REQUIRE(r.written == 4);  // frames 0, 2, 5 and 8; 6 has no operations
  }
};

void check_same_meshes(const Session& a, const Session& b) {
  REQUIRE(a.frames.size() == b.frames.size());
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    INFO("frame " << a.frames[i].index);
    REQUIRE(a.frames[i].current_mesh);
    REQUIRE(b.frames[i].current_mesh);
    CHECK(*a.frames[i].current_mesh == *b.frames[i].current_mesh);
    REQUIRE(a.frames[i].start_mesh);
    CHECK(*a.frames[i].start_mesh == *b.frames[i].start_mesh);
  }
}

std::string miss_reason(const FrameCacheReport& r, int index) {
  for (const auto& [i, why] : r.misses)
    if (i == index) return why;
  return "";
}

}  // namespace

TEST_CASE("frame cache: a hit equals the replay bit for bit, and replays nothing", "[cache]") {
  Fixture fx("hit");
  fx.write_cache();
  FrameCacheReport r;
  const Session cached = fx.load(&r);
  CHECK(r.cache_present);
  CHECK(r.from_cache == 4);
  CHECK(r.replayed == 0);
  CHECK(r.misses.empty());
  CHECK(r.summary(fx.path).empty());
  Session replayed = read_session(fx.path);
  replay_session(replayed);
  check_same_meshes(cached, replayed);
  // The document's own meshes (as sculpted) are the same too.
  const Session sculpted = sample_session();
  for (std::size_t i = 0; i < sculpted.frames.size(); ++i)
    CHECK(*cached.frames[i].current_mesh == *sculpted.frames[i].current_mesh);
}

TEST_CASE("frame cache: an edited operation invalidates its frame and the frames that copy it", "[cache]") {
  Fixture fx("edit");
  fx.write_cache();
  Session s = read_session(fx.path);
  std::get<Stroke>(s.frames[0].operations[0]).samples[1].p.x() += 1e-9;  // a tiny edit
  write_session(s, fx.path);
  FrameCacheReport r;
  const Session loaded = fx.load(&r);
  CHECK(r.replayed == 3);  // 0, its copy 2 and 8 (through the empty 6)
  CHECK(r.from_cache == 1);  // 5 starts from its own mesh
  CHECK(miss_reason(r, 0).find("out of date") != std::string::npos);
  CHECK(miss_reason(r, 2).find("out of date") != std::string::npos);
  CHECK(miss_reason(r, 8).find("out of date") != std::string::npos);
  CHECK(miss_reason(r, 5).empty());
  const std::string line = r.summary(fx.path);
  CHECK(line.find("replayed 3 frames") != std::string::npos);
  CHECK(line.find("frame 0: out of date") != std::string::npos);
  Session replayed = read_session(fx.path);
  replay_session(replayed);
  check_same_meshes(loaded, replayed);
}

TEST_CASE("frame cache: other engine settings miss every frame", "[cache]") {
  Fixture fx("options");
  fx.write_cache();
  SculptOptions finer;
  finer.dyntopo.detail = 0.2;
  CHECK(engine_key(finer) != engine_key(SculptOptions{}));
  Session s = read_session(fx.path);
  ReplayOptions ro;
  ro.sculpt = finer;
  FrameLoader l(s, fx.path, ro);
  l.load_all();
  CHECK(l.report().from_cache == 0);
  CHECK(l.report().replayed == 4);
  Session replayed = read_session(fx.path);
  replay_session(replayed, ro);
  check_same_meshes(s, replayed);
}

TEST_CASE("frame cache: corrupted, truncated, newer and swapped files replay and say why", "[cache]") {
  Fixture fx("damage");
  fx.write_cache();
  const std::string f0 = frame_cache_file(fx.path, 0), f2 = frame_cache_file(fx.path, 2),
                    f5 = frame_cache_file(fx.path, 5), f8 = frame_cache_file(fx.path, 8);
  std::string b0 = read_file_bytes(f0);
  b0[b0.size() / 3] ^= 0x01;
  write_file_atomically(f0, b0);
  const std::string b2 = read_file_bytes(f2);
  write_file_atomically(f2, b2.substr(0, b2.size() / 2));  // torn write
  std::string b5 = read_file_bytes(f5);
  b5[8] = 9;  // format version 9
  write_file_atomically(f5, b5);
  fs::remove(f8);  // missing
  FrameCacheReport r;
  const Session loaded = fx.load(&r);
  CHECK(r.from_cache == 0);
  CHECK(r.replayed == 4);
  CHECK(miss_reason(r, 0).find("integrity checksum mismatch") != std::string::npos);
  CHECK(miss_reason(r, 2).find("truncated") != std::string::npos);
  CHECK(miss_reason(r, 5).find("newer version") != std::string::npos);
  CHECK(miss_reason(r, 8) == "not cached");
  Session replayed = read_session(fx.path);
  replay_session(replayed);
  check_same_meshes(loaded, replayed);
  // Writing again repairs the cache: the next load is all hits.
  Session again = fx.load();
  write_frame_cache(again, fx.path);
  FrameCacheReport r2;
  fx.load(&r2);
  CHECK(r2.from_cache == 4);
  // A valid file of another frame, put in frame 2's place, is not used.
  fs::copy_file(f0, f2, fs::copy_options::overwrite_existing);
  FrameCacheReport r3;
  const Session swapped = fx.load(&r3);
  CHECK(!miss_reason(r3, 2).empty());
  check_same_meshes(swapped, replayed);
}

TEST_CASE("frame cache: deleting it is always safe", "[cache]") {
  Fixture fx("delete");
  fx.write_cache();
  CHECK(clear_frame_cache(fx.path) >= 4);
  CHECK(!fs::exists(frame_cache_dir(fx.path)));
  FrameCacheReport r;
  const Session loaded = fx.load(&r);
  CHECK(!r.cache_present);
  CHECK(r.replayed == 4);
  CHECK(r.summary(fx.path).empty());  // no cache and a quick replay: nothing to say
  Session replayed = read_session(fx.path);
  replay_session(replayed);
  check_same_meshes(loaded, replayed);
  CHECK(clear_frame_cache(fx.path) == 0);
  // A frame removed from the session loses its file on the next write.
  fx.write_cache();
  Session s = read_session(fx.path);
  s.frames.erase(s.frames.begin() + 2);  // frame 5
  write_session(s, fx.path);
  Session l = fx.load();
  const FrameCacheWriteResult w = write_frame_cache(l, fx.path);
  CHECK(w.removed == 1);
  CHECK(!fs::exists(frame_cache_file(fx.path, 5)));
  // A frame a lazy load did not touch keeps its file.
  Session lazy = read_session(fx.path);
  FrameLoader ll(lazy, fx.path);
  ll.load(0);
  const FrameCacheWriteResult w2 = write_frame_cache(lazy, fx.path);
  CHECK(w2.removed == 0);
  CHECK(w2.written == 0);
  CHECK(fs::exists(frame_cache_file(fx.path, 8)));
}

TEST_CASE("frame cache: loads are lazy, touching only the frames a caller needs", "[cache]") {
  Fixture fx("lazy");
  const int pos8 = 4, pos5 = 2, pos0 = 0;
  {  // without a cache: frame 8 replays its chain 0 -> 2 -> (6) -> 8, never 5
    Session s = read_session(fx.path);
    FrameLoader l(s, fx.path);
    l.load(pos8);
    CHECK(l.report().replayed == 3);
    CHECK(s.frames[static_cast<std::size_t>(pos5)].current_mesh == nullptr);
    REQUIRE(s.frames[static_cast<std::size_t>(pos8)].start_mesh);
  }
  fx.write_cache();
  {  // with it: frame 8 and its start (frame 6 = frame 2's mesh) come from two files, nothing replayed
    Session s = read_session(fx.path);
    FrameLoader l(s, fx.path);
    l.load(pos8);
    CHECK(l.report().replayed == 0);
    CHECK(l.report().from_cache == 2);
    CHECK(s.frames[static_cast<std::size_t>(pos0)].current_mesh == nullptr);
    CHECK(s.frames[static_cast<std::size_t>(pos5)].current_mesh == nullptr);
    Session replayed = read_session(fx.path);
    replay_session(replayed);
    CHECK(*s.frames[static_cast<std::size_t>(pos8)].current_mesh ==
          *replayed.frames[static_cast<std::size_t>(pos8)].current_mesh);
    CHECK(*s.frames[static_cast<std::size_t>(pos8)].start_mesh ==
          *replayed.frames[static_cast<std::size_t>(pos8)].start_mesh);
  }
}

TEST_CASE("frame cache: a folder that cannot be written is an Error and changes nothing", "[cache]") {
  Fixture fx("readonly");
  // A file where the cache folder should be: creating the folder fails (as on
  // a read-only disk, also for root, who ignores permission bits).
  { std::ofstream(frame_cache_dir(fx.path)) << "not a folder"; }
  const std::string before = read_file_bytes(fx.path);
  Session s = fx.load();
  CHECK_THROWS_AS(write_frame_cache(s, fx.path), Error);
  CHECK(read_file_bytes(fx.path) == before);
  // And loading with that in the way just replays.
  FrameCacheReport r;
  fx.load(&r);
  CHECK(r.replayed == 4);
}

TEST_CASE("frame cache: a document opened from cached meshes edits, undoes and replays like one that replayed", "[cache][document]") {
  Fixture fx("document");
  fx.write_cache();
  Session s = read_session(fx.path);
  FrameLoader l(s, fx.path);
  l.load_all();
  REQUIRE(l.report().from_cache == 4);
  std::vector<bool> replayed(s.frames.size(), true);
  SculptDocument doc(s, {}, replayed);
  // Nothing is replayed to answer session(): the cached meshes are the shapes.
  CHECK(doc.session().frames[0].current_mesh == s.frames[0].current_mesh);
  // Edit frame 0 (frames 2 and 8 copy it), undo one step in frame 2, add a frame.
  auto edit = [](SculptDocument& d) {
    d.set_current_frame(0);
    d.apply(arc_stroke(BrushType::Draw, Vec3(0, -1, 0), Vec3(0, -1, 1), 5, 0.3, 0.6, 1.0, 0));
    d.set_current_frame(1);
    d.apply(arc_stroke(BrushType::Inflate, Vec3(-1, 0, 0), Vec3(-1, 1, 0), 5, 0.3, 0.6, 1.0, 0));
    d.apply(arc_stroke(BrushType::Smooth, Vec3(-1, 0, 0), Vec3(-1, 0, 1), 5, 0.3, 0.6, 1.0, 0));
    CHECK(d.undo());
    d.set_current_frame(2);  // frame 5: from its own mesh, a cache hit, edited with dynamic topology
    d.apply(arc_stroke(BrushType::Clay, Vec3(0.5, 0, 0), Vec3(0, 0.5, 0), 4, 0.1, 0.5, 0.5, 0));
    d.apply(arc_stroke(BrushType::Draw, Vec3(0, 0.5, 0), Vec3(0, 0, 0.5), 4, 0.1, 0.5, 0.5, 0));
  };
  edit(doc);
  const Session edited = doc.session();
  Session replayed_all = edited;
  replay_session(replayed_all);
  check_same_meshes(edited, replayed_all);
  // And the same through a document that replayed everything itself.
  SculptDocument plain(read_session(fx.path));
  edit(plain);
  check_same_meshes(plain.session(), edited);
}
