#include "autosculpt/sculpt/sculpt_document.h"

#include <algorithm>
#include <string>

#include "autosculpt/core/error.h"

namespace autosculpt {

namespace {
inline std::size_t z(int i) { return static_cast<std::size_t>(i); }
}  // namespace

void SculptDocument::unsync(Live& l) {
  l.synced = false;
  l.kept.reset();  // the shape it held is no longer the frame's
  l.made.reset();
}

SculptDocument::SculptDocument(Session session, const SculptOptions& options, const std::vector<bool>& replayed,
                               const std::vector<std::shared_ptr<const BlockMesh>>& kept)
    : session_(std::move(session)), options_(options) {
  live_.resize(session_.frames.size());
  for (std::size_t i = 0; i < session_.frames.size(); ++i) {
    const Keyframe& f = session_.frames[i];
    if (f.start.kind == StartShape::Kind::Copy) {
      bool earlier = false;
      for (std::size_t j = 0; j < i; ++j) earlier = earlier || session_.frames[j].index == f.start.copy_of;
      if (!earlier)
        throw Error("", "frames[" + std::to_string(i) + "].start.copy",
                    "frame " + std::to_string(f.start.copy_of) + " is not an earlier frame");
    }
    live_[i].from_stored = f.mesh.present() && f.mesh.mesh != nullptr;
    const bool given = i < replayed.size() && replayed[i] && !live_[i].from_stored;
    const bool blocks = i < kept.size() && kept[i] && !f.current_mesh;
    // Its start: given, the base, its explicit mesh, or the shape of the
    // frame it copies when that one is given too.
    const int src = copy_source(static_cast<int>(i));
    const bool start = f.start_mesh || f.start.kind == StartShape::Kind::Base ||
                       (f.start.kind == StartShape::Kind::Mesh && f.start.mesh.mesh) ||
                       (f.start.kind == StartShape::Kind::Copy && src >= 0 && live_[z(src)].prebuilt);
    live_[i].prebuilt = given && (f.current_mesh || blocks) && start;
    if (live_[i].prebuilt && blocks) live_[i].kept = kept[i];
    live_[i].synced = live_[i].prebuilt;
    live_[i].pristine = true;
  }
  next_id_ = session_.next_id();
  current_ = session_.frames.empty() ? -1 : static_cast<int>(session_.frames.size()) - 1;
  trim();
}

SculptDocument::~SculptDocument() = default;
SculptDocument::SculptDocument(SculptDocument&&) noexcept = default;
SculptDocument& SculptDocument::operator=(SculptDocument&&) noexcept = default;

void SculptDocument::require_frame(int pos) const {
  if (pos < 0 || pos >= frame_count())
    throw Error("sculpt document: no frame at position " + std::to_string(pos));
}

void SculptDocument::set_current_frame(int pos) {
  require_frame(pos);
  current_ = pos;
  trim();
}

int SculptDocument::copy_source(int pos) const {
  const Keyframe& f = session_.frames[z(pos)];
  if (f.start.kind != StartShape::Kind::Copy) return -1;
  for (int j = 0; j < pos; ++j)
    if (session_.frames[z(j)].index == f.start.copy_of) return j;
  return -1;
}

bool SculptDocument::hot(int pos) const {
  // The shown frame, the one before it (the predictors' source) and the one
  // it copies (its replay's start) keep full meshes: they are read at every
  // stroke and suggestion, and their objects' identity keys the predictors' caches.
  return current_ >= 0 && (pos == current_ || pos == current_ - 1 || pos == copy_source(current_));
}

std::shared_ptr<const TriangleMesh> SculptDocument::current_shape(int pos) const {
  sync(pos);
  Keyframe& f = session_.frames[z(pos)];
  if (f.current_mesh) return f.current_mesh;
  Live& l = live_[z(pos)];
  if (!l.kept) throw Error("", "frames[" + std::to_string(pos) + "]", "the current mesh is not loaded");
  std::shared_ptr<const TriangleMesh> m = l.made.lock();
  if (!m) {
    m = std::make_shared<const TriangleMesh>(l.kept->to_triangle_mesh());
    l.made = m;
  }
  return m;
}

std::shared_ptr<const TriangleMesh> SculptDocument::start_shape(int pos) const {
  const Keyframe& f = session_.frames[z(pos)];
  if (f.start_mesh) return f.start_mesh;
  switch (f.start.kind) {
    case StartShape::Kind::Base: return session_.base_mesh();
    case StartShape::Kind::Mesh: return f.start.mesh.mesh;
    case StartShape::Kind::Copy: break;
  }
  const int src = copy_source(pos);
  if (src < 0) throw Error("", "frames[" + std::to_string(pos) + "].start.copy", "not an earlier frame");
  return current_shape(src);
}

void SculptDocument::keep(int pos) const {
  Keyframe& f = session_.frames[z(pos)];
  Live& l = live_[z(pos)];
  if (l.kept || !l.synced || l.from_stored || !f.current_mesh) return;
  const int src = copy_source(pos);
  const BlockMesh* like = nullptr;
  if (src >= 0 && live_[z(src)].synced) {
    keep(src);
    like = live_[z(src)].kept.get();
  }
  if (f.operations.empty()) {
    // A copy nothing changed is the very same shape; from the base or an
    // explicit mesh the shape is that mesh, held anyway.
    if (like && *like == *f.current_mesh) l.kept = live_[z(src)].kept;
    return;
  }
  l.kept = std::make_shared<const BlockMesh>(*f.current_mesh, like);
}

void SculptDocument::trim() const {
  if (!share_) return;
  for (int pos = 0; pos < frame_count(); ++pos) {
    if (hot(pos)) continue;
    Keyframe& f = session_.frames[z(pos)];
    Live& l = live_[z(pos)];
    keep(pos);
    if (!l.synced || !l.kept) continue;
    if (f.current_mesh) {
      l.made = f.current_mesh;
      f.current_mesh.reset();
    }
    // The start is known without work (the base, an explicit mesh, or the
    // shape of a copied frame that is synced): made again when needed.
    const int src = copy_source(pos);
    if (f.start_mesh && (src < 0 || live_[z(src)].synced)) f.start_mesh.reset();
  }
}

bool SculptDocument::deferred(int pos) const {
  const Live& l = live_[z(pos)];
  return pos == current_ && !l.synced && l.mesh && !l.stale && !l.from_stored &&
         !session_.frames[z(pos)].operations.empty();
}

std::shared_ptr<const BlockMesh> SculptDocument::kept_shape(int pos) const {
  require_frame(pos);
  const Live& l = live_[z(pos)];
  return l.synced && !session_.frames[z(pos)].current_mesh ? l.kept : nullptr;
}

void SculptDocument::set_shape_sharing(bool on) {
  share_ = on;
  if (on) {
    trim();
    return;
  }
  for (int pos = 0; pos < frame_count(); ++pos) {
    Live& l = live_[z(pos)];
    if (!l.synced) continue;
    Keyframe& f = session_.frames[z(pos)];
    if (!f.current_mesh && l.kept) f.current_mesh = current_shape(pos);
    if (!f.start_mesh) f.start_mesh = start_shape(pos);
    l.kept.reset();
    l.made.reset();
  }
}

void SculptDocument::rebuild(int pos, bool use_stored) const {
  Keyframe& f = session_.frames[z(pos)];
  Live& l = live_[z(pos)];
  std::shared_ptr<const TriangleMesh> start;
  if (l.prebuilt) start = start_shape(pos);
  else switch (f.start.kind) {
    case StartShape::Kind::Base: start = session_.base_mesh(); break;
    case StartShape::Kind::Copy: {
      int src = -1;
      for (int j = 0; j < pos; ++j)
        if (session_.frames[z(j)].index == f.start.copy_of) src = j;
      if (src < 0)
        throw Error("", "frames[" + std::to_string(pos) + "].start.copy", "not an earlier frame");
      start = current_shape(src);
      // The source was built only to be copied (nobody sculpts it, no
      // history): keep its shape, not its engine mesh, as a frame loaded from
      // the cache (shown again, it is rebuilt from that shape; edited, replayed).
      Live& sl = live_[z(src)];
      if (src != current_ && sl.mesh && sl.synced && !sl.from_stored && sl.undo.empty() && sl.redo.empty()) {
        sl.mesh.reset();
        sl.prebuilt = true;
        sl.stale = true;
      }
      break;
    }
    case StartShape::Kind::Mesh: start = f.start.mesh.mesh; break;
  }
  if (!start) throw Error("", "frames[" + std::to_string(pos) + "].start", "the start mesh is not loaded");
  f.start_mesh = start;
  std::unique_ptr<SculptMesh> m;
  if (l.prebuilt) {
    // current_mesh is this frame's replay already (the mesh cache): shown as
    // it is; apply() replays the frame before its first edit.
    m = std::make_unique<SculptMesh>(*current_shape(pos));
  } else if (use_stored && f.mesh.present() && f.mesh.mesh) {
    m = std::make_unique<SculptMesh>(*f.mesh.mesh);
  } else {
    m = std::make_unique<SculptMesh>(*start);
    m->set_dirty_tracking(false);
    for (std::size_t k = 0; k < f.operations.size(); ++k) {
      try {
        apply_operation(*m, f.operations[k], options_);
      } catch (const Error& e) {
        throw Error("", "frames[" + std::to_string(pos) + "].operations[" + std::to_string(k) + "]",
                    e.message());
      }
    }
    m->set_dirty_tracking(true);
  }
  l.mesh = std::move(m);
  l.undo.clear();
  l.redo.clear();
  l.stale = false;
  if (!l.prebuilt) unsync(l);
  // The shown frame built at the end of its copy chain: the frames replayed
  // on the way keep their shapes in blocks, not as full meshes.
  if (pos == current_) trim();
}

void SculptDocument::try_source(int pos) const {
  Live& l = live_[z(pos)];
  if (!source_ || !l.pristine || l.prebuilt || l.from_stored || l.mesh) return;
  Keyframe& f = session_.frames[z(pos)];
  std::shared_ptr<const TriangleMesh> start, current;
  if (!source_(f.index, start, current) || !start || !current) return;
  f.start_mesh = std::move(start);
  f.current_mesh = std::move(current);
  l.kept.reset();
  l.made.reset();
  l.prebuilt = true;
  l.synced = true;
}

void SculptDocument::ensure_live(int pos) const {
  Live& l = live_[z(pos)];
  if (!l.mesh || l.stale) {
    try_source(pos);
    rebuild(pos, l.from_stored);
  }
}

void SculptDocument::sync(int pos) const {
  Live& l = live_[z(pos)];
  try_source(pos);
  if (l.prebuilt && l.synced) return;  // no live mesh needed to know the shape (stale here only means none built yet)
  ensure_live(pos);
  if (l.synced) return;
  Keyframe& f = session_.frames[z(pos)];
  // The same shapes replay_session() gives: the stored mesh, the start shape
  // itself for a frame without operations, else the replayed mesh.
  l.kept.reset();
  l.made.reset();
  if (l.from_stored) f.current_mesh = f.mesh.mesh;
  else if (f.operations.empty()) f.current_mesh = start_shape(pos);
  else f.current_mesh = std::make_shared<const TriangleMesh>(l.mesh->to_triangle_mesh());
  l.synced = true;
}

const Session& SculptDocument::session() const {
  // Build first (building the shown frame's chain keeps the others in
  // blocks), then hold every frame's full mesh.
  for (int pos = 0; pos < frame_count(); ++pos) sync(pos);
  for (int pos = 0; pos < frame_count(); ++pos) {
    Keyframe& f = session_.frames[z(pos)];
    f.current_mesh = current_shape(pos);
    f.start_mesh = start_shape(pos);
  }
  return session_;
}

bool SculptDocument::frame_built(int pos) const {
  require_frame(pos);
  const Live& l = live_[z(pos)];
  // A prebuilt frame (its replay given at construction) has no live mesh until shown, but its shape is known.
  return (l.prebuilt && l.synced) || (!l.stale && l.mesh);
}

Session SculptDocument::built_frames(std::vector<FrameShape>* shapes) const {
  // A frame is copied with meshes when it and every frame its start depends on are built.
  std::vector<bool> ok(session_.frames.size(), false);
  for (int pos = 0; pos < frame_count(); ++pos) {
    const Keyframe& f = session_.frames[z(pos)];
    bool start_ok = f.start.kind != StartShape::Kind::Copy;
    if (!start_ok)
      for (int j = 0; j < pos; ++j)
        if (session_.frames[z(j)].index == f.start.copy_of) start_ok = ok[z(j)];
    ok[z(pos)] = start_ok && frame_built(pos);
    if (!ok[z(pos)]) continue;
    if (shapes && deferred(pos)) continue;  // its engine mesh's arrays go instead (below)
    sync(pos);
    // The frames read at every request keep full meshes (the same objects
    // from one request to the next); the others go as shared blocks.
    Keyframe& k = session_.frames[z(pos)];
    if (!shapes || hot(pos) || !kept_shape(pos)) {
      if (!k.current_mesh && hot(pos)) k.current_mesh = current_shape(pos);
      if (!k.start_mesh && hot(pos)) k.start_mesh = start_shape(pos);
    }
  }
  Session copy = session_;
  if (shapes) shapes->assign(copy.frames.size(), FrameShape());
  for (std::size_t i = 0; i < copy.frames.size(); ++i) {
    Keyframe& k = copy.frames[i];
    if (!ok[i]) {
      k.start_mesh.reset();
      k.current_mesh.reset();
      continue;
    }
    const int pos = static_cast<int>(i);
    if (shapes && kept_shape(pos)) {
      (*shapes)[i].blocks = kept_shape(pos);
      k.start_mesh.reset();
      continue;
    }
    if (shapes && deferred(pos)) {
      // The frame being sculpted: a copy of its arrays (cheap) instead of its
      // converted mesh (normals recomputed over the whole mesh: not cheap).
      const SculptMesh& m = *live_[i].mesh;
      (*shapes)[i].positions = std::make_shared<const std::vector<Vec3>>(m.positions());
      (*shapes)[i].corners = std::make_shared<const std::vector<int32_t>>(m.corner_vertices());
      k.current_mesh.reset();
      if (!k.start_mesh) k.start_mesh = start_shape(pos);
      continue;
    }
    if (!k.current_mesh) k.current_mesh = current_shape(pos);
    if (!k.start_mesh) k.start_mesh = start_shape(pos);
  }
  return copy;
}

const SculptMesh& SculptDocument::mesh(int pos) const {
  require_frame(pos);
  ensure_live(pos);
  return *live_[z(pos)].mesh;
}

DirtyRanges SculptDocument::take_dirty(int pos) {
  require_frame(pos);
  ensure_live(pos);
  return live_[z(pos)].mesh->take_dirty();
}

void SculptDocument::mark_dependents_stale(int pos) {
  const int index = session_.frames[z(pos)].index;
  for (int q = pos + 1; q < frame_count(); ++q) {
    const Keyframe& f = session_.frames[z(q)];
    if (f.start.kind == StartShape::Kind::Copy && f.start.copy_of == index) {
      live_[z(q)].prebuilt = false;
      live_[z(q)].pristine = false;
      live_[z(q)].stale = true;
      unsync(live_[z(q)]);
      mark_dependents_stale(q);
    }
  }
}

void SculptDocument::drop_stored_mesh(int pos) {
  Live& l = live_[z(pos)];
  if (!l.from_stored) return;
  session_.frames[z(pos)].mesh = MeshRef();
  l.from_stored = false;
  rebuild(pos, false);
}

int SculptDocument::insert_frame(Keyframe f) {
  if (f.index < 0) throw Error("sculpt document: a frame index must be >= 0");
  if (session_.find_frame(f.index) >= 0)
    throw Error("sculpt document: frame " + std::to_string(f.index) + " exists already");
  auto it = std::upper_bound(session_.frames.begin(), session_.frames.end(), f.index,
                             [](int i, const Keyframe& k) { return i < k.index; });
  const int pos = static_cast<int>(it - session_.frames.begin());
  session_.frames.insert(it, std::move(f));
  live_.insert(live_.begin() + pos, Live());
  session_.invalidate_all();
  current_ = pos;
  ensure_live(pos);
  trim();
  return pos;
}

int SculptDocument::add_frame_from_base(int index) {
  Keyframe f;
  f.index = index;
  f.start.kind = StartShape::Kind::Base;
  return insert_frame(std::move(f));
}

int SculptDocument::add_frame_copy(int index, int source_index) {
  const int src = session_.find_frame(source_index);
  if (src < 0 || source_index >= index)
    throw Error("sculpt document: frame " + std::to_string(index) + " can only copy an earlier frame, not " +
                std::to_string(source_index));
  Keyframe f;
  f.index = index;
  f.start.kind = StartShape::Kind::Copy;
  f.start.copy_of = source_index;
  return insert_frame(std::move(f));
}

int SculptDocument::add_frame_from_mesh(int index, const TriangleMesh& mesh) {
  const std::string problem = mesh.check();
  if (!problem.empty()) throw Error("sculpt document: the frame mesh is unusable: " + problem);
  if (mesh.empty()) throw Error("sculpt document: the frame mesh has no triangles");
  Keyframe f;
  f.index = index;
  f.start.kind = StartShape::Kind::Mesh;
  f.start.mesh.kind = MeshRef::Kind::Inline;
  TriangleMesh copy = mesh;
  if (copy.normals.size() != copy.positions.size()) copy.compute_vertex_normals();
  f.start.mesh.mesh = std::make_shared<const TriangleMesh>(std::move(copy));
  return insert_frame(std::move(f));
}

std::vector<StrokeId> SculptDocument::apply_step(Step& step, std::vector<Operation> ops) {
  Live& l = live_[z(current_)];
  SculptMesh& m = *l.mesh;
  SculptOptions o = options_;
  o.symmetry = kSymmetryNone;  // mirrored copies are explicit operations
  Keyframe& f = session_.frames[z(current_)];
  std::vector<StrokeId> ids;
  for (Operation& op : ops) {
    m.begin_change();
    try {
      apply_operation(m, op, o);
    } catch (...) {
      m.undo(m.end_change());
      for (auto it = step.changes.rbegin(); it != step.changes.rend(); ++it) m.undo(*it);
      for (std::size_t k = 0; k < step.changes.size(); ++k) f.operations.pop_back();
      step.changes.clear();
      session_.reindex();
      throw;
    }
    step.changes.push_back(m.end_change());
    ids.push_back(operation_id(op));
    f.operations.push_back(op);
  }
  step.ops = std::move(ops);
  session_.reindex();
  l.pristine = false;
  l.prebuilt = false;  // the live mesh is the truth from now on
  unsync(l);
  mark_dependents_stale(current_);
  return ids;
}

std::vector<StrokeId> SculptDocument::apply(Operation op) {
  if (current_ < 0) throw Error("sculpt document: there is no frame to sculpt; add one first");
  if (const Stroke* s = std::get_if<Stroke>(&op)) validate_stroke(*s);
  else validate_manipulation(std::get<Manipulation>(op));
  ensure_live(current_);
  if (live_[z(current_)].prebuilt) {
    // The cached mesh has the replay's shape, but not the engine state a
    // replay leaves (adjacency order, octree), which later dynamic topology
    // depends on: sculpt on from a real replay of this frame (its start is
    // exact), so the session keeps replaying bit for bit.
    Live& l = live_[z(current_)];
    std::unique_ptr<SculptMesh> shown = std::move(l.mesh);
    l.prebuilt = false;
    rebuild(current_, false);
    // Same positions and triangles (the usual case: the cache is the replay):
    // keep the object a renderer already shows, so the stroke uploads only
    // what it changes. The normals a renderer has are then the recomputed
    // ones, which differ from the engine's incrementally refreshed ones by
    // rounding only (measured: 3.5e-16), until the vertices are touched.
    if (shown && shown->positions() == l.mesh->positions() &&
        shown->corner_vertices() == l.mesh->corner_vertices()) {
      l.mesh->take_dirty();
      *shown = std::move(*l.mesh);
      l.mesh = std::move(shown);
    }
  }
  drop_stored_mesh(current_);
  std::vector<Operation> ops;
  const std::vector<StrokeId> used = session_.operation_ids();
  next_id_ = std::max(next_id_, session_.next_id());
  auto fresh_id = [&](StrokeId id) {
    if (id > 0 && std::find(used.begin(), used.end(), id) == used.end()) {
      next_id_ = std::max(next_id_, id + 1);
      return id;
    }
    return next_id_++;
  };
  if (Stroke* s = std::get_if<Stroke>(&op)) {
    s->id = fresh_id(s->id);
    ops.push_back(*s);
    for (uint8_t mk = 1; mk < 8; ++mk) {
      if ((mk & options_.symmetry) != mk) continue;
      Stroke mirrored = mirrored_stroke(*s, mk);
      mirrored.id = next_id_++;
      ops.push_back(std::move(mirrored));
    }
  } else {
    Manipulation& mp = std::get<Manipulation>(op);
    mp.id = fresh_id(mp.id);
    ops.push_back(mp);
  }
  Step step;
  std::vector<StrokeId> ids = apply_step(step, std::move(ops));
  Live& l = live_[z(current_)];
  step.seq = ++step_seq_;
  l.undo.push_back(std::move(step));
  l.redo.clear();
  return ids;
}

std::size_t SculptDocument::history_bytes() const {
  if (current_ < 0) return 0;
  std::size_t b = 0;
  for (const Step& s : live_[z(current_)].undo)
    for (const MeshChange& c : s.changes) b += c.memory_bytes();
  for (const Step& s : live_[z(current_)].redo) b += s.ops.size() * sizeof(Operation);
  return b;
}

namespace {
template <class StepT>
std::size_t step_bytes(const StepT& s) {
  std::size_t b = s.ops.size() * sizeof(Operation);
  for (const MeshChange& c : s.changes) b += c.memory_bytes();
  return b;
}
}  // namespace

std::size_t SculptDocument::history_bytes_all() const {
  std::size_t b = 0;
  for (const Live& l : live_) {
    for (const Step& s : l.undo) b += step_bytes(s);
    for (const Step& s : l.redo) b += step_bytes(s);
  }
  return b;
}

std::size_t SculptDocument::drop_oldest_history(std::size_t max_bytes) {
  std::size_t total = history_bytes_all(), dropped = 0;
  while (total > max_bytes) {
    Live* oldest = nullptr;
    for (Live& l : live_)
      if (!l.undo.empty() && (!oldest || l.undo.front().seq < oldest->undo.front().seq)) oldest = &l;
    if (!oldest) break;  // only redo steps left
    total -= std::min(total, step_bytes(oldest->undo.front()));
    oldest->undo.erase(oldest->undo.begin());
    ++dropped;
  }
  return dropped;
}

bool SculptDocument::can_undo() const {
  return current_ >= 0 && !live_[z(current_)].undo.empty() && !live_[z(current_)].stale;
}

bool SculptDocument::can_redo() const {
  return current_ >= 0 && !live_[z(current_)].redo.empty() && !live_[z(current_)].stale;
}

bool SculptDocument::undo() {
  if (!can_undo()) return false;
  Live& l = live_[z(current_)];
  Step step = std::move(l.undo.back());
  l.undo.pop_back();
  for (auto it = step.changes.rbegin(); it != step.changes.rend(); ++it) l.mesh->undo(*it);
  Keyframe& f = session_.frames[z(current_)];
  for (std::size_t k = 0; k < step.ops.size(); ++k) f.operations.pop_back();
  step.changes.clear();
  l.redo.push_back(std::move(step));
  unsync(l);
  l.pristine = false;
  session_.reindex();
  mark_dependents_stale(current_);
  return true;
}

std::size_t SculptDocument::undo_size() const {
  if (!can_undo()) return 0;
  return live_[z(current_)].undo.back().ops.size();
}

bool SculptDocument::undo_by_replay(std::size_t n) {
  if (current_ < 0 || n == 0) return false;
  Keyframe& f = session_.frames[z(current_)];
  if (f.operations.size() < n) return false;
  Live& l = live_[z(current_)];
  Step step;
  step.ops.assign(f.operations.end() - static_cast<std::ptrdiff_t>(n), f.operations.end());
  f.operations.resize(f.operations.size() - n);
  drop_stored_mesh(current_);
  std::vector<Step> redo = std::move(l.redo), undo = std::move(l.undo);
  l.prebuilt = false;
  l.pristine = false;
  try {
    rebuild(current_, false);
  } catch (...) {
    f.operations.insert(f.operations.end(), step.ops.begin(), step.ops.end());
    l.stale = true;
    throw;
  }
  l.undo = std::move(undo);  // older steps (none, when called as documented) stay undoable
  l.redo = std::move(redo);
  l.redo.push_back(std::move(step));
  unsync(l);
  session_.reindex();
  mark_dependents_stale(current_);
  return true;
}

bool SculptDocument::redo() {
  if (!can_redo()) return false;
  Live& l = live_[z(current_)];
  Step step = std::move(l.redo.back());
  l.redo.pop_back();
  std::vector<Operation> ops = std::move(step.ops);
  step = Step();
  apply_step(step, std::move(ops));
  step.seq = ++step_seq_;
  live_[z(current_)].undo.push_back(std::move(step));
  return true;
}

std::vector<Keyframe> SculptDocument::remove_frames(const std::vector<int>& indices) {
  std::vector<int> doomed;  // positions
  for (int index : indices) {
    const int pos = session_.find_frame(index);
    if (pos < 0) throw Error("sculpt document: no frame " + std::to_string(index) + " to remove");
    if (std::find(doomed.begin(), doomed.end(), pos) != doomed.end())
      throw Error("sculpt document: frame " + std::to_string(index) + " is named twice");
    doomed.push_back(pos);
  }
  std::sort(doomed.begin(), doomed.end());
  auto removed = [&](int pos) { return std::binary_search(doomed.begin(), doomed.end(), pos); };
  for (int q = 0; q < frame_count(); ++q) {
    const Keyframe& f = session_.frames[z(q)];
    if (removed(q) || f.start.kind != StartShape::Kind::Copy) continue;
    const int src = session_.find_frame(f.start.copy_of);
    if (removed(src))
      throw Error("sculpt document: frame " + std::to_string(f.index) + " copies frame " +
                  std::to_string(f.start.copy_of) + ", which cannot be removed while it stays");
  }
  for (int pos : doomed) sync(pos);
  for (int pos : doomed) {  // current_mesh up to date in what is returned
    Keyframe& f = session_.frames[z(pos)];
    f.current_mesh = current_shape(pos);
    f.start_mesh = start_shape(pos);
  }
  const int current_index = current_ >= 0 ? session_.frames[z(current_)].index : -1;
  std::vector<Keyframe> out;
  for (auto it = doomed.rbegin(); it != doomed.rend(); ++it) {
    out.insert(out.begin(), std::move(session_.frames[z(*it)]));
    session_.frames.erase(session_.frames.begin() + *it);
    live_.erase(live_.begin() + *it);
  }
  session_.invalidate_all();
  session_.reindex();
  current_ = -1;
  for (int pos = 0; pos < frame_count(); ++pos)
    if (session_.frames[z(pos)].index <= current_index) current_ = pos;
  if (current_ < 0 && frame_count() > 0) current_ = 0;
  trim();
  return out;
}

std::vector<int> SculptDocument::insert_frames(std::vector<Keyframe> frames) {
  // Check everything first: a refused insertion changes nothing.
  std::vector<int> indices;
  std::vector<StrokeId> ids = session_.operation_ids();
  std::sort(frames.begin(), frames.end(), [](const Keyframe& a, const Keyframe& b) { return a.index < b.index; });
  for (const Keyframe& f : frames) {
    if (f.index < 0) throw Error("sculpt document: a frame index must be >= 0");
    if (session_.find_frame(f.index) >= 0 || std::find(indices.begin(), indices.end(), f.index) != indices.end())
      throw Error("sculpt document: frame " + std::to_string(f.index) + " exists already");
    if (f.start.kind == StartShape::Kind::Copy) {
      const bool earlier = f.start.copy_of < f.index &&
                           (session_.find_frame(f.start.copy_of) >= 0 ||
                            std::find(indices.begin(), indices.end(), f.start.copy_of) != indices.end());
      if (!earlier)
        throw Error("sculpt document: frame " + std::to_string(f.index) + " can only copy an earlier frame, not " +
                    std::to_string(f.start.copy_of));
    }
    if (f.start.kind == StartShape::Kind::Mesh && !f.start.mesh.mesh)
      throw Error("sculpt document: frame " + std::to_string(f.index) + " has no start mesh");
    for (const Operation& op : f.operations) {
      const StrokeId id = operation_id(op);
      if (std::find(ids.begin(), ids.end(), id) != ids.end())
        throw Error("sculpt document: frame " + std::to_string(f.index) + ": operation id " + std::to_string(id) +
                    " is used already");
      ids.push_back(id);
    }
    indices.push_back(f.index);
  }
  const int current_index = current_ >= 0 ? session_.frames[z(current_)].index : -1;
  for (Keyframe& f : frames) {
    auto it = std::upper_bound(session_.frames.begin(), session_.frames.end(), f.index,
                               [](int i, const Keyframe& k) { return i < k.index; });
    const int pos = static_cast<int>(it - session_.frames.begin());
    Live l;
    l.from_stored = f.mesh.present() && f.mesh.mesh != nullptr;
    f.current_mesh.reset();
    f.start_mesh.reset();
    session_.frames.insert(it, std::move(f));
    live_.insert(live_.begin() + pos, std::move(l));
  }
  session_.invalidate_all();
  session_.reindex();
  next_id_ = std::max(next_id_, session_.next_id());
  const int keep = current_index >= 0 ? current_index : indices.front();
  current_ = session_.find_frame(keep);
  trim();
  return indices;
}

void SculptDocument::set_options(const SculptOptions& options) {
  options_ = options;
  replay_all();
}

void SculptDocument::replay_all() {
  for (int pos = 0; pos < frame_count(); ++pos) {
    session_.frames[z(pos)].mesh = MeshRef();
    live_[z(pos)].from_stored = false;
    live_[z(pos)].prebuilt = false;
    live_[z(pos)].pristine = false;
    live_[z(pos)].stale = true;
    unsync(live_[z(pos)]);
  }
  for (int pos = 0; pos < frame_count(); ++pos) ensure_live(pos);
  trim();
}

}  // namespace autosculpt
