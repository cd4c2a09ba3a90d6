#pragma once
#include <string>

namespace autosculpt {

/// Reads a whole file; throws Error naming `path` when it cannot.
std::string read_file_bytes(const std::string& path);

/// Writes `bytes` to `path` through a temporary file in the same folder that is
/// flushed and renamed over `path`, so readers see the old file or the whole new
/// one, never a partial file. Throws Error naming `path` when it cannot.
void write_file_atomically(const std::string& path, const std::string& bytes);

/// The two halves of write_file_atomically, for a writer that must do
/// something between them (the editor appends a journal checkpoint before
/// the session file is replaced): write_temporary writes and fsyncs `bytes`
/// to a new temporary file next to `path` and returns its name;
/// commit_temporary renames it over `path` (or removes it when it cannot).
/// Both throw Error naming `path`; `path` is untouched until the rename.
std::string write_temporary(const std::string& path, const std::string& bytes);
void commit_temporary(const std::string& temporary, const std::string& path);

}  // namespace autosculpt
