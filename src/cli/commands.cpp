#include "cli/commands.h"

#include <algorithm>
#include <cstdio>
#include <unistd.h>

#include "autosculpt/core/error.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/sculpt/replay.h"

namespace cli {

namespace {
std::vector<Command>& registry() {
  static std::vector<Command> r;
  return r;
}
}  // namespace

const std::vector<Command>& commands() { return registry(); }

Registrar::Registrar(std::string name, std::string synopsis, std::string summary, CommandFn run) {
  auto& r = registry();
  Command c{std::move(name), std::move(synopsis), std::move(summary), run};
  auto at = std::lower_bound(r.begin(), r.end(), c, [](const Command& a, const Command& b) { return a.name < b.name; });
  r.insert(at, std::move(c));
}

autosculpt::Session load_session(const std::string& path) {
  autosculpt::Session s = autosculpt::read_session(path);
  try {
    autosculpt::replay_session(s);
  } catch (const autosculpt::Error& e) {
    if (!e.file().empty()) throw;
    throw autosculpt::Error(path, e.path(), e.message());
  }
  return s;
}

void progress(const std::string& command, const std::string& what, std::size_t i, std::size_t n, bool quiet) {
  if (quiet) return;
  static const bool tty = isatty(fileno(stderr));
  if (tty) {
    std::fprintf(stderr, "\rautosculpt %s: %s %zu/%zu", command.c_str(), what.c_str(), i, n);
    if (i >= n) std::fputc('\n', stderr);
  } else {
    std::fprintf(stderr, "autosculpt %s: %s %zu/%zu\n", command.c_str(), what.c_str(), i, n);
  }
  std::fflush(stderr);
}

}  // namespace cli
