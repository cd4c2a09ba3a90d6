"""Blender and the library's threads: hint jobs run while Python switches modes.

  xvfb-run -a blender --factory-startup --python test_threads.py -- \
      --addons DIR --session FILE [--seconds 20] [--python-thread]

Blender 3.4.1 runs a bpy.ops operator called from Python with the GIL released,
and an operator's C code that calls Python back (a mode switch runs the tool
system's Python) does not take it again. Any second Python thread then races
the main thread: with --python-thread (a Python thread parsing the session in a
loop, what the add-on's worker did before autosculpt.HintJob) Blender crashed
within a minute in every run (a segfault in PyDict_GetItemString under
mode_set). The add-on's jobs run on a library thread that runs no Python: this
loop must survive, and every job must give the same hints.
"""
import argparse
import faulthandler
import json
import os
import sys
import threading
import time

faulthandler.enable(all_threads=True)  # a crash names the thread it happened on

import bpy  # noqa: E402
from mathutils import Matrix  # noqa: E402

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
ap = argparse.ArgumentParser()
ap.add_argument("--addons", required=True)
ap.add_argument("--session", required=True)
ap.add_argument("--seconds", type=float, default=20.0)
ap.add_argument("--python-thread", action="store_true")
args = ap.parse_args(argv)
sys.path.insert(0, args.addons)

import addon_utils  # noqa: E402

addon_utils.enable("autosculpt_addon", default_set=True, handle_error=None)
from autosculpt_addon.controller import lib, start_hints  # noqa: E402
from autosculpt_addon.workflow import ShapeStore  # noqa: E402


def log(*a):
    print("[blender_threads]", *a, flush=True)


if lib is None:
    log("FAIL the add-on found no autosculpt module")
    os._exit(1)
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)
bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4, radius=1.0)
obj = bpy.context.active_object
obj.name = "Blob"
store = ShapeStore(obj)
text = open(args.session).read()
tools = {"across": True, "within": True, "propagation": False, "manipulation": False}
reference = lib.HintJob(text, 1, within=True).result()
ref_sources = [h.source for h in reference["across"].hints]
stop = False
parses = [0]


def python_worker():  # the old design, to show the crash (never in ctest)
    while not stop:
        lib.parse_session(text, name="x")
        parses[0] += 1


if args.python_thread:
    threading.Thread(target=python_worker, daemon=True).start()

state = {"ticks": 0, "jobs": 0, "bad": 0, "job": None}
t0 = time.monotonic()


def tick():
    state["ticks"] += 1
    job = state["job"]
    if not args.python_thread and (job is None or job.done()):
        if job is not None:
            r = job.result()
            state["jobs"] += 1
            if [h.source for h in r["across"].hints] != ref_sources or r["within"] is None:
                state["bad"] += 1
        state["job"] = start_hints(text, 1, tools)
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == 'VIEW_3D')
    region = next(r for r in area.regions if r.type == 'WINDOW')
    with bpy.context.temp_override(window=win, area=area, region=region):
        bpy.ops.object.mode_set(mode='OBJECT')
        store.save("frame %d" % (state["ticks"] % 5))  # objects and shape keys made and removed, as the add-on does
        obj.data.transform(Matrix.Rotation(0.1, 4, 'Z'))
        obj.data.update()
        bpy.ops.object.mode_set(mode='SCULPT')
    if time.monotonic() - t0 < args.seconds:
        return 0.01
    ok = state["ticks"] >= 50 and (args.python_thread or (state["jobs"] >= 5 and state["bad"] == 0))
    log("%s %d mode switches, %d hint jobs (%d gave other hints), %d Python-thread parses, %.1f s"
        % ("ok  " if ok else "FAIL", state["ticks"], state["jobs"], state["bad"], parses[0], time.monotonic() - t0))
    os._exit(0 if ok else 1)


bpy.app.timers.register(tick, first_interval=0.5)
