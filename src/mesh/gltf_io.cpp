// glTF 2.0 reader (.gltf and .glb) and GLB writer, on top of tinygltf.
//
// tinygltf parses the JSON and decodes buffers; it does not check that
// accessors, buffer views and indices stay inside their buffers, so every
// bound is validated here before a byte is read.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <sys/stat.h>

#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/mesh/mesh_io.h"
#include "mesh/mesh_io_internal.h"
#include "mesh/tiny_gltf_config.h"

namespace autosculpt {

namespace {

using mesh_detail::kMaxElements;

/// Deeper JSON than this is refused before tinygltf sees it: tinygltf copies
/// `extras` and `extensions` recursively and would overflow the stack.
constexpr std::size_t kMaxJsonDepth = 64;
/// Node hierarchies deeper than this are refused.
constexpr std::size_t kMaxNodeDepth = 1024;
/// Instancing (many nodes or primitives sharing one accessor) can make the
/// merged mesh far larger than the file; beyond this many elements per input
/// byte (plus a fixed allowance) the file is refused.
constexpr std::size_t kMaxElementsPerByte = 64;
constexpr std::size_t kElementAllowance = std::size_t{1} << 22;

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;

uint32_t load_le32(const unsigned char* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

void store_le32(unsigned char* p, uint32_t v) {
  p[0] = static_cast<unsigned char>(v);
  p[1] = static_cast<unsigned char>(v >> 8);
  p[2] = static_cast<unsigned char>(v >> 16);
  p[3] = static_cast<unsigned char>(v >> 24);
}

float load_le_float(const unsigned char* p) {
  const uint32_t bits = load_le32(p);
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

void store_le_float(unsigned char* p, float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  store_le32(p, bits);
}

// ------------------------------------------------------------------ safety

/// Maximum nesting of arrays/objects in `text`, ignoring brackets inside
/// strings. Works on malformed JSON too (it only has to bound the depth).
std::size_t json_depth(const char* text, std::size_t size) {
  std::size_t depth = 0, max_depth = 0;
  bool in_string = false, escaped = false;
  for (std::size_t i = 0; i < size; ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      max_depth = std::max(max_depth, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return max_depth;
}

/// Why `uri` (already percent-decoded) may not be read as a buffer, or "".
std::string uri_problem(const std::string& uri) {
  if (uri.empty()) return "it is empty";
  if (uri.find('\0') != std::string::npos) return "it contains a NUL byte";
  if (uri.find("://") != std::string::npos) return "URLs are not allowed";
  if (uri.find(':') != std::string::npos) return "URIs with a scheme or drive letter are not allowed";
  if (uri[0] == '/') return "absolute paths are not allowed";
  if (uri.find('\\') != std::string::npos) return "backslashes are not allowed";
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = uri.find('/', start);
    const std::string segment = uri.substr(start, end == std::string::npos ? end : end - start);
    if (segment == "..") return "'..' is not allowed (buffers must stay inside the glTF file's folder)";
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

/// Filesystem callbacks for tinygltf: buffers resolve only to relative paths
/// inside `base_dir`. tinygltf is given an empty base dir, so ExpandFilePath
/// sees the uri itself (then once more as "./" + uri, which validates alike).
struct FsContext {
  std::string base_dir;
  std::string rejected;  // why a uri was refused (first reason wins)
  std::size_t external_bytes = 0;
  std::map<std::string, std::string> uri_of;  // expanded path -> uri as written
  std::string missing;                         // uri of a buffer file that does not exist
  std::string last_uri;                        // the last buffer file read, and its size
  std::size_t last_size = 0;
};

std::string fs_expand(const std::string& uri, void* user) {
  auto* ctx = static_cast<FsContext*>(user);
  if (!ctx->rejected.empty()) return {};
  if (ctx->base_dir.empty()) {
    ctx->rejected = "external buffer uri '" + uri +
                    "' is not allowed (only data: and GLB buffers can be read here)";
    return {};
  }
  const std::string problem = uri_problem(uri);
  if (!problem.empty()) {
    ctx->rejected = "buffer uri '" + uri + "' rejected: " + problem;
    return {};
  }
  const std::string path = ctx->base_dir + "/" + uri;
  // The uri is lexically inside the folder; a symbolic link could still lead
  // out of it, so compare the resolved paths too.
  std::unique_ptr<char, decltype(&std::free)> folder(::realpath(ctx->base_dir.c_str(), nullptr), &std::free);
  std::unique_ptr<char, decltype(&std::free)> target(::realpath(path.c_str(), nullptr), &std::free);
  if (folder && target) {
    const std::string prefix = std::string(folder.get()) == "/" ? "/" : std::string(folder.get()) + "/";
    if (std::string(target.get()).compare(0, prefix.size(), prefix) != 0) {
      ctx->rejected = "buffer uri '" + uri + "' rejected: it resolves (through a symbolic link) "
                      "outside the glTF file's folder";
      return {};
    }
  }
  ctx->uri_of[path] = uri;
  return path;
}

bool fs_exists(const std::string& path, void* user) {
  if (path.empty()) return false;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) return true;
  auto* ctx = static_cast<FsContext*>(user);
  const auto it = ctx->uri_of.find(path);
  if (ctx->missing.empty() && it != ctx->uri_of.end()) ctx->missing = it->second;
  return false;
}

bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path,
             void* user) {
  try {
    const std::string bytes = read_file_bytes(path);
    out->assign(bytes.begin(), bytes.end());
    auto* ctx = static_cast<FsContext*>(user);
    ctx->external_bytes += bytes.size();
    const auto it = ctx->uri_of.find(path);
    ctx->last_uri = it != ctx->uri_of.end() ? it->second : path;
    ctx->last_size = bytes.size();
    return true;
  } catch (const std::exception& e) {
    if (err) *err = e.what();
    return false;
  }
}

bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "writing files is disabled";
  return false;
}

bool ignore_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                  const unsigned char*, int, void*) {
  return true;  // only geometry is read
}

std::string first_line(std::string s) {
  const std::size_t nl = s.find('\n');
  if (nl != std::string::npos) s.resize(nl);
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ')) s.pop_back();
  if (s.size() > 200) s = s.substr(0, 200) + "...";
  return s;
}

/// Checks the GLB header and chunk table against the actual byte count, so
/// tinygltf only ever sees a consistent container.
void check_glb_container(const std::string& bytes, const std::string& name) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t size = bytes.size();
  if (size < 20)
    throw Error(name, "GLB header",
                "truncated GLB: " + std::to_string(size) + " bytes, the header needs 20");
  if (load_le32(p) != kGlbMagic) throw Error(name, "GLB header", "not a GLB file (bad magic)");
  const uint32_t version = load_le32(p + 4);
  if (version != 2)
    throw Error(name, "GLB header", "unsupported GLB version " + std::to_string(version));
  const uint64_t length = load_le32(p + 8);
  if (length > size)
    throw Error(name, "GLB header",
                "truncated GLB: the header declares " + std::to_string(length) +
                    " bytes but the file has " + std::to_string(size));
  if (length < 20) throw Error(name, "GLB header", "GLB length " + std::to_string(length) + " is too small");
  const uint64_t json_length = load_le32(p + 12);
  if (load_le32(p + 16) != kChunkJson)
    throw Error(name, "GLB chunk 0", "the first chunk is not a JSON chunk");
  if (json_length == 0) throw Error(name, "GLB chunk 0", "empty JSON chunk");
  if (20 + json_length > length)
    throw Error(name, "GLB chunk 0",
                "truncated GLB: the JSON chunk of " + std::to_string(json_length) +
                    " bytes runs past the end of the file");
  const uint64_t off = 20 + json_length;
  if (off == length) return;
  if (length - off < 8)
    throw Error(name, "GLB chunk 1", "truncated GLB: incomplete chunk header after the JSON chunk");
  const uint64_t bin_length = load_le32(p + off);
  if (load_le32(p + off + 4) != kChunkBin)
    throw Error(name, "GLB chunk 1", "the second chunk is not a BIN chunk");
  if (off + 8 + bin_length > length)
    throw Error(name, "GLB chunk 1",
                "truncated GLB: the BIN chunk of " + std::to_string(bin_length) +
                    " bytes runs past the end of the file");
}

// ------------------------------------------------------------------ reading

/// Grows capacity at least geometrically: reserving the exact size on every
/// append (one per primitive instance) would copy the mesh each time.
template <class T>
void reserve_geometric(std::vector<T>& v, std::size_t needed) {
  if (needed > v.capacity()) v.reserve(std::max(needed, 2 * v.capacity()));
}

using Mat4 = Eigen::Matrix4d;

class GltfExtractor {
public:
  GltfExtractor(const tinygltf::Model& model, const std::string& name, std::size_t input_bytes)
      : m_(model), name_(name) {
    limit_ = std::min(kMaxElements, kElementAllowance + kMaxElementsPerByte * input_bytes);
    zero_limit_ = std::min(limit_, kMaxElementsPerByte * input_bytes);
  }

  TriangleMesh run() {
    for (const std::string& ext : m_.extensionsRequired) {
      // Compressed geometry has no readable fallback when it is required.
      if (ext == "KHR_draco_mesh_compression" || ext == "EXT_meshopt_compression")
        throw Error(name_, "extensionsRequired",
                    "the file requires the unsupported extension '" + ext +
                        "' (compressed geometry); re-export it without compression");
    }
    std::vector<int> roots;
    if (!m_.scenes.empty()) {
      int scene = m_.defaultScene;
      if (scene == -1) scene = 0;
      if (scene < 0 || static_cast<std::size_t>(scene) >= m_.scenes.size())
        throw Error(name_, "scene", "default scene " + std::to_string(scene) +
                                        " is out of range (" + std::to_string(m_.scenes.size()) +
                                        " scenes)");
      roots = m_.scenes[static_cast<std::size_t>(scene)].nodes;
      scene_path_ = "scenes[" + std::to_string(scene) + "]";
    } else {
      // No scene: every node that is nobody's child is a root.
      std::vector<char> is_child(m_.nodes.size(), 0);
      for (std::size_t n = 0; n < m_.nodes.size(); ++n)
        for (int c : m_.nodes[n].children)
          if (c >= 0 && static_cast<std::size_t>(c) < m_.nodes.size())
            is_child[static_cast<std::size_t>(c)] = 1;
      for (std::size_t n = 0; n < m_.nodes.size(); ++n)
        if (!is_child[n]) roots.push_back(static_cast<int>(n));
      scene_path_ = "nodes";
    }
    visited_.assign(m_.nodes.size(), 0);
    world_.assign(m_.nodes.size(), Mat4::Identity());
    for (int r : roots) traverse(r, scene_path_);
    if (out_.triangles.empty())
      throw Error(name_, "", "no triangles in the default scene");
    mesh_detail::finish_read_mesh(out_, name_);
    return std::move(out_);
  }

private:
  struct Pending {
    int node;
    int parent;  // -1 for a root
    std::size_t depth;
  };

  void traverse(int root, const std::string& referrer) {
    // Explicit stack (no recursion); the world matrix of a visited node is
    // kept per node, so a pending child costs a few bytes whatever its parent.
    std::vector<Pending> stack;
    stack.push_back({root, -1, 1});
    while (!stack.empty()) {
      const Pending cur = stack.back();
      stack.pop_back();
      if (cur.node < 0 || static_cast<std::size_t>(cur.node) >= m_.nodes.size())
        throw Error(name_, cur.parent < 0 ? referrer : "node " + std::to_string(cur.parent) + " children",
                    "node index " + std::to_string(cur.node) + " is out of range (" +
                        std::to_string(m_.nodes.size()) + " nodes)");
      const auto n = static_cast<std::size_t>(cur.node);
      const std::string where = "node " + std::to_string(n);
      // glTF nodes form a forest: a node reached twice means a cycle or a
      // node with two parents, either of which could loop or blow up.
      if (visited_[n])
        throw Error(name_, where,
                    "is reached twice: the node hierarchy has a cycle or a node with two parents");
      visited_[n] = 1;
      if (cur.depth > kMaxNodeDepth)
        throw Error(name_, where, "node hierarchy is deeper than " + std::to_string(kMaxNodeDepth));
      const tinygltf::Node& node = m_.nodes[n];
      const Mat4 parent = cur.parent < 0 ? Mat4::Identity() : world_[static_cast<std::size_t>(cur.parent)];
      world_[n] = parent * local_transform(node, where);
      if (!world_[n].allFinite()) throw Error(name_, where, "the node transform is not finite");
      if (node.mesh >= 0 || node.mesh < -1) {
        if (node.mesh < 0 || static_cast<std::size_t>(node.mesh) >= m_.meshes.size())
          throw Error(name_, where,
                      "mesh index " + std::to_string(node.mesh) + " is out of range (" +
                          std::to_string(m_.meshes.size()) + " meshes)");
        add_mesh(static_cast<std::size_t>(node.mesh), world_[n]);
      }
      // Reverse push: children are visited in their listed order.
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
        stack.push_back({*it, cur.node, cur.depth + 1});
    }
  }

  Mat4 local_transform(const tinygltf::Node& node, const std::string& where) const {
    auto finite = [&](const std::vector<double>& v, std::size_t size, const char* what) {
      if (v.empty()) return false;
      if (v.size() != size)
        throw Error(name_, where, std::string(what) + " must have " + std::to_string(size) +
                                      " numbers, got " + std::to_string(v.size()));
      for (double x : v)
        if (!std::isfinite(x)) throw Error(name_, where, std::string(what) + " is not finite");
      return true;
    };
    Mat4 local = Mat4::Identity();
    if (finite(node.matrix, 16, "matrix")) {
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) local(r, c) = node.matrix[static_cast<std::size_t>(4 * c + r)];
      // glTF node matrices are affine; the bottom row carries no meaning.
      local.row(3) << 0, 0, 0, 1;
      return local;
    }
    Eigen::Affine3d t = Eigen::Affine3d::Identity();
    if (finite(node.translation, 3, "translation"))
      t.translate(Vec3(node.translation[0], node.translation[1], node.translation[2]));
    if (finite(node.rotation, 4, "rotation")) {
      Eigen::Quaterniond q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
      const double norm = q.norm();
      if (!(norm > 1e-12)) throw Error(name_, where, "rotation quaternion has zero length");
      q.coeffs() /= norm;
      t.rotate(q);
    }
    if (finite(node.scale, 3, "scale")) t.scale(Vec3(node.scale[0], node.scale[1], node.scale[2]));
    return t.matrix();
  }

  static std::size_t component_size(int type) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_BYTE:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
      case TINYGLTF_COMPONENT_TYPE_SHORT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
      case TINYGLTF_COMPONENT_TYPE_INT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
      case TINYGLTF_COMPONENT_TYPE_DOUBLE: return 8;
      default: return 0;
    }
  }

  static std::string component_name(int type) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_BYTE: return "BYTE";
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
      case TINYGLTF_COMPONENT_TYPE_SHORT: return "SHORT";
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
      case TINYGLTF_COMPONENT_TYPE_INT: return "INT";
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
      case TINYGLTF_COMPONENT_TYPE_FLOAT: return "FLOAT";
      case TINYGLTF_COMPONENT_TYPE_DOUBLE: return "DOUBLE";
      default: return std::to_string(type);
    }
  }

  static bool is_index_type(int type) {
    return type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
           type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
           type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  }

  bool uses_extension(const char* ext) const {
    for (const auto* list : {&m_.extensionsUsed, &m_.extensionsRequired})
      if (std::find(list->begin(), list->end(), ext) != list->end()) return true;
    return false;
  }

  /// One little-endian component, widened to double; a normalized integer is
  /// mapped to [0, 1] or [-1, 1] as the glTF spec defines.
  static double component(const unsigned char* p, int type, bool normalized) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const double v = static_cast<int8_t>(p[0]);
        return normalized ? std::max(v / 127.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        const double v = static_cast<int16_t>(static_cast<uint16_t>(p[0] | (p[1] << 8)));
        return normalized ? std::max(v / 32767.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        const double v = static_cast<uint16_t>(p[0] | (p[1] << 8));
        return normalized ? v / 65535.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return load_le32(p);
      case TINYGLTF_COMPONENT_TYPE_INT: return static_cast<int32_t>(load_le32(p));
      default: return static_cast<double>(load_le_float(p));
    }
  }

  /// The bytes of `count` elements of `element` bytes at `byte_offset` in
  /// bufferView `bv_index`, every bound checked down to the buffer. `stride`
  /// is the view's byteStride (or `element` when it has none, or when
  /// `packed`: sparse indices and values are tightly packed).
  const unsigned char* view_bytes(int bv_index, std::size_t byte_offset, std::size_t count,
                                  std::size_t element, bool packed, std::size_t& stride,
                                  const std::string& where) const {
    if (bv_index < 0 || static_cast<std::size_t>(bv_index) >= m_.bufferViews.size())
      throw Error(name_, where,
                  "bufferView index " + std::to_string(bv_index) + " is out of range (" +
                      std::to_string(m_.bufferViews.size()) + " bufferViews)");
    const tinygltf::BufferView& bv = m_.bufferViews[static_cast<std::size_t>(bv_index)];
    const std::string bv_where = "bufferView " + std::to_string(bv_index);
    if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= m_.buffers.size())
      throw Error(name_, bv_where,
                  "buffer index " + std::to_string(bv.buffer) + " is out of range (" +
                      std::to_string(m_.buffers.size()) + " buffers)");
    const tinygltf::Buffer& buf = m_.buffers[static_cast<std::size_t>(bv.buffer)];
    const std::size_t buf_size = buf.data.size();
    if (bv.byteOffset > buf_size || bv.byteLength > buf_size - bv.byteOffset) {
      std::string uri = buf.uri.rfind("data:", 0) == 0 || buf.uri.empty() ? "" : " '" + buf.uri + "'";
      if (uri.size() > 80) uri = uri.substr(0, 80) + "...'";
      throw Error(name_, bv_where,
                  "byteOffset " + std::to_string(bv.byteOffset) + " + byteLength " +
                      std::to_string(bv.byteLength) + " exceeds buffer " +
                      std::to_string(bv.buffer) + uri + " (" + std::to_string(buf_size) + " bytes)");
    }
    stride = packed || bv.byteStride == 0 ? element : bv.byteStride;
    if (stride < element)
      throw Error(name_, bv_where,
                  "byteStride " + std::to_string(bv.byteStride) + " is smaller than the " +
                      std::to_string(element) + "-byte elements of " + where);
    if (count == 0) return buf.data.data();
    // count <= 2^28 and stride <= 252 (tinygltf checks), so this cannot overflow.
    const uint64_t span = static_cast<uint64_t>(stride) * (count - 1) + element;
    if (byte_offset > bv.byteLength || span > bv.byteLength - byte_offset)
      throw Error(name_, where,
                  "byteOffset " + std::to_string(byte_offset) + " + " + std::to_string(count) +
                      " elements of stride " + std::to_string(stride) + " exceed " + bv_where +
                      " (" + std::to_string(bv.byteLength) + " bytes)");
    return buf.data.data() + bv.byteOffset + byte_offset;
  }

  /// Validates accessor `index` (referenced from `referrer`) and reads it as
  /// count x components numbers (3 for a POSITION VEC3, 1 for SCALAR
  /// indices): from its bufferView, or zeros without one, then with its
  /// sparse substitutions applied. Integer POSITION components (normalized or
  /// not) are read when the file uses KHR_mesh_quantization.
  std::vector<double> read_accessor(int index, const std::string& referrer, bool position,
                                    std::size_t& count) const {
    if (index < 0 || static_cast<std::size_t>(index) >= m_.accessors.size())
      throw Error(name_, referrer,
                  "accessor index " + std::to_string(index) + " is out of range (" +
                      std::to_string(m_.accessors.size()) + " accessors)");
    const tinygltf::Accessor& a = m_.accessors[static_cast<std::size_t>(index)];
    const std::string where = "accessor " + std::to_string(index);
    std::size_t components = 1;
    if (position) {
      if (a.type != TINYGLTF_TYPE_VEC3) throw Error(name_, where, "POSITION accessor must be VEC3");
      const int t = a.componentType;
      const bool quantized = t == TINYGLTF_COMPONENT_TYPE_BYTE ||
                             t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                             t == TINYGLTF_COMPONENT_TYPE_SHORT ||
                             t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
      if (t != TINYGLTF_COMPONENT_TYPE_FLOAT) {
        if (!quantized)
          throw Error(name_, where, "POSITION component type " + component_name(t) +
                                        " is not supported (only FLOAT, or BYTE/SHORT with "
                                        "KHR_mesh_quantization)");
        if (!uses_extension("KHR_mesh_quantization"))
          throw Error(name_, where, "POSITION component type " + component_name(t) +
                                        " needs the KHR_mesh_quantization extension (only FLOAT "
                                        "without it)");
      }
      components = 3;
    } else {
      if (a.type != TINYGLTF_TYPE_SCALAR) throw Error(name_, where, "index accessor must be SCALAR");
      if (!is_index_type(a.componentType))
        throw Error(name_, where, "index component type " + component_name(a.componentType) +
                                      " is not allowed (UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT)");
    }
    if (a.count > kMaxElements)
      throw Error(name_, where, "count " + std::to_string(a.count) + " exceeds the limit of " +
                                    std::to_string(kMaxElements));
    count = a.count;
    const std::size_t csize = component_size(a.componentType);
    const std::size_t element = components * csize;
    const bool normalized = position && a.normalized;
    std::vector<double> out;
    if (a.bufferView >= 0) {
      std::size_t stride = 0;
      const unsigned char* p = view_bytes(a.bufferView, a.byteOffset, a.count, element, false,
                                          stride, where);
      out.resize(a.count * components);
      for (std::size_t i = 0; i < a.count; ++i)
        for (std::size_t k = 0; k < components; ++k)
          out[i * components + k] = component(p + i * stride + k * csize, a.componentType, normalized);
    } else {
      // No bufferView: all zeros (then usually sparse). No data in the file
      // backs the count, so a few bytes could ask for gigabytes: hold it to
      // kMaxElementsPerByte per input byte, with no fixed allowance.
      if (!a.sparse.isSparse)
        throw Error(name_, where, "accessor has neither a bufferView nor sparse values");
      if (a.count > zero_limit_)
        throw Error(name_, where, "count " + std::to_string(a.count) +
                                      " of an accessor without a bufferView exceeds the limit of " +
                                      std::to_string(zero_limit_) + " for a file of this size");
      out.assign(a.count * components, 0.0);
    }
    if (a.sparse.isSparse) {
      const std::string sw = where + " sparse";
      const int sc = a.sparse.count;
      if (sc < 1 || static_cast<std::size_t>(sc) > a.count)
        throw Error(name_, sw, "count " + std::to_string(sc) + " must be in [1, " +
                                   std::to_string(a.count) + "]");
      const int it = a.sparse.indices.componentType;
      if (!is_index_type(it))
        throw Error(name_, sw + " indices", "component type " + component_name(it) +
                                                " is not allowed (UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT)");
      if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0)
        throw Error(name_, sw, "negative byteOffset");
      const auto n = static_cast<std::size_t>(sc);
      std::size_t istride = 0, vstride = 0;
      const unsigned char* ip =
          view_bytes(a.sparse.indices.bufferView, static_cast<std::size_t>(a.sparse.indices.byteOffset),
                     n, component_size(it), true, istride, sw + " indices");
      const unsigned char* vp =
          view_bytes(a.sparse.values.bufferView, static_cast<std::size_t>(a.sparse.values.byteOffset),
                     n, element, true, vstride, sw + " values");
      for (std::size_t k = 0; k < n; ++k) {
        const double target = component(ip + k * istride, it, false);
        if (!(target < static_cast<double>(a.count)))
          throw Error(name_, sw + " indices",
                      "index " + format_index(target) + " at element " + std::to_string(k) +
                          " is out of range (" + std::to_string(a.count) + " elements)");
        const auto t = static_cast<std::size_t>(target);
        for (std::size_t c = 0; c < components; ++c)
          out[t * components + c] = component(vp + k * vstride + c * csize, a.componentType, normalized);
      }
    }
    return out;
  }

  static std::string format_index(double v) { return std::to_string(static_cast<uint64_t>(v)); }

  void grow_check(std::size_t current, std::size_t extra, const std::string& where,
                  const char* what) const {
    if (extra > limit_ || current > limit_ - extra)
      throw Error(name_, where,
                  std::string("the merged mesh would have more than ") + std::to_string(limit_) +
                      " " + what + " (too much instancing for a file of this size)");
  }

  void add_mesh(std::size_t mesh_index, const Mat4& world) {
    const tinygltf::Mesh& mesh = m_.meshes[mesh_index];
    const Mat3 linear = world.topLeftCorner<3, 3>();
    const Vec3 offset = world.topRightCorner<3, 1>();
    // A negative determinant mirrors the geometry; glTF then defines the
    // winding as clockwise, so flip to keep our counter-clockwise convention.
    const bool flip = linear.determinant() < 0;
    // Primitives of one instance that share a POSITION accessor share vertices.
    std::map<int, std::pair<int32_t, std::size_t>> base_of;
    for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const tinygltf::Primitive& prim = mesh.primitives[pi];
      const std::string where = "meshes[" + std::to_string(mesh_index) + "].primitives[" +
                                std::to_string(pi) + "]";
      const int mode = prim.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          mode != TINYGLTF_MODE_TRIANGLE_FAN)
        continue;  // points and lines carry no surface
      const auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end())
        throw Error(name_, where, "triangle primitive has no POSITION attribute");
      const int pos_accessor = pos_it->second;
      // Draco listed only in extensionsUsed: the uncompressed fallback is read
      // when there is one; without it, say why nothing can be read.
      if (prim.extensions.count("KHR_draco_mesh_compression") && pos_accessor >= 0 &&
          static_cast<std::size_t>(pos_accessor) < m_.accessors.size() &&
          m_.accessors[static_cast<std::size_t>(pos_accessor)].bufferView < 0 &&
          !m_.accessors[static_cast<std::size_t>(pos_accessor)].sparse.isSparse)
        throw Error(name_, where,
                    "the geometry is compressed with KHR_draco_mesh_compression, which is not "
                    "supported, and has no uncompressed fallback");
      auto cached = base_of.find(pos_accessor);
      if (cached == base_of.end()) {
        const std::string acc_where = "accessor " + std::to_string(pos_accessor);
        std::size_t count = 0;
        const std::vector<double> xyz =
            read_accessor(pos_accessor, where + ".attributes.POSITION", true, count);
        grow_check(out_.positions.size(), count, acc_where, "vertices");
        const auto base = static_cast<int32_t>(out_.positions.size());
        reserve_geometric(out_.positions, out_.positions.size() + count);
        for (std::size_t i = 0; i < count; ++i) {
          const Vec3 local(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
          if (!local.allFinite())
            throw Error(name_, acc_where,
                        "element " + std::to_string(i) + " has a non-finite coordinate");
          const Vec3 q = linear * local + offset;
          if (!q.allFinite())
            throw Error(name_, acc_where,
                        "element " + std::to_string(i) +
                            " has a non-finite coordinate after the node transform");
          out_.positions.push_back(q);
        }
        const std::size_t v_count = count;
        cached = base_of.emplace(pos_accessor, std::make_pair(base, v_count)).first;
      }
      const int32_t base = cached->second.first;
      const std::size_t vertex_count = cached->second.second;

      std::vector<uint32_t> idx;
      std::string idx_where = where;
      if (prim.indices >= 0) {
        idx_where = "accessor " + std::to_string(prim.indices);
        std::size_t count = 0;
        const std::vector<double> raw = read_accessor(prim.indices, where + ".indices", false, count);
        idx.resize(count);
        for (std::size_t i = 0; i < count; ++i) idx[i] = static_cast<uint32_t>(raw[i]);
        for (std::size_t i = 0; i < idx.size(); ++i)
          if (idx[i] >= vertex_count)
            throw Error(name_, idx_where,
                        "index " + std::to_string(idx[i]) + " at element " + std::to_string(i) +
                            " is out of range (" + std::to_string(vertex_count) + " vertices)");
      } else if (prim.indices == -1) {
        idx.resize(vertex_count);
        for (std::size_t i = 0; i < vertex_count; ++i) idx[i] = static_cast<uint32_t>(i);
      } else {
        throw Error(name_, where, "indices accessor " + std::to_string(prim.indices) +
                                      " is out of range");
      }

      const std::size_t n = idx.size();
      std::size_t tri_count = 0;
      if (mode == TINYGLTF_MODE_TRIANGLES) {
        if (n % 3 != 0)
          throw Error(name_, idx_where,
                      "triangle list of " + std::to_string(n) + " vertices is not a multiple of 3");
        tri_count = n / 3;
      } else {
        tri_count = n >= 3 ? n - 2 : 0;
      }
      grow_check(out_.triangles.size(), tri_count, idx_where, "triangles");
      reserve_geometric(out_.triangles, out_.triangles.size() + tri_count);
      auto emit = [&](uint32_t a, uint32_t b, uint32_t c, bool skip_degenerate) {
        if (skip_degenerate && (a == b || b == c || a == c)) return;
        std::array<int32_t, 3> t = {base + static_cast<int32_t>(a), base + static_cast<int32_t>(b),
                                    base + static_cast<int32_t>(c)};
        if (flip) std::swap(t[1], t[2]);
        out_.triangles.push_back(t);
      };
      if (mode == TINYGLTF_MODE_TRIANGLES) {
        for (std::size_t i = 0; i + 2 < n; i += 3) emit(idx[i], idx[i + 1], idx[i + 2], false);
      } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        // Odd triangles swap their last two corners to keep one winding;
        // degenerate triangles only stitch strips together and are dropped.
        for (std::size_t i = 0; i + 2 < n; ++i) {
          if (i % 2 == 0) emit(idx[i], idx[i + 1], idx[i + 2], true);
          else emit(idx[i], idx[i + 2], idx[i + 1], true);
        }
      } else {
        for (std::size_t i = 1; i + 1 < n; ++i) emit(idx[0], idx[i], idx[i + 1], true);
      }
    }
  }

  const tinygltf::Model& m_;
  const std::string& name_;
  std::size_t limit_;
  std::size_t zero_limit_;  // most elements an accessor without a bufferView may have
  std::string scene_path_;
  std::vector<char> visited_;
  std::vector<Mat4> world_;  // world transform of each visited node
  TriangleMesh out_;
};

}  // namespace

TriangleMesh parse_gltf(const std::string& bytes, const std::string& name,
                        const std::string& base_dir, bool binary) {
  if (bytes.size() > std::numeric_limits<uint32_t>::max())
    throw Error(name, "", "file too large for glTF (4 GiB or more)");
  const char* json = bytes.data();
  std::size_t json_size = bytes.size();
  if (binary) {
    check_glb_container(bytes, name);
    json += 20;
    json_size = load_le32(reinterpret_cast<const unsigned char*>(bytes.data()) + 12);
  }
  if (json_depth(json, json_size) > kMaxJsonDepth)
    throw Error(name, "", "JSON is nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");

  FsContext ctx;
  ctx.base_dir = base_dir;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&ignore_image, nullptr);
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&fs_exists, &fs_expand, &fs_read, &fs_write, &ctx});
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    if (binary) {
      ok = loader.LoadBinaryFromMemory(&model, &err, &warn,
                                       reinterpret_cast<const unsigned char*>(bytes.data()),
                                       static_cast<unsigned int>(bytes.size()), "");
    } else {
      ok = loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                      static_cast<unsigned int>(bytes.size()), "");
    }
  } catch (const std::exception& e) {
    throw Error(name, "", std::string("invalid glTF: ") + first_line(e.what()));
  }
  if (!ctx.rejected.empty()) throw Error(name, "buffers", ctx.rejected);
  if (!ok) {
    // tinygltf's own words for a missing or short buffer file name the path
    // it tried; say it in terms of the uri the file was written with.
    if (!ctx.missing.empty())
      throw Error(name, "buffers",
                  "buffer file '" + ctx.missing + "' does not exist (uris are relative to the glTF file's folder)");
    const std::size_t req = err.find("requestedBytes ");
    if (err.find("size mismatch") != std::string::npos && req != std::string::npos && !ctx.last_uri.empty())
      throw Error(name, "buffers",
                  "buffer file '" + ctx.last_uri + "' has " + std::to_string(ctx.last_size) +
                      " bytes, fewer than its byteLength of " +
                      std::to_string(std::strtoull(err.c_str() + req + 15, nullptr, 10)) +
                      " (truncated file?)");
    const std::string why = first_line(err);
    throw Error(name, "", "invalid glTF: " + (why.empty() ? std::string("unknown error") : why));
  }
  std::size_t input_bytes = bytes.size() + ctx.external_bytes;
  try {
    return GltfExtractor(model, name, input_bytes).run();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(name, "", std::string("cannot read glTF: ") + e.what());
  }
}

// ------------------------------------------------------------------ writing

std::string serialize_glb(const TriangleMesh& input) {
  mesh_detail::check_writable(input, "");
  const TriangleMesh* mesh = &input;
  TriangleMesh with_normals;
  if (input.normals.empty()) {
    with_normals = input;
    with_normals.compute_vertex_normals();
    mesh = &with_normals;
  }
  const std::size_t nv = mesh->positions.size();
  const std::size_t nf = mesh->triangles.size();
  const uint64_t total = 24ull * nv + 12ull * nf;
  if (total > std::numeric_limits<uint32_t>::max() - (1u << 20))
    throw Error("", "", "mesh too large for a GLB file (4 GiB limit)");

  tinygltf::Model model;
  tinygltf::Buffer buffer;
  buffer.data.resize(static_cast<std::size_t>(total));
  unsigned char* out = buffer.data.data();

  auto put_vectors = [&](const std::vector<Vec3>& vs, std::size_t offset, const char* what,
                         std::vector<double>& lo, std::vector<double>& hi) {
    lo.assign(3, std::numeric_limits<double>::infinity());
    hi.assign(3, -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < vs.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        // Checked before the cast: converting a double beyond the float
        // range is undefined behaviour, not a clean infinity.
        if (!(std::abs(vs[i][k]) <= std::numeric_limits<float>::max()))
          throw Error("", "", std::string("cannot write mesh: ") + what + " " + std::to_string(i) +
                                  " does not fit in float32");
        const auto f = static_cast<float>(vs[i][k]);
        store_le_float(out + offset + 12 * i + 4 * static_cast<std::size_t>(k), f);
        // min/max are of the stored float values, as the spec requires.
        lo[static_cast<std::size_t>(k)] = std::min(lo[static_cast<std::size_t>(k)], double{f});
        hi[static_cast<std::size_t>(k)] = std::max(hi[static_cast<std::size_t>(k)], double{f});
      }
    }
  };

  tinygltf::Accessor pos, nrm, ind;
  put_vectors(mesh->positions, 0, "vertex", pos.minValues, pos.maxValues);
  put_vectors(mesh->normals, 12 * nv, "normal", nrm.minValues, nrm.maxValues);
  uint32_t imin = std::numeric_limits<uint32_t>::max(), imax = 0;
  for (std::size_t t = 0; t < nf; ++t) {
    for (int k = 0; k < 3; ++k) {
      const auto v = static_cast<uint32_t>(mesh->triangles[t][static_cast<std::size_t>(k)]);
      store_le32(out + 24 * nv + 12 * t + 4 * static_cast<std::size_t>(k), v);
      imin = std::min(imin, v);
      imax = std::max(imax, v);
    }
  }
  model.buffers.push_back(std::move(buffer));

  auto add_view = [&](std::size_t offset, std::size_t length, int target) {
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = offset;
    bv.byteLength = length;
    bv.target = target;
    model.bufferViews.push_back(bv);
    return static_cast<int>(model.bufferViews.size() - 1);
  };
  pos.bufferView = add_view(0, 12 * nv, TINYGLTF_TARGET_ARRAY_BUFFER);
  nrm.bufferView = add_view(12 * nv, 12 * nv, TINYGLTF_TARGET_ARRAY_BUFFER);
  ind.bufferView = add_view(24 * nv, 12 * nf, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  for (tinygltf::Accessor* a : {&pos, &nrm}) {
    a->componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a->type = TINYGLTF_TYPE_VEC3;
    a->count = nv;
  }
  ind.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  ind.type = TINYGLTF_TYPE_SCALAR;
  ind.count = 3 * nf;
  ind.minValues = {static_cast<double>(imin)};
  ind.maxValues = {static_cast<double>(imax)};
  model.accessors = {pos, nrm, ind};

  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = 0;
  prim.attributes["NORMAL"] = 1;
  prim.indices = 2;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh gmesh;
  gmesh.primitives.push_back(prim);
  model.meshes.push_back(gmesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  model.asset.version = "2.0";
  model.asset.generator = "libautosculpt";

  std::ostringstream os;
  tinygltf::TinyGLTF writer;
  bool ok = false;
  try {
    ok = writer.WriteGltfSceneToStream(&model, os, false, true);
  } catch (const std::exception& e) {
    throw Error("", "", std::string("cannot write GLB: ") + e.what());
  }
  if (!ok || !os) throw Error("", "", "cannot write GLB");
  return os.str();
}

}  // namespace autosculpt
