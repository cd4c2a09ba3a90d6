#include "app.h"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <thread>

#include "gl.h"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#ifdef AUTOSCULPT_VIEWER_XI2
// From glfw3native.h, which would also pull in Xrandr's headers: the X11
// Window (an XID) of a GLFW window.
extern "C" unsigned long glfwGetX11Window(GLFWwindow* window);
#endif
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <nlohmann/json.hpp>

#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/mesh/closest_point.h"
#include "autosculpt/mesh/mesh_io.h"
#include "autosculpt/sculpt/animation_export.h"
#include "autosculpt/sculpt/frame_cache.h"
#include "autosculpt/sculpt/replay.h"
#include "suggestion_actions.h"
#include "ui_panels.h"

namespace autosculpt::viewer {

namespace {

bool file_exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

std::string dir_of(const std::string& p) {
  const std::size_t s = p.find_last_of('/');
  return s == std::string::npos ? "." : p.substr(0, s);
}

// Deletes every SESSION.autosave-N.json next to the session, and the temporary
// files of interrupted autosave and journal writes (after a save or a discard
// none is needed; a kill during an autosave can leave them behind).
void remove_autosaves(const std::string& session_path) {
  const std::string dir = dir_of(session_path);
  const std::size_t slash = session_path.find_last_of('/');
  const std::string base = slash == std::string::npos ? session_path : session_path.substr(slash + 1);
  const std::string autosave = base + ".autosave-", journal_tmp = base + ".journal.tmp-";
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  std::vector<std::string> doomed;
  while (dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.compare(0, autosave.size(), autosave) == 0 || name.compare(0, journal_tmp.size(), journal_tmp) == 0)
      doomed.push_back(dir + "/" + name);
  }
  ::closedir(d);
  for (const std::string& p : doomed) std::remove(p.c_str());
}

App* app_of(GLFWwindow* w) { return static_cast<App*>(glfwGetWindowUserPointer(w)); }

bool imgui_wants_mouse() { return ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureMouse; }
bool imgui_wants_keyboard() { return ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureKeyboard; }

double cursor_scale(GLFWwindow* w) {
  int ww = 0, wh = 0, fw = 0, fh = 0;
  glfwGetWindowSize(w, &ww, &wh);
  glfwGetFramebufferSize(w, &fw, &fh);
  return ww > 0 ? static_cast<double>(fw) / ww : 1.0;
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

bool parse_key_name(const std::string& name, int& key, int& mods) {
  mods = 0;
  std::string rest = name;
  for (;;) {
    const std::size_t plus = rest.find('+');
    if (plus == std::string::npos || plus + 1 == rest.size()) break;
    const std::string m = rest.substr(0, plus);
    if (m == "ctrl") mods |= GLFW_MOD_CONTROL;
    else if (m == "shift") mods |= GLFW_MOD_SHIFT;
    else if (m == "alt") mods |= GLFW_MOD_ALT;
    else return false;
    rest = rest.substr(plus + 1);
  }
  if (rest.size() == 1 && rest[0] >= 'a' && rest[0] <= 'z') { key = GLFW_KEY_A + (rest[0] - 'a'); return true; }
  if (rest.size() == 1 && rest[0] >= 'A' && rest[0] <= 'Z') { key = GLFW_KEY_A + (rest[0] - 'A'); return true; }
  if (rest.size() == 1 && rest[0] >= '0' && rest[0] <= '9') { key = GLFW_KEY_0 + (rest[0] - '0'); return true; }
  static const std::pair<const char*, int> named[] = {
      {"tab", GLFW_KEY_TAB}, {"space", GLFW_KEY_SPACE}, {"left", GLFW_KEY_LEFT}, {"right", GLFW_KEY_RIGHT},
      {"up", GLFW_KEY_UP}, {"down", GLFW_KEY_DOWN}, {"home", GLFW_KEY_HOME}, {"escape", GLFW_KEY_ESCAPE},
      {"delete", GLFW_KEY_DELETE}};
  for (const auto& [n, k] : named)
    if (rest == n) { key = k; return true; }
  return false;
}

App::App(ViewerOptions options) : opt_(std::move(options)) {}

App::~App() {
  worker_.reset();
  shutdown_window();
}

// ====================================================================== loading and recovery

void App::load() {
  session_path_ = opt_.session;
  if (!file_exists(session_path_)) throw Error(session_path_, "", "no such session file");
  const std::string bytes = read_file_bytes(session_path_);
  Session s = parse_session(bytes, session_path_, dir_of(session_path_));
  read_settings();
  // Frames from the mesh cache (SESSION.cache/) where it is valid, replayed
  // otherwise; the document then replays none of them again.
  std::vector<bool> replayed;
  try {
    ReplayOptions ro;
    ro.sculpt = session_options();
    FrameLoader loader(s, session_path_, ro);
    loader.load_all();
    replayed.assign(s.frames.size(), true);
    const std::string note = loader.report().summary(session_path_);
    if (!note.empty()) std::cerr << "autosculpt-viewer: " << note << "\n";
  } catch (const Error&) {
    replayed.clear();  // the document says what is wrong when it replays the frame
  }
  doc_ = std::make_unique<SculptDocument>(std::move(s), session_options(), replayed);
  if (doc_->frame_count() > 0) doc_->set_current_frame(doc_->frame_count() - 1);
  base_hash_ = fingerprint(bytes);
  journal_.set_path(journal_path(session_path_));
  journal_.set_base("session", base_hash_);

  // An unfinished session?
  std::optional<JournalContents> j = read_journal(journal_path(session_path_));
  if (!j) return;
  const std::string base_file = base_path(session_path_, j->base);
  if (!file_exists(base_file) || fingerprint(read_file_bytes(base_file)) != j->base_hash) {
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

void App::open_session(const std::string& path) {
  if (recovery_) throw Error("recover or discard the unfinished session first");
  if (gesture_.kind != PointerGesture::Kind::None) finish_gesture(gesture_.lx, gesture_.ly);
  // Check the file before letting go of the open one (a bad file changes nothing).
  const std::string bytes = read_file_bytes(path);
  parse_session(bytes, path, dir_of(path));
  const bool had_unsaved = unsaved_;
  const std::string previous = session_path_;
  opt_.session = path;
  load();
  buffers_.clear();
  ++epoch_;
  undo_groups_.clear();
  redo_groups_.clear();
  forget_clone_and_push();
  suggestions_ = SuggestionSet();
  selected_.clear();
  autosave_seq_ = 0;
  current_autosave_.clear();
  unsaved_ = false;
  ops_since_autosave_ = 0;
  frame_selected();
  request_suggestions();
  status_ = "opened " + path +
            (had_unsaved ? " (the unsaved work on " + previous + " stays in its journal: reopen it to recover)" : "");
}

void App::recover(bool yes) {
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
    if (doc_->frame_count() > 0) doc_->set_current_frame(doc_->frame_count() - 1);
    base_hash_ = fingerprint(bytes);
    current_autosave_ = path;
    autosave_seq_ = std::atoi(j.base.substr(j.base.rfind(".autosave-") + 10).c_str());
  }
  replay_journal(*doc_, j);
  // Appending after a torn or damaged line would lose the new records: cut it off first.
  if (j.bad_lines) repair_journal(journal_.path(), j);
  // Keep appending to the same journal: it still describes everything since its base.
  journal_.set_base(j.base, j.base_hash);
  unsaved_ = true;
  ++epoch_;
  int ops = 0;
  for (const auto& r : j.records) ops += r.type == JournalRecord::Type::Op;
  status_ = "recovered " + std::to_string(ops) + " operations";
  std::cerr << "autosculpt-viewer: " << status_ << " from " << journal_.path() << "\n";
  if (j.bad_lines) {
    status_ += " (" + j.problem + ")";
    std::cerr << "autosculpt-viewer: " << journal_.path() << ": " << j.problem << "\n";
  }
  frame_selected();
  request_suggestions();
}

// ====================================================================== document changes

void App::journal_applied_op(int frame_index, const Operation& op) {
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

void App::journal_append(const JournalRecord& r) {
  if (recovery_) throw Error("recover or discard the unfinished session first");
  journal_.append(r);
  ++ops_since_autosave_;
}

void App::commit(std::vector<Operation> ops) {
  if (recovery_) throw Error("recover or discard the unfinished session first");
  if (ops.empty() || doc_->current_frame() < 0) return;
  const int pos = doc_->current_frame();
  const int index = doc_->session().frames[static_cast<std::size_t>(pos)].index;
  const auto t0 = std::chrono::steady_clock::now();
  int steps = 0;
  try {
    for (Operation& op : ops) {
      const std::vector<StrokeId> ids = doc_->apply(op);  // throws before changing anything
      if (!ids.empty()) std::visit([&](auto& o) { o.id = ids.front(); }, op);
      journal_applied_op(index, op);
      ++steps;
    }
  } catch (...) {
    if (steps) undo_groups_[index].push_back(steps);
    throw;
  }
  undo_groups_[index].push_back(steps);
  redo_groups_[index].clear();
  unsaved_ = true;
  last_commit_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  request_suggestions();
}

void App::undo() {
  if (recovery_ || doc_->current_frame() < 0) return;
  const int index = doc_->session().frames[static_cast<std::size_t>(doc_->current_frame())].index;
  auto& g = undo_groups_[index];
  if (!g.empty() && g.back() < 0) {  // frames added together: removed together
    const int group = -g.back() - 1;
    undo_frame_group(group);  // throws (changing nothing) when a frame copies one of them
    undo_groups_[index].pop_back();
    redo_groups_[index].push_back(-(group + 1));
    return;
  }
  if (g.empty()) {
    // An in-between with no edits of its own: Ctrl+Z there undoes the group it was added with.
    for (std::size_t k = frame_groups_.size(); k-- > 0;) {
      FrameGroup& fg = frame_groups_[k];
      if (!fg.removed.empty() || std::find(fg.indices.begin(), fg.indices.end(), index) == fg.indices.end()) continue;
      const int marker = -static_cast<int>(k + 1);
      auto& anchor_undo = undo_groups_[fg.anchor];
      const auto it = std::find(anchor_undo.begin(), anchor_undo.end(), marker);
      if (it == anchor_undo.end()) break;  // not undoable as a group any more
      undo_frame_group(static_cast<int>(k));
      undo_groups_[fg.anchor].erase(std::find(undo_groups_[fg.anchor].begin(), undo_groups_[fg.anchor].end(), marker));
      redo_groups_[fg.anchor].push_back(marker);
      return;
    }
  }
  if (!g.empty() && g.back() >= kMultiFrameGroup) {
    undo_redo_multi(index, true);
    return;
  }
  const int n = g.empty() ? 1 : g.back();
  int done = 0;
  for (int i = 0; i < n; ++i) {
    JournalRecord r{JournalRecord::Type::Undo, index, std::nullopt, {}, -1, {}};
    r.undo_ops = static_cast<int>(doc_->undo_size());
    if (!doc_->undo()) break;
    journal_append(r);
    ++done;
  }
  if (!g.empty()) g.pop_back();
  if (done) {
    redo_groups_[index].push_back(done);
    unsaved_ = true;
    status_ = "undo";
    request_suggestions();
  }
}

void App::redo() {
  if (recovery_ || doc_->current_frame() < 0) return;
  const int index = doc_->session().frames[static_cast<std::size_t>(doc_->current_frame())].index;
  auto& g = redo_groups_[index];
  if (g.empty()) return;  // only what this viewer undid (never a preview segment)
  if (g.back() < 0) {
    const int group = -g.back() - 1;
    redo_frame_group(group);
    redo_groups_[index].pop_back();
    undo_groups_[index].push_back(-(group + 1));
    return;
  }
  if (g.back() >= kMultiFrameGroup) {
    undo_redo_multi(index, false);
    return;
  }
  const int n = g.back();
  int done = 0;
  for (int i = 0; i < n && doc_->redo(); ++i) {
    journal_append(JournalRecord{JournalRecord::Type::Redo, index, std::nullopt, {}, -1, {}});
    ++done;
  }
  if (!g.empty()) g.pop_back();
  if (done) {
    undo_groups_[index].push_back(done);
    unsaved_ = true;
    status_ = "redo";
    request_suggestions();
  }
}

void App::go_to_frame(int timeline_index) {
  const int pos = doc_->session().find_frame(timeline_index);
  if (pos < 0) throw Error("no frame with timeline index " + std::to_string(timeline_index));
  if (pos == doc_->current_frame()) return;
  doc_->set_current_frame(pos);
  suggestions_ = SuggestionSet();
  request_suggestions();
}

int App::next_free_index() const {
  const auto& f = doc_->session().frames;
  return f.empty() ? 0 : f.back().index + 4;
}

void App::add_frame(const std::string& start, int index, int source_index) {
  if (recovery_) throw Error("recover or discard the unfinished session first");
  JournalRecord r;
  r.type = JournalRecord::Type::AddFrame;
  r.frame = index;
  r.start = start;
  if (start == "base") {
    doc_->add_frame_from_base(index);
  } else if (start == "copy" || start == "manipulation") {
    if (source_index < 0) {
      const int pos = doc_->current_frame();
      if (pos < 0) throw Error("add_frame copy: no frame to copy");
      source_index = doc_->session().frames[static_cast<std::size_t>(pos)].index;
    }
    doc_->add_frame_copy(index, source_index);
    r.copy_of = source_index;
  } else {
    throw Error("add_frame " + start + ": the start is base, copy or manipulation");
  }
  r.start = start == "base" ? "base" : "copy";  // the hint's manipulations are journalled as operations
  journal_append(r);
  if (start == "manipulation") {
    doc_->set_current_frame(doc_->session().find_frame(index));
    manipulation_pending_ = index;
  }
  ++epoch_;  // frame positions shifted
  unsaved_ = true;
  suggestions_ = SuggestionSet();
  status_ = "added frame " + std::to_string(index);
  request_suggestions();
}

void App::import_mesh(const std::string& path) {
  if (recovery_) throw Error("recover or discard the unfinished session first");
  TriangleMesh m = read_mesh(path);
  const int index = next_free_index();
  char abs[4096];
  std::string full = path;
  if (path[0] != '/' && ::getcwd(abs, sizeof abs)) full = std::string(abs) + "/" + path;
  doc_->add_frame_from_mesh(index, m);
  JournalRecord r;
  r.type = JournalRecord::Type::AddFrame;
  r.frame = index;
  r.start = "mesh";
  r.path = full;
  journal_append(r);
  ++epoch_;
  unsaved_ = true;
  frame_selected();
  request_suggestions();
}

void App::save(const std::string& path) {
  const std::string target = path.empty() ? session_path_ : path;
  const std::string bytes = serialize_session(doc_->session());
  write_file_atomically(target, bytes);
  write_settings(target);
  // The frames' meshes to SESSION.cache/ (only the changed ones are written).
  // A failure loses nothing: the session is saved, the next load replays.
  std::string cache_note;
  try {
    write_frame_cache(doc_->session(), target, doc_->options());
  } catch (const Error& e) {
    cache_note = std::string(" (the mesh cache was not written: ") + e.what() + ")";
    std::cerr << "autosculpt-viewer: mesh cache not written: " << e.what() << "\n";
  }
  if (target == session_path_) {
    base_hash_ = fingerprint(bytes);
    journal_.remove("session", base_hash_);
    remove_autosaves(session_path_);
    current_autosave_.clear();
    unsaved_ = false;
    ops_since_autosave_ = 0;
  }
  status_ = "saved " + target + cache_note;
}

void App::save_as(const std::string& path) {
  if (path.empty()) throw Error("save as: no file name");
  if (path == session_path_) {
    save();
    return;
  }
  if (recovery_) throw Error("recover or discard the unfinished session first");
  save(path);  // throws, changing nothing, when the file cannot be written
  const std::string old = session_path_;
  journal_.remove("session", base_hash_);  // its work is in the new file
  remove_autosaves(old);
  session_path_ = opt_.session = path;
  base_hash_ = fingerprint(read_file_bytes(path));
  journal_.set_path(journal_path(path));
  journal_.set_base("session", base_hash_);
  current_autosave_.clear();
  autosave_seq_ = 0;
  unsaved_ = false;
  ops_since_autosave_ = 0;
  settings_detail_ = doc_->options().dyntopo.detail;
  if (window_) glfwSetWindowTitle(window_, ("autosculpt viewer - " + session_path_).c_str());
  status_ = "saved as " + path;
}

void App::maybe_autosave(bool force) {
  if (ops_since_autosave_ == 0) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && (opt_.autosave_seconds <= 0 ||
                 std::chrono::duration<double>(now - last_autosave_).count() < opt_.autosave_seconds))
    return;
  // New file, then the journal on it, then the old file goes: a crash at any
  // point leaves a journal whose base exists and matches it.
  const std::string bytes = serialize_session(doc_->session());
  const std::string path = autosave_path(session_path_, ++autosave_seq_);
  write_file_atomically(path, bytes);
  journal_.restart(path.substr(path.find_last_of('/') + 1), fingerprint(bytes));
  if (doc_->options().dyntopo.detail != settings_detail_) {  // the autosave cannot hold it: the journal does
    JournalRecord o;
    o.type = JournalRecord::Type::Options;
    o.dyntopo_detail = doc_->options().dyntopo.detail;
    journal_.append(o);
  }
  if (!current_autosave_.empty()) std::remove(current_autosave_.c_str());
  current_autosave_ = path;
  last_autosave_ = now;
  ops_since_autosave_ = 0;
  status_ = "autosaved";
}

// ====================================================================== viewer settings

namespace {
std::string settings_path(const std::string& session_path) { return session_path + ".viewer.json"; }
}  // namespace

SculptOptions App::session_options() const {
  SculptOptions o;
  o.dyntopo.detail = settings_detail_;
  return o;
}

// SESSION.viewer.json: {"format":"autosculpt.viewer-settings","version":1,"dyntopo_detail":D}.
// A bad file is reported on the status line and the defaults are used: it never stops a session opening.
void App::read_settings() {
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
    std::cerr << "autosculpt-viewer: " << status_ << "\n";
  }
}

void App::write_settings(const std::string& session_path) {
  const double d = doc_->options().dyntopo.detail;
  const std::string path = settings_path(session_path);
  if (d == DyntopoOptions().detail && !file_exists(path)) return;  // defaults: no file needed
  nlohmann::json j;
  j["format"] = "autosculpt.viewer-settings";
  j["version"] = 1;
  j["dyntopo_detail"] = d;
  write_file_atomically(path, j.dump(1) + "\n");
  if (session_path == session_path_) settings_detail_ = d;
}

void App::set_dyntopo_detail(double detail) {
  if (recovery_) throw Error("recover or discard the unfinished session first");
  if (!(detail >= kMinDyntopoDetail && detail <= kMaxDyntopoDetail))
    throw Error("the dynamic-topology detail must be in [0.02, 2] (relative to the brush radius)");
  if (detail == doc_->options().dyntopo.detail) return;
  if (gesture_.kind != PointerGesture::Kind::None) finish_gesture(gesture_.lx, gesture_.ly);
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
  // Every frame was rebuilt: their undo histories are gone.
  undo_groups_.clear();
  redo_groups_.clear();
  frame_groups_.clear();
  ++epoch_;
  unsaved_ = true;
  suggestions_ = SuggestionSet();
  char buf[128];
  std::snprintf(buf, sizeof buf, "dynamic-topology detail %.3f x radius (frames rebuilt in %.0f ms; undo history cleared)",
                detail, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  status_ = buf;
  request_suggestions();
}

void App::export_gltf(const std::string& path) {
  AnimationExportOptions o;
  o.frame_rate = timeline.fps;
  write_animation_glb(doc_->session(), path, o);
  status_ = "exported " + path;
}

// ====================================================================== suggestions

void App::set_autocomplete(std::optional<SuggestionTool> tool) {
  tools.autocomplete = tool;
  suggestions_ = SuggestionSet();
  request_suggestions();
}

void App::request_suggestions() {
  ++generation_;
  if (worker_ && manipulation_pending_) {
    SuggestionRequest r;
    r.session = std::make_shared<const Session>(doc_->session());
    r.frame_pos = doc_->session().find_frame(*manipulation_pending_);
    r.tool = SuggestionTool::ManipulationHint;
    r.generation = generation_;
    worker_->request(std::move(r));
    suggestion_status_ = "computing the manipulation hint...";
    return;
  }
  manipulation_pending_.reset();
  if (!worker_ || !tools.autocomplete || doc_->current_frame() < 0) {
    suggestions_ = SuggestionSet();
    suggestion_status_ = tools.autocomplete ? "" : "autocomplete off";
    return;
  }
  SuggestionRequest r;
  r.session = std::make_shared<const Session>(doc_->session());
  r.frame_pos = doc_->current_frame();
  r.tool = *tools.autocomplete;
  r.method = opt_.method;
  r.inbetweens = timeline.inbetweens;
  r.generation = generation_;
  if (r.tool == SuggestionTool::Clone) {
    r.clone_source = clone_gesture_at(clone.source);
    r.clone_target = r.clone_source ? clone_gesture_at(clone.target) : std::nullopt;
    r.clone = clone.options;
  }
  if (r.tool == SuggestionTool::Propagation && push.push) {
    r.push = true;
    for (int index : push.frames) r.push_to.push_back(doc_->session().find_frame(index));
    r.push_within = push.within;
    if (push.last > 0) {
      const auto own = doc_->session().frames[static_cast<std::size_t>(r.frame_pos)].strokes();
      for (std::size_t i = own.size() > static_cast<std::size_t>(push.last) ? own.size() - push.last : 0; i < own.size(); ++i)
        r.push_strokes.push_back(own[i]->id);
    }
  }
  worker_->request(std::move(r));
  suggestion_status_ = "computing...";
}

void App::poll_suggestions() {
  if (!worker_) return;
  std::optional<SuggestionResult> r = worker_->take();
  if (!r || r->generation != generation_) return;  // stale: the document changed since
  if (manipulation_pending_) {
    const int index = *manipulation_pending_;
    manipulation_pending_.reset();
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
  last_suggestion_ms_ = r->elapsed_ms;
  selected_.assign(suggestions_.active() ? suggestions_.active()->strokes.size() : 0, false);
  clone_marked_ = std::move(r->clone_marked);
  push_ = std::move(r->push);
  push_generation_ = r->generation;
  char buf[160];
  if (!r->error.empty()) suggestion_status_ = r->error;
  else if (interpolation_) {
    const auto& f = doc_->session().frames;
    std::snprintf(buf, sizeof buf, "%zu in-betweens of frames %d and %d ready (%s workflow, %.0f ms): A adds them",
                  interpolation_->frames.size(), f[static_cast<std::size_t>(interpolation_->pos_a)].index,
                  f[static_cast<std::size_t>(interpolation_->pos_b)].index,
                  std::string(to_string(interpolation_->method)).c_str(), r->elapsed_ms);
    suggestion_status_ = buf;
  } else if (suggestions_.empty()) suggestion_status_ = "no suggestion";
  else {
    std::snprintf(buf, sizeof buf, "%zu hinted strokes, %zu manipulations, alternative %zu of %zu (%.0f ms)",
                  suggestions_.active()->strokes.size(), suggestions_.active()->manipulations.size(),
                  suggestions_.current + 1, suggestions_.alternatives.size(),
                  r->elapsed_ms);
    suggestion_status_ = buf;
  }
  if (r->error.empty() && !r->summary.empty()) suggestion_status_ = r->summary;
}

void App::wait_hints() {
  if (!worker_) return;
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    if (!worker_->busy()) {
      poll_suggestions();
      if (!worker_->busy()) break;
    }
    worker_->wait_idle(50);
    draw_frame(true);  // keep rendering while waiting: the UI never freezes
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(120))
      throw Error("wait_hints: the suggestion worker did not finish in 120 s");
  }
  poll_suggestions();
}

void App::accept_interpolation() {
  const InterpolationSuggestion in = std::move(*interpolation_);
  interpolation_.reset();
  const Keyframe& a = doc_->session().frames[static_cast<std::size_t>(in.pos_a)];
  const int ia = a.index, ib = doc_->session().frames[static_cast<std::size_t>(in.pos_b)].index;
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
  for (int k = 0; k < n; ++k) {
    const int index = ia + static_cast<int>(std::lround(static_cast<double>(k + 1) * (ib - ia) / (n + 1)));
    add_frame(start, index, start == "copy" ? source : -1);
    Suggestion one;  // one operation at a time: the replay's order mixes strokes and manipulations
    one.tool = SuggestionTool::Interpolation;
    one.frame = doc_->session().find_frame(index);
    for (const Operation& op : in.frames[static_cast<std::size_t>(k)].operations) {
      one.strokes.clear();
      one.manipulations.clear();
      if (const auto* st = std::get_if<Stroke>(&op)) one.strokes.push_back({*st, {SuggestionTool::Interpolation, in.pos_a, {}}, 1.0});
      else one.manipulations.push_back({std::get<Manipulation>(op), {SuggestionTool::Interpolation, in.pos_a, {}}, 1.0});
      accept_indices(one, one.strokes.empty() ? std::vector<std::size_t>{} : std::vector<std::size_t>{0}, true);
    }
  }
 // One undo step for the whole group, on the frame they were made from.
  FrameGroup group;
  group.anchor = ia;
  for (int k = 0; k < n; ++k) {
    const int index = ia + static_cast<int>(std::lround(static_cast<double>(k + 1) * (ib - ia) / (n + 1)));
    group.indices.push_back(index);
    undo_groups_.erase(index);
    redo_groups_.erase(index);
  }
  if (n > 0) {
    frame_groups_.push_back(std::move(group));
    undo_groups_[ia].push_back(-static_cast<int>(frame_groups_.size()));
    redo_groups_[ia].clear();
  }
  go_to_frame(ia);
  status_ = "added " + std::to_string(n) + " interpolated frames between " + std::to_string(ia) + " and " +
            std::to_string(ib);
}

void App::undo_frame_group(int group) {
  FrameGroup& g = frame_groups_[static_cast<std::size_t>(group)];
  std::vector<Keyframe> removed = doc_->remove_frames(g.indices);
  JournalRecord r;
  r.type = JournalRecord::Type::RemoveFrames;
  r.frame = g.anchor;
  r.frames = g.indices;
  try {
    journal_append(r);
  } catch (...) {
    doc_->insert_frames(std::move(removed));  // not on disk: not in the document either
    throw;
  }
  g.removed = std::move(removed);
  for (int index : g.indices) {
    undo_groups_.erase(index);
    redo_groups_.erase(index);
  }
  const int anchor = doc_->session().find_frame(g.anchor);
  if (anchor >= 0) doc_->set_current_frame(anchor);
  ++epoch_;  // frame positions shifted
  unsaved_ = true;
  suggestions_ = SuggestionSet();
  status_ = "undo: removed " + std::to_string(g.indices.size()) + " interpolated frames";
  request_suggestions();
}

void App::redo_frame_group(int group) {
  FrameGroup& g = frame_groups_[static_cast<std::size_t>(group)];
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
    doc_->remove_frames(g.indices);  // the journal may hold part of them: recovery restores that part
    throw;
  }
  g.removed.clear();
  const int anchor = doc_->session().find_frame(g.anchor);
  if (anchor >= 0) doc_->set_current_frame(anchor);
  ++epoch_;
  unsaved_ = true;
  suggestions_ = SuggestionSet();
  status_ = "redo: restored " + std::to_string(g.indices.size()) + " interpolated frames";
  request_suggestions();
}

int App::inbetween_preview_count() const {
  if (!interpolation_ || interpolation_generation_ != generation_) return 0;
  const int pos = doc_->current_frame();
  if (pos != interpolation_->pos_a && pos != interpolation_->pos_b) return 0;
  return static_cast<int>(interpolation_->frames.size());
}

int App::inbetween_preview_index(int k) const {
  if (k < 0 || k >= inbetween_preview_count()) return -1;
  const auto& f = doc_->session().frames;
  const int ia = f[static_cast<std::size_t>(interpolation_->pos_a)].index;
  const int ib = f[static_cast<std::size_t>(interpolation_->pos_b)].index;
  const int n = static_cast<int>(interpolation_->frames.size());
  return ia + static_cast<int>(std::lround(static_cast<double>(k + 1) * (ib - ia) / (n + 1)));
}

void App::draw_inbetween_preview(int pos) {
  (void)pos;
  const int n = inbetween_preview_count();
  if (n == 0) return;
  if (inbetween_buffers_generation_ != interpolation_generation_) {
    inbetween_buffers_.clear();
    for (const InBetween& b : interpolation_->frames) {
      auto buf = std::make_unique<MeshBuffers>();
      if (!b.mesh.empty()) buf->sync(SculptMesh(b.mesh), DirtyRanges(), true);
      inbetween_buffers_.push_back(std::move(buf));
    }
    inbetween_buffers_generation_ = interpolation_generation_;
    if (inbetween_preview_ >= n) inbetween_preview_ = -1;
  }
  for (int k = 0; k < n; ++k) {
    if (inbetween_preview_ >= 0 && k != inbetween_preview_) continue;
    if (interpolation_->frames[static_cast<std::size_t>(k)].mesh.empty()) continue;
    Rgba c = colors::kInterpolated;
    c.a = inbetween_preview_ >= 0 ? 0.6f : 0.45f;
    renderer_->draw_ghost(*inbetween_buffers_[static_cast<std::size_t>(k)], c);
  }
}

void App::accept_all() {
  if (interpolation_ && interpolation_generation_ == generation_) {
    accept_interpolation();
    return;
  }
  if (!push_.empty() && tools.autocomplete == SuggestionTool::Propagation && push.push) {
    if (push_generation_ == generation_) accept_push();
    else status_ = "edit propagation: the push is being recomputed for the last change; A again when it is shown";
    return;
  }
  const Suggestion* s = suggestions_.active();
  if (!s || s->frame != doc_->current_frame()) return;
  const Suggestion copy = *s;
  suggestions_ = SuggestionSet();
  if (copy.tool == SuggestionTool::Clone) clone.target.reset();  // accepted: the next target gesture clones again
  accept_indices(copy, all_strokes(copy), true);
  status_ = "accepted " + std::to_string(copy.strokes.size()) + " hinted strokes";
  if (copy.tool == SuggestionTool::Clone) status_ += " (cloned); drag another target gesture to clone again, Escape clears";
}

void App::accept_indices(const Suggestion& s, const std::vector<std::size_t>& indices, bool with_manipulations) {
  if (recovery_) throw Error("recover or discard the unfinished session first");
  const int index = doc_->session().frames[static_cast<std::size_t>(s.frame)].index;
  int steps = 0;
  try {
    accept_suggestion(*doc_, s, indices, with_manipulations, [&](const Operation& op) {
      journal_applied_op(index, op);
      ++steps;
    });
  } catch (...) {
    if (steps) undo_groups_[index].push_back(steps);
    throw;
  }
  if (steps) {
    undo_groups_[index].push_back(steps);
    redo_groups_[index].clear();
    unsaved_ = true;
  }
  request_suggestions();
}

void App::next_alternative(bool forward) {
  if (forward) suggestions_.next();
  else suggestions_.previous();
  selected_.assign(suggestions_.active() ? suggestions_.active()->strokes.size() : 0, false);
  if (suggestions_.active())
    suggestion_status_ = "alternative " + std::to_string(suggestions_.current % suggestions_.alternatives.size() + 1) +
                         " of " + std::to_string(suggestions_.alternatives.size());
}

// ====================================================================== input

Box3 App::shape_box() const {
  if (doc_->current_frame() < 0) return Box3(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  return doc_->mesh().bounds();
}

double App::world_radius() const { return tools.radius * std::max(shape_box().diagonal().norm(), 1e-300); }

void App::frame_selected() {
  camera_.frame(shape_box(), static_cast<double>(std::max(width_, 1)) / std::max(height_, 1));
}

std::optional<Sample> App::surface_sample(double x, double y) const {
  if (doc_->current_frame() < 0) return std::nullopt;
  const Ray r = camera_.ray(x, y, width_, height_);
  const SculptMesh& m = doc_->mesh();
  const std::optional<RayHit> hit = m.pick(r.origin, r.direction);
  if (!hit) return std::nullopt;
  const auto tri = m.triangle(hit->triangle);
  Vec3 n = Vec3::Zero();
  for (int k = 0; k < 3; ++k) n += hit->barycentric[k] * m.normal(tri[static_cast<std::size_t>(k)]);
  if (n.squaredNorm() == 0 || !n.allFinite()) n = -r.direction;
  n.normalize();
  if (n.dot(r.direction) > 0) n = -n;  // the side we see
  Sample s;
  s.p = hit->point;
  s.n = n;
  s.radius = world_radius();
  s.pressure = tablet.pressure();
  return s;
}

void App::pointer_down(double x, double y, int button, int mods) {
  if (gesture_.kind != PointerGesture::Kind::None) finish_gesture(gesture_.lx, gesture_.ly);  // a missed release
  tablet.on_mouse_move(x, y);
  x -= canvas_x_;
  y -= canvas_y_;
  gesture_ = PointerGesture();
  gesture_.x0 = gesture_.lx = x;
  gesture_.y0 = gesture_.ly = y;
  const bool alt = mods & GLFW_MOD_ALT;
  if (button == GLFW_MOUSE_BUTTON_MIDDLE || button == GLFW_MOUSE_BUTTON_RIGHT || (button == GLFW_MOUSE_BUTTON_LEFT && alt)) {
    gesture_.kind = (mods & GLFW_MOD_SHIFT) ? PointerGesture::Kind::Pan : PointerGesture::Kind::Orbit;
    return;
  }
  if (button != GLFW_MOUSE_BUTTON_LEFT || doc_->current_frame() < 0 || recovery_) return;
  if (tools.pointer == PointerTool::Translate || tools.pointer == PointerTool::Rotate ||
      tools.pointer == PointerTool::Scale) {
    gesture_.kind = PointerGesture::Kind::Manipulate;
    gesture_.anchor = doc_->mesh().centroid();
    return;
  }
  std::optional<Sample> s = surface_sample(x, y);
  if (!s) {  // off the shape: turn the view, as the sculpting tools of Blender do with a modifier
    if (tools.autocomplete == SuggestionTool::Clone && tools.pointer == PointerTool::Brush)
      status_ = "workflow clone: a gesture starts on the shape (this drag off it turns the view)";
    gesture_.kind = PointerGesture::Kind::Orbit;
    return;
  }
  if (start_clone_gesture(*s, mods)) return;
  gesture_.kind = tools.pointer == PointerTool::Select ? PointerGesture::Kind::Select : PointerGesture::Kind::Stroke;
  gesture_.anchor = s->p;
  Stroke& st = gesture_.stroke;
  st.brush = tools.pointer == PointerTool::Select ? BrushType::Draw : tools.brush;
  st.mode = default_mode(st.brush);
  st.radius = world_radius();
  st.strength = tools.strength;
  st.origin = StrokeOrigin::Manual;
  st.samples.push_back(*s);
}

void App::pointer_move(double x, double y) {
  if (!tablet.tip_down()) tablet.on_mouse_move(x, y);
  x -= canvas_x_;
  y -= canvas_y_;
  const double dx = x - gesture_.lx, dy = y - gesture_.ly;
  gesture_.lx = x;
  gesture_.ly = y;
  switch (gesture_.kind) {
    case PointerGesture::Kind::Orbit: camera_.orbit(dx, dy); break;
    case PointerGesture::Kind::Pan: camera_.pan(dx, dy, height_); break;
    case PointerGesture::Kind::Stroke:
    case PointerGesture::Kind::Select:
    case PointerGesture::Kind::Clone: {
      Stroke& st = gesture_.stroke;
      std::optional<Sample> s;
      if (gesture_.kind == PointerGesture::Kind::Stroke && is_freeform_brush(st.brush)) {
        // Freeform: the stroke leaves the surface in the view plane through its first sample.
        Sample f = st.samples.front();
        f.p = camera_.unproject_on_plane(x, y, width_, height_, gesture_.anchor);
        f.pressure = tablet.pressure();
        s = f;
      } else {
        s = surface_sample(x, y);
      }
      if (!s) break;
      if ((s->p - st.samples.back().p).norm() < 0.1 * st.radius) break;  // sample spacing
      st.samples.push_back(*s);
      if (gesture_.kind == PointerGesture::Kind::Select) update_selection_hover();
      else if (gesture_.kind == PointerGesture::Kind::Stroke) preview_segment();
      break;
    }
    default: break;
  }
}

// Live feedback while brushing: the newest segment is applied to the document
// at once (a step of its own, not journalled). When the button is released
// these steps are undone and the whole stroke is applied as one operation, so
// the recorded stroke, the journal and a replay all see exactly one stroke.
void App::preview_segment() {
  const Stroke& st = gesture_.stroke;
  if (st.samples.size() < 2) return;
  Stroke seg = st;
  seg.id = 0;
  seg.samples.assign(st.samples.end() - 2, st.samples.end());
  if (st.brush == BrushType::Grab) return;  // grab moves by first-to-last: shown on release
  try {
    const auto t0 = std::chrono::steady_clock::now();
    doc_->apply(seg);
    last_preview_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++gesture_.preview_steps;
  } catch (const Error&) {
    // A segment the engine refuses changes nothing; the whole stroke decides on release.
  }
}

void App::cancel_preview() {
  if (gesture_.preview_steps == 0) return;
  for (int i = 0; i < gesture_.preview_steps; ++i) doc_->undo();
  gesture_.preview_steps = 0;
  // The document's redo list now holds the preview segments: never redo them.
  if (doc_->current_frame() >= 0)
    redo_groups_[doc_->session().frames[static_cast<std::size_t>(doc_->current_frame())].index].clear();
}

void App::update_selection_hover() {
  const Suggestion* s = suggestions_.active();
  if (!s) return;
  selected_.assign(s->strokes.size(), false);
  for (std::size_t i : select_by_stroke(*s, gesture_.stroke)) selected_[i] = true;
}

void App::pointer_up(double x, double y, int button) {
  if (gesture_.kind == PointerGesture::Kind::None) return;
  (void)button;
  pointer_move(x, y);
  finish_gesture(x - canvas_x_, y - canvas_y_);
}

void App::finish_gesture(double x, double y) {
  cancel_preview();
  PointerGesture g = std::move(gesture_);
  gesture_ = PointerGesture();
  switch (g.kind) {
    case PointerGesture::Kind::Stroke: {
      if (g.stroke.samples.size() < 2) return;
      for (Sample& s : g.stroke.samples) s.pressure = std::clamp(s.pressure, 0.0, 1.0);
      std::vector<Operation> ops{g.stroke};
      for (uint8_t m = 1; m < 8; ++m)  // every combination of the mirror planes
        if (tools.symmetry && (m & tools.symmetry) == m) ops.push_back(mirrored_stroke(g.stroke, m));
      commit(std::move(ops));
      status_ = std::string("stroke (") + std::string(to_string(g.stroke.brush)) + ", " +
                std::to_string(g.stroke.samples.size()) + " samples)";
      return;
    }
    case PointerGesture::Kind::Select: {
      // The selection brush accepts the hinted strokes it passed over.
      const Suggestion* s = suggestions_.active();
      if (!s || s->frame != doc_->current_frame()) return;
      const std::vector<std::size_t> picked = select_by_stroke(*s, g.stroke);
      if (picked.empty()) return;
      const Suggestion copy = *s;
      suggestions_ = SuggestionSet();
      if (copy.tool == SuggestionTool::Clone) clone.target.reset();
      push_.clear();  // a part of the within-frame push accepted: the rest is recomputed
      accept_indices(copy, picked, false);
      status_ = "accepted " + std::to_string(picked.size()) + " of " + std::to_string(copy.strokes.size()) +
                " hinted strokes";
      return;
    }
    case PointerGesture::Kind::Clone: finish_clone_gesture(g.stroke); return;
    case PointerGesture::Kind::Manipulate: {
      Manipulation m;
      if (tools.pointer == PointerTool::Translate) {
        m.op = ManipulationOp::Translate;
        m.translation = camera_.unproject_on_plane(x, y, width_, height_, g.anchor) -
                        camera_.unproject_on_plane(g.x0, g.y0, width_, height_, g.anchor);
        if (m.translation.squaredNorm() == 0) return;
      } else if (tools.pointer == PointerTool::Rotate) {
        m.op = ManipulationOp::Rotate;
        m.axis = camera_.forward();
        m.angle = (x - g.x0) / std::max(width_, 1) * 2.0 * 3.14159265358979;
        if (m.angle == 0) return;
      } else {
        m.op = ManipulationOp::Scale;
        m.factor = Vec3::Constant(std::exp(-(y - g.y0) / std::max(height_, 1) * 2.0));
        if (m.factor.x() == 1.0) return;
      }
      commit({m});
      status_ = std::string("manipulation ") + std::string(to_string(m.op));
      return;
    }
    default: return;
  }
}

void App::scroll(double dy) { camera_.zoom(dy); }

void App::pen(const PenEvent& e) {
  // The tablet drives the pointer too (a recorded pen gives the whole gesture).
  if (e.kind == PenEvent::Kind::Up) {
    // Finish with the pressure the tip had, then lift it.
    if (tablet.tip_down()) pointer_up(e.x, e.y, GLFW_MOUSE_BUTTON_LEFT);
    tablet.on_pen_event(e);
    return;
  }
  const bool was_down = tablet.tip_down();
  tablet.on_pen_event(e);
  if (e.kind == PenEvent::Kind::Down && !was_down) pointer_down(e.x, e.y, GLFW_MOUSE_BUTTON_LEFT, 0);
  else if (e.kind == PenEvent::Kind::Move && tablet.tip_down()) pointer_move(e.x, e.y);
}

void App::key(int k, int mods) {
  if (k == GLFW_KEY_ESCAPE && gesture_.kind == PointerGesture::Kind::Clone) {  // drops the gesture being drawn
    gesture_ = PointerGesture();
    status_ = "workflow clone: gesture dropped";
    return;
  }
  if (k == GLFW_KEY_ESCAPE && gesture_.kind == PointerGesture::Kind::None && tools.autocomplete == SuggestionTool::Clone) {
    clear_clone_gestures();
    return;
  }
  // A key during a drag ends the drag first (as a release), so nothing acts on a half-made stroke.
  if (gesture_.kind != PointerGesture::Kind::None) finish_gesture(gesture_.lx, gesture_.ly);
  const bool ctrl = mods & GLFW_MOD_CONTROL, shift = mods & GLFW_MOD_SHIFT;
  switch (k) {
    case GLFW_KEY_A: if (!ctrl) accept_all(); break;
    case GLFW_KEY_Z: if (ctrl) { shift ? redo() : undo(); } break;
    case GLFW_KEY_Y: if (ctrl) redo(); break;
    case GLFW_KEY_S: if (ctrl && !shift) save(); break;  // ctrl+shift+s: the save-as dialog (ui_panels.cpp)
    case GLFW_KEY_TAB: next_alternative(!shift); break;
    case GLFW_KEY_F:
    case GLFW_KEY_HOME: frame_selected(); break;
    case GLFW_KEY_W: timeline.wireframe = !timeline.wireframe; break;
    case GLFW_KEY_O: if (!ctrl) timeline.onion = !timeline.onion; break;  // ctrl+o: the open dialog
    case GLFW_KEY_SPACE: timeline.playing = !timeline.playing; break;
    case GLFW_KEY_ESCAPE: break;  // ends the gesture (above)
    case GLFW_KEY_F12:  // a screenshot next to the session (written after this frame)
      screenshot_request_ = session_path_ + ".screenshot-" + std::to_string(++screenshot_seq_) + ".png";
      break;
    case GLFW_KEY_LEFT:
    case GLFW_KEY_RIGHT: {
      const int pos = doc_->current_frame() + (k == GLFW_KEY_LEFT ? -1 : 1);
      if (pos >= 0 && pos < doc_->frame_count()) go_to_frame(doc_->session().frames[static_cast<std::size_t>(pos)].index);
      break;
    }
    default: break;
  }
}

void App::tick_playback(double dt) {
  if (!timeline.playing || doc_->frame_count() < 2 || gesture_.kind != PointerGesture::Kind::None) return;
  const auto& f = doc_->session().frames;
  const double span = f.back().index + 1;
  timeline.play_time = std::fmod(timeline.play_time + dt * timeline.fps, span);
  int pos = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f[i].index <= timeline.play_time) pos = static_cast<int>(i);
  if (pos != doc_->current_frame()) {
    doc_->set_current_frame(pos);
    suggestions_ = SuggestionSet();
  }
}

bool App::interpolated_frame(int pos) const {
  const Keyframe& f = doc_->session().frames[static_cast<std::size_t>(pos)];
  if (f.operations.empty()) return false;
  for (const Operation& op : f.operations) {
    const StrokeOrigin o = std::visit([](const auto& x) { return x.origin; }, op);
    if (o != StrokeOrigin::Interpolation) return false;
  }
  return true;
}

// ====================================================================== drawing

const UploadStats* App::current_upload_stats() const {
  auto it = buffers_.find(doc_->current_frame());
  return it == buffers_.end() || !it->second.buffers ? nullptr : &it->second.buffers->stats();
}

void App::update_canvas() {
  glfwGetFramebufferSize(window_, &win_w_, &win_h_);
  // The canvas is the part of the window the panels leave free.
  const int left = imgui_ ? kCanvasLeft : 0, top = imgui_ ? kCanvasTop : 0, bottom = imgui_ ? kCanvasBottom : 0;
  canvas_x_ = std::min(left, std::max(win_w_ - 64, 0));
  canvas_y_ = std::min(top, std::max(win_h_ - 64, 0));
  width_ = std::max(win_w_ - canvas_x_, 1);
  height_ = std::max(win_h_ - canvas_y_ - std::min(bottom, std::max(win_h_ - canvas_y_ - 64, 0)), 1);
}

void App::render_scene() {
  renderer_->begin(canvas_x_, win_h_ - canvas_y_ - height_, width_, height_, win_w_, win_h_, camera_);
  const int pos = doc_->current_frame();
  if (pos < 0) return;
  auto sync = [&](int p) -> MeshBuffers& {
    FrameBuffers& fb = buffers_[p];
    const SculptMesh* m = &doc_->mesh(p);
    const bool full = fb.mesh != m || fb.epoch != epoch_ || !fb.buffers;
    if (!fb.buffers) fb.buffers = std::make_unique<MeshBuffers>();
    const DirtyRanges d = doc_->take_dirty(p);
    if (full || !d.empty()) {
      fb.buffers->sync(*m, d, full);
      if (!fb.buffers->stats().full && fb.buffers->stats().ranges > 0) last_partial_ = fb.buffers->stats();
    }
    fb.mesh = m;
    fb.epoch = epoch_;
    return *fb.buffers;
  };
  MeshBuffers& cur = sync(pos);
  renderer_->draw_shape(cur, interpolated_frame(pos) ? colors::kInterpolated : colors::kShape);
  if (timeline.wireframe) renderer_->draw_wireframe(cur);
  if (timeline.onion) {
    for (int d = 1; d <= timeline.onion_count && pos - d >= 0; ++d) {
      Rgba c = colors::kOnion;
      c.a *= static_cast<float>(1.0 - 0.7 * (d - 1) / std::max(timeline.onion_count, 1));
      renderer_->draw_ghost(sync(pos - d), c);
    }
  }
  draw_inbetween_preview(pos);
  std::vector<RibbonVertex> ribbons;
  const Vec3 view = camera_.forward();
  if (const Suggestion* s = suggestions_.active(); s && s->frame == pos) {
    for (std::size_t i = 0; i < s->strokes.size(); ++i) {
      const Stroke& st = s->strokes[i].stroke;
      const bool sel = i < selected_.size() && selected_[i];
      Rgba c = colors::kHint;  // the clone's preview too (the paper's Fig. 7): green and red are its gestures
      if (sel) c = colors::kSelectedHint;
      append_ribbon(st.samples, st.radius, view, c, ribbons);
      if (s->tool == SuggestionTool::Clone) {  // the gesture's source strokes in red
        const int src = doc_->session().find_frame(s->strokes[i].provenance.source_frame);
        if (src >= 0)
          for (const Stroke* o : doc_->session().frames[static_cast<std::size_t>(src)].strokes())
            for (StrokeId id : s->strokes[i].provenance.source_strokes)
              if (o->id == id) append_ribbon(o->samples, o->radius, view, colors::kCloneSource, ribbons);
      }
    }
  }
  if (gesture_.kind == PointerGesture::Kind::Stroke || gesture_.kind == PointerGesture::Kind::Select)
    append_ribbon(gesture_.stroke.samples, gesture_.stroke.radius, view, colors::kBrushing, ribbons, 0.25, 0.3);
  append_clone_ribbons(ribbons);
  renderer_->draw_ribbons(ribbons);
}

void App::draw_frame(bool offscreen) {
  const auto t0 = std::chrono::steady_clock::now();
  if (last_draw_.time_since_epoch().count() != 0)
    tick_playback(std::chrono::duration<double>(t0 - last_draw_).count());
  last_draw_ = t0;
  glfwPollEvents();
  if (xi2_) xi2_->poll(tablet);
  poll_suggestions();
  update_canvas();
  if (offscreen) {
    offscreen_->ensure(win_w_, win_h_);
    offscreen_->bind();
  } else {
    OffscreenTarget::bind_default();
  }
  render_scene();
  if (imgui_) {
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    draw_ui(*this);
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  }
  if (!offscreen) glfwSwapBuffers(window_);
  else glFinish();
  last_frame_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void App::screenshot(const std::string& path) {
  draw_frame(true);
  write_png(path, win_w_, win_h_, Renderer::read_pixels(win_w_, win_h_));
  std::cerr << "autosculpt-viewer: wrote " << path << " (" << win_w_ << "x" << win_h_ << ")\n";
}

void App::dump_hints(const std::string& path) {
  using nlohmann::json;
  json out;
  out["width"] = win_w_;
  out["height"] = win_h_;
  json hints = json::array();
  const int pos = doc_->current_frame();
  if (const Suggestion* s = suggestions_.active(); s && s->frame == pos) {
    const SculptMesh& m = doc_->mesh();
    for (const SuggestedStroke& st : s->strokes) {
      json h;
      h["brush"] = std::string(to_string(st.stroke.brush));
      json samples = json::array();
      for (const Sample& p : st.stroke.samples) {
        const double r = p.has_radius && p.radius > 0 ? p.radius : st.stroke.radius;
        const Vec3 lifted = p.p + p.n * (0.3 * r);  // where the ribbon is drawn
        Vec3 sc;
        bool visible = camera_.project(lifted, width_, height_, sc) && sc.x() >= 0 && sc.y() >= 0 &&
                       sc.x() < width_ && sc.y() < height_;
        if (visible) {  // not hidden by the shape
          const Vec3 eye = camera_.eye();
          const Vec3 d = lifted - eye;
          const auto hit = m.pick(eye, d.normalized(), d.norm());
          if (hit && hit->t < d.norm() - 1e-3 * r) visible = false;
        }
        samples.push_back({{"world", {lifted.x(), lifted.y(), lifted.z()}},
                           {"screen", {sc.x() + canvas_x_, sc.y() + canvas_y_}},
                           {"visible", visible}});
      }
      h["samples"] = samples;
      hints.push_back(h);
    }
  }
  out["hints"] = hints;
  out["suggestion_status"] = suggestion_status_;  // what the autocomplete panel says
  out["status"] = status_;
  {  // the clone gestures drawn on this frame (screen positions, as the hints) and what a push would add
    const int here = pos >= 0 ? doc_->session().frames[static_cast<std::size_t>(pos)].index : -1;
    json gestures = json::object();
    for (const auto& [name, g] : {std::pair<const char*, const std::optional<autosculpt::CloneGesture>*>{"source", &clone.source},
                                  {"target", &clone.target}}) {
      if (!*g || (*g)->frame != here) continue;
      json pts = json::array();
      for (const Vec3& p : (*g)->points) {
        Vec3 sc;
        const bool vis = camera_.project(p, width_, height_, sc);
        pts.push_back({{"world", {p.x(), p.y(), p.z()}}, {"screen", {sc.x() + canvas_x_, sc.y() + canvas_y_}}, {"visible", vis}});
      }
      gestures[name] = pts;
    }
    out["clone_gestures"] = gestures;
    out["clone_marked"] = clone_marked_.size();
    json pushed = json::array();
    for (const auto& [index, n] : pushed_counts()) pushed.push_back({{"frame", index}, {"strokes", n}});
    out["push"] = pushed;
  }
  const UploadStats* u = current_upload_stats();
  out["gpu"] = {{"last_partial_bytes", last_partial_.bytes}, {"last_partial_ranges", last_partial_.ranges},
                {"total_bytes", u ? u->total_bytes : 0},
                {"full_bytes", doc_->current_frame() >= 0
                                   ? doc_->mesh().vertex_count() * 24 + doc_->mesh().triangle_count() * 12
                                   : 0}};
  out["timing_ms"] = {{"last_frame", last_frame_ms_}, {"last_commit", last_commit_ms_},
                      {"last_suggestion", last_suggestion_ms_}, {"last_preview_segment", last_preview_ms_}};
  out["status"] = status_;
  out["triangles"] = pos >= 0 ? doc_->mesh().triangle_count() : 0;
  out["dyntopo_detail"] = doc_->options().dyntopo.detail;
  out["frame"] = pos >= 0 ? doc_->session().frames[static_cast<std::size_t>(pos)].index : -1;
  write_file_atomically(path, out.dump(1) + "\n");
}

// ====================================================================== window

void App::init_window() {
  glfwSetErrorCallback([](int code, const char* what) {
    std::cerr << "autosculpt-viewer: GLFW error " << code << ": " << what << "\n";
  });
  if (!glfwInit())
    throw Error("cannot open a display (is DISPLAY set? for a headless run use: xvfb-run -a autosculpt-viewer ...)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, opt_.headless() ? GLFW_FALSE : GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, opt_.headless() ? 0 : 4);
  window_ = glfwCreateWindow(opt_.width, opt_.height, ("autosculpt viewer - " + session_path_).c_str(), nullptr, nullptr);
  if (!window_) {
    glfwTerminate();
    throw Error("cannot create an OpenGL 3.3 core window (no GPU driver? install libgl1-mesa-dri)");
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(1);
  glfwSetWindowUserPointer(window_, this);
  // Ours first: ImGui's backend chains to the callbacks installed before it.
  glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int button, int action, int mods) {
    if (action == GLFW_PRESS && imgui_wants_mouse()) return;  // a release always ends the gesture
    double x, y;
    glfwGetCursorPos(w, &x, &y);
    const double s = cursor_scale(w);
    try {
      if (action == GLFW_PRESS) app_of(w)->pointer_down(x * s, y * s, button, mods);
      else app_of(w)->pointer_up(x * s, y * s, button);
    } catch (const std::exception& e) {
      app_of(w)->status_ = e.what();
    }
  });
  glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double x, double y) {
    const double s = cursor_scale(w);
    app_of(w)->pointer_move(x * s, y * s);
  });
  glfwSetScrollCallback(window_, [](GLFWwindow* w, double, double dy) {
    if (!imgui_wants_mouse()) app_of(w)->scroll(dy);
  });
  glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int mods) {
    if (action != GLFW_PRESS || imgui_wants_keyboard()) return;
    try {
      app_of(w)->key(key, mods);
    } catch (const std::exception& e) {
      app_of(w)->status_ = e.what();
    }
  });
  renderer_ = std::make_unique<Renderer>();
  renderer_->init();
  offscreen_ = std::make_unique<OffscreenTarget>();
  if (!opt_.hide_ui) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini next to the user's files
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window_, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    imgui_ = true;
  }
  update_canvas();
#ifdef AUTOSCULPT_VIEWER_XI2
  if (!opt_.headless()) {
    xi2_ = std::make_unique<Xi2Tablet>();
    if (!xi2_->open(glfwGetX11Window(window_), tablet)) xi2_.reset();
  }
#endif
}

void App::shutdown_window() {
  if (!window_) return;
  if (imgui_) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    imgui_ = false;
  }
  buffers_.clear();
  renderer_.reset();
  offscreen_.reset();
  glfwDestroyWindow(window_);
  glfwTerminate();
  window_ = nullptr;
}

// ====================================================================== scripts

void App::run_action(const ScriptAction& a) {
  using V = ScriptAction::Verb;
  // Anything but pointer, pen, camera and waiting ends a drag the script left open.
  if (gesture_.kind != PointerGesture::Kind::None && a.verb != V::Mouse && a.verb != V::Pen && a.verb != V::Camera &&
      a.verb != V::Sleep && a.verb != V::PenAxis && a.verb != V::Screenshot && a.verb != V::DumpHints)
    finish_gesture(gesture_.lx, gesture_.ly);
  switch (a.verb) {
    case V::Brush:
      if (a.word == "select") tools.pointer = PointerTool::Select;
      else {
        tools.pointer = PointerTool::Brush;
        tools.brush = *parse_brush_type(a.word);
      }
      break;
    case V::Manipulate:
      tools.pointer = a.word == "translate" ? PointerTool::Translate
                      : a.word == "rotate"  ? PointerTool::Rotate : PointerTool::Scale;
      break;
    case V::Radius: tools.radius = a.numbers[0]; break;
    case V::Strength: tools.strength = a.numbers[0]; break;
    case V::Symmetry:
      tools.symmetry = 0;
      for (char c : a.word) tools.symmetry |= c == 'x' ? 1 : c == 'y' ? 2 : c == 'z' ? 4 : 0;
      break;
    case V::PressureGamma: tablet.curve.gamma = a.numbers[0]; break;
    case V::StrokeScreen: {
      // Through the pointer handlers, as the window system would call them;
      // points with a pressure come from a recorded pen.
      const bool pen_stroke = a.points.front().z() >= 0;
      if (pen_stroke) tablet.set_axis(-2, PressureAxis{0, 0.0, 1.0});
      for (std::size_t i = 0; i < a.points.size(); ++i) {
        const Vec3& p = a.points[i];
        if (pen_stroke) {
          PenEvent e;
          e.kind = i == 0 ? PenEvent::Kind::Down : PenEvent::Kind::Move;
          e.x = p.x();
          e.y = p.y();
          e.raw_pressure = std::max(p.z(), 0.0);
          e.has_pressure = true;
          e.device = -2;
          pen(e);
        } else if (i == 0) {
          pointer_down(p.x(), p.y(), GLFW_MOUSE_BUTTON_LEFT, 0);
        } else {
          pointer_move(p.x(), p.y());
        }
      }
      const Vec3& last = a.points.back();
      if (pen_stroke) {
        PenEvent e;
        e.kind = PenEvent::Kind::Up;
        e.x = last.x();
        e.y = last.y();
        e.device = -2;
        pen(e);
      } else {
        pointer_up(last.x(), last.y(), GLFW_MOUSE_BUTTON_LEFT);
      }
      break;
    }
    case V::StrokeWorld: {
      if (doc_->current_frame() < 0) throw Error("stroke world: no frame");
      const SurfaceQuery q(doc_->mesh().to_triangle_mesh());
      Stroke st;
      st.brush = tools.brush;
      st.mode = default_mode(st.brush);
      st.radius = world_radius();
      st.strength = tools.strength;
      for (std::size_t i = 0; i < a.points.size(); ++i) {
        const SurfacePoint sp = q.closest(a.points[i]);
        Sample s;
        const bool on_surface = st.mode == StrokeMode::Surface || i == 0;
        s.p = on_surface ? sp.point : a.points[i];
        s.n = sp.normal;
        s.radius = st.radius;
        s.pressure = 1.0;
        st.samples.push_back(s);
      }
      gesture_ = PointerGesture();
      gesture_.kind = tools.pointer == PointerTool::Select ? PointerGesture::Kind::Select : PointerGesture::Kind::Stroke;
      gesture_.stroke = st;
      finish_gesture(0, 0);
      break;
    }
    case V::Mouse: {
      const double x = a.numbers[0], y = a.numbers[1];
      if (a.word == "down") pointer_down(x, y, GLFW_MOUSE_BUTTON_LEFT, 0);
      else if (a.word == "move") pointer_move(x, y);
      else pointer_up(x, y, GLFW_MOUSE_BUTTON_LEFT);
      break;
    }
    case V::PenAxis: tablet.set_axis(1, PressureAxis{2, a.numbers[0], a.numbers[1]}); break;
    case V::Pen: {
      PenEvent e;
      e.kind = a.word == "down" ? PenEvent::Kind::Down : a.word == "move" ? PenEvent::Kind::Move : PenEvent::Kind::Up;
      e.x = a.numbers[0];
      e.y = a.numbers[1];
      // As the XInput2 module decodes them: valuators 0 and 1 are x and y, 2 the pressure.
      const unsigned char mask[1] = {0x7};
      const double values[3] = {e.x, e.y, a.numbers[2]};
      e.has_pressure = valuator_value(mask, 1, values, 2, e.raw_pressure);
      e.device = 1;
      pen(e);
      break;
    }
    case V::Key: {
      int k = 0, m = 0;
      if (!parse_key_name(a.word, k, m)) throw Error("unknown key '" + a.word + "'");
      key(k, m);
      break;
    }
    case V::Frame: go_to_frame(static_cast<int>(a.numbers[0])); break;
    case V::AddFrame:
      add_frame(a.word, static_cast<int>(a.numbers[0]), a.numbers.size() > 1 ? static_cast<int>(a.numbers[1]) : -1);
      break;
    case V::Play: timeline.playing = a.on; break;
    case V::Fps: timeline.fps = a.numbers[0]; break;
    case V::Inbetweens:
      timeline.inbetweens = static_cast<int>(a.numbers[0]);
      request_suggestions();
      break;
    case V::Onion: timeline.onion = a.on; break;
    case V::OnionCount: timeline.onion_count = std::max(1, static_cast<int>(a.numbers[0])); break;
    case V::Wireframe: timeline.wireframe = a.on; break;
    case V::Camera:
      if (a.word == "orbit") camera_.orbit(a.numbers[0], a.numbers[1]);
      else if (a.word == "pan") camera_.pan(a.numbers[0], a.numbers[1], height_);
      else if (a.word == "zoom") camera_.zoom(a.numbers[0]);
      else frame_selected();
      break;
    case V::Tool: {
      static const std::pair<const char*, SuggestionTool> names[] = {
          {"across", SuggestionTool::BrushHintAcross}, {"within", SuggestionTool::BrushHintWithin}, {"manipulation", SuggestionTool::ManipulationHint},
          {"propagation", SuggestionTool::Propagation}, {"clone", SuggestionTool::Clone}, {"interpolation", SuggestionTool::Interpolation}};
      std::optional<SuggestionTool> t;
      for (const auto& [n, v] : names)
        if (a.word == n) t = v;
      set_autocomplete(t);
      break;
    }
    case V::WaitHints: wait_hints(); break;
    case V::Sleep: {
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(a.numbers[0]));
      while (std::chrono::steady_clock::now() < until) {
        draw_frame(true);
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      break;
    }
    case V::AcceptAll: accept_all(); break;
    case V::NextAlternative: next_alternative(true); break;
    case V::Undo: undo(); break;
    case V::Redo: redo(); break;
    case V::Save: save(a.word); break;
    case V::Export: export_gltf(a.word); break;
    case V::Open: open_session(a.word); break;
    case V::Import: import_mesh(a.word); break;
    case V::Screenshot: screenshot(a.word); break;
    case V::DumpHints: draw_frame(true); dump_hints(a.word); break;
    case V::Quit: break;
    case V::Detail: set_dyntopo_detail(a.numbers[0]); break;
    case V::Gesture:
    case V::Clone:
    case V::Propagate: run_clone_action(a); break;
  }
}

void App::play_script() {
  for (const ScriptAction& a : script_) {
    if (a.verb == ScriptAction::Verb::Quit) return;
    try {
      run_action(a);
    } catch (const Error& e) {
      throw Error(opt_.script + ":" + std::to_string(a.line) + ": " + e.what());
    }
    maybe_autosave();
    draw_frame(true);
  }
}

// ====================================================================== run

int App::run() {
  if (!opt_.script.empty()) script_ = read_script(opt_.script);  // bad lines fail before anything runs
  load();
  if (recovery_ && (opt_.headless() || opt_.hide_ui)) {
    if (opt_.recover || opt_.discard_journal) recover(opt_.recover);
    else
      throw Error(recovery_text_ + " Pass --recover to replay it or --discard-journal to drop it.");
  } else if (recovery_ && (opt_.recover || opt_.discard_journal)) {
    recover(opt_.recover);
  }
  init_window();
  worker_ = std::make_unique<SuggestionWorker>();
  frame_selected();
  last_autosave_ = std::chrono::steady_clock::now();
  request_suggestions();

  if (opt_.headless()) {
    play_script();
    if (!opt_.screenshot.empty()) {
      if (opt_.script.empty()) wait_hints();  // a screenshot of a session shows its hints
      for (int i = 0; i < opt_.frames; ++i) draw_frame(true);
      screenshot(opt_.screenshot);
    }
    return 0;
  }
  while (!glfwWindowShouldClose(window_)) {
    try {
      maybe_autosave();
    } catch (const std::exception& e) {
      status_ = std::string("autosave failed: ") + e.what();
    }
    draw_frame(false);
    if (!screenshot_request_.empty()) {
      const std::string path = std::move(screenshot_request_);
      screenshot_request_.clear();
      try {
        screenshot(path);
        status_ = "wrote " + path;
      } catch (const std::exception& e) {
        status_ = std::string("screenshot failed: ") + e.what();
      }
    }
  }
  if (unsaved_) {
    // Nothing is lost: the journal (and autosave) stay, and the next start offers them.
    try {
      maybe_autosave(true);
    } catch (const std::exception& e) {
      std::cerr << "autosculpt-viewer: autosave failed: " << e.what() << "\n";
    }
    std::cerr << "autosculpt-viewer: unsaved changes are in " << journal_.path()
              << "; the next start offers to recover them\n";
  }
  return 0;
}

// ====================================================================== workflow clone and edit propagation push

std::optional<autosculpt::CloneGesture> App::clone_gesture_at(const std::optional<autosculpt::CloneGesture>& g) const {
  if (!g) return std::nullopt;
  autosculpt::CloneGesture out = *g;
  out.frame = doc_->session().find_frame(g->frame);  // timeline index -> position
  if (out.frame < 0) return std::nullopt;
  return out;
}

void App::forget_clone_and_push() {  // another session: its frames are not the ones the gestures were drawn on
  clone.source.reset();
  clone.target.reset();
  clone_marked_.clear();
  push_.clear();
  push.frames.clear();
  multi_groups_.clear();
}

void App::clear_clone_gestures() {
  clone.source.reset();
  clone.target.reset();
  clone_marked_.clear();
  suggestions_ = SuggestionSet();
  status_ = "workflow clone: gestures cleared";
  request_suggestions();
}

bool App::start_clone_gesture(const Sample& first, int mods) {
  if (tools.autocomplete != SuggestionTool::Clone || tools.pointer != PointerTool::Brush) return false;
  gesture_.kind = PointerGesture::Kind::Clone;
  gesture_.anchor = first.p;
  // The first drag draws the source, later ones the target; shift+drag a new source.
  clone_drawing_source_ = clone_role_override_ ? *clone_role_override_
                                               : (mods & GLFW_MOD_SHIFT) || !clone_gesture_at(clone.source);
  Stroke& st = gesture_.stroke;
  st.brush = BrushType::Draw;
  st.mode = StrokeMode::Surface;
  st.radius = world_radius();
  st.samples.push_back(first);
  return true;
}

void App::finish_clone_gesture(const Stroke& drawn) {
  set_clone_gesture(clone_drawing_source_, drawn.samples, drawn.radius);
}

void App::set_clone_gesture(bool source, const std::vector<Sample>& samples, double radius) {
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
  autosculpt::CloneGesture g;
  g.frame = doc_->session().frames[static_cast<std::size_t>(pos)].index;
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
  suggestions_ = SuggestionSet();
  request_suggestions();
}

void App::append_clone_ribbons(std::vector<RibbonVertex>& ribbons) const {
  const int pos = doc_->current_frame();
  if (tools.autocomplete != SuggestionTool::Clone || pos < 0) return;
  const Keyframe& frame = doc_->session().frames[static_cast<std::size_t>(pos)];
  const Vec3 view = camera_.forward();
  auto draw = [&](const autosculpt::CloneGesture& g, const Rgba& c) {
    std::vector<Sample> samples(g.points.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      samples[i].p = g.points[i];
      samples[i].n = i < g.normals.size() ? g.normals[i] : -view;
    }
    append_ribbon(samples, g.radius, view, c, ribbons, 0.3, 0.35);
  };
  if (clone.source && clone.source->frame == frame.index) {
    draw(*clone.source, colors::kCloneSource);
    for (const Stroke* o : frame.strokes())  // the strokes the source gesture marked
      if (std::find(clone_marked_.begin(), clone_marked_.end(), o->id) != clone_marked_.end())
        append_ribbon(o->samples, o->radius, view, colors::kCloneSource, ribbons, 0.25);
  }
  if (clone.target && clone.target->frame == frame.index) draw(*clone.target, colors::kCloneTarget);
  if (gesture_.kind == PointerGesture::Kind::Clone)  // the gesture being drawn
    append_ribbon(gesture_.stroke.samples, gesture_.stroke.radius, view,
                  clone_drawing_source_ ? colors::kCloneSource : colors::kCloneTarget, ribbons, 0.3, 0.35);
}

std::vector<std::pair<int, std::size_t>> App::pushed_counts() const {
  std::vector<std::pair<int, std::size_t>> out;
  if (push_generation_ != generation_) return out;
  for (const Suggestion& s : push_)
    if (s.frame >= 0 && s.frame < doc_->frame_count())
      out.emplace_back(doc_->session().frames[static_cast<std::size_t>(s.frame)].index, s.strokes.size());
  return out;
}

void App::accept_push() {
  if (recovery_) throw Error("recover or discard the unfinished session first");
  const std::vector<Suggestion> pushed = std::move(push_);
  push_.clear();
  suggestions_ = SuggestionSet();
  const int home = doc_->current_frame();
  const int home_index = doc_->session().frames[static_cast<std::size_t>(home)].index;
  // Every frame that got strokes, and the frame pushed from: the group's marker
  // sits on each, so undo on any of them takes the whole push back.
  std::vector<std::pair<int, int>> group{{home_index, 0}};
  std::size_t strokes = 0;
  auto close = [&] {
    doc_->set_current_frame(home);
    const int id = next_multi_group_++;
    multi_groups_[id] = group;
    for (const auto& [index, steps] : group) {
      (void)steps;
      undo_groups_[index].push_back(kMultiFrameGroup + id);
      redo_groups_[index].clear();
    }
    unsaved_ = true;
  };
  try {
    for (const Suggestion& s : pushed) {
      const int index = doc_->session().frames[static_cast<std::size_t>(s.frame)].index;
      auto it = std::find_if(group.begin(), group.end(), [&](const auto& g) { return g.first == index; });
      if (it == group.end()) it = group.insert(group.end(), {index, 0});
      int& steps = it->second;
      accept_suggestion(*doc_, s, all_strokes(s), false, [&](const Operation& op) {
        journal_applied_op(index, op);
        ++steps;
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

void App::undo_redo_multi(int index, bool undo) {
  auto& stacks = undo ? undo_groups_ : redo_groups_;
  auto& other = undo ? redo_groups_ : undo_groups_;
  const int id = stacks[index].back() - kMultiFrameGroup;
  auto it = multi_groups_.find(id);
  if (it == multi_groups_.end()) {
    stacks[index].pop_back();
    return;
  }
  // Only when the group is the newest step on every frame it touched.
  for (const auto& [fi, steps] : it->second) {
    (void)steps;
    const auto& g = stacks[fi];
    if (g.empty() || g.back() != kMultiFrameGroup + id || doc_->session().find_frame(fi) < 0) {
      status_ = std::string(undo ? "undo" : "redo") + ": the push also changed frame " + std::to_string(fi) +
                ", which has other changes since; " + (undo ? "undo" : "redo") + " them there first";
      return;
    }
  }
  const int home = doc_->current_frame();
  std::vector<std::pair<int, int>> parts = it->second;
  if (undo) std::reverse(parts.begin(), parts.end());
  for (auto& [fi, steps] : parts) {
    stacks[fi].pop_back();
    doc_->set_current_frame(doc_->session().find_frame(fi));
    int done = 0;
    for (; done < steps; ++done) {
      JournalRecord r{undo ? JournalRecord::Type::Undo : JournalRecord::Type::Redo, fi, std::nullopt, {}, -1, {}};
      if (undo) r.undo_ops = static_cast<int>(doc_->undo_size());
      if (!(undo ? doc_->undo() : doc_->redo())) break;
      journal_append(r);
    }
    steps = done;
    other[fi].push_back(kMultiFrameGroup + id);
  }
  if (undo) std::reverse(parts.begin(), parts.end());
  it->second = parts;
  doc_->set_current_frame(home);
  unsaved_ = true;
  status_ = std::string(undo ? "undo" : "redo") + " (the push to " + std::to_string(parts.size()) + " frames)";
  request_suggestions();
}

void App::run_clone_action(const ScriptAction& a) {
  using V = ScriptAction::Verb;
  if (a.verb == V::Clone) {
    if (a.word == "orientation follow") clone.options.orientation = CloneOrientation::FollowGesture;
    else if (a.word == "orientation keep") clone.options.orientation = CloneOrientation::Keep;
    else if (a.word == "size keep") clone.options.size = CloneSize::Keep;
    else clone.options.size = CloneSize::ScaleWithLength;
    request_suggestions();
    return;
  }
  if (a.verb == V::Propagate) {
    if (a.word == "pull") push.push = false;
    else if (a.word == "last") push.last = static_cast<int>(a.numbers[0]);
    else {
      push.push = true;
      push.within = a.on;
      push.frames.clear();
      for (double k : a.numbers) push.frames.push_back(static_cast<int>(k));
    }
    request_suggestions();
    return;
  }
  // gesture
  if (a.word == "clear") {
    clear_clone_gestures();
    return;
  }
  if (tools.autocomplete != SuggestionTool::Clone) throw Error("gesture: choose the clone tool first (tool clone)");
  const bool source = a.word == "source";
  if (!a.on) {  // through the pointer handlers, as a drag in the window
    if (!surface_sample(a.points[0].x() - canvas_x_, a.points[0].y() - canvas_y_)) {  // (a drag would turn the view)
      status_ = "workflow clone: a gesture starts on the shape; the gesture's first point is off it, not set";
      return;
    }
    clone_role_override_ = source;
    const PointerTool pointer = tools.pointer;
    tools.pointer = PointerTool::Brush;
    pointer_down(a.points[0].x(), a.points[0].y(), GLFW_MOUSE_BUTTON_LEFT, 0);
    for (std::size_t i = 1; i < a.points.size(); ++i) pointer_move(a.points[i].x(), a.points[i].y());
    pointer_up(a.points.back().x(), a.points.back().y(), GLFW_MOUSE_BUTTON_LEFT);
    tools.pointer = pointer;
    clone_role_override_.reset();
    return;
  }
  if (doc_->current_frame() < 0) throw Error("gesture world: no frame");
  const SurfaceQuery q(doc_->mesh().to_triangle_mesh());
  const double radius = world_radius();
  std::vector<Sample> samples;
  for (const Vec3& p : a.points) {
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

}  // namespace autosculpt::viewer
