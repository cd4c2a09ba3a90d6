// autosculpt extrapolate: shapes beyond the last of two keyframes, from their
// workflow (autosculpt/autocomplete/interpolation.h, t > 1).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "autosculpt/autocomplete/interpolation.h"
#include "autosculpt/core/error.h"
#include "autosculpt/io/session_io.h"
#include "cli/args.h"
#include "cli/commands.h"
#include "cli/frame_sequence.h"

using namespace autosculpt;

namespace {

constexpr int kMaxFrames = 100;

int run(const std::vector<std::string>& argv_in) {
  std::vector<std::string> argv = argv_in;
  const std::string usage =
      "usage: autosculpt extrapolate SESSION [--from A B] (--frames N | --t T) -o OUT.glb\n"
      "                              [--method NAME] [--fps F] [--obj-dir DIR] [--session OUT.autosculpt.json] [--quiet]\n"
      "Continues the workflow that leads from keyframe A to keyframe B beyond B:\n"
      "t = 1 is B, t = 2 the next keyframe at the same spacing. When B starts as a\n"
      "copy of A, B's operations are repeated in the moving body's frame (method\n"
      "'workflow'); when both start from the same shape, the predictor's\n"
      "transformations from A to B are scaled by t (method 'deformation').\n"
      "  --from A B             the two keyframes (default: the last two)\n"
      "  --frames N             N new keyframes at t = 2 .. N + 1, 1 <= N <= 100\n"
      "  --t T                  one shape at T, 1 < T <= 101\n"
      "  -o, --output OUT.glb   A, B and the extrapolated shapes as a glTF 2.0 animation\n"
      "  --method NAME          auto (default), workflow or deformation\n"
      "  --fps F                timeline frames per second (default 24)\n"
      "  --obj-dir DIR          also write one OBJ per shape into DIR\n"
      "  --session FILE         also write SESSION with the extrapolated shapes added as\n"
      "                         keyframes (their timeline positions must be whole and free)\n"
      "  --quiet                no progress line\n";
  const std::vector<std::string> from = cli::take_pair(argv, "--from", "extrapolate");
  cli::Args a(argv, "extrapolate", usage);
  if (a.help()) return 0;
  std::string out = a.value("-o");
  const std::string out_long = a.value("--output");
  if (out.empty()) out = out_long;
  const std::string frames_s = a.value("--frames");
  const std::string t_s = a.value("--t");
  const std::string method_s = a.value("--method");
  const std::string fps_s = a.value("--fps");
  const std::string obj_dir = a.value("--obj-dir");
  const std::string session_out = a.value("--session");
  const bool quiet = a.flag("--quiet");
  a.expect_positionals(1, "SESSION");
  a.finish();
  if (out.empty()) throw cli::UsageError("extrapolate: -o OUT.glb is required (see --help)");
  if (frames_s.empty() == t_s.empty()) throw cli::UsageError("extrapolate: give either --frames N or --t T (see --help)");
  InterpolationOptions opt;
  if (method_s.empty() || method_s == "auto") opt.method = InterpolationMethod::Auto;
  else if (method_s == "workflow") opt.method = InterpolationMethod::Workflow;
  else if (method_s == "deformation") opt.method = InterpolationMethod::Deformation;
  else throw cli::UsageError("extrapolate: --method: unknown method '" + method_s + "' (available: auto, workflow, deformation)");
  std::vector<double> params;
  if (!frames_s.empty()) {
    const int n = cli::parse_int(frames_s, "--frames");
    if (n < 1 || n > kMaxFrames)
      throw cli::UsageError("--frames: must be between 1 and " + std::to_string(kMaxFrames) + " (got " + frames_s + ")");
    for (int k = 1; k <= n; ++k) params.push_back(1.0 + k);
  } else {
    const double t = cli::parse_double(t_s, "--t");
    if (!(t > 1 && t <= 1.0 + kMaxFrames)) throw cli::UsageError("--t: " + t_s + " is not in (1, 101] (use interpolate for t < 1)");
    params.push_back(t);
  }
  cli::require_output_folder(out, "-o");
  cli::require_output_folder(session_out, "--session");
  const double fps = cli::parse_fps(fps_s);

  const std::string path = a.positional(0);
  Session s = cli::load_session(path);
  int pa = -1, pb = -1;
  if (from.empty()) {
    if (s.frames.size() < 2) throw cli::UsageError("extrapolate: " + path + " has fewer than two frames to extrapolate from");
    pa = static_cast<int>(s.frames.size()) - 2;
    pb = pa + 1;
  } else {
    pa = cli::frame_position(s, from[0], "--from", path);
    pb = cli::frame_position(s, from[1], "--from", path);
  }
  const int ia = s.frames[static_cast<std::size_t>(pa)].index, ib = s.frames[static_cast<std::size_t>(pb)].index;
  if (!(ia < ib)) throw cli::UsageError("--from: frame A (" + std::to_string(ia) + ") must come before frame B (" + std::to_string(ib) + ")");

  std::vector<int> new_index;
  if (!session_out.empty()) {
    for (double t : params) {
      const double x = ib + (t - 1.0) * (ib - ia);
      const double r = std::round(x);
      if (std::abs(x - r) > 1e-9 || r > 2e9 || s.find_frame(static_cast<int>(r)) >= 0)
        throw cli::UsageError("--session: the shape at t = " + std::to_string(t) + " falls at timeline position " +
                              std::to_string(x) + ", which is not a whole, free keyframe index");
      new_index.push_back(static_cast<int>(r));
    }
  }

  const WorkflowInterpolator w(s, pa, pb, opt);
  const Keyframe& fa = s.frames[static_cast<std::size_t>(pa)];
  const Keyframe& fb = s.frames[static_cast<std::size_t>(pb)];
  std::printf("extrapolating frames %d -> %d (method %s): %zu shapes\n", ia, ib,
              std::string(to_string(w.method())).c_str(), params.size());
  std::vector<cli::TimedShape> shapes{{static_cast<double>(ia), fa.current_mesh}, {static_cast<double>(ib), fb.current_mesh}};
  std::vector<InBetween> results;
  for (std::size_t k = 0; k < params.size(); ++k) {
    cli::progress("extrapolate", "shape", k, params.size(), quiet);
    InBetween r = w.at(params[k]);
    std::printf("  t=%.4g: %zu vertices, %zu triangles, %zu operations\n", r.t, r.mesh.vertex_count(),
                r.mesh.triangle_count(), r.operations.size());
    shapes.push_back({ib + (r.t - 1.0) * (ib - ia), std::make_shared<const TriangleMesh>(r.mesh)});
    results.push_back(std::move(r));
  }
  cli::progress("extrapolate", "shape", params.size(), params.size(), quiet);
  cli::write_sequence_glb(shapes, fps, frames_s.empty() ? 1000 : 1, out, obj_dir);
  std::printf("wrote %s (%zu shapes)\n", out.c_str(), shapes.size());

  if (!session_out.empty())
    cli::write_generated_session(s, new_index, results, fa.start, w.method() == InterpolationMethod::Workflow, ib,
                                 session_out);
  return 0;
}

const cli::Registrar reg("extrapolate", "SESSION [--from A B] (--frames N | --t T) -o OUT.glb",
                         "shapes beyond a keyframe pair from its workflow (glTF 2.0)", run);

}  // namespace
