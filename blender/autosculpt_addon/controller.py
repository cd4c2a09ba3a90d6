"""The add-on's runtime: the workflow of the tracked object, its hints, and the
library jobs that compute them after each stroke.

A job (autosculpt.HintJob) runs on a thread of the library's own that runs no
Python; Blender data and every Python object are only touched on the main
thread, by the timer poll().
"""
import json
import os
import time

import bpy
import numpy as np

from . import brushes
from .workflow import ShapeStore, Workflow, WorkflowError, _coords, mesh_arrays

try:
    import autosculpt as lib
    LIB_ERROR = None
except ImportError as e:  # shown in the panel
    lib = None
    LIB_ERROR = "the Python module 'autosculpt' was not found (%s): install the add-on zip made by " \
                "scripts/build-blender-addon.sh, or put build/python on PYTHONPATH" % e


DEBUG = bool(os.environ.get("AUTOSCULPT_DEBUG"))


class Hint:
    """One suggested stroke, object space: what the overlay draws and accept performs."""

    def __init__(self, tool, origin, brush, mode, radius, strength, positions, normals, pressures, radii,
                 source=None, confidence=1.0, invert=False):
        self.tool, self.origin = tool, origin
        self.invert = bool(invert)  # the source stroke's sign (the library has none)
        self.brush, self.mode = brush, mode
        self.radius, self.strength = float(radius), float(strength)
        self.positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
        self.normals = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
        self.pressures = np.asarray(pressures, dtype=np.float64).reshape(-1)
        self.radii = np.asarray(radii, dtype=np.float64).reshape(-1)
        self.source, self.confidence = source, float(confidence)


def _hints_of_suggestion(suggestion, tool, origin):
    out = []
    for s in suggestion.strokes:
        st = s.stroke
        out.append(Hint(tool, origin, lib.spec_name(st.brush), lib.spec_name(st.mode), st.radius, st.strength,
                        st.positions, st.normals, st.pressures, st.radii,
                        source=(s.provenance.source_strokes[0] if s.provenance.source_strokes else None),
                        confidence=s.confidence))
    return out


def start_hints(session_text, cur, tools):
    """Starts the library's hint job for frame position `cur` (see hints_of_job)."""
    return lib.HintJob(session_text, cur, across=bool(tools["across"]), within=bool(tools["within"]),
                       propagation=bool(tools["propagation"]), manipulation=bool(tools["manipulation"]),
                       name="<blender workflow>")


def hints_of_job(job, inverted=frozenset()):
    """Main thread: the hints of a finished HintJob as the overlay draws them.

    The job ran on a thread of the library's own that runs no Python: a Python
    thread beside Blender's main thread crashed Blender 3.4.1 (bpy.ops called
    from Python run without the GIL, and an operator's C code calling Python
    back, e.g. a mode switch, raced the thread; blender/tests/test_threads.py).
    The across-frame hints come from a fresh predictor per update: a function
    of the session alone, the ones `autosculpt predict` gives on the exported file.
    inverted: ids of the inverted strokes; a hint takes its source stroke's sign.
    """
    t0 = time.perf_counter()
    r = job.result()
    hints, info = [], {}
    h = r["across"]
    if h is not None:
        info["across_ms"] = h.elapsed_ms
        info["matches"] = [(m.stroke, m.source) for m in h.matches]
        for x in h.hints:
            hints.append(Hint("across", "hint", lib.spec_name(x.brush), lib.spec_name(x.mode), x.radius, x.strength,
                              x.positions, x.normals, x.pressures, x.radii, source=x.source,
                              confidence=x.confidence))
    if r["propagation"] is not None:
        hints += _hints_of_suggestion(r["propagation"], "propagation", "propagation")
    if r["within"] is not None:
        hints += _hints_of_suggestion(r["within"], "within", "hint")
    m = r["manipulation"]
    if m is not None:
        info["manipulation"] = np.array(m.start_to_suggested).tolist() if not m.suggestion.empty() else None
    for x in hints:
        x.invert = x.source in inverted
    info["compute_ms"] = r["elapsed_ms"] + (time.perf_counter() - t0) * 1000.0
    return hints, info


class Controller:
    """One per Blender session; tracks one object at a time."""

    def __init__(self):
        self.workflow = None
        self.hints = []
        self.info = {}
        self.error = LIB_ERROR
        self.last_update_ms = None  # stroke end -> hints ready, wall time
        self.updates = 0
        self.generation = 0
        self._job = None  # (generation, HintJob, json_ms, inverted): the one running
        self._pending = None  # the newest request made while it runs (the older ones are dropped)
        self._requested_at = None
        # Undo: the mesh right after each stroke recorded in this Blender session (stroke id ->
        # float32 coords), and the strokes an undo took back (for redo).
        self._after = {}
        self._redo = []

    # -- the tracked object
    def obj(self):
        if self.workflow is None:
            return None
        return bpy.data.objects.get(self.workflow.object_name)

    def flush_dyntopo(self):
        """Sculpt Mode with dyntopo keeps the sculpted topology in a BMesh of its own: the
        object's mesh data stays as it was when Sculpt Mode was entered. Blender's
        ed.flush_edits copies the BMesh into the mesh data (no undo step, dyntopo stays on;
        it does nothing during a stroke). True when it ran."""
        o = self.obj()
        if o is None or o.mode != 'SCULPT' or not o.use_dynamic_topology_sculpting:
            return False
        bpy.ops.ed.flush_edits()
        return True

    def store(self):
        o = self.obj()
        if o is None:
            raise WorkflowError("the tracked object %r is gone" % self.workflow.object_name)
        return ShapeStore(o)

    def start(self, obj, frame_index):
        if lib is None:
            raise WorkflowError(LIB_ERROR)
        if obj is None or obj.type != 'MESH':
            raise WorkflowError("select a mesh object to track (the active object has no mesh)")
        w = Workflow(obj.name)
        st = ShapeStore(obj)
        w.frames.append({"index": int(frame_index), "start": st.save("frame %d start" % frame_index),
                         "shape": st.save("frame %d" % frame_index), "strokes": []})
        w.current = 0
        self.workflow = w
        self.hints, self.info, self.error = [], {}, None
        self._after, self._redo = {}, []
        self.save()

    def save(self):
        if self.workflow is not None:
            self.workflow.save_to_blend()

    def load(self):
        self.workflow = Workflow.load_from_blend()
        self.hints, self.info = [], {}
        self._after, self._redo = {}, []
        self.error = LIB_ERROR

    # -- keyframes (object mode: callers switch)
    def save_current_shape(self):
        f = self.workflow.frame()
        f["shape"] = self.store().save("frame %d" % f["index"])

    def capture_start_if_fresh(self):
        """A frame's start shape is its shape right before its first stroke."""
        f = self.workflow.frame()
        if not f["strokes"]:
            self.flush_dyntopo()
            f["start"] = self.store().save("frame %d start" % f["index"])

    def add_keyframe(self, index):
        w = self.workflow
        if w.position_of(index) is not None:
            raise WorkflowError("frame %d is a keyframe already" % index)
        self.save_current_shape()
        st = self.store()
        f = {"index": int(index), "start": st.save("frame %d start" % index),
             "shape": st.save("frame %d" % index), "strokes": []}
        w.frames.append(f)
        w.frames.sort(key=lambda x: x["index"])
        w.current = w.position_of(index)
        self.hints = []
        self.save()

    def goto(self, pos):
        w = self.workflow
        if pos == w.current:
            return
        self.save_current_shape()
        w.current = pos
        self.store().load(w.frame()["shape"])
        self.hints = []
        self.save()
        self.request_update()

    # -- strokes
    def record(self, brush, radius, strength, samples, origin="manual", invert=False):
        t0 = time.perf_counter()
        st = self.workflow.add_stroke(brush, radius, strength, samples, origin, invert=invert)
        self.remember(st)
        self.save_current_shape()
        self.save()
        self.request_update()
        if DEBUG:
            print("[autosculpt] record %.1f ms" % ((time.perf_counter() - t0) * 1000.0), flush=True)
        return st

    # -- undo
    def remember(self, stroke):
        """Keeps the mesh as it is right after `stroke` (undo compares with it)."""
        o = self.obj()
        if o is not None:
            self._after[stroke["id"]] = _coords(o.data)
        self._redo = []

    def sync_with_mesh(self):
        """After an undo or redo: drops the recorded strokes the mesh no longer has, or brings
        back the ones a redo restored. True when the workflow changed."""
        w, o = self.workflow, self.obj()
        if w is None or o is None or not w.frames:
            return False
        self.flush_dyntopo()
        f = w.frame()
        co = _coords(o.data)

        def same(a):
            return a is not None and a.shape == co.shape and np.allclose(a, co, rtol=0, atol=1e-6)

        strokes = f["strokes"]
        if DEBUG:
            print("[autosculpt] undo/redo: mesh vs after-stroke shapes", [
                (s["id"], None if self._after.get(s["id"]) is None or self._after[s["id"]].shape != co.shape
                 else float(np.abs(self._after[s["id"]] - co).max())) for s in strokes], flush=True)
        if strokes and same(self._after.get(strokes[-1]["id"])):
            return False
        # undo: the mesh is as it was before stroke k (after stroke k-1, or the start shape)
        for k in range(len(strokes) - 1, -1, -1):
            if strokes[k]["id"] not in self._after:
                break  # recorded before this Blender session: no undo step of ours
            before = self._after.get(strokes[k - 1]["id"]) if k > 0 else self._start_coords(f)
            if same(before):
                dropped = strokes[k:]
                del strokes[k:]
                self._redo += [(w.current, s) for s in reversed(dropped)]
                self._changed()
                return True
        # redo: the mesh is as it was after one of the strokes undone (the stack's top is the
        # first of them); bring back the strokes up to that one, in their order
        hits = [i for i, (pos, st) in enumerate(self._redo) if pos == w.current and same(self._after.get(st["id"]))]
        if not hits:
            return False
        i = hits[-1]
        while len(self._redo) > i:
            strokes.append(self._redo.pop()[1])
        self._changed()
        return True

    def _start_coords(self, f):
        try:
            v, _ = self.store().arrays(f["start"])
        except WorkflowError:
            return None
        return v.astype(np.float32).ravel()

    def _changed(self):
        self.hints = []
        self.save_current_shape()
        self.save()
        self.request_update()

    # -- the session
    def session_dict(self, upto=None):
        self.flush_dyntopo()
        o = self.obj()
        shapes = self.workflow.gather_shapes(self.store(), mesh_arrays(o.data), upto)
        return self.workflow.session_dict(shapes)

    def request_update(self):
        """Snapshots the workflow (main thread) and starts a hint job (or keeps it for when
        the running one ends)."""
        if lib is None or self.workflow is None:
            return
        scene = bpy.context.scene
        tools = {"across": scene.autosculpt_across, "within": scene.autosculpt_within,
                 "propagation": scene.autosculpt_propagation, "manipulation": scene.autosculpt_manipulation}
        try:
            o = self.obj()
            if o is None:
                raise WorkflowError("the tracked object %r is gone" % self.workflow.object_name)
            shapes = self.workflow.gather_shapes(self.store(), mesh_arrays(o.data), self.workflow.current)
        except WorkflowError as e:
            self.error = str(e)
            return
        # The session text is made here, on the main thread: it fits poses with
        # numpy (BLAS); the job then runs only the library.
        t0 = time.perf_counter()
        try:
            text = json.dumps(self.workflow.session_dict(shapes))
        except Exception as e:  # shown in the panel, as the worker's errors are
            self.error = "autosculpt: %s" % e
            return
        json_ms = (time.perf_counter() - t0) * 1000.0
        inverted = self.workflow.inverted_ids()
        self.generation += 1
        self._requested_at = time.perf_counter()
        request = (self.generation, text, json_ms, inverted, self.workflow.current, tools)
        if self._job is None:
            self._start(request)
        else:
            self._pending = request  # only the newest request matters

    def _start(self, request):
        gen, text, json_ms, inverted, cur, tools = request
        try:
            self._job = (gen, start_hints(text, cur, tools), json_ms, inverted)
        except Exception as e:  # a library error: shown in the panel
            self._job = None
            if gen == self.generation:
                self.hints, self.info, self.error = [], {}, "autosculpt: %s" % e
                self._finish()

    def _finish(self):
        self.last_update_ms = (time.perf_counter() - self._requested_at) * 1000.0
        self._requested_at = None
        self.updates += 1

    def busy(self):
        return self._requested_at is not None

    def poll(self):
        """Main thread (a timer): takes a finished job, starts the pending request; True when hints changed."""
        if self._job is None or not self._job[1].done():
            return False
        gen, job, json_ms, inverted = self._job
        self._job = None
        changed = False
        if gen == self.generation:
            try:
                hints, info = hints_of_job(job, inverted)
                info["json_ms"] = json_ms
                if DEBUG:
                    print("[autosculpt] job: json %.1f ms, compute %.1f ms" % (json_ms, info["compute_ms"]), flush=True)
                self.hints, self.info, self.error = hints, info, None
            except Exception as e:  # a library error: shown in the panel
                self.hints, self.info, self.error = [], {}, "autosculpt: %s" % e
            self._finish()
            changed = True
        if self._pending is not None:
            request, self._pending = self._pending, None
            self._start(request)
        return changed


controller = Controller()
