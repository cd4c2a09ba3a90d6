// PLY reader: ascii, binary_little_endian and binary_big_endian, format 1.0.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <set>
#include <string_view>
#include <system_error>

#include "autosculpt/core/error.h"
#include "autosculpt/mesh/mesh_io.h"
#include "mesh/mesh_io_internal.h"

namespace autosculpt {

namespace {

using mesh_detail::kMaxElements;
using mesh_detail::quote;

enum class Scalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };
enum class Format { Ascii, BinaryLittleEndian, BinaryBigEndian };

std::size_t scalar_size(Scalar s) {
  switch (s) {
    case Scalar::Int8:
    case Scalar::UInt8: return 1;
    case Scalar::Int16:
    case Scalar::UInt16: return 2;
    case Scalar::Int32:
    case Scalar::UInt32:
    case Scalar::Float32: return 4;
    case Scalar::Float64: return 8;
  }
  return 1;
}

bool is_integer(Scalar s) { return s != Scalar::Float32 && s != Scalar::Float64; }

bool parse_scalar_name(std::string_view n, Scalar& s) {
  if (n == "char" || n == "int8") s = Scalar::Int8;
  else if (n == "uchar" || n == "uint8") s = Scalar::UInt8;
  else if (n == "short" || n == "int16") s = Scalar::Int16;
  else if (n == "ushort" || n == "uint16") s = Scalar::UInt16;
  else if (n == "int" || n == "int32") s = Scalar::Int32;
  else if (n == "uint" || n == "uint32") s = Scalar::UInt32;
  else if (n == "float" || n == "float32") s = Scalar::Float32;
  else if (n == "double" || n == "float64") s = Scalar::Float64;
  else return false;
  return true;
}

struct Property {
  std::string name;
  bool is_list = false;
  Scalar type = Scalar::Float32;        // item type for lists
  Scalar count_type = Scalar::UInt8;    // lists only
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> properties;
  std::size_t header_line = 0;

  int find(std::string_view prop) const {
    for (std::size_t i = 0; i < properties.size(); ++i)
      if (properties[i].name == prop) return static_cast<int>(i);
    return -1;
  }
  // Bytes per instance when no property is a list (binary formats), else 0.
  std::size_t fixed_size() const {
    std::size_t s = 0;
    for (const Property& p : properties) {
      if (p.is_list) return 0;
      s += scalar_size(p.type);
    }
    return s;
  }
};

// A value for a message: integral values without a fraction, others shortest.
std::string format_number(double v) {
  char buf[64];
  const auto r = std::abs(v) < 9e15 && v == std::floor(v)
                     ? std::to_chars(buf, buf + sizeof buf, static_cast<int64_t>(v))
                     : std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  while (i < line.size()) {
    while (i < line.size() && space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !space(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
}

class PlyParser {
public:
  PlyParser(const std::string& bytes, const std::string& name) : bytes_(bytes), name_(name) {}

  TriangleMesh parse() {
    parse_header();
    for (const Element& e : elements_) {
      if (e.name == "vertex") {
        read_vertices(e);
      } else if (e.name == "face") {
        read_faces(e);
      } else {
        skip_element(e);
      }
    }
    if (!have_vertex_) throw Error(name_, "header", "no 'vertex' element");
    if (!have_face_) throw Error(name_, "header", "no 'face' element");
    const std::size_t n = mesh_.positions.size();
    for (std::size_t t = 0; t < mesh_.triangles.size(); ++t) {
      for (int32_t v : mesh_.triangles[t]) {
        if (static_cast<std::size_t>(v) >= n)
          throw Error(name_, "face " + std::to_string(triangle_faces_[t]),
                      "vertex index " + std::to_string(v) + " is out of range (" +
                          std::to_string(n) + " vertices)");
      }
    }
    mesh_detail::fix_concave_polygons(mesh_, polygons_);
    mesh_detail::finish_read_mesh(mesh_, name_);
    return std::move(mesh_);
  }

private:
  // ------------------------------------------------------------------ header
  void parse_header() {
    std::vector<std::string_view> tok;
    std::size_t pos = 0, line = 0;
    bool have_format = false;
    std::set<std::string> element_names;
    for (;;) {
      if (pos >= bytes_.size()) throw Error(name_, "header", "truncated header (no end_header)");
      ++line;
      std::size_t end = bytes_.find('\n', pos);
      const bool last = end == std::string::npos;
      if (last) end = bytes_.size();
      const std::string_view text = std::string_view(bytes_).substr(pos, end - pos);
      pos = last ? end : end + 1;
      const std::string where = "header line " + std::to_string(line);
      split(text, tok);
      if (line == 1) {
        if (tok.size() != 1 || tok[0] != "ply") throw Error(name_, "", "not a PLY file (no 'ply' magic)");
        continue;
      }
      if (tok.empty()) continue;
      const std::string_view key = tok[0];
      if (key == "comment" || key == "obj_info") continue;
      if (key == "format") {
        if (tok.size() != 3) throw Error(name_, where, "malformed format line");
        if (tok[1] == "ascii") format_ = Format::Ascii;
        else if (tok[1] == "binary_little_endian") format_ = Format::BinaryLittleEndian;
        else if (tok[1] == "binary_big_endian") format_ = Format::BinaryBigEndian;
        else throw Error(name_, where, "unknown format " + quote(tok[1]));
        if (tok[2] != "1.0" && tok[2] != "1")
          throw Error(name_, where, "unsupported PLY version " + quote(tok[2]));
        have_format = true;
      } else if (key == "element") {
        if (tok.size() != 3) throw Error(name_, where, "malformed element line");
        Element e;
        e.name = std::string(tok[1]);
        e.header_line = line;
        uint64_t count = 0;
        const auto [p, ec] = std::from_chars(tok[2].data(), tok[2].data() + tok[2].size(), count);
        if (ec != std::errc() || p != tok[2].data() + tok[2].size())
          throw Error(name_, where, "element count " + quote(tok[2]) + " is not a non-negative integer");
        if (count > kMaxElements)
          throw Error(name_, where, "element " + quote(e.name) + " count " + std::to_string(count) +
                                        " exceeds the limit of " + std::to_string(kMaxElements));
        e.count = static_cast<std::size_t>(count);
        if (!element_names.insert(e.name).second)
          throw Error(name_, where, "duplicate element " + quote(e.name));
        elements_.push_back(std::move(e));
      } else if (key == "property") {
        if (elements_.empty()) throw Error(name_, where, "property before any element");
        Property p;
        if (tok.size() >= 2 && tok[1] == "list") {
          if (tok.size() != 5) throw Error(name_, where, "malformed list property line");
          if (!parse_scalar_name(tok[2], p.count_type))
            throw Error(name_, where, "unknown type " + quote(tok[2]));
          if (!is_integer(p.count_type))
            throw Error(name_, where, "list count type must be an integer type");
          if (!parse_scalar_name(tok[3], p.type))
            throw Error(name_, where, "unknown type " + quote(tok[3]));
          p.is_list = true;
          p.name = std::string(tok[4]);
        } else {
          if (tok.size() != 3) throw Error(name_, where, "malformed property line");
          if (!parse_scalar_name(tok[1], p.type))
            throw Error(name_, where, "unknown type " + quote(tok[1]));
          p.name = std::string(tok[2]);
        }
        elements_.back().properties.push_back(std::move(p));
      } else if (key == "end_header") {
        if (tok.size() != 1) throw Error(name_, where, "malformed end_header line");
        break;
      } else {
        throw Error(name_, where, "unknown header keyword " + quote(key));
      }
    }
    if (!have_format) throw Error(name_, "header", "no format line");
    pos_ = pos;
  }

  // ------------------------------------------------------------------ body
  [[noreturn]] void truncated(const Element& e, std::size_t i) const {
    throw Error(name_, e.name + " " + std::to_string(i),
                "unexpected end of data (truncated file?)");
  }

  std::size_t remaining() const { return bytes_.size() - pos_; }

  // Next ascii token, or an empty view at the end of the data.
  std::string_view token() {
    auto space = [](char c) {
      return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
    };
    while (pos_ < bytes_.size() && space(bytes_[pos_])) ++pos_;
    const std::size_t start = pos_;
    while (pos_ < bytes_.size() && !space(bytes_[pos_])) ++pos_;
    return std::string_view(bytes_).substr(start, pos_ - start);
  }

  // Reads one value of type `s` (ascii or binary), widened to double; every
  // PLY scalar type is exactly representable.
  double value(Scalar s, const Element& e, std::size_t i) {
    if (format_ == Format::Ascii) {
      const std::string_view t = token();
      if (t.empty()) truncated(e, i);
      if (is_integer(s)) {
        std::string_view d = t;
        if (d[0] == '+') d.remove_prefix(1);
        int64_t v = 0;
        const auto [p, ec] = std::from_chars(d.data(), d.data() + d.size(), v);
        if (ec != std::errc() || p != d.data() + d.size() || d.empty())
          throw Error(name_, e.name + " " + std::to_string(i),
                      "expected an integer, got " + quote(t));
        int64_t lo = 0, hi = 0;
        switch (s) {
          case Scalar::Int8: lo = INT8_MIN; hi = INT8_MAX; break;
          case Scalar::UInt8: hi = UINT8_MAX; break;
          case Scalar::Int16: lo = INT16_MIN; hi = INT16_MAX; break;
          case Scalar::UInt16: hi = UINT16_MAX; break;
          case Scalar::Int32: lo = INT32_MIN; hi = INT32_MAX; break;
          default: hi = UINT32_MAX; break;
        }
        if (v < lo || v > hi)
          throw Error(name_, e.name + " " + std::to_string(i),
                      "value " + quote(t) + " is out of range for its type");
        return static_cast<double>(v);
      }
      std::string_view d = t;
      if (d[0] == '+') d.remove_prefix(1);
      double v = 0.0;
      const auto [p, ec] = std::from_chars(d.data(), d.data() + d.size(), v);
      if (ec == std::errc::result_out_of_range)
        throw Error(name_, e.name + " " + std::to_string(i), "number " + quote(t) + " is out of range");
      if (ec != std::errc() || p != d.data() + d.size() || d.empty())
        throw Error(name_, e.name + " " + std::to_string(i), "expected a number, got " + quote(t));
      if (s == Scalar::Float32) {
        // Converting a double beyond the float range is undefined; such a
        // value is not a float32 anyway.
        if (std::abs(v) > std::numeric_limits<float>::max())
          throw Error(name_, e.name + " " + std::to_string(i),
                      "number " + quote(t) + " is out of range for float");
        v = static_cast<double>(static_cast<float>(v));
      }
      return v;
    }
    const std::size_t size = scalar_size(s);
    if (remaining() < size) truncated(e, i);
    unsigned char b[8];
    std::memcpy(b, bytes_.data() + pos_, size);
    pos_ += size;
    uint64_t u = 0;
    if (format_ == Format::BinaryLittleEndian) {
      for (std::size_t k = size; k-- > 0;) u = (u << 8) | b[k];
    } else {
      for (std::size_t k = 0; k < size; ++k) u = (u << 8) | b[k];
    }
    switch (s) {
      case Scalar::Int8: return static_cast<int8_t>(static_cast<uint8_t>(u));
      case Scalar::UInt8: return static_cast<uint8_t>(u);
      case Scalar::Int16: return static_cast<int16_t>(static_cast<uint16_t>(u));
      case Scalar::UInt16: return static_cast<uint16_t>(u);
      case Scalar::Int32: return static_cast<int32_t>(static_cast<uint32_t>(u));
      case Scalar::UInt32: return static_cast<uint32_t>(u);
      case Scalar::Float32: {
        const auto bits = static_cast<uint32_t>(u);
        float f;
        std::memcpy(&f, &bits, 4);
        return static_cast<double>(f);
      }
      case Scalar::Float64: {
        double d;
        std::memcpy(&d, &u, 8);
        return d;
      }
    }
    return 0.0;
  }

  // Reads a list's item count and checks it against the data that is left, so
  // a corrupt count cannot drive a long loop or an allocation.
  std::size_t list_count(const Property& p, const Element& e, std::size_t i) {
    const double c = value(p.count_type, e, i);
    if (c < 0) throw Error(name_, e.name + " " + std::to_string(i), "negative list count");
    const auto n = static_cast<std::size_t>(c);
    const std::size_t per_item = format_ == Format::Ascii ? 1 : scalar_size(p.type);
    if (n > kMaxElements || n > remaining() / per_item + (format_ == Format::Ascii ? 1 : 0))
      throw Error(name_, e.name + " " + std::to_string(i),
                  "list of " + std::to_string(n) + " items runs past the end of the data (truncated file?)");
    return n;
  }

  void skip_property(const Property& p, const Element& e, std::size_t i) {
    if (!p.is_list) {
      value(p.type, e, i);
      return;
    }
    const std::size_t n = list_count(p, e, i);
    if (format_ != Format::Ascii) {
      pos_ += n * scalar_size(p.type);  // list_count checked the bytes are there
      return;
    }
    for (std::size_t k = 0; k < n; ++k) value(p.type, e, i);
  }

  // True when the element was skipped in one step (binary, fixed-size rows).
  bool skip_fixed(const Element& e) {
    if (e.properties.empty() || e.count == 0) return true;
    if (format_ == Format::Ascii) return false;
    const std::size_t row = e.fixed_size();
    if (row == 0) return false;
    if (e.count > remaining() / row) truncated(e, remaining() / row);
    pos_ += e.count * row;
    return true;
  }

  void skip_element(const Element& e) {
    if (skip_fixed(e)) return;
    for (std::size_t i = 0; i < e.count; ++i)
      for (const Property& p : e.properties) skip_property(p, e, i);
  }

  void read_vertices(const Element& e) {
    have_vertex_ = true;
    int axis[3] = {e.find("x"), e.find("y"), e.find("z")};
    for (int k = 0; k < 3; ++k) {
      if (axis[k] < 0)
        throw Error(name_, "header line " + std::to_string(e.header_line),
                    std::string("vertex element has no '") + "xyz"[k] + "' property");
      if (e.properties[static_cast<std::size_t>(axis[k])].is_list)
        throw Error(name_, "header line " + std::to_string(e.header_line),
                    std::string("vertex property '") + "xyz"[k] + "' is a list");
    }
    // Reserve no more than the remaining data could hold.
    const std::size_t row = format_ == Format::Ascii ? 2 * e.properties.size() - 1
                                                     : std::max<std::size_t>(e.fixed_size(), 1);
    mesh_.positions.reserve(std::min(e.count, remaining() / row + 1));
    for (std::size_t i = 0; i < e.count; ++i) {
      Vec3 p = Vec3::Zero();
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& prop = e.properties[k];
        if (prop.is_list) {
          skip_property(prop, e, i);
          continue;
        }
        const double v = value(prop.type, e, i);
        for (int a = 0; a < 3; ++a)
          if (static_cast<int>(k) == axis[a]) p[a] = v;
      }
      if (!p.allFinite())
        throw Error(name_, "vertex " + std::to_string(i), "non-finite coordinate");
      mesh_.positions.push_back(p);
    }
  }

  void read_faces(const Element& e) {
    have_face_ = true;
    int list = e.find("vertex_indices");
    if (list < 0) list = e.find("vertex_index");
    if (list < 0)
      throw Error(name_, "header line " + std::to_string(e.header_line),
                  "face element has no 'vertex_indices' list");
    const Property& lp = e.properties[static_cast<std::size_t>(list)];
    if (!lp.is_list)
      throw Error(name_, "header line " + std::to_string(e.header_line),
                  "face property '" + lp.name + "' is not a list");
    std::vector<int32_t> poly;
    for (std::size_t i = 0; i < e.count; ++i) {
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& prop = e.properties[k];
        if (static_cast<int>(k) != list) {
          skip_property(prop, e, i);
          continue;
        }
        const std::size_t n = list_count(prop, e, i);
        // A face of 0, 1 or 2 vertices is an error, not skipped: no exporter
        // writes one for a surface (edges have their own element), so it
        // means a corrupt or misread body, as in OBJ.
        if (n < 3)
          throw Error(name_, "face " + std::to_string(i),
                      "face needs at least 3 vertices, got " + std::to_string(n));
        if (mesh_.triangles.size() + (n - 2) > kMaxElements)
          throw Error(name_, "face " + std::to_string(i), "too many faces");
        poly.clear();
        for (std::size_t j = 0; j < n; ++j) {
          const double v = value(prop.type, e, i);
          if (!(v >= 0 && v < static_cast<double>(kMaxElements) && v == std::floor(v)))
            throw Error(name_, "face " + std::to_string(i),
                        "vertex index " + format_number(v) +
                            (v == std::floor(v) ? " is out of range" : " is not an integer"));
          poly.push_back(static_cast<int32_t>(v));
        }
        // Fan now; concave polygons are re-triangulated once the vertices are
        // read (a face element may come before the vertex element).
        if (n > 3) polygons_.add(mesh_.triangles.size(), poly.data(), n);
        for (std::size_t j = 2; j < n; ++j) {
          mesh_.triangles.push_back({poly[0], poly[j - 1], poly[j]});
          triangle_faces_.push_back(i);
        }
      }
    }
  }

  const std::string& bytes_;
  const std::string& name_;
  Format format_ = Format::Ascii;
  std::vector<Element> elements_;
  std::size_t pos_ = 0;
  bool have_vertex_ = false;
  bool have_face_ = false;
  TriangleMesh mesh_;
  std::vector<std::size_t> triangle_faces_;
  mesh_detail::Polygons polygons_;
};

}  // namespace

TriangleMesh parse_ply(const std::string& bytes, const std::string& name) {
  return PlyParser(bytes, name).parse();
}

}  // namespace autosculpt
