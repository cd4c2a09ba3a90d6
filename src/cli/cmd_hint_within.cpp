// autosculpt hint-within: the brush hint within a frame, headless.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "autosculpt/autocomplete/within_frame_hint.h"
#include "autosculpt/core/error.h"
#include "autosculpt/io/hints_io.h"
#include "cli/args.h"
#include "cli/commands.h"

using namespace autosculpt;

namespace {

constexpr const char* kUsage =
    "usage: autosculpt hint-within SESSION --frame K [--count N] [--output FILE]\n"
    "Brush hint within a frame (spatial repetition): when the latest strokes of\n"
    "frame K repeat a pattern (a row of bumps, ribs, scales), predicts the next\n"
    "ones, with the pattern's spacing and orientation on the surface, and writes\n"
    "a hints file (the spec's format; standard output without --output) with\n"
    "method \"within-frame\", source_frame = frame = K, and as each hint's source\n"
    "the stroke whose shape it repeats. No pattern: a hints file with no hints.\n"
    "  --frame K        the frame (a timeline index; required)\n"
    "  --count N        how many next strokes (1 to 32, default 1); hints that would\n"
    "                   repeat a source already used are left out (the format wants\n"
    "                   one hint per source)\n"
    "  --output FILE    write the hints here (atomically)\n"
    "Exit status: 0 success, 2 bad input or usage (one line on stderr), 1 internal error.\n";

int run(const std::vector<std::string>& argv) {
  cli::Args a(argv, "hint-within", kUsage);
  if (a.help()) return 0;
  const std::string frame_s = a.value("--frame", /*required=*/true);
  const std::string count_s = a.value("--count");
  const std::string output = a.value("--output");
  a.expect_positionals(1, "SESSION");
  a.finish();
  const int frame = cli::parse_int(frame_s, "--frame");
  WithinFrameHintOptions opt;
  if (!count_s.empty()) {
    opt.count = cli::parse_int(count_s, "--count");
    if (opt.count < 1 || opt.count > 32) throw cli::UsageError("--count: must be in [1, 32]");
  }
  const Session s = cli::load_session(a.positional(0));
  const int pos = s.find_frame(frame);
  if (pos < 0) throw cli::UsageError("--frame: frame " + std::to_string(frame) + " is not in the session");
  const auto t0 = std::chrono::steady_clock::now();
  const Suggestion sg = hint_within_frame(s, pos, opt);
  Hints h;
  h.frame = frame;
  h.source_frame = frame;
  h.method = "within-frame";
  h.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  for (const SuggestedStroke& ss : sg.strokes) {
    if (ss.provenance.source_strokes.empty()) continue;
    const StrokeId src = ss.provenance.source_strokes[0];
    bool used = false;
    for (const StrokeHint& o : h.hints) used = used || o.source == src;
    if (used) continue;
    StrokeHint hint;
    hint.source = src;
    hint.brush = ss.stroke.brush;
    hint.mode = ss.stroke.mode;
    hint.radius = ss.stroke.radius;
    hint.strength = ss.stroke.strength;
    hint.confidence = ss.confidence;
    hint.samples = ss.stroke.samples;
    h.hints.push_back(std::move(hint));
  }
  const std::string text = serialize_hints(h);
  cli::write_output(text, output);
  return 0;
}

const cli::Registrar reg("hint-within", "SESSION --frame K [--count N] [--output FILE]",
                         "predict the next strokes of a pattern repeated within a frame", run);

}  // namespace
