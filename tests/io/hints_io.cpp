// Tests of autosculpt/io/hints_io.h: the hints file of docs/session-format.md.
#include "autosculpt/io/hints_io.h"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"

using namespace autosculpt;
namespace fs = std::filesystem;

namespace {

const std::string kExample = std::string(AUTOSCULPT_TEST_DATA_DIR) + "/sessions/spec_example/example.hints.json";

std::string scratch_dir(const std::string& name) {
  const char* env = std::getenv("AUTOSCULPT_TMP");
  const fs::path root = env && *env ? fs::path(env) : fs::temp_directory_path() / "autosculpt-tests";
  const fs::path dir = root / "io" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

bool hints_equal(const Hints& a, const Hints& b) {
  if (a.frame != b.frame || a.source_frame != b.source_frame || a.method != b.method ||
      a.elapsed_ms != b.elapsed_ms || a.hints.size() != b.hints.size() || a.matches.size() != b.matches.size())
    return false;
  for (std::size_t i = 0; i < a.hints.size(); ++i) {
    const StrokeHint& x = a.hints[i];
    const StrokeHint& y = b.hints[i];
    if (x.source != y.source || x.brush != y.brush || x.mode != y.mode || x.radius != y.radius ||
        x.strength != y.strength || x.confidence != y.confidence || x.samples.size() != y.samples.size())
      return false;
    for (std::size_t j = 0; j < x.samples.size(); ++j) {
      const Sample& s = x.samples[j];
      const Sample& t = y.samples[j];
      if (s.p != t.p || s.n != t.n || s.pressure != t.pressure || s.radius != t.radius) return false;
    }
  }
  for (std::size_t i = 0; i < a.matches.size(); ++i)
    if (a.matches[i].stroke != b.matches[i].stroke || a.matches[i].source != b.matches[i].source ||
        a.matches[i].score != b.matches[i].score)
      return false;
  return true;
}

// A valid hints file with one field replaced: `from` must occur in it.
std::string variant(const std::string& from, const std::string& to) {
  std::string t = read_file_bytes(kExample);
  const std::size_t at = t.find(from);
  REQUIRE(at != std::string::npos);
  t.replace(at, from.size(), to);
  return t;
}

}  // namespace

TEST_CASE("the spec's example hints file reads with every field", "[hints_io]") {
  const Hints h = read_hints(kExample);
  CHECK(h.frame == 3);
  CHECK(h.source_frame == 2);
  CHECK(h.method == "semi-causal");
  REQUIRE(h.hints.size() == 1);
  const StrokeHint& s = h.hints[0];
  CHECK(s.source == 17);
  CHECK(s.brush == BrushType::Drag);
  CHECK(s.mode == StrokeMode::Freeform);
  CHECK(s.radius == 0.08);
  CHECK(s.strength == 0.5);  // absent: the default
  CHECK(s.confidence == 0.91);
  REQUIRE(s.samples.size() == 1);
  CHECK(s.samples[0].p == Vec3(0.1, 1.0, 0.0));
  CHECK(s.samples[0].n == Vec3(0, 1, 0));
  CHECK(s.samples[0].pressure == 0.7);
  CHECK(s.samples[0].radius == 0.08);
  CHECK(s.samples[0].brush == BrushType::Drag);
  REQUIRE(h.matches.size() == 1);
  CHECK(h.matches[0].stroke == 40);
  CHECK(h.matches[0].source == 12);
  CHECK(h.matches[0].score == 0.83);
  CHECK(h.elapsed_ms == 4.2);
}

TEST_CASE("hints: read -> write -> read is equal and write -> read -> write byte-identical", "[hints_io]") {
  const Hints a = read_hints(kExample);
  const std::string dir = scratch_dir("hints");
  write_hints(a, dir + "/a.hints.json");
  const Hints b = read_hints(dir + "/a.hints.json");
  CHECK(hints_equal(a, b));
  const std::string t = read_file_bytes(dir + "/a.hints.json");
  CHECK(serialize_hints(b) == t);
  CHECK(t.rfind("{\n  \"format\": \"autosculpt.hints\",\n  \"version\": 1,\n  \"frame\": 3,\n", 0) == 0);
  CHECK(t.find("{\"p\": [0.1, 1, 0], \"n\": [0, 1, 0], \"pressure\": 0.7, \"radius\": 0.08}") != std::string::npos);
  CHECK(t.find("{\"stroke\": 40, \"source\": 12, \"score\": 0.83}") != std::string::npos);
}

TEST_CASE("hints built in code write every sample field and round-trip", "[hints_io]") {
  Hints h;
  h.frame = 9;
  h.source_frame = 4;
  h.method = "identity";
  for (int i = 0; i < 5; ++i) {
    StrokeHint s;
    s.source = 100 + i;
    s.brush = static_cast<BrushType>(i);
    s.radius = 0.01 * (i + 1);
    s.strength = 0.1 * i;
    s.confidence = 1.0 / (i + 1);
    for (int j = 0; j < 7; ++j) {
      Sample smp;
      smp.p = Vec3(i / 3.0, j / 7.0, -1e-9 * j);
      smp.n = Vec3(1, j, i).normalized();
      smp.pressure = j / 6.0;
      smp.radius = s.radius;
      s.samples.push_back(smp);
    }
    h.hints.push_back(s);
  }
  h.matches.push_back({1, 2, 0.25});
  h.elapsed_ms = 12.125;
  const std::string t = serialize_hints(h);
  const Hints b = parse_hints(t, "code");
  CHECK(hints_equal(h, b));
  CHECK(serialize_hints(b) == t);
  Hints empty;
  CHECK(hints_equal(parse_hints(serialize_hints(empty), "empty"), empty));
}

TEST_CASE("malformed hints files fail with the path of the bad field", "[hints_io]") {
  struct Case {
    std::string from, to, path, message;
  };
  const Case cases[] = {
      {"autosculpt.hints", "autosculpt.session", "format", "not a hints file"},
      {"\"version\": 1", "\"version\": 2", "version", "unsupported version 2"},
      {"\"frame\": 3,", "", "frame", "required field is missing"},
      {"\"source_frame\": 2", "\"source_frame\": -2", "source_frame", "must be >= 0"},
      {"\"kind\": \"stroke\"", "\"kind\": \"manipulation\"", "hints[0].kind", "unsupported hint kind"},
      {"\"source\": 17,", "", "hints[0].source", "required field is missing"},
      {"\"brush\": \"drag\"", "\"brush\": \"pinch\"", "hints[0].brush", "unknown brush"},
      {"\"mode\": \"freeform\"", "\"mode\": 1", "hints[0].mode", "expected a string"},
      {"\"radius\": 0.08, \"confidence\"", "\"radius\": 0, \"confidence\"", "hints[0].radius", "must be > 0"},
      {"\"confidence\": 0.91", "\"confidence\": 1.5", "hints[0].confidence", "must be in [0, 1]"},
      {"\"confidence\": 0.91", "\"confidence\": NaN", "hints[0].confidence", "must be finite"},
      {"\"pressure\": 0.7", "\"pressure\": 1e999", "hints[0].samples[0].pressure", "not finite"},
      {"\"n\": [0, 1, 0]", "\"n\": [0, 0, 0]", "hints[0].samples[0].n", "zero vector"},
      {"\"samples\": [ {", "\"samples\": [], \"x\": [ {", "hints[0].samples", "at least one sample"},
      {"\"score\": 0.83", "\"score\": -1", "matches[0].score", "must be in [0, 1]"},
      {"\"stroke\": 40", "\"stroke\": \"40\"", "matches[0].stroke", "expected an integer"},
      {"\"source\": 12", "\"source\": 17", "hints[0].source", "already matched"},
      {"\"elapsed_ms\": 4.2", "\"elapsed_ms\": -4.2", "stats.elapsed_ms", "must be >= 0"},
      {"\"hints\": [", "\"hints\": [ { \"kind\": \"stroke\", \"source\": 17, \"brush\": \"draw\", \"mode\": "
                       "\"surface\", \"radius\": 1, \"confidence\": 0, \"samples\": [ { \"p\": [0, 0, 0] } ] },",
       "hints[1].source", "no two hints share a source"},
      {"\"matches\": [", "\"matches\": [ { \"stroke\": 40, \"source\": 1, \"score\": 1 },", "matches[1].stroke",
       "matched twice"},
      {"\"stats\"", "\"stats\": 1, \"x\"", "stats", "expected an object"},
      {"\"method\": \"semi-causal\",", "\"method\": \"semi-causal\"", "line 7, column 9", "unexpected string literal"},
  };
  for (const Case& c : cases) {
    INFO(c.from << " -> " << c.to);
    const std::string text = variant(c.from, c.to);
    try {
      parse_hints(text, "h.hints.json");
      FAIL("parse succeeded");
    } catch (const Error& e) {
      INFO(e.what());
      CHECK(e.file() == "h.hints.json");
      CHECK(e.path() == c.path);
      CHECK_THAT(e.message(), Catch::Contains(c.message));
    }
  }
}

TEST_CASE("hints: method, matches and stats are optional, sample fields default like a session's", "[hints_io]") {
  const Hints h = parse_hints(R"({"format": "autosculpt.hints", "version": 1, "frame": 1, "source_frame": 0,
    "hints": [ { "kind": "stroke", "source": 5, "brush": "draw", "mode": "surface", "radius": 0.2,
                 "confidence": 1, "samples": [ { "p": [1, 2, 3] } ] } ] })",
                              "minimal");
  CHECK(h.method.empty());
  CHECK(h.matches.empty());
  CHECK(h.elapsed_ms == 0);
  const Sample& s = h.hints[0].samples[0];
  CHECK(s.pressure == 1);
  CHECK(s.radius == 0.2);
  CHECK(s.n.norm() == Approx(1));
}
