#include "io/json_tree.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include <nlohmann/json.hpp>

namespace autosculpt::io_detail {

namespace {

using json = nlohmann::json;

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return r;
}

bool literal_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
         c == '+' || c == '-' || c == '.';
}

// "line L, column C" of byte offset `pos` (1-based, as nlohmann counts).
std::string line_column(const std::string& text, std::size_t pos) {
  pos = std::min(pos, text.size());
  std::size_t line = 1, col = 0;
  for (std::size_t i = 0; i < pos; ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 0;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

}  // namespace

// ------------------------------------------------------------------ paths

bool is_identifier(std::string_view s) {
  if (s.empty()) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const bool alpha = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
    const bool digit = c >= '0' && c <= '9';
    if (!(alpha || (i > 0 && digit))) return false;
  }
  return true;
}

void append_json_string(std::string& out, std::string_view s) {
  static const char* hex = "0123456789abcdef";
  out.push_back('"');
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default:
        if (c < 0x20) {
          out += "\\u00";
          out.push_back(hex[c >> 4]);
          out.push_back(hex[c & 15]);
        } else {
          out.push_back(ch);
        }
    }
  }
  out.push_back('"');
}

std::string JsonPath::str() const {
  std::vector<const JsonPath*> chain;
  for (const JsonPath* p = this; p && !p->root; p = p->parent) chain.push_back(p);
  std::string s;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const JsonPath& seg = **it;
    if (seg.index >= 0) {
      s += '[';
      s += std::to_string(seg.index);
      s += ']';
    } else if (is_identifier(seg.key)) {
      if (!s.empty()) s += '.';
      s += seg.key;
    } else {
      s += '[';
      append_json_string(s, seg.key);
      s += ']';
    }
  }
  return s;
}

// ------------------------------------------------------------------ numbers out

void append_json_integer(std::string& out, std::int64_t x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

void append_json_number(std::string& out, double x, const JsonPath& where) {
  if (!std::isfinite(x)) {
    throw Error("", where.str(), std::string("cannot write a non-finite number (") +
                                     (std::isnan(x) ? "NaN" : "infinity") + ")");
  }
  if (x == 0) x = 0;  // -0 would read back as the integer 0: write it as 0 from the start
  char buf[64];
  // Shortest representation that reads back to the same double (Ryu, exact).
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

// ------------------------------------------------------------------ parsing

struct JsonTreeBuilder {
  struct Level {
    std::uint32_t node;
    std::uint32_t last = kNoNode;
  };

  JsonTree& tree;
  const std::string& text;
  std::vector<Level> stack;
  std::uint32_t pending_key = 0;  // key id of the member about to be added
  // Keys repeat ("p", "n", "pressure", ...): a small direct-mapped cache of
  // recent keys lets most of them share one entry of the key table.
  std::array<std::uint32_t, 64> key_cache{};

  // Set when a callback stops the parse or nlohmann reports an error.
  bool failed = false;
  std::string error_path, error_message;

  JsonTreeBuilder(JsonTree& t, const std::string& s) : tree(t), text(s) {
    tree.keys_.emplace_back(0, 0);  // key id 0: no key
  }

  std::string_view key_text(std::uint32_t id) const {
    const auto& k = tree.keys_[id];
    return {tree.arena_.data() + k.first, k.second};
  }

  // The path of the value about to be added (or of the container on top).
  std::string value_path(bool include_pending) const {
    std::vector<JsonPath> segs;
    segs.reserve(stack.size() + 2);  // no reallocation: parent pointers stay valid
    segs.push_back(JsonPath{});
    for (std::size_t lvl = 1; lvl <= stack.size(); ++lvl) {
      if (lvl == stack.size() && !include_pending) break;
      const JsonNode& parent = tree.nodes_[stack[lvl - 1].node];
      if (parent.kind() == JsonKind::Array) {
        segs.push_back(segs.back().at(static_cast<std::int64_t>(parent.v.c.size) -
                                      (lvl < stack.size() ? 1 : 0)));
      } else {
        const std::uint32_t id = lvl < stack.size() ? tree.nodes_[stack[lvl].node].key_id() : pending_key;
        segs.push_back(segs.back().child(key_text(id)));
      }
    }
    return segs.back().str();
  }

  bool stop(std::string path, std::string message) {
    failed = true;
    error_path = std::move(path);
    error_message = std::move(message);
    return false;
  }

  static JsonNode make(JsonKind kind) {
    JsonNode n;
    n.meta = static_cast<std::uint32_t>(kind);
    return n;
  }

  bool add(JsonNode n, std::uint32_t* index = nullptr) {
    const auto id = static_cast<std::uint32_t>(tree.nodes_.size());
    if (!stack.empty()) {
      Level& top = stack.back();
      JsonNode& parent = tree.nodes_[top.node];
      if (parent.kind() == JsonKind::Object) n.meta |= pending_key << 3;
      if (top.last == kNoNode) {
        parent.v.c.first = id;
      } else {
        tree.nodes_[top.last].next = id;
      }
      top.last = id;
      ++parent.v.c.size;
    } else if (id != 0) {
      return stop("", "more than one top-level value");  // nlohmann forbids this already
    }
    tree.nodes_.push_back(n);
    if (index) *index = id;
    return true;
  }

  std::uint32_t append(const std::string& s) {
    const auto off = static_cast<std::uint32_t>(tree.arena_.size());
    tree.arena_.append(s);
    return off;
  }

  // --- the SAX interface nlohmann::json::sax_parse calls
  bool null() { return add(make(JsonKind::Null)); }
  bool boolean(bool b) {
    JsonNode n = make(JsonKind::Bool);
    n.v.b = b;
    return add(n);
  }
  bool number_integer(json::number_integer_t x) {
    JsonNode n = make(JsonKind::Integer);
    n.v.i = x;
    return add(n);
  }
  bool number_unsigned(json::number_unsigned_t x) {
    JsonNode n = make(JsonKind::Unsigned);
    n.v.u = x;
    return add(n);
  }
  bool number_float(json::number_float_t x, const std::string& literal) {
    if (!std::isfinite(x))
      return stop(value_path(true), "number " + literal + " is out of range (not finite)");
    JsonNode n = make(JsonKind::Float);
    n.v.d = x;
    return add(n);
  }
  bool string(std::string& s) {
    JsonNode n = make(JsonKind::String);
    n.v.s.off = append(s);
    n.v.s.len = static_cast<std::uint32_t>(s.size());
    return add(n);
  }
  bool binary(json::binary_t&) { return stop("", "binary values are not JSON"); }
  bool start_container(JsonKind kind) {
    if (stack.size() >= static_cast<std::size_t>(JsonTree::kMaxDepth))
      return stop(value_path(true), "nested deeper than " + std::to_string(JsonTree::kMaxDepth) +
                                        " levels");
    JsonNode n = make(kind);
    n.v.c.first = kNoNode;
    n.v.c.size = 0;
    std::uint32_t id = 0;
    if (!add(n, &id)) return false;
    stack.push_back(Level{id});
    return true;
  }
  bool start_object(std::size_t) { return start_container(JsonKind::Object); }
  bool start_array(std::size_t) { return start_container(JsonKind::Array); }
  bool end_object() {
    stack.pop_back();
    return true;
  }
  bool end_array() {
    stack.pop_back();
    return true;
  }
  bool key(std::string& k) {
    const std::size_t slot =
        (k.size() * 31u + (k.empty() ? 0u : static_cast<unsigned char>(k[0]) * 7u +
                                                static_cast<unsigned char>(k.back()))) & 63u;
    const std::uint32_t cached = key_cache[slot];
    if (cached != 0 && key_text(cached) == k) {
      pending_key = cached;
      return true;
    }
    const std::uint32_t off = append(k);
    tree.keys_.emplace_back(off, static_cast<std::uint32_t>(k.size()));
    pending_key = static_cast<std::uint32_t>(tree.keys_.size() - 1);
    key_cache[slot] = pending_key;
    return true;
  }

  bool parse_error(std::size_t position, const std::string& /*last_token*/,
                   const nlohmann::detail::exception& ex) {
    failed = true;
    const std::string what = ex.what();
    if (ex.id == 406) {  // out_of_range.406: a number that overflows a double
      std::string lit = what.substr(std::min(what.size(), what.find('\'') + 1));
      if (!lit.empty() && lit.back() == '\'') lit.pop_back();
      error_path = value_path(true);
      error_message = "number " + lit + " is out of range (not finite)";
      return false;
    }
    // NaN and Infinity literals: name the field, as for any non-finite number.
    if (what.find("while parsing value") != std::string::npos && position > 0) {
      std::size_t i = std::min(position, text.size()) - 1;
      std::size_t b = i + 1;
      while (b > 0 && literal_char(text[b - 1])) --b;
      std::size_t e = b;
      while (e < text.size() && literal_char(text[e])) ++e;
      std::string word = lower(std::string_view(text).substr(b, e - b));
      if (!word.empty() && (word[0] == '+' || word[0] == '-')) word.erase(0, 1);
      if (word == "nan" || word == "inf" || word == "infinity") {
        error_path = value_path(true);
        error_message = "'" + text.substr(b, e - b) +
                        "' is not a JSON number: numbers must be finite (" +
                        line_column(text, b + 1) + ")";
        return false;
      }
    }
    // Any other syntax error: path "line L, column C", message nlohmann's reason.
    const std::size_t at = what.find("at line ");
    const std::size_t colon = at == std::string::npos ? at : what.find(": ", at);
    if (colon != std::string::npos) {
      error_path = what.substr(at + 3, colon - at - 3);
      error_message = what.substr(colon + 2);
    } else {
      error_path = line_column(text, position);
      const std::size_t br = what.find("] ");
      error_message = br == std::string::npos ? what : what.substr(br + 2);
    }
    // nlohmann quotes the bytes it read last ("last read: '...'"); a binary
    // or mis-encoded file would put raw bytes into a one-line message.
    for (char& c : error_message) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u >= 0x7f) c = '?';
    }
    return false;
  }
};

namespace {

// What a file that is not JSON text is, from its first bytes: a file of
// another kind picked by mistake (a compressed session, a model, a picture)
// is named as such instead of reported as a syntax error at its first byte.
// Empty when it may be JSON.
struct NonJson {
  std::string kind, advice;
};
NonJson sniff_non_json(const std::string& text) {
  const auto starts = [&](const char* magic, std::size_t n) { return text.size() >= n && text.compare(0, n, magic, n) == 0; };
  if (starts("\x1f\x8b", 2)) return {"gzip-compressed data", "decompress it first"};
  if (starts("PK\x03\x04", 4)) return {"a zip archive", "extract the file from it first"};
  if (starts("glTF", 4)) return {"a binary glTF model (.glb)", "a mesh, not a session or hints file"};
  if (starts("BLENDER", 7)) return {"a Blender file (.blend)", "the Blender add-on exports the session"};
  if (starts("\x89PNG", 4)) return {"a PNG image", ""};
  if (starts("\xff\xd8\xff", 3)) return {"a JPEG image", ""};
  if (starts("%PDF", 4)) return {"a PDF document", ""};
  if (starts("ply\n", 4) || starts("ply\r\n", 5)) return {"a PLY mesh", "a mesh, not a session or hints file"};
  // Text that is not JSON: a Wavefront OBJ mesh (its first keyword after comments and blank lines).
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r' || text[i] == '\n')) ++i;
    if (i < text.size() && text[i] == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
      continue;
    }
    break;
  }
  for (const char* kw : {"v ", "vn ", "vt ", "f ", "o ", "g ", "mtllib ", "usemtl "})
    if (text.compare(i, std::strlen(kw), kw) == 0) return {"a Wavefront OBJ mesh", "a mesh, not a session or hints file"};
  // Other binary data: a NUL byte (UTF-16 aside) or mostly control bytes in the first 512.
  const std::size_t n = std::min<std::size_t>(text.size(), 512);
  std::size_t control = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto u = static_cast<unsigned char>(text[k]);
    if (u == 0) return {"binary data", ""};
    if (u < 0x20 && u != '\t' && u != '\r' && u != '\n') ++control;
  }
  if (n > 0 && control * 8 > n) return {"binary data", ""};
  return {};
}

}  // namespace

JsonTree JsonTree::parse(const std::string& text, const std::string& name) {
  // Below 2^29 bytes there are fewer than 2^29 keys, so a key id fits in JsonNode::meta.
  if (text.size() >= (std::size_t{1} << 29))
    throw Error(name, "", "file too large (" + std::to_string(text.size()) + " bytes; at most 512 MiB)");
  // Windows editors save "Unicode" text as UTF-16: say so instead of
  // reporting a syntax error at the first byte.
  // Without a byte-order mark, JSON's first character (ASCII) next to a zero byte.
  const auto byte = [&](std::size_t i) { return i < text.size() ? static_cast<unsigned char>(text[i]) : 0x100u; };
  const auto json_start = [](unsigned u) { return u == '{' || u == '[' || u == ' ' || u == '\t' || u == '\r' || u == '\n'; };
  if ((byte(0) == 0xFF && byte(1) == 0xFE) || (byte(0) == 0xFE && byte(1) == 0xFF) ||
      (byte(0) == 0 && byte(1) == 0 && byte(2) == 0xFE && byte(3) == 0xFF) ||
      (byte(0) == 0 && json_start(byte(1))) || (json_start(byte(0)) && byte(1) == 0) ||
      (byte(0) == 0 && byte(1) == 0 && byte(2) == 0 && json_start(byte(3))))
    throw Error(name, "", "the file is UTF-16 (or UTF-32) encoded; it must be UTF-8");
  const NonJson other = sniff_non_json(text);
  if (!other.kind.empty())
    throw Error(name, "", "the file is " + other.kind + ", not JSON text" + (other.advice.empty() ? "" : ": " + other.advice));
  JsonTree tree;
  // Reserved pages that are never touched cost nothing; growing the vector
  // would copy it. A session has about one value per 3 to 20 bytes.
  tree.nodes_.reserve(text.size() / 3 + 16);
  tree.arena_.reserve(text.size() / 16 + 16);
  JsonTreeBuilder b(tree, text);
  bool ok = false;
  try {
    ok = json::sax_parse(text, &b, json::input_format_t::json, /*strict=*/true,
                         /*ignore_comments=*/false);
  } catch (const nlohmann::json::exception& e) {
    throw Error(name, "", std::string("invalid JSON: ") + e.what());
  }
  if (!ok || b.failed || tree.nodes_.empty()) {
    if (b.failed) throw Error(name, b.error_path, b.error_message);
    throw Error(name, "", "invalid JSON");
  }
  return tree;
}

// ------------------------------------------------------------------ reader

void JsonReader::fail(const JsonPath& p, const std::string& message) const {
  throw Error(file_, p.str(), message);
}

const char* JsonReader::kind_name(const JsonNode& n) {
  switch (n.kind()) {
    case JsonKind::Null: return "null";
    case JsonKind::Bool: return "a boolean";
    case JsonKind::Integer:
    case JsonKind::Unsigned:
    case JsonKind::Float: return "a number";
    case JsonKind::String: return "a string";
    case JsonKind::Array: return "an array";
    case JsonKind::Object: return "an object";
  }
  return "a value";
}

void JsonReader::expect_object(const JsonNode& n, const JsonPath& p) const {
  if (n.kind() != JsonKind::Object) fail(p, std::string("expected an object, got ") + kind_name(n));
}

void JsonReader::expect_array(const JsonNode& n, const JsonPath& p) const {
  if (n.kind() != JsonKind::Array) fail(p, std::string("expected an array, got ") + kind_name(n));
}

const JsonNode* JsonReader::field(const JsonNode& obj, std::string_view key,
                                  const JsonPath& p) const {
  const JsonNode* found = nullptr;
  for (const JsonNode* c = tree_.first(obj); c; c = tree_.next(*c)) {
    if (tree_.key(*c) != key) continue;
    if (found) fail(p.child(key), "key given twice");
    found = c;
  }
  return found;
}

const JsonNode& JsonReader::required(const JsonNode& obj, std::string_view key,
                                     const JsonPath& p) const {
  const JsonNode* n = field(obj, key, p);
  if (!n) fail(p.child(key), "required field is missing");
  return *n;
}

double JsonReader::number(const JsonNode& n, const JsonPath& p) const {
  double d = 0;
  switch (n.kind()) {
    case JsonKind::Integer: d = static_cast<double>(n.v.i); break;
    case JsonKind::Unsigned: d = static_cast<double>(n.v.u); break;
    case JsonKind::Float: d = n.v.d; break;
    default: fail(p, std::string("expected a number, got ") + kind_name(n));
  }
  if (!std::isfinite(d)) fail(p, "number is not finite");
  return d;
}

std::int64_t JsonReader::integer(const JsonNode& n, const JsonPath& p, std::int64_t lo,
                                 std::int64_t hi) const {
  auto range_error = [&](const std::string& v) {
    fail(p, v + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  };
  std::int64_t x = 0;
  switch (n.kind()) {
    case JsonKind::Integer: x = n.v.i; break;
    case JsonKind::Unsigned:
      if (n.v.u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
        range_error(std::to_string(n.v.u));
      x = static_cast<std::int64_t>(n.v.u);
      break;
    case JsonKind::Float: {
      const double d = n.v.d;
      if (!std::isfinite(d) || std::floor(d) != d) {
        std::string s;
        append_json_number(s, d, p);
        fail(p, "expected an integer, got " + s);
      }
      // [-2^63, 2^63) is exactly the doubles that convert to int64 without overflow.
      if (!(d >= -9223372036854775808.0 && d < 9223372036854775808.0)) {
        std::string s;
        append_json_number(s, d, p);
        range_error(s);
      }
      x = static_cast<std::int64_t>(d);
      break;
    }
    default: fail(p, std::string("expected an integer, got ") + kind_name(n));
  }
  if (x < lo || x > hi) range_error(std::to_string(x));
  return x;
}

std::string_view JsonReader::string(const JsonNode& n, const JsonPath& p) const {
  if (n.kind() != JsonKind::String) fail(p, std::string("expected a string, got ") + kind_name(n));
  return tree_.str(n);
}

Vec3 JsonReader::vec3(const JsonNode& n, const JsonPath& p) const {
  if (n.kind() != JsonKind::Array || n.v.c.size != 3) {
    fail(p, std::string("expected an array of 3 numbers, got ") +
                (n.kind() == JsonKind::Array
                     ? "an array of " + std::to_string(n.v.c.size) + " elements"
                     : std::string(kind_name(n))));
  }
  Vec3 v;
  int i = 0;
  for (const JsonNode* e = tree_.first(n); e; e = tree_.next(*e), ++i) {
    if (!is_number(*e)) {
      fail(p, std::string("expected an array of 3 numbers, element ") + std::to_string(i) +
                  " is " + kind_name(*e));
    }
    v[i] = number(*e, p.at(i));
  }
  return v;
}

Vec3 JsonReader::unit_vec3(const JsonNode& n, const JsonPath& p) const {
  const Vec3 v = vec3(n, p);
  Vec3 u;
  if (!unit_direction(v, u)) fail(p, "must not be the zero vector");
  return u;
}

bool unit_direction(const Vec3& v, Vec3& out) {
  if (!v.allFinite()) return false;
  if (std::abs(v.norm() - 1.0) <= 8 * std::numeric_limits<double>::epsilon()) {
    out = v;
    return true;
  }
  // Scale by the largest component first: no overflow for 1e308, no underflow for 1e-320.
  const double w = v.cwiseAbs().maxCoeff();
  if (!(w > 0)) return false;
  const Vec3 s = v / w;
  out = s / s.norm();
  return out.allFinite();
}

}  // namespace autosculpt::io_detail
