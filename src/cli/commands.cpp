#include "cli/commands.h"

#include <algorithm>
#include <cstdio>
#include <unistd.h>

#include "autosculpt/core/error.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/sculpt/frame_cache.h"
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

autosculpt::Session load_session(const std::string& path, LoadInfo* info, const FrameSelector& which) {
  autosculpt::Session s = autosculpt::read_session(path);
  autosculpt::FrameLoader loader(s, path);
  try {
    if (which) {
      for (int pos : which(s)) loader.load(pos);
    } else {
      loader.load_all();
    }
  } catch (const autosculpt::Error& e) {
    if (!e.file().empty()) throw;
    throw autosculpt::Error(path, e.path(), e.message());
  }
  const std::string said = loader.report().summary(path);
  if (!said.empty()) pending_note() = said;
  if (info) {
    info->from_cache.assign(s.frames.size(), false);
    for (std::size_t i = 0; i < s.frames.size(); ++i) info->from_cache[i] = loader.from_cache(static_cast<int>(i));
    info->replayed = loader.report().replayed;
  }
  return s;
}

std::string& pending_note() {
  static std::string note;
  return note;
}

int save_mesh_cache(const autosculpt::Session& session, const std::string& path, const LoadInfo& info, bool quiet) {
  try {
    return autosculpt::write_frame_cache(session, path, {}, info.from_cache).written;
  } catch (const autosculpt::Error& e) {
    if (!quiet) std::fprintf(stderr, "autosculpt: the mesh cache was not written (%s); the session is unchanged\n", e.what());
    return 0;
  }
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
