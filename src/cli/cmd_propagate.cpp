// autosculpt propagate: edit propagation from the command line.
#include <algorithm>
#include <climits>
#include <cstdio>
#include <string>
#include <vector>

#include "autosculpt/autocomplete/edit_propagation.h"
#include "autosculpt/core/error.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/sculpt/sculpt_document.h"
#include "cli/args.h"
#include "cli/commands.h"
#include "cli/session_output.h"

using namespace autosculpt;

namespace {

constexpr const char* kUsage =
    "usage: autosculpt propagate SESSION --from FRAME [--to FRAMES] [--strokes IDS] [--within]\n"
    "                            [--min-confidence C] [--quiet] -o OUT.autosculpt.json\n"
    "Propagates strokes brushed in frame FROM to other frames: each is deformed by\n"
    "the correspondence between the frames (the predictor's: the strokes both frames\n"
    "share as handles, plus the target frame's surface) and placed on the target\n"
    "frame's surface. The propagated strokes are applied to their frames with the\n"
    "real brushes and recorded with origin \"propagation\"; the result is a valid\n"
    "session (check it with 'autosculpt validate').\n"
    "  --from FRAME          timeline index of the frame the strokes are in (required)\n"
    "  --to FRAMES           comma-separated timeline indices of the target frames\n"
    "                        (default: every other frame; with --within only, none)\n"
    "  --strokes IDS         comma-separated ids of FROM's strokes to propagate\n"
    "                        (default: across frames, every stroke of FROM the target\n"
    "                        has no match for; within FROM, the trailing run of\n"
    "                        strokes of FROM's last brush)\n"
    "  --within              also propagate within FROM: the strokes are cloned along\n"
    "                        the strokes similar to the one they lie along\n"
    "  --min-confidence C    leave out propagated strokes with confidence below C\n"
    "                        (in [0, 1]; default 0)\n"
    "  -o, --output FILE     the session written (atomically); mesh files are\n"
    "                        referenced when FILE is in SESSION's folder, inlined otherwise\n"
    "  --quiet               no progress line on stderr\n"
    "A copy start is live: a target whose start copies FROM or another target\n"
    "(directly or through a chain of copies) has the strokes through the copy, and\n"
    "a target FROM copies would pass them on to FROM a second time; both are left alone.\n"
    "Prints one line per target frame: strokes propagated and their mean confidence.\n"
    "Exit status: 0 success, 2 bad input or usage (one line on stderr), 1 internal error.\n";

int position_of(const Session& s, long long index, const std::string& what) {
  const int pos = index < 0 || index > INT_MAX ? -1 : s.find_frame(static_cast<int>(index));
  if (pos < 0) throw cli::UsageError(what + ": frame " + std::to_string(index) + " is not in the session");
  return pos;
}

int run(const std::vector<std::string>& argv) {
  cli::Args a(argv, "propagate", kUsage);
  if (a.help()) return 0;
  const std::string from_s = a.value("--from", /*required=*/true);
  const std::string to_s = a.value("--to");
  const std::string strokes_s = a.value("--strokes");
  const bool within = a.flag("--within");
  const std::string minc_s = a.value("--min-confidence");
  const bool quiet = a.flag("--quiet");
  std::string out = a.value("-o");
  const std::string out_long = a.value("--output");
  if (!out.empty() && !out_long.empty()) throw cli::UsageError("propagate: give -o or --output, not both");
  if (out.empty()) out = out_long;
  if (out.empty()) throw cli::UsageError("propagate: -o OUT.autosculpt.json is required (see --help)");
  a.expect_positionals(1, "SESSION");
  a.finish();
  const int from_index = cli::parse_int(from_s, "--from");
  double min_confidence = 0;
  if (!minc_s.empty()) {
    min_confidence = cli::parse_double(minc_s, "--min-confidence");
    if (min_confidence < 0 || min_confidence > 1) throw cli::UsageError("--min-confidence: must be in [0, 1]");
  }
  PropagationOptions opt;
  if (!strokes_s.empty())
    for (long long id : cli::parse_int_list(strokes_s, "--strokes")) opt.strokes.push_back(id);
  std::vector<long long> to_list;
  if (!to_s.empty()) to_list = cli::parse_int_list(to_s, "--to");

  const std::string& in = a.positional(0);
  const Session session = cli::load_session(in);
  const int from = position_of(session, from_index, "--from");
  const Keyframe& src = session.frames[static_cast<std::size_t>(from)];
  for (StrokeId id : opt.strokes) {
    const auto st = src.strokes();
    if (std::none_of(st.begin(), st.end(), [&](const Stroke* s) { return s->id == id; }))
      throw cli::UsageError("--strokes: stroke " + std::to_string(id) + " is not in frame " + std::to_string(src.index));
  }
  std::vector<int> targets;
  if (!to_s.empty()) {
    for (long long t : to_list) {
      const int pos = position_of(session, t, "--to");
      if (pos == from) throw cli::UsageError("--to: frame " + std::to_string(t) + " is the --from frame (use --within)");
      if (std::find(targets.begin(), targets.end(), pos) == targets.end()) targets.push_back(pos);
    }
  } else if (!within) {
    for (int p = 0; p < static_cast<int>(session.frames.size()); ++p)
      if (p != from) targets.push_back(p);
  }
  if (targets.empty() && !within)
    throw cli::UsageError("propagate: the session has no frame other than " + std::to_string(src.index) +
                          " to propagate to (use --within for the same frame)");

  // Suggestions from the session as loaded, then applied: a target frame's
  // result never depends on the order the targets are processed in.
  // Timeline order, so a frame that copies another target comes after it.
  std::sort(targets.begin(), targets.end());
  std::vector<int> givers = {from};  // the frames that hold the strokes
  std::vector<Suggestion> suggestions;
  const std::size_t total = targets.size() + (within ? 1 : 0);
  for (std::size_t i = 0; i < targets.size(); ++i) {
    cli::progress("propagate", "frame", i, total, quiet);
    const int t = targets[i];
    const int index = session.frames[static_cast<std::size_t>(t)].index;
    // A copy start is live: see propagate_to_frames().
    if (const int a = copied_ancestor(session, t, givers); a >= 0) {
      std::printf("frame %d: left alone: its start copies frame %d, which holds the strokes\n", index,
                  session.frames[static_cast<std::size_t>(a)].index);
      continue;
    }
    if (copied_ancestor(session, from, {t}) >= 0) {
      std::printf("frame %d: left alone: frame %d's start copies it, so the strokes would reach frame %d twice\n",
                  index, src.index, src.index);
      continue;
    }
    suggestions.push_back(propagate_to_frame(session, from, t, opt));
    givers.push_back(t);
  }
  if (within) {
    cli::progress("propagate", "frame", targets.size(), total, quiet);
    suggestions.push_back(propagate_within_frame(session, from, opt));
  }
  cli::progress("propagate", "frame", total, total, quiet);

  SculptDocument doc(session);
  std::size_t applied = 0;
  for (const Suggestion& sg : suggestions) {
    std::size_t n = 0;
    double conf = 0;
    doc.set_current_frame(sg.frame);
    for (const SuggestedStroke& ss : sg.strokes) {
      if (ss.confidence < min_confidence) continue;
      Stroke st = ss.stroke;
      st.id = 0;  // a fresh session-unique id
      st.origin = StrokeOrigin::Propagation;
      st.has_origin = true;
      doc.apply(st);
      ++n;
      conf += ss.confidence;
    }
    applied += n;
    std::printf("frame %d: %zu strokes propagated from frame %d%s", session.frames[static_cast<std::size_t>(sg.frame)].index,
                n, src.index, sg.frame == from ? " (within the frame)" : "");
    if (n) std::printf(", mean confidence %.2f", conf / static_cast<double>(n));
    std::printf("\n");
  }
  Session result = doc.session();
  cli::relocate_mesh_references(result, in, out);
  write_session(result, out);
  std::printf("wrote %s: %zu propagated strokes\n", out.c_str(), applied);
  return 0;
}

const cli::Registrar reg("propagate", "SESSION --from FRAME [--to FRAMES] -o OUT.autosculpt.json",
                         "propagate strokes of one frame to other frames (and within it)", run);

}  // namespace
