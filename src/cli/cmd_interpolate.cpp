// autosculpt interpolate: workflow-driven in-betweens of two keyframes
// (autosculpt/autocomplete/interpolation.h), exported as a glTF animation.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "autosculpt/autocomplete/interpolation.h"
#include "autosculpt/autocomplete/shape_distance.h"
#include "autosculpt/core/error.h"
#include "autosculpt/io/session_io.h"
#include "cli/args.h"
#include "cli/commands.h"
#include "cli/frame_sequence.h"

using namespace autosculpt;

namespace {

constexpr int kMaxCount = 1000;

InterpolationMethod parse_method(const std::string& s, const std::string& command) {
  if (s.empty() || s == "auto") return InterpolationMethod::Auto;
  if (s == "workflow") return InterpolationMethod::Workflow;
  if (s == "deformation") return InterpolationMethod::Deformation;
  throw cli::UsageError(command + ": --method: unknown method '" + s + "' (available: auto, workflow, deformation)");
}

int run(const std::vector<std::string>& argv_in) {
  std::vector<std::string> argv = argv_in;
  const std::string usage =
      "usage: autosculpt interpolate SESSION --between A B (--count N | --t T...) -o OUT.glb\n"
      "                              [--method NAME] [--fps F] [--obj-dir DIR] [--session OUT.autosculpt.json] [--quiet]\n"
      "Workflow-driven in-betweens of keyframes A and B (timeline indices, A before B):\n"
      "the in-between shapes replay interpolated operations with the sculpting\n"
      "engine, so they follow topology changes. When B starts as a copy of A, B's\n"
      "operations are performed up to fraction t (method 'workflow'); when both\n"
      "start from the same shape, A's strokes are deformed by the predictor's\n"
      "transformations scaled by t (method 'deformation'). Prints, per in-between,\n"
      "its size and, when A and B share topology, how far linear vertex blending is.\n"
      "  --between A B          the two keyframes (required)\n"
      "  --count N              N in-betweens at t = k / (N + 1), 1 <= N <= 1000\n"
      "  --t T                  an in-between at T in (0, 1) (repeatable, increasing)\n"
      "  -o, --output OUT.glb   A, the in-betweens and B as a glTF 2.0 animation\n"
      "  --method NAME          auto (default), workflow or deformation\n"
      "  --fps F                timeline frames per second (default 24)\n"
      "  --obj-dir DIR          also write one OBJ per shape into DIR\n"
      "  --session FILE         also write SESSION with the in-betweens inserted as keyframes\n"
      "                         (needs their timeline positions to be whole and free)\n"
      "  --quiet                no progress line\n";
  const std::vector<std::string> between = cli::take_pair(argv, "--between", "interpolate");
  cli::Args a(argv, "interpolate", usage);
  if (a.help()) return 0;
  std::string out = a.value("-o");
  const std::string out_long = a.value("--output");
  if (out.empty()) out = out_long;
  const std::string count_s = a.value("--count");
  const std::vector<std::string> ts = a.values("--t");
  InterpolationOptions opt;
  opt.method = parse_method(a.value("--method"), "interpolate");
  const std::string fps_s = a.value("--fps");
  const std::string obj_dir = a.value("--obj-dir");
  const std::string session_out = a.value("--session");
  const bool quiet = a.flag("--quiet");
  a.expect_positionals(1, "SESSION");
  a.finish();
  if (between.empty()) throw cli::UsageError("interpolate: --between A B is required (see --help)");
  if (out.empty()) throw cli::UsageError("interpolate: -o OUT.glb is required (see --help)");
  if (count_s.empty() == ts.empty()) throw cli::UsageError("interpolate: give either --count N or --t T (see --help)");
  std::vector<double> params;
  if (!count_s.empty()) {
    const int n = cli::parse_int(count_s, "--count");
    if (n < 1 || n > kMaxCount)
      throw cli::UsageError("--count: must be between 1 and " + std::to_string(kMaxCount) + " (got " + count_s + ")");
    for (int k = 1; k <= n; ++k) params.push_back(static_cast<double>(k) / (n + 1));
  } else {
    if (ts.size() > static_cast<std::size_t>(kMaxCount)) throw cli::UsageError("--t: at most 1000 values");
    for (const std::string& s : ts) {
      const double t = cli::parse_double(s, "--t");
      if (!(t > 0 && t < 1)) throw cli::UsageError("--t: " + s + " is not in (0, 1) (use extrapolate for t > 1)");
      if (!params.empty() && !(t > params.back())) throw cli::UsageError("--t: the values must increase");
      params.push_back(t);
    }
  }
  cli::require_output_folder(out, "-o");
  cli::require_output_folder(session_out, "--session");
  const double fps = cli::parse_fps(fps_s);

  const std::string path = a.positional(0);
  Session s = cli::load_session(path);
  const int pa = cli::frame_position(s, between[0], "--between", path);
  const int pb = cli::frame_position(s, between[1], "--between", path);
  const int ia = s.frames[static_cast<std::size_t>(pa)].index, ib = s.frames[static_cast<std::size_t>(pb)].index;
  if (!(ia < ib)) throw cli::UsageError("--between: frame A (" + between[0] + ") must come before frame B (" + between[1] + ")");

  // Timeline positions of the in-betweens, when they go into a session.
  std::vector<int> new_index;
  if (!session_out.empty()) {
    for (double& t : params) {
      const double x = ia + t * (ib - ia);
      const double r = std::round(x);
      if (std::abs(x - r) > 1e-9 || s.find_frame(static_cast<int>(r)) >= 0 ||
          (!new_index.empty() && static_cast<int>(r) == new_index.back()))
        throw cli::UsageError("--session: the in-between at t = " + std::to_string(t) + " falls at timeline position " +
                              std::to_string(x) + ", which is not a whole, free keyframe index");
      new_index.push_back(static_cast<int>(r));
      t = (r - ia) / static_cast<double>(ib - ia);
    }
  }

  const WorkflowInterpolator w(s, pa, pb, opt);
  const Keyframe& fa = s.frames[static_cast<std::size_t>(pa)];
  const Keyframe& fb = s.frames[static_cast<std::size_t>(pb)];
  const bool blendable = same_topology(*fa.current_mesh, *fb.current_mesh);
  std::printf("interpolating frames %d and %d (method %s): %zu in-betweens\n", ia, ib,
              std::string(to_string(w.method())).c_str(), params.size());
  if (!blendable)
    std::printf("vertex blending: not possible (frame %d has %zu vertices, %zu triangles; frame %d has %zu, %zu)\n", ia,
                fa.current_mesh->vertex_count(), fa.current_mesh->triangle_count(), ib,
                fb.current_mesh->vertex_count(), fb.current_mesh->triangle_count());

  std::vector<cli::TimedShape> shapes{{static_cast<double>(ia), fa.current_mesh}};
  std::vector<InBetween> results;
  for (std::size_t k = 0; k < params.size(); ++k) {
    cli::progress("interpolate", "in-between", k, params.size(), quiet);
    InBetween r = w.at(params[k]);
    std::printf("  t=%.4g: %zu vertices, %zu triangles, %zu operations", r.t, r.mesh.vertex_count(),
                r.mesh.triangle_count(), r.operations.size());
    if (blendable) {
      const ShapeDistance d = shape_distance(r.mesh, blend_vertices(*fa.current_mesh, *fb.current_mesh, r.t));
      std::printf("; vs vertex blending: mean %.3g%%, max %.3g%% of the diagonal", 100.0 * d.mean / d.diagonal,
                  100.0 * d.max / d.diagonal);
    }
    std::printf("\n");
    shapes.push_back({ia + r.t * (ib - ia), std::make_shared<const TriangleMesh>(r.mesh)});
    results.push_back(std::move(r));
  }
  cli::progress("interpolate", "in-between", params.size(), params.size(), quiet);
  shapes.push_back({static_cast<double>(ib), fb.current_mesh});
  const int sub = !count_s.empty() ? static_cast<int>(params.size()) + 1 : 1000;
  cli::write_sequence_glb(shapes, fps, sub, out, obj_dir);
  std::printf("wrote %s (%zu shapes)\n", out.c_str(), shapes.size());

  if (!session_out.empty())
    cli::write_generated_session(s, new_index, results, fa.start, w.method() == InterpolationMethod::Workflow, ia,
                                 session_out);
  return 0;
}

const cli::Registrar reg("interpolate", "SESSION --between A B --count N -o OUT.glb",
                         "workflow-driven in-betweens of two keyframes (glTF 2.0)", run);

}  // namespace
