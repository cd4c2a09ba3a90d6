// `autosculpt propagate` and `autosculpt clone`: outputs that validate and
// record their origin, exit 2 with one line on bad input, outputs untouched.
#include <catch2/catch.hpp>

#include "cli_test_util.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "autosculpt/io/hints_io.h"
#include "autosculpt/io/session_io.h"

namespace fs = std::filesystem;

namespace {

using namespace cli_test;  // run, Run, lines, quote, scratch_dir, slurp

int count_origin(const autosculpt::Keyframe& f, autosculpt::StrokeOrigin o) {
  int n = 0;
  for (const autosculpt::Stroke* s : f.strokes()) n += s->origin == o;
  return n;
}

const std::string kDemo = std::string(AUTOSCULPT_SOURCE_DIR) + "/examples/sessions/demo.autosculpt.json";
// A gesture along the demo's second clay row (z = 0.12) of frame 0, and one on the far side.
const std::string kRow = "'0:0.99,0,0.12;0.92,0.38,0.12;0.70,0.70,0.12'";
const std::string kFar = "'0:-0.99,0,0.12;-0.92,-0.38,0.12;-0.70,-0.70,0.12'";

}  // namespace

TEST_CASE("propagate and clone have --help", "[cli][autocomplete]") {
  for (const char* cmd : {"propagate --help", "clone --help", "hint-within --help"}) {
    const Run r = run(cmd);
    INFO(cmd);
    CHECK(r.code == 0);
    CHECK(r.out.find("usage: autosculpt") != std::string::npos);
  }
  const Run main = run("--help");
  CHECK(main.out.find("propagate") != std::string::npos);
  CHECK(main.out.find("clone") != std::string::npos);
}

// The demo with frame 4 started from the base shape instead of a copy of
// frame 0 (a copy is live: it would have frame 0's strokes already).
std::string demo_without_copy() {
  nlohmann::json j = nlohmann::json::parse(slurp(kDemo));
  j["frames"][1]["start"] = "base";
  const std::string path = scratch_dir() + "/demo-base.autosculpt.json";
  std::ofstream(path) << j.dump(1);
  return path;
}

TEST_CASE("propagate writes a valid session with the strokes recorded as propagation", "[cli][autocomplete]") {
  const std::string out = scratch_dir() + "/propagated.autosculpt.json";
  fs::remove(out);
  const std::string demo = demo_without_copy();
  const Run r = run("propagate " + quote(demo) + " --from 0 --to 4 --quiet -o " + quote(out));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.empty());
  const Run v = run("validate " + quote(out));
  INFO(v.err);
  CHECK(v.code == 0);
  const autosculpt::Session in = autosculpt::read_session(demo);
  const autosculpt::Session s = autosculpt::read_session(out);
  REQUIRE(s.frames.size() == 2);
  // Frame 4 re-brushed strokes 1, 2 and 5 of frame 0: 3, 4 and 6 are propagated.
  CHECK(count_origin(s.frames[1], autosculpt::StrokeOrigin::Propagation) == 3);
  CHECK(s.frames[1].strokes().size() == in.frames[1].strokes().size() + 3);
  CHECK(count_origin(s.frames[0], autosculpt::StrokeOrigin::Propagation) == 0);
  CHECK(s.frames[0].strokes().size() == in.frames[0].strokes().size());
  const Run info = run("info " + quote(out));
  CHECK(info.out.find("propagation=3") != std::string::npos);

  // Only the strokes asked for; with a progress line on stderr.
  const Run one = run("propagate " + quote(demo) + " --from 0 --strokes 3 -o " + quote(out));
  INFO(one.err);
  REQUIRE(one.code == 0);
  CHECK(one.err.find("autosculpt propagate: frame") != std::string::npos);
  CHECK(count_origin(autosculpt::read_session(out).frames[1], autosculpt::StrokeOrigin::Propagation) == 1);

  // In the demo itself frame 4 copies frame 0: it is left alone.
  const Run copy = run("propagate " + quote(kDemo) + " --from 0 --quiet -o " + quote(out));
  INFO(copy.err);
  REQUIRE(copy.code == 0);
  CHECK(copy.out.find("frame 4: left alone") != std::string::npos);
  CHECK(count_origin(autosculpt::read_session(out).frames[1], autosculpt::StrokeOrigin::Propagation) == 0);

  // Within the frame only: a valid session, frame 4 untouched.
  const Run w = run("propagate " + quote(kDemo) + " --from 0 --within --quiet -o " + quote(out));
  INFO(w.err);
  REQUIRE(w.code == 0);
  CHECK(w.out.find("within the frame") != std::string::npos);
  CHECK(run("validate " + quote(out)).code == 0);
  CHECK(count_origin(autosculpt::read_session(out).frames[1], autosculpt::StrokeOrigin::Propagation) == 0);
}

TEST_CASE("propagate into another folder inlines the mesh files it cannot reference", "[cli][autocomplete]") {
  // The spec's example references body.obj and frame0.glb next to it.
  const std::string spec = std::string(AUTOSCULPT_TEST_DATA_DIR) + "/sessions/spec_example/example.autosculpt.json";
  const std::string out = scratch_dir() + "/spec-propagated.autosculpt.json";
  const Run r = run("propagate " + quote(spec) + " --from 0 --within --quiet -o " + quote(out));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(slurp(out).find("\"uri\"") == std::string::npos);
  const Run v = run("validate " + quote(out));
  INFO(v.err);
  CHECK(v.code == 0);
  const autosculpt::Session a = autosculpt::read_session(spec), b = autosculpt::read_session(out);
  REQUIRE(b.frames.size() == a.frames.size());
  REQUIRE(b.base_mesh());
  CHECK(b.base_mesh()->positions == a.base_mesh()->positions);
}

TEST_CASE("clone writes a valid session with the strokes recorded as clone", "[cli][autocomplete]") {
  const std::string out = scratch_dir() + "/cloned.autosculpt.json";
  fs::remove(out);
  // A narrow gesture marks the one clay row it runs along.
  const Run r = run("clone " + quote(kDemo) + " --source-gesture " + kRow + " --target-gesture " + kFar +
                    " --radius 0.05 -o " + quote(out));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(run("validate " + quote(out)).code == 0);
  const autosculpt::Session s = autosculpt::read_session(out);
  REQUIRE(count_origin(s.frames[0], autosculpt::StrokeOrigin::Clone) == 1);
  for (const autosculpt::Stroke* st : s.frames[0].strokes())
    if (st->origin == autosculpt::StrokeOrigin::Clone)
      for (const autosculpt::Sample& x : st->samples) CHECK(x.p.x() < 0.0);  // on the far side
  // Spaces around the numbers are fine.
  const Run sp = run("clone " + quote(kDemo) + " --source-gesture '0: 0.99, 0, 0.12 ; 0.92,0.38,0.12' --target-gesture " +
                     kFar + " --radius 0.05 -o " + quote(out));
  INFO(sp.err);
  CHECK(sp.code == 0);
  // The default gesture radius (two brush radii) marks the neighbouring rows
  // too; the target may be another frame, given as a JSON file.
  const std::string g = scratch_dir() + "/target.json";
  { std::ofstream(g) << R"({"frame": 4, "points": [[-0.99, 0, 0.12], [-0.92, -0.38, 0.12], [-0.7, -0.7, 0.12]]})"; }
  const Run r2 = run("clone " + quote(kDemo) + " --source-gesture " + kRow + " --target-gesture @" + quote(g) +
                     " --orientation keep --size scale -o " + quote(out));
  INFO(r2.err);
  REQUIRE(r2.code == 0);
  const autosculpt::Session s2 = autosculpt::read_session(out);
  CHECK(count_origin(s2.frames[1], autosculpt::StrokeOrigin::Clone) == 3);  // rows z = 0.36, 0.12, -0.13
  CHECK(count_origin(s2.frames[0], autosculpt::StrokeOrigin::Clone) == 0);
}

TEST_CASE("propagate and clone on bad input exit 2 with one line and leave the output alone", "[cli][autocomplete]") {
  const std::string out = scratch_dir() + "/keep.autosculpt.json";
  const std::string bad_json = scratch_dir() + "/bad.json";
  { std::ofstream(bad_json) << "{ \"frame\": 0, \"points\": [[1, 2, "; }
  const std::string one_point = scratch_dir() + "/one.json";
  { std::ofstream(one_point) << R"({"frame": 0, "points": [[1, 0, 0]]})"; }
  const std::string d = quote(kDemo);
  for (const std::string& args : std::vector<std::string>{
           "propagate " + d, "propagate " + d + " --from 9", "propagate " + d + " --from 0 --to 9",
           "propagate " + d + " --from 0 --to 0", "propagate " + d + " --from 0 --to 4,x",
           "propagate " + d + " --from 0 --to ''", "propagate " + d + " --from 0 --strokes 999",
           "propagate " + d + " --from 0 --min-confidence 2", "propagate /nonexistent.autosculpt.json --from 0",
           "propagate " + d + " --from zero", "clone " + d, "clone " + d + " --source-gesture " + kRow,
           "clone " + d + " --source-gesture '0:1,0,0' --target-gesture " + kFar,
           "clone " + d + " --source-gesture '0:' --target-gesture " + kFar,
           "clone " + d + " --source-gesture '0:1,0,0;1,0,0' --target-gesture " + kFar,
           "clone " + d + " --source-gesture '0:nan,0,0;1,0,0' --target-gesture " + kFar,
           "clone " + d + " --source-gesture '0:1,0;1,0,0' --target-gesture " + kFar,
           "clone " + d + " --source-gesture '0:1e308,0,0;-1e308,0,0' --target-gesture " + kFar,
           "clone " + d + " --source-gesture " + kRow + " --target-gesture '0:1e308,0,0;-1e308,0,0'",
           "clone " + d + " --source-gesture " + kRow + " --target-gesture '0:1e300,0,0;1e300,1e300,0'",
           "clone " + d + " --source-gesture '7:1,0,0;0,1,0' --target-gesture " + kFar,
           "clone " + d + " --source-gesture " + kRow + " --target-gesture '9:1,0,0;0,1,0'",
           "clone " + d + " --source-gesture " + kRow + " --target-gesture " + kFar + " --orientation sideways",
           "clone " + d + " --source-gesture " + kRow + " --target-gesture " + kFar + " --size huge",
           "clone " + d + " --source-gesture " + kRow + " --target-gesture " + kFar + " --radius -1",
           "clone " + d + " --source-gesture @/nonexistent.json --target-gesture " + kFar,
           "clone " + d + " --source-gesture @" + quote(bad_json) + " --target-gesture " + kFar,
           "clone " + d + " --source-gesture @" + quote(one_point) + " --target-gesture " + kFar,
           // A gesture far from every stroke marks nothing.
           "clone " + d + " --source-gesture '0:0,0,1;0,0.1,0.99' --target-gesture " + kFar + " --radius 0.01",
           "clone /nonexistent.autosculpt.json --source-gesture " + kRow + " --target-gesture " + kFar}) {
    { std::ofstream(out) << "previous contents\n"; }
    const Run r = run(args + " -o " + quote(out));
    INFO(args << " -> " << r.err);
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    CHECK(slurp(out) == "previous contents\n");
  }
  // Missing -o.
  const Run r = run("propagate " + d + " --from 0");
  CHECK(r.code == 2);
  CHECK(lines(r.err) == 1);
}

TEST_CASE("hint-within continues a row of dabs and writes a hints file", "[cli][autocomplete]") {
  // Four clay dabs along latitude 0.3 of the default base sphere, 0.25 apart in longitude.
  nlohmann::json ops = nlohmann::json::array();
  for (int k = 0; k < 4; ++k) {
    const double lon = 0.25 * k;
    ops.push_back({{"type", "stroke"}, {"id", k + 1}, {"brush", "clay"}, {"mode", "surface"}, {"radius", 0.05},
                   {"samples", {{{"p", {std::cos(0.3) * std::cos(lon), std::cos(0.3) * std::sin(lon), std::sin(0.3)}}}}}});
  }
  const nlohmann::json j = {{"format", "autosculpt.session"}, {"version", 1},
                            {"frames", {{{"index", 3}, {"operations", ops}}}}};
  const std::string session = scratch_dir() + "/row.autosculpt.json";
  std::ofstream(session) << j.dump(1);
  const std::string out = scratch_dir() + "/row.hints.json";
  const Run r = run("hint-within " + quote(session) + " --frame 3 --output " + quote(out));
  INFO(r.err);
  REQUIRE(r.code == 0);
  const autosculpt::Hints h = autosculpt::read_hints(out);
  CHECK(h.frame == 3);
  CHECK(h.method == "within-frame");
  REQUIRE(h.hints.size() == 1);
  const autosculpt::Vec3 expected(std::cos(0.3) * std::cos(1.0), std::cos(0.3) * std::sin(1.0), std::sin(0.3));
  const double spacing = 2 * std::cos(0.3) * std::sin(0.125);
  REQUIRE(h.hints[0].samples.size() == 1);
  CHECK((h.hints[0].samples[0].p - expected).norm() < 0.2 * spacing);
  CHECK(h.hints[0].source == 4);

  // The demo's last strokes are two drags: no pattern, no hints (standard output).
  const Run none = run("hint-within " + quote(kDemo) + " --frame 0");
  REQUIRE(none.code == 0);
  CHECK(autosculpt::parse_hints(none.out, "stdout").hints.empty());
  for (const std::string& args : std::vector<std::string>{"hint-within " + quote(kDemo) + " --frame 9", "hint-within " + quote(kDemo),
                                  "hint-within " + quote(kDemo) + " --frame 0 --count 0",
                                  "hint-within /nonexistent.autosculpt.json --frame 0"}) {
    const Run b = run(args);
    INFO(args << " -> " << b.err);
    CHECK(b.code == 2);
    CHECK(lines(b.err) == 1);
  }
}
