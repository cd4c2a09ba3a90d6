// Feeds the strokes of a frame one at a time to a FrameMatcher, as an editor
// does while the user brushes, and prints which strokes of the frame before
// they correspond to (the paper's global similarity and sample matching,
// Eq. 13-16).
//
//   example_match_strokes SESSION [FRAME]
//     FRAME  timeline index of the frame being brushed (default: the last)
#include <cstdio>
#include <cstdlib>
#include <string>

#include "autosculpt/core/error.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/similarity/frame_matcher.h"

using namespace autosculpt;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SESSION [FRAME]\n", argv[0]);
    return 2;
  }
  try {
    // The matcher looks at the strokes only: the frames' shapes are not needed.
    const Session session = read_session(argv[1]);
    const int pos = argc > 2 ? session.find_frame(std::atoi(argv[2])) : static_cast<int>(session.frames.size()) - 1;
    if (pos < 1) throw Error(argv[1], "frames", "the frame is missing or has no frame before it");
    const Keyframe& source = session.frames[static_cast<std::size_t>(pos - 1)];
    const Keyframe& current = session.frames[static_cast<std::size_t>(pos)];

    FrameMatcher matcher;  // the paper's parameters (SimilarityOptions)
    matcher.set_source(source);  // once per frame: caches F(k-1)'s neighbourhoods
    std::printf("source frame %d: %d strokes\n", source.index, matcher.source_stroke_count());

    int matched = 0;
    for (const Stroke* stroke : current.strokes()) {
      // After each stroke the user brushes: only what it changes is recomputed.
      const int at = matcher.add_stroke(*stroke);
      const MatchResult& r = matcher.result();
      std::printf("stroke %lld (%s, %zu samples):", static_cast<long long>(stroke->id),
                  std::string(to_string(stroke->brush)).c_str(), stroke->samples.size());
      if (const StrokeCorrespondence* c = r.primary(at)) {
        ++matched;
        std::printf(" matches source stroke %lld, score %.2f (share %.2f, coverage %.2f)\n",
                    static_cast<long long>(c->source_id), c->score, c->share, c->coverage);
      } else {
        std::printf(" no match\n");
      }
      // A later stroke may change how earlier ones match: the whole result is current.
      std::printf("  now %zu correspondences, %zu similarity terms computed so far\n", r.strokes.size(),
                  matcher.stats().delta_evaluations);
    }
    std::printf("%d of %d strokes matched\n", matched, matcher.current_stroke_count());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
