// The autocomplete tools of the Python module: the suggestion model, the
// within-frame hint, the manipulation hint, edit propagation, the workflow
// clone and the workflow interpolation. Frames are addressed by their
// position in Session.frames, as the C++ tools do (predict() alone takes a
// timeline index). The tools release the GIL and work on a copy of the session.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "arrays.h"
#include "autosculpt/autocomplete/edit_propagation.h"
#include "autosculpt/autocomplete/interpolation.h"
#include "autosculpt/autocomplete/manipulation_hint.h"
#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/autocomplete/mirror_hint.h"
#include "autosculpt/autocomplete/within_frame_hint.h"
#include "autosculpt/autocomplete/workflow_clone.h"

namespace py = pybind11;
using namespace autosculpt;
using namespace autosculpt_py;

namespace autosculpt_py {

namespace {
/// A stateful tool whose long calls run without the GIL: the mutex keeps two
/// Python threads out of one tool at once.
template <class Tool>
struct Locked {
  Tool tool;
  std::mutex mutex;
  template <class... A>
  explicit Locked(A&&... a) : tool(std::forward<A>(a)...) {}
};

/// Runs f(tool) on a copy of `session` without the GIL, one thread at a time.
template <class Tool, class F>
auto run_locked(Locked<Tool>& t, const Session& session, F f) {
  const Session work = session;
  py::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(t.mutex);
  return f(t.tool, work);
}
}  // namespace

void bind_autocomplete(py::module_& m) {
  py::enum_<SuggestionTool>(m, "SuggestionTool", "The autocomplete tool that made a suggestion.")
      .value("BrushHintAcross", SuggestionTool::BrushHintAcross)
      .value("BrushHintWithin", SuggestionTool::BrushHintWithin)
      .value("ManipulationHint", SuggestionTool::ManipulationHint)
      .value("Propagation", SuggestionTool::Propagation)
      .value("Clone", SuggestionTool::Clone)
      .value("Interpolation", SuggestionTool::Interpolation);
  m.def("origin_of", &origin_of, py::arg("tool"), "The stroke origin recorded when a suggestion of `tool` is accepted.");

  py::class_<Provenance>(m, "Provenance", "Where a suggested operation came from.")
      .def_readonly("tool", &Provenance::tool)
      .def_readonly("source_frame", &Provenance::source_frame, "timeline index of its sources' frame (-1: none)")
      .def_property_readonly("source_strokes", [](const Provenance& p) { return p.source_strokes; },
                             "ids of the strokes (or manipulations) it was derived from");
  py::class_<SuggestedStroke>(m, "SuggestedStroke", "A suggested stroke, its provenance and confidence.")
      .def_property_readonly("stroke", [](const SuggestedStroke& s) { return s.stroke; }, "Stroke (a copy)")
      .def_property_readonly("provenance", [](const SuggestedStroke& s) { return s.provenance; })
      .def_readonly("confidence", &SuggestedStroke::confidence, "in [0, 1]");
  py::class_<SuggestedManipulation>(m, "SuggestedManipulation", "A suggested manipulation.")
      .def_property_readonly("manipulation", [](const SuggestedManipulation& s) { return s.manipulation; })
      .def_property_readonly("provenance", [](const SuggestedManipulation& s) { return s.provenance; })
      .def_readonly("confidence", &SuggestedManipulation::confidence);
  py::class_<Suggestion>(m, "Suggestion",
                         "What a tool proposes for frame `frame` (a position in Session.frames):\n"
                         "manipulations (applied first) and strokes.")
      .def_readonly("tool", &Suggestion::tool)
      .def_readonly("frame", &Suggestion::frame)
      .def_property_readonly("strokes", [](const Suggestion& s) { return s.strokes; }, "list[SuggestedStroke]")
      .def_property_readonly("manipulations", [](const Suggestion& s) { return s.manipulations; },
                             "list[SuggestedManipulation]")
      .def_readonly("score", &Suggestion::score)
      .def("empty", &Suggestion::empty)
      .def("__len__", [](const Suggestion& s) { return s.strokes.size() + s.manipulations.size(); })
      .def("__repr__", [](const Suggestion& s) {
        return "<autosculpt.Suggestion " + std::string(to_string(s.tool)) + " for frame " + std::to_string(s.frame) +
               ": " + std::to_string(s.strokes.size()) + " strokes, " + std::to_string(s.manipulations.size()) +
               " manipulations>";
      });
  m.def("suggestion_from_hints", &suggestion_from_hints, py::arg("hints"), py::arg("frame"),
        py::arg("tool") = SuggestionTool::BrushHintAcross,
        "The predictor's hints as a suggestion for frame position `frame`.");

  // ---------------------------------------------------------------- within-frame hint
  m.def("hint_within_frame", [](const Session& session, int frame, int count, int min_elements, bool place_on_surface) {
          WithinFrameHintOptions o;
          o.count = count, o.min_elements = min_elements, o.place_on_surface = place_on_surface;
          const Session work = session;
          py::gil_scoped_release release;
          return hint_within_frame(work, frame, o);
        }, py::arg("session"), py::arg("frame"), py::arg("count") = 1, py::arg("min_elements") = 3,
        py::arg("place_on_surface") = true,
        "The next `count` elements of a pattern repeated within frame position `frame` (a row\n"
        "of bumps, ribs): the spatial-repetition hint of the 2018 paper. Empty without repetition.");

  m.def("hint_mirror", [](const Session& session, int frame, bool place_on_surface) {
          MirrorHintOptions o;
          o.place_on_surface = place_on_surface;
          const Session work = session;
          py::gil_scoped_release release;
          return hint_mirror(work, frame, o);
        }, py::arg("session"), py::arg("frame"), py::arg("place_on_surface") = true,
        "The mirror image of the last stroke of frame position `frame` across the plane its\n"
        "mirrored pairs of strokes (eyes, a pair of legs) and its body are mirrored about: the\n"
        "second of a pair. Empty without such a plane, when the image is already brushed or is\n"
        "the stroke itself, or when the frame has no mesh.");

  py::class_<Locked<WithinFrameHint>>(m, "WithinFrameHint",
                                      "The within-frame hint as an editor runs it: update() after each stroke,\n"
                                      "the frames' surface queries kept between updates.")
      .def(py::init([](int count, int min_elements, bool place_on_surface) {
             WithinFrameHintOptions o;
             o.count = count, o.min_elements = min_elements, o.place_on_surface = place_on_surface;
             return std::make_unique<Locked<WithinFrameHint>>(o);
           }),
           py::arg("count") = 1, py::arg("min_elements") = 3, py::arg("place_on_surface") = true)
      .def("update", [](Locked<WithinFrameHint>& t, const Session& session, int frame) {
        return run_locked(t, session, [frame](WithinFrameHint& h, const Session& s) { return h.update(s, frame); });
      }, py::arg("session"), py::arg("frame"), "The hint for frame position `frame` in its current state.")
      .def("alternatives", [](Locked<WithinFrameHint>& t, const Session& session, int frame, int n) {
        return run_locked(t, session, [frame, n](WithinFrameHint& h, const Session& s) {
          return h.alternatives(s, frame, n).alternatives;
        });
      }, py::arg("session"), py::arg("frame"), py::arg("n"),
      "Up to n alternative hints, best first (the k-th follows the k-th best matching context).");

  // ---------------------------------------------------------------- manipulation hint
  py::class_<ManipulationHintResult>(m, "ManipulationHint", "The extrapolated manipulations for a new frame.")
      .def_property_readonly("suggestion", [](const ManipulationHintResult& r) { return r.suggestion; })
      .def_property_readonly("initial_shape", [](const ManipulationHintResult& r) { return r.initial_shape; },
                             "the frame's start shape with the suggestion applied")
      .def_property_readonly("start_to_suggested", [](const ManipulationHintResult& r) {
        return Eigen::Matrix4d(r.start_to_suggested.matrix());
      }, "(4, 4) the suggested map of the frame's start shape")
      .def_readonly("frames_used", &ManipulationHintResult::frames_used, "earlier frames used (0, 2 or 3)");
  m.def("manipulation_hint", [](const Session& session, int pos, bool use_acceleration) {
          ManipulationHintOptions o;
          o.use_acceleration = use_acceleration;
          const Session work = session;
          py::gil_scoped_release release;
          return manipulation_hint(work, pos, o);
        }, py::arg("session"), py::arg("frame"), py::arg("use_acceleration") = true,
        "Manipulations for frame position `frame` extrapolated from the earlier frames' poses\n"
        "(constant velocity, or acceleration when three earlier frames allow).");

  // ---------------------------------------------------------------- propagation
  auto propagation_options = [](const std::vector<StrokeId>& strokes, const std::string& deformation) {
    PropagationOptions o;
    o.strokes = strokes;
    if (deformation == "local-similarity") {
      o.deformation = PropagationOptions::Deformation::LocalSimilarity;
    } else if (deformation == "predictor") {
      o.deformation = PropagationOptions::Deformation::Predictor;
    } else {
      throw py::value_error("unknown deformation '" + deformation + "'; expected local-similarity or predictor");
    }
    return o;
  };
  m.def("propagate_to_frame", [propagation_options](const Session& session, int from, int to,
                                                    const std::vector<StrokeId>& strokes, const std::string& deformation) {
          const PropagationOptions o = propagation_options(strokes, deformation);
          const Session work = session;
          py::gil_scoped_release release;
          return propagate_to_frame(work, from, to, o);
        }, py::arg("session"), py::arg("source"), py::arg("target"), py::arg("strokes") = std::vector<StrokeId>{},
        py::arg("deformation") = "local-similarity",
        "Propagates strokes of frame position `source` to `target` (strokes: their ids; empty:\n"
        "the source strokes the target has no match for). deformation: local-similarity or predictor.");
  m.def("propagate_within_frame", [propagation_options](const Session& session, int frame,
                                                        const std::vector<StrokeId>& strokes) {
          const PropagationOptions o = propagation_options(strokes, "local-similarity");
          const Session work = session;
          py::gil_scoped_release release;
          return propagate_within_frame(work, frame, o);
        }, py::arg("session"), py::arg("frame"), py::arg("strokes") = std::vector<StrokeId>{},
        "Propagates details of frame position `frame` (strokes: their ids; empty: the trailing\n"
        "run of the last brush) to the similar regions of the same frame.");

  // ---------------------------------------------------------------- clone
  py::class_<CloneGesture>(m, "CloneGesture", "A polyline brushed on the surface of frame position `frame`.")
      .def(py::init([](int frame, const DoubleArray& points, const py::object& normals, double radius) {
             CloneGesture g;
             g.frame = frame;
             g.points = to_vec3s(points, -1, "CloneGesture.points");
             if (!normals.is_none())
               g.normals = to_vec3s(normals.cast<DoubleArray>(), static_cast<py::ssize_t>(g.points.size()),
                                    "CloneGesture.normals");
             g.radius = radius;
             return g;
           }),
           py::arg("frame"), py::arg("points"), py::arg("normals") = py::none(), py::arg("radius") = 0.0,
           "points: (n >= 2, 3); normals: None (the surface's) or (n, 3); radius <= 0: automatic.")
      .def_readwrite("frame", &CloneGesture::frame)
      .def_readwrite("radius", &CloneGesture::radius)
      .def_property_readonly("points", [](const CloneGesture& g) {
        return vec3_array(g.points.size(), [&](std::size_t i) { return g.points[i]; });
      });
  m.def("clone_workflow", [](const Session& session, const CloneGesture& source, const CloneGesture& target,
                             bool follow_gesture, bool scale_with_length) {
          CloneOptions o;
          o.orientation = follow_gesture ? CloneOrientation::FollowGesture : CloneOrientation::Keep;
          o.size = scale_with_length ? CloneSize::ScaleWithLength : CloneSize::Keep;
          const Session work = session;
          py::gil_scoped_release release;
          return clone_workflow(work, source, target, o);
        }, py::arg("session"), py::arg("source"), py::arg("target"), py::arg("follow_gesture") = true,
        py::arg("scale_with_length") = false,
        "The clone of the strokes under the source gesture onto the target gesture (the paper's\n"
        "workflow clone): offsets turn with the target gesture (follow_gesture) and scale with\n"
        "the gestures' length ratio (scale_with_length).");

  py::class_<Locked<CloneTool>>(m, "CloneTool",
                                "The workflow clone as the paper's interface drives it: set_source() once (the\n"
                                "marked strokes and their parameterisation cached), then set_target() for each\n"
                                "target gesture, which replaces the preview.")
      .def(py::init([](bool follow_gesture, bool scale_with_length) {
             CloneOptions o;
             o.orientation = follow_gesture ? CloneOrientation::FollowGesture : CloneOrientation::Keep;
             o.size = scale_with_length ? CloneSize::ScaleWithLength : CloneSize::Keep;
             return std::make_unique<Locked<CloneTool>>(o);
           }),
           py::arg("follow_gesture") = true, py::arg("scale_with_length") = false)
      .def("set_source", [](Locked<CloneTool>& t, const Session& session, const CloneGesture& g,
                            const std::optional<std::vector<StrokeId>>& strokes) {
        run_locked(t, session, [&](CloneTool& c, const Session& s) {
          if (strokes) c.set_source(s, g, *strokes);
          else c.set_source(s, g);
          return 0;
        });
      }, py::arg("session"), py::arg("gesture"), py::arg("strokes") = py::none(),
      "Marks the strokes under the gesture (or exactly the ids in `strokes`) and drops the preview.")
      .def_property_readonly("marked", [](Locked<CloneTool>& t) {
        std::lock_guard<std::mutex> lock(t.mutex);
        return t.tool.marked();
      }, "Ids of the marked source strokes, in operation order.")
      .def("set_target", [](Locked<CloneTool>& t, const Session& session, const CloneGesture& g) {
        return run_locked(t, session, [&](CloneTool& c, const Session& s) { return c.set_target(s, g); });
      }, py::arg("session"), py::arg("gesture"), "Clones the marked strokes onto the gesture: the new preview.")
      .def_property_readonly("preview", [](Locked<CloneTool>& t) {
        std::lock_guard<std::mutex> lock(t.mutex);
        return t.tool.preview();
      })
      .def("clear_target", [](Locked<CloneTool>& t) {
        std::lock_guard<std::mutex> lock(t.mutex);
        t.tool.clear_target();
      });

  // ---------------------------------------------------------------- interpolation
  py::enum_<InterpolationMethod>(m, "InterpolationMethod", "Auto chooses from how the second keyframe was made.")
      .value("Auto", InterpolationMethod::Auto)
      .value("Workflow", InterpolationMethod::Workflow)
      .value("Deformation", InterpolationMethod::Deformation);
  py::class_<InBetween>(m, "InBetween", "One in-between (or extrapolated, t > 1) shape.")
      .def_readonly("t", &InBetween::t)
      .def_property_readonly("mesh", [](const InBetween& b) { return b.mesh; }, "TriangleMesh (a copy)")
      .def_property_readonly("operations", [](const InBetween& b) { return b.operations; },
                             "what was replayed on the start shape, origin Interpolation");
  m.def("interpolate", [](const Session& session, int a, int b, int count, InterpolationMethod method) {
          InterpolationOptions o;
          o.method = method;
          const Session work = session;
          py::gil_scoped_release release;
          return interpolate(work, a, b, count, o);
        }, py::arg("session"), py::arg("a"), py::arg("b"), py::arg("count"),
        py::arg("method") = InterpolationMethod::Auto,
        "`count` in-betweens of frame positions a < b at t = k / (count + 1), made by replaying\n"
        "partial operations with the sculpting engine (they follow topology changes).");
  py::class_<Locked<WorkflowInterpolator>>(m, "WorkflowInterpolator",
                                           "Interpolates frame positions a < b: the predictor (Deformation workflow)\n"
                                           "runs once at construction, each at(t) replays.")
      .def(py::init([](const Session& session, int a, int b, InterpolationMethod method) {
             InterpolationOptions o;
             o.method = method;
             const Session work = session;
             py::gil_scoped_release release;
             return std::make_unique<Locked<WorkflowInterpolator>>(work, a, b, o);
           }),
           py::arg("session"), py::arg("a"), py::arg("b"), py::arg("method") = InterpolationMethod::Auto)
      .def_property_readonly("method", [](Locked<WorkflowInterpolator>& t) { return t.tool.method(); },
                             "The workflow Auto chose (Workflow or Deformation).")
      .def("at", [](Locked<WorkflowInterpolator>& t, double time) {
        py::gil_scoped_release release;
        std::lock_guard<std::mutex> lock(t.mutex);
        return t.tool.at(time);
      }, py::arg("t"), "The shape at t >= 0 (t > 1 extrapolates).")
      .def("operations", [](Locked<WorkflowInterpolator>& t, double time) {
        std::lock_guard<std::mutex> lock(t.mutex);
        return t.tool.operations(time);
      }, py::arg("t"), "The operations replayed for t.");
  m.def("blend_vertices", &blend_vertices, py::arg("a"), py::arg("b"), py::arg("t"),
        "Linear vertex blending (1 - t) a + t b of two meshes of one topology (the baseline).");
}

}  // namespace autosculpt_py
