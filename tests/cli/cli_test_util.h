#pragma once
// Running the autosculpt binary from CLI tests: its exit code, standard output
// and standard error, through files in a scratch folder of this process (ctest
// runs test cases as parallel processes).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace cli_test {

struct Run {
  int code = -1;
  std::string out, err;
};

inline std::string scratch_dir() {
  const char* t = std::getenv("AUTOSCULPT_TMP");
  std::filesystem::path p = t ? std::filesystem::path(t) : std::filesystem::temp_directory_path() / "autosculpt-tests";
  p /= "cli-" + std::to_string(::getpid());
  std::filesystem::create_directories(p);
  return p.string();
}

inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// `s` quoted for the shell.
inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Runs `autosculpt ARGS` (ARGS already shell-quoted where needed), stdin from /dev/null.
inline Run run(const std::string& args) {
  static int counter = 0;  // one counter for every file of the test program
  const std::string base = scratch_dir() + "/run-" + std::to_string(++counter);
  const std::string cmd = std::string(AUTOSCULPT_CLI) + " " + args + " >" + base + ".out 2>" + base + ".err </dev/null";
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  return r;
}

inline int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace cli_test
