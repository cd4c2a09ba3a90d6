// libFuzzer harness for the editing layer's journal reader (autosculpt/editing/journal.h).
//
// Every input must either be rejected with autosculpt::Error or read; a read
// journal's records must encode and decode back to the same encoding, and the
// good part of a journal with bad lines (what repair_journal keeps) must read
// again with the same records and no bad line. Anything else (a crash, a
// sanitizer report, another exception type, a mismatch) is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "autosculpt/core/error.h"
#include "autosculpt/editing/journal.h"

namespace {
[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_journal_reader: %s\n%s\n", what, detail.c_str());
  std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace autosculpt;
  using namespace autosculpt::editing;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  JournalContents c;
  try {
    c = parse_journal(bytes, "fuzz");
  } catch (const Error&) {
    return 0;
  }
  for (const JournalRecord& r : c.records) {
    const std::string e = encode_record(r);
    std::string again;
    try {
      again = encode_record(decode_record(e));
    } catch (const Error& err) {
      finding("an accepted record does not decode after encoding", std::string(err.what()) + "\n" + e);
    }
    if (again != e) finding("encode -> decode -> encode changed a record", e + "\n" + again);
  }
  if (c.dropped_bytes > bytes.size()) finding("dropped more bytes than there are", std::to_string(c.dropped_bytes));
  if (c.bad_lines > 0) {
    const std::string good = bytes.substr(0, bytes.size() - c.dropped_bytes);
    JournalContents g;
    try {
      g = parse_journal(good, "fuzz-good-part");
    } catch (const Error& err) {
      finding("the good part of a journal does not read", err.what());
    }
    if (g.bad_lines != 0 || g.records.size() != c.records.size())
      finding("the good part of a journal reads differently", g.problem);
  }
  return 0;
}
