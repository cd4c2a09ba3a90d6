#include "autosculpt/editing/journal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <type_traits>
#include <nlohmann/json.hpp>

#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/mesh/mesh_io.h"
#include "autosculpt/sculpt/sculpt_document.h"

namespace autosculpt::editing {

using nlohmann::json;

namespace {

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

Vec3 to_vec(const json& j, const char* what) {
  if (!j.is_array() || j.size() != 3) throw Error(std::string("journal: ") + what + " is not an array of 3 numbers");
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    if (!j[static_cast<std::size_t>(i)].is_number()) throw Error(std::string("journal: ") + what + " is not numeric");
    v[i] = j[static_cast<std::size_t>(i)].get<double>();
  }
  return v;
}

json encode_op(const Operation& op) {
  json o;
  if (const Stroke* s = std::get_if<Stroke>(&op)) {
    o["type"] = "stroke";
    o["id"] = s->id;
    o["brush"] = std::string(to_string(s->brush));
    o["mode"] = std::string(to_string(s->mode));
    o["radius"] = s->radius;
    o["strength"] = s->strength;
    o["origin"] = std::string(to_string(s->origin));
    o["has_strength"] = s->has_strength;
    o["has_origin"] = s->has_origin;
    json samples = json::array();
    for (const Sample& p : s->samples) {
      json j;
      j["p"] = vec(p.p);
      j["n"] = vec(p.n);
      j["r"] = p.radius;
      j["pr"] = p.pressure;
      j["f"] = (p.has_normal ? 1 : 0) | (p.has_pressure ? 2 : 0) | (p.has_radius ? 4 : 0);
      samples.push_back(std::move(j));
    }
    o["samples"] = std::move(samples);
  } else {
    const Manipulation& m = std::get<Manipulation>(op);
    o["type"] = "manipulation";
    o["id"] = m.id;
    o["op"] = std::string(to_string(m.op));
    o["translation"] = vec(m.translation);
    o["axis"] = vec(m.axis);
    o["angle"] = m.angle;
    o["factor"] = vec(m.factor);
    o["uniform_factor"] = m.uniform_factor;
    if (m.center) o["center"] = vec(*m.center);
    o["origin"] = std::string(to_string(m.origin));
  }
  return o;
}

// An integer of type T from a JSON integer in T's range (nlohmann's get<int>
// of 1e300 or of 2^40 is undefined behaviour or wraps: refused instead).
template <class T>
T integer_value(const json& v, const char* key) {
  bool ok = false;
  if (v.is_number_unsigned()) ok = v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
  else if (v.is_number_integer())
    ok = v.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
         v.get<std::int64_t>() <= static_cast<std::int64_t>(std::numeric_limits<T>::max());
  if (!ok) throw Error(std::string("journal: field '") + key + "' is not an integer in range");
  return static_cast<T>(v.get<std::int64_t>());
}

template <class T>
T field(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end()) throw Error(std::string("journal: missing field '") + key + "'");
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    return integer_value<T>(*it, key);
  } else {
    try {
      return it->get<T>();
    } catch (const json::exception&) {
      throw Error(std::string("journal: field '") + key + "' has the wrong type");
    }
  }
}

Operation decode_op(const json& o) {
  const std::string type = field<std::string>(o, "type");
  if (type == "stroke") {
    Stroke s;
    s.id = field<StrokeId>(o, "id");
    auto b = parse_brush_type(field<std::string>(o, "brush"));
    auto m = parse_stroke_mode(field<std::string>(o, "mode"));
    auto g = parse_origin(field<std::string>(o, "origin"));
    if (!b || !m || !g) throw Error("journal: unknown brush, mode or origin");
    s.brush = *b;
    s.mode = *m;
    s.origin = *g;
    s.radius = field<double>(o, "radius");
    s.strength = field<double>(o, "strength");
    s.has_strength = field<bool>(o, "has_strength");
    s.has_origin = field<bool>(o, "has_origin");
    const json& samples = o.at("samples");
    if (!samples.is_array()) throw Error("journal: samples is not an array");
    for (const json& j : samples) {
      Sample p;
      p.p = to_vec(j.at("p"), "p");
      p.n = to_vec(j.at("n"), "n");
      p.radius = field<double>(j, "r");
      p.pressure = field<double>(j, "pr");
      const int f = field<int>(j, "f");
      p.has_normal = f & 1;
      p.has_pressure = f & 2;
      p.has_radius = f & 4;
      p.brush = s.brush;
      s.samples.push_back(p);
    }
    return s;
  }
  if (type == "manipulation") {
    Manipulation m;
    m.id = field<StrokeId>(o, "id");
    auto op = parse_manipulation_op(field<std::string>(o, "op"));
    auto g = parse_origin(field<std::string>(o, "origin"));
    if (!op || !g) throw Error("journal: unknown manipulation op or origin");
    m.op = *op;
    m.origin = *g;
    m.translation = to_vec(o.at("translation"), "translation");
    m.axis = to_vec(o.at("axis"), "axis");
    m.angle = field<double>(o, "angle");
    m.factor = to_vec(o.at("factor"), "factor");
    m.uniform_factor = field<bool>(o, "uniform_factor");
    if (o.contains("center")) m.center = to_vec(o.at("center"), "center");
    return m;
  }
  throw Error("journal: unknown operation type '" + type + "'");
}

const char* type_name(JournalRecord::Type t) {
  switch (t) {
    case JournalRecord::Type::Op: return "op";
    case JournalRecord::Type::Undo: return "undo";
    case JournalRecord::Type::Redo: return "redo";
    case JournalRecord::Type::AddFrame: return "add_frame";
    case JournalRecord::Type::RemoveFrames: return "remove_frames";
    case JournalRecord::Type::Options: return "options";
    case JournalRecord::Type::Saved: return "saved";
  }
  return "op";
}

std::string header_line(const std::string& base, const std::string& hash) {
  json h;
  h["journal"] = "autosculpt";
  h["version"] = 1;
  h["base"] = base;
  h["base_hash"] = hash;
  return h.dump() + "\n";
}

void write_all(int fd, const std::string& bytes, const std::string& path) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error(path, "", std::string("cannot write the journal: ") + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) throw Error(path, "", std::string("cannot flush the journal: ") + std::strerror(errno));
}

}  // namespace

std::string journal_path(const std::string& session_path) { return session_path + ".journal"; }
std::string autosave_path(const std::string& session_path, int n) {
  return session_path + ".autosave-" + std::to_string(n) + ".json";
}

std::string base_path(const std::string& session_path, const std::string& base) {
  if (base == "session") return session_path;
  const std::size_t slash = session_path.find_last_of('/');
  return (slash == std::string::npos ? std::string() : session_path.substr(0, slash + 1)) + base;
}

namespace {
// "session", or NAME.autosave-N.json without any folder.
bool valid_base(const std::string& b) {
  if (b == "session") return true;
  const std::size_t at = b.rfind(".autosave-");
  if (b.find('/') != std::string::npos || at == std::string::npos || at == 0) return false;
  const std::string tail = b.substr(at + 10);
  if (tail.size() < 6 || tail.compare(tail.size() - 5, 5, ".json") != 0) return false;
  for (std::size_t i = 0; i + 5 < tail.size(); ++i)
    if (tail[i] < '0' || tail[i] > '9') return false;
  return true;
}
}  // namespace

std::string encode_record(const JournalRecord& r) {
  json j;
  j["type"] = type_name(r.type);
  j["frame"] = r.frame;
  if (r.type == JournalRecord::Type::Op) {
    if (!r.op) throw Error("journal: an op record without an operation");
    j["op"] = encode_op(*r.op);
  }
  if (r.type == JournalRecord::Type::AddFrame) {
    j["start"] = r.start;
    if (r.start == "copy") j["copy_of"] = r.copy_of;
    if (r.start == "mesh") j["path"] = r.path;
  }
  if (r.type == JournalRecord::Type::Undo && r.undo_ops > 0) j["ops"] = r.undo_ops;
  if (r.type == JournalRecord::Type::RemoveFrames) j["frames"] = r.frames;
  if (r.type == JournalRecord::Type::Options) j["dyntopo_detail"] = r.dyntopo_detail;
  if (r.type == JournalRecord::Type::Saved) {
    j["hash"] = r.saved_hash;
    j["records"] = r.saved_records;
  }
  return j.dump();
}

JournalRecord decode_record(const std::string& line) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::exception& e) {
    throw Error(std::string("journal: not JSON (") + e.what() + ")");
  }
  if (!j.is_object()) throw Error("journal: a record is not an object");
  JournalRecord r;
  const std::string type = field<std::string>(j, "type");
  r.frame = field<int>(j, "frame");
  try {
    if (type == "op") {
      r.type = JournalRecord::Type::Op;
      r.op = decode_op(j.at("op"));
    } else if (type == "undo") {
      r.type = JournalRecord::Type::Undo;
      if (j.contains("ops")) {
        r.undo_ops = integer_value<int>(j["ops"], "ops");
        if (r.undo_ops < 0) throw Error("journal: ops must be >= 0");
      }
    } else if (type == "redo") {
      r.type = JournalRecord::Type::Redo;
    } else if (type == "add_frame") {
      r.type = JournalRecord::Type::AddFrame;
      r.start = field<std::string>(j, "start");
      if (r.start == "copy") r.copy_of = field<int>(j, "copy_of");
      else if (r.start == "mesh") r.path = field<std::string>(j, "path");
      else if (r.start != "base") throw Error("journal: unknown frame start '" + r.start + "'");
    } else if (type == "remove_frames") {
      r.type = JournalRecord::Type::RemoveFrames;
      const json& fs = j.at("frames");
      if (!fs.is_array()) throw Error("journal: frames is not an array");
      for (const json& v : fs) r.frames.push_back(integer_value<int>(v, "frames"));
      if (r.frames.empty()) throw Error("journal: remove_frames names no frame");
    } else if (type == "options") {
      r.type = JournalRecord::Type::Options;
      r.dyntopo_detail = field<double>(j, "dyntopo_detail");
      if (!std::isfinite(r.dyntopo_detail) || !(r.dyntopo_detail > 0))
        throw Error("journal: dyntopo_detail must be a finite number > 0");
    } else if (type == "saved") {
      r.type = JournalRecord::Type::Saved;
      r.saved_hash = field<std::string>(j, "hash");
      r.saved_records = integer_value<int>(j.at("records"), "records");
      if (r.saved_records < 0) throw Error("journal: records must be >= 0");
    } else {
      throw Error("journal: unknown record type '" + type + "'");
    }
  } catch (const json::exception& e) {
    throw Error(std::string("journal: bad record (") + e.what() + ")");
  }
  return r;
}

std::optional<JournalContents> read_journal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_journal(bytes, path);
}

JournalContents parse_journal(const std::string& bytes, const std::string& path) {
  JournalContents c;
  std::size_t pos = 0;
  int line_no = 0;
  bool header = false;
  while (pos < bytes.size()) {
    const std::size_t nl = bytes.find('\n', pos);
    ++line_no;
    if (nl == std::string::npos) {  // torn last write
      if (!header) break;  // a torn header: as if the journal had not been started
      c.bad_lines = 1;
      c.dropped_bytes = bytes.size() - pos;
      c.problem = "the last record (line " + std::to_string(line_no) + ", " + std::to_string(c.dropped_bytes) +
                  " bytes) is incomplete: the write was interrupted; it is dropped";
      break;
    }
    const std::string line = bytes.substr(pos, nl - pos);
    pos = nl + 1;
    if (!header) {
      json h;
      try {
        h = json::parse(line);
      } catch (const json::exception&) {
        throw Error(path, "line 1", "not an autosculpt journal");
      }
      if (!h.is_object() || !h.contains("journal") || !h["journal"].is_string() ||
          h["journal"].get<std::string>() != "autosculpt")
        throw Error(path, "line 1", "not an autosculpt journal");
      const json& v = h.contains("version") ? h["version"] : json();
      if (v.is_number_integer() && v.get<long long>() > 1)
        throw Error(path, "line 1", "written by a newer version (journal version " + v.dump() +
                                        "; this viewer reads version 1); the journal is left as it is");
      if (!v.is_number_integer() || v.get<long long>() != 1)
        throw Error(path, "line 1", "not an autosculpt journal (version 1)");
      if ((h.contains("base") && !h["base"].is_string()) || (h.contains("base_hash") && !h["base_hash"].is_string()))
        throw Error(path, "line 1", "the journal header's base is not a string");
      c.base = h.value("base", "session");
      c.base_hash = h.value("base_hash", "");
      if (!valid_base(c.base)) throw Error(path, "line 1", "unknown base '" + c.base + "'");
      header = true;
      continue;
    }
    try {
      c.records.push_back(decode_record(line));
    } catch (const Error& e) {
      int after = 0;
      for (std::size_t at = pos; at < bytes.size(); ++after) {
        const std::size_t next = bytes.find('\n', at);
        at = next == std::string::npos ? bytes.size() : next + 1;
      }
      c.bad_lines = 1 + after;
      c.dropped_bytes = bytes.size() - (pos - line.size() - 1);
      const bool last = after == 0;
      c.problem = "line " + std::to_string(line_no) + " is not a journal record (" + e.what() + "): " +
                  (last ? std::string("it is dropped")
                        : "it and the " + std::to_string(after) + (after == 1 ? " line" : " lines") +
                              " after it are dropped");
      break;
    }
  }
  if (!header) throw Error(path, "line 1", "an empty journal (no header)");
  return c;
}

void repair_journal(const std::string& path, const JournalContents& journal) {
  if (journal.bad_lines == 0 || journal.dropped_bytes == 0) return;
  const std::string bytes = read_file_bytes(path);
  if (journal.dropped_bytes > bytes.size()) throw Error(path, "", "the journal changed since it was read");
  const std::size_t keep = bytes.size() - journal.dropped_bytes;
  write_file_atomically(path + ".dropped", bytes.substr(keep));
  // The good part, atomically: a crash now leaves the old journal or the cut one.
  write_file_atomically(path, bytes.substr(0, keep));
}

void replay_journal(SculptDocument& doc, const JournalContents& journal) {
  int line = 1;
  for (const JournalRecord& r : journal.records) {
    ++line;
    try {
      switch (r.type) {
        case JournalRecord::Type::Op: {
          const int pos = doc.structure().find_frame(r.frame);
          if (pos < 0) throw Error("no frame with index " + std::to_string(r.frame));
          doc.set_current_frame(pos);
          doc.apply(*r.op);
          break;
        }
        case JournalRecord::Type::Undo:
        case JournalRecord::Type::Redo: {
          const int pos = doc.structure().find_frame(r.frame);
          if (pos < 0) throw Error("no frame with index " + std::to_string(r.frame));
          doc.set_current_frame(pos);
          bool ok = r.type == JournalRecord::Type::Undo ? doc.undo() : doc.redo();
          // Replayed onto an autosave, an undo may name a step from before it.
          if (!ok && r.type == JournalRecord::Type::Undo && r.undo_ops > 0)
            ok = doc.undo_by_replay(static_cast<std::size_t>(r.undo_ops));
          if (!ok) throw Error("nothing to undo or redo");
          break;
        }
        case JournalRecord::Type::AddFrame:
          if (r.start == "base") doc.add_frame_from_base(r.frame);
          else if (r.start == "copy") doc.add_frame_copy(r.frame, r.copy_of);
          else doc.add_frame_from_mesh(r.frame, read_mesh(r.path));
          break;
        case JournalRecord::Type::RemoveFrames: doc.remove_frames(r.frames); break;
        case JournalRecord::Type::Saved: break;  // a checkpoint: nothing to apply
        case JournalRecord::Type::Options: {
          SculptOptions o = doc.options();
          o.dyntopo.detail = r.dyntopo_detail;
          doc.set_options(o);
          break;
        }
      }
    } catch (const Error& e) {
      throw Error("journal", "line " + std::to_string(line), e.what());
    }
  }
}

Journal::~Journal() { close(); }

void Journal::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

// How many records the file holds, read once when an existing file is first
// opened (a recovered journal goes on with the records it has).
void Journal::know_file() const {
  if (file_known_) return;
  records_ = 0;
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0 && S_ISREG(st.st_mode)) {
    const std::string bytes = read_file_bytes(path_);
    int lines = 0;
    for (char c : bytes) lines += c == '\n';
    records_ = std::max(0, lines - 1);
  }
  file_base_ = static_cast<std::int64_t>(total_) - records_;
  file_known_ = true;
}

void Journal::open_for_append() {
  if (fd_ >= 0) return;
  if (path_.empty()) throw Error("journal: no path");
  const bool exists = ::access(path_.c_str(), F_OK) == 0;
  if (!exists) {
    write_file_atomically(path_, header_line(base_, hash_));
    records_ = 0;
    file_base_ = static_cast<std::int64_t>(total_);
    file_known_ = true;
  }
  know_file();
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) throw Error(path_, "", std::string("cannot open the journal: ") + std::strerror(errno));
}

void Journal::append(const JournalRecord& r) {
  std::lock_guard<std::recursive_mutex> g(m_);
  const std::string line = encode_record(r) + "\n";
  open_for_append();
  write_all(fd_, line, path_);
  ++records_;
  ++total_;
}

void Journal::set_base(const std::string& base, const std::string& hash) {
  std::lock_guard<std::recursive_mutex> g(m_);
  base_ = base;
  hash_ = hash;
}

void Journal::restart(const std::string& base, const std::string& hash) {
  std::lock_guard<std::recursive_mutex> g(m_);
  close();
  set_base(base, hash);
  write_file_atomically(path_, header_line(base_, hash_));
  records_ = 0;
  file_base_ = static_cast<std::int64_t>(total_);
  file_known_ = true;
}

void Journal::remove(const std::string& base, const std::string& hash) {
  std::lock_guard<std::recursive_mutex> g(m_);
  close();
  ::unlink(path_.c_str());
  set_base(base, hash);
  records_ = 0;
  file_base_ = static_cast<std::int64_t>(total_);
  file_known_ = true;
}

// How many of the file's records come before `position`.
std::uint64_t Journal::skip_before(std::uint64_t position) const {
  const std::int64_t d = static_cast<std::int64_t>(position) - file_base_;
  return d > 0 ? static_cast<std::uint64_t>(d) : 0;
}

void Journal::checkpoint(const std::string& hash, std::uint64_t position) {
  std::lock_guard<std::recursive_mutex> g(m_);
  if (::access(path_.c_str(), F_OK) != 0) return;  // no journal: nothing it could lose
  know_file();
  JournalRecord r;
  r.type = JournalRecord::Type::Saved;
  r.saved_hash = hash;
  r.saved_records = static_cast<int>(std::min<std::uint64_t>(static_cast<std::uint64_t>(records_), skip_before(position)));
  append(r);
}

int Journal::rebase(const std::string& base, const std::string& hash, std::uint64_t position,
                    const std::vector<JournalRecord>& prefix) {
  std::lock_guard<std::recursive_mutex> g(m_);
  know_file();
  // The records at or after `position`: the file's lines after the header,
  // without the first (position - file_base_).
  std::string tail;
  int kept = 0;
  if (records_ > 0 && ::access(path_.c_str(), F_OK) == 0) {  // (a journal deleted by someone else holds nothing)
    const std::string bytes = read_file_bytes(path_);
    std::size_t at = bytes.find('\n');
    at = at == std::string::npos ? bytes.size() : at + 1;
    std::uint64_t skip = skip_before(position);
    for (; skip > 0 && at < bytes.size(); --skip) {
      const std::size_t nl = bytes.find('\n', at);
      at = nl == std::string::npos ? bytes.size() : nl + 1;
    }
    // Checkpoints are about the file being replaced: they are not kept.
    static const std::string saved_end = "\"type\":\"saved\"}";
    while (at < bytes.size()) {
      const std::size_t nl = bytes.find('\n', at);
      const std::size_t end = nl == std::string::npos ? bytes.size() : nl + 1;
      const std::string line = bytes.substr(at, end - at);
      at = end;
      if (line.back() != '\n') break;  // a torn write: not a record
      if (line.size() > saved_end.size() &&
          line.compare(line.size() - 1 - saved_end.size(), saved_end.size(), saved_end) == 0)
        continue;
      tail += line;
      ++kept;
    }
  }
  if (prefix.empty() && base == "session" && kept == 0) {
    remove(base, hash);  // nothing to keep: no journal (the mutex is recursive)
    return 0;
  }
  std::string bytes = header_line(base, hash);
  for (const JournalRecord& r : prefix) bytes += encode_record(r) + "\n";
  bytes += tail;
  write_file_atomically(path_, bytes);  // throws: the journal stays as it was
  close();
  set_base(base, hash);
  records_ = static_cast<int>(prefix.size()) + kept;
  file_base_ = static_cast<std::int64_t>(total_) - records_;
  file_known_ = true;
  return kept;
}

}  // namespace autosculpt::editing
