#pragma once
// Writing a session the CLI changed (propagate, clone) next to a file of the
// user's choosing.
#include <string>

#include "autosculpt/core/session.h"

namespace cli {

/// Mesh uris resolve against the session file's folder, and the format
/// forbids a uri that leaves it: when `output` is in another folder than
/// `input`, every uri mesh (named, base, start, frame mesh) is written inline
/// instead, so the new file reads back with the same shapes. Returns how many
/// references were inlined.
std::size_t relocate_mesh_references(autosculpt::Session& session, const std::string& input,
                                     const std::string& output);

/// Parses "1,4,7" into integers; throws UsageError naming `what` when empty or malformed.
std::vector<long long> parse_int_list(const std::string& s, const std::string& what);

}  // namespace cli
