// Tests of autosculpt/io/session_io.h: the session file format of
// docs/session-format.md, read and written exactly.
#include "autosculpt/io/session_io.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "autosculpt/core/error.h"
#include "autosculpt/io/atomic_file.h"
#include "autosculpt/mesh/icosphere.h"

using namespace autosculpt;
namespace fs = std::filesystem;

namespace {

const std::string kData = AUTOSCULPT_TEST_DATA_DIR;
const std::string kSpecExample = kData + "/sessions/spec_example/example.autosculpt.json";
const std::string kMalformed = kData + "/sessions/malformed";

// A fresh, empty folder under $AUTOSCULPT_TMP (or the system temp folder).
std::string scratch_dir(const std::string& name) {
  const char* env = std::getenv("AUTOSCULPT_TMP");
  const fs::path root = env && *env ? fs::path(env) : fs::temp_directory_path() / "autosculpt-tests";
  const fs::path dir = root / "io" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// The Error a parse throws (fails the test when it does not throw).
Error parse_error(const std::string& text, const std::string& base_dir = "",
                  SessionReadOptions opt = {false}) {
  try {
    parse_session(text, "test.autosculpt.json", base_dir, opt);
  } catch (const Error& e) {
    return e;
  }
  FAIL("parse succeeded: " << text);
  return Error("unreachable");
}

const char* kMinimal = R"({
  "format": "autosculpt.session",
  "version": 1,
  "frames": [
    { "index": 0, "operations": [
      { "type": "stroke", "id": 1, "brush": "draw", "mode": "surface", "radius": 0.1,
        "samples": [ { "p": [0, 1, 0] } ] } ] }
  ]
})";

Vec3 random_vec(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Vec3(u(rng), u(rng), u(rng));
}

std::shared_ptr<const TriangleMesh> random_inline_mesh(std::mt19937& rng) {
  TriangleMesh m = make_icosphere(1, 0.5 + std::uniform_real_distribution<double>(0, 1)(rng));
  for (Vec3& p : m.positions) p += random_vec(rng, 0.01);
  m.normals.clear();
  m.compute_vertex_normals();
  return std::make_shared<const TriangleMesh>(std::move(m));
}

// A session built in code with every kind of field the format has.
Session generated_session(unsigned seed, int frames, int ops_per_frame) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  Session s;
  MeshRef blob;
  blob.kind = MeshRef::Kind::Inline;
  blob.mesh = random_inline_mesh(rng);
  s.meshes["blob"] = blob;
  MeshRef odd = blob;
  odd.mesh = random_inline_mesh(rng);
  s.meshes["odd name \"quoted\""] = odd;
  s.base.kind = MeshRef::Kind::Named;
  s.base.text = "blob";
  s.base.mesh = blob.mesh;
  StrokeId id = 100;
  int index = 0;
  for (int f = 0; f < frames; ++f) {
    Keyframe k;
    index += 1 + static_cast<int>(u01(rng) * 3);
    k.index = index;
    switch (f % 4) {
      case 0: k.start.kind = StartShape::Kind::Base; k.start.given = f % 8 == 0; break;
      case 1:
        k.start.kind = StartShape::Kind::Copy;
        k.start.copy_of = s.frames.back().index;
        break;
      case 2:
        k.start.kind = StartShape::Kind::Mesh;
        k.start.mesh.kind = MeshRef::Kind::Named;
        k.start.mesh.text = "odd name \"quoted\"";
        k.start.mesh.mesh = odd.mesh;
        break;
      case 3:
        k.start.kind = StartShape::Kind::Mesh;
        k.start.mesh.kind = MeshRef::Kind::Inline;
        k.start.mesh.mesh = random_inline_mesh(rng);
        break;
    }
    if (f % 3 == 1) {
      k.mesh.kind = MeshRef::Kind::Inline;
      k.mesh.mesh = random_inline_mesh(rng);
    }
    for (int o = 0; o < ops_per_frame; ++o) {
      id += 1 + static_cast<StrokeId>(u01(rng) * 5);
      if (o % 5 == 4) {
        Manipulation m;
        m.id = id;
        m.op = static_cast<ManipulationOp>(o % 3);
        m.translation = random_vec(rng, 10);
        m.axis = random_vec(rng, 1).normalized();
        m.angle = random_vec(rng, 3)[0];
        m.uniform_factor = o % 2 == 0;
        m.factor = m.uniform_factor ? Vec3::Constant(0.5 + u01(rng)) : Vec3(0.5 + u01(rng), 1 + u01(rng), 2.5);
        if (o % 3 != 0) m.center = random_vec(rng, 2);
        m.origin = static_cast<StrokeOrigin>(o % kOriginCount);
        k.operations.emplace_back(m);
        continue;
      }
      Stroke st;
      st.id = id;
      st.brush = static_cast<BrushType>(static_cast<int>(u01(rng) * kBrushTypeCount) % kBrushTypeCount);
      st.mode = default_mode(st.brush);
      st.radius = 0.01 + u01(rng) * 0.1;
      st.strength = u01(rng);
      st.has_strength = o % 2 == 0;
      if (!st.has_strength) st.strength = 0.5;
      st.origin = static_cast<StrokeOrigin>(o % kOriginCount);
      st.has_origin = o % 3 != 0;
      if (!st.has_origin) st.origin = StrokeOrigin::Manual;
      const int n = 1 + static_cast<int>(u01(rng) * 20);
      for (int i = 0; i < n; ++i) {
        Sample smp;
        smp.p = random_vec(rng, 1.5);
        smp.n = random_vec(rng, 1).normalized();
        smp.pressure = i % 7 == 0 ? 1.0 : u01(rng);
        smp.radius = st.radius * (0.5 + u01(rng));
        smp.has_normal = i % 4 != 1;
        smp.has_pressure = i % 3 != 2;
        smp.has_radius = i % 5 != 3;
        if (!smp.has_pressure) smp.pressure = 1.0;
        if (!smp.has_radius) smp.radius = st.radius;
        st.samples.push_back(smp);
      }
      k.operations.emplace_back(std::move(st));
    }
    s.frames.push_back(std::move(k));
  }
  s.reindex();
  return s;
}

struct ManifestEntry {
  std::string file, path, message;
};

std::vector<ManifestEntry> read_manifest() {
  std::ifstream f(kMalformed + "/expected.tsv");
  REQUIRE(f.good());
  std::vector<ManifestEntry> out;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t a = line.find('\t');
    const std::size_t b = line.find('\t', a + 1);
    REQUIRE(a != std::string::npos);
    REQUIRE(b != std::string::npos);
    out.push_back({line.substr(0, a), line.substr(a + 1, b - a - 1), line.substr(b + 1)});
  }
  return out;
}

}  // namespace

// ------------------------------------------------------------------ the spec's example

TEST_CASE("the spec's example session loads with every field as written", "[session_io]") {
  const Session s = read_session(kSpecExample);
  REQUIRE(s.meshes.size() == 1);
  const MeshRef& body = s.meshes.at("body");
  CHECK(body.kind == MeshRef::Kind::Uri);
  CHECK(body.text == "body.obj");
  REQUIRE(body.mesh);
  CHECK(body.mesh->triangle_count() > 0);
  CHECK(s.base.kind == MeshRef::Kind::Named);
  CHECK(s.base.text == "body");
  CHECK(s.base.mesh == body.mesh);  // named meshes share the loaded geometry

  REQUIRE(s.frames.size() == 1);
  const Keyframe& f = s.frames[0];
  CHECK(f.index == 0);
  CHECK(f.start.kind == StartShape::Kind::Base);
  CHECK(f.start.given);
  CHECK(f.mesh.kind == MeshRef::Kind::Uri);
  CHECK(f.mesh.text == "frame0.glb");
  CHECK(f.start_mesh == body.mesh);
  CHECK(f.current_mesh == f.mesh.mesh);
  REQUIRE(f.operations.size() == 2);

  const Stroke& st = std::get<Stroke>(f.operations[0]);
  CHECK(st.id == 1);
  CHECK(st.brush == BrushType::Drag);
  CHECK(st.mode == StrokeMode::Freeform);
  CHECK(st.radius == 0.08);
  CHECK(st.strength == 0.5);
  CHECK(st.has_strength);
  CHECK_FALSE(st.has_origin);
  CHECK(st.origin == StrokeOrigin::Manual);
  REQUIRE(st.samples.size() == 2);
  CHECK(st.samples[0].p == Vec3(0, 1, 0));
  CHECK(st.samples[0].n == Vec3(0, 1, 0));
  CHECK(st.samples[0].pressure == 0.7);
  CHECK(st.samples[0].has_normal);
  CHECK(st.samples[0].has_pressure);
  CHECK_FALSE(st.samples[0].has_radius);
  CHECK(st.samples[0].radius == 0.08);
  CHECK(st.samples[1].p == Vec3(0, 1.1, 0));
  CHECK_FALSE(st.samples[1].has_normal);
  CHECK(st.samples[1].pressure == 1.0);
  // Default normal: the start mesh (body, a unit sphere) at the vertex nearest (0, 1.1, 0).
  CHECK(st.samples[1].n.norm() == Approx(1.0));
  CHECK(st.samples[1].n.y() > 0.8);
  for (int i = 0; i < 2; ++i) {
    CHECK(st.samples[static_cast<std::size_t>(i)].frame == 0);
    CHECK(st.samples[static_cast<std::size_t>(i)].stroke == 0);
    CHECK(st.samples[static_cast<std::size_t>(i)].index == i);
    CHECK(st.samples[static_cast<std::size_t>(i)].brush == BrushType::Drag);
  }

  const Manipulation& m = std::get<Manipulation>(f.operations[1]);
  CHECK(m.id == 2);
  CHECK(m.op == ManipulationOp::Rotate);
  CHECK(m.axis == Vec3(0, 1, 0));
  CHECK(m.angle == 0.3);
  REQUIRE(m.center);
  CHECK(*m.center == Vec3(0, 0, 0));
  CHECK(m.origin == StrokeOrigin::Manual);
}

TEST_CASE("the spec's example: load -> save -> load is equal, save -> load -> save is byte-identical",
          "[session_io]") {
  const std::string dir = scratch_dir("spec_roundtrip");
  for (const char* f : {"body.obj", "frame0.glb"})
    fs::copy_file(kData + "/sessions/spec_example/" + f, dir + "/" + f);
  const Session a = read_session(kSpecExample);
  write_session(a, dir + "/a.autosculpt.json");
  const Session b = read_session(dir + "/a.autosculpt.json");
  std::string why;
  CHECK(sessions_equal(a, b, &why));
  CHECK(why.empty());
  const std::string text_a = read_file_bytes(dir + "/a.autosculpt.json");
  write_session(b, dir + "/b.autosculpt.json");
  CHECK(read_file_bytes(dir + "/b.autosculpt.json") == text_a);
  CHECK(text_a == serialize_session(a));
  // The omitted fields stay omitted; the sample that gave none writes only p.
  CHECK(text_a.find("{\"p\": [0, 1.1, 0]}") != std::string::npos);
  CHECK(text_a.find("\"origin\"") == std::string::npos);
  // Only the written files and no temporary leftovers are in the folder.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
  }
  CHECK(files == 4);
}

TEST_CASE("the writer's layout: fixed key order, two-space indent, one sample per line", "[session_io]") {
  const Session a = read_session(kSpecExample);
  const std::string t = serialize_session(a);
  const char* keys[] = {"\"format\"", "\"version\"", "\"meshes\"", "\"base\"", "\"frames\"", "\"index\"",
                        "\"start\"",  "\"mesh\"",    "\"operations\"", "\"type\"", "\"id\"", "\"brush\"",
                        "\"mode\"",   "\"radius\"",  "\"strength\"", "\"samples\""};
  std::size_t at = 0;
  for (const char* k : keys) {
    const std::size_t pos = t.find(k, at);
    INFO(k);
    REQUIRE(pos != std::string::npos);
    at = pos;
  }
  CHECK(t.rfind("{\n  \"format\": \"autosculpt.session\",\n  \"version\": 1,\n", 0) == 0);
  CHECK(t.find("{\"p\": [0, 1, 0], \"n\": [0, 1, 0], \"pressure\": 0.7}") != std::string::npos);
  CHECK(t.find("\"axis\": [0, 1, 0],\n          \"angle\": 0.3,\n          \"center\": [0, 0, 0]\n") !=
        std::string::npos);
  CHECK(t.back() == '\n');
  CHECK(t.find('\t') == std::string::npos);
}

// ------------------------------------------------------------------ generated sessions

TEST_CASE("a generated session with many frames, strokes, manipulations and inline meshes round-trips",
          "[session_io]") {
  const Session a = generated_session(7, 24, 15);
  const std::string t1 = serialize_session(a);
  const Session b = parse_session(t1, "generated", "");
  std::string why;
  CHECK(sessions_equal(a, b, &why));
  INFO(why);
  const std::string t2 = serialize_session(b);
  CHECK(t1 == t2);
  // And through a file, with the meshes not loaded.
  const std::string dir = scratch_dir("generated");
  write_session(b, dir + "/g.autosculpt.json");
  const Session c = read_session(dir + "/g.autosculpt.json", {false});
  CHECK(sessions_equal(b, c, &why));
  CHECK(serialize_session(c) == t1);
}

TEST_CASE("extreme numbers are written in shortest form and read back to the same bits", "[session_io]") {
  Session s = generated_session(3, 2, 3);
  Stroke& st = std::get<Stroke>(s.frames[0].operations[0]);
  const double values[] = {5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, 0.1, 1.0 / 3.0,
                           123456789012345680.0, 9007199254740993.0, 1e21, 1e-7, -0.0};
  st.samples.clear();
  for (double v : values) {
    Sample smp;
    smp.p = Vec3(v, -v, v * 0.5);
    smp.radius = std::abs(v) > 0 ? std::abs(v) : 1.0;
    smp.pressure = 0.3;
    smp.n = Vec3(v, 1.0, -v);  // not unit: the writer normalises it as the reader would
    st.samples.push_back(smp);
  }
  const std::string t1 = serialize_session(s);
  CHECK(t1.find("1e+21") != std::string::npos);
  CHECK(t1.find("{\"p\": [0, 0, 0]") != std::string::npos);  // -0 is written as 0
  const Session b = parse_session(t1, "extreme", "");
  CHECK(serialize_session(b) == t1);
  const auto& read = std::get<Stroke>(b.frames[0].operations[0]).samples;
  for (std::size_t i = 0; i < read.size(); ++i) {
    INFO(i);
    CHECK(read[i].p == st.samples[i].p);
    CHECK(read[i].radius == st.samples[i].radius);
    CHECK(read[i].n.norm() == Approx(1.0));
  }
  // A direction of huge or tiny components reads back as a unit vector.
  std::string t2 = t1;
  const std::string big = "\"n\": [1.7976931348623157e+308, 1.7976931348623157e+308, 0]";
  t2.replace(t2.find("\"n\": ["), t2.find(']', t2.find("\"n\": [")) + 1 - t2.find("\"n\": ["), big);
  const Session c = parse_session(t2, "huge", "");
  CHECK(std::get<Stroke>(c.frames[0].operations[0]).samples[0].n.isApprox(Vec3(1, 1, 0).normalized()));
}

// ------------------------------------------------------------------ defaults

TEST_CASE("defaults are filled and the has_* flags record what the file omitted", "[session_io]") {
  const Session s = parse_session(kMinimal, "minimal", "");
  REQUIRE(s.frames.size() == 1);
  const Keyframe& f = s.frames[0];
  CHECK(f.start.kind == StartShape::Kind::Base);
  CHECK_FALSE(f.start.given);
  CHECK_FALSE(f.mesh.present());
  CHECK(f.start_mesh == default_base_mesh());
  const Stroke& st = std::get<Stroke>(f.operations[0]);
  CHECK(st.strength == 0.5);
  CHECK_FALSE(st.has_strength);
  CHECK(st.origin == StrokeOrigin::Manual);
  CHECK_FALSE(st.has_origin);
  const Sample& smp = st.samples[0];
  CHECK(smp.pressure == 1.0);
  CHECK_FALSE(smp.has_pressure);
  CHECK(smp.radius == 0.1);
  CHECK_FALSE(smp.has_radius);
  CHECK_FALSE(smp.has_normal);
  // The default base is a unit icosphere with a vertex at (0, 1, 0)... or close to it:
  // the normal at the vertex nearest p points up.
  CHECK(smp.n.norm() == Approx(1.0));
  CHECK(smp.n.y() > 0.99);
  // Writing keeps the omissions.
  const std::string t = serialize_session(s);
  CHECK(t.find("\"start\"") == std::string::npos);
  CHECK(t.find("\"strength\"") == std::string::npos);
  CHECK(t.find("{\"p\": [0, 1, 0]}") != std::string::npos);
}

TEST_CASE("without loading meshes, normals default to +Z and meshes stay null", "[session_io]") {
  const Session s = parse_session(kMinimal, "minimal", "", {false});
  const Stroke& st = std::get<Stroke>(s.frames[0].operations[0]);
  CHECK(st.samples[0].n == Vec3::UnitZ());
  CHECK_FALSE(s.frames[0].start_mesh);
  CHECK_FALSE(s.frames[0].current_mesh);
}

TEST_CASE("a default normal comes from the frame's start mesh: inline, copied or named", "[session_io]") {
  // A tetrahedron with a vertex at (0, 0, 1); the default base sphere would give +Y at (0, 1, 0).
  const std::string text = R"({
    "format": "autosculpt.session", "version": 1,
    "meshes": { "tet": { "positions": [0,0,0, 1,0,0, 0,1,0, 0,0,1], "triangles": [0,2,1, 0,1,3, 0,3,2, 1,2,3] } },
    "frames": [
      { "index": 0, "start": "tet", "operations": [
        { "type": "stroke", "id": 1, "brush": "clay", "mode": "surface", "radius": 0.1,
          "samples": [ { "p": [0, 0, 1.2] }, { "p": [1.1, 0, 0], "n": [2, 0, 0] } ] } ] },
      { "index": 2, "start": { "copy": 0 }, "operations": [
        { "type": "stroke", "id": 2, "brush": "clay", "mode": "surface", "radius": 0.1,
          "samples": [ { "p": [0, 0, 1.2] } ] } ] },
      { "index": 3, "operations": [
        { "type": "stroke", "id": 3, "brush": "clay", "mode": "surface", "radius": 0.1,
          "samples": [ { "p": [0, 1.2, 0] } ] } ] }
    ]
  })";
  const Session s = parse_session(text, "tet", "");
  const TriangleMesh& tet = *s.meshes.at("tet").mesh;
  REQUIRE(tet.normals.size() == 4);
  const auto& s0 = std::get<Stroke>(s.frames[0].operations[0]).samples;
  CHECK(s0[0].n.isApprox(tet.normals[3]));
  CHECK(s0[1].n == Vec3(1, 0, 0));  // given: normalised
  CHECK(s0[1].has_normal);
  const auto& s1 = std::get<Stroke>(s.frames[1].operations[0]).samples;
  CHECK(s1[0].n.isApprox(tet.normals[3]));  // the copy of frame 0 is the tetrahedron too
  const auto& s2 = std::get<Stroke>(s.frames[2].operations[0]).samples;
  CHECK(s2[0].n.y() > 0.99);  // default base sphere
  CHECK(s.frames[1].start.kind == StartShape::Kind::Copy);
  CHECK(s.frames[1].start.copy_of == 0);
  CHECK(s.frames[1].start_mesh == s.frames[0].current_mesh);
}

TEST_CASE("integers may be written as floats with an integral value", "[session_io]") {
  std::string t = kMinimal;
  t.replace(t.find("\"id\": 1"), 7, "\"id\": 1.0");
  t.replace(t.find("\"version\": 1"), 12, "\"version\": 1e0");
  const Session s = parse_session(t, "floats", "", {false});
  CHECK(std::get<Stroke>(s.frames[0].operations[0]).id == 1);
}

TEST_CASE("unknown fields are ignored", "[session_io]") {
  std::string t = kMinimal;
  t.replace(t.find("\"frames\""), 8, "\"x-tool\": {\"nested\": [1, {\"a\": null}]}, \"frames\"");
  t.replace(t.find("\"radius\": 0.1"), 13, "\"radius\": 0.1, \"color\": \"red\"");
  const Session s = parse_session(t, "unknown", "", {false});
  CHECK(std::get<Stroke>(s.frames[0].operations[0]).radius == 0.1);
}

TEST_CASE("an empty frames array is a valid session", "[session_io]") {
  const Session s = parse_session(R"({"format": "autosculpt.session", "version": 1, "frames": []})", "e", "");
  CHECK(s.frames.empty());
  CHECK(serialize_session(s) == "{\n  \"format\": \"autosculpt.session\",\n  \"version\": 1,\n  \"frames\": []\n}\n");
}

// ------------------------------------------------------------------ meshes by uri

TEST_CASE("the same mesh file is loaded once, however it is referenced", "[session_io]") {
  const std::string dir = scratch_dir("mesh_cache");
  fs::create_directories(dir + "/m");
  fs::copy_file(kData + "/sessions/spec_example/body.obj", dir + "/m/body.obj");
  const std::string text = R"({
    "format": "autosculpt.session", "version": 1,
    "meshes": { "body": { "uri": "m/body.obj" } },
    "base": { "uri": "./m/body.obj" },
    "frames": [
      { "index": 0, "mesh": "body", "operations": [] },
      { "index": 1, "start": { "uri": "m/../m/body.obj" }, "mesh": { "uri": "m//body.obj" }, "operations": [] }
    ]
  })";
  write_text(dir + "/s.autosculpt.json", text);
  const Session s = read_session(dir + "/s.autosculpt.json");
  const auto body = s.meshes.at("body").mesh;
  REQUIRE(body);
  CHECK(s.base.mesh == body);
  CHECK(s.frames[0].mesh.mesh == body);
  CHECK(s.frames[1].start.mesh.mesh == body);
  CHECK(s.frames[1].mesh.mesh == body);
  // The uris are written back as they were given.
  const std::string out = serialize_session(s);
  CHECK(out.find("\"./m/body.obj\"") != std::string::npos);
  CHECK(out.find("\"m/../m/body.obj\"") != std::string::npos);
}

TEST_CASE("a uri that leaves the session's folder through a symbolic link is rejected", "[session_io]") {
  const std::string dir = scratch_dir("symlink");
  fs::create_directories(dir + "/session");
  fs::copy_file(kData + "/sessions/spec_example/body.obj", dir + "/outside.obj");
  fs::create_symlink("../outside.obj", dir + "/session/link.obj");
  fs::create_directory_symlink("..", dir + "/session/up");
  write_text(dir + "/session/a.autosculpt.json",
             R"({"format": "autosculpt.session", "version": 1, "base": {"uri": "link.obj"}, "frames": []})");
  write_text(dir + "/session/b.autosculpt.json",
             R"({"format": "autosculpt.session", "version": 1, "base": {"uri": "up/outside.obj"}, "frames": []})");
  for (const char* name : {"a", "b"}) {
    INFO(name);
    try {
      read_session(dir + "/session/" + name + ".autosculpt.json");
      FAIL("read succeeded");
    } catch (const Error& e) {
      CHECK(e.path() == "base.uri");
      CHECK_THAT(e.message(), Catch::Contains("outside the session's folder"));
    }
  }
  // A link that stays inside is fine.
  fs::copy_file(kData + "/sessions/spec_example/body.obj", dir + "/session/real.obj");
  fs::create_symlink("real.obj", dir + "/session/inside.obj");
  write_text(dir + "/session/c.autosculpt.json",
             R"({"format": "autosculpt.session", "version": 1, "base": {"uri": "inside.obj"}, "frames": []})");
  CHECK(read_session(dir + "/session/c.autosculpt.json").base.mesh);
}

TEST_CASE("without loading meshes, missing files pass but malformed uris do not", "[session_io]") {
  const std::string ok = R"({"format": "autosculpt.session", "version": 1, "base": {"uri": "nowhere.ply"}, "frames": []})";
  const Session s = parse_session(ok, "x", "/nonexistent", {false});
  CHECK(s.base.kind == MeshRef::Kind::Uri);
  CHECK_FALSE(s.base.mesh);
  CHECK(serialize_session(s).find("\"base\": {\"uri\": \"nowhere.ply\"}") != std::string::npos);
  const Error e = parse_error(R"({"format": "autosculpt.session", "version": 1, "base": {"uri": "../x.obj"}, "frames": []})");
  CHECK(e.path() == "base.uri");
}

// ------------------------------------------------------------------ validation

TEST_CASE("the malformed-session manifest lists every file there, at least 30", "[session_io]") {
  const std::vector<ManifestEntry> cases = read_manifest();
  CHECK(cases.size() >= 30);
  std::set<std::string> listed;
  for (const ManifestEntry& c : cases) {
    CHECK(listed.insert(c.file).second);  // each file once
    CHECK(fs::exists(kMalformed + "/" + c.file));
  }
  for (const auto& e : fs::directory_iterator(kMalformed)) {
    const std::string name = e.path().filename().string();
    if (name.find(".autosculpt.json") != std::string::npos) CHECK(listed.count(name) == 1);
  }
}

// One run per validation rule: each file of the manifest breaks one rule.
TEST_CASE("a malformed session fails with the manifest's path and message", "[session_io]") {
  const ManifestEntry c = GENERATE(from_range(read_manifest()));
  const std::string path = kMalformed + "/" + c.file;
  INFO(c.file);
  try {
    read_session(path);
    FAIL("read succeeded");
  } catch (const Error& e) {
    INFO(e.what());
    CHECK(e.file() == path);
    CHECK(e.path() == c.path);
    CHECK_THAT(e.message(), Catch::Contains(c.message));
    // One line: the CLI prints what() as it is.
    CHECK(std::string(e.what()).find('\n') == std::string::npos);
  }
}

TEST_CASE("names that are not identifiers are quoted in paths", "[session_io]") {
  const Error e = parse_error(R"({"format": "autosculpt.session", "version": 1,
      "meshes": {"a.b": {"positions": [0, 0, 0], "triangles": [0, 0, 1]}}, "frames": []})");
  CHECK(e.path() == "meshes[\"a.b\"].triangles[2]");
}

TEST_CASE("nesting up to 64 levels is accepted and deeper is rejected before it is built", "[session_io]") {
  auto nested = [](int depth) {  // the top-level object is level 1
    return "{\"format\": \"autosculpt.session\", \"version\": 1, \"frames\": [], \"x\": " +
           std::string(static_cast<std::size_t>(depth - 1), '[') + std::string(static_cast<std::size_t>(depth - 1), ']') + "}";
  };
  CHECK_NOTHROW(parse_session(nested(64), "deep", "", {false}));
  const Error e = parse_error(nested(65));
  CHECK_THAT(e.message(), Catch::Contains("nested deeper than 64"));
  // A million levels neither crash nor take long.
  const Error huge = parse_error(std::string(1000000, '[') + std::string(1000000, ']'));
  CHECK_THAT(huge.message(), Catch::Contains("nested deeper than 64"));
}

TEST_CASE("an array of a million wrong elements fails at the first, without reserving for all", "[session_io]") {
  std::string zeros;
  zeros.reserve(2000000);
  for (int i = 0; i < 1000000; ++i) zeros += i ? ",0" : "0";
  for (const char* where : {"samples", "operations", "frames"}) {
    INFO(where);
    std::string t = kMinimal;
    const std::string key = std::string("\"") + where + "\": [";
    t.replace(t.find(key), key.size(), key + zeros + "], \"x\": [");
    const Error e = parse_error(t);
    CHECK_THAT(e.path(), Catch::EndsWith(std::string(where) + "[0]"));
    CHECK_THAT(e.message(), Catch::Contains("expected an object"));
  }
}

TEST_CASE("the fuzzer's seed corpus parses, except the files that show an error", "[session_io]") {
  const std::string dir = std::string(AUTOSCULPT_SOURCE_DIR) + "/fuzz/corpus/session_reader";
  int parsed = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    INFO(name);
    const std::string text = read_file_bytes(e.path().string());
    const bool bad = name == "nan.json" || name == "overflow.json" || name == "duplicate-id.json" ||
                     name == "utf16.json";
    if (bad) {
      CHECK_THROWS_AS(parse_session(text, name, "", {false}), Error);
      continue;
    }
    const Session s = parse_session(text, name, "", {false});
    const std::string t = serialize_session(s);
    CHECK(serialize_session(parse_session(t, name, "", {false})) == t);
    ++parsed;
  }
  CHECK(parsed >= 5);
}

TEST_CASE("the reader reports the first problem in the order of the spec's tables", "[session_io]") {
  // Both the format and a frame are wrong: the format comes first.
  const Error e = parse_error(R"({"frames": [7], "format": "other", "version": 1})");
  CHECK(e.path() == "format");
}

TEST_CASE("sessions_equal says where two sessions differ", "[session_io]") {
  const Session a = generated_session(11, 3, 6);
  Session b = a;
  std::string why;
  CHECK(sessions_equal(a, b, &why));
  std::get<Stroke>(b.frames[1].operations[0]).samples[0].p.x() += 1e-12;
  CHECK_FALSE(sessions_equal(a, b, &why));
  CHECK_THAT(why, Catch::StartsWith("frames[1].operations[0].samples[0].p"));
  b = a;
  b.frames[2].index += 1;
  CHECK_FALSE(sessions_equal(a, b, &why));
  CHECK_THAT(why, Catch::StartsWith("frames[2].index"));
  b = a;
  b.meshes.erase("blob");
  CHECK_FALSE(sessions_equal(a, b, &why));
  CHECK_THAT(why, Catch::StartsWith("meshes"));
  CHECK_FALSE(sessions_equal(a, b));  // why is optional
}

TEST_CASE("the writer refuses what the reader could not read back", "[session_io]") {
  Session s = generated_session(5, 1, 1);
  std::get<Stroke>(s.frames[0].operations[0]).radius = std::nan("");
  CHECK_THROWS_AS(serialize_session(s), Error);
  s = generated_session(5, 1, 1);
  s.base.text = "no such entry";
  CHECK_THROWS_AS(serialize_session(s), Error);
  const std::string dir = scratch_dir("refuse");
  CHECK_THROWS_AS(write_session(s, dir + "/x.autosculpt.json"), Error);
  CHECK_FALSE(fs::exists(dir + "/x.autosculpt.json"));  // nothing, not a partial file
}

TEST_CASE("read_session names the file when it cannot be read", "[session_io]") {
  try {
    read_session(kData + "/sessions/no-such-file.autosculpt.json");
    FAIL("read succeeded");
  } catch (const Error& e) {
    CHECK_THAT(e.file(), Catch::Contains("no-such-file"));
  }
}
