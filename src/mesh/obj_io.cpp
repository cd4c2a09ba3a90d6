// OBJ reader and writer.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string_view>
#include <system_error>

#include "autosculpt/core/error.h"
#include "autosculpt/mesh/mesh_io.h"
#include "mesh/mesh_io_internal.h"

namespace autosculpt {

namespace {

using mesh_detail::kMaxElements;
using mesh_detail::quote;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }

// Splits one line (without its line break) into whitespace-separated tokens,
// dropping a trailing '#' comment.
void tokenize(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  const std::size_t hash = line.find('#');
  if (hash != std::string_view::npos) line = line.substr(0, hash);
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
}

class ObjParser {
public:
  ObjParser(const std::string& bytes, const std::string& name) : bytes_(bytes), name_(name) {}

  TriangleMesh parse() {
    std::vector<std::string_view> tok;
    std::string joined;
    std::size_t pos = 0;
    std::size_t physical = 0;
    // Windows tools (and some exporters' "UTF-8" option) start with a BOM.
    if (bytes_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos = 3;
    while (pos < bytes_.size()) {
      std::string_view text = next_line(pos, physical);
      line_ = physical;
      // A backslash at the end of a line (outside a comment) continues the
      // record on the next line, as Maya and ZBrush write long faces.
      if (continued(text)) {
        joined.clear();
        while (continued(text)) {
          joined.append(strip_continuation(text));
          joined += ' ';
          if (pos >= bytes_.size()) break;
          text = next_line(pos, physical);
        }
        if (!continued(text)) joined.append(text);
        text = joined;
      }
      tokenize(text, tok);
      if (tok.empty()) continue;
      if (tok[0] == "v") {
        vertex(tok);
      } else if (tok[0] == "vt") {
        ++texcoord_count_;
      } else if (tok[0] == "vn") {
        ++normal_count_;
      } else if (tok[0] == "f") {
        face(tok);
      }
      // Every other record (o, g, s, usemtl, mtllib, l, p, ...) does not
      // change the triangle geometry and is ignored.
    }
    // Positive indices may refer forward; check them against the final counts.
    if (max_texcoord_.index >= static_cast<int64_t>(texcoord_count_))
      throw Error(name_, "line " + std::to_string(max_texcoord_.line),
                  "face refers to texture coordinate " + std::to_string(max_texcoord_.index + 1) +
                      " but the file has " + std::to_string(texcoord_count_));
    if (max_normal_.index >= static_cast<int64_t>(normal_count_))
      throw Error(name_, "line " + std::to_string(max_normal_.line),
                  "face refers to normal " + std::to_string(max_normal_.index + 1) +
                      " but the file has " + std::to_string(normal_count_));
    const std::size_t n = mesh_.positions.size();
    for (std::size_t t = 0; t < mesh_.triangles.size(); ++t) {
      for (int32_t v : mesh_.triangles[t]) {
        if (static_cast<std::size_t>(v) >= n)
          throw Error(name_, "line " + std::to_string(triangle_lines_[t]),
                      "face refers to vertex " + std::to_string(int64_t{v} + 1) + " but the file has " +
                          std::to_string(n) + " vertices");
      }
    }
    mesh_detail::fix_concave_polygons(mesh_, polygons_);
    mesh_detail::finish_read_mesh(mesh_, name_);
    return std::move(mesh_);
  }

private:
  // The physical line at `pos` (without its CR, LF or CRLF), advancing `pos`
  // past it and counting it.
  std::string_view next_line(std::size_t& pos, std::size_t& count) const {
    ++count;
    std::size_t end = bytes_.find_first_of("\r\n", pos);
    if (end == std::string::npos) end = bytes_.size();
    const std::string_view text = std::string_view(bytes_).substr(pos, end - pos);
    pos = end;
    if (pos < bytes_.size())
      pos += (bytes_[pos] == '\r' && pos + 1 < bytes_.size() && bytes_[pos + 1] == '\n') ? 2 : 1;
    return text;
  }

  // True when `text` ends with a backslash (trailing spaces allowed) that is
  // not inside a '#' comment.
  static bool continued(std::string_view text) {
    if (text.find('#') != std::string_view::npos) return false;
    std::size_t n = text.size();
    while (n > 0 && is_space(text[n - 1])) --n;
    return n > 0 && text[n - 1] == '\\';
  }

  static std::string_view strip_continuation(std::string_view text) {
    std::size_t n = text.size();
    while (n > 0 && is_space(text[n - 1])) --n;
    return text.substr(0, n - 1);
  }

  [[noreturn]] void fail(const std::string& message) const {
    throw Error(name_, "line " + std::to_string(line_), message);
  }

  double number(std::string_view s) const {
    std::string_view digits = s;
    if (!digits.empty() && digits[0] == '+') digits.remove_prefix(1);
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (ec == std::errc::result_out_of_range) fail("number " + quote(s) + " is out of range");
    if (ec != std::errc() || ptr != digits.data() + digits.size() || digits.empty())
      fail("expected a number, got " + quote(s));
    if (!std::isfinite(value)) fail("non-finite coordinate " + quote(s));
    return value;
  }

  void vertex(const std::vector<std::string_view>& tok) {
    if (tok.size() < 4) fail("vertex record needs 3 coordinates");
    if (mesh_.positions.size() >= kMaxElements) fail("too many vertices");
    // Optional w or r g b after x y z do not affect the shape.
    mesh_.positions.emplace_back(number(tok[1]), number(tok[2]), number(tok[3]));
  }

  // Parses one signed integer at the start of `s`, advancing it.
  bool integer(std::string_view& s, int64_t& value) const {
    const char* first = s.data();
    if (!s.empty() && s[0] == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, s.data() + s.size(), value);
    if (ec != std::errc() || ptr == first) return false;
    s.remove_prefix(static_cast<std::size_t>(ptr - s.data()));
    return true;
  }

  // Resolves a 1-based (or negative, relative) OBJ index against `count`
  // elements defined so far; returns the 0-based index. Positive indices may
  // refer forward; they are range-checked once the whole file is read.
  int64_t resolve(int64_t index, std::size_t count, const char* what,
                  std::string_view token) const {
    if (index == 0) fail("face " + std::string(what) + " index 0 in " + quote(token) +
                         " is invalid (OBJ indices start at 1)");
    if (index > 0) {
      if (static_cast<uint64_t>(index) > kMaxElements)
        fail("face " + std::string(what) + " index in " + quote(token) + " is out of range");
      return index - 1;
    }
    if (static_cast<uint64_t>(-(index + 1)) >= count)
      fail("face " + std::string(what) + " index " + std::to_string(index) + " in " +
           quote(token) + " refers before the first " + what + " (" + std::to_string(count) +
           " defined so far)");
    return static_cast<int64_t>(count) + index;
  }

  struct MaxRef {
    int64_t index = -1;  // largest 0-based index referenced
    std::size_t line = 0;
  };
  void note_forward(int64_t index, MaxRef& max) const {
    if (index > max.index) max = {index, line_};
  }

  int32_t face_vertex(std::string_view token) {
    std::string_view s = token;
    int64_t v = 0;
    if (!integer(s, v)) fail("malformed face vertex " + quote(token));
    const int64_t resolved = resolve(v, mesh_.positions.size(), "vertex", token);
    // Optional /vt, //vn or /vt/vn: checked for form (and relative indices for
    // range), then dropped.
    if (!s.empty()) {
      if (s[0] != '/') fail("malformed face vertex " + quote(token));
      s.remove_prefix(1);
      if (s.empty()) fail("malformed face vertex " + quote(token));
      int64_t vt = 0;
      if (s[0] != '/') {
        if (!integer(s, vt)) fail("malformed face vertex " + quote(token));
        note_forward(resolve(vt, texcoord_count_, "texture coordinate", token), max_texcoord_);
      }
      if (!s.empty()) {
        if (s[0] != '/') fail("malformed face vertex " + quote(token));
        s.remove_prefix(1);
        int64_t vn = 0;
        if (!integer(s, vn)) fail("malformed face vertex " + quote(token));
        note_forward(resolve(vn, normal_count_, "normal", token), max_normal_);
        if (!s.empty()) fail("malformed face vertex " + quote(token));
      }
    }
    return static_cast<int32_t>(resolved);
  }

  void face(const std::vector<std::string_view>& tok) {
    const std::size_t corners = tok.size() - 1;
    if (corners < 3) fail("face needs at least 3 vertices, got " + std::to_string(corners));
    if (mesh_.triangles.size() + (corners - 2) > kMaxElements) fail("too many faces");
    poly_.clear();
    for (std::size_t i = 1; i < tok.size(); ++i) poly_.push_back(face_vertex(tok[i]));
    // Fan triangulation keeps the polygon's winding; concave polygons are
    // re-triangulated once every vertex is known (indices may refer forward).
    if (corners > 3) polygons_.add(mesh_.triangles.size(), poly_.data(), corners);
    for (std::size_t i = 2; i < corners; ++i) {
      mesh_.triangles.push_back({poly_[0], poly_[i - 1], poly_[i]});
      triangle_lines_.push_back(line_);
    }
  }

  const std::string& bytes_;
  const std::string& name_;
  std::size_t line_ = 0;
  std::size_t texcoord_count_ = 0;
  std::size_t normal_count_ = 0;
  MaxRef max_texcoord_, max_normal_;
  TriangleMesh mesh_;
  std::vector<std::size_t> triangle_lines_;
  std::vector<int32_t> poly_;
  mesh_detail::Polygons polygons_;
};

void append_double(std::string& out, double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general,
                               std::numeric_limits<double>::max_digits10);
  out.append(buf, r.ptr);
}

void append_int(std::string& out, int64_t v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace

TriangleMesh parse_obj(const std::string& bytes, const std::string& name) {
  return ObjParser(bytes, name).parse();
}

std::string serialize_obj(const TriangleMesh& mesh) {
  mesh_detail::check_writable(mesh, "");
  const bool with_normals = !mesh.normals.empty();
  std::string out = "# written by libautosculpt\n";
  out.reserve(mesh.positions.size() * (with_normals ? 140 : 70) + mesh.triangles.size() * 40);
  auto vec = [&out](const char* tag, const Vec3& v) {
    out += tag;
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_double(out, v[k]);
    }
    out += '\n';
  };
  for (const Vec3& p : mesh.positions) vec("v", p);
  if (with_normals)
    for (const Vec3& n : mesh.normals) vec("vn", n);
  for (const auto& tri : mesh.triangles) {
    out += 'f';
    for (int32_t v : tri) {
      out += ' ';
      append_int(out, int64_t{v} + 1);
      if (with_normals) {
        out += "//";
        append_int(out, int64_t{v} + 1);
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace autosculpt
