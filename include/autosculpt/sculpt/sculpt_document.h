#pragma once
// SculptDocument: a Session being sculpted. It owns the session, keeps a live
// SculptMesh per frame, applies operations to the current frame while
// recording them, and undoes and redoes them cheaply (each undo step stores
// the vertices and triangles the operation overwrote, not whole meshes).
//
// Frames are created from the base shape, as a copy of an earlier frame's
// current shape, or from an explicit mesh; they may differ in topology. A
// `copy` start is live, as the format says: editing frame j re-derives every
// later frame that copies it (lazily, by replaying that frame's operations on
// j's new shape; those frames lose their undo history).
//
// Invariant: replay_session() on session() (with the same SculptOptions)
// reproduces every frame's current mesh bit for bit, undo and redo included.
// A frame loaded with a stored `mesh` shows that mesh; its first edit drops the
// reference and replays the frame from its start shape and operations, so the
// session stays replayable.
//
// Memory: the shape of a frame that is neither shown nor next to the shown
// one is kept as a BlockMesh (mesh/block_mesh.h) that shares every unchanged
// block with the frame it copies, instead of a TriangleMesh of its own; the
// full mesh is made from it where one is needed (showing the frame, replaying
// a frame that copies it, session(), built_frames() without `shapes`), and
// reused while someone holds it.
#include <functional>
#include <memory>
#include <vector>

#include "autosculpt/core/session.h"
#include "autosculpt/mesh/block_mesh.h"
#include "autosculpt/sculpt/apply_stroke.h"
#include "autosculpt/sculpt/frame_shape.h"
#include "autosculpt/sculpt/sculpt_mesh.h"

namespace autosculpt {

class SculptDocument {
public:
  /// Takes a session (meshes resolved, e.g. from read_session) or an empty one.
  /// `options` are the engine settings for every operation and every replay.
  /// `replayed[i]` true says frames[i].start_mesh and current_mesh already
  /// hold its start and the replay of its operations with these options (as
  /// FrameLoader gives them, from the mesh cache or a replay): that frame is
  /// shown, and copied by later frames, without replaying it; its first edit
  /// replays it (only it: its start is exact), because dynamic topology
  /// depends on engine state a mesh alone does not carry.
  /// `kept[i]`, for a frame with replayed[i] and no current_mesh, is its
  /// shape in shared blocks instead. A frame given without start_mesh whose
  /// start copies a frame given too starts from that frame's shape.
  explicit SculptDocument(Session session = {}, const SculptOptions& options = {},
                          const std::vector<bool>& replayed = {},
                          const std::vector<std::shared_ptr<const BlockMesh>>& kept = {});
  ~SculptDocument();
  SculptDocument(SculptDocument&&) noexcept;
  SculptDocument& operator=(SculptDocument&&) noexcept;

  /// The session, with every frame's start_mesh and current_mesh up to date
  /// (replaying the frames not built yet: all of them, after a load without cache).
  /// The full meshes of frames kept in shared blocks are made for this and
  /// held until the next change of frame or edit (copy the Session, or hold
  /// the shared_ptrs, to keep them longer).
  const Session& session() const;
  /// The session's frames, starts and operations as they are now, without
  /// building any frame: for indices, strokes and operations. A frame's
  /// start_mesh and current_mesh here may be missing or out of date.
  const Session& structure() const { return session_; }
  /// A copy of the session holding the meshes of the frames built and up to
  /// date (others have no start_mesh / current_mesh): what a thread of its own
  /// completes (SculptDocument on the copy, then session()) without making
  /// this thread replay frames nobody looked at.
  /// With `shapes`, the frames built whose shape is kept in shared blocks
  /// (see above; not the current frame, the one before it or the one it
  /// copies) come without start_mesh / current_mesh in the Session and with
  /// their blocks in (*shapes)[pos] instead, and the current frame, when
  /// edited since its mesh was last made, without current_mesh and with a
  /// copy of its engine mesh's positions and corners there: the copy costs
  /// no mesh conversion on this thread; a thread of its own materialises
  /// them (complete_frames(), frame_shape.h). Without, they are made here.
  Session built_frames(std::vector<FrameShape>* shapes = nullptr) const;
  /// The shape of frames[pos] in shared blocks, when it is kept that way now
  /// (nullptr otherwise: not built, shown, or kept as a plain mesh).
  std::shared_ptr<const BlockMesh> kept_shape(int pos) const;
  /// Whether the shapes of frames away from the shown one are kept in shared
  /// blocks (true, the default) or each as a TriangleMesh of its own (more
  /// memory, no materialising: what every frame did before).
  void set_shape_sharing(bool on);
  /// Lets go of the full meshes session() made for the frames kept in
  /// shared blocks (a change of frame does it too); the Session session()
  /// returned then lacks them.
  void release_full_meshes() { trim(); }
  bool shape_sharing() const { return share_; }
  /// Whether frames[pos]'s current mesh is built and up to date.
  bool frame_built(int pos) const;

  /// Where frames not built yet may come from instead of a replay (the mesh
  /// cache: Editor::load keeps a FrameLoader for it): asked with a frame's
  /// timeline index for its start and current mesh, only while neither the
  /// frame nor a frame its start copies was changed since this document was
  /// made (so what the source knows is still that frame); false: replayed.
  using FrameSource = std::function<bool(int index, std::shared_ptr<const TriangleMesh>& start,
                                         std::shared_ptr<const TriangleMesh>& current)>;
  void set_frame_source(FrameSource source) { source_ = std::move(source); }
  const SculptOptions& options() const { return options_; }

  int frame_count() const { return static_cast<int>(session_.frames.size()); }
  /// Position (in session().frames) of the frame operations go to; -1 if none.
  int current_frame() const { return current_; }
  /// Throws Error when pos is not a frame position.
  void set_current_frame(int pos);

  /// Adds a frame at timeline `index` (>= 0, not used yet) and makes it
  /// current; returns its position. Throws Error for a used or negative index,
  /// a copy source that is not an earlier frame, or an unusable mesh.
  int add_frame_from_base(int index);
  int add_frame_copy(int index, int source_index);
  int add_frame_from_mesh(int index, const TriangleMesh& mesh);

  /// Removes the frames with these timeline indices as one step (e.g. undoing
  /// a group of added in-betweens) and returns them, in timeline order, with
  /// their start, operations and stored mesh, for insert_frames() to put back.
  /// The current frame stays when it is not removed, else the nearest earlier
  /// frame becomes current (-1 when none is left). Throws Error, changing
  /// nothing, for an index that is not a frame (or given twice) or when a
  /// frame that stays copies a removed one.
  std::vector<Keyframe> remove_frames(const std::vector<int>& indices);
  /// Inserts keyframes (e.g. what remove_frames() returned) as one step: each
  /// shows its stored mesh or replays its operations on its start. The current
  /// frame stays (by timeline index; the first inserted one when there was
  /// none). Throws Error, changing nothing, for a used or repeated index, a
  /// copy start that is not an earlier frame, a missing start mesh, or an
  /// operation id that is used already.
  std::vector<int> insert_frames(std::vector<Keyframe> frames);

  /// Changes the engine settings (e.g. the dynamic-topology detail) and
  /// rebuilds every frame with them, so the invariant below keeps holding:
  /// a session replays with one set of options. Drops the stored meshes'
  /// references and every undo history, as replay_all().
  void set_options(const SculptOptions& options);

  /// The live mesh of frames[pos] (the current frame's, without pos).
  const SculptMesh& mesh(int pos) const;
  const SculptMesh& mesh() const { return mesh(current_); }
  /// Takes the live mesh's dirty ranges (for a renderer) of frames[pos].
  DirtyRanges take_dirty(int pos);

  /// Applies `op` to the current frame and records it as one undo step. An id
  /// of 0 (or one already used) is replaced by a fresh one; the origin is kept.
  /// With options().symmetry set, a stroke is recorded as itself plus its
  /// mirrored copies (one undo step), so the session replays without the
  /// setting. Returns the ids recorded. Throws Error (recording nothing, the
  /// mesh unchanged) for invalid input or when there is no current frame.
  std::vector<StrokeId> apply(Operation op);

  /// Bytes held by the current frame's undo and redo steps.
  std::size_t history_bytes() const;
  /// Bytes held by every frame's undo and redo steps.
  std::size_t history_bytes_all() const;
  /// Drops the oldest undo steps (over all frames, oldest first) until every
  /// frame's steps hold at most `max_bytes`; returns how many were dropped.
  /// The frames keep their shapes; they can no longer undo past that point.
  std::size_t drop_oldest_history(std::size_t max_bytes);

  bool can_undo() const;
  bool can_redo() const;
  /// Undoes / redoes the last step of the current frame; false when none.
  bool undo();
  bool redo();
  /// Operations in the step undo() would undo now (0 when there is none).
  std::size_t undo_size() const;
  /// Undo without history: removes the current frame's last `n` operations
  /// as one step (redo() puts them back) and rebuilds the frame by replay.
  /// For a journal replayed onto a file that holds no undo history (an
  /// autosave): "undo" there names a step made before the file was written.
  /// False, changing nothing, when the frame has fewer than n operations.
  bool undo_by_replay(std::size_t n);

  /// Rebuilds every frame from its start shape and operations (drops the
  /// stored meshes' references and every undo history).
  void replay_all();

private:
  struct Step {
    std::vector<MeshChange> changes;
    std::vector<Operation> ops;
    std::uint64_t seq = 0;  // when it was made (or redone): the oldest are dropped first
  };
  struct Live {
    std::unique_ptr<SculptMesh> mesh;
    bool stale = true;      // must be rebuilt from start + operations
    bool synced = false;    // Keyframe::current_mesh matches the live mesh
    bool from_stored = false;
    bool prebuilt = false;  // current_mesh is the replay already (see the constructor)
    bool pristine = false;  // neither it nor its start chain changed since construction (FrameSource)
    std::vector<Step> undo, redo;
    // The current shape in shared blocks (meaningful while synced; the
    // Keyframe's current_mesh may then be null), and the last full mesh made
    // of it, reused while someone (a snapshot, a worker) still holds it.
    std::shared_ptr<const BlockMesh> kept;
    mutable std::weak_ptr<const TriangleMesh> made;
  };

  mutable Session session_;
  mutable std::vector<Live> live_;
  SculptOptions options_;
  int current_ = -1;
  StrokeId next_id_ = 1;
  std::uint64_t step_seq_ = 0;
  FrameSource source_;
  bool share_ = true;
  void try_source(int pos) const;
  int copy_source(int pos) const;
  std::shared_ptr<const TriangleMesh> current_shape(int pos) const;
  std::shared_ptr<const TriangleMesh> start_shape(int pos) const;
  bool hot(int pos) const;
  bool deferred(int pos) const;
  void keep(int pos) const;
  void trim() const;
  static void unsync(Live& l);

  void require_frame(int pos) const;
  int insert_frame(Keyframe f);
  void ensure_live(int pos) const;
  void rebuild(int pos, bool use_stored) const;
  void sync(int pos) const;
  void mark_dependents_stale(int pos);
  void drop_stored_mesh(int pos);
  std::vector<StrokeId> apply_step(Step& step, std::vector<Operation> ops);
};

}  // namespace autosculpt
