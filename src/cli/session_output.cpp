#include "cli/session_output.h"

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "cli/args.h"

namespace cli {

namespace fs = std::filesystem;

namespace {
fs::path folder_of(const std::string& file) {
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(file), ec).parent_path();
  const fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p : c;
}

std::size_t inline_ref(autosculpt::MeshRef& r) {
  if (r.kind != autosculpt::MeshRef::Kind::Uri || !r.mesh) return 0;
  r.kind = autosculpt::MeshRef::Kind::Inline;
  r.text.clear();
  return 1;
}
}  // namespace

std::size_t relocate_mesh_references(autosculpt::Session& session, const std::string& input,
                                     const std::string& output) {
  if (folder_of(input) == folder_of(output)) return 0;
  std::size_t n = 0;
  for (auto& [name, ref] : session.meshes) n += inline_ref(ref);
  n += inline_ref(session.base);
  for (autosculpt::Keyframe& f : session.frames) {
    n += inline_ref(f.start.mesh);
    n += inline_ref(f.mesh);
  }
  return n;
}

std::vector<long long> parse_int_list(const std::string& s, const std::string& what) {
  std::vector<long long> out;
  std::size_t at = 0;
  while (at <= s.size()) {
    const std::size_t comma = s.find(',', at);
    const std::string item = s.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    if (item.empty()) throw UsageError(what + ": '" + s + "' is not a comma-separated list of integers");
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(item.c_str(), &end, 10);
    if (end != item.c_str() + item.size() || errno == ERANGE)
      throw UsageError(what + ": '" + item + "' is not an integer");
    out.push_back(v);
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  if (out.empty()) throw UsageError(what + ": needs at least one value");
  return out;
}

}  // namespace cli
