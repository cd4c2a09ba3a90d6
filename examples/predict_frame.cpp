// Predicts the strokes still missing from one frame of a session file: the
// hints an editor shows once the user has re-brushed part of a keyframe.
//
//   example_predict_frame SESSION [FRAME] [METHOD]
//     FRAME   timeline index of the frame to predict (default: the last frame)
//     METHOD  semi-causal (default, the paper's), causal or identity
//
// The same prediction as `autosculpt predict SESSION --frame FRAME`.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "autosculpt/core/error.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/predict/predictor.h"
#include "autosculpt/sculpt/replay.h"

using namespace autosculpt;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SESSION [FRAME] [METHOD]\n", argv[0]);
    return 2;
  }
  try {
    // Every field is validated; a problem throws Error naming the file, the
    // JSON path and what is wrong.
    Session session = read_session(argv[1]);
    // A file may store only operations: read_session gives each frame its
    // start shape (manipulations applied); the predictor wants the shape the
    // strokes made, so rebuild every frame with the sculpting engine.
    replay_session(session);
    if (session.frames.size() < 2) throw Error(argv[1], "frames", "need two frames to predict one");

    const int frame = argc > 2 ? std::atoi(argv[2]) : session.frames.back().index;
    PredictOptions options;
    if (argc > 3) {
      const auto method = parse_prediction_method(argv[3]);
      if (!method) throw Error("unknown method '" + std::string(argv[3]) + "'");
      options.method = *method;
    }

    // Frame `frame` against the frame before it on the timeline.
    const Hints hints = predict(session, frame, options);

    std::printf("frame %d predicted from frame %d with %s in %.1f ms\n", hints.frame, hints.source_frame,
                hints.method.c_str(), hints.elapsed_ms);
    // The strokes already brushed in the frame, each with the source stroke it re-brushes.
    std::printf("%zu matches\n", hints.matches.size());
    for (const StrokeMatch& m : hints.matches)
      std::printf("  stroke %lld re-brushes source stroke %lld (score %.2f)\n", static_cast<long long>(m.stroke),
                  static_cast<long long>(m.source), m.score);
    // The source strokes not brushed yet, deformed onto the frame.
    std::printf("%zu hints\n", hints.hints.size());
    for (const StrokeHint& h : hints.hints) {
      const Vec3 first = h.samples.empty() ? Vec3::Zero() : h.samples.front().p;
      std::printf("  %s stroke from source stroke %lld: %zu samples from (%.3f, %.3f, %.3f), confidence %.2f\n",
                  std::string(to_string(h.brush)).c_str(), static_cast<long long>(h.source), h.samples.size(),
                  first.x(), first.y(), first.z(), h.confidence);
    }
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
