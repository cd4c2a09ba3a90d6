// libFuzzer harness for the keyframe mesh cache reader (src/io/mesh_cache_file.cpp).
//
// Every input must either be rejected with autosculpt::Error or decode; a
// decoded file must encode back to exactly the same bytes (the format has one
// encoding per mesh), and its mesh must pass TriangleMesh::check(). Anything
// else (a crash, a sanitizer report, another exception type, a huge
// allocation from a corrupted count, a mismatch) is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "autosculpt/core/error.h"
#include "autosculpt/io/mesh_cache_file.h"

namespace {
[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_cache_reader: %s\n%s\n", what, detail.c_str());
  std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace autosculpt;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  MeshCacheEntry e;
  try {
    e = decode_mesh_cache(bytes, "fuzz");
  } catch (const Error&) {
    return 0;
  }
  const std::string problem = e.mesh.check();
  if (!problem.empty()) finding("an accepted mesh is not usable", problem);
  if (encode_mesh_cache(e) != bytes) finding("decode -> encode is not byte-identical", std::to_string(size));
  return 0;
}
