#pragma once
// Reading and writing hints files (*.hints.json): autosculpt/session-format.md (installed beside these headers; docs/ in the source tree).
#include <string>

#include "autosculpt/core/hints.h"

namespace autosculpt {

/// JSON text of a hints file (format "autosculpt.hints", version 1). Every
/// sample is written with p, n, pressure and radius.
std::string serialize_hints(const Hints& hints);

/// Writes atomically (temporary file + rename). Throws Error on failure.
void write_hints(const Hints& hints, const std::string& path);

/// Reads and validates a hints file; errors name the JSON path like sessions.
Hints read_hints(const std::string& path);
Hints parse_hints(const std::string& json_text, const std::string& name);

}  // namespace autosculpt
