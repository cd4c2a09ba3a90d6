// autosculpt benchmark: latency and autocompleted share on a session's own frames.
#include <catch2/catch.hpp>

#include "cli_test_util.h"

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "autosculpt/io/session_io.h"
#include "autosculpt/similarity/synthetic.h"

namespace fs = std::filesystem;
using namespace cli_test;
using namespace autosculpt;

namespace {

// F(0): the synthetic creature on its body; F(1): every stroke re-brushed in
// F(0)'s order after a rigid motion, on the moved body (an explicit start).
std::string rigid_session() {
  const std::string path = scratch_dir() + "/rigid.autosculpt.json";
  if (fs::exists(path)) return path;
  synthetic::CreatureOptions co;
  synthetic::FramePairOptions fo;
  fo.motion = synthetic::Motion::Rigid;
  fo.brushed_fraction = 1.0;
  fo.shuffle = false;
  const synthetic::FramePair pair = synthetic::make_frame_pair(co, fo);
  const auto body = std::make_shared<const TriangleMesh>(synthetic::make_body_mesh(24, 24));
  TriangleMesh moved_body = *body;
  for (Vec3& p : moved_body.positions) p = synthetic::move_point(fo.motion, fo.amount, p);
  moved_body.compute_vertex_normals();
  Session s;
  Keyframe a = pair.source, b = pair.current;
  a.index = 0;
  a.start.kind = StartShape::Kind::Mesh;
  a.start.mesh.kind = MeshRef::Kind::Inline;
  a.start.mesh.mesh = body;
  b.index = 1;
  b.start.kind = StartShape::Kind::Mesh;
  b.start.mesh.kind = MeshRef::Kind::Inline;
  b.start.mesh.mesh = std::make_shared<const TriangleMesh>(std::move(moved_body));
  s.frames = {a, b};
  s.reindex();
  write_session(s, path);
  return path;
}

}  // namespace

TEST_CASE("benchmark: a rigid re-brush is mostly autocompleted, the identity baseline is not", "[cli][benchmark]") {
  const std::string session = rigid_session();
  const std::string js = scratch_dir() + "/bench.json", ji = scratch_dir() + "/bench_identity.json";
  const Run r = run("benchmark " + quote(session) + " --runs 2 --json " + quote(js));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("| 1 | 0 |") != std::string::npos);  // one row: frame 1 from frame 0
  const nlohmann::json j = nlohmann::json::parse(slurp(js));
  REQUIRE(j["frames"].size() == 1);
  const nlohmann::json& f = j["frames"][0];
  const int strokes = f["strokes"];
  const int done = f["autocompleted"];
  REQUIRE(strokes > 10);
  // One update before each stroke and one after the last: the first is timed apart.
  CHECK(f["updates"].get<int>() == strokes);
  CHECK(f["cold_ms"]["runs"].size() == 2);
  CHECK(f["update_ms"]["p50"].get<double>() <= f["update_ms"]["p95"].get<double>());
  CHECK(f["update_ms"]["p50"].get<double>() > 0);
  // A stroke's hint is right once the motion is pinned by the first ones.
  CHECK(done >= strokes / 2);
  CHECK(f["hinted_again"].get<int>() <= strokes / 10);
  CHECK(j["total"]["autocompleted"].get<int>() == done);
  CHECK(j["total"]["strokes"].get<int>() == strokes);

  // The identity method copies F(0)'s strokes where they were: the motion moved them all.
  const Run ri = run("benchmark " + quote(session) + " --runs 1 --method identity --json " + quote(ji));
  INFO(ri.err);
  REQUIRE(ri.code == 0);
  const nlohmann::json k = nlohmann::json::parse(slurp(ji));
  CHECK(k["frames"][0]["autocompleted"].get<int>() < done / 4);
}

TEST_CASE("benchmark: bad arguments exit 2 with one line and write nothing", "[cli][benchmark]") {
  const std::string session = rigid_session();
  const std::string out = scratch_dir() + "/never.json";
  fs::remove(out);
  for (const std::string& args :
       {std::string("--runs 0"), std::string("--runs 1001"), std::string("--tolerance 0"), std::string("--tolerance nan"),
        std::string("--frame 0"), std::string("--frame 7"), std::string("--method nonsense"), std::string("--bogus")}) {
    const Run r = run("benchmark " + quote(session) + " " + args + " --json " + quote(out));
    INFO(args << " -> " << r.err);
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    CHECK(!fs::exists(out));
  }
  // One frame only: nothing to predict from.
  Session one = read_session(session);
  one.frames.resize(1);
  const std::string single = scratch_dir() + "/single.autosculpt.json";
  write_session(one, single);
  const Run r = run("benchmark " + quote(single));
  CHECK(r.code == 2);
  CHECK(r.err.find("two frames") != std::string::npos);
  // A missing file names it.
  const Run m = run("benchmark " + quote(scratch_dir() + "/missing.autosculpt.json"));
  CHECK(m.code == 2);
  CHECK(m.err.find("missing.autosculpt.json") != std::string::npos);
}
