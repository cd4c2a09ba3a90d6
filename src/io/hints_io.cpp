#include "autosculpt/io/hints_io.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"
#include "io/json_tree.h"

namespace autosculpt {

namespace {

using namespace io_detail;  // JsonTree, JsonNode, JsonPath, JsonReader, JsonKind

constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();

std::string json_quoted(std::string_view s) {
  std::string out;
  io_detail::append_json_string(out, s);
  return out;
}

std::string num_text(double x, const JsonPath& p) {
  std::string s;
  io_detail::append_json_number(s, x, p);
  return s;
}

class HintsParser {
public:
  HintsParser(const JsonTree& tree, const std::string& name) : r_(tree, name) {}

  Hints run() {
    const JsonNode& root = r_.tree().root();
    const JsonPath top{};
    if (root.kind() != JsonKind::Object)
      r_.fail(top, std::string("expected a JSON object at the top level, got ") + JsonReader::kind_name(root));
    enum { kFormat, kVersion, kFrame, kSource, kMethod, kHints, kMatches, kStats };
    std::array<const JsonNode*, 8> f{};
    r_.fields<8>(root, top,
                 {"format", "version", "frame", "source_frame", "method", "hints", "matches", "stats"}, f);

    const JsonPath fp = top.child("format");
    if (!f[kFormat]) r_.fail(fp, "required field is missing (expected \"autosculpt.hints\")");
    const std::string_view fmt = r_.string(*f[kFormat], fp);
    if (fmt != "autosculpt.hints")
      r_.fail(fp, "not a hints file: format is " + json_quoted(fmt) + ", expected \"autosculpt.hints\"");
    const JsonPath vp = top.child("version");
    if (!f[kVersion]) r_.fail(vp, "required field is missing");
    const std::int64_t version = r_.integer(*f[kVersion], vp, kMin, kMax);
    if (version != 1)
      r_.fail(vp, "unsupported version " + std::to_string(version) + " (this reader knows version 1)");

    Hints h;
    h.frame = frame_index(f[kFrame], top.child("frame"));
    h.source_frame = frame_index(f[kSource], top.child("source_frame"));
    if (f[kMethod]) h.method = std::string(r_.string(*f[kMethod], top.child("method")));

    // matches first: a hint must not predict a source stroke that is already matched.
    std::unordered_map<StrokeId, std::int64_t> matched_sources, matched_strokes;
    if (f[kMatches]) {
      const JsonPath mp = top.child("matches");
      r_.expect_array(*f[kMatches], mp);
      r_.for_each(*f[kMatches], [&](const JsonNode& e, std::int64_t i) {
        const JsonPath ep = mp.at(i);
        r_.expect_object(e, ep);
        StrokeMatch m;
        const JsonPath sp = ep.child("stroke");
        m.stroke = r_.integer(r_.required(e, "stroke", ep), sp, kMin, kMax);
        if (const auto [it, ok] = matched_strokes.emplace(m.stroke, i); !ok)
          r_.fail(sp, "stroke " + std::to_string(m.stroke) + " is matched twice (also in matches[" +
                          std::to_string(it->second) + "])");
        m.source = r_.integer(r_.required(e, "source", ep), ep.child("source"), kMin, kMax);
        matched_sources.emplace(m.source, i);
        m.score = unit_interval(r_.required(e, "score", ep), ep.child("score"));
        h.matches.push_back(m);
      });
    }

    const JsonPath hp = top.child("hints");
    if (!f[kHints]) r_.fail(hp, "required field is missing");
    r_.expect_array(*f[kHints], hp);
    std::unordered_map<StrokeId, std::int64_t> sources;
    r_.for_each(*f[kHints], [&](const JsonNode& e, std::int64_t i) {
      const JsonPath ep = hp.at(i);
      StrokeHint hint = read_hint(e, ep);
      const JsonPath sp = ep.child("source");
      if (const auto [it, ok] = sources.emplace(hint.source, i); !ok)
        r_.fail(sp, "source " + std::to_string(hint.source) + " is also the source of hints[" +
                        std::to_string(it->second) + "]: no two hints share a source");
      if (const auto it = matched_sources.find(hint.source); it != matched_sources.end())
        r_.fail(sp, "source stroke " + std::to_string(hint.source) + " is already matched (matches[" +
                        std::to_string(it->second) + "]) and must not be predicted again");
      h.hints.push_back(std::move(hint));
    });

    if (f[kStats]) {
      const JsonPath sp = top.child("stats");
      r_.expect_object(*f[kStats], sp);
      if (const JsonNode* e = r_.field(*f[kStats], "elapsed_ms", sp)) {
        const JsonPath ep = sp.child("elapsed_ms");
        h.elapsed_ms = r_.number(*e, ep);
        if (h.elapsed_ms < 0) r_.fail(ep, "must be >= 0, got " + num_text(h.elapsed_ms, ep));
      }
    }
    return h;
  }

private:
  int frame_index(const JsonNode* n, const JsonPath& p) const {
    if (!n) r_.fail(p, "required field is missing");
    const std::int64_t k = r_.integer(*n, p, kMin, kMax);
    if (k < 0) r_.fail(p, "frame index must be >= 0, got " + std::to_string(k));
    if (k > INT_MAX) r_.fail(p, "frame index " + std::to_string(k) + " is too large");
    return static_cast<int>(k);
  }

  double positive(const JsonNode& n, const JsonPath& p) const {
    const double x = r_.number(n, p);
    if (!(x > 0)) r_.fail(p, "must be > 0, got " + num_text(x, p));
    return x;
  }

  double unit_interval(const JsonNode& n, const JsonPath& p) const {
    const double x = r_.number(n, p);
    if (!(x >= 0 && x <= 1)) r_.fail(p, "must be in [0, 1], got " + num_text(x, p));
    return x;
  }

  StrokeHint read_hint(const JsonNode& n, const JsonPath& p) const {
    r_.expect_object(n, p);
    enum { kKind, kSource, kBrush, kMode, kRadius, kStrength, kConfidence, kSamples };
    std::array<const JsonNode*, 8> f{};
    r_.fields<8>(n, p, {"kind", "source", "brush", "mode", "radius", "strength", "confidence", "samples"}, f);
    auto need = [&](int k, std::string_view key) -> const JsonNode& {
      if (!f[static_cast<std::size_t>(k)]) r_.fail(p.child(key), "required field is missing");
      return *f[static_cast<std::size_t>(k)];
    };
    StrokeHint h;
    const JsonPath kp = p.child("kind");
    const std::string_view kind = r_.string(need(kKind, "kind"), kp);
    if (kind != "stroke") r_.fail(kp, "unsupported hint kind " + json_quoted(kind) + " (expected \"stroke\")");
    h.source = r_.integer(need(kSource, "source"), p.child("source"), kMin, kMax);

    const JsonPath bp = p.child("brush");
    const std::string_view brush = r_.string(need(kBrush, "brush"), bp);
    const auto b = parse_brush_type(brush);
    if (!b)
      r_.fail(bp, "unknown brush " + json_quoted(brush) +
                      " (expected one of draw, clay, crease, smooth, flatten, inflate, drag, grab, snake_hook)");
    h.brush = *b;
    const JsonPath mp = p.child("mode");
    const std::string_view mode = r_.string(need(kMode, "mode"), mp);
    const auto m = parse_stroke_mode(mode);
    if (!m) r_.fail(mp, "unknown mode " + json_quoted(mode) + " (expected \"surface\" or \"freeform\")");
    h.mode = *m;
    h.radius = positive(need(kRadius, "radius"), p.child("radius"));
    if (f[kStrength]) h.strength = unit_interval(*f[kStrength], p.child("strength"));
    h.confidence = unit_interval(need(kConfidence, "confidence"), p.child("confidence"));

    const JsonPath sp = p.child("samples");
    const JsonNode& samples = need(kSamples, "samples");
    r_.expect_array(samples, sp);
    if (samples.v.c.size == 0) r_.fail(sp, "a hint needs at least one sample");
    h.samples.reserve(std::min<std::size_t>(samples.v.c.size, 4096));
    r_.for_each(samples, [&](const JsonNode& e, std::int64_t i) {
      const JsonPath ep = sp.at(i);
      r_.expect_object(e, ep);
      std::array<const JsonNode*, 4> g{};
      r_.fields<4>(e, ep, {"p", "n", "pressure", "radius"}, g);
      Sample s;
      s.brush = h.brush;
      const JsonPath pp = ep.child("p");
      if (!g[0]) r_.fail(pp, "required field is missing");
      s.p = r_.vec3(*g[0], pp);
      s.has_normal = g[1] != nullptr;
      if (g[1]) s.n = r_.unit_vec3(*g[1], ep.child("n"));
      s.has_pressure = g[2] != nullptr;
      s.pressure = g[2] ? unit_interval(*g[2], ep.child("pressure")) : 1.0;
      s.has_radius = g[3] != nullptr;
      s.radius = g[3] ? positive(*g[3], ep.child("radius")) : h.radius;
      s.index = static_cast<int>(i);
      h.samples.push_back(s);
    });
    return h;
  }

  JsonReader r_;
};

void append_unit(std::string& out, const Vec3& v, const JsonPath& p) {
  Vec3 u;
  if (!io_detail::unit_direction(v, u)) throw Error("", p.str(), "cannot write a zero or non-finite direction");
  out += '[';
  for (int i = 0; i < 3; ++i) {
    if (i) out += ", ";
    io_detail::append_json_number(out, u[i], p.at(i));
  }
  out += ']';
}

void append_vec(std::string& out, const Vec3& v, const JsonPath& p) {
  out += '[';
  for (int i = 0; i < 3; ++i) {
    if (i) out += ", ";
    io_detail::append_json_number(out, v[i], p.at(i));
  }
  out += ']';
}

}  // namespace

std::string serialize_hints(const Hints& h) {
  using io_detail::append_json_integer;
  using io_detail::append_json_number;
  using io_detail::append_json_string;
  std::string out;
  const JsonPath top{};
  out += "{\n  \"format\": \"autosculpt.hints\",\n  \"version\": 1,\n  \"frame\": ";
  append_json_integer(out, h.frame);
  out += ",\n  \"source_frame\": ";
  append_json_integer(out, h.source_frame);
  out += ",\n  \"method\": ";
  append_json_string(out, h.method);
  out += ",\n  \"hints\": ";
  const JsonPath hp = top.child("hints");
  if (h.hints.empty()) {
    out += "[]";
  } else {
    out += "[\n";
    for (std::size_t i = 0; i < h.hints.size(); ++i) {
      const StrokeHint& s = h.hints[i];
      const JsonPath ip = hp.at(static_cast<std::int64_t>(i));
      if (i) out += ",\n";
      out += "    {\n      \"kind\": \"stroke\",\n      \"source\": ";
      append_json_integer(out, s.source);
      out += ",\n      \"brush\": ";
      append_json_string(out, to_string(s.brush));
      out += ",\n      \"mode\": ";
      append_json_string(out, to_string(s.mode));
      out += ",\n      \"radius\": ";
      append_json_number(out, s.radius, ip.child("radius"));
      out += ",\n      \"strength\": ";
      append_json_number(out, s.strength, ip.child("strength"));
      out += ",\n      \"confidence\": ";
      append_json_number(out, s.confidence, ip.child("confidence"));
      out += ",\n      \"samples\": ";
      const JsonPath sp = ip.child("samples");
      if (s.samples.empty()) {
        out += "[]";
      } else {
        out += "[\n";
        for (std::size_t j = 0; j < s.samples.size(); ++j) {
          const Sample& smp = s.samples[j];
          const JsonPath jp = sp.at(static_cast<std::int64_t>(j));
          if (j) out += ",\n";
          out += "        {\"p\": ";
          append_vec(out, smp.p, jp.child("p"));
          out += ", \"n\": ";
          append_unit(out, smp.n, jp.child("n"));
          out += ", \"pressure\": ";
          append_json_number(out, smp.pressure, jp.child("pressure"));
          out += ", \"radius\": ";
          append_json_number(out, smp.radius, jp.child("radius"));
          out += '}';
        }
        out += "\n      ]";
      }
      out += "\n    }";
    }
    out += "\n  ]";
  }
  out += ",\n  \"matches\": ";
  const JsonPath mp = top.child("matches");
  if (h.matches.empty()) {
    out += "[]";
  } else {
    out += "[\n";
    for (std::size_t i = 0; i < h.matches.size(); ++i) {
      const StrokeMatch& m = h.matches[i];
      if (i) out += ",\n";
      out += "    {\"stroke\": ";
      append_json_integer(out, m.stroke);
      out += ", \"source\": ";
      append_json_integer(out, m.source);
      out += ", \"score\": ";
      const JsonPath ip = mp.at(static_cast<std::int64_t>(i));
      append_json_number(out, m.score, ip.child("score"));
      out += '}';
    }
    out += "\n  ]";
  }
  out += ",\n  \"stats\": {\"elapsed_ms\": ";
  const JsonPath sp = top.child("stats");
  append_json_number(out, h.elapsed_ms, sp.child("elapsed_ms"));
  out += "}\n}\n";
  return out;
}

void write_hints(const Hints& hints, const std::string& path) {
  std::string text;
  try {
    text = serialize_hints(hints);
  } catch (const Error& e) {
    throw Error(path, e.path(), e.message());
  }
  write_file_atomically(path, text);
}

Hints parse_hints(const std::string& json_text, const std::string& name) {
  const JsonTree tree = JsonTree::parse(json_text, name);
  return HintsParser(tree, name).run();
}

Hints read_hints(const std::string& path) { return parse_hints(read_file_bytes(path), path); }

}  // namespace autosculpt
