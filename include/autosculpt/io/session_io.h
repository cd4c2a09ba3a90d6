#pragma once
// Reading and writing session files (*.autosculpt.json) exactly as
// autosculpt/session-format.md (installed beside these headers; docs/ in the source tree) says.
//
// A read validates every field and every rule of the spec (types, ranges,
// finite numbers, unique ids, strictly increasing frame indices, resolvable
// mesh references, `copy` of an earlier frame only, `uri` never leaving the
// session's folder, no URLs). The first problem found is thrown as
// autosculpt::Error with file() the session path, path() the JSON path of the
// bad field (e.g. "frames[2].operations[5].samples[0].p") and message() what
// is wrong. Unknown fields are ignored (the project may add fields).
//
// After a successful read the session has meshes resolved
// (Session::resolve_meshes()), samples reindexed, and defaults filled: sample
// pressure 1, radius the stroke's, normal the normal of the frame's start mesh
// at the nearest vertex; the has_* flags record what the file gave, and the
// writer writes exactly that, so load -> save -> load gives an equal session and
// save -> load -> save is byte-identical.
//
// Where the spec leaves room, the reader decides:
// - Malformed JSON is reported with path "line L, column C" and nlohmann's
//   reason; a NaN or Infinity literal, or a number that overflows (1e999), with
//   the JSON path of the value ("...samples[0].p[1]").
// - A key given twice in one object is an error (the file would be ambiguous).
// - Nesting deeper than 64 levels is rejected while parsing.
// - Integers are JSON integers or floats with an exactly integral value (2.0).
// - `start: "base"` always means the base shape, even if `meshes` has an entry
//   named "base"; any other string names an entry of `meshes`.
// - A uri is a plain relative path with '/' separators (not percent-decoded);
//   a ':' before its first '/' reads as a URL scheme and is rejected; '..' is
//   allowed while it stays inside the folder; the extension must be one the
//   mesh readers know. With load_meshes the resolved file (symbolic links
//   followed) must lie inside the session's folder.
// - An inline mesh needs at least one vertex and one triangle.
// - Default normals come from the frame's start mesh (before any of the
//   frame's manipulations), at the vertex nearest the sample.
// - Directions (sample `n`, rotate `axis`) are normalised; a vector already of
//   unit length to within rounding keeps its bits.
// - The problems are checked in the order of the spec's tables (format,
//   version, meshes, base, frames; within a frame index, start, mesh,
//   operations), so "the first problem" is that order's first, not the file's.
// The writer writes -0 as 0 and throws Error (naming the JSON path) for what the
// reader would reject: a non-finite number, a zero direction, a name that is not
// an entry of `meshes`, an inline mesh without geometry.
#include <string>

#include "autosculpt/core/session.h"

namespace autosculpt {

struct SessionReadOptions {
  /// Load the mesh files and inline meshes (false: only check the references
  /// are well-formed; Keyframe meshes stay null; normals default to +Z).
  bool load_meshes = true;
};

/// Reads a session file. Relative mesh uris resolve against its folder.
Session read_session(const std::string& path, const SessionReadOptions& options = {});

/// Parses session JSON text. `name` is used as the file in error messages;
/// `base_dir` is the folder mesh uris resolve against.
Session parse_session(const std::string& json_text, const std::string& name,
                      const std::string& base_dir, const SessionReadOptions& options = {});

/// The JSON text write_session writes: two-space indented, keys in a fixed
/// order, numbers in shortest round-trip form, a trailing newline.
std::string serialize_session(const Session& session);

/// Writes `session` to `path` atomically (temporary file + rename).
/// Meshes are written as references, as they were read (uri, inline, named);
/// a MeshRef of kind Uri is not rewritten, only referenced.
void write_session(const Session& session, const std::string& path);

/// Structural equality of two sessions as files see them (every field the
/// format holds, mesh references by kind and text, inline meshes by content).
bool sessions_equal(const Session& a, const Session& b, std::string* why = nullptr);

}  // namespace autosculpt
