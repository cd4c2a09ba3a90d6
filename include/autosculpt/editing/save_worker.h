#pragma once
// SaveWorker: writes sessions and autosaves on a thread of its own, so that
// saving a long session never stalls the canvas (Editor, editor.h).
//
// The editor takes a snapshot on its thread (a copy of the Session: the
// operations are copied, the meshes are shared immutable TriangleMeshes or,
// for the frames away from the shown one, shared immutable BlockMeshes, so
// the copy costs the operations only) and hands it over as a SaveJob with
// the journal position the snapshot stands at. The worker serialises the
// snapshot, writes the file atomically (io/atomic_file.h: a failure leaves
// the previous file as it was), rebases the journal on the new file keeping
// the records appended since the snapshot (journal.h), and writes the mesh
// cache. Jobs run one at a time, in the order they were submitted; their
// outcomes are taken by the editor's thread (take()).
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "autosculpt/core/session.h"
#include "autosculpt/editing/journal.h"
#include "autosculpt/sculpt/frame_shape.h"
#include "autosculpt/sculpt/apply_stroke.h"

namespace autosculpt::editing {

struct SaveJob {
  enum class Kind { Save, Autosave };
  Kind kind = Kind::Save;
  long id = 0;
  std::string target;        ///< the file written (the session, a copy, or SESSION.autosave-N.json)
  std::string session_path;  ///< the session being edited (its autosaves and journal)
  std::shared_ptr<const Session> snapshot;
  /// The shapes of the snapshot's frames that come without meshes (shared
  /// blocks, or the edited frame's arrays: SculptDocument::built_frames(shapes)):
  /// the mesh cache is written from them, one frame at a time, on the worker.
  std::vector<FrameShape> shapes;
  SculptOptions options;     ///< the engine settings of the snapshot (the mesh cache's key)
  /// Save: SESSION.viewer.json written next to target ("" for none).
  std::string settings_path, settings_json;
  bool write_cache = true;   ///< Save: the frames' meshes to TARGET.cache/
  /// The journal to rebase on the new file (nullptr: a copy elsewhere, the journal is not touched).
  Journal* journal = nullptr;
  std::uint64_t journal_position = 0;  ///< Journal::position() when the snapshot was taken
  std::vector<JournalRecord> prefix;   ///< Autosave: records the new journal starts with (the engine settings)
  int editor_ops = 0;                  ///< passed through to the outcome (the editor's count of changes in the snapshot)
};

struct SaveOutcome {
  SaveJob::Kind kind = SaveJob::Kind::Save;
  long id = 0;
  std::string target;
  bool ok = false;          ///< the file was written (false: nothing changed; `error` says why)
  bool rebased = false;     ///< the journal now starts at the new file
  std::string error;        ///< one sentence naming the file and the reason ("" when ok)
  std::string note;         ///< a part that failed without losing anything (the mesh cache, the journal's restart)
  std::string hash;         ///< fingerprint of the bytes written
  int kept_records = 0;     ///< journal records after the snapshot (changes made while saving)
  double serialize_ms = 0, write_ms = 0, cache_ms = 0;
  std::uint64_t bytes = 0;
  double dyntopo_detail = 0;  ///< the snapshot's engine setting
  int editor_ops = 0;         ///< SaveJob::editor_ops
};

/// Runs one job on the calling thread (what the worker does; an Editor
/// without background saves calls it directly). Never throws: failures are
/// in the outcome.
SaveOutcome run_save_job(const SaveJob& job);

/// Deletes every SESSION.autosave-N.json next to the session and the
/// temporary files interrupted autosave and journal writes left behind.
void remove_autosaves(const std::string& session_path);

class SaveWorker {
public:
  SaveWorker();
  /// Finishes the jobs submitted (a save is never abandoned half-way), then joins.
  ~SaveWorker();
  SaveWorker(const SaveWorker&) = delete;
  SaveWorker& operator=(const SaveWorker&) = delete;

  void submit(SaveJob job);
  /// The oldest finished job's outcome, if any.
  std::optional<SaveOutcome> take();
  /// Jobs submitted whose outcome has not been taken yet.
  int pending() const;
  /// Blocks until every submitted job has finished (their outcomes wait in
  /// take()), or for at most timeout_ms when >= 0; true when they have.
  bool wait_idle(int timeout_ms = -1);

private:
  mutable std::mutex m_;
  std::condition_variable cv_, idle_;
  std::deque<SaveJob> jobs_;
  std::deque<SaveOutcome> done_;
  bool running_ = false, stop_ = false;
  std::thread thread_;
  void loop();
};

}  // namespace autosculpt::editing
