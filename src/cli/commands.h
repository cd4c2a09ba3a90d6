#pragma once
// The registry of autosculpt subcommands. A command lives in its own file,
// src/cli/cmd_<name>.cpp, and registers itself with a static Registrar:
//
//   static const cli::Registrar reg("interpolate", "SESSION --between A B ...",
//                                   "in-between shapes of two keyframes", run);
//
// main() dispatches on the name and lists every registered command in --help.
#include <functional>
#include <string>
#include <vector>

#include "autosculpt/core/session.h"

namespace cli {

using CommandFn = int (*)(const std::vector<std::string>& argv);

struct Command {
  std::string name, synopsis, summary;
  CommandFn run;
};

/// Every registered command, in name order.
const std::vector<Command>& commands();

struct Registrar {
  Registrar(std::string name, std::string synopsis, std::string summary, CommandFn run);
};

/// What load_session() did with the keyframe mesh cache (SESSION.cache/).
struct LoadInfo {
  std::vector<bool> from_cache;  ///< per frame position: its mesh came from a valid cache file
  int replayed = 0;
};

/// Reads a session and gives its frames their real shape: a frame whose file
/// gave no `mesh` takes its mesh from the cache (sculpt/frame_cache.h) when a
/// valid one is there, and is replayed with the sculpting engine otherwise;
/// when frames were replayed although a cache exists, pending_note() says
/// which and why. With `which`, only the frame positions it returns for the
/// session as read (and what they need) are loaded; the others keep null
/// meshes. Errors name `path`.
using FrameSelector = std::function<std::vector<int>(const autosculpt::Session&)>;
autosculpt::Session load_session(const std::string& path, LoadInfo* info = nullptr,
                                 const FrameSelector& which = {});

/// What load_session() has to say about the cache (which frames were
/// replayed and why), printed by main() on stderr when the command succeeds:
/// a failing command prints only its one error line, as the format's command
/// line contract asks.
std::string& pending_note();

/// Writes the mesh cache of a loaded session (the frames not taken from it);
/// a failure (read-only folder, full disk) is one warning on stderr, never an
/// error: the cache is only an optimisation. Returns the files written.
int save_mesh_cache(const autosculpt::Session& session, const std::string& path, const LoadInfo& info,
                    bool quiet = false);

/// Prints "autosculpt <command>: <what> i/n" on stderr, overwriting itself
/// on a terminal, a line per call otherwise; silent when quiet.
void progress(const std::string& command, const std::string& what, std::size_t i, std::size_t n,
              bool quiet = false);

}  // namespace cli
