#pragma once
// The registry of autosculpt subcommands. A command lives in its own file,
// src/cli/cmd_<name>.cpp, and registers itself with a static Registrar:
//
//   static const cli::Registrar reg("interpolate", "SESSION --between A B ...",
//                                   "in-between shapes of two keyframes", run);
//
// main() dispatches on the name and lists every registered command in --help.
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

/// Reads a session and gives every frame its real shape: frames whose file
/// gave no `mesh` are replayed with the sculpting engine. Errors name `path`.
autosculpt::Session load_session(const std::string& path);

/// Prints "autosculpt <command>: <what> i/n" on stderr, overwriting itself
/// on a terminal, a line per call otherwise; silent when quiet.
void progress(const std::string& command, const std::string& what, std::size_t i, std::size_t n,
              bool quiet = false);

}  // namespace cli
