// The interpolate and extrapolate commands, and info's manual/autocomplete
// counts: exit codes, one-line errors, outputs that validate.
#include <catch2/catch.hpp>

#include "gltf_validator.h"

#include "cli_test_util.h"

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

#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/sculpt/sculpt_document.h"

namespace fs = std::filesystem;
using namespace autosculpt;

namespace {

using namespace cli_test;  // run, Run, lines, quote, scratch_dir, slurp

Sample surface(const SculptDocument& doc, const Vec3& dir, double radius) {
  const SculptMesh& m = doc.mesh();
  const Vec3 c = m.centroid(), d = dir.normalized();
  auto hit = m.pick(c + 10.0 * d, -d);
  REQUIRE(hit);
  Sample s;
  s.p = hit->point;
  const auto t = m.triangle(hit->triangle);
  s.n = (hit->barycentric[0] * m.normal(t[0]) + hit->barycentric[1] * m.normal(t[1]) +
         hit->barycentric[2] * m.normal(t[2])).normalized();
  s.radius = radius;
  return s;
}

Stroke drag(const SculptDocument& doc, const Vec3& dir, double length, double radius, StrokeOrigin origin = StrokeOrigin::Manual) {
  Stroke s;
  s.brush = BrushType::Drag;
  s.mode = StrokeMode::Freeform;
  s.radius = radius;
  s.origin = origin;
  const Sample a = surface(doc, dir, radius);
  for (int i = 0; i <= 3; ++i) {
    Sample x = a;
    x.p = a.p + (length * i / 3.0) * dir.normalized();
    s.samples.push_back(x);
  }
  return s;
}

// Frames 0, 4, 8: a body that swims along x and grows a limb, the limb of
// frame 8 accepted from a hint (so info has autocompleted strokes to count).
std::string growing_session() {
  static std::string path;
  if (!path.empty()) return path;
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3));
  doc.apply(drag(doc, Vec3(-1, 0, 0), 0.8, 0.4));
  doc.add_frame_copy(4, 0);
  Manipulation t;
  t.op = ManipulationOp::Translate;
  t.translation = Vec3(0.5, 0, 0);
  doc.apply(t);
  doc.apply(drag(doc, Vec3(0, 1, 0), 0.8, 0.3));
  doc.add_frame_copy(8, 4);
  doc.apply(t);
  doc.apply(drag(doc, Vec3(0, -1, 0), 0.8, 0.3, StrokeOrigin::Hint));
  doc.apply(drag(doc, Vec3(0, 0, 1), 0.5, 0.3, StrokeOrigin::Interpolation));
  path = scratch_dir() + "/growing.autosculpt.json";
  write_session(doc.session(), path);
  return path;
}


}  // namespace

TEST_CASE("interpolate and extrapolate have --help", "[cli][autocomplete]") {
  for (const char* cmd : {"interpolate --help", "extrapolate --help"}) {
    const Run r = run(cmd);
    INFO(cmd);
    CHECK(r.code == 0);
    CHECK(r.out.find("usage: autosculpt") != std::string::npos);
  }
  const Run all = run("--help");
  CHECK(all.out.find("interpolate") != std::string::npos);
  CHECK(all.out.find("extrapolate") != std::string::npos);
}

TEST_CASE("interpolate writes in-betweens that pass the glTF validator", "[cli][autocomplete]") {
  const std::string s = growing_session();
  const std::string out = scratch_dir() + "/inbetween.glb";
  const Run r = run("interpolate " + quote(s) + " --between 0 4 --count 3 -o " + quote(out) + " --quiet");
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("method workflow") != std::string::npos);
  CHECK(r.out.find("t=0.5:") != std::string::npos);
  CHECK(r.out.find("vertex blending: not possible") != std::string::npos);  // the limb changed the topology
  CHECK(r.err.empty());
  REQUIRE(fs::exists(out));
  test_gltf::validate_with_khronos(out, scratch_dir());
}

TEST_CASE("interpolate --session inserts keyframes that validate and replay", "[cli][autocomplete]") {
  const std::string s = growing_session();
  const std::string out = scratch_dir() + "/inb.glb", ses = scratch_dir() + "/inb.autosculpt.json";
  const Run r = run("interpolate " + quote(s) + " --between 4 8 --count 3 -o " + quote(out) + " --session " + quote(ses) +
                    " --quiet");
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  const Run v = run("validate " + quote(ses));
  INFO(v.err);
  CHECK(v.code == 0);
  CHECK(v.out.find("5 frames") == std::string::npos);
  CHECK(v.out.find("6 frames") != std::string::npos);
  const Run info = run("info " + quote(ses));
  CHECK(info.out.find("frame 5:") != std::string::npos);
  CHECK(info.out.find("interpolation=") != std::string::npos);
  // Not whole timeline positions: 4 in-betweens between 4 and 8.
  const Run bad = run("interpolate " + quote(s) + " --between 4 8 --count 4 -o " + quote(out) + " --session " + quote(ses));
  CHECK(bad.code == 2);
  CHECK(lines(bad.err) == 1);
}

TEST_CASE("extrapolate continues the workflow and validates", "[cli][autocomplete]") {
  const std::string s = growing_session();
  const std::string out = scratch_dir() + "/extra.glb", ses = scratch_dir() + "/extra.autosculpt.json";
  const Run r = run("extrapolate " + quote(s) + " --frames 2 -o " + quote(out) + " --session " + quote(ses) + " --quiet");
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("extrapolating frames 4 -> 8") != std::string::npos);
  test_gltf::validate_with_khronos(out, scratch_dir());
  const Run v = run("validate " + quote(ses));
  CHECK(v.code == 0);
  CHECK(v.out.find("5 frames") != std::string::npos);
  const Run one = run("extrapolate " + quote(s) + " --from 0 4 --t 1.5 -o " + quote(out) + " --quiet");
  INFO(one.err);
  CHECK(one.code == 0);
}

TEST_CASE("interpolate and extrapolate reject bad input with exit 2 and one line", "[cli][autocomplete]") {
  const std::string s = growing_session();
  const std::string out = scratch_dir() + "/never.glb";
  const std::string q = quote(s), o = " -o " + quote(out);
  for (const std::string& args : std::vector<std::string>{
           "interpolate " + q + " --between 0 7 --count 2" + o,      // unknown frame
           "interpolate " + q + " --between 4 0 --count 2" + o,      // A after B
           "interpolate " + q + " --between 4 4 --count 2" + o,      // A == B
           "interpolate " + q + " --between 0 4 --count 0" + o,      // count < 1
           "interpolate " + q + " --between 0 4 --count 1000000" + o,  // absurd count
           "interpolate " + q + " --between 0 4 --count x" + o,
           "interpolate " + q + " --between 0 4 --t nan" + o,
           "interpolate " + q + " --between 0 4 --t 1.5" + o,
           "interpolate " + q + " --between 0 4 --t 0.5 --t 0.25" + o,
           "interpolate " + q + " --between 0 4 --count 2 --t 0.5" + o,
           "interpolate " + q + " --between 0 --count 2" + o,
           "interpolate " + q + " --count 2" + o,
           "interpolate " + q + " --between 0 4 --count 2",
           "interpolate " + q + " --between 0 4 --count 2 --method magic" + o,
           "interpolate " + q + " --between 0 8 --count 2" + o,     // 8 does not copy 0
           "interpolate /nonexistent/x.autosculpt.json --between 0 4 --count 2" + o,
           "interpolate " + q + " --between 0 4 --count 2 -o /nonexistent/dir/x.glb",
           "interpolate " + q + " --between 0 4 --count 2 --session /nonexistent/dir/x.json" + o,
           "extrapolate " + q + " --frames 1 -o /nonexistent/dir/x.glb",
           "extrapolate " + q + " --frames 0" + o,
           "extrapolate " + q + " --frames 1000" + o,
           "extrapolate " + q + " --t 0.5" + o,
           "extrapolate " + q + " --t inf" + o,
           "extrapolate " + q + " --from 8 4 --frames 1" + o,
           "extrapolate " + q + " --from 0 9 --frames 1" + o,
           "extrapolate " + q + o,
           "extrapolate " + q + " --frames 1 --bogus" + o,
       }) {
    const Run r = run(args);
    INFO(args << " -> " << r.err);
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    CHECK_FALSE(fs::exists(out));
  }
}

TEST_CASE("info counts manual and autocompleted strokes per frame and in total", "[cli][autocomplete]") {
  const Run r = run("info " + quote(growing_session()));
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("frame 0: start mesh, 1 strokes (1 manual, 0 autocomplete)") != std::string::npos);
  CHECK(r.out.find("frame 8: start copy of frame 4, 2 strokes (0 manual, 2 autocomplete)") != std::string::npos);
  CHECK(r.out.find("manual/autocomplete strokes: 2/2") != std::string::npos);
  CHECK(r.out.find("hint=1") != std::string::npos);
  CHECK(r.out.find("interpolation=1") != std::string::npos);
}

TEST_CASE("interpolate compares with vertex blending when the keyframes share topology", "[cli][autocomplete]") {
  // tests/data/sessions/turning_tadpole: the example tadpole's frame 0, then a
  // copy that swims forward and turns 1.2 rad (manipulations only: same topology).
  const std::string s = std::string(AUTOSCULPT_TEST_DATA_DIR) + "/sessions/turning_tadpole.autosculpt.json";
  const std::string out = scratch_dir() + "/turn.glb";
  const Run r = run("interpolate " + quote(s) + " --between 0 4 --count 1 -o " + quote(out) + " --quiet");
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  const std::string key = "vs vertex blending: mean ";
  const auto at = r.out.find(key);
  REQUIRE(at != std::string::npos);
  // Blending cuts the turn's corner: the rigid in-between differs from it by
  // more than 1% of the diagonal on average.
  CHECK(std::stod(r.out.substr(at + key.size())) > 1.0);
  test_gltf::validate_with_khronos(out, scratch_dir());
}

TEST_CASE("interpolate takes re-brushed keyframes through the predictor", "[cli][autocomplete]") {
  // Two frames from the same sphere; the second re-brushes the first's two
  // strokes turned 30 degrees about z.
  auto brush = [](SculptDocument& doc, double a) {
    const Mat3 r = Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
    for (const Vec3& from : {Vec3(1, 0, 0.5), Vec3(0, 1, 0.3)}) {
      Stroke s;
      s.brush = BrushType::Draw;
      s.radius = 0.3;
      s.strength = 0.8;
      for (int i = 0; i <= 10; ++i) s.samples.push_back(surface(doc, r * (from - Vec3(0, 0, 0.07 * i)), 0.3));
      doc.apply(s);
    }
  };
  SculptDocument doc;
  doc.add_frame_from_mesh(0, make_icosphere(3));
  brush(doc, 0.0);
  doc.add_frame_from_mesh(2, make_icosphere(3));
  brush(doc, M_PI / 6);
  const std::string s = scratch_dir() + "/rebrushed.autosculpt.json";
  write_session(doc.session(), s);
  const std::string out = scratch_dir() + "/rebrushed.glb", ses = scratch_dir() + "/rebrushed-out.autosculpt.json";
  const Run r = run("interpolate " + quote(s) + " --between 0 2 --count 1 -o " + quote(out) + " --session " + quote(ses) +
                    " --quiet");
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("method deformation") != std::string::npos);
  test_gltf::validate_with_khronos(out, scratch_dir());
  CHECK(run("validate " + quote(ses)).code == 0);
  // The workflow method needs a copy: a clear error.
  const Run w = run("interpolate " + quote(s) + " --between 0 2 --count 1 --method workflow -o " + quote(out));
  CHECK(w.code == 2);
  CHECK(lines(w.err) == 1);
  CHECK(w.err.find("copy") != std::string::npos);
}
