// Tests of include/autosculpt/sculpt/animation_export.h: the layout of the
// exported glTF (morph targets or one node per frame, min/max everywhere), the
// Khronos glTF-Validator reporting 0 errors, and one OBJ per frame.
#include <catch2/catch.hpp>

#include "gltf_validator.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "autosculpt/core/error.h"
#include "autosculpt/mesh/mesh_io.h"
#include "autosculpt/sculpt/animation_export.h"
#include "autosculpt/sculpt/sculpt_document.h"
#include "sculpt/sculpt_test_util.h"

using namespace autosculpt;
using namespace autosculpt::test;
namespace fs = std::filesystem;

namespace {

std::string tmp_dir() {
  const char* t = std::getenv("AUTOSCULPT_TMP");
  fs::path p = t ? fs::path(t) : fs::temp_directory_path() / "autosculpt_test";
  p /= "sculpt";
  fs::create_directories(p);
  return p.string();
}

nlohmann::json json_chunk(const std::string& glb) {
  REQUIRE(glb.size() > 20);
  uint32_t magic, len, jlen;
  std::memcpy(&magic, glb.data(), 4);
  std::memcpy(&len, glb.data() + 8, 4);
  std::memcpy(&jlen, glb.data() + 12, 4);
  CHECK(magic == 0x46546C67);
  CHECK(len == glb.size());
  return nlohmann::json::parse(glb.substr(20, jlen));
}

Manipulation manip(ManipulationOp op) {
  Manipulation m;
  m.op = op;
  m.translation = Vec3(0.3, 0, 0);
  m.axis = Vec3::UnitY();
  m.angle = 0.4;
  m.factor = Vec3(1.2, 1.2, 1.2);
  return m;
}

// Frames that share topology: no dynamic topology, strokes and manipulations.
Session shared_topology_session() {
  SculptOptions o;
  o.dyntopo.enabled = false;
  SculptDocument doc(Session{}, o);
  doc.add_frame_from_base(0);
  doc.apply(arc_stroke(BrushType::Draw, Vec3(1, 0, 0), Vec3(0, 1, 0), 5, 0.3, 0.8, 1.0, 0));
  doc.add_frame_copy(3, 0);
  doc.apply(manip(ManipulationOp::Rotate));
  doc.add_frame_copy(6, 3);
  doc.apply(line_stroke(BrushType::Grab, Vec3(0, 0, 1), Vec3(0, 0.2, 1.3), 3, 0.4, 0.5, 0));
  doc.apply(manip(ManipulationOp::Translate));
  return doc.session();
}

Session topology_changing_session() {
  SculptDocument doc;
  doc.add_frame_from_base(0);
  doc.add_frame_copy(1, 0);
  doc.apply(line_stroke(BrushType::Drag, Vec3(0, 0, 1), Vec3(0.1, 0, 1.6), 4, 0.25, 0.5, 0));
  doc.add_frame_copy(2, 1);
  doc.apply(manip(ManipulationOp::Scale));
  return doc.session();
}

void check_min_max(const nlohmann::json& doc) {
  for (const auto& a : doc["accessors"]) {
    CHECK(a.contains("min"));
    CHECK(a.contains("max"));
  }
}

}  // namespace

TEST_CASE("export: frames sharing topology become morph targets with a weights animation", "[export]") {
  const Session s = shared_topology_session();
  const std::string glb = serialize_animation_glb(s);
  const auto doc = json_chunk(glb);
  REQUIRE(doc["meshes"].size() == 1);
  CHECK(doc["meshes"][0]["primitives"][0]["targets"].size() == 2);
  CHECK(doc["animations"][0]["channels"][0]["target"]["path"] == "weights");
  CHECK(doc["animations"][0]["samplers"][0]["interpolation"] == "STEP");
  check_min_max(doc);
  // times follow the timeline indices at the frame rate
  const int input = doc["animations"][0]["samplers"][0]["input"];
  CHECK(doc["accessors"][input]["max"][0].get<double>() == Approx(6.0 / 24.0));
  const std::string path = tmp_dir() + "/shared.glb";
  write_animation_glb(s, path);
  test_gltf::validate_with_khronos(path, tmp_dir());
}

TEST_CASE("export: frames changing topology become one node each, shown by scale", "[export]") {
  const Session s = topology_changing_session();
  REQUIRE(s.frames[1].current_mesh->vertex_count() != s.frames[0].current_mesh->vertex_count());
  const auto doc = json_chunk(serialize_animation_glb(s));
  CHECK(doc["nodes"].size() == 3);
  CHECK(doc["meshes"].size() == 3);
  CHECK(doc["animations"][0]["channels"].size() == 3);
  CHECK(doc["animations"][0]["channels"][1]["target"]["path"] == "scale");
  check_min_max(doc);
  const std::string path = tmp_dir() + "/nodes.glb";
  write_animation_glb(s, path);
  test_gltf::validate_with_khronos(path, tmp_dir());
  AnimationExportOptions one;
  one.force_nodes = true;
  const std::string forced = tmp_dir() + "/forced.glb";
  write_animation_glb(shared_topology_session(), forced, one);
  test_gltf::validate_with_khronos(forced, tmp_dir());
}

TEST_CASE("export: a single frame is a static mesh, bad sessions throw", "[export]") {
  Session s = shared_topology_session();
  s.frames.resize(1);
  const auto doc = json_chunk(serialize_animation_glb(s));
  CHECK_FALSE(doc.contains("animations"));
  const std::string path = tmp_dir() + "/single.glb";
  write_animation_glb(s, path);
  test_gltf::validate_with_khronos(path, tmp_dir());
  CHECK(read_gltf(path).triangle_count() == s.frames[0].current_mesh->triangle_count());

  CHECK_THROWS_AS(serialize_animation_glb(Session{}), Error);
  Session no_mesh = shared_topology_session();
  no_mesh.frames[1].current_mesh.reset();
  CHECK_THROWS_AS(serialize_animation_glb(no_mesh), Error);
  AnimationExportOptions bad;
  bad.frame_rate = 0;
  CHECK_THROWS_AS(serialize_animation_glb(shared_topology_session(), bad), Error);
  Session huge = shared_topology_session();
  auto m = std::make_shared<TriangleMesh>(*huge.frames[0].current_mesh);
  m->positions[0].x() = 1e300;
  huge.frames[0].current_mesh = m;
  CHECK_THROWS_AS(serialize_animation_glb(huge), Error);
}

TEST_CASE("export: one OBJ per frame reads back as the frame's mesh", "[export]") {
  const Session s = topology_changing_session();
  const std::string dir = tmp_dir() + "/objs";
  fs::remove_all(dir);
  const auto paths = write_frame_objs(s, dir);
  REQUIRE(paths.size() == 3);
  CHECK(fs::path(paths[2]).filename() == "frame_0002.obj");
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const TriangleMesh back = read_obj(paths[i]);
    CHECK(back.positions == s.frames[i].current_mesh->positions);
    CHECK(back.triangles == s.frames[i].current_mesh->triangles);
  }
}
