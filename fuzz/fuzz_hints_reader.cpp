// libFuzzer harness for the hints reader (src/io/hints_io.cpp).
//
// Every input must either be rejected with autosculpt::Error or parse; a
// parsed hints file must serialise, the serialisation must parse again and
// serialise to exactly the same bytes. Anything else (a crash, a sanitizer
// report, another exception type, a mismatch) is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "autosculpt/core/error.h"
#include "autosculpt/io/hints_io.h"

namespace {
[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_hints_reader: %s\n%s\n", what, detail.c_str());
  std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace autosculpt;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Hints a;
  try {
    a = parse_hints(text, "fuzz");
  } catch (const Error&) {
    return 0;
  }
  const std::string first = serialize_hints(a);
  Hints b;
  try {
    b = parse_hints(first, "fuzz-reserialised");
  } catch (const Error& e) {
    finding("the serialisation of an accepted hints file does not parse", std::string(e.what()) + "\n" + first);
  }
  if (serialize_hints(b) != first) finding("write -> read -> write is not byte-identical", first);
  return 0;
}
