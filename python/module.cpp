// The Python module `autosculpt`: the library's core types, session and hints
// files, the predictor and the frame matcher (the autocomplete tools are in
// autocomplete.cpp, SculptDocument in document.cpp), with NumPy arrays where a user expects them
// (autosculpt.pyi lists the API with its types).
//
// Conventions of the bindings:
//  - Objects hold their values; attributes that are lists or arrays
//    (Stroke.samples, Stroke.positions, Keyframe.operations, Session.frames,
//    TriangleMesh.vertices) return copies. Change them by assigning back
//    (`f = s.frames[1]; f.operations = f.operations + [st]; s.frames = ...`).
//  - Data errors raise autosculpt.Error with the library's message, and its
//    parts as .file, .path (the JSON path) and .message. Arguments of the
//    wrong shape or an unknown name raise ValueError.
//  - predict(), replay_session() and BrushPredictor.predict() release the GIL;
//    they work on a copy of their input, so other threads may go on using it.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "arrays.h"
#include "autosculpt/core/error.h"
#include "autosculpt/core/hints.h"
#include "autosculpt/core/session.h"
#include "autosculpt/io/hints_io.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/mesh/closest_point.h"
#include "autosculpt/mesh/icosphere.h"
#include "autosculpt/mesh/mesh_io.h"
#include "autosculpt/predict/brush_predictor.h"
#include "autosculpt/predict/predictor.h"
#include "autosculpt/sculpt/replay.h"
#include "autosculpt/similarity/frame_matcher.h"

namespace py = pybind11;
using namespace autosculpt;
using namespace autosculpt_py;

namespace autosculpt_py {
void bind_autocomplete(py::module_& m);  // autocomplete.cpp
void bind_document(py::module_& m);      // document.cpp
void bind_hint_job(py::module_& m);      // hint_job.cpp
}

namespace {

PyObject* g_error = nullptr;  // autosculpt.Error (a new reference kept for the module's life)

// ------------------------------------------------------------------ samples as arrays
// The per-sample arrays of a stroke or a hint: (n, 3) positions and normals,
// (n,) pressures and radii.
template <class T>
void def_sample_arrays(py::class_<T>& c, const char* owner) {
  const std::string o = owner;
  c.def_property(
      "positions",
      [](const T& s) { return vec3_array(s.samples.size(), [&](std::size_t i) { return s.samples[i].p; }); },
      [o](T& s, const DoubleArray& a) {
        const std::vector<Vec3> v = to_vec3s(a, -1, (o + ".positions").c_str());
        // A new count resizes the samples: new ones take the defaults and the stroke's radius.
        Sample fresh;
        fresh.brush = s.brush;
        fresh.radius = s.radius;
        s.samples.resize(v.size(), fresh);
        for (std::size_t i = 0; i < v.size(); ++i) s.samples[i].p = v[i];
      },
      "(n, 3) float64: the sample positions p(s), scene units (a copy). Assigning an "
      "array with another row count resizes the samples.");
  c.def_property(
      "normals",
      [](const T& s) { return vec3_array(s.samples.size(), [&](std::size_t i) { return s.samples[i].n; }); },
      [o](T& s, const DoubleArray& a) {
        const std::vector<Vec3> v = to_vec3s(a, static_cast<py::ssize_t>(s.samples.size()), (o + ".normals").c_str());
        for (std::size_t i = 0; i < v.size(); ++i) s.samples[i].n = v[i];
      },
      "(n, 3) float64: the unit surface normals of the samples (a copy; n = len(samples)).");
  c.def_property(
      "pressures",
      [](const T& s) { return scalar_array(s.samples.size(), [&](std::size_t i) { return s.samples[i].pressure; }); },
      [o](T& s, const DoubleArray& a) {
        const std::vector<double> v = to_doubles(a, static_cast<py::ssize_t>(s.samples.size()), (o + ".pressures").c_str());
        for (std::size_t i = 0; i < v.size(); ++i) s.samples[i].pressure = v[i];
      },
      "(n,) float64: the sample pressures in [0, 1] (a copy).");
  c.def_property(
      "radii",
      [](const T& s) { return scalar_array(s.samples.size(), [&](std::size_t i) { return s.samples[i].radius; }); },
      [o](T& s, const DoubleArray& a) {
        const std::vector<double> v = to_doubles(a, static_cast<py::ssize_t>(s.samples.size()), (o + ".radii").c_str());
        for (std::size_t i = 0; i < v.size(); ++i) s.samples[i].radius = v[i];
      },
      "(n,) float64: the sample radii, scene units (a copy).");
  c.def_property("samples", [](const T& s) { return s.samples; }, [](T& s, std::vector<Sample> v) { s.samples = std::move(v); },
                 "list[Sample]: the samples in brushing order (a copy; assign to change).");
  c.def("__len__", [](const T& s) { return s.samples.size(); });
}

TriangleMesh mesh_from_arrays(const DoubleArray& vertices, const IndexArray& triangles, const py::object& normals) {
  TriangleMesh m;
  m.positions = to_vec3s(vertices, -1, "TriangleMesh.vertices");
  require_shape(triangles, -1, 3, "TriangleMesh.triangles");
  auto t = triangles.unchecked<2>();
  for (py::ssize_t i = 0; i < triangles.shape(0); ++i) {
    std::array<int32_t, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const std::int64_t v = t(i, k);
      if (v < 0 || v >= static_cast<std::int64_t>(m.positions.size()))
        throw py::value_error("TriangleMesh.triangles: triangle " + std::to_string(i) + " refers to vertex " +
                              std::to_string(v) + " of " + std::to_string(m.positions.size()));
      tri[static_cast<std::size_t>(k)] = static_cast<int32_t>(v);
    }
    m.triangles.push_back(tri);
  }
  if (normals.is_none()) {
    m.compute_vertex_normals();
  } else {
    m.normals = to_vec3s(normals.cast<DoubleArray>(), static_cast<py::ssize_t>(m.positions.size()), "TriangleMesh.normals");
  }
  const std::string problem = m.check();
  if (!problem.empty()) throw py::value_error("TriangleMesh: " + problem);
  return m;
}

py::object mesh_or_none(const std::shared_ptr<const TriangleMesh>& m) {
  if (!m) return py::none();
  return py::cast(*m);
}

std::shared_ptr<const TriangleMesh> shared_mesh(const std::optional<TriangleMesh>& m) {
  if (!m) return nullptr;
  return std::make_shared<const TriangleMesh>(*m);
}

PredictMethod method_from(const py::object& method) {
  if (py::isinstance<PredictMethod>(method)) return method.cast<PredictMethod>();
  const std::string name = py::str(method);
  if (const auto m = parse_prediction_method(name)) return *m;
  std::string names;
  for (const std::string& n : prediction_methods()) names += (names.empty() ? "" : ", ") + n;
  throw py::value_error("unknown prediction method '" + name + "'; expected one of " + names);
}

std::vector<Stroke> stroke_copies(const Keyframe& f) {
  std::vector<Stroke> v;
  for (const Stroke* s : f.strokes()) v.push_back(*s);
  return v;
}

std::vector<const Stroke*> pointers(const std::vector<Stroke>& v) {
  std::vector<const Stroke*> p;
  for (const Stroke& s : v) p.push_back(&s);
  return p;
}

/// BrushPredictor, serialised: predict() runs without the GIL, so two Python
/// threads could otherwise call into one predictor at once.
struct PyBrushPredictor {
  BrushPredictor predictor;
  std::mutex mutex;
  explicit PyBrushPredictor(const BrushPredictorOptions& o) : predictor(o) {}
};

template <class T>
std::string repr_id(const char* type, const T& v) {
  return std::string("<autosculpt.") + type + " " + std::to_string(v) + ">";
}

}  // namespace

PYBIND11_MODULE(autosculpt, m) {
  m.doc() =
      "libautosculpt: keyframe-based animated sculpting with autocomplete.\n\n"
      "Sessions (read_session/write_session), their keyframes, strokes and samples;\n"
      "brush prediction across frames (predict, BrushPredictor); the frame matcher\n"
      "(FrameMatcher). Positions and normals are (n, 3) float64 NumPy arrays.\n"
      "List and array attributes return copies: assign them back to change an object.";
  m.attr("__version__") = AUTOSCULPT_VERSION_STRING;

  // ---------------------------------------------------------------- errors
  g_error = PyErr_NewExceptionWithDoc(
      "autosculpt.Error",
      "A data error reported by the library: str(e) is its one-line message naming\n"
      "the file, the JSON path of the bad field and what is wrong; e.file, e.path and\n"
      "e.message are those parts (empty strings when not known).",
      PyExc_Exception, nullptr);
  m.attr("Error") = py::handle(g_error);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      py::object err = py::reinterpret_borrow<py::object>(g_error)(e.what());
      err.attr("file") = e.file();
      err.attr("path") = e.path();
      err.attr("message") = e.message();
      PyErr_SetObject(g_error, err.ptr());
    }
  });

  // ---------------------------------------------------------------- enums
  py::enum_<BrushType>(m, "BrushType", "The brushes of the format: surface (Draw..Inflate) and freeform (Drag, Grab, SnakeHook).")
      .value("Draw", BrushType::Draw).value("Clay", BrushType::Clay).value("Crease", BrushType::Crease)
      .value("Smooth", BrushType::Smooth).value("Flatten", BrushType::Flatten).value("Inflate", BrushType::Inflate)
      .value("Drag", BrushType::Drag).value("Grab", BrushType::Grab).value("SnakeHook", BrushType::SnakeHook);
  py::enum_<StrokeMode>(m, "StrokeMode", "Surface strokes lie on the mesh; freeform strokes start on it and leave it.")
      .value("Surface", StrokeMode::Surface).value("Freeform", StrokeMode::Freeform);
  py::enum_<StrokeOrigin>(m, "StrokeOrigin", "Who made an operation (manual work or an autocomplete tool).")
      .value("Manual", StrokeOrigin::Manual).value("Hint", StrokeOrigin::Hint)
      .value("Propagation", StrokeOrigin::Propagation).value("Clone", StrokeOrigin::Clone)
      .value("Interpolation", StrokeOrigin::Interpolation);
  py::enum_<ManipulationOp>(m, "ManipulationOp", "Translate, rotate or scale a frame's whole shape.")
      .value("Translate", ManipulationOp::Translate).value("Rotate", ManipulationOp::Rotate)
      .value("Scale", ManipulationOp::Scale);
  py::enum_<PredictMethod>(m, "PredictMethod",
                           "Prediction methods: SemiCausal (the paper's), Causal (for comparison), Identity (a baseline).")
      .value("SemiCausal", PredictMethod::SemiCausal).value("Causal", PredictMethod::Causal)
      .value("Identity", PredictMethod::Identity);
  m.def("spec_name", [](BrushType b) { return std::string(to_string(b)); }, py::arg("value"),
        "The session format's name of a brush (\"snake_hook\" for SnakeHook).");
  m.def("spec_name", [](StrokeMode v) { return std::string(to_string(v)); }, py::arg("value"));
  m.def("spec_name", [](StrokeOrigin v) { return std::string(to_string(v)); }, py::arg("value"));
  m.def("spec_name", [](ManipulationOp v) { return std::string(to_string(v)); }, py::arg("value"));
  m.def("spec_name", [](PredictMethod v) { return std::string(to_string(v)); }, py::arg("value"));
  m.def("default_mode", &default_mode, py::arg("brush"), "The mode a brush normally works in.");
  m.def("prediction_methods", &prediction_methods, "The method names predict() accepts.");

  // ---------------------------------------------------------------- meshes
  py::class_<TriangleMesh>(m, "TriangleMesh",
                           "An indexed triangle mesh: vertices (#V, 3) float64, triangles (#F, 3) int32\n"
                           "(counter-clockwise seen from outside), normals (#V, 3) unit per-vertex normals.")
      .def(py::init(&mesh_from_arrays), py::arg("vertices"), py::arg("triangles"), py::arg("normals") = py::none(),
           "Builds a mesh from arrays; normals are computed when not given. Raises ValueError\n"
           "for a wrong shape, an index out of range or a non-finite coordinate.")
      .def_property_readonly("vertices", [](const TriangleMesh& t) {
        return vec3_array(t.positions.size(), [&](std::size_t i) { return t.positions[i]; });
      }, "(#V, 3) float64 vertex positions (a copy).")
      .def_property_readonly("triangles", [](const TriangleMesh& t) {
        py::array_t<int32_t> a({static_cast<py::ssize_t>(t.triangles.size()), py::ssize_t{3}});
        auto r = a.mutable_unchecked<2>();
        for (std::size_t i = 0; i < t.triangles.size(); ++i)
          for (int k = 0; k < 3; ++k) r(static_cast<py::ssize_t>(i), k) = t.triangles[i][static_cast<std::size_t>(k)];
        return a;
      }, "(#F, 3) int32 vertex indices (a copy).")
      .def_property_readonly("normals", [](const TriangleMesh& t) {
        return vec3_array(t.normals.size(), [&](std::size_t i) { return t.normals[i]; });
      }, "(#V, 3) float64 unit vertex normals, or (0, 3) when not computed (a copy).")
      .def_property_readonly("vertex_count", &TriangleMesh::vertex_count)
      .def_property_readonly("triangle_count", &TriangleMesh::triangle_count)
      .def("compute_vertex_normals", &TriangleMesh::compute_vertex_normals,
           "Recomputes the normals as area-weighted averages of the incident face normals.")
      .def("__eq__", [](const TriangleMesh& a, const TriangleMesh& b) { return a == b; })
      .def("__repr__", [](const TriangleMesh& t) {
        return "<autosculpt.TriangleMesh " + std::to_string(t.vertex_count()) + " vertices, " +
               std::to_string(t.triangle_count()) + " triangles>";
      });
  m.def("make_icosphere", [](int subdivisions, double radius, const DoubleArray& center) {
          return make_icosphere(subdivisions, radius, to_vec3(center, "make_icosphere center"));
        }, py::arg("subdivisions"), py::arg("radius") = 1.0, py::arg("center") = std::array<double, 3>{0.0, 0.0, 0.0},
        "A sphere made by subdividing an icosahedron `subdivisions` times (0..8): 20 * 4^s\n"
        "triangles. make_icosphere(5) is the library's default base shape.");
  py::class_<SurfaceQuery>(m, "SurfaceQuery",
                           "Exact closest points on a mesh (an AABB tree over its triangles), e.g. to put a\n"
                           "host's stroke samples on the surface.")
      .def(py::init<const TriangleMesh&>(), py::arg("mesh"))
      .def("closest", [](const SurfaceQuery& q, const DoubleArray& points) {
        const std::vector<Vec3> in = to_vec3s(points, -1, "SurfaceQuery.closest points");
        std::vector<SurfacePoint> out(in.size());
        {
          py::gil_scoped_release release;
          for (std::size_t i = 0; i < in.size(); ++i) out[i] = q.closest(in[i]);
        }
        py::array_t<int32_t> tri(static_cast<py::ssize_t>(out.size()));
        for (std::size_t i = 0; i < out.size(); ++i) tri.mutable_at(static_cast<py::ssize_t>(i)) = out[i].triangle;
        return py::make_tuple(vec3_array(out.size(), [&](std::size_t i) { return out[i].point; }),
                              vec3_array(out.size(), [&](std::size_t i) { return out[i].normal; }), tri,
                              scalar_array(out.size(), [&](std::size_t i) { return out[i].distance; }));
      }, py::arg("points"),
      "For (n, 3) query points: (points (n, 3), unit normals (n, 3) interpolated from the\n"
      "vertex normals, triangles (n,) int32, distances (n,)).");
  m.def("read_mesh", &read_mesh, py::arg("path"), "Reads .obj, .ply, .gltf or .glb (normals computed).");
  m.def("write_mesh", &write_mesh, py::arg("mesh"), py::arg("path"), "Writes .obj or .glb, atomically.");

  // ---------------------------------------------------------------- samples, strokes
  py::class_<Sample>(m, "Sample",
                     "One brush sample u(s) = (p(s), a(s), t(s), m(s)) (the paper's Eq. 1): position p,\n"
                     "appearance (brush, radius, pressure, normal n), place (frame, stroke, index, set by\n"
                     "Session.reindex()) and local deformation x -> A (x - p) + p + delta.")
      .def(py::init([](const DoubleArray& p, const DoubleArray& n, double radius, double pressure) {
             Sample s;
             s.p = to_vec3(p, "Sample.p");
             s.n = to_vec3(n, "Sample.n");
             s.radius = radius;
             s.pressure = pressure;
             return s;
           }),
           py::arg("p") = Vec3::Zero(), py::arg("n") = Vec3::UnitZ(), py::arg("radius") = 0.0,
           py::arg("pressure") = 1.0)
      .def_property("p", [](const Sample& s) { return vec3_to_array(s.p); },
                    [](Sample& s, const DoubleArray& a) { s.p = to_vec3(a, "Sample.p"); },
                    "(3,) float64 position, scene units (a copy).")
      .def_property("n", [](const Sample& s) { return vec3_to_array(s.n); },
                    [](Sample& s, const DoubleArray& a) { s.n = to_vec3(a, "Sample.n"); },
                    "(3,) float64 unit surface normal (a copy).")
      .def_readwrite("brush", &Sample::brush)
      .def_readwrite("radius", &Sample::radius, "> 0, scene units")
      .def_readwrite("pressure", &Sample::pressure, "in [0, 1]")
      .def_readwrite("frame", &Sample::frame)
      .def_readwrite("stroke", &Sample::stroke)
      .def_readwrite("index", &Sample::index)
      .def_property("A", [](const Sample& s) { return Mat3(s.A); }, [](Sample& s, const Mat3& A) { s.A = A; },
                    "(3, 3) local deformation matrix (a copy)")
      .def_property("delta", [](const Sample& s) { return vec3_to_array(s.delta); },
                    [](Sample& s, const DoubleArray& a) { s.delta = to_vec3(a, "Sample.delta"); },
                    "(3,) local translation (a copy)")
      .def("__repr__", [](const Sample& s) {
        return "<autosculpt.Sample p=(" + std::to_string(s.p.x()) + ", " + std::to_string(s.p.y()) + ", " +
               std::to_string(s.p.z()) + ")>";
      });

  py::class_<Stroke> stroke(m, "Stroke",
                            "An ordered list of samples brushed with one brush. Build one from arrays:\n"
                            "Stroke(positions, brush=BrushType.Clay, radius=0.1, normals=normals).");
  stroke
      .def(py::init([](const py::object& positions, StrokeId id, BrushType brush, std::optional<StrokeMode> mode,
                       double radius, double strength, StrokeOrigin origin, const py::object& normals,
                       const py::object& pressures) {
             Stroke s;
             s.id = id;
             s.brush = brush;
             s.mode = mode ? *mode : default_mode(brush);
             s.radius = radius;
             s.strength = strength;
             s.origin = origin;
             if (!positions.is_none()) {
               const std::vector<Vec3> p = to_vec3s(positions.cast<DoubleArray>(), -1, "Stroke.positions");
               const auto n = static_cast<py::ssize_t>(p.size());
               std::vector<Vec3> nv(p.size(), Vec3::UnitZ());
               if (!normals.is_none()) nv = to_vec3s(normals.cast<DoubleArray>(), n, "Stroke.normals");
               std::vector<double> pr(p.size(), 1.0);
               if (!pressures.is_none()) pr = to_doubles(pressures.cast<DoubleArray>(), n, "Stroke.pressures");
               for (std::size_t i = 0; i < p.size(); ++i) {
                 Sample x;
                 x.p = p[i], x.n = nv[i], x.pressure = pr[i], x.radius = radius, x.brush = brush;
                 x.index = static_cast<int>(i);
                 s.samples.push_back(x);
               }
             } else if (!normals.is_none() || !pressures.is_none()) {
               throw py::value_error("Stroke: normals and pressures need positions");
             }
             return s;
           }),
           py::arg("positions") = py::none(), py::kw_only(), py::arg("id") = 0, py::arg("brush") = BrushType::Draw,
           py::arg("mode") = py::none(), py::arg("radius") = 0.0, py::arg("strength") = 0.5,
           py::arg("origin") = StrokeOrigin::Manual, py::arg("normals") = py::none(), py::arg("pressures") = py::none(),
           "positions: (n, 3) float64 (or None: no samples); normals (n, 3) (default +Z) and\n"
           "pressures (n,) (default 1); every sample takes the stroke's brush and radius; mode\n"
           "defaults to the brush's (default_mode).")
      .def_readwrite("id", &Stroke::id, "stable, unique across the session")
      .def_readwrite("brush", &Stroke::brush)
      .def_readwrite("mode", &Stroke::mode)
      .def_readwrite("radius", &Stroke::radius, "> 0, scene units; a sample may override it")
      .def_readwrite("strength", &Stroke::strength, "in [0, 1]")
      .def_readwrite("origin", &Stroke::origin)
      .def("arc_length", &Stroke::arc_length, "Total polyline length through the sample positions.")
      .def("centroid", &Stroke::centroid, "Mean of the sample positions.")
      .def("__repr__", [](const Stroke& s) {
        return "<autosculpt.Stroke " + std::to_string(s.id) + " " + std::string(to_string(s.brush)) + ", " +
               std::to_string(s.samples.size()) + " samples>";
      });
  def_sample_arrays(stroke, "Stroke");

  py::class_<Manipulation>(m, "Manipulation",
                           "Translate, rotate or scale a frame's whole shape, recorded as an operation like a\n"
                           "stroke. Use Manipulation.translate/rotate/scale to build one.")
      .def(py::init<>())
      .def_static("translate", [](const DoubleArray& t, StrokeId id) {
        Manipulation x;
        x.id = id, x.op = ManipulationOp::Translate, x.translation = to_vec3(t, "Manipulation.translate translation");
        return x;
      }, py::arg("translation"), py::arg("id") = 0, "A translation by the (3,) vector `translation`.")
      .def_static("rotate", [](const DoubleArray& axis, double angle, const py::object& center, StrokeId id) {
        Manipulation x;
        x.id = id, x.op = ManipulationOp::Rotate, x.axis = to_vec3(axis, "Manipulation.rotate axis"), x.angle = angle;
        if (!center.is_none()) x.center = to_vec3(center.cast<DoubleArray>(), "Manipulation.rotate center");
        return x;
      }, py::arg("axis"), py::arg("angle"), py::arg("center") = py::none(), py::arg("id") = 0,
         "A rotation by `angle` radians (right-handed) about the unit `axis`, about `center`\n"
         "(None: the shape's centroid).")
      .def_static("scale", [](const DoubleArray& factor, const py::object& center, StrokeId id) {
        Manipulation x;
        x.id = id, x.op = ManipulationOp::Scale, x.factor = to_vec3(factor, "Manipulation.scale factor");
        if (!center.is_none()) x.center = to_vec3(center.cast<DoubleArray>(), "Manipulation.scale center");
        x.uniform_factor = x.factor.x() == x.factor.y() && x.factor.y() == x.factor.z();
        return x;
      }, py::arg("factor"), py::arg("center") = py::none(), py::arg("id") = 0,
         "A scale by per-axis factors (each > 0) about `center` (None: the shape's centroid).")
      .def_readwrite("id", &Manipulation::id)
      .def_readwrite("op", &Manipulation::op)
      .def_property("translation", [](const Manipulation& x) { return vec3_to_array(x.translation); },
                    [](Manipulation& x, const DoubleArray& a) { x.translation = to_vec3(a, "Manipulation.translation"); },
                    "(3,) translate: the translation (a copy)")
      .def_property("axis", [](const Manipulation& x) { return vec3_to_array(x.axis); },
                    [](Manipulation& x, const DoubleArray& a) { x.axis = to_vec3(a, "Manipulation.axis"); },
                    "(3,) rotate: the unit axis (a copy)")
      .def_readwrite("angle", &Manipulation::angle, "rotate: radians, right-handed about axis")
      .def_property("factor", [](const Manipulation& x) { return vec3_to_array(x.factor); },
                    [](Manipulation& x, const DoubleArray& a) { x.factor = to_vec3(a, "Manipulation.factor"); },
                    "(3,) scale: per-axis factors, each > 0 (a copy)")
      .def_property("center", [](const Manipulation& x) -> py::object {
                      if (!x.center) return py::none();
                      return vec3_to_array(*x.center);
                    },
                    [](Manipulation& x, const py::object& c) {
                      if (c.is_none()) x.center.reset();
                      else x.center = to_vec3(c.cast<DoubleArray>(), "Manipulation.center");
                    },
                    "(3,) pivot of rotate and scale, or None for the shape's centroid (a copy)")
      .def_readwrite("origin", &Manipulation::origin)
      .def("__repr__", [](const Manipulation& x) {
        return "<autosculpt.Manipulation " + std::to_string(x.id) + " " + std::string(to_string(x.op)) + ">";
      });

  // ---------------------------------------------------------------- keyframes, sessions
  py::class_<Keyframe>(m, "Keyframe",
                       "A timeline position, the shape it starts from, its operations (Stroke or\n"
                       "Manipulation, in the order performed) and its resolved shapes.")
      .def(py::init([](int index, const std::vector<Operation>& operations, const std::optional<TriangleMesh>& mesh,
                       std::optional<int> copy_of) {
             Keyframe k;
             k.index = index;
             k.operations = operations;
             if (copy_of) {
               k.start.kind = StartShape::Kind::Copy;
               k.start.copy_of = *copy_of;
             }
             k.start_mesh = k.current_mesh = shared_mesh(mesh);
             return k;
           }),
           py::arg("index") = 0, py::arg("operations") = std::vector<Operation>{}, py::arg("mesh") = py::none(),
           py::arg("copy_of") = py::none(),
           "index: timeline position; mesh: its shape (start and current), for a host that gives\n"
           "its own meshes to BrushPredictor or FrameMatcher (not written by write_session: session\n"
           "files reference meshes, which the bindings do not build yet); copy_of: the timeline index\n"
           "of an earlier frame it starts as a copy of.")
      .def_readwrite("index", &Keyframe::index)
      .def_property("operations", [](const Keyframe& k) { return k.operations; },
                    [](Keyframe& k, std::vector<Operation> v) { k.operations = std::move(v); },
                    "list[Stroke | Manipulation] in the order performed (a copy; assign to change)")
      .def("strokes", &stroke_copies, "The frame's strokes in operation order (copies).")
      .def("manipulations", [](const Keyframe& k) {
        std::vector<Manipulation> v;
        for (const Manipulation* x : k.manipulations()) v.push_back(*x);
        return v;
      }, "The frame's manipulations in operation order (copies).")
      .def_property_readonly("copy_of", [](const Keyframe& k) -> std::optional<int> {
        if (k.start.kind == StartShape::Kind::Copy) return k.start.copy_of;
        return std::nullopt;
      }, "The timeline index of the frame this one starts as a copy of, or None.")
      .def_property_readonly("start_kind", [](const Keyframe& k) {
        switch (k.start.kind) {
          case StartShape::Kind::Base: return "base";
          case StartShape::Kind::Copy: return "copy";
          default: return "mesh";
        }
      }, "\"base\", \"copy\" or \"mesh\": what the frame starts from.")
      .def_property("start_mesh", [](const Keyframe& k) { return mesh_or_none(k.start_mesh); },
                    [](Keyframe& k, const std::optional<TriangleMesh>& t) { k.start_mesh = shared_mesh(t); },
                    "TriangleMesh or None (a copy).")
      .def_property("current_mesh", [](const Keyframe& k) { return mesh_or_none(k.current_mesh); },
                    [](Keyframe& k, const std::optional<TriangleMesh>& t) { k.current_mesh = shared_mesh(t); },
                    "TriangleMesh or None (a copy): the frame's shape after its operations once\n"
                    "replay_session() ran (after read_session alone: its start with the manipulations).")
      .def("__repr__", [](const Keyframe& k) {
        return "<autosculpt.Keyframe " + std::to_string(k.index) + ", " + std::to_string(k.operations.size()) +
               " operations>";
      });

  py::class_<Session>(m, "Session", "The base shape and the keyframes in timeline order: what session files hold.")
      .def(py::init<>())
      .def_property("frames", [](const Session& s) { return s.frames; },
                    [](Session& s, std::vector<Keyframe> v) {
                      s.frames = std::move(v);
                      s.invalidate_all();
                    },
                    "list[Keyframe] in timeline order (a copy; assign to change)")
      .def("base_mesh", [](const Session& s) { return *s.base_mesh(); }, "The base mesh (default: an icosphere).")
      .def("find_frame", &Session::find_frame, py::arg("index"),
           "Position in frames of the frame with timeline index `index`, or -1.")
      .def("reindex", &Session::reindex,
           "Sets every sample's frame, stroke, index and brush from its place; call after editing frames.")
      .def("resolve_meshes", &Session::resolve_meshes,
           "Fills every frame's start_mesh and current_mesh (manipulations applied, no strokes:\n"
           "see replay_session).")
      .def("next_id", &Session::next_id, "An operation id not used yet.")
      .def("__copy__", [](const Session& s) { return Session(s); })
      .def("__deepcopy__", [](const Session& s, py::dict) { return Session(s); })
      .def("__repr__", [](const Session& s) {
        return "<autosculpt.Session " + std::to_string(s.frames.size()) + " frames>";
      });

  m.def("read_session", [](const std::string& path, bool load_meshes) {
          SessionReadOptions o;
          o.load_meshes = load_meshes;
          return read_session(path, o);
        }, py::arg("path"), py::arg("load_meshes") = true,
        "Reads and validates a session file (*.autosculpt.json). Raises Error naming the file,\n"
        "the JSON path and what is wrong. The frames get their start shape with manipulations;\n"
        "call replay_session() for the shapes the strokes made (what `autosculpt predict` uses).");
  m.def("parse_session", [](const std::string& text, const std::string& name, const std::string& base_dir,
                            bool load_meshes) {
          SessionReadOptions o;
          o.load_meshes = load_meshes;
          return parse_session(text, name, base_dir, o);
        }, py::arg("text"), py::arg("name") = "<string>", py::arg("base_dir") = ".", py::arg("load_meshes") = true,
        "Parses session JSON text; `name` is the file in error messages, `base_dir` the folder mesh uris resolve in.");
  m.def("serialize_session", &serialize_session, py::arg("session"), "The JSON text write_session writes.");
  m.def("write_session", &write_session, py::arg("session"), py::arg("path"), "Writes a session file atomically.");
  m.def("sessions_equal", [](const Session& a, const Session& b) { return sessions_equal(a, b); }, py::arg("a"),
        py::arg("b"), "Whether two sessions hold the same file content.");
  m.def("session_difference", [](const Session& a, const Session& b) {
          std::string why;
          return sessions_equal(a, b, &why) ? std::string() : why;
        }, py::arg("a"), py::arg("b"), "The first difference between two sessions ('' when equal).");
  m.def("replay_session", [](Session& s, bool replay_stored_meshes) {
          ReplayOptions o;
          o.replay_stored_meshes = replay_stored_meshes;
          Session work = s;
          {
            py::gil_scoped_release release;
            replay_session(work, o);
          }
          s = std::move(work);
        }, py::arg("session"), py::arg("replay_stored_meshes") = false,
        "Rebuilds every frame's shape (in place) from its start and operations with the\n"
        "sculpting engine; frames with a stored mesh keep it unless replay_stored_meshes.");

  // ---------------------------------------------------------------- hints
  py::class_<StrokeHint> hint(m, "StrokeHint", "A predicted stroke: a deformed copy of source-frame stroke `source`.");
  hint.def(py::init<>())
      .def_readwrite("source", &StrokeHint::source)
      .def_readwrite("brush", &StrokeHint::brush)
      .def_readwrite("mode", &StrokeHint::mode)
      .def_readwrite("radius", &StrokeHint::radius)
      .def_readwrite("strength", &StrokeHint::strength)
      .def_readwrite("confidence", &StrokeHint::confidence, "in [0, 1]")
      .def("__repr__", [](const StrokeHint& h) {
        return "<autosculpt.StrokeHint from " + std::to_string(h.source) + ", " + std::to_string(h.samples.size()) +
               " samples>";
      });
  def_sample_arrays(hint, "StrokeHint");
  py::class_<StrokeMatch>(m, "StrokeMatch", "A stroke of the frame and the source-frame stroke it was matched to.")
      .def(py::init<>())
      .def_readwrite("stroke", &StrokeMatch::stroke)
      .def_readwrite("source", &StrokeMatch::source)
      .def_readwrite("score", &StrokeMatch::score, "in [0, 1]")
      .def("__repr__", [](const StrokeMatch& x) {
        return "<autosculpt.StrokeMatch " + std::to_string(x.stroke) + " <- " + std::to_string(x.source) + ">";
      });
  py::class_<Hints>(m, "Hints", "What a predictor suggests for a frame (the hints file).")
      .def(py::init<>())
      .def_readwrite("frame", &Hints::frame, "timeline index of the frame the hints are for")
      .def_readwrite("source_frame", &Hints::source_frame, "timeline index of the frame the strokes came from")
      .def_readwrite("method", &Hints::method)
      .def_property("hints", [](const Hints& h) { return h.hints; },
                    [](Hints& h, std::vector<StrokeHint> v) { h.hints = std::move(v); }, "list[StrokeHint] (a copy)")
      .def_property("matches", [](const Hints& h) { return h.matches; },
                    [](Hints& h, std::vector<StrokeMatch> v) { h.matches = std::move(v); }, "list[StrokeMatch] (a copy)")
      .def_readwrite("elapsed_ms", &Hints::elapsed_ms, "the prediction's own wall time")
      .def("__repr__", [](const Hints& h) {
        return "<autosculpt.Hints frame " + std::to_string(h.frame) + ": " + std::to_string(h.hints.size()) +
               " hints, " + std::to_string(h.matches.size()) + " matches>";
      });
  m.def("serialize_hints", &serialize_hints, py::arg("hints"), "The JSON text of a hints file.");
  m.def("write_hints", &write_hints, py::arg("hints"), py::arg("path"), "Writes a hints file atomically.");
  m.def("read_hints", &read_hints, py::arg("path"), "Reads and validates a hints file.");
  m.def("parse_hints", &parse_hints, py::arg("text"), py::arg("name") = "<string>");

  // ---------------------------------------------------------------- prediction
  m.def("predict", [](const Session& session, int frame, const py::object& method, bool refine, bool analogous_change,
                      bool portable_kernel) {
          PredictOptions o;
          o.method = method_from(method);
          o.refine = refine;
          o.analogous_change = analogous_change;
          if (portable_kernel) o.dense_kernel = DenseKernel::Portable;
          const Session work = session;
          py::gil_scoped_release release;
          return predict(work, frame, o);
        }, py::arg("session"), py::arg("frame"), py::arg("method") = "semi-causal", py::arg("refine") = false,
        py::arg("analogous_change") = true, py::arg("portable_kernel") = false,
        "Predicts the strokes still missing from the frame with timeline index `frame`, from\n"
        "the frame before it. method: a PredictMethod or its name (prediction_methods()).\n"
        "analogous_change: carry what the user changed in wholly re-brushed strokes to the\n"
        "hints of the strokes like them (BrushPredictorOptions.registration.analogous_change).\n"
        "portable_kernel: the solver's portable build only (no AVX2 + FMA), for bitwise the\n"
        "same hints on every x86-64 processor (`autosculpt predict --portable`).\n"
        "The same hints as `autosculpt predict SESSION --frame K` once the session is\n"
        "replayed (replay_session). Releases the GIL.");

  py::class_<PyBrushPredictor>(m, "BrushPredictor",
                               "The paper's brush prediction across frames, stateful: set_source(F(k-1)) once per\n"
                               "frame, then predict(F(k)) after each stroke the user brushes in F(k); each update\n"
                               "continues from the previous one (a few milliseconds).")
      .def(py::init([](const py::object& method, bool refine, bool analogous_change, bool portable_kernel) {
             const PredictMethod pm = method_from(method);
             if (pm == PredictMethod::Identity)
               throw py::value_error("BrushPredictor: method 'identity' is not a BrushPredictor method (use predict())");
             PredictOptions o;
             o.method = pm;
             o.refine = refine;
             o.analogous_change = analogous_change;
             if (portable_kernel) o.dense_kernel = DenseKernel::Portable;
             return std::make_unique<PyBrushPredictor>(brush_predictor_options(o));
           }),
           py::arg("method") = "semi-causal", py::arg("refine") = false, py::arg("analogous_change") = true,
           py::arg("portable_kernel") = false)
      .def("set_source", [](PyBrushPredictor& p, const Keyframe& source) {
        const Keyframe work = source;
        py::gil_scoped_release release;
        std::lock_guard<std::mutex> lock(p.mutex);
        p.predictor.set_source(work);
      }, py::arg("source"), "Sets the source frame F(k-1) (copied; its current_mesh is its final shape).")
      .def("predict", [](PyBrushPredictor& p, const Keyframe& target) {
        const Keyframe work = target;
        py::gil_scoped_release release;
        std::lock_guard<std::mutex> lock(p.mutex);
        return p.predictor.predict(work);
      }, py::arg("target"), "Hints for `target` (F(k)) in its current state. Releases the GIL.")
      .def_property_readonly("timings", [](PyBrushPredictor& p) {
        std::lock_guard<std::mutex> lock(p.mutex);
        const PredictionTimings& t = p.predictor.timings();
        py::dict d;
        d["matching"] = t.matching, d["alignment"] = t.alignment, d["backward"] = t.backward;
        d["forward"] = t.forward, d["output"] = t.output, d["surface"] = t.surface, d["total"] = t.total;
        return d;
      }, "Where the last update's time went, milliseconds.")
      .def_property_readonly("stroke_pairs", [](PyBrushPredictor& p) {
        std::lock_guard<std::mutex> lock(p.mutex);
        return p.predictor.stroke_pairs();
      }, "Every stroke pair of the last update, primary pairs first (list[StrokeMatch]).");

  // ---------------------------------------------------------------- matching
  py::class_<StrokeCorrespondence>(m, "StrokeCorrespondence",
                                   "A current stroke b of F(k) and a source stroke b' of F(k-1) it corresponds to.")
      .def_readonly("current", &StrokeCorrespondence::current, "position of b among F(k)'s strokes")
      .def_readonly("source", &StrokeCorrespondence::source, "position of b' among F(k-1)'s strokes")
      .def_readonly("current_id", &StrokeCorrespondence::current_id)
      .def_readonly("source_id", &StrokeCorrespondence::source_id)
      .def_readonly("share", &StrokeCorrespondence::share)
      .def_readonly("coverage", &StrokeCorrespondence::coverage)
      .def_readonly("quality", &StrokeCorrespondence::quality)
      .def_readonly("score", &StrokeCorrespondence::score, "in [0, 1]")
      .def_readonly("primary", &StrokeCorrespondence::primary)
      .def("__repr__", [](const StrokeCorrespondence& c) {
        return "<autosculpt.StrokeCorrespondence " + std::to_string(c.current_id) + " -> " +
               std::to_string(c.source_id) + ">";
      });
  py::class_<MatchResult>(m, "MatchResult", "The matching of one pair of frames.")
      .def_property_readonly("strokes", [](const MatchResult& r) { return r.strokes; },
                             "list[StrokeCorrespondence] by current stroke, the primary one first (a copy)")
      .def("primary", [](const MatchResult& r, int current) -> std::optional<StrokeCorrespondence> {
        if (const StrokeCorrespondence* c = r.primary(current)) return *c;
        return std::nullopt;
      }, py::arg("current_stroke"), "The primary correspondence of a current stroke (by position), or None.")
      .def("current_sources", [](const MatchResult& r) {
        // Per current sample: its best source sample (stroke, sample) and the normalised similarity.
        std::vector<py::array_t<double>> out;
        for (const auto& stroke : r.current) {
          py::array_t<double> a({static_cast<py::ssize_t>(stroke.size()), py::ssize_t{3}});
          auto w = a.mutable_unchecked<2>();
          for (std::size_t i = 0; i < stroke.size(); ++i) {
            const auto k = static_cast<py::ssize_t>(i);
            w(k, 0) = stroke[i].source.stroke, w(k, 1) = stroke[i].source.sample, w(k, 2) = stroke[i].similarity;
          }
          out.push_back(a);
        }
        return out;
      }, "Per current stroke an (n, 3) array: source stroke, source sample (-1: none), similarity.");

  py::class_<FrameMatcher>(m, "FrameMatcher",
                           "The global similarity between F(k-1) and F(k) and the matching derived from it\n"
                           "(Eq. 13-16), kept up to date stroke by stroke: set_source() once per frame,\n"
                           "add_stroke() after each stroke brushed, result() for the matching.")
      .def(py::init<>())
      .def("set_source", [](FrameMatcher& f, const Keyframe& k) { f.set_source(k); }, py::arg("frame"),
           "Sets F(k-1) and clears F(k).")
      .def("set_source", [](FrameMatcher& f, const std::vector<Stroke>& s) { f.set_source(pointers(s)); },
           py::arg("strokes"))
      .def("clear_current", &FrameMatcher::clear_current)
      .def("add_stroke", &FrameMatcher::add_stroke, py::arg("stroke"),
           "Appends a stroke to F(k); returns its position in F(k).")
      .def("set_current", [](FrameMatcher& f, const Keyframe& k) { f.set_current(k); }, py::arg("frame"))
      .def("set_current", [](FrameMatcher& f, const std::vector<Stroke>& s) { f.set_current(pointers(s)); },
           py::arg("strokes"), "Makes F(k) hold `strokes` (only the new ones are added when the rest is a prefix).")
      .def_property_readonly("source_stroke_count", &FrameMatcher::source_stroke_count)
      .def_property_readonly("current_stroke_count", &FrameMatcher::current_stroke_count)
      .def("result", [](FrameMatcher& f) { return f.result(); }, "The matching for the current state (a copy).");
  m.def("match_frames", [](const Keyframe& source, const Keyframe& current) { return match_frames(source, current); },
        py::arg("source"), py::arg("current"), "One-shot: the matching of current's strokes against source's.");

  bind_autocomplete(m);
  bind_document(m);
  bind_hint_job(m);
}
