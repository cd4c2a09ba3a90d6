// The autosculpt tool's contract: exit codes, one-line errors, outputs.
#include <catch2/catch.hpp>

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

#include "autosculpt/io/hints_io.h"

namespace fs = std::filesystem;

namespace {

using namespace cli_test;  // run, Run, lines, quote, scratch_dir, slurp

const std::string kData = AUTOSCULPT_TEST_DATA_DIR;
const std::string kSpec = kData + "/sessions/spec_example/example.autosculpt.json";
const std::string kDemo = std::string(AUTOSCULPT_SOURCE_DIR) + "/examples/sessions/demo.autosculpt.json";

}  // namespace

TEST_CASE("every subcommand has --help and exits 0", "[cli]") {
  for (const char* cmd : {"--help", "info --help", "validate --help", "predict --help", "demo --help", "benchmark --help"}) {
    const Run r = run(cmd);
    INFO(cmd);
    CHECK(r.code == 0);
    CHECK(r.out.find("usage: autosculpt") != std::string::npos);
  }
}

TEST_CASE("usage errors exit 2 with one line on stderr", "[cli]") {
  for (const std::string& args : std::vector<std::string>{
           std::string(""), std::string("frobnicate"), "predict " + quote(kDemo), "predict " + quote(kDemo) + " --frame x",
        "predict " + quote(kDemo) + " --frame 4 --method nonsense", "predict " + quote(kDemo) + " --frame 4 --bogus",
        "predict --frame 4", "validate", "info a b"}) {
    const Run r = run(args);
    INFO(args << " -> " << r.err);
    CHECK(r.code == 2);
    if (!args.empty()) CHECK(lines(r.err) == 1);
    CHECK(r.out.empty());
  }
}

TEST_CASE("predict writes a hints file that reads back", "[cli]") {
  const std::string out = scratch_dir() + "/demo.hints.json";
  fs::remove(out);
  const Run r = run("predict " + quote(kDemo) + " --frame 4 --output " + quote(out));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.empty());
  const autosculpt::Hints h = autosculpt::read_hints(out);
  CHECK(h.frame == 4);
  CHECK(h.source_frame == 0);
  CHECK(h.method == "semi-causal");
  CHECK(!h.hints.empty());
  CHECK(!h.matches.empty());

  // Without --output the same hints go to standard output.
  const Run s = run("predict " + quote(kDemo) + " --frame=4");
  REQUIRE(s.code == 0);
  const autosculpt::Hints h2 = autosculpt::parse_hints(s.out, "stdout");
  CHECK(h2.hints.size() == h.hints.size());
}

TEST_CASE("predict --portable gives the same hints to rounding, the same ones every run", "[cli]") {
  const Run d = run("predict " + quote(kDemo) + " --frame 4");
  const Run p = run("predict " + quote(kDemo) + " --frame 4 --portable");
  const Run q = run("predict " + quote(kDemo) + " --frame 4 --portable");
  REQUIRE(d.code == 0);
  REQUIRE(p.code == 0);
  REQUIRE(q.code == 0);
  const autosculpt::Hints hd = autosculpt::parse_hints(d.out, "default"), hp = autosculpt::parse_hints(p.out, "portable"),
                          hq = autosculpt::parse_hints(q.out, "portable again");
  REQUIRE(hp.hints.size() == hd.hints.size());
  REQUIRE(hq.hints.size() == hp.hints.size());
  for (std::size_t i = 0; i < hp.hints.size(); ++i) {
    CHECK(hp.hints[i].source == hd.hints[i].source);
    REQUIRE(hp.hints[i].samples.size() == hd.hints[i].samples.size());
    for (std::size_t k = 0; k < hp.hints[i].samples.size(); ++k) {
      CHECK((hp.hints[i].samples[k].p - hd.hints[i].samples[k].p).norm() <= 1e-6);
      CHECK(hq.hints[i].samples[k].p == hp.hints[i].samples[k].p);
    }
  }
}

TEST_CASE("predict on bad input exits 2 and never touches the output file", "[cli]") {
  const std::string out = scratch_dir() + "/keep" + std::to_string(::getpid()) + ".hints.json";
  { std::ofstream(out) << "previous contents\n"; }
  const std::string broken = scratch_dir() + "/broken.autosculpt.json";
  { std::ofstream(broken) << "{ \"format\": \"autosculpt.session\", \"version\": 1, \"frames\": [ "; }
  for (const std::string& args : std::vector<std::string>{
           "predict " + quote(kDemo) + " --frame 3", "predict " + quote(kDemo) + " --frame 0",
        "predict " + quote(broken) + " --frame 1", "predict /nonexistent/x.autosculpt.json --frame 1",
        "predict " + quote(scratch_dir()) + " --frame 1"}) {
    const Run r = run(args + " --output " + quote(out));
    INFO(args << " -> " << r.err);
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    CHECK(slurp(out) == "previous contents\n");
  }
  // No temporary files are left behind.
  int leftovers = 0;
  for (const auto& e : fs::directory_iterator(scratch_dir()))
    leftovers += e.path().filename().string().find(".tmp-") != std::string::npos;
  CHECK(leftovers == 0);
}

TEST_CASE("validate accepts the spec's example and names the field of each malformed file", "[cli]") {
  const Run ok = run("validate " + quote(kSpec));
  INFO(ok.err);
  CHECK(ok.code == 0);
  CHECK(ok.out.find("valid") != std::string::npos);

  const std::string dir = kData + "/sessions/malformed";
  std::ifstream manifest(dir + "/expected.tsv");
  REQUIRE(manifest);
  std::string line;
  int cases = 0;
  while (std::getline(manifest, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string file, path, needle;
    std::getline(ls, file, '\t');
    std::getline(ls, path, '\t');
    std::getline(ls, needle, '\t');
    const Run r = run("validate " + quote(dir + "/" + file));
    INFO(file << " -> " << r.err);
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    if (!path.empty()) CHECK(r.err.find(path + ":") != std::string::npos);
    ++cases;
  }
  CHECK(cases >= 25);
}

TEST_CASE("validate reads real-world mesh files, and exits 2 with one line on broken ones", "[cli]") {
  // Every file of the mesh readers' manifest, as a session's base mesh.
  const std::string dir = scratch_dir() + "/real_meshes";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::filesystem::copy(kData + "/meshes/real", dir + "/real", std::filesystem::copy_options::recursive);
  std::ifstream manifest(kData + "/meshes/real/expected.tsv");
  REQUIRE(manifest);
  std::string line;
  int cases = 0;
  while (std::getline(manifest, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string file, verdict;
    std::getline(ls, file, '\t');
    std::getline(ls, verdict, '\t');
    const std::string session = dir + "/" + file + ".autosculpt.json";
    std::ofstream(session) << R"({"format": "autosculpt.session", "version": 1, "base": {"uri": "real/)" << file
                           << R"("}, "frames": []})";
    const Run r = run("validate " + quote(session));
    INFO(file << " -> " << r.err);
    if (verdict == "ok") {
      CHECK(r.code == 0);
    } else {
      CHECK(r.code == 2);
      CHECK(lines(r.err) == 1);
      CHECK(r.err.find("real/" + file + ":") != std::string::npos);
    }
    ++cases;
  }
  CHECK(cases >= 40);
}

TEST_CASE("info prints frames and stroke counts", "[cli]") {
  const Run r = run("info " + quote(kDemo));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("frames: 2") != std::string::npos);
  CHECK(r.out.find("clay=") != std::string::npos);
  CHECK(r.out.find("manual/autocomplete strokes:") != std::string::npos);
}

TEST_CASE("demo predicts the last frame", "[cli]") {
  const Run r = run("demo " + quote(kDemo));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("predicted frame 4 from frame 0") != std::string::npos);
}
