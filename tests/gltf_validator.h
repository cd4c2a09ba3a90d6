#pragma once
// The Khronos glTF-Validator check shared by the export and CLI tests: runs
// the npm package gltf-validator (installed by scripts/test.sh into
// <build>/node, or AUTOSCULPT_GLTF_VALIDATOR) on a .glb and requires no error.
// Include after <catch2/catch.hpp>.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <unistd.h>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace test_gltf {

/// Where the test set-up installed the npm package gltf-validator; empty if nowhere.
inline std::string validator_dir() {
  namespace fs = std::filesystem;
  std::vector<fs::path> c;
  if (const char* e = std::getenv("AUTOSCULPT_GLTF_VALIDATOR")) c.push_back(e);
  if (const char* t = std::getenv("AUTOSCULPT_TMP")) c.push_back(fs::path(t) / ".." / ".." / "node" / "node_modules" / "gltf-validator");
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) c.push_back(exe.parent_path() / ".." / "node" / "node_modules" / "gltf-validator");
  for (const fs::path& p : c)
    if (fs::exists(p / "package.json", ec)) return fs::canonical(p, ec).string();
  return {};
}

/// Validates `glb` (a file path) with the Khronos validator; `work_dir` takes
/// the script and its report. Skips with a warning when node is missing.
inline void validate_with_khronos(const std::string& glb, const std::string& work_dir) {
  auto q = [](const std::string& s) {
    std::string o = "'";
    for (char ch : s) o += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return o + "'";
  };
  if (std::system("node --version >/dev/null 2>&1") != 0) {
    WARN("SKIPPED: node is not installed, the glTF-Validator check of " << glb << " did not run");
    return;
  }
  const std::string dir = validator_dir();
  INFO("install it with: npm install --prefix <build>/node gltf-validator@2.0.0-dev.3.10 "
       "(or set AUTOSCULPT_GLTF_VALIDATOR to the package folder)");
  REQUIRE_FALSE(dir.empty());
  // Named after the file and the process: tests running in parallel share work_dir.
  const std::string stem = work_dir + "/" + std::filesystem::path(glb).filename().string() + "." + std::to_string(::getpid());
  const std::string script = stem + ".validate.js";
  std::ofstream(script) << R"(
const fs = require('fs');
const v = require(process.argv[2]);
v.validateBytes(new Uint8Array(fs.readFileSync(process.argv[3])), {maxIssues: 200})
  .then(r => { console.log(JSON.stringify(r.issues)); process.exit(r.issues.numErrors === 0 ? 0 : 1); })
  .catch(e => { console.log('validator failed: ' + e); process.exit(2); });
)";
  const std::string out_file = stem + ".validate.out";
  const int st = std::system(("node " + q(script) + " " + q(dir) + " " + q(glb) + " >" + q(out_file) + " 2>&1").c_str());
  std::ifstream in(out_file);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string out = ss.str();
  INFO("validator report: " << out);
  REQUIRE(WIFEXITED(st));
  REQUIRE(WEXITSTATUS(st) == 0);
  CHECK(nlohmann::json::parse(out)["numErrors"] == 0);
}

}  // namespace test_gltf
