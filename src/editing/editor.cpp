#include "autosculpt/editing/editor.h"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <nlohmann/json.hpp>

#include "autosculpt/core/error.h"
#include "autosculpt/editing/accept_suggestion.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/mesh/closest_point.h"
#include "autosculpt/mesh/mesh_io.h"
#include "autosculpt/sculpt/animation_export.h"
#include "autosculpt/sculpt/frame_cache.h"
#include "autosculpt/sculpt/replay.h"

namespace autosculpt::editing {

namespace {

bool file_exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

std::string dir_of(const std::string& p) {
  const std::size_t s = p.find_last_of('/');
  return s == std::string::npos ? "." : p.substr(0, s);
}

std::string settings_path(const std::string& session_path) { return session_path + ".viewer.json"; }

double since_ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::string fingerprint(const std::string& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx-%zu", static_cast<unsigned long long>(h), bytes.size());
  return buf;
}

Editor::Editor(EditorOptions options)
    : opt_(std::move(options)), doc_(std::make_unique<SculptDocument>()), settings_detail_(DyntopoOptions().detail) {
  doc_->set_shape_sharing(opt_.share_frame_shapes);
  if (opt_.suggestions) worker_ = std::make_unique<SuggestionWorker>(opt_.compute, opt_.worker_frames);
  last_autosave_ = std::chrono::steady_clock::now();
}

Editor::~Editor() {
  try {
    wait_saves();  // a save in flight is finished, never abandoned
  } catch (...) {
  }
  saver_.reset();
  worker_.reset();
}

void Editor::log(const std::string& s) const {
  if (opt_.log) opt_.log(s);
  else std::cerr << "autosculpt: " << s << "\n";
}

void Editor::require_no_recovery() const {
  if (recovery_) throw Error("recover or discard the unfinished session first");
}

int Editor::current_index() const {
  const int pos = doc_->current_frame();
  return pos < 0 ? -1 : doc_->structure().frames[static_cast<std::size_t>(pos)].index;
}

// ====================================================================== loading and recovery

namespace {
// Without a cache the shown frame's copy chain is replayed: frame by frame
// from its start, each frame's shape stored in blocks shared with the frame
// it copies as soon as the next one is replayed, so the loader never holds
// the whole chain's full meshes at once (the shown frame and the one it
// copies stay full: the document shows them). Only for a plain chain (each
// frame of it copied by the next one alone); false: not done, load() it.
bool share_chain_while_loading(Session& s, int last, FrameLoader& loader,
                               std::vector<std::shared_ptr<const BlockMesh>>& kept) {
  std::vector<int> chain{last};  // last first
  for (;;) {
    const Keyframe& f = s.frames[static_cast<std::size_t>(chain.back())];
    if (f.start.kind != StartShape::Kind::Copy) break;
    const int src = s.find_frame(f.start.copy_of);
    if (src < 0 || src >= chain.back()) return false;  // the loader says what is wrong
    chain.push_back(src);
  }
  std::reverse(chain.begin(), chain.end());
  for (std::size_t k = 0; k < chain.size(); ++k)
    for (std::size_t q = 0; q < s.frames.size(); ++q) {
      const Keyframe& f = s.frames[q];
      if (k + 1 < chain.size() && static_cast<int>(q) != chain[k + 1] && f.start.kind == StartShape::Kind::Copy &&
          f.start.copy_of == s.frames[static_cast<std::size_t>(chain[k])].index)
        return false;  // another frame copies it too: keep the plain load
    }
  for (std::size_t k = 0; k < chain.size(); ++k) {
    loader.load(chain[k]);
    // chain[k - 1] is copied by chain[k] alone, loaded now: keep it in blocks
    // (not what the shown frame copies: the document keeps that one full).
    if (k == 0 || k + 1 == chain.size()) continue;
    const std::size_t q = static_cast<std::size_t>(chain[k - 1]);
    Keyframe& f = s.frames[q];
    const std::shared_ptr<const BlockMesh> like = k >= 2 ? kept[static_cast<std::size_t>(chain[k - 2])] : nullptr;
    if (!f.current_mesh) continue;
    if (!f.operations.empty()) kept[q] = std::make_shared<const BlockMesh>(*f.current_mesh, like.get());
    else if (like) kept[q] = like;  // the very shape of the frame it copies
    else continue;  // from the base without operations: the base itself
    // The document makes the full meshes again from the blocks where needed.
    f.current_mesh.reset();
    f.start_mesh.reset();
    s.frames[static_cast<std::size_t>(chain[k])].start_mesh.reset();
  }
  return true;
}

void release_hits(FrameLoader& loader) {
  for (int pos = 0; pos < loader.frame_count(); ++pos)
    if (loader.from_cache(pos)) loader.release(pos);
}
}  // namespace

void Editor::load(const std::string& session_path) {
  wait_saves();  // the saves in flight write the session open now, with its journal
  session_path_ = session_path;
  recovery_.reset();
  recovery_text_.clear();
  if (!file_exists(session_path_)) throw Error(session_path_, "", "no such session file");
  const std::string bytes = read_file_bytes(session_path_);
  Session s = parse_session(bytes, session_path_, dir_of(session_path_));
  read_settings();
  // Frames from the mesh cache (SESSION.cache/) where it is valid, replayed
  // otherwise; the document then replays none of them again.
  // Only the frame shown first (the last) and the frames its start copies
  // are loaded now: from the mesh cache (SESSION.cache/) where it is valid,
  // replayed otherwise. The others come when shown or needed: from the
  // cache through the document's frame source while they are unchanged, else
  // replayed (by the document, or on the suggestion worker's copy).
  std::vector<bool> replayed;
  std::vector<std::shared_ptr<const BlockMesh>> kept;
  SculptDocument::FrameSource source;
  try {
    ReplayOptions ro;
    ro.sculpt = session_options();
    auto cached = std::make_shared<Session>(s);  // the loader's own copy (its meshes are shared with the document's)
    auto loader = std::make_shared<FrameLoader>(*cached, session_path_, ro);
    if (!s.frames.empty()) {
      const int last = static_cast<int>(s.frames.size()) - 1;
      kept.assign(s.frames.size(), nullptr);
      std::vector<bool> blocks(s.frames.size(), false);  // given to the document as `kept`
      if (opt_.share_frame_shapes && !loader->report().cache_present &&
          share_chain_while_loading(*cached, last, *loader, kept)) {
        for (std::size_t i = 0; i < kept.size(); ++i) blocks[i] = kept[i] != nullptr;
      } else {
        loader->load(last);
      }
      for (int pos = 0; pos <= last; ++pos) {
        replayed.push_back(blocks[static_cast<std::size_t>(pos)] || loader->loaded(pos));
        if (blocks[static_cast<std::size_t>(pos)]) {
          s.frames[static_cast<std::size_t>(pos)].start_mesh.reset();  // read_session's: not the replay
          s.frames[static_cast<std::size_t>(pos)].current_mesh.reset();
        } else if (replayed.back()) {
          s.frames[static_cast<std::size_t>(pos)].start_mesh = cached->frames[static_cast<std::size_t>(pos)].start_mesh;
          s.frames[static_cast<std::size_t>(pos)].current_mesh = cached->frames[static_cast<std::size_t>(pos)].current_mesh;
        }
      }
    }
    const std::string note = loader->report().summary(session_path_);
    if (!note.empty()) log(note);
    if (loader->report().cache_present) {
      auto said = std::make_shared<std::size_t>(loader->report().misses.size());
      const std::string path = session_path_;
      auto say = opt_.log;
      source = [cached, loader, said, path, say](int index, std::shared_ptr<const TriangleMesh>& start,
                                                 std::shared_ptr<const TriangleMesh>& current) {
        const int pos = cached->find_frame(index);
        if (pos < 0) return false;
        try {
          loader->load(pos);
        } catch (const Error&) {
          return false;  // the document replays it and says what is wrong
        }
        const auto& misses = loader->report().misses;
        for (; *said < misses.size(); ++*said) {  // a miss found now: said once
          const std::string m = path + ": frame " + std::to_string(misses[*said].first) +
                                " replayed (mesh cache: " + misses[*said].second + ")";
          if (say) say(m);
          else std::cerr << "autosculpt: " << m << "\n";
        }
        start = cached->frames[static_cast<std::size_t>(pos)].start_mesh;
        current = cached->frames[static_cast<std::size_t>(pos)].current_mesh;
        release_hits(*loader);
        return true;
      };
      // The document keeps what the cache gave (in shared blocks away from
      // the shown frame): the loader need not hold a full copy of it too.
      // (Frames it replayed stay: replaying them again would cost more.)
      release_hits(*loader);
    }
  } catch (const Error&) {
    replayed.clear();  // the document says what is wrong when it replays the frame
    source = nullptr;
  }
  doc_ = std::make_unique<SculptDocument>(std::move(s), session_options(), replayed, kept);
  doc_->set_shape_sharing(opt_.share_frame_shapes);
  doc_->set_frame_source(std::move(source));
  if (doc_->frame_count() > 0) doc_->set_current_frame(doc_->frame_count() - 1);
  ++epoch_;
  base_hash_ = fingerprint(bytes);
  journal_.set_path(journal_path(session_path_));
  journal_.set_base("session", base_hash_);
  last_autosave_ = std::chrono::steady_clock::now();

  // An unfinished session?
  std::optional<JournalContents> j = read_journal(journal_path(session_path_));
  if (!j) return;
  const std::string base_file = base_path(session_path_, j->base);
  bool matches = file_exists(base_file) && fingerprint(read_file_bytes(base_file)) == j->base_hash;
  if (!matches && j->base == "session") {
    // A save in the background replaced the session and was stopped before
    // it restarted the journal: its checkpoint says which records the file holds.
    for (std::size_t k = j->records.size(); k-- > 0;) {
      const JournalRecord& c = j->records[k];
      if (c.type != JournalRecord::Type::Saved || c.saved_hash != base_hash_) continue;
      std::vector<JournalRecord> after(j->records.begin() + std::min<std::ptrdiff_t>(c.saved_records, static_cast<std::ptrdiff_t>(k)),
                                       j->records.end());
      j->records = std::move(after);
      j->base_hash = base_hash_;
      matches = true;
      break;
    }
  }
  j->records.erase(std::remove_if(j->records.begin(), j->records.end(),
                                  [](const JournalRecord& r) { return r.type == JournalRecord::Type::Saved; }),
                   j->records.end());
  if (!matches) {
    recovery_text_ = "The journal " + journal_path(session_path_) + " was written for another version of " +
                     base_file + " (its work was saved already, or the file changed); it cannot be replayed.";
    recovery_ = std::move(j);
    recovery_->records.clear();
    recovery_->base = "stale";
    return;
  }
  int strokes = 0;
  for (const auto& r : j->records) strokes += r.type == JournalRecord::Type::Op;
  recovery_text_ = "An unfinished session: " + std::to_string(j->records.size()) + " journal records (" +
                   std::to_string(strokes) + " operations)" + (j->base != "session" ? " on top of the autosave " + j->base : "") +
                   (j->bad_lines ? "; " + j->problem : std::string()) + ". Recover them?";
  if (j->base == "session" && j->records.empty()) {  // nothing to recover
    journal_.remove("session", base_hash_);
    return;
  }
  recovery_ = std::move(j);
}

void Editor::open_session(const std::string& path) {
  require_no_recovery();
  // Check the file before letting go of the open one (a bad file changes nothing).
  const std::string bytes = read_file_bytes(path);
  parse_session(bytes, path, dir_of(path));
  const bool had_unsaved = unsaved_;
  const std::string previous = session_path_;
  load(path);
  history_.clear();
  forget_clone_and_push();
  suggestions_ = SuggestionSet();
  lifecycle_.ignore();
  selected_.clear();
  autosave_seq_ = 0;
  current_autosave_.clear();
  unsaved_ = false;
  ops_since_autosave_ = 0;
  request_suggestions();
  status_ = "opened " + path +
            (had_unsaved ? " (the unsaved work on " + previous + " stays in its journal: reopen it to recover)" : "");
}

void Editor::recover(bool yes) {
  if (!recovery_) return;
  JournalContents j = std::move(*recovery_);
  recovery_.reset();
  if (!yes || j.base == "stale") {
    if (j.base == "stale") {
      // Keep it aside rather than delete someone's work.
      std::rename(journal_path(session_path_).c_str(), (journal_path(session_path_) + ".stale").c_str());
    } else {
      journal_.remove("session", base_hash_);
      remove_autosaves(session_path_);
    }
    status_ = "journal discarded";
    return;
  }
  if (j.base != "session") {
    const std::string path = base_path(session_path_, j.base);
    const std::string bytes = read_file_bytes(path);
    doc_ = std::make_unique<SculptDocument>(parse_session(bytes, path, dir_of(session_path_)), session_options());
    doc_->set_shape_sharing(opt_.share_frame_shapes);
    if (doc_->frame_count() > 0) doc_->set_current_frame(doc_->frame_count() - 1);
    base_hash_ = fingerprint(bytes);
    current_autosave_ = path;
    autosave_seq_ = std::atoi(j.base.substr(j.base.rfind(".autosave-") + 10).c_str());
  }
  replay_journal(*doc_, j);
  // Appending after a torn or damaged line would lose the new records: cut it off first.
  if (j.bad_lines) {
    repair_journal(journal_.path(), j);
    journal_.set_path(journal_.path());  // count its records again
  }
  // Keep appending to the same journal: it still describes everything since its base.
  journal_.set_base(j.base, j.base_hash);
  unsaved_ = true;
  ops_since_autosave_ = static_cast<int>(j.records.size());  // the next autosave holds them
  ++epoch_;
  int ops = 0;
  for (const auto& r : j.records) ops += r.type == JournalRecord::Type::Op;
  status_ = "recovered " + std::to_string(ops) + " operations";
  log(status_ + " from " + journal_.path());
  if (j.bad_lines) {
    status_ += " (" + j.problem + ")";
    log(journal_.path() + ": " + j.problem);
  }
  request_suggestions();
}

// ====================================================================== saving

SaveJob Editor::snapshot_job(SaveJob::Kind kind, const std::string& target) {
  SaveJob job;
  job.kind = kind;
  job.id = ++save_id_;
  job.target = target;
  job.session_path = session_path_;
  // The snapshot: the operations are copied, the meshes are shared
  // (immutable); a frame not built yet goes without its mesh (the file holds
  // operations; the mesh cache is written for the frames built).
  job.snapshot = std::make_shared<const Session>(doc_->built_frames(&job.shapes));
  job.options = doc_->options();
  job.editor_ops = ops_since_autosave_;
  const double d = job.options.dyntopo.detail;
  if (kind == SaveJob::Kind::Save) {
    const std::string sp = settings_path(target);
    if (!(d == DyntopoOptions().detail && !file_exists(sp))) {  // defaults: no file needed
      nlohmann::json j;
      j["format"] = "autosculpt.viewer-settings";
      j["version"] = 1;
      j["dyntopo_detail"] = d;
      job.settings_path = sp;
      job.settings_json = j.dump(1) + "\n";
    }
  } else if (d != settings_detail_) {  // the autosave cannot hold it: the journal does
    JournalRecord o;
    o.type = JournalRecord::Type::Options;
    o.dyntopo_detail = d;
    job.prefix.push_back(o);
  }
  if (kind == SaveJob::Kind::Autosave || target == session_path_) {
    job.journal = &journal_;
    job.journal_position = journal_.position();
  }
  return job;
}

void Editor::submit_save(SaveJob job) {
  if (!opt_.background_saves) {
    finish_save(run_save_job(job), job.kind == SaveJob::Kind::Save);
    return;
  }
  if (!saver_) saver_ = std::make_unique<SaveWorker>();
  if (job.kind == SaveJob::Kind::Save) status_ = "saving " + job.target + "...";
  saver_->submit(std::move(job));
}

void Editor::finish_save(const SaveOutcome& o, bool throw_on_error) {
  last_save_ = o;
  const bool autosave = o.kind == SaveJob::Kind::Autosave;
  if (!o.ok) {
    status_ = std::string(autosave ? "autosave failed: " : "save failed: ") + o.error +
              "; nothing is lost: the file there is as it was, and the journal " + journal_.path() +
              " keeps every change";
    log(status_);
    if (throw_on_error) throw Error(o.error);
    return;
  }
  if (o.rebased) {
    // The changes the snapshot held are in the file now; those made while it was written stay counted.
    ops_since_autosave_ = std::max(0, ops_since_autosave_ - o.editor_ops);
    if (autosave) {
      current_autosave_ = o.target;
    } else {
      base_hash_ = o.hash;
      current_autosave_.clear();
      settings_detail_ = o.dyntopo_detail;
    }
    unsaved_ = journal_.records() > 0 || journal_.base() != "session";
  } else if (!autosave && o.target == session_path_ && o.note.empty()) {
    settings_detail_ = o.dyntopo_detail;
  }
  if (autosave) {
    status_ = "autosaved";
  } else {
    status_ = "saved " + o.target;
    if (o.kept_records > 0)
      status_ += " (" + std::to_string(o.kept_records) + " changes made while it was written are in the journal)";
  }
  if (!o.note.empty()) {
    status_ += " (" + o.note + ")";
    log(o.target + ": " + o.note);
  }
}

void Editor::poll_saves() {
  if (!saver_) return;
  while (std::optional<SaveOutcome> o = saver_->take()) finish_save(*o, false);
}

void Editor::wait_saves(const std::function<void()>& tick) {
  if (!saver_) return;
  while (!saver_->wait_idle(tick ? 20 : -1)) tick();
  poll_saves();
}

void Editor::save(const std::string& path) {
  const std::string target = path.empty() ? session_path_ : path;
  if (target.empty()) throw Error("save: no file name");
  submit_save(snapshot_job(SaveJob::Kind::Save, target));
}

void Editor::save_as(const std::string& path) {
  if (path.empty()) throw Error("save as: no file name");
  if (path == session_path_) {
    save();
    return;
  }
  require_no_recovery();
  wait_saves();
  SaveJob job = snapshot_job(SaveJob::Kind::Save, path);
  job.journal = nullptr;
  finish_save(run_save_job(job), true);  // throws, changing nothing, when the file cannot be written
  const std::string old = session_path_;
  journal_.remove("session", base_hash_);  // its work is in the new file
  remove_autosaves(old);
  session_path_ = path;
  base_hash_ = last_save_.hash;
  journal_.set_path(journal_path(path));
  journal_.set_base("session", base_hash_);
  current_autosave_.clear();
  autosave_seq_ = 0;
  unsaved_ = false;
  ops_since_autosave_ = 0;
  settings_detail_ = doc_->options().dyntopo.detail;
  status_ = "saved as " + path;
}

void Editor::maybe_autosave(bool force) {
  poll_saves();
  if (ops_since_autosave_ == 0) return;
  if (!force && saves_pending() > 0) return;  // one at a time; the next is due when it is done
  const auto now = std::chrono::steady_clock::now();
  if (!force && (opt_.autosave_seconds <= 0 ||
                 std::chrono::duration<double>(now - last_autosave_).count() < opt_.autosave_seconds))
    return;
  // New file, then the journal on it, then the old file goes (SaveWorker): a
  // crash at any point leaves a journal whose base exists and matches it.
  last_autosave_ = now;
  submit_save(snapshot_job(SaveJob::Kind::Autosave, autosave_path(session_path_, ++autosave_seq_)));
}

void Editor::export_gltf(const std::string& path, double frame_rate) {
  AnimationExportOptions o;
  o.frame_rate = frame_rate;
  write_animation_glb(doc_->session(), path, o);
  doc_->release_full_meshes();  // session() made every frame's full mesh: back to the shared blocks
  status_ = "exported " + path;
}

void Editor::import_mesh(const std::string& path) {
  require_no_recovery();
  TriangleMesh m = read_mesh(path);
  const int index = next_free_index();
  char abs[4096];
  std::string full = path;
  if (!path.empty() && path[0] != '/' && ::getcwd(abs, sizeof abs)) full = std::string(abs) + "/" + path;
  doc_->add_frame_from_mesh(index, m);
  JournalRecord r;
  r.type = JournalRecord::Type::AddFrame;
  r.frame = index;
  r.start = "mesh";
  r.path = full;
  journal_append(r);
  ++epoch_;
  unsaved_ = true;
  request_suggestions();
}

// ====================================================================== engine settings (SESSION.viewer.json)

SculptOptions Editor::session_options() const {
  SculptOptions o;
  o.dyntopo.detail = settings_detail_;
  return o;
}

// SESSION.viewer.json: {"format":"autosculpt.viewer-settings","version":1,"dyntopo_detail":D}.
// A bad file is reported on the status line and the defaults are used: it never stops a session opening.
void Editor::read_settings() {
  settings_detail_ = DyntopoOptions().detail;
  const std::string path = settings_path(session_path_);
  if (!file_exists(path)) return;
  try {
    const nlohmann::json j = nlohmann::json::parse(read_file_bytes(path));
    if (!j.is_object() || j.value("format", std::string()) != "autosculpt.viewer-settings")
      throw Error(path, "format", "not autosculpt.viewer-settings");
    if (!j.contains("version") || j["version"] != 1) throw Error(path, "version", "only version 1 is known");
    if (j.contains("dyntopo_detail")) {
      if (!j["dyntopo_detail"].is_number()) throw Error(path, "dyntopo_detail", "not a number");
      const double d = j["dyntopo_detail"].get<double>();
      if (!(d >= kMinDyntopoDetail && d <= kMaxDyntopoDetail))
        throw Error(path, "dyntopo_detail", "must be in [0.02, 2] (relative to the brush radius)");
      settings_detail_ = d;
    }
  } catch (const std::exception& e) {
    settings_detail_ = DyntopoOptions().detail;
    status_ = std::string("viewer settings ignored (defaults used): ") + e.what();
    log(status_);
  }
}

void Editor::set_dyntopo_detail(double detail) {
  require_no_recovery();
  if (!(detail >= kMinDyntopoDetail && detail <= kMaxDyntopoDetail))
    throw Error("the dynamic-topology detail must be in [0.02, 2] (relative to the brush radius)");
  if (detail == doc_->options().dyntopo.detail) return;
  const SculptOptions before = doc_->options();
  SculptOptions o = before;
  o.dyntopo.detail = detail;
  const auto t0 = std::chrono::steady_clock::now();
  doc_->set_options(o);
  JournalRecord r;
  r.type = JournalRecord::Type::Options;
  r.dyntopo_detail = detail;
  try {
    journal_append(r);
  } catch (...) {
    doc_->set_options(before);
    throw;
  }
  history_.clear();  // every frame was rebuilt: their undo histories are gone
  ++epoch_;
  unsaved_ = true;
  clear_suggestions();
  char buf[128];
  std::snprintf(buf, sizeof buf, "dynamic-topology detail %.3f x radius (frames rebuilt in %.0f ms; undo history cleared)",
                detail, since_ms(t0));
  status_ = buf;
  request_suggestions();
}

// ====================================================================== document changes

void Editor::journal_append(const JournalRecord& r) {
  require_no_recovery();
  journal_.append(r);
  ++ops_since_autosave_;
}

void Editor::journal_applied_op(int frame_index, const Operation& op) {
  JournalRecord r;
  r.type = JournalRecord::Type::Op;
  r.frame = frame_index;
  r.op = op;
  try {
    journal_append(r);
  } catch (...) {
    doc_->undo();  // not on disk: not in the document either, so nothing diverges
    throw;
  }
}

void Editor::record_steps(int index, int n) {
  if (group_ < 0) throw Error("editor: a document step outside an undo group");  // a bug of ours
  history_.add_steps(group_, index, n);
}

void Editor::begin_group(std::string label) {
  if (group_depth_++ > 0) return;
  group_ = history_.open(current_index(), std::move(label));
  group_failed_ = false;
}

void Editor::end_group() {
  if (group_depth_ == 0) throw Error("end_group without begin_group");
  if (--group_depth_ > 0) return;
  const UndoHistory::Id id = group_;
  group_ = -1;
  // A group cut short by an error keeps what it did (undoable) but leaves redo alone.
  history_.close(id, !group_failed_);
  bound_history();
}

void Editor::bound_history() {
  history_notice_.clear();
  const std::size_t n = doc_->drop_oldest_history(opt_.undo_memory_bytes);
  if (n == 0) return;
  history_dropped_ += n;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "undo history over its %.0f MB bound: the oldest %zu step(s) dropped (%zu so far this session)",
                static_cast<double>(opt_.undo_memory_bytes) / (1 << 20), n, history_dropped_);
  history_notice_ = buf;
  log(history_notice_);
}

void Editor::commit(std::vector<Operation> ops) {
  require_no_recovery();
  if (ops.empty() || doc_->current_frame() < 0) return;
  const int index = current_index();
  const auto t0 = std::chrono::steady_clock::now();
  begin_group();
  try {
    for (Operation& op : ops) {
      const std::vector<StrokeId> ids = doc_->apply(op);  // throws before changing anything
      if (!ids.empty()) std::visit([&](auto& o) { o.id = ids.front(); }, op);
      journal_applied_op(index, op);
      record_steps(index, 1);
    }
  } catch (...) {
    group_failed_ = true;
    end_group();
    throw;
  }
  end_group();
  unsaved_ = true;
  timing_.last_commit_ms = since_ms(t0);
  if (!history_notice_.empty()) status_ = history_notice_;
  request_suggestions();
}

void Editor::commit_stroke(Stroke stroke) {
  if (stroke.samples.size() < 2) return;
  for (Sample& s : stroke.samples) s.pressure = std::clamp(s.pressure, 0.0, 1.0);
  std::vector<Operation> ops{stroke};
  for (uint8_t m = 1; m < 8; ++m)  // every combination of the mirror planes
    if (tools.symmetry && (m & tools.symmetry) == m) ops.push_back(mirrored_stroke(stroke, m));
  commit(std::move(ops));
  status_ = std::string("stroke (") + std::string(to_string(stroke.brush)) + ", " +
            std::to_string(stroke.samples.size()) + " samples)";
  if (!history_notice_.empty()) status_ += "; " + history_notice_;
}

void Editor::undo() {
  if (recovery_ || doc_->current_frame() < 0) return;
  const int index = current_index();
  const UndoHistory::Id id = history_.undo_candidate(index);
  if (id >= 0) {
    undo_group(id);
    return;
  }
  // No step of ours (the document's own history, e.g. replayed from a journal): one document step.
  JournalRecord r{JournalRecord::Type::Undo, index, std::nullopt, {}, -1, {}};
  r.undo_ops = static_cast<int>(doc_->undo_size());
  if (!doc_->undo()) return;
  journal_append(r);
  history_.record_undone_steps(index, 1);
  unsaved_ = true;
  status_ = "undo";
  request_suggestions();
}

void Editor::redo() {
  if (recovery_ || doc_->current_frame() < 0) return;
  const UndoHistory::Id id = history_.redo_candidate(current_index());
  if (id >= 0) redo_group(id);  // only what this editor undid (never a preview segment)
}

void Editor::undo_group(UndoHistory::Id id) {
  UndoGroup& g = history_.group(id);
  if (!g.added_frames.empty()) {  // frames added together: removed together, their steps with them
    std::vector<Keyframe> removed = doc_->remove_frames(g.added_frames);  // throws (changing nothing) when a frame copies one
    JournalRecord r;
    r.type = JournalRecord::Type::RemoveFrames;
    r.frame = g.home;
    r.frames = g.added_frames;
    try {
      journal_append(r);
    } catch (...) {
      doc_->insert_frames(std::move(removed));  // not on disk: not in the document either
      throw;
    }
    g.removed = std::move(removed);
    history_.forget_frames(g.added_frames);
    history_.mark_undone(id);
    const int home = doc_->structure().find_frame(g.home);
    if (home >= 0) doc_->set_current_frame(home);
    ++epoch_;  // frame positions shifted
    unsaved_ = true;
    clear_suggestions();
    status_ = "undo: removed " + std::to_string(g.added_frames.size()) + " interpolated frames";
    request_suggestions();
    return;
  }
  // Only when the group is the newest step on every frame it touched (and they all still exist).
  int blocking = history_.blocking_frame(id, true);
  for (int fi : g.frames())
    if (blocking < 0 && doc_->structure().find_frame(fi) < 0) blocking = fi;
  if (blocking >= 0) {
    status_ = "undo: the push also changed frame " + std::to_string(blocking) +
              ", which has other changes since; undo them there first";
    return;
  }
  const int home = doc_->current_frame();
  int done_total = 0;
  for (auto it = g.steps.rbegin(); it != g.steps.rend(); ++it) {
    auto& [fi, steps] = *it;
    if (steps == 0) continue;
    doc_->set_current_frame(doc_->structure().find_frame(fi));
    int done = 0;
    for (; done < steps; ++done) {
      JournalRecord r{JournalRecord::Type::Undo, fi, std::nullopt, {}, -1, {}};
      r.undo_ops = static_cast<int>(doc_->undo_size());
      if (!doc_->undo()) break;
      journal_append(r);
    }
    steps = done;
    done_total += done;
  }
  doc_->set_current_frame(home);
  history_.mark_undone(id);
  if (done_total == 0 && g.label.empty()) return;
  unsaved_ = true;
  status_ = g.label.empty() ? "undo" : "undo (" + g.label + ")";
  request_suggestions();
}

void Editor::redo_group(UndoHistory::Id id) {
  UndoGroup& g = history_.group(id);
  if (!g.added_frames.empty()) {
    for (const Keyframe& f : g.removed)
      if (f.start.kind == StartShape::Kind::Mesh)
        throw Error("redo: frame " + std::to_string(f.index) + " starts from a mesh; the journal cannot record it");
    std::vector<Keyframe> frames = g.removed;
    doc_->insert_frames(std::move(frames));
    // Journalled as they were made: each frame added, then its operations.
    try {
      for (const Keyframe& f : g.removed) {
        JournalRecord a;
        a.type = JournalRecord::Type::AddFrame;
        a.frame = f.index;
        a.start = f.start.kind == StartShape::Kind::Base ? "base" : "copy";
        a.copy_of = f.start.kind == StartShape::Kind::Copy ? f.start.copy_of : -1;
        journal_append(a);
        for (const Operation& op : f.operations) {
          JournalRecord o;
          o.type = JournalRecord::Type::Op;
          o.frame = f.index;
          o.op = op;
          journal_append(o);
        }
      }
    } catch (...) {
      doc_->remove_frames(g.added_frames);  // the journal may hold part of them: recovery restores that part
      throw;
    }
    g.removed.clear();
    history_.mark_redone(id);
    const int home = doc_->structure().find_frame(g.home);
    if (home >= 0) doc_->set_current_frame(home);
    ++epoch_;
    unsaved_ = true;
    clear_suggestions();
    status_ = "redo: restored " + std::to_string(g.added_frames.size()) + " interpolated frames";
    request_suggestions();
    return;
  }
  int blocking = history_.blocking_frame(id, false);
  for (int fi : g.frames())
    if (blocking < 0 && doc_->structure().find_frame(fi) < 0) blocking = fi;
  if (blocking >= 0) {
    status_ = "redo: the push also changed frame " + std::to_string(blocking) +
              ", which has other changes since; redo them there first";
    return;
  }
  const int home = doc_->current_frame();
  int done_total = 0;
  for (auto& [fi, steps] : g.steps) {
    if (steps == 0) continue;
    doc_->set_current_frame(doc_->structure().find_frame(fi));
    int done = 0;
    for (; done < steps && doc_->redo(); ++done)
      journal_append(JournalRecord{JournalRecord::Type::Redo, fi, std::nullopt, {}, -1, {}});
    steps = done;
    done_total += done;
  }
  doc_->set_current_frame(home);
  history_.mark_redone(id);
  if (done_total == 0 && g.label.empty()) return;
  unsaved_ = true;
  status_ = g.label.empty() ? "redo" : "redo (" + g.label + ")";
  request_suggestions();
}

void Editor::go_to_frame(int timeline_index) {
  const int pos = doc_->structure().find_frame(timeline_index);
  if (pos < 0) throw Error("no frame with timeline index " + std::to_string(timeline_index));
  if (pos == doc_->current_frame()) return;
  doc_->set_current_frame(pos);
  clear_suggestions();
  request_suggestions();
}

void Editor::show_frame(int pos) {
  if (pos == doc_->current_frame()) return;
  doc_->set_current_frame(pos);
  clear_suggestions();
}

int Editor::next_free_index() const {
  const auto& f = doc_->structure().frames;
  return f.empty() ? 0 : f.back().index + 4;
}

void Editor::add_frame(const std::string& start, int index, int source_index) {
  require_no_recovery();
  JournalRecord r;
  r.type = JournalRecord::Type::AddFrame;
  r.frame = index;
  r.start = start;
  if (start == "base") {
    doc_->add_frame_from_base(index);
  } else if (start == "copy" || start == "manipulation") {
    if (source_index < 0) {
      if (doc_->current_frame() < 0) throw Error("add_frame copy: no frame to copy");
      source_index = current_index();
    }
    doc_->add_frame_copy(index, source_index);
    r.copy_of = source_index;
  } else {
    throw Error("add_frame " + start + ": the start is base, copy or manipulation");
  }
  r.start = start == "base" ? "base" : "copy";  // the hint's manipulations are journalled as operations
  journal_append(r);
  if (group_ >= 0) history_.add_frame(group_, index);
  if (start == "manipulation") {
    doc_->set_current_frame(doc_->structure().find_frame(index));
    manipulation_pending_ = index;
  }
  ++epoch_;  // frame positions shifted
  unsaved_ = true;
  clear_suggestions();
  status_ = "added frame " + std::to_string(index);
  request_suggestions();
}

bool Editor::apply_preview(const Stroke& segment) {
  try {
    const auto t0 = std::chrono::steady_clock::now();
    doc_->apply(segment);
    timing_.last_preview_ms = since_ms(t0);
    return true;
  } catch (const Error&) {
    return false;  // a segment the engine refuses changes nothing; the whole stroke decides on release
  }
}

void Editor::cancel_preview(int steps) {
  if (steps <= 0) return;
  for (int i = 0; i < steps; ++i) doc_->undo();
  // The document's redo list now holds the preview segments: never redo them.
  if (doc_->current_frame() >= 0) history_.clear_redo(current_index());
}

Box3 Editor::shape_box() const {
  if (doc_->current_frame() < 0) return Box3(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  return doc_->mesh().bounds();
}

double Editor::world_radius() const { return tools.radius * std::max(shape_box().diagonal().norm(), 1e-300); }

Stroke Editor::stroke_through(const std::vector<Vec3>& points) const {
  if (doc_->current_frame() < 0) throw Error("stroke world: no frame");
  const SurfaceQuery q(doc_->mesh().to_triangle_mesh());
  Stroke st;
  st.brush = tools.brush;
  st.mode = default_mode(st.brush);
  st.radius = world_radius();
  st.strength = tools.strength;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const SurfacePoint sp = q.closest(points[i]);
    Sample s;
    const bool on_surface = st.mode == StrokeMode::Surface || i == 0;
    s.p = on_surface ? sp.point : points[i];
    s.n = sp.normal;
    s.radius = st.radius;
    s.pressure = 1.0;
    st.samples.push_back(s);
  }
  return st;
}

// ====================================================================== suggestions

void Editor::clear_suggestions() {
  suggestions_ = SuggestionSet();
  lifecycle_.ignore();
}

void Editor::set_autocomplete(std::optional<SuggestionTool> tool) {
  tools.autocomplete = tool;
  clear_suggestions();
  request_suggestions();
}

bool Editor::suggestions_busy() const { return worker_ && worker_->busy(); }

void Editor::enable_suggestions(bool on) {
  if (on && !worker_) worker_ = std::make_unique<SuggestionWorker>(opt_.compute, opt_.worker_frames);
  if (!on) worker_.reset();
}

void Editor::request_suggestions() {
  const long generation = lifecycle_.request();
  if (worker_ && manipulation_pending_) {
    SuggestionRequest r;
    r.session = std::make_shared<const Session>(doc_->built_frames(&r.shapes));
    r.sculpt = doc_->options();
    r.session_path = session_path_;
    r.frame_pos = doc_->structure().find_frame(*manipulation_pending_);
    r.tool = SuggestionTool::ManipulationHint;
    r.generation = generation;
    worker_->request(std::move(r));
    suggestion_status_ = "computing the manipulation hint...";
    return;
  }
  manipulation_pending_.reset();
  if (!worker_ || !tools.autocomplete || doc_->current_frame() < 0) {
    clear_suggestions();
    suggestion_status_ = tools.autocomplete ? "" : "autocomplete off";
    return;
  }
  SuggestionRequest r;
  r.session = std::make_shared<const Session>(doc_->built_frames(&r.shapes));
  r.sculpt = doc_->options();
  r.session_path = session_path_;
  r.frame_pos = doc_->current_frame();
  r.tool = *tools.autocomplete;
  r.method = opt_.method;
  r.inbetweens = tools.inbetweens;
  r.generation = generation;
  if (r.tool == SuggestionTool::Clone) {
    r.clone_source = clone_gesture_at(clone.source);
    r.clone_target = r.clone_source ? clone_gesture_at(clone.target) : std::nullopt;
    r.clone = clone.options;
  }
  if (r.tool == SuggestionTool::Propagation && push.push) {
    r.push = true;
    for (int index : push.frames) r.push_to.push_back(doc_->structure().find_frame(index));
    r.push_within = push.within;
    if (push.last > 0) {
      const auto own = doc_->structure().frames[static_cast<std::size_t>(r.frame_pos)].strokes();
      for (std::size_t i = own.size() > static_cast<std::size_t>(push.last) ? own.size() - push.last : 0; i < own.size(); ++i)
        r.push_strokes.push_back(own[i]->id);
    }
  }
  worker_->request(std::move(r));
  suggestion_status_ = "computing...";
}

void Editor::poll_suggestions() {
  if (!worker_) return;
  std::optional<SuggestionResult> r = worker_->take();
  if (!r || !lifecycle_.deliver(r->generation)) return;  // stale: the document changed since
  if (manipulation_pending_) {
    const int index = *manipulation_pending_;
    manipulation_pending_.reset();
    lifecycle_.accept_all();  // the hint of a frame added "from the manipulation hint" is applied as it comes
    const Suggestion* s = r->suggestions.active();
    if (!s || s->manipulations.empty()) {
      status_ = "added frame " + std::to_string(index) + " as a copy (" +
                (r->error.empty() ? std::string("no manipulation hint") : r->error) + ")";
      request_suggestions();
    } else {
      const Suggestion hint = *s;
      try {
        accept_indices(hint, {}, true);  // journals each manipulation; asks for the next suggestion
      } catch (const std::exception& e) {
        status_ = std::string("manipulation hint not applied: ") + e.what();
        return;
      }
      status_ = "added frame " + std::to_string(index) + " from the manipulation hint (" +
                std::to_string(hint.manipulations.size()) + " manipulations)";
    }
    return;
  }
  suggestions_ = std::move(r->suggestions);
  interpolation_ = std::move(r->interpolation);
  interpolation_generation_ = r->generation;
  timing_.last_suggestion_ms = r->elapsed_ms;
  selected_.assign(suggestions_.active() ? suggestions_.active()->strokes.size() : 0, false);
  clone_marked_ = std::move(r->clone_marked);
  push_ = std::move(r->push);
  push_generation_ = r->generation;
  char buf[160];
  if (!r->error.empty()) suggestion_status_ = r->error;
  else if (interpolation_) {
    const auto& f = doc_->structure().frames;
    std::snprintf(buf, sizeof buf, "%zu in-betweens of frames %d and %d ready (%s workflow, %.0f ms): A adds them",
                  interpolation_->frames.size(), f[static_cast<std::size_t>(interpolation_->pos_a)].index,
                  f[static_cast<std::size_t>(interpolation_->pos_b)].index,
                  std::string(to_string(interpolation_->method)).c_str(), r->elapsed_ms);
    suggestion_status_ = buf;
  } else if (suggestions_.empty()) suggestion_status_ = "no suggestion";
  else {
    std::snprintf(buf, sizeof buf, "%zu hinted strokes, %zu manipulations, alternative %zu of %zu (%.0f ms)",
                  suggestions_.active()->strokes.size(), suggestions_.active()->manipulations.size(),
                  suggestions_.current + 1, suggestions_.alternatives.size(), r->elapsed_ms);
    suggestion_status_ = buf;
  }
  if (r->error.empty() && !r->summary.empty()) suggestion_status_ = r->summary;
}

void Editor::wait_suggestions(const std::function<void()>& tick) {
  if (!worker_) return;
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    if (!worker_->busy()) {
      poll_suggestions();
      if (!worker_->busy()) break;
    }
    worker_->wait_idle(50);
    if (tick) tick();  // a host keeps drawing while waiting: the UI never freezes
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(120))
      throw Error("wait_hints: the suggestion worker did not finish in 120 s");
  }
  poll_suggestions();
}

void Editor::hover_selection(const Stroke& selection) {
  const Suggestion* s = suggestions_.active();
  if (!s) return;
  selected_.assign(s->strokes.size(), false);
  for (std::size_t i : select_by_stroke(*s, selection)) selected_[i] = true;
}

void Editor::accept_indices(const Suggestion& s, const std::vector<std::size_t>& indices, bool with_manipulations) {
  require_no_recovery();
  const int index = doc_->structure().frames[static_cast<std::size_t>(s.frame)].index;
  int steps = 0;
  begin_group();
  try {
    accept_suggestion(*doc_, s, indices, with_manipulations, [&](const Operation& op) {
      journal_applied_op(index, op);
      record_steps(index, 1);
      ++steps;
    });
  } catch (...) {
    group_failed_ = true;
    end_group();
    throw;
  }
  end_group();
  if (steps) unsaved_ = true;
  request_suggestions();
}

void Editor::accept_all() {
  if (interpolation_ && interpolation_generation_ == lifecycle_.generation()) {
    if (lifecycle_.can_accept()) lifecycle_.accept_all();
    accept_interpolation();
    return;
  }
  if (!push_.empty() && tools.autocomplete == SuggestionTool::Propagation && push.push) {
    if (push_generation_ == lifecycle_.generation()) {
      if (lifecycle_.can_accept()) lifecycle_.accept_all();
      accept_push();
    } else {
      status_ = "edit propagation: the push is being recomputed for the last change; A again when it is shown";
    }
    return;
  }
  const Suggestion* s = suggestions_.active();
  if (!s || s->frame != doc_->current_frame()) return;
  if (!lifecycle_.can_accept()) {
    status_ = "the suggestion is being recomputed for the last change; accept it again when it is shown";
    return;
  }
  lifecycle_.accept_all();
  const Suggestion copy = *s;
  suggestions_ = SuggestionSet();
  if (copy.tool == SuggestionTool::Clone) clone.target.reset();  // accepted: the next target gesture clones again
  accept_indices(copy, all_strokes(copy), true);
  status_ = "accepted " + std::to_string(copy.strokes.size()) + " hinted strokes";
  if (copy.tool == SuggestionTool::Clone) status_ += " (cloned); drag another target gesture to clone again, Escape clears";
}

void Editor::accept_selected(const Stroke& selection) {
  const Suggestion* s = suggestions_.active();
  if (!s || s->frame != doc_->current_frame()) return;
  const std::vector<std::size_t> picked = select_by_stroke(*s, selection);
  if (picked.empty()) return;
  if (!lifecycle_.can_accept()) {
    status_ = "the suggestion is being recomputed for the last change; accept it again when it is shown";
    return;
  }
  lifecycle_.accept_part();
  const Suggestion copy = *s;
  suggestions_ = SuggestionSet();
  if (copy.tool == SuggestionTool::Clone) clone.target.reset();
  push_.clear();  // a part of the within-frame push accepted: the rest is recomputed
  accept_indices(copy, picked, false);
  status_ = "accepted " + std::to_string(picked.size()) + " of " + std::to_string(copy.strokes.size()) +
            " hinted strokes";
}

void Editor::next_alternative(bool forward) {
  if (forward) suggestions_.next();
  else suggestions_.previous();
  selected_.assign(suggestions_.active() ? suggestions_.active()->strokes.size() : 0, false);
  if (suggestions_.active())
    suggestion_status_ = "alternative " + std::to_string(suggestions_.current % suggestions_.alternatives.size() + 1) +
                         " of " + std::to_string(suggestions_.alternatives.size());
}

// ====================================================================== interpolation

const InterpolationSuggestion* Editor::inbetweens() const {
  return interpolation_ && interpolation_generation_ == lifecycle_.generation() ? &*interpolation_ : nullptr;
}

int Editor::inbetween_count() const {
  const InterpolationSuggestion* in = inbetweens();
  if (!in) return 0;
  const int pos = doc_->current_frame();
  if (pos != in->pos_a && pos != in->pos_b) return 0;
  return static_cast<int>(in->frames.size());
}

int Editor::inbetween_index(int k) const {
  if (k < 0 || k >= inbetween_count()) return -1;
  const auto& f = doc_->structure().frames;
  const int ia = f[static_cast<std::size_t>(interpolation_->pos_a)].index;
  const int ib = f[static_cast<std::size_t>(interpolation_->pos_b)].index;
  const int n = static_cast<int>(interpolation_->frames.size());
  return ia + static_cast<int>(std::lround(static_cast<double>(k + 1) * (ib - ia) / (n + 1)));
}

void Editor::accept_interpolation() {
  const InterpolationSuggestion in = std::move(*interpolation_);
  interpolation_.reset();
  const Keyframe& a = doc_->structure().frames[static_cast<std::size_t>(in.pos_a)];
  const int ia = a.index, ib = doc_->structure().frames[static_cast<std::size_t>(in.pos_b)].index;
  // The in-betweens replay on A's shape (workflow) or on A's start (deformation).
  std::string start = "copy";
  int source = ia;
  if (in.method == InterpolationMethod::Deformation) {
    if (a.start.kind == StartShape::Kind::Base) start = "base";
    else if (a.start.kind == StartShape::Kind::Copy) source = a.start.copy_of;
    else throw Error("interpolation: frame " + std::to_string(ia) +
                     " starts from an imported mesh; the viewer adds in-betweens only on base or copied starts");
  }
  const int n = static_cast<int>(in.frames.size());
  {
    // One undo step for the whole group, on the frame they were made from.
    doc_->set_current_frame(in.pos_a);
    Group group(*this);
    for (int k = 0; k < n; ++k) {
      const int index = ia + static_cast<int>(std::lround(static_cast<double>(k + 1) * (ib - ia) / (n + 1)));
      add_frame(start, index, start == "copy" ? source : -1);
      Suggestion one;  // one operation at a time: the replay's order mixes strokes and manipulations
      one.tool = SuggestionTool::Interpolation;
      one.frame = doc_->structure().find_frame(index);
      for (const Operation& op : in.frames[static_cast<std::size_t>(k)].operations) {
        one.strokes.clear();
        one.manipulations.clear();
        if (const auto* st = std::get_if<Stroke>(&op)) one.strokes.push_back({*st, {SuggestionTool::Interpolation, in.pos_a, {}}, 1.0});
        else one.manipulations.push_back({std::get<Manipulation>(op), {SuggestionTool::Interpolation, in.pos_a, {}}, 1.0});
        accept_indices(one, one.strokes.empty() ? std::vector<std::size_t>{} : std::vector<std::size_t>{0}, true);
      }
    }
  }
  go_to_frame(ia);
  status_ = "added " + std::to_string(n) + " interpolated frames between " + std::to_string(ia) + " and " +
            std::to_string(ib);
}

// ====================================================================== workflow clone and edit propagation push

std::optional<CloneGesture> Editor::clone_gesture_at(const std::optional<CloneGesture>& g) const {
  if (!g) return std::nullopt;
  CloneGesture out = *g;
  out.frame = doc_->structure().find_frame(g->frame);  // timeline index -> position
  if (out.frame < 0) return std::nullopt;
  return out;
}

void Editor::forget_clone_and_push() {  // another session: its frames are not the ones the gestures were drawn on
  clone.source.reset();
  clone.target.reset();
  clone_marked_.clear();
  push_.clear();
  push.frames.clear();
}

void Editor::clear_clone_gestures() {
  clone.source.reset();
  clone.target.reset();
  clone_marked_.clear();
  clear_suggestions();
  status_ = "workflow clone: gestures cleared";
  request_suggestions();
}

void Editor::set_clone_gesture(bool source, const std::vector<Sample>& samples, double radius) {
  const int pos = doc_->current_frame();
  if (pos < 0) {
    status_ = "workflow clone: no frame to draw the gesture on";
    return;
  }
  double length = 0;
  for (std::size_t i = 1; i < samples.size(); ++i) length += (samples[i].p - samples[i - 1].p).norm();
  if (samples.size() < 2 || !(length > 0.5 * radius)) {
    status_ = "workflow clone: the gesture is too short (drag along the surface, at least half a brush radius)";
    return;
  }
  CloneGesture g;
  g.frame = current_index();
  for (const Sample& s : samples) {
    g.points.push_back(s.p);
    g.normals.push_back(s.n);
  }
  g.radius = radius;
  if (!source && !clone_gesture_at(clone.source)) source = true;  // nothing to clone yet: this is the source
  if (source) {
    clone.source = std::move(g);
    clone.target.reset();
    clone_marked_.clear();
    status_ = "workflow clone: source gesture set on frame " + std::to_string(clone.source->frame);
  } else {
    clone.target = std::move(g);
    status_ = "workflow clone: target gesture set on frame " + std::to_string(clone.target->frame);
  }
  clear_suggestions();
  request_suggestions();
}

void Editor::set_clone_gesture_through(bool source, const std::vector<Vec3>& points) {
  if (doc_->current_frame() < 0) throw Error("gesture world: no frame");
  const SurfaceQuery q(doc_->mesh().to_triangle_mesh());
  const double radius = world_radius();
  std::vector<Sample> samples;
  for (const Vec3& p : points) {
    const SurfacePoint sp = q.closest(p);
    if ((sp.point - p).norm() > 5 * radius) {
      status_ = "workflow clone: the gesture is off the surface (a point lies " + std::to_string((sp.point - p).norm()) +
                " from it, more than 5 brush radii); not set";
      return;
    }
    Sample s;
    s.p = sp.point;
    s.n = sp.normal;
    s.radius = radius;
    samples.push_back(s);
  }
  set_clone_gesture(source, samples, radius);
}

std::vector<std::pair<int, std::size_t>> Editor::pushed_counts() const {
  std::vector<std::pair<int, std::size_t>> out;
  if (push_generation_ != lifecycle_.generation()) return out;
  for (const Suggestion& s : push_)
    if (s.frame >= 0 && s.frame < doc_->frame_count())
      out.emplace_back(doc_->structure().frames[static_cast<std::size_t>(s.frame)].index, s.strokes.size());
  return out;
}

void Editor::accept_push() {
  require_no_recovery();
  const std::vector<Suggestion> pushed = std::move(push_);
  push_.clear();
  suggestions_ = SuggestionSet();
  const int home = doc_->current_frame();
  std::size_t strokes = 0;
  // One undo group: it sits on every frame that got strokes and on the frame
  // pushed from, so undo on any of them takes the whole push back.
  begin_group();
  auto close = [&] {
    doc_->set_current_frame(home);
    if (group_ >= 0 && group_depth_ == 1)
      history_.group(group_).label = "the push to " + std::to_string(history_.group(group_).steps.size()) + " frames";
    end_group();
    unsaved_ = true;
  };
  try {
    for (const Suggestion& s : pushed) {
      const int index = doc_->structure().frames[static_cast<std::size_t>(s.frame)].index;
      if (group_ >= 0) history_.add_steps(group_, index, 0);  // the frame belongs to the group even if nothing lands
      accept_suggestion(*doc_, s, all_strokes(s), false, [&](const Operation& op) {
        journal_applied_op(index, op);
        record_steps(index, 1);
      });
      strokes += s.strokes.size();
    }
  } catch (...) {
    close();
    request_suggestions();
    throw;
  }
  close();
  status_ = "pushed " + std::to_string(strokes) + " strokes to " + std::to_string(pushed.size()) +
            " frame(s) (one undo step)";
  request_suggestions();
}

}  // namespace autosculpt::editing
