#include "autosculpt/io/session_io.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>

#include "autosculpt/core/error.h"
#include "autosculpt/core/point_index.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/mesh/mesh_io.h"
#include "io/json_tree.h"

namespace autosculpt {

namespace {

using namespace io_detail;  // JsonTree, JsonNode, JsonPath, JsonReader, JsonKind

constexpr std::string_view kSessionFormat = "autosculpt.session";
constexpr std::int64_t kSessionVersion = 1;
constexpr std::int64_t kIdMin = std::numeric_limits<std::int64_t>::min();
constexpr std::int64_t kIdMax = std::numeric_limits<std::int64_t>::max();

// Reserve for at most this many elements up front: an array's length comes from
// the file, and `[0, 0, ...]` must not reserve gigabytes of Samples before its
// first element is found to be wrong.
std::size_t capped(std::uint32_t n) { return std::min<std::size_t>(n, 4096); }

std::string json_quoted(std::string_view s) {
  std::string out;
  io_detail::append_json_string(out, s);
  return out;
}

// Lowercase extension of the last path component, dot included ("" when none).
std::string extension_of(std::string_view path) {
  const std::size_t slash = path.rfind('/');
  const std::string_view name = slash == std::string_view::npos ? path : path.substr(slash + 1);
  const std::size_t dot = name.rfind('.');
  if (dot == std::string_view::npos || dot == 0) return "";
  std::string e(name.substr(dot));
  for (char& c : e)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return e;
}

// Why a uri is not acceptable, or "" when it is: relative, no scheme, no '..'
// above the session's folder, forward slashes only, a mesh file type we read.
std::string uri_problem(std::string_view uri) {
  if (uri.empty()) return "empty uri";
  for (char ch : uri) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) return "uri contains a control character";
    if (c == '\\') return "backslashes are not allowed in a uri (use '/')";
  }
  if (uri.front() == '/') return "absolute paths are not allowed: a uri is relative to the session's folder";
  // A ':' before the first '/' reads as a URL scheme (http:, file:, data:) or a drive (C:).
  const std::string_view first = uri.substr(0, uri.find('/'));
  if (const std::size_t colon = first.find(':'); colon != std::string_view::npos)
    return "URLs are not allowed (\"" + std::string(first.substr(0, colon + 1)) +
           "\"): a uri is a path relative to the session's folder";
  int depth = 0;
  std::size_t b = 0;
  while (b <= uri.size()) {
    std::size_t e = uri.find('/', b);
    if (e == std::string_view::npos) e = uri.size();
    const std::string_view seg = uri.substr(b, e - b);
    if (seg == "..") {
      if (--depth < 0) return "'..' leaves the session's folder";
    } else if (!seg.empty() && seg != ".") {
      ++depth;
    }
    b = e + 1;
  }
  const std::string ext = extension_of(uri);
  if (ext != ".obj" && ext != ".ply" && ext != ".gltf" && ext != ".glb")
    return "unsupported mesh file type " + (ext.empty() ? std::string("(no extension)") : "'" + ext + "'") +
           " (expected .obj, .ply, .gltf or .glb)";
  return "";
}

// ------------------------------------------------------------------ reading

class SessionParser {
public:
  SessionParser(const JsonTree& tree, const std::string& name, const std::string& base_dir,
                const SessionReadOptions& options)
      : r_(tree, name), base_dir_(base_dir), options_(options) {}

  Session run() {
    const JsonTree& t = r_.tree();
    const JsonNode& root = t.root();
    const JsonPath top{};
    if (root.kind() != JsonKind::Object)
      r_.fail(top, std::string("expected a JSON object at the top level, got ") + JsonReader::kind_name(root));

    enum { kFormat, kVersion, kMeshes, kBase, kFrames };
    std::array<const JsonNode*, 5> f{};
    r_.fields<5>(root, top, {"format", "version", "meshes", "base", "frames"}, f);

    const JsonPath fmt_p = top.child("format");
    if (!f[kFormat]) r_.fail(fmt_p, "required field is missing (expected \"autosculpt.session\")");
    const std::string_view fmt = r_.string(*f[kFormat], fmt_p);
    if (fmt != kSessionFormat)
      r_.fail(fmt_p, "not a session file: format is " + json_quoted(fmt) + ", expected \"autosculpt.session\"");

    const JsonPath ver_p = top.child("version");
    if (!f[kVersion]) r_.fail(ver_p, "required field is missing");
    const std::int64_t version = r_.integer(*f[kVersion], ver_p, kIdMin, kIdMax);
    if (version > kSessionVersion)
      r_.fail(ver_p, "unsupported version " + std::to_string(version) +
                         ": written by a newer version of autosculpt (this reader knows version 1); the file is left as it is");
    if (version != kSessionVersion)
      r_.fail(ver_p, "unsupported version " + std::to_string(version) + " (this reader knows version 1)");

    if (f[kMeshes]) read_named_meshes(*f[kMeshes], top.child("meshes"));
    if (f[kBase]) s_.base = read_mesh_value(*f[kBase], top.child("base"), true);

    const JsonPath frames_p = top.child("frames");
    if (!f[kFrames]) r_.fail(frames_p, "required field is missing");
    r_.expect_array(*f[kFrames], frames_p);
    s_.frames.reserve(capped(f[kFrames]->v.c.size));
    r_.for_each(*f[kFrames], [&](const JsonNode& fr, std::int64_t i) { read_frame(fr, frames_p.at(i)); });

    if (options_.load_meshes) {
      try {
        s_.resolve_meshes();
      } catch (const Error& e) {
        throw Error(r_.file(), e.path(), e.message());
      }
      fill_default_normals();
    }
    s_.reindex();
    return std::move(s_);
  }

private:
  // --- meshes

  void read_named_meshes(const JsonNode& n, const JsonPath& p) {
    r_.expect_object(n, p);
    const JsonTree& t = r_.tree();
    for (const JsonNode* c = t.first(n); c; c = t.next(*c)) {
      const std::string name(t.key(*c));
      const JsonPath ep = p.child(t.key(*c));
      if (s_.meshes.count(name)) r_.fail(ep, "key given twice");
      if (c->kind() == JsonKind::String)
        r_.fail(ep, "an entry of \"meshes\" must be a mesh ({\"uri\": ...} or {\"positions\": ..., "
                    "\"triangles\": ...}), not the name of another entry");
      s_.meshes.emplace(name, read_mesh_value(*c, ep, false));
    }
  }

  MeshRef read_mesh_value(const JsonNode& n, const JsonPath& p, bool allow_name) {
    MeshRef ref;
    if (n.kind() == JsonKind::String && allow_name) {
      const std::string name(r_.tree().str(n));
      const auto it = s_.meshes.find(name);
      if (it == s_.meshes.end()) {
        r_.fail(p, "unknown mesh name " + json_quoted(name) +
                       (s_.meshes.empty() ? " (the session has no \"meshes\")" : " (not an entry of \"meshes\")"));
      }
      ref.kind = MeshRef::Kind::Named;
      ref.text = name;
      ref.mesh = it->second.mesh;
      return ref;
    }
    if (n.kind() != JsonKind::Object) {
      r_.fail(p, std::string("expected a mesh (") + (allow_name ? "a mesh name, " : "") +
                     "{\"uri\": ...} or {\"positions\": ..., \"triangles\": ...}), got " +
                     JsonReader::kind_name(n));
    }
    std::array<const JsonNode*, 3> f{};
    r_.fields<3>(n, p, {"uri", "positions", "triangles"}, f);
    if (f[0] && (f[1] || f[2]))
      r_.fail(p, "a mesh has either \"uri\" or \"positions\" and \"triangles\", not both");
    if (f[0]) {
      const JsonPath up = p.child("uri");
      const std::string uri(r_.string(*f[0], up));
      if (const std::string why = uri_problem(uri); !why.empty()) r_.fail(up, why);
      ref.kind = MeshRef::Kind::Uri;
      ref.text = uri;
      if (options_.load_meshes) ref.mesh = load_uri(uri, up);
      return ref;
    }
    if (!f[1] && !f[2])
      r_.fail(p, "expected a mesh: {\"uri\": ...} or {\"positions\": ..., \"triangles\": ...}");
    const JsonPath pp = p.child("positions"), tp = p.child("triangles");
    if (!f[1]) r_.fail(pp, "required field is missing (an inline mesh has \"positions\" and \"triangles\")");
    if (!f[2]) r_.fail(tp, "required field is missing (an inline mesh has \"positions\" and \"triangles\")");
    ref.kind = MeshRef::Kind::Inline;
    ref.mesh = read_inline(*f[1], pp, *f[2], tp);
    return ref;
  }

  std::shared_ptr<const TriangleMesh> read_inline(const JsonNode& pos, const JsonPath& pp,
                                                  const JsonNode& tri, const JsonPath& tp) {
    r_.expect_array(pos, pp);
    r_.expect_array(tri, tp);
    if (pos.v.c.size == 0) r_.fail(pp, "an inline mesh needs at least one vertex");
    if (pos.v.c.size % 3 != 0)
      r_.fail(pp, "length " + std::to_string(pos.v.c.size) + " is not a multiple of 3 (x, y, z per vertex)");
    if (tri.v.c.size == 0) r_.fail(tp, "an inline mesh needs at least one triangle");
    if (tri.v.c.size % 3 != 0)
      r_.fail(tp, "length " + std::to_string(tri.v.c.size) + " is not a multiple of 3 (i, j, k per triangle)");
    auto mesh = std::make_shared<TriangleMesh>();
    const std::size_t nv = pos.v.c.size / 3;
    mesh->positions.resize(nv);
    r_.for_each(pos, [&](const JsonNode& e, std::int64_t i) {
      mesh->positions[static_cast<std::size_t>(i / 3)][static_cast<int>(i % 3)] = r_.number(e, pp.at(i));
    });
    mesh->triangles.resize(tri.v.c.size / 3);
    const auto vmax = static_cast<std::int64_t>(nv) - 1;
    r_.for_each(tri, [&](const JsonNode& e, std::int64_t i) {
      const JsonPath ip = tp.at(i);
      const std::int64_t v = r_.integer(e, ip, kIdMin, kIdMax);
      if (v < 0 || v > vmax)
        r_.fail(ip, "vertex index " + std::to_string(v) + " is out of range (the mesh has " +
                        std::to_string(nv) + " vertices)");
      mesh->triangles[static_cast<std::size_t>(i / 3)][static_cast<std::size_t>(i % 3)] =
          static_cast<std::int32_t>(v);
    });
    if (options_.load_meshes) mesh->compute_vertex_normals();
    return mesh;
  }

  const std::string& base_real(const JsonPath& p) {
    if (!base_real_.empty()) return base_real_;
    const std::string dir = base_dir_.empty() ? std::string(".") : base_dir_;
    char* rp = ::realpath(dir.c_str(), nullptr);
    if (!rp) r_.fail(p, "cannot resolve the session's folder '" + dir + "': " + std::strerror(errno));
    base_real_ = rp;
    std::free(rp);
    return base_real_;
  }

  std::shared_ptr<const TriangleMesh> load_uri(const std::string& uri, const JsonPath& p) {
    const std::string& root = base_real(p);
    const std::string full = base_dir_.empty() ? uri : base_dir_ + "/" + uri;
    char* rp = ::realpath(full.c_str(), nullptr);
    if (!rp) {
      const int e = errno;
      if (e == ENOENT || e == ENOTDIR) r_.fail(p, "mesh file not found: " + uri);
      r_.fail(p, "cannot access mesh file " + uri + ": " + std::strerror(e));
    }
    const std::string real = rp;
    std::free(rp);
    // A symbolic link may point out of the folder even when the text does not.
    const bool inside = root == "/" || (real.size() > root.size() &&
                                        real.compare(0, root.size(), root) == 0 && real[root.size()] == '/');
    if (!inside) r_.fail(p, "mesh file " + uri + " resolves to " + real + ", outside the session's folder");
    if (const auto it = cache_.find(real); it != cache_.end()) return it->second;
    std::shared_ptr<const TriangleMesh> mesh;
    try {
      mesh = std::make_shared<const TriangleMesh>(read_mesh(real));
    } catch (const Error& e) {
      r_.fail(p, std::string("cannot read mesh: ") + e.what());
    } catch (const std::exception& e) {
      r_.fail(p, std::string("cannot read mesh ") + uri + ": " + e.what());
    }
    cache_.emplace(real, mesh);
    return mesh;
  }

  // --- frames and operations

  void read_frame(const JsonNode& n, const JsonPath& p) {
    r_.expect_object(n, p);
    std::array<const JsonNode*, 4> f{};
    r_.fields<4>(n, p, {"index", "start", "mesh", "operations"}, f);
    Keyframe k;

    const JsonPath ip = p.child("index");
    if (!f[0]) r_.fail(ip, "required field is missing");
    const std::int64_t index = r_.integer(*f[0], ip, kIdMin, kIdMax);
    if (index < 0) r_.fail(ip, "frame index must be >= 0, got " + std::to_string(index));
    if (index > INT_MAX) r_.fail(ip, "frame index " + std::to_string(index) + " is too large");
    if (!s_.frames.empty() && index <= s_.frames.back().index)
      r_.fail(ip, "frame index " + std::to_string(index) + " is not greater than the previous frame's " +
                      std::to_string(s_.frames.back().index) + ": indices must strictly increase");
    k.index = static_cast<int>(index);

    if (f[1]) {
      read_start(*f[1], p.child("start"), k.start);
    } else {
      k.start.kind = StartShape::Kind::Base;
      k.start.given = false;
    }
    if (f[2]) k.mesh = read_mesh_value(*f[2], p.child("mesh"), true);

    const JsonPath op_p = p.child("operations");
    if (!f[3]) r_.fail(op_p, "required field is missing");
    r_.expect_array(*f[3], op_p);
    k.operations.reserve(capped(f[3]->v.c.size));
    const int frame_pos = static_cast<int>(s_.frames.size());
    r_.for_each(*f[3], [&](const JsonNode& o, std::int64_t i) {
      k.operations.push_back(read_operation(o, op_p.at(i), frame_pos, static_cast<int>(i)));
    });
    s_.frames.push_back(std::move(k));
  }

  void read_start(const JsonNode& n, const JsonPath& p, StartShape& start) {
    start.given = true;
    if (n.kind() == JsonKind::String && r_.tree().str(n) == "base") {
      start.kind = StartShape::Kind::Base;
      return;
    }
    if (n.kind() == JsonKind::Object) {
      if (const JsonNode* c = r_.field(n, "copy", p)) {
        if (r_.field(n, "uri", p) || r_.field(n, "positions", p) || r_.field(n, "triangles", p))
          r_.fail(p, "a start is either {\"copy\": index} or a mesh, not both");
        const JsonPath cp = p.child("copy");
        const std::int64_t k = r_.integer(*c, cp, kIdMin, kIdMax);
        bool earlier = false;
        for (const Keyframe& f : s_.frames) earlier = earlier || f.index == k;
        if (!earlier)
          r_.fail(cp, "copy refers to frame " + std::to_string(k) +
                          ", which is not an earlier frame of the session");
        start.kind = StartShape::Kind::Copy;
        start.copy_of = static_cast<int>(k);
        return;
      }
    } else if (n.kind() != JsonKind::String) {
      r_.fail(p, std::string("expected \"base\", {\"copy\": index} or a mesh, got ") + JsonReader::kind_name(n));
    }
    start.kind = StartShape::Kind::Mesh;
    start.mesh = read_mesh_value(n, p, true);
  }

  Operation read_operation(const JsonNode& n, const JsonPath& p, int frame_pos, int op_pos) {
    r_.expect_object(n, p);
    const JsonPath tp = p.child("type");
    const std::string_view type = r_.string(r_.required(n, "type", p), tp);
    if (type == "stroke") return read_stroke(n, p, frame_pos, op_pos);
    if (type == "manipulation") return read_manipulation(n, p, frame_pos, op_pos);
    r_.fail(tp, "unknown operation type " + json_quoted(type) + " (expected \"stroke\" or \"manipulation\")");
  }

  StrokeId read_id(const JsonNode& n, const JsonPath& p, int frame_pos, int op_pos) {
    const JsonPath ip = p.child("id");
    const StrokeId id = r_.integer(r_.required(n, "id", p), ip, kIdMin, kIdMax);
    const auto [it, inserted] = ids_.emplace(id, std::make_pair(frame_pos, op_pos));
    if (!inserted) {
      r_.fail(ip, "duplicate id " + std::to_string(id) + " (also the id of frames[" +
                      std::to_string(it->second.first) + "].operations[" + std::to_string(it->second.second) +
                      "]): ids are unique across the session");
    }
    return id;
  }

  double positive(const JsonNode& n, const JsonPath& p) const {
    const double x = r_.number(n, p);
    if (!(x > 0)) {
      std::string s;
      io_detail::append_json_number(s, x, p);
      r_.fail(p, "must be > 0, got " + s);
    }
    return x;
  }

  double unit_interval(const JsonNode& n, const JsonPath& p) const {
    const double x = r_.number(n, p);
    if (!(x >= 0 && x <= 1)) {
      std::string s;
      io_detail::append_json_number(s, x, p);
      r_.fail(p, "must be in [0, 1], got " + s);
    }
    return x;
  }

  StrokeOrigin read_origin(const JsonNode& n, const JsonPath& p) const {
    const std::string_view s = r_.string(n, p);
    const auto o = parse_origin(s);
    if (!o)
      r_.fail(p, "unknown origin " + json_quoted(s) +
                     " (expected \"manual\", \"hint\", \"propagation\", \"clone\" or \"interpolation\")");
    return *o;
  }

  Stroke read_stroke(const JsonNode& n, const JsonPath& p, int frame_pos, int op_pos) {
    enum { kBrush, kMode, kRadius, kStrength, kSamples, kOrigin };
    std::array<const JsonNode*, 6> f{};
    r_.fields<6>(n, p, {"brush", "mode", "radius", "strength", "samples", "origin"}, f);
    Stroke s;
    s.id = read_id(n, p, frame_pos, op_pos);

    const JsonPath bp = p.child("brush");
    if (!f[kBrush]) r_.fail(bp, "required field is missing");
    const std::string_view brush = r_.string(*f[kBrush], bp);
    const auto b = parse_brush_type(brush);
    if (!b)
      r_.fail(bp, "unknown brush " + json_quoted(brush) +
                      " (expected one of draw, clay, crease, smooth, flatten, inflate, drag, grab, snake_hook)");
    s.brush = *b;

    const JsonPath mp = p.child("mode");
    if (!f[kMode]) r_.fail(mp, "required field is missing");
    const std::string_view mode = r_.string(*f[kMode], mp);
    const auto m = parse_stroke_mode(mode);
    if (!m) r_.fail(mp, "unknown mode " + json_quoted(mode) + " (expected \"surface\" or \"freeform\")");
    s.mode = *m;

    const JsonPath rp = p.child("radius");
    if (!f[kRadius]) r_.fail(rp, "required field is missing");
    s.radius = positive(*f[kRadius], rp);

    s.has_strength = f[kStrength] != nullptr;
    s.strength = s.has_strength ? unit_interval(*f[kStrength], p.child("strength")) : 0.5;

    s.has_origin = f[kOrigin] != nullptr;
    s.origin = s.has_origin ? read_origin(*f[kOrigin], p.child("origin")) : StrokeOrigin::Manual;

    const JsonPath sp = p.child("samples");
    if (!f[kSamples]) r_.fail(sp, "required field is missing");
    r_.expect_array(*f[kSamples], sp);
    if (f[kSamples]->v.c.size == 0) r_.fail(sp, "a stroke needs at least one sample");
    s.samples.reserve(capped(f[kSamples]->v.c.size));
    r_.for_each(*f[kSamples], [&](const JsonNode& e, std::int64_t i) {
      s.samples.push_back(read_sample(e, sp.at(i), s));
    });
    return s;
  }

  Sample read_sample(const JsonNode& n, const JsonPath& p, const Stroke& s) {
    r_.expect_object(n, p);
    std::array<const JsonNode*, 4> f{};
    r_.fields<4>(n, p, {"p", "n", "pressure", "radius"}, f);
    Sample smp;
    smp.brush = s.brush;
    const JsonPath pp = p.child("p");
    if (!f[0]) r_.fail(pp, "required field is missing");
    smp.p = r_.vec3(*f[0], pp);
    smp.has_normal = f[1] != nullptr;
    if (smp.has_normal) {
      smp.n = r_.unit_vec3(*f[1], p.child("n"));
    } else {
      smp.n = Vec3::UnitZ();  // filled from the start mesh after loading
      missing_normals_ = true;
    }
    smp.has_pressure = f[2] != nullptr;
    smp.pressure = smp.has_pressure ? unit_interval(*f[2], p.child("pressure")) : 1.0;
    smp.has_radius = f[3] != nullptr;
    smp.radius = smp.has_radius ? positive(*f[3], p.child("radius")) : s.radius;
    return smp;
  }

  Manipulation read_manipulation(const JsonNode& n, const JsonPath& p, int frame_pos, int op_pos) {
    enum { kOp, kTranslation, kAxis, kAngle, kFactor, kCenter, kOrigin };
    std::array<const JsonNode*, 7> f{};
    r_.fields<7>(n, p, {"op", "translation", "axis", "angle", "factor", "center", "origin"}, f);
    Manipulation m;
    m.id = read_id(n, p, frame_pos, op_pos);
    const JsonPath opp = p.child("op");
    if (!f[kOp]) r_.fail(opp, "required field is missing");
    const std::string_view op = r_.string(*f[kOp], opp);
    const auto o = parse_manipulation_op(op);
    if (!o) r_.fail(opp, "unknown op " + json_quoted(op) + " (expected \"translate\", \"rotate\" or \"scale\")");
    m.op = *o;
    auto need = [&](int k, std::string_view key) -> const JsonNode& {
      if (!f[static_cast<std::size_t>(k)])
        r_.fail(p.child(key), "required field is missing (\"" + std::string(op) + "\" needs it)");
      return *f[static_cast<std::size_t>(k)];
    };
    switch (m.op) {
      case ManipulationOp::Translate:
        m.translation = r_.vec3(need(kTranslation, "translation"), p.child("translation"));
        break;
      case ManipulationOp::Rotate:
        m.axis = r_.unit_vec3(need(kAxis, "axis"), p.child("axis"));
        m.angle = r_.number(need(kAngle, "angle"), p.child("angle"));
        break;
      case ManipulationOp::Scale: {
        const JsonNode& fn = need(kFactor, "factor");
        const JsonPath fp = p.child("factor");
        if (r_.is_number(fn)) {
          const double x = positive(fn, fp);
          m.factor = Vec3::Constant(x);
          m.uniform_factor = true;
        } else {
          if (fn.kind() != JsonKind::Array)
            r_.fail(fp, std::string("expected a number or an array of 3 numbers, got ") + JsonReader::kind_name(fn));
          m.factor = r_.vec3(fn, fp);
          for (int i = 0; i < 3; ++i)
            if (!(m.factor[i] > 0)) r_.fail(fp.at(i), "scale factors must be > 0");
          m.uniform_factor = false;
        }
        break;
      }
    }
    if (f[kCenter]) m.center = r_.vec3(*f[kCenter], p.child("center"));
    m.origin = f[kOrigin] ? read_origin(*f[kOrigin], p.child("origin")) : StrokeOrigin::Manual;
    return m;
  }

  // --- defaults that need the meshes

  void fill_default_normals() {
    if (!missing_normals_) return;
    struct Lookup {
      PointIndex index;
      std::vector<Vec3> computed;         // normals when the mesh has none
      const std::vector<Vec3>* normals = nullptr;
    };
    std::map<const TriangleMesh*, Lookup> lookups;  // one KD-tree per distinct mesh
    for (Keyframe& k : s_.frames) {
      const TriangleMesh* mesh = k.start_mesh.get();
      Lookup* lk = nullptr;
      for (Operation& op : k.operations) {
        Stroke* s = std::get_if<Stroke>(&op);
        if (!s) continue;
        for (Sample& smp : s->samples) {
          if (smp.has_normal) continue;
          if (!mesh || mesh->positions.empty()) {
            smp.n = Vec3::UnitZ();
            continue;
          }
          if (!lk) {
            auto [it, inserted] = lookups.try_emplace(mesh);
            lk = &it->second;
            if (inserted) {
              lk->index.build(mesh->positions);
              if (mesh->normals.size() == mesh->positions.size()) {
                lk->normals = &mesh->normals;
              } else {
                TriangleMesh copy = *mesh;
                copy.compute_vertex_normals();
                lk->computed = std::move(copy.normals);
                lk->normals = &lk->computed;
              }
            }
          }
          const int v = lk->index.nearest_one(smp.p);
          smp.n = v >= 0 ? (*lk->normals)[static_cast<std::size_t>(v)] : Vec3::UnitZ();
        }
      }
    }
  }

  JsonReader r_;
  std::string base_dir_;
  SessionReadOptions options_;
  Session s_;
  std::string base_real_;
  std::map<std::string, std::shared_ptr<const TriangleMesh>> cache_;  // by resolved path
  std::unordered_map<StrokeId, std::pair<int, int>> ids_;  // id -> (frame, operation) position
  bool missing_normals_ = false;
};

// ------------------------------------------------------------------ writing

class SessionWriter {
public:
  explicit SessionWriter(const Session& s) : s_(s) {}

  std::string run() {
    out_.reserve(1 << 16);
    const JsonPath top{};
    out_ += "{\n";
    line(1, "format");
    out_ += "\"autosculpt.session\",\n";
    line(1, "version");
    out_ += "1";
    if (!s_.meshes.empty()) {
      out_ += ",\n";
      line(1, "meshes");
      out_ += "{\n";
      const JsonPath mp = top.child("meshes");
      bool first = true;
      for (const auto& [name, ref] : s_.meshes) {
        const JsonPath ep = mp.child(name);
        if (ref.kind != MeshRef::Kind::Uri && ref.kind != MeshRef::Kind::Inline)
          throw Error("", ep.str(), "an entry of meshes must be a uri or an inline mesh");
        if (!first) out_ += ",\n";
        first = false;
        line(2, name);
        mesh_value(ref, 2, ep);
      }
      out_ += "\n  }";
    }
    if (s_.base.present()) {
      out_ += ",\n";
      line(1, "base");
      mesh_value(s_.base, 1, top.child("base"));
    }
    out_ += ",\n";
    line(1, "frames");
    const JsonPath fp = top.child("frames");
    if (s_.frames.empty()) {
      out_ += "[]";
    } else {
      out_ += "[\n";
      for (std::size_t i = 0; i < s_.frames.size(); ++i) {
        if (i) out_ += ",\n";
        frame(s_.frames[i], fp.at(static_cast<std::int64_t>(i)));
      }
      out_ += "\n  ]";
    }
    out_ += "\n}\n";
    return std::move(out_);
  }

private:
  void indent(int level) { out_.append(static_cast<std::size_t>(2 * level), ' '); }
  // Indentation and `"key": `.
  void line(int level, std::string_view key) {
    indent(level);
    io_detail::append_json_string(out_, key);
    out_ += ": ";
  }
  void key(std::string_view k) {
    io_detail::append_json_string(out_, k);
    out_ += ": ";
  }
  void num(double x, const JsonPath& p) { io_detail::append_json_number(out_, x, p); }
  void vec(const Vec3& v, const JsonPath& p) {
    out_ += '[';
    for (int i = 0; i < 3; ++i) {
      if (i) out_ += ", ";
      num(v[i], p.at(i));
    }
    out_ += ']';
  }
  // Unit vectors are normalised the way the reader does, so the file reads back to these bits.
  void unit_vec(const Vec3& v, const JsonPath& p) {
    Vec3 u;
    if (!io_detail::unit_direction(v, u)) throw Error("", p.str(), "cannot write a zero or non-finite direction");
    vec(u, p);
  }

  void mesh_value(const MeshRef& ref, int level, const JsonPath& p) {
    switch (ref.kind) {
      case MeshRef::Kind::None: throw Error("", p.str(), "no mesh to write");
      case MeshRef::Kind::Named:
        if (!s_.meshes.count(ref.text))
          throw Error("", p.str(), "mesh name " + json_quoted(ref.text) + " is not an entry of meshes");
        io_detail::append_json_string(out_, ref.text);
        return;
      case MeshRef::Kind::Uri:
        out_ += "{\"uri\": ";
        io_detail::append_json_string(out_, ref.text);
        out_ += '}';
        return;
      case MeshRef::Kind::Inline: {
        if (!ref.mesh) throw Error("", p.str(), "inline mesh without geometry");
        const TriangleMesh& m = *ref.mesh;
        out_ += "{\n";
        line(level + 1, "positions");
        out_ += '[';
        const JsonPath pp = p.child("positions");
        for (std::size_t i = 0; i < m.positions.size(); ++i) {
          for (int c = 0; c < 3; ++c) {
            if (i || c) out_ += ", ";
            num(m.positions[i][c], pp.at(static_cast<std::int64_t>(3 * i) + c));
          }
        }
        out_ += "],\n";
        line(level + 1, "triangles");
        out_ += '[';
        for (std::size_t i = 0; i < m.triangles.size(); ++i) {
          for (int c = 0; c < 3; ++c) {
            if (i || c) out_ += ", ";
            io_detail::append_json_integer(out_, m.triangles[i][static_cast<std::size_t>(c)]);
          }
        }
        out_ += "]\n";
        indent(level);
        out_ += '}';
        return;
      }
    }
  }

  void frame(const Keyframe& k, const JsonPath& p) {
    indent(2);
    out_ += "{\n";
    line(3, "index");
    io_detail::append_json_integer(out_, k.index);
    if (k.start.given || k.start.kind != StartShape::Kind::Base) {
      out_ += ",\n";
      line(3, "start");
      switch (k.start.kind) {
        case StartShape::Kind::Base: out_ += "\"base\""; break;
        case StartShape::Kind::Copy:
          out_ += "{\"copy\": ";
          io_detail::append_json_integer(out_, k.start.copy_of);
          out_ += '}';
          break;
        case StartShape::Kind::Mesh: mesh_value(k.start.mesh, 3, p.child("start")); break;
      }
    }
    if (k.mesh.present()) {
      out_ += ",\n";
      line(3, "mesh");
      mesh_value(k.mesh, 3, p.child("mesh"));
    }
    out_ += ",\n";
    line(3, "operations");
    if (k.operations.empty()) {
      out_ += "[]";
    } else {
      out_ += "[\n";
      const JsonPath op = p.child("operations");
      for (std::size_t i = 0; i < k.operations.size(); ++i) {
        if (i) out_ += ",\n";
        const JsonPath ip = op.at(static_cast<std::int64_t>(i));
        if (const auto* s = std::get_if<Stroke>(&k.operations[i])) {
          stroke(*s, ip);
        } else {
          manipulation(std::get<Manipulation>(k.operations[i]), ip);
        }
      }
      out_ += "\n      ]";
    }
    out_ += "\n    }";
  }

  void stroke(const Stroke& s, const JsonPath& p) {
    indent(4);
    out_ += "{\n";
    line(5, "type");
    out_ += "\"stroke\",\n";
    line(5, "id");
    io_detail::append_json_integer(out_, s.id);
    out_ += ",\n";
    line(5, "brush");
    io_detail::append_json_string(out_, to_string(s.brush));
    out_ += ",\n";
    line(5, "mode");
    io_detail::append_json_string(out_, to_string(s.mode));
    out_ += ",\n";
    line(5, "radius");
    num(s.radius, p.child("radius"));
    if (s.has_strength) {
      out_ += ",\n";
      line(5, "strength");
      num(s.strength, p.child("strength"));
    }
    if (s.has_origin) {
      out_ += ",\n";
      line(5, "origin");
      io_detail::append_json_string(out_, to_string(s.origin));
    }
    out_ += ",\n";
    line(5, "samples");
    if (s.samples.empty()) {
      out_ += "[]";
    } else {
      out_ += "[\n";
      const JsonPath sp = p.child("samples");
      for (std::size_t i = 0; i < s.samples.size(); ++i) {
        if (i) out_ += ",\n";
        const Sample& smp = s.samples[i];
        const JsonPath ip = sp.at(static_cast<std::int64_t>(i));
        indent(6);
        out_ += "{\"p\": ";
        vec(smp.p, ip.child("p"));
        if (smp.has_normal) {
          out_ += ", \"n\": ";
          unit_vec(smp.n, ip.child("n"));
        }
        if (smp.has_pressure) {
          out_ += ", \"pressure\": ";
          num(smp.pressure, ip.child("pressure"));
        }
        if (smp.has_radius) {
          out_ += ", \"radius\": ";
          num(smp.radius, ip.child("radius"));
        }
        out_ += '}';
      }
      out_ += "\n          ]";
    }
    out_ += "\n        }";
  }

  void manipulation(const Manipulation& m, const JsonPath& p) {
    indent(4);
    out_ += "{\n";
    line(5, "type");
    out_ += "\"manipulation\",\n";
    line(5, "id");
    io_detail::append_json_integer(out_, m.id);
    out_ += ",\n";
    line(5, "op");
    io_detail::append_json_string(out_, to_string(m.op));
    switch (m.op) {
      case ManipulationOp::Translate:
        out_ += ",\n";
        line(5, "translation");
        vec(m.translation, p.child("translation"));
        break;
      case ManipulationOp::Rotate:
        out_ += ",\n";
        line(5, "axis");
        unit_vec(m.axis, p.child("axis"));
        out_ += ",\n";
        line(5, "angle");
        num(m.angle, p.child("angle"));
        break;
      case ManipulationOp::Scale:
        out_ += ",\n";
        line(5, "factor");
        if (uniform_written(m)) {
          num(m.factor[0], p.child("factor"));
        } else {
          vec(m.factor, p.child("factor"));
        }
        break;
    }
    if (m.center) {
      out_ += ",\n";
      line(5, "center");
      vec(*m.center, p.child("center"));
    }
    if (m.origin != StrokeOrigin::Manual) {
      out_ += ",\n";
      line(5, "origin");
      io_detail::append_json_string(out_, to_string(m.origin));
    }
    out_ += "\n        }";
  }

public:
  // A scale is written as one number when it was read as one and still is uniform.
  static bool uniform_written(const Manipulation& m) {
    return m.uniform_factor && m.factor[0] == m.factor[1] && m.factor[1] == m.factor[2];
  }

private:
  const Session& s_;
  std::string out_;
};

// ------------------------------------------------------------------ equality

struct Differ {
  std::string* why;
  bool differ(const std::string& where, const std::string& what) {
    if (why) *why = where.empty() ? what : where + ": " + what;
    return false;
  }
};

std::string vec_text(const Vec3& v) {
  std::ostringstream s;
  s.precision(17);
  s << '[' << v[0] << ", " << v[1] << ", " << v[2] << ']';
  return s.str();
}

std::string num_text(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

bool mesh_refs_equal(const MeshRef& a, const MeshRef& b, const std::string& where, Differ& d) {
  if (a.kind != b.kind) return d.differ(where, "mesh given in different ways");
  switch (a.kind) {
    case MeshRef::Kind::None: return true;
    case MeshRef::Kind::Uri:
    case MeshRef::Kind::Named:
      if (a.text != b.text) return d.differ(where, json_quoted(a.text) + " vs " + json_quoted(b.text));
      return true;
    case MeshRef::Kind::Inline: {
      if (!a.mesh || !b.mesh) {
        if (a.mesh != b.mesh) return d.differ(where, "inline mesh missing on one side");
        return true;
      }
      if (a.mesh->positions != b.mesh->positions) return d.differ(where + ".positions", "differ");
      if (a.mesh->triangles != b.mesh->triangles) return d.differ(where + ".triangles", "differ");
      return true;
    }
  }
  return true;
}

bool samples_equal(const Sample& a, const Sample& b, const std::string& w, Differ& d) {
  if (a.p != b.p) return d.differ(w + ".p", vec_text(a.p) + " vs " + vec_text(b.p));
  if (a.has_normal != b.has_normal) return d.differ(w + ".n", "given in one, not the other");
  if (a.has_normal && a.n != b.n) return d.differ(w + ".n", vec_text(a.n) + " vs " + vec_text(b.n));
  if (a.has_pressure != b.has_pressure) return d.differ(w + ".pressure", "given in one, not the other");
  if (a.has_pressure && a.pressure != b.pressure)
    return d.differ(w + ".pressure", num_text(a.pressure) + " vs " + num_text(b.pressure));
  if (a.has_radius != b.has_radius) return d.differ(w + ".radius", "given in one, not the other");
  if (a.has_radius && a.radius != b.radius)
    return d.differ(w + ".radius", num_text(a.radius) + " vs " + num_text(b.radius));
  return true;
}

bool strokes_equal(const Stroke& a, const Stroke& b, const std::string& w, Differ& d) {
  if (a.id != b.id) return d.differ(w + ".id", std::to_string(a.id) + " vs " + std::to_string(b.id));
  if (a.brush != b.brush)
    return d.differ(w + ".brush", std::string(to_string(a.brush)) + " vs " + std::string(to_string(b.brush)));
  if (a.mode != b.mode)
    return d.differ(w + ".mode", std::string(to_string(a.mode)) + " vs " + std::string(to_string(b.mode)));
  if (a.radius != b.radius) return d.differ(w + ".radius", num_text(a.radius) + " vs " + num_text(b.radius));
  if (a.has_strength != b.has_strength) return d.differ(w + ".strength", "given in one, not the other");
  if (a.has_strength && a.strength != b.strength)
    return d.differ(w + ".strength", num_text(a.strength) + " vs " + num_text(b.strength));
  if (a.has_origin != b.has_origin) return d.differ(w + ".origin", "given in one, not the other");
  if (a.has_origin && a.origin != b.origin)
    return d.differ(w + ".origin", std::string(to_string(a.origin)) + " vs " + std::string(to_string(b.origin)));
  if (a.samples.size() != b.samples.size())
    return d.differ(w + ".samples", std::to_string(a.samples.size()) + " vs " +
                                        std::to_string(b.samples.size()) + " samples");
  for (std::size_t i = 0; i < a.samples.size(); ++i)
    if (!samples_equal(a.samples[i], b.samples[i], w + ".samples[" + std::to_string(i) + "]", d)) return false;
  return true;
}

bool manipulations_equal(const Manipulation& a, const Manipulation& b, const std::string& w, Differ& d) {
  if (a.id != b.id) return d.differ(w + ".id", std::to_string(a.id) + " vs " + std::to_string(b.id));
  if (a.op != b.op)
    return d.differ(w + ".op", std::string(to_string(a.op)) + " vs " + std::string(to_string(b.op)));
  switch (a.op) {
    case ManipulationOp::Translate:
      if (a.translation != b.translation)
        return d.differ(w + ".translation", vec_text(a.translation) + " vs " + vec_text(b.translation));
      break;
    case ManipulationOp::Rotate:
      if (a.axis != b.axis) return d.differ(w + ".axis", vec_text(a.axis) + " vs " + vec_text(b.axis));
      if (a.angle != b.angle) return d.differ(w + ".angle", num_text(a.angle) + " vs " + num_text(b.angle));
      break;
    case ManipulationOp::Scale:
      if (a.factor != b.factor) return d.differ(w + ".factor", vec_text(a.factor) + " vs " + vec_text(b.factor));
      if (SessionWriter::uniform_written(a) != SessionWriter::uniform_written(b))
        return d.differ(w + ".factor", "one number in one, three in the other");
      break;
  }
  if (a.center.has_value() != b.center.has_value()) return d.differ(w + ".center", "given in one, not the other");
  if (a.center && *a.center != *b.center)
    return d.differ(w + ".center", vec_text(*a.center) + " vs " + vec_text(*b.center));
  if (a.origin != b.origin)
    return d.differ(w + ".origin", std::string(to_string(a.origin)) + " vs " + std::string(to_string(b.origin)));
  return true;
}

}  // namespace

// ------------------------------------------------------------------ public API

Session parse_session(const std::string& json_text, const std::string& name, const std::string& base_dir,
                      const SessionReadOptions& options) {
  const JsonTree tree = JsonTree::parse(json_text, name);
  return SessionParser(tree, name, base_dir, options).run();
}

Session read_session(const std::string& path, const SessionReadOptions& options) {
  const std::string text = read_file_bytes(path);
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return parse_session(text, path, dir.empty() ? std::string(".") : dir, options);
}

std::string serialize_session(const Session& session) { return SessionWriter(session).run(); }

void write_session(const Session& session, const std::string& path) {
  std::string text;
  try {
    text = serialize_session(session);
  } catch (const Error& e) {
    throw Error(path, e.path(), e.message());
  }
  write_file_atomically(path, text);
}

bool sessions_equal(const Session& a, const Session& b, std::string* why) {
  Differ d{why};
  if (why) why->clear();
  if (a.meshes.size() != b.meshes.size())
    return d.differ("meshes", std::to_string(a.meshes.size()) + " vs " + std::to_string(b.meshes.size()) + " entries");
  for (auto ia = a.meshes.begin(), ib = b.meshes.begin(); ia != a.meshes.end(); ++ia, ++ib) {
    if (ia->first != ib->first) return d.differ("meshes", "entry " + json_quoted(ia->first) + " vs " + json_quoted(ib->first));
    const JsonPath top{};
    const JsonPath meshes = top.child("meshes");
    const JsonPath ep = meshes.child(ia->first);
    if (!mesh_refs_equal(ia->second, ib->second, ep.str(), d)) return false;
  }
  if (!mesh_refs_equal(a.base, b.base, "base", d)) return false;
  if (a.frames.size() != b.frames.size())
    return d.differ("frames", std::to_string(a.frames.size()) + " vs " + std::to_string(b.frames.size()) + " frames");
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    const Keyframe& fa = a.frames[i];
    const Keyframe& fb = b.frames[i];
    const std::string w = "frames[" + std::to_string(i) + "]";
    if (fa.index != fb.index)
      return d.differ(w + ".index", std::to_string(fa.index) + " vs " + std::to_string(fb.index));
    const bool wa = fa.start.given || fa.start.kind != StartShape::Kind::Base;
    const bool wb = fb.start.given || fb.start.kind != StartShape::Kind::Base;
    if (wa != wb) return d.differ(w + ".start", "given in one, not the other");
    if (fa.start.kind != fb.start.kind) return d.differ(w + ".start", "different kinds of start");
    if (fa.start.kind == StartShape::Kind::Copy && fa.start.copy_of != fb.start.copy_of)
      return d.differ(w + ".start.copy", std::to_string(fa.start.copy_of) + " vs " + std::to_string(fb.start.copy_of));
    if (fa.start.kind == StartShape::Kind::Mesh && !mesh_refs_equal(fa.start.mesh, fb.start.mesh, w + ".start", d))
      return false;
    if (!mesh_refs_equal(fa.mesh, fb.mesh, w + ".mesh", d)) return false;
    if (fa.operations.size() != fb.operations.size())
      return d.differ(w + ".operations", std::to_string(fa.operations.size()) + " vs " +
                                             std::to_string(fb.operations.size()) + " operations");
    for (std::size_t j = 0; j < fa.operations.size(); ++j) {
      const std::string wo = w + ".operations[" + std::to_string(j) + "]";
      const Operation& oa = fa.operations[j];
      const Operation& ob = fb.operations[j];
      if (oa.index() != ob.index()) return d.differ(wo, "a stroke in one, a manipulation in the other");
      if (const auto* sa = std::get_if<Stroke>(&oa)) {
        if (!strokes_equal(*sa, std::get<Stroke>(ob), wo, d)) return false;
      } else if (!manipulations_equal(std::get<Manipulation>(oa), std::get<Manipulation>(ob), wo, d)) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace autosculpt
