#include "autosculpt/sculpt/frame_cache.h"

#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <system_error>

#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/io/mesh_cache_file.h"
#include "autosculpt/mesh/icosphere.h"

#ifndef AUTOSCULPT_VERSION_STRING
#define AUTOSCULPT_VERSION_STRING "unknown"
#endif

namespace autosculpt {

namespace fs = std::filesystem;

namespace {

inline std::size_t z(int i) { return static_cast<std::size_t>(i); }

void add_vec(Hasher& h, const Vec3& v) {
  h.add(v.x());
  h.add(v.y());
  h.add(v.z());
}

// Every field apply_operation() can read, bit for bit (ids and origins too:
// they do not change the shape, but an edit of them is rare and a miss is safe).
void add_operation(Hasher& h, const Operation& op) {
  if (const Stroke* s = std::get_if<Stroke>(&op)) {
    h.add_u64(0x5354524fu);
    h.add(static_cast<std::int64_t>(s->id));
    h.add(static_cast<int>(s->brush));
    h.add(static_cast<int>(s->mode));
    h.add(s->radius);
    h.add(s->strength);
    h.add(static_cast<int>(s->origin));
    h.add(s->has_strength);
    h.add(s->has_origin);
    h.add_u64(s->samples.size());
    for (const Sample& p : s->samples) {
      add_vec(h, p.p);
      add_vec(h, p.n);
      h.add(p.radius);
      h.add(p.pressure);
      h.add(static_cast<int>(p.brush));
      h.add((p.has_normal ? 1 : 0) | (p.has_pressure ? 2 : 0) | (p.has_radius ? 4 : 0));
    }
  } else {
    const Manipulation& m = std::get<Manipulation>(op);
    h.add_u64(0x4d414e49u);
    h.add(static_cast<std::int64_t>(m.id));
    h.add(static_cast<int>(m.op));
    add_vec(h, m.translation);
    add_vec(h, m.axis);
    h.add(m.angle);
    add_vec(h, m.factor);
    h.add(m.uniform_factor);
    h.add(m.center.has_value());
    if (m.center) add_vec(h, *m.center);
    h.add(static_cast<int>(m.origin));
  }
}

void add_options(Hasher& h, const SculptOptions& o) {
  h.add(o.dyntopo.enabled);
  h.add(static_cast<int>(o.dyntopo.mode));
  h.add(o.dyntopo.detail);
  h.add(o.dyntopo.collapse_ratio);
  h.add(o.dyntopo.relax);
  h.add(o.dyntopo.max_split_passes);
  h.add(o.dyntopo.region);
  h.add(static_cast<int>(o.symmetry));
  h.add(o.spacing);
  h.add(o.freeform_spacing);
  h.add(o.pressure_affects_radius);
  h.add(o.max_dabs);
}

// Every brush and a manipulation on a small sphere with `o`, hashed: changes
// when the engine's arithmetic changes (and the settings it reads).
std::uint64_t engine_probe(const SculptOptions& o) {
  Hasher h(0x70726f6265);
  try {
    SculptMesh mesh(make_icosphere(2));
    mesh.set_dirty_tracking(false);
    for (int b = 0; b < kBrushTypeCount; ++b) {
      Stroke s;
      s.id = b + 1;
      s.brush = static_cast<BrushType>(b);
      s.mode = default_mode(s.brush);
      s.radius = 0.35;
      s.strength = 0.6;
      const double phi = 0.7 * b;
      const Vec3 a(std::cos(phi), std::sin(phi), 0.3), c(std::cos(phi + 0.5), std::sin(phi + 0.5), -0.2);
      for (int i = 0; i < 6; ++i) {
        const double t = i / 5.0;
        Sample smp;
        smp.brush = s.brush;
        smp.radius = s.radius;
        smp.pressure = 1.0 - 0.1 * i;
        if (s.mode == StrokeMode::Freeform) {
          smp.n = a.normalized();
          smp.p = a.normalized() * (1.0 + 0.3 * t);
        } else {
          smp.n = ((1 - t) * a + t * c).normalized();
          smp.p = smp.n;
        }
        s.samples.push_back(smp);
      }
      apply_operation(mesh, s, o);
    }
    Manipulation m;
    m.op = ManipulationOp::Rotate;
    m.axis = Vec3(1, 2, 3).normalized();
    m.angle = 0.4;
    apply_operation(mesh, m, o);
    h.add_u64(hash_mesh(mesh.to_triangle_mesh()));
  } catch (const std::exception& e) {
    h.add(std::string_view(e.what()));
  }
  return h.value();
}

bool is_dir(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}
bool is_file(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

}  // namespace

std::string frame_cache_dir(const std::string& session_path) { return session_path + ".cache"; }
std::string frame_cache_file(const std::string& session_path, int index) {
  return frame_cache_dir(session_path) + "/frame-" + std::to_string(index) + ".mesh";
}

std::uint64_t engine_key(const SculptOptions& o) {
  Hasher h(0x656e67696e65);
  add_options(h, o);
  static std::mutex mu;
  static std::map<std::uint64_t, std::uint64_t> probes;  // options hash -> probe
  const std::uint64_t opts = h.value();
  std::uint64_t probe;
  {
    std::lock_guard<std::mutex> lock(mu);
    auto it = probes.find(opts);
    if (it == probes.end()) it = probes.emplace(opts, engine_probe(o)).first;
    probe = it->second;
  }
  h.add(std::string_view(AUTOSCULPT_VERSION_STRING));
  h.add(kSculptEngineRevision);
#ifdef __VERSION__
  h.add(std::string_view(__VERSION__));
#endif
  h.add_u64(probe);
  return h.value();
}

std::vector<std::uint64_t> frame_cache_keys(const Session& s, const SculptOptions& options,
                                            bool replay_stored_meshes) {
  const std::uint64_t engine = engine_key(options);
  std::vector<std::uint64_t> keys(s.frames.size(), 0);
  std::map<const TriangleMesh*, std::uint64_t> mesh_hashes;  // named meshes are shared
  auto mesh_key = [&](const std::shared_ptr<const TriangleMesh>& m) -> std::uint64_t {
    if (!m) return 0;
    auto it = mesh_hashes.find(m.get());
    if (it == mesh_hashes.end()) it = mesh_hashes.emplace(m.get(), hash_mesh(*m)).first;
    return it->second;
  };
  const std::uint64_t base = mesh_key(s.base_mesh());
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    const Keyframe& f = s.frames[i];
    if (f.mesh.present() && f.mesh.mesh && !replay_stored_meshes) {
      keys[i] = mesh_key(f.mesh.mesh);
      continue;
    }
    std::uint64_t start = 0;
    switch (f.start.kind) {
      case StartShape::Kind::Base: start = base; break;
      case StartShape::Kind::Copy:
        for (std::size_t j = 0; j < i; ++j)
          if (s.frames[j].index == f.start.copy_of) start = keys[j];
        break;
      case StartShape::Kind::Mesh: start = mesh_key(f.start.mesh.mesh); break;
    }
    if (f.operations.empty()) {
      keys[i] = start;
      continue;
    }
    Hasher h(0x6672616d65);
    h.add_u64(engine);
    h.add_u64(start);
    h.add_u64(f.operations.size());
    for (const Operation& op : f.operations) add_operation(h, op);
    keys[i] = h.value();
  }
  return keys;
}

std::string FrameCacheReport::summary(const std::string& session_path) const {
  if (!cache_present || misses.empty()) return "";
  std::string s = "mesh cache " + frame_cache_dir(session_path) + ": replayed " +
                  std::to_string(misses.size()) + (misses.size() == 1 ? " frame" : " frames") + " (";
  const std::size_t shown = std::min<std::size_t>(misses.size(), 4);
  for (std::size_t i = 0; i < shown; ++i)
    s += (i ? "; " : "") + std::string("frame ") + std::to_string(misses[i].first) + ": " + misses[i].second;
  if (misses.size() > shown) s += "; and " + std::to_string(misses.size() - shown) + " more";
  return s + ")";
}

FrameLoader::FrameLoader(Session& session, std::string session_path, const ReplayOptions& options,
                         bool use_cache)
    : s_(session), path_(std::move(session_path)), opt_(options), use_cache_(use_cache) {
  const std::size_t n = s_.frames.size();
  current_done_.assign(n, false);
  start_done_.assign(n, false);
  hit_.assign(n, false);
  // read_session() resolved frames without replaying them (manipulations
  // only): not shapes anyone should see. Frames not loaded stay null.
  for (Keyframe& f : s_.frames) {
    f.start_mesh.reset();
    f.current_mesh.reset();
  }
  report_.cache_present = use_cache_ && !path_.empty() && is_dir(frame_cache_dir(path_));
  if (report_.cache_present) keys_ = frame_cache_keys(s_, opt_.sculpt, opt_.replay_stored_meshes);
  else keys_.assign(n, 0);
}

int FrameLoader::copy_source(int pos) const {
  const Keyframe& f = s_.frames[z(pos)];
  for (int j = 0; j < pos; ++j)
    if (s_.frames[z(j)].index == f.start.copy_of) return j;
  throw Error("", "frames[" + std::to_string(pos) + "].start.copy",
              "frame " + std::to_string(f.start.copy_of) + " is not an earlier frame");
}

void FrameLoader::load_start(int pos) {
  if (start_done_[z(pos)]) return;
  Keyframe& f = s_.frames[z(pos)];
  switch (f.start.kind) {
    case StartShape::Kind::Base: f.start_mesh = s_.base_mesh(); break;
    case StartShape::Kind::Copy: {
      const int src = copy_source(pos);
      load_current(src);
      f.start_mesh = s_.frames[z(src)].current_mesh;
      break;
    }
    case StartShape::Kind::Mesh: f.start_mesh = f.start.mesh.mesh; break;
  }
  if (!f.start_mesh)
    throw Error("", "frames[" + std::to_string(pos) + "].start", "the start mesh is not loaded");
  start_done_[z(pos)] = true;
}

void FrameLoader::load(int pos) {
  load_current(pos);
  load_start(pos);
}

void FrameLoader::load_current(int pos) {
  if (pos < 0 || z(pos) >= s_.frames.size()) throw Error("frame loader: no frame at position " + std::to_string(pos));
  if (current_done_[z(pos)]) return;
  Keyframe& f = s_.frames[z(pos)];
  if (f.mesh.present() && f.mesh.mesh && !opt_.replay_stored_meshes) {
    f.current_mesh = f.mesh.mesh;
    ++report_.stored_or_start;
    current_done_[z(pos)] = true;
    return;
  }
  if (f.operations.empty()) {
    load_start(pos);
    f.current_mesh = f.start_mesh;
    ++report_.stored_or_start;
    current_done_[z(pos)] = true;
    return;
  }
  if (report_.cache_present) {
    const std::string file = frame_cache_file(path_, f.index);
    std::string why;
    if (!is_file(file)) {
      why = "not cached";
    } else {
      try {
        MeshCacheEntry e = decode_mesh_cache(read_file_bytes(file), file);
        if (e.key != keys_[z(pos)])
          why = "out of date (its operations, its start or the engine settings changed)";
        else if (e.frame_index != f.index)
          why = "the file is for frame " + std::to_string(e.frame_index);
        else {
          f.current_mesh = std::make_shared<const TriangleMesh>(std::move(e.mesh));
          hit_[z(pos)] = true;
          ++report_.from_cache;
          current_done_[z(pos)] = true;
          return;
        }
      } catch (const Error& e) {
        why = e.message();
      }
    }
    report_.misses.emplace_back(f.index, why);
  }
  load_start(pos);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    f.current_mesh =
        std::make_shared<const TriangleMesh>(replay_operations(*f.start_mesh, f.operations, opt_.sculpt));
  } catch (const Error& e) {
    throw Error("", "frames[" + std::to_string(pos) + "]." + e.path(), e.message());
  }
  report_.replay_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++report_.replayed;
  current_done_[z(pos)] = true;
}

void FrameLoader::release(int pos) {
  if (pos < 0 || z(pos) >= s_.frames.size()) throw Error("frame loader: no frame at position " + std::to_string(pos));
  s_.frames[z(pos)].start_mesh.reset();
  s_.frames[z(pos)].current_mesh.reset();
  current_done_[z(pos)] = start_done_[z(pos)] = false;
}

void FrameLoader::load_all() {
  for (int pos = 0; pos < static_cast<int>(s_.frames.size()); ++pos) load(pos);
}

FrameCacheWriteResult write_frame_cache(const Session& s, const std::string& session_path,
                                        const SculptOptions& options, const std::vector<bool>& skip,
                                        const std::vector<FrameShape>& shapes) {
  FrameCacheWriteResult r;
  const std::string dir = frame_cache_dir(session_path);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !is_dir(dir)) throw Error(dir, "", "cannot create the mesh cache folder: " + ec.message());
  const std::vector<std::uint64_t> keys = frame_cache_keys(s, options);
  std::set<std::string> keep;
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    const Keyframe& f = s.frames[i];
    if ((f.mesh.present() && f.mesh.mesh) || f.operations.empty()) continue;
    const std::string file = frame_cache_file(session_path, f.index);
    keep.insert(fs::path(file).filename().string());  // a frame not loaded keeps its file
    const FrameShape* shape = i < shapes.size() && shapes[i].present() ? &shapes[i] : nullptr;
    if (!f.current_mesh && !shape) continue;
    if (i < skip.size() && skip[i]) {
      ++r.up_to_date;
      continue;
    }
    if (is_file(file)) {  // a file that holds this key and is intact stays
      try {
        const MeshCacheEntry old = decode_mesh_cache(read_file_bytes(file), file);
        if (old.key == keys[i] && old.frame_index == f.index) {
          ++r.up_to_date;
          continue;
        }
      } catch (const Error&) {
      }
    }
    MeshCacheEntry e;
    e.frame_index = f.index;
    e.key = keys[i];
    e.mesh = f.current_mesh ? *f.current_mesh : shape->materialise();
    const std::string bytes = encode_mesh_cache(e);
    write_file_atomically(file, bytes);
    ++r.written;
    r.bytes += bytes.size();
  }
  // Files of frames that are gone (or now stored / empty), and temporary files of interrupted writes.
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const bool ours = name.compare(0, 6, "frame-") == 0;
    if (ours && !keep.count(name)) {
      std::error_code rm;
      if (fs::remove(entry.path(), rm)) ++r.removed;
    }
  }
  return r;
}

int clear_frame_cache(const std::string& session_path) {
  std::error_code ec;
  const auto n = fs::remove_all(frame_cache_dir(session_path), ec);
  if (ec) throw Error(frame_cache_dir(session_path), "", "cannot remove the mesh cache: " + ec.message());
  return n == static_cast<std::uintmax_t>(-1) ? 0 : static_cast<int>(n > 0 ? n - 1 : 0);
}

}  // namespace autosculpt
