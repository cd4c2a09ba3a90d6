#pragma once
// Journal: the append-only record of what was done to a session since it was
// last saved, so that no completed stroke is lost to a crash or kill -9.
//
// The journal lives next to the session, at SESSION + ".journal" (e.g.
// scene.autosculpt.json.journal). It is created at the first operation, and
// holds one JSON object per line:
//   {"journal":"autosculpt","version":1,"base":"session"|AUTOSAVE,"base_hash":"..."}   (header)
//   {"type":"op","frame":4,"op":{...stroke or manipulation...}}
//   {"type":"undo","frame":4,"ops":1}   {"type":"redo","frame":4}   ("ops": the operations the step held)
//   {"type":"add_frame","start":"base"|"copy"|"mesh","index":8,"copy_of":4,"path":"..."}
//   {"type":"remove_frames","frame":1,"frames":[1,2,3]}   (undoing added in-betweens: one record)
//   {"type":"options","frame":-1,"dyntopo_detail":0.25}  (the engine settings changed; every frame rebuilt)
//   {"type":"saved","frame":-1,"hash":"...","records":12}  (a checkpoint: the session file with that
//       fingerprint holds this journal's first 12 records; written by a save in the background just
//       before it replaces the session file, see below)
// Every record is written with one write() and fsync()ed before append()
// returns, so after a crash every record that append() finished is on disk;
// a torn last line (no newline, or not JSON) is ignored on reading.
//
// "base" names the file the records apply to: "session" (the session file) or
// the name of an autosave next to it (SESSION + ".autosave-N.json"); base_hash
// is that file's fingerprint when the journal was started, so a journal is
// never replayed onto a file that already holds its records (a crash between
// saving and removing the journal makes it stale, and the session has it all).
// An autosave writes a new autosave-(N+1), then restarts the journal on it
// (atomically), then deletes autosave-N: a crash at any point leaves a
// journal whose base exists and matches. Saving the session removes both.
//
// Saves in the background (Editor with EditorOptions::background_saves):
// the file is serialised from a snapshot while new records keep being
// appended. The records after the snapshot must survive the save: the
// journal is then rebased (rebase()), i.e. replaced atomically by a header on
// the new file followed by exactly those records. Replacing the session file
// itself would, for the moment between its rename and the rebase, leave a
// journal whose base no longer matches; so the save first appends a "saved"
// checkpoint naming the new file's fingerprint and how many records it
// holds, and a reader whose base does not match looks for the last
// checkpoint that does (Editor::load): a crash at any point loses nothing.
// The Journal is safe to use from two threads (the editor's and the save
// worker's); hold() keeps other callers out across several calls.
//
// Operations are stored with every field the session format holds, with
// numbers in shortest round-trip form, so recovery reproduces them bit for bit.
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "autosculpt/core/keyframe.h"
#include "autosculpt/mesh/triangle_mesh.h"

namespace autosculpt {
class SculptDocument;
}

namespace autosculpt::editing {

struct JournalRecord {
  enum class Type { Op, Undo, Redo, AddFrame, RemoveFrames, Options, Saved };
  Type type = Type::Op;
  int frame = -1;  ///< timeline index the record applies to (AddFrame: the new frame's index)
  std::optional<Operation> op;
  std::string start;  ///< AddFrame: "base", "copy" or "mesh"
  int copy_of = -1;   ///< AddFrame copy: timeline index of the source frame
  std::string path;   ///< AddFrame mesh: the mesh file imported
  std::vector<int> frames = {};  ///< RemoveFrames: timeline indices of the frames removed together
  double dyntopo_detail = 0;  ///< Options: DyntopoOptions::detail (relative to the brush radius)
  /// Undo: the operations the undone step held (SculptDocument::undo_size()),
  /// so that the undo replays onto a base without history (an autosave) as
  /// SculptDocument::undo_by_replay(). 0: not recorded (older journals).
  int undo_ops = 0;
  std::string saved_hash = {};  ///< Saved: fingerprint of the session file written
  int saved_records = 0;   ///< Saved: how many records before this one (of this file) that file holds
};

struct JournalContents {
  std::string base = "session";  ///< "session" or an autosave's file name
  std::string base_hash;         ///< fingerprint of the base file's bytes
  std::vector<JournalRecord> records;
  /// Lines not used: the first line that could not be read (a torn last
  /// line after a crash) and every line after it (reading stops there, as
  /// later records may depend on the lost one).
  int bad_lines = 0;
  /// What was dropped and why, one sentence for the user ("" when nothing
  /// was): "the last record (line 7, 53 bytes) is incomplete: the write was
  /// interrupted; it is dropped", or for a damaged line in the middle,
  /// "line 5 is not a journal record (...): it and the 3 lines after it are dropped".
  std::string problem;
  std::size_t dropped_bytes = 0;  ///< bytes of the lines not used
};

/// The journal of a session, its n-th autosave, and the file a journal's
/// `base` names (in the session's folder).
std::string journal_path(const std::string& session_path);
std::string autosave_path(const std::string& session_path, int n);
std::string base_path(const std::string& session_path, const std::string& base);

/// One record as its JSON line (without the newline) and back. parse throws
/// Error naming the problem.
std::string encode_record(const JournalRecord& r);
JournalRecord decode_record(const std::string& line);

/// Reads a journal. Throws Error when the file exists but its header is not a
/// journal header; returns std::nullopt when there is no journal file.
std::optional<JournalContents> read_journal(const std::string& path);
/// The same from the journal's bytes; `path` names it in errors.
JournalContents parse_journal(const std::string& bytes, const std::string& path);

/// Cuts a journal read with bad lines back to its good records, so that
/// appending to it again continues after the last good record (appending
/// after a torn line would glue the next record onto it, and lose it and
/// everything after). The dropped bytes are kept in PATH + ".dropped" (for
/// a person to look at; never read back). Throws Error when it cannot.
void repair_journal(const std::string& path, const JournalContents& journal);

/// Applies the records to `doc` in order, as the Editor (editor.h) did when it wrote them.
/// Throws Error naming the record (1-based line) that cannot be applied.
void replay_journal(SculptDocument& doc, const JournalContents& journal);

class Journal {
public:
  Journal() = default;
  explicit Journal(std::string path) : path_(std::move(path)) {}
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  const std::string& path() const { return path_; }
  /// Points the journal at another file (closing the current one).
  void set_path(const std::string& path) {
    std::lock_guard<std::recursive_mutex> g(m_);
    close();
    path_ = path;
    records_ = 0;
    file_base_ = static_cast<std::int64_t>(total_);
    file_known_ = false;
  }
  /// The base a journal created by the next append() names (see restart()).
  void set_base(const std::string& base, const std::string& hash);
  /// Appends a record and fsyncs; creates the file (with the header) first if needed.
  void append(const JournalRecord& r);
  /// Starts over on `base` ("autosave" after an autosave) whose bytes have
  /// fingerprint `hash`: the file is replaced atomically by a header-only journal.
  void restart(const std::string& base, const std::string& hash);
  /// Deletes the journal file (work saved, nothing to recover); the next
  /// append() starts a journal on `base`/`hash`.
  void remove(const std::string& base, const std::string& hash);
  /// Records in the journal file now (after restart(), remove() or rebase(): the ones kept).
  int records() const {
    std::lock_guard<std::recursive_mutex> g(m_);
    know_file();
    return records_;
  }
  /// The base the journal's records apply to ("session" or an autosave's name).
  std::string base() const {
    std::lock_guard<std::recursive_mutex> g(m_);
    return base_;
  }

  /// A point in the sequence of records appended through this object (a
  /// snapshot's place: the records appended before it are in the snapshot).
  std::uint64_t position() const {
    std::lock_guard<std::recursive_mutex> g(m_);
    know_file();  // the records a recovered journal holds already are before it
    return total_;
  }
  /// Appends a "saved" checkpoint: the session file with fingerprint `hash`
  /// holds the records before `position` (nothing when the file has no records).
  void checkpoint(const std::string& hash, std::uint64_t position);
  /// Replaces the file atomically by a journal on `base`/`hash` holding
  /// `prefix`, then the records appended at or after `position`, in order
  /// (fsynced). With no record to keep and base "session", the file is
  /// removed. Returns how many records after `position` were kept. Throws
  /// Error (the journal as it was) when it cannot.
  int rebase(const std::string& base, const std::string& hash, std::uint64_t position,
             const std::vector<JournalRecord>& prefix = {});
  /// Keeps other threads' calls out until the returned lock is released.
  std::unique_lock<std::recursive_mutex> hold() const { return std::unique_lock<std::recursive_mutex>(m_); }

private:
  mutable std::recursive_mutex m_;
  std::string path_;
  std::string base_ = "session", hash_;
  int fd_ = -1;
  // The records' serial numbers: the file's k-th record (from 0) has serial
  // file_base_ + k; the next one appended gets total_.
  mutable int records_ = 0;             // records in the file
  std::uint64_t total_ = 0;             // records appended through this object, ever
  mutable std::int64_t file_base_ = 0;  // total_ - records_ once the file is known
  mutable bool file_known_ = false;     // records_ counts the file (read when an existing file is first used)
  void open_for_append();
  void know_file() const;
  std::uint64_t skip_before(std::uint64_t position) const;
  void close();
};

}  // namespace autosculpt::editing
