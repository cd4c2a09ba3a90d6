// The mesh cache from the command line: `autosculpt cache`, `replay` writing
// it, `info` and `predict` reading it with the same output as a replay, and a
// damaged or unwritable cache never changing a command's result.
#include <catch2/catch.hpp>

#include "cli_test_util.h"

#include <filesystem>
#include <fstream>
#include <string>

#include "autosculpt/io/atomic_file.h"

namespace fs = std::filesystem;
using cli_test::lines;
using cli_test::quote;
using cli_test::run;
using cli_test::Run;
using cli_test::scratch_dir;

namespace {
const std::string kDemo = std::string(AUTOSCULPT_SOURCE_DIR) + "/examples/sessions/demo.autosculpt.json";

// A copy of the demo session in a folder of its own (the cache goes next to it).
std::string demo_copy(const std::string& name) {
  const fs::path dir = fs::path(scratch_dir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path p = dir / "demo.autosculpt.json";
  fs::copy_file(kDemo, p);
  return p.string();
}

}  // namespace

TEST_CASE("cache: info and predict print the same with and without the cache", "[cli][cache]") {
  const std::string s = demo_copy("same");
  const Run plain = run("info " + quote(s));
  REQUIRE(plain.code == 0);
  CHECK(plain.err.empty());  // no cache folder: nothing to say
  const Run hints = run("predict " + quote(s) + " --frame 4");
  REQUIRE(hints.code == 0);

  const Run c = run("cache " + quote(s));
  INFO(c.err);
  REQUIRE(c.code == 0);
  CHECK(c.out.find("frames written") != std::string::npos);
  CHECK(fs::is_directory(s + ".cache"));
  const Run again = run("cache " + quote(s));
  CHECK(again.out.find(" 0 frames written") != std::string::npos);
  CHECK(again.out.find("0 replayed") != std::string::npos);

  const Run cached = run("info " + quote(s));
  REQUIRE(cached.code == 0);
  CHECK(cached.err.empty());
  CHECK(cached.out == plain.out);
  const Run cached_hints = run("predict " + quote(s) + " --frame 4");
  REQUIRE(cached_hints.code == 0);
  CHECK(cached_hints.err.empty());
  // elapsed_ms differs run to run; everything before "stats" must not.
  CHECK(cached_hints.out.substr(0, cached_hints.out.find("\"stats\"")) ==
        hints.out.substr(0, hints.out.find("\"stats\"")));

  // A corrupted cache file: same output, one line on stderr saying why.
  for (const auto& e : fs::directory_iterator(s + ".cache")) {
    std::string b = autosculpt::read_file_bytes(e.path().string());
    b[b.size() / 2] ^= 0x40;
    autosculpt::write_file_atomically(e.path().string(), b);
  }
  const Run damaged = run("info " + quote(s));
  REQUIRE(damaged.code == 0);
  CHECK(damaged.out == plain.out);
  CHECK(lines(damaged.err) == 1);
  CHECK(damaged.err.find("integrity checksum mismatch") != std::string::npos);

  // A command that fails prints its one error line only, not the cache's note.
  const Run failed = run("predict " + quote(s) + " --frame 4 --method nonsense");
  CHECK(failed.code == 2);
  CHECK(lines(failed.err) == 1);
  const Run failed2 = run("interpolate " + quote(s) + " --between 0 9 --count 1 -o " +
                          quote(fs::path(s).parent_path().string() + "/x.glb"));
  CHECK(failed2.code == 2);
  CHECK(lines(failed2.err) == 1);

  const Run cleared = run("cache " + quote(s) + " --clear");
  CHECK(cleared.code == 0);
  CHECK(!fs::exists(s + ".cache"));
  CHECK(run("info " + quote(s)).out == plain.out);
}

TEST_CASE("cache: replay writes it, and a folder it cannot write is a warning, not a failure", "[cli][cache]") {
  const std::string s = demo_copy("replay");
  const std::string glb = fs::path(s).parent_path().string() + "/out.glb";
  const Run r = run("replay " + quote(s) + " -o " + quote(glb));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(fs::is_directory(s + ".cache"));
  CHECK(!fs::is_empty(s + ".cache"));

  const std::string t = demo_copy("blocked");
  { std::ofstream(t + ".cache") << "a file where the folder would go"; }
  const std::string before = autosculpt::read_file_bytes(t);
  const Run w = run("replay " + quote(t) + " -o " + quote(glb));
  CHECK(w.code == 0);
  CHECK(lines(w.err) == 1);
  CHECK(w.err.find("the mesh cache was not written") != std::string::npos);
  CHECK(autosculpt::read_file_bytes(t) == before);
  // `cache` itself fails with exit 2 and one line.
  const Run c = run("cache " + quote(t));
  CHECK(c.code == 2);
  CHECK(lines(c.err) >= 1);
  CHECK(run("cache --help").code == 0);
}
