// SculptDocument in the Python module: sculpt with the library's engine,
// undo and redo, accept suggestions, export the animation. The editing layer
// above it (undo groups across frames, the suggestion lifecycle) is not bound
// yet. A document is not thread safe: its calls keep the GIL, so Python
// threads never enter one document at once.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "arrays.h"
#include "autosculpt/autocomplete/suggestion.h"
#include "autosculpt/sculpt/animation_export.h"
#include "autosculpt/sculpt/sculpt_document.h"

namespace py = pybind11;
using namespace autosculpt;
using namespace autosculpt_py;

namespace autosculpt_py {

void bind_document(py::module_& m) {
  py::class_<SculptDocument>(m, "SculptDocument",
                             "A session being sculpted: a live mesh per frame, operations applied to the current\n"
                             "frame and recorded, cheap undo and redo. Its session() replays to the same shapes\n"
                             "bit for bit (replay_session). Frames are positions in session().frames.")
      .def(py::init([](const std::optional<Session>& session, bool dyntopo, double detail) {
             SculptOptions o;
             o.dyntopo.enabled = dyntopo;
             o.dyntopo.detail = detail;
             return SculptDocument(session ? *session : Session(), o);
           }),
           py::arg("session") = py::none(), py::arg("dyntopo") = true, py::arg("detail") = 0.25,
           "session: one to continue (meshes resolved, e.g. from read_session), or None for an\n"
           "empty one. dyntopo/detail: the engine's dynamic topology (max edge = detail * radius);\n"
           "a session replays only with the settings it was sculpted with (the defaults).")
      .def("session", [](const SculptDocument& d) { return d.session(); },
           "The session (a copy), every frame's start_mesh and current_mesh up to date.")
      .def_property_readonly("frame_count", &SculptDocument::frame_count)
      .def_property("current_frame", &SculptDocument::current_frame, &SculptDocument::set_current_frame,
                    "Position of the frame operations go to (-1: none).")
      .def("add_frame_from_base", &SculptDocument::add_frame_from_base, py::arg("index"),
           "Adds a frame at timeline `index` starting from the base shape; makes it current; returns its position.")
      .def("add_frame_copy", &SculptDocument::add_frame_copy, py::arg("index"), py::arg("source_index"),
           "Adds a frame at timeline `index` starting as a copy of the frame at timeline `source_index`.")
      .def("add_frame_from_mesh", &SculptDocument::add_frame_from_mesh, py::arg("index"), py::arg("mesh"),
           "Adds a frame at timeline `index` starting from `mesh`.")
      .def("mesh", [](const SculptDocument& d, std::optional<int> pos) {
             return d.mesh(pos ? *pos : d.current_frame()).to_triangle_mesh();
           }, py::arg("frame") = py::none(), "The live mesh of a frame position (default: the current frame), as a TriangleMesh.")
      .def("apply", &SculptDocument::apply, py::arg("operation"),
           "Applies a Stroke or Manipulation to the current frame as one undo step; returns the ids\n"
           "recorded (an id of 0 or one in use is replaced). Raises Error, changing nothing, for\n"
           "invalid input.")
      .def("undo", &SculptDocument::undo, "Undoes the current frame's last step; False when there is none.")
      .def("redo", &SculptDocument::redo)
      .def_property_readonly("can_undo", &SculptDocument::can_undo)
      .def_property_readonly("can_redo", &SculptDocument::can_redo)
      .def("replay_all", &SculptDocument::replay_all,
           "Rebuilds every frame from its start and operations (drops the undo histories).")
      .def("__repr__", [](const SculptDocument& d) {
        return "<autosculpt.SculptDocument " + std::to_string(d.frame_count()) + " frames>";
      });

  m.def("accept", [](SculptDocument& doc, const Suggestion& s, const std::optional<std::vector<std::size_t>>& strokes,
                     bool with_manipulations) {
          if (!strokes) return accept(doc, s);
          return accept(doc, s, *strokes, with_manipulations);
        }, py::arg("document"), py::arg("suggestion"), py::arg("strokes") = py::none(),
        py::arg("with_manipulations") = true,
        "Applies a suggestion to the document's frame suggestion.frame with the real brushes, each\n"
        "operation one undo step recorded with the tool's origin (origin_of); strokes: the indices\n"
        "of the suggested strokes to accept (None: all). Returns the ids given.");

  m.def("serialize_animation_glb", [](const Session& s, double frame_rate, bool force_nodes) {
          AnimationExportOptions o;
          o.frame_rate = frame_rate, o.force_nodes = force_nodes;
          return py::bytes(serialize_animation_glb(s, o));
        }, py::arg("session"), py::arg("frame_rate") = 24.0, py::arg("force_nodes") = false,
        "The .glb bytes of every frame's current shape: one mesh with a morph target per later\n"
        "keyframe when the frames share topology, otherwise one node per keyframe.");
  m.def("write_animation_glb", [](const Session& s, const std::string& path, double frame_rate, bool force_nodes) {
          AnimationExportOptions o;
          o.frame_rate = frame_rate, o.force_nodes = force_nodes;
          write_animation_glb(s, path, o);
        }, py::arg("session"), py::arg("path"), py::arg("frame_rate") = 24.0, py::arg("force_nodes") = false,
        "Writes serialize_animation_glb() atomically.");
}

}  // namespace autosculpt_py
