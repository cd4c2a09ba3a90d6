// Soak test of the viewer's crash safety: a scripted session of N operations
// over up to 20 keyframes (strokes, accepted hints as groups of strokes,
// manipulations, undo, redo, new frames from the base and as copies,
// removed frames), written as the viewer writes it (every operation applied
// through replay_journal and appended to SESSION.journal, fsync'd, before the
// next; an autosave every 40 operations: a new SESSION.autosave-N.json, the
// journal restarted on it, the old one removed) by a child process that the
// parent kills with SIGKILL at random points. After each kill the parent
// recovers the way the viewer does (the journal's base file, then its
// records; a torn last record dropped and cut off) and checks the document
// equals a clean replay of exactly the operations the child had finished (or
// one more: the one whose fsync had returned when the kill came), then starts
// a new child that goes on from there, as a user reopening with --recover
// would. At the end the child saves the session; the file must equal a clean
// replay of its operations.
//
// What is not exercised: the viewer's App itself (it needs a window); this
// drives the same Journal, replay_journal, repair_journal and SculptDocument,
// and repeats App's autosave order of writes.
//
//   viewer_soak DIR [--ops N] [--kills K] [--seed S] [--frames F]
// Exit 0 when every recovery matched, 1 otherwise (with the first mismatch).
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <thread>

#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/io/mesh_cache_file.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/sculpt/sculpt_document.h"
#include "autosculpt/editing/journal.h"

using namespace autosculpt;
using namespace autosculpt::editing;
namespace fs = std::filesystem;

namespace {

struct Config {
  std::string dir;
  int ops = 2000, kills = 20, frames = 20;
  unsigned seed = 1;
};

std::string session_path(const Config& c) { return c.dir + "/soak.autosculpt.json"; }

std::string fingerprint(const std::string& bytes) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%016llx-%zu", static_cast<unsigned long long>(hash64(bytes.data(), bytes.size())),
                bytes.size());
  return buf;
}

// A stroke across the sphere around direction `d` (the shapes stay near the unit sphere).
Stroke stroke_at(std::mt19937& rng, const Vec3& d, StrokeOrigin origin) {
  static const BrushType brushes[] = {BrushType::Draw, BrushType::Clay, BrushType::Inflate, BrushType::Smooth,
                                      BrushType::Crease, BrushType::Flatten, BrushType::Drag};
  std::uniform_real_distribution<double> u(-1, 1), u01(0, 1);
  Stroke s;
  s.brush = brushes[rng() % 7];
  s.mode = default_mode(s.brush);
  s.radius = 0.15 + 0.1 * u01(rng);
  s.strength = 0.3 + 0.4 * u01(rng);
  s.origin = origin;
  const Vec3 a = d.normalized();
  const Vec3 step = Vec3(u(rng), u(rng), u(rng)).cross(a).normalized() * 0.05;
  for (int j = 0; j < 6; ++j) {
    Sample p;
    if (s.mode == StrokeMode::Freeform) {
      p.p = a * (1.0 + 0.04 * j);
      p.n = a;
    } else {
      p.n = (a + j * step).normalized();
      p.p = p.n;
    }
    p.radius = s.radius;
    p.pressure = 0.5 + 0.5 * u01(rng);
    s.samples.push_back(p);
  }
  return s;
}

// The records of script step `i` for the document as it is before the step:
// deterministic in (seed, i, document). A step is one or more records.
std::vector<JournalRecord> step_records(const Config& c, int i, const SculptDocument& doc) {
  std::mt19937 rng(c.seed * 1000003u + static_cast<unsigned>(i));
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<JournalRecord> out;
  const Session& s = doc.session();
  auto add_frame = [&](bool copy) {
    JournalRecord r;
    r.type = JournalRecord::Type::AddFrame;
    r.frame = s.frames.empty() ? 0 : s.frames.back().index + 1 + static_cast<int>(rng() % 3);
    r.start = copy && !s.frames.empty() ? "copy" : "base";
    if (r.start == "copy") r.copy_of = s.frames[rng() % s.frames.size()].index;
    out.push_back(r);
  };
  if (s.frames.empty()) {
    add_frame(false);
    return out;
  }
  const int pos = static_cast<int>(rng() % s.frames.size());
  const int frame = s.frames[static_cast<std::size_t>(pos)].index;
  const int roll = static_cast<int>(rng() % 100);
  auto op = [&](Operation o) {
    JournalRecord r;
    r.type = JournalRecord::Type::Op;
    r.frame = frame;
    r.op = std::move(o);
    out.push_back(r);
  };
  // The journal replays undo/redo on the frame it names: ask the document about that frame.
  SculptDocument& d = const_cast<SculptDocument&>(doc);
  const int was = d.current_frame();
  d.set_current_frame(pos);
  const bool can_undo = d.can_undo(), can_redo = d.can_redo();
  const int undo_ops = static_cast<int>(d.undo_size());
  d.set_current_frame(was);
  if (roll < 8 && static_cast<int>(s.frames.size()) < c.frames) {
    add_frame(roll < 6);
  } else if (roll < 10 && s.frames.size() > 2) {
    // Remove the last frame (nothing copies it): as undoing added in-betweens.
    JournalRecord r;
    r.type = JournalRecord::Type::RemoveFrames;
    r.frame = s.frames.back().index;
    r.frames = {s.frames.back().index};
    bool copied = false;
    for (const Keyframe& f : s.frames) copied |= f.start.kind == StartShape::Kind::Copy && f.start.copy_of == r.frame;
    if (!copied) out.push_back(r);
    else op(stroke_at(rng, Vec3(u(rng), u(rng), u(rng)), StrokeOrigin::Manual));
  } else if (roll < 18 && can_undo) {
    JournalRecord r{JournalRecord::Type::Undo, frame, std::nullopt, {}, -1, {}};
    r.undo_ops = undo_ops;  // as App::undo records it
    out.push_back(r);
  } else if (roll < 22 && can_redo) {
    out.push_back(JournalRecord{JournalRecord::Type::Redo, frame, std::nullopt, {}, -1, {}});
  } else if (roll < 27) {
    Manipulation m;
    m.op = static_cast<ManipulationOp>(rng() % 3);
    m.translation = 0.05 * Vec3(u(rng), u(rng), u(rng));
    m.axis = Vec3(u(rng), u(rng), u(rng)).normalized();
    m.angle = 0.2 * u(rng);
    m.factor = Vec3::Constant(1.0 + 0.05 * u(rng));
    op(m);
  } else if (roll < 35) {
    // Accepting hints (all or part): a few strokes of origin hint, one record each, as accept() does.
    const Vec3 d0(u(rng), u(rng), u(rng));
    const int n = 1 + static_cast<int>(rng() % 3);
    for (int k = 0; k < n; ++k) op(stroke_at(rng, d0 + 0.2 * k * Vec3(u(rng), u(rng), u(rng)), StrokeOrigin::Hint));
  } else {
    op(stroke_at(rng, Vec3(u(rng), u(rng), u(rng)), StrokeOrigin::Manual));
  }
  if (out.empty()) op(stroke_at(rng, Vec3(u(rng), u(rng), u(rng)), StrokeOrigin::Manual));
  return out;
}

void apply_records(SculptDocument& doc, const std::vector<JournalRecord>& rs) {
  replay_journal(doc, JournalContents{"session", "", rs, 0, {}});
}

// The empty session every run starts from: a small inline base, so a soak is quick.
void write_start(const Config& c) {
  fs::remove_all(c.dir);
  fs::create_directories(c.dir);
  Session s;
  s.base.kind = MeshRef::Kind::Inline;
  s.base.mesh = std::make_shared<const TriangleMesh>(make_icosphere(3));
  write_session(s, session_path(c));
}

// What the viewer does at start: the journal's base file, then its records.
SculptDocument recover(const Config& c, std::string* note = nullptr) {
  const std::string path = session_path(c);
  std::optional<JournalContents> j = read_journal(journal_path(path));
  std::string base = path;
  if (j && j->base != "session") base = base_path(path, j->base);
  const std::string bytes = read_file_bytes(base);
  SculptDocument doc(parse_session(bytes, base, c.dir));
  if (j) {
    if (fingerprint(bytes) != j->base_hash)
      throw Error(journal_path(path), "", "its base " + base + " does not match (stale journal)");
    replay_journal(doc, *j);
    if (j->bad_lines) {
      repair_journal(journal_path(path), *j);
      if (note) *note = j->problem;
    }
  }
  return doc;
}

bool same_document(const SculptDocument& a, const SculptDocument& b, std::string* why) {
  if (!sessions_equal(a.session(), b.session(), why)) return false;
  for (int p = 0; p < a.frame_count(); ++p)
    if (*a.session().frames[static_cast<std::size_t>(p)].current_mesh != *b.session().frames[static_cast<std::size_t>(p)].current_mesh) {
      *why = "frame position " + std::to_string(p) + ": the meshes differ";
      return false;
    }
  return true;
}

// The whole run's records, made once by a document that is never killed, and
// the records after which an autosave comes (every 40 steps). The children
// write exactly these, whatever history their recovered document has.
struct Script {
  std::vector<JournalRecord> records;
  std::vector<bool> autosave_after;
};

Script make_script(const Config& c, SculptDocument doc) {
  Script s;
  for (int i = 0; i < c.ops; ++i) {
    for (const JournalRecord& r : step_records(c, i, doc)) {
      apply_records(doc, {r});
      s.records.push_back(r);
      s.autosave_after.push_back(false);
    }
    if ((i + 1) % 40 == 0) s.autosave_after.back() = true;
  }
  return s;
}

// The child: recover, then the records from `from` on, each acknowledged on
// `ack` (the running count of records) after its fsync.
[[noreturn]] void child(const Config& c, const Script& script, long from, int ack) {
  try {
    const std::string path = session_path(c);
    SculptDocument doc = recover(c);
    Journal journal(journal_path(path));
    {
      std::optional<JournalContents> j = read_journal(journal_path(path));
      if (j) journal.set_base(j->base, j->base_hash);
      else journal.set_base("session", fingerprint(read_file_bytes(path)));
    }
    int autosave = 0;
    for (const auto& e : fs::directory_iterator(c.dir)) {
      const std::string n = e.path().filename().string();
      const std::size_t at = n.find(".autosave-");
      if (at != std::string::npos && n.size() > 5 && n.compare(n.size() - 5, 5, ".json") == 0)
        autosave = std::max(autosave, std::atoi(n.c_str() + at + 10));
    }
    for (long i = from; i < static_cast<long>(script.records.size()); ++i) {
      apply_records(doc, {script.records[static_cast<std::size_t>(i)]});
      journal.append(script.records[static_cast<std::size_t>(i)]);
      const long count = i + 1;
      if (::write(ack, &count, sizeof count) != sizeof count) std::_Exit(3);
      if (script.autosave_after[static_cast<std::size_t>(i)]) {  // App::maybe_autosave's order
        const std::string bytes = serialize_session(doc.session());
        const std::string next = autosave_path(path, autosave + 1);
        write_file_atomically(next, bytes);
        journal.restart(fs::path(next).filename().string(), fingerprint(bytes));
        if (autosave > 0) std::remove(autosave_path(path, autosave).c_str());
        ++autosave;
      }
    }
    // Save: the session, then the journal and autosaves go.
    write_session(doc.session(), path);
    journal.remove("session", fingerprint(read_file_bytes(path)));
    for (int n = 1; n <= autosave; ++n) std::remove(autosave_path(path, n).c_str());
    std::_Exit(0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "viewer_soak child: %s\n", e.what());
    std::_Exit(2);
  }
}

// The reference: a document the same records are applied to, without
// journal, autosave or kill, one record at a time.
struct Reference {
  const Script& script;
  SculptDocument doc;
  long records = 0;
  bool advance() {  // one record; false when the script is done
    if (records >= static_cast<long>(script.records.size())) return false;
    apply_records(doc, {script.records[static_cast<std::size_t>(records)]});
    ++records;
    return true;
  }
};

int run(const Config& c) {
  write_start(c);
  std::mt19937 rng(c.seed);
  auto start = [&] { return SculptDocument(parse_session(read_file_bytes(session_path(c)), "start", c.dir)); };
  const Script script = make_script(c, start());
  Reference ref{script, start()};
  int kills = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const long expected_records = static_cast<long>(script.records.size());
  for (;;) {
    int fds[2];
    if (::pipe(fds) != 0) return 1;
    const long from = ref.records;
    const pid_t pid = ::fork();
    if (pid < 0) return 1;
    if (pid == 0) {
      ::close(fds[0]);
      child(c, script, from, fds[1]);
    }
    ::close(fds[1]);
    const bool kill_this = kills < c.kills;
    const long left = std::max(2L, expected_records - from);
    const long target = from + 1 + static_cast<long>(rng() % static_cast<unsigned long>(std::max(2L, 2 * left / (c.kills - kills + 1))));
    long last = from, got;
    while (::read(fds[0], &got, sizeof got) == sizeof got) {
      last = got;
      if (kill_this && last >= target) {
        // A random moment inside the next record or autosave.
        std::this_thread::sleep_for(std::chrono::microseconds(rng() % 6000));
        ::kill(pid, SIGKILL);
        break;
      }
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    while (::read(fds[0], &got, sizeof got) == sizeof got) last = got;  // written before the kill
    ::close(fds[0]);
    const bool killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
    if (!killed && !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      std::fprintf(stderr, "viewer_soak: the child failed (status %d)\n", status);
      return 1;
    }
    if (!killed) break;
    ++kills;
    std::string note, why;
    SculptDocument recovered = recover(c, &note);
    while (ref.records < last) ref.advance();
    bool ok = same_document(recovered, ref.doc, &why);
    if (!ok && ref.advance()) ok = same_document(recovered, ref.doc, &why);  // the record in flight was on disk
    if (!ok) {
      std::fprintf(stderr,
                   "viewer_soak: kill %d after %ld acknowledged records: the recovered document is not the replay: %s\n",
                   kills, last, why.c_str());
      return 1;
    }
    std::printf("kill %2d: after %5ld of %zu acknowledged records, recovered %5ld%s\n", kills, last,
                script.records.size(), ref.records, note.empty() ? "" : (" (" + note + ")").c_str());
    std::fflush(stdout);
  }
  // The final file: a clean replay of its operations equals the document of every record.
  while (ref.advance()) {
  }
  if (fs::exists(journal_path(session_path(c)))) {
    std::fprintf(stderr, "viewer_soak: the journal is still there after the save\n");
    return 1;
  }
  Session saved = read_session(session_path(c));
  SculptDocument clean(saved);
  std::string why;
  if (!same_document(clean, ref.doc, &why)) {
    std::fprintf(stderr, "viewer_soak: the saved file does not replay to the document: %s\n", why.c_str());
    return 1;
  }
  std::size_t ops = 0;
  for (const Keyframe& f : saved.frames) ops += f.operations.size();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("viewer_soak: %d steps (%ld records), %d kills, 0 lost; saved %zu frames, %zu operations, "
              "equal to a clean replay (%.0f s)\n",
              c.ops, ref.records, kills, saved.frames.size(), ops, secs);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: viewer_soak DIR [--ops N] [--kills K] [--seed S] [--frames F]\n");
    return 2;
  }
  Config c;
  c.dir = argv[1];
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const int v = std::atoi(argv[i + 1]);
    if (k == "--ops") c.ops = v;
    else if (k == "--kills") c.kills = v;
    else if (k == "--seed") c.seed = static_cast<unsigned>(v);
    else if (k == "--frames") c.frames = v;
    else {
      std::fprintf(stderr, "viewer_soak: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  if (c.ops < 1 || c.kills < 0 || c.frames < 1) {
    std::fprintf(stderr, "viewer_soak: --ops and --frames must be >= 1, --kills >= 0\n");
    return 2;
  }
  try {
    return run(c);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "viewer_soak: %s\n", e.what());
    return 1;
  }
}
