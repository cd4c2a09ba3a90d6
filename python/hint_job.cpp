// HintJob: the hints of one frame computed on a C++ thread of the library's
// own, with no Python code running off the host's main thread.
//
// Why not a Python thread: Blender (3.4 at least) runs a bpy.ops operator
// called from Python with the GIL released, and the operator's C code calls
// back into Python (mode switches run the tool system's Python) without taking
// it again. With a second Python thread alive that back-call races it: a
// session parsed on a Python thread while a script toggled sculpt mode crashed
// Blender within a minute (PyDict_GetItemString from the mode switch, on the
// main thread, in blender/tests/test_threads.py without HintJob). The job's
// thread never touches the interpreter: it gets a copy of the text and hands
// back C++ values, turned into Python objects by result() on the caller's thread.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "autosculpt/autocomplete/edit_propagation.h"
#include "autosculpt/autocomplete/manipulation_hint.h"
#include "autosculpt/autocomplete/within_frame_hint.h"
#include "autosculpt/core/error.h"
#include "autosculpt/core/hints.h"
#include "autosculpt/io/session_io.h"
#include "autosculpt/predict/brush_predictor.h"
#include "autosculpt/predict/predictor.h"

namespace py = pybind11;
using namespace autosculpt;

namespace autosculpt_py {

namespace {

struct HintJobInput {
  std::string text, name;
  int frame = 0;
  bool across = true, within = false, propagation = false, manipulation = false;
};

struct HintJobOutput {
  std::optional<Hints> across;
  std::optional<Suggestion> propagation, within;
  std::optional<ManipulationHintResult> manipulation;
  double elapsed_ms = 0.0;
};

/// What the Python calls of the add-on's former worker did, in the same order
/// and with the same options (the bindings' defaults), so the hints are the
/// ones `autosculpt predict` gives on the same session.
HintJobOutput compute_hint_job(const HintJobInput& in) {
  const auto t0 = std::chrono::steady_clock::now();
  HintJobOutput out;
  const Session session = parse_session(in.text, in.name, ".", SessionReadOptions{});
  const int n = static_cast<int>(session.frames.size());
  if (in.frame < 0 || in.frame >= n)
    throw Error(in.name, "", "HintJob: frame position " + std::to_string(in.frame) + " is not in the session (" +
                                 std::to_string(n) + " frames)");
  const int cur = in.frame, src = cur - 1;
  if (in.across && src >= 0) {
    PredictOptions o;  // BrushPredictor()'s defaults in the bindings
    BrushPredictor p(brush_predictor_options(o));
    p.set_source(session.frames[static_cast<std::size_t>(src)]);
    out.across = p.predict(session.frames[static_cast<std::size_t>(cur)]);
  }
  if (in.propagation && src >= 0 && !session.frames[static_cast<std::size_t>(src)].strokes().empty()) {
    PropagationOptions o;
    o.deformation = PropagationOptions::Deformation::LocalSimilarity;
    out.propagation = propagate_to_frame(session, src, cur, o);
  }
  if (in.within && session.frames[static_cast<std::size_t>(cur)].strokes().size() >= 3) {
    WithinFrameHintOptions o;
    o.count = 1, o.min_elements = 3, o.place_on_surface = true;
    out.within = hint_within_frame(session, cur, o);
  }
  if (in.manipulation && cur >= 2) {
    ManipulationHintOptions o;
    o.use_acceleration = true;
    out.manipulation = manipulation_hint(session, cur, o);
  }
  out.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

/// Shared by the job object and its thread: the thread may outlive the
/// Python object (a job dropped unfinished is let run to its end, not joined).
struct HintJobState {
  HintJobInput input;
  std::mutex mutex;
  std::condition_variable cv;
  bool done = false;
  HintJobOutput output;
  std::exception_ptr error;
};

/// The jobs' threads still running: the interpreter's exit waits for them
/// (atexit, registered with the module), so none is still computing while the
/// process runs its static destructors.
struct RunningJobs {
  std::mutex mutex;
  std::condition_variable cv;
  int count = 0;
};
RunningJobs& running_jobs() {
  static RunningJobs* r = new RunningJobs;  // never destroyed: a thread may still signal it at exit
  return *r;
}

class HintJob {
public:
  explicit HintJob(HintJobInput in) : state_(std::make_shared<HintJobState>()) {
    state_->input = std::move(in);
    {
      std::lock_guard<std::mutex> lock(running_jobs().mutex);
      ++running_jobs().count;
    }
    try {
      std::thread([s = state_]() mutable {
        HintJobOutput out;
        std::exception_ptr err;
        try {
          out = compute_hint_job(s->input);
        } catch (...) {
          err = std::current_exception();
        }
        {
          std::lock_guard<std::mutex> lock(s->mutex);
          s->output = std::move(out);
          s->error = err;
          s->done = true;
          s->cv.notify_all();
        }
        s.reset();  // what the job holds goes before it counts as ended
        RunningJobs& r = running_jobs();
        std::lock_guard<std::mutex> lock(r.mutex);
        --r.count;
        r.cv.notify_all();
      }).detach();
    } catch (...) {  // no thread to be had: the job never ran
      std::lock_guard<std::mutex> lock(running_jobs().mutex);
      --running_jobs().count;
      throw;
    }
  }

  bool done() const {
    std::lock_guard<std::mutex> lock(state_->mutex);
    return state_->done;
  }

  /// Waits up to timeout_s seconds (negative: for ever) without the GIL; true when done.
  bool wait(double timeout_s) const {
    py::gil_scoped_release release;
    std::unique_lock<std::mutex> lock(state_->mutex);
    if (timeout_s < 0) {
      state_->cv.wait(lock, [this] { return state_->done; });
      return true;
    }
    return state_->cv.wait_for(lock, std::chrono::duration<double>(timeout_s), [this] { return state_->done; });
  }

  py::dict result() const {
    wait(-1.0);
    std::lock_guard<std::mutex> lock(state_->mutex);
    if (state_->error) std::rethrow_exception(state_->error);
    const HintJobOutput& o = state_->output;
    py::dict d;
    d["across"] = o.across ? py::cast(*o.across) : py::none();
    d["propagation"] = o.propagation ? py::cast(*o.propagation) : py::none();
    d["within"] = o.within ? py::cast(*o.within) : py::none();
    d["manipulation"] = o.manipulation ? py::cast(*o.manipulation) : py::none();
    d["elapsed_ms"] = o.elapsed_ms;
    return d;
  }

  int frame() const { return state_->input.frame; }

private:
  std::shared_ptr<HintJobState> state_;
};

}  // namespace

/// Waits up to timeout_s seconds for every running job; true when none runs.
bool wait_for_hint_jobs(double timeout_s) {
  py::gil_scoped_release release;
  RunningJobs& r = running_jobs();
  std::unique_lock<std::mutex> lock(r.mutex);
  return r.cv.wait_for(lock, std::chrono::duration<double>(timeout_s), [&r] { return r.count == 0; });
}

void bind_hint_job(py::module_& m) {
  py::class_<HintJob>(m, "HintJob",
                      "The hints of frame position `frame` of a session (JSON text), computed on a thread of\n"
                      "the library's own that runs no Python code: for hosts whose main thread must not\n"
                      "share the interpreter with another thread (Blender). The tools enabled run as\n"
                      "BrushPredictor() (set_source(frames[frame-1]), predict(frames[frame])),\n"
                      "propagate_to_frame(s, frame-1, frame), hint_within_frame(s, frame, count=1) (3 strokes\n"
                      "or more) and manipulation_hint(s, frame) (frame >= 2) do with their defaults.")
      .def(py::init([](const std::string& text, int frame, bool across, bool within, bool propagation,
                       bool manipulation, const std::string& name) {
             HintJobInput in;
             in.text = text, in.name = name, in.frame = frame;
             in.across = across, in.within = within, in.propagation = propagation, in.manipulation = manipulation;
             return std::make_unique<HintJob>(std::move(in));
           }),
           py::arg("text"), py::arg("frame"), py::arg("across") = true, py::arg("within") = false,
           py::arg("propagation") = false, py::arg("manipulation") = false, py::arg("name") = "<string>",
           "Starts the job at once; returns without waiting.")
      .def("done", &HintJob::done, "True once the job has finished (never blocks).")
      .def("wait", &HintJob::wait, py::arg("timeout") = -1.0,
           "Waits up to `timeout` seconds (negative: until done), without the GIL; True when done.")
      .def("result", &HintJob::result,
           "Waits until done; a dict: 'across' (Hints or None), 'propagation', 'within' (Suggestion\n"
           "or None), 'manipulation' (ManipulationHint or None), 'elapsed_ms'. Raises autosculpt.Error\n"
           "when the session or the frame is bad.")
      .def_property_readonly("frame", &HintJob::frame)
      .def("__repr__", [](const HintJob& j) {
        return std::string("<autosculpt.HintJob frame ") + std::to_string(j.frame()) +
               (j.done() ? ", done>" : ", running>");
      });
  m.def("wait_for_hint_jobs", &wait_for_hint_jobs, py::arg("timeout") = 10.0,
        "Waits up to `timeout` seconds until no HintJob runs; True when none does. Called at\n"
        "the interpreter's exit (atexit), so that no job computes while the process ends.");
  py::module_::import("atexit").attr("register")(py::cpp_function([] { wait_for_hint_jobs(10.0); }));
}

}  // namespace autosculpt_py
