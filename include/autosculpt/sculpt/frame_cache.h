#pragma once
// The keyframe mesh cache: each replayed keyframe's final mesh kept in a
// binary sidecar next to the session, SESSION.cache/frame-<index>.mesh (the
// file format is io/mesh_cache_file.h), so that opening a long session does
// not re-sculpt every stroke. The session file and its format are untouched:
// the cache is an optimisation that can always be deleted.
//
// A cached mesh is used only when the key stored in its file equals the
// frame's key now and the file passes its own integrity check. A frame's key
// is a checksum over
//   - its operations (every field the engine reads, bit for bit),
//   - its start: the base mesh's data, the key of the frame it copies (so an
//     edit of frame j invalidates every frame that copies j, directly or not),
//     or the explicit start mesh's data,
//   - the engine settings (SculptOptions, every field),
//   - the engine version: the library version, kSculptEngineRevision, the
//     compiler, and a fingerprint of the engine itself (a fixed probe of
//     every brush and a manipulation sculpted on a small sphere with the same
//     settings, hashed; computed once per process and settings: about 20 ms), so
//     a change to the engine's arithmetic misses the cache instead of showing
//     a stale shape.
// Anything else (a torn, truncated, corrupted, foreign or newer-format file)
// is a miss: the frame is replayed and the reason is reported.
//
// FrameLoader loads frames lazily: load(pos) gives frames[pos] its start and
// current mesh and touches only what that needs (a cache hit needs no replay
// and no earlier frame; a miss replays that frame, after loading the frame it
// copies). load_all() is replay_session() with the cache.
#include <cstdint>
#include <string>
#include <vector>

#include "autosculpt/core/session.h"
#include "autosculpt/sculpt/frame_shape.h"
#include "autosculpt/sculpt/replay.h"

namespace autosculpt {

/// Bump when a change to the sculpting engine changes what replay produces
/// (the runtime fingerprint catches most such changes; this is the explicit one).
constexpr int kSculptEngineRevision = 1;

/// SESSION + ".cache": the cache folder of a session file.
std::string frame_cache_dir(const std::string& session_path);
/// The cache file of the frame with timeline index `index`.
std::string frame_cache_file(const std::string& session_path, int index);

/// Checksum of the engine settings and version (see above); part of every key.
std::uint64_t engine_key(const SculptOptions& options);

/// The key of every frame of `session` (meshes read: base, start and stored
/// meshes loaded), in frames order. A frame with a stored `mesh` (used as is)
/// has that mesh's hash; a frame without operations its start's key.
std::vector<std::uint64_t> frame_cache_keys(const Session& session, const SculptOptions& options = {},
                                            bool replay_stored_meshes = false);

/// What a load did with the cache.
struct FrameCacheReport {
  bool cache_present = false;   ///< the cache folder existed
  int from_cache = 0;           ///< frames whose mesh came from the cache
  int replayed = 0;             ///< frames replayed by the engine
  int stored_or_start = 0;      ///< frames that needed neither (stored mesh, or no operations)
  double replay_ms = 0;         ///< time spent replaying
  /// Frames replayed although the cache folder existed: timeline index and why.
  std::vector<std::pair<int, std::string>> misses;
  /// One line saying which frames were replayed although a cache folder
  /// exists, and why ("" when every needed frame came from the cache, or
  /// there is no cache folder: a session never cached is the normal case).
  std::string summary(const std::string& session_path) const;
};

class FrameLoader {
public:
  /// `session` as read (read_session), kept by reference: its frames'
  /// start_mesh and current_mesh are cleared, and load() fills them. `session_path` locates the cache;
  /// with use_cache false every frame is replayed (as replay_session).
  FrameLoader(Session& session, std::string session_path, const ReplayOptions& options = {},
              bool use_cache = true);

  /// Fills frames[pos].start_mesh and current_mesh (and whatever that needs).
  /// Throws Error "frames[i]...." like replay_session().
  void load(int pos);
  /// Only current_mesh (a cache hit then reads nothing else).
  void load_current(int pos);
  void load_all();

  int frame_count() const { return static_cast<int>(s_.frames.size()); }
  /// Whether frames[pos]'s start and current mesh are loaded.
  bool loaded(int pos) const {
    return current_done_[static_cast<std::size_t>(pos)] && start_done_[static_cast<std::size_t>(pos)];
  }
  /// Says frames[pos]'s start_mesh and current_mesh were filled by the caller
  /// (already known: load() then uses them instead of loading them).
  void mark_loaded(int pos) {
    current_done_[static_cast<std::size_t>(pos)] = start_done_[static_cast<std::size_t>(pos)] = true;
  }
  /// The same for frames[pos]'s current_mesh alone.
  void mark_current_loaded(int pos) { current_done_[static_cast<std::size_t>(pos)] = true; }
  /// Lets go of frames[pos]'s start and current mesh (another owner keeps
  /// them, e.g. a SculptDocument that shares their blocks): a later load()
  /// that needs them reads (or replays) them again.
  void release(int pos);
  /// Whether frames[pos]'s current mesh came from the cache.
  bool from_cache(int pos) const { return hit_[static_cast<std::size_t>(pos)]; }
  std::uint64_t key(int pos) const { return keys_[static_cast<std::size_t>(pos)]; }
  const FrameCacheReport& report() const { return report_; }

private:
  Session& s_;
  std::string path_;
  ReplayOptions opt_;
  bool use_cache_;
  std::vector<std::uint64_t> keys_;
  std::vector<bool> current_done_, start_done_, hit_;
  FrameCacheReport report_;
  int copy_source(int pos) const;
  void load_start(int pos);
};

struct FrameCacheWriteResult {
  int written = 0;      ///< files written
  int up_to_date = 0;   ///< frames whose file was left as it was (known good)
  int removed = 0;      ///< files of frames no longer in the session removed
  std::size_t bytes = 0;  ///< bytes written
};

/// Writes the cache of every frame whose current mesh is a replay (no stored
/// mesh used, at least one operation) and is loaded, each file atomically
/// (temporary file + rename), and removes the files of frames that are gone.
/// A file that already holds the frame's key and passes its integrity check
/// is kept; frames with skip[pos] true (their file was just read and matched)
/// are not even read. Throws Error naming the folder or file when it cannot write
/// (read-only folder, full disk): nothing already in the session is touched.
/// A frame without current_mesh but with shapes[pos] (SculptDocument::
/// built_frames() with shapes, frame_shape.h) is written from that shape,
/// materialised one frame at a time and only when its file must be written.
FrameCacheWriteResult write_frame_cache(const Session& session, const std::string& session_path,
                                        const SculptOptions& options = {},
                                        const std::vector<bool>& skip = {},
                                        const std::vector<FrameShape>& shapes = {});

/// Deletes SESSION.cache/ and everything in it; returns the files removed.
int clear_frame_cache(const std::string& session_path);

}  // namespace autosculpt
