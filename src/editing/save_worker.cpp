#include "autosculpt/editing/save_worker.h"

#include <dirent.h>

#include <chrono>
#include <cstdio>
#include <exception>

#include "autosculpt/core/error.h"
#include "autosculpt/editing/editor.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/sculpt/frame_cache.h"

namespace autosculpt::editing {

namespace {

double since_ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string file_name(const std::string& p) {
  const std::size_t s = p.find_last_of('/');
  return s == std::string::npos ? p : p.substr(s + 1);
}

}  // namespace

void remove_autosaves(const std::string& session_path) {
  const std::size_t slash = session_path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : session_path.substr(0, slash);
  const std::string base = file_name(session_path);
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

SaveOutcome run_save_job(const SaveJob& job) {
  SaveOutcome out;
  out.kind = job.kind;
  out.id = job.id;
  out.target = job.target;
  out.dyntopo_detail = job.options.dyntopo.detail;
  out.editor_ops = job.editor_ops;
  try {
    auto t0 = std::chrono::steady_clock::now();
    const std::string bytes = serialize_session(*job.snapshot);
    out.hash = fingerprint(bytes);
    out.bytes = bytes.size();
    out.serialize_ms = since_ms(t0);
    t0 = std::chrono::steady_clock::now();
    // The new file next to the target, complete and flushed: until the
    // rename below the previous file is untouched.
    const std::string tmp = write_temporary(job.target, bytes);
    if (!job.journal) {
      commit_temporary(tmp, job.target);
    } else {
      // The rename and the journal's rebase with the journal held: no record
      // can be appended between them to a journal that names the wrong base.
      auto hold = job.journal->hold();
      const std::string previous_base = job.journal->base();
      try {
        // Replacing the session file: say first which records it holds, so a
        // crash before the rebase still recovers the ones after the snapshot.
        if (job.kind == SaveJob::Kind::Save) job.journal->checkpoint(out.hash, job.journal_position);
      } catch (...) {
        std::remove(tmp.c_str());
        throw;
      }
      commit_temporary(tmp, job.target);
      try {
        out.kept_records = job.journal->rebase(job.kind == SaveJob::Kind::Save ? "session" : file_name(job.target),
                                               out.hash, job.journal_position, job.prefix);
        out.rebased = true;
      } catch (const Error& e) {
        out.note = std::string("the journal was not restarted on it (") + e.what() +
                   "); it keeps every change and still recovers them";
      }
      if (out.rebased) {
        if (job.kind == SaveJob::Kind::Save) remove_autosaves(job.session_path);
        else if (previous_base != "session") std::remove(base_path(job.session_path, previous_base).c_str());
      }
    }
    out.ok = true;
    out.write_ms = since_ms(t0);
    if (!job.settings_path.empty()) {
      try {
        write_file_atomically(job.settings_path, job.settings_json);
      } catch (const Error& e) {
        out.note += std::string(out.note.empty() ? "" : "; ") + "the viewer settings were not written: " + e.what();
      }
    }
    if (job.kind == SaveJob::Kind::Save && job.write_cache) {
      // A failure loses nothing: the session is saved, the next load replays.
      t0 = std::chrono::steady_clock::now();
      try {
        write_frame_cache(*job.snapshot, job.target, job.options, {}, job.shapes);
      } catch (const Error& e) {
        out.note += std::string(out.note.empty() ? "" : "; ") + "the mesh cache was not written: " + e.what();
      }
      out.cache_ms = since_ms(t0);
    }
  } catch (const std::exception& e) {
    out.ok = false;
    out.error = e.what();
  }
  return out;
}

SaveWorker::SaveWorker() : thread_([this] { loop(); }) {}

SaveWorker::~SaveWorker() {
  {
    std::lock_guard<std::mutex> g(m_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void SaveWorker::submit(SaveJob job) {
  {
    std::lock_guard<std::mutex> g(m_);
    jobs_.push_back(std::move(job));
  }
  cv_.notify_all();
}

std::optional<SaveOutcome> SaveWorker::take() {
  std::lock_guard<std::mutex> g(m_);
  if (done_.empty()) return std::nullopt;
  SaveOutcome o = std::move(done_.front());
  done_.pop_front();
  return o;
}

int SaveWorker::pending() const {
  std::lock_guard<std::mutex> g(m_);
  return static_cast<int>(jobs_.size() + done_.size()) + (running_ ? 1 : 0);
}

bool SaveWorker::wait_idle(int timeout_ms) {
  std::unique_lock<std::mutex> g(m_);
  auto idle = [this] { return jobs_.empty() && !running_; };
  if (timeout_ms < 0) {
    idle_.wait(g, idle);
    return true;
  }
  return idle_.wait_for(g, std::chrono::milliseconds(timeout_ms), idle);
}

void SaveWorker::loop() {
  std::unique_lock<std::mutex> g(m_);
  for (;;) {
    cv_.wait(g, [this] { return stop_ || !jobs_.empty(); });
    if (jobs_.empty()) return;  // stopping, and every job is done
    SaveJob job = std::move(jobs_.front());
    jobs_.pop_front();
    running_ = true;
    g.unlock();
    SaveOutcome o = run_save_job(job);
    job.snapshot.reset();  // the snapshot's memory goes before the next job
    g.lock();
    done_.push_back(std::move(o));
    running_ = false;
    if (jobs_.empty()) idle_.notify_all();
  }
}

}  // namespace autosculpt::editing
