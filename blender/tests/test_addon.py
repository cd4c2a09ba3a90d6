"""End-to-end test of the Blender add-on, run inside Blender under xvfb:

  xvfb-run -a blender --factory-startup --enable-event-simulate --python test_addon.py -- \
      --addons DIR --cli AUTOSCULPT --out DIR

Strokes are sculpted the way a user does: mouse events (Blender's event
simulation) go through the Sculpt keymap to the add-on's recording operator,
which runs Blender's brush_stroke. Exits 0 when every check passed.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time
import traceback

import bpy
import numpy as np
from bpy_extras import view3d_utils
from mathutils import Matrix, Quaternion, Vector

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
ap = argparse.ArgumentParser()
ap.add_argument("--addons", required=True)
ap.add_argument("--cli", required=True)
ap.add_argument("--out", required=True)
ap.add_argument("--screenshot", default="")
args = ap.parse_args(argv)
os.makedirs(args.out, exist_ok=True)
sys.path.insert(0, args.addons)

failures = []
t_start = time.monotonic()


def log(*a):
    print("[blender_addon]", *a, flush=True)


def check(cond, what):
    log(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)
    return cond


def view3d():
    win = bpy.context.window_manager.windows[0]
    for area in win.screen.areas:
        if area.type == 'VIEW_3D':
            for region in area.regions:
                if region.type == 'WINDOW':
                    return win, area, region


def override():
    win, area, region = view3d()
    return bpy.context.temp_override(window=win, area=area, region=region)


def yellow_pixels(path):
    img = bpy.data.images.load(path)
    px = np.array(img.pixels[:], dtype=np.float32).reshape(img.size[1], img.size[0], img.channels)
    bpy.data.images.remove(img)
    r, g, b = px[..., 0], px[..., 1], px[..., 2]
    return int(np.count_nonzero((r > 0.6) & (g > 0.45) & (b < 0.3) & (r - b > 0.4)))


def screenshot(name):
    path = os.path.join(args.out, name)
    with override():
        bpy.ops.screen.screenshot(filepath=path)
    return path


def stroke_events(win, region, points):
    """Yields while simulating a left-button drag through region points (x, y)."""
    x0, y0 = points[0]
    win.event_simulate('MOUSEMOVE', 'NOTHING', x=region.x + int(x0), y=region.y + int(y0))
    yield 0.1
    win.event_simulate('LEFTMOUSE', 'PRESS', x=region.x + int(x0), y=region.y + int(y0))
    yield 0.05
    for (x, y) in points[1:]:
        win.event_simulate('MOUSEMOVE', 'NOTHING', x=region.x + int(x), y=region.y + int(y))
        yield 0.02
    x1, y1 = points[-1]
    win.event_simulate('LEFTMOUSE', 'RELEASE', x=region.x + int(x1), y=region.y + int(y1))
    yield 0.5  # longer than the double-click time: the next press is a press


def project(region, rv3d, world_points):
    out = []
    for p in world_points:
        c = view3d_utils.location_3d_to_region_2d(region, rv3d, Vector(p))
        out.append((c.x, c.y))
    return out


def mesh_co(obj):
    co = np.empty(len(obj.data.vertices) * 3, dtype=np.float32)
    obj.data.vertices.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def wait_for_hints(controller, before):
    t0 = time.monotonic()
    while (controller.updates <= before or controller.busy()) and time.monotonic() - t0 < 30:
        yield 0.05


def scenario():
    import addon_utils
    addon_utils.enable("autosculpt_addon", default_set=True, handle_error=None)
    from autosculpt_addon.controller import controller, lib
    check(lib is not None, "the add-on imports the autosculpt module (%s)" % (controller.error or "ok"))

    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4, radius=1.0, location=(0.3, 0.0, 0.0))
    obj = bpy.context.active_object
    obj.name = "Blob"
    win, area, region = view3d()
    rv3d = area.spaces.active.region_3d
    rv3d.view_perspective = 'ORTHO'
    rv3d.view_rotation = Quaternion(Vector((1, 0, 0)), math.pi / 2)  # front view, looking along +y
    rv3d.view_location = obj.location
    rv3d.view_distance = 3.0
    area.spaces.active.overlay.show_overlays = True
    yield 0.2

    # the panel's error before tracking: not in sculpt mode is fine, tracking needs a mesh
    with override():
        bpy.ops.autosculpt.track()
        bpy.ops.object.mode_set(mode='SCULPT')
    brush = bpy.context.tool_settings.sculpt.brush
    check(brush.sculpt_tool == 'DRAW', "the active brush is Draw")
    bpy.context.tool_settings.unified_paint_settings.size = 30
    yield 0.3
    for _ in range(3):  # the pointer enters the viewport
        win.event_simulate('MOUSEMOVE', 'NOTHING', x=region.x + region.width // 2, y=region.y + region.height // 2)
        yield 0.05
    # Under event simulation Blender drops the first press after entering sculpt mode
    # (without the add-on too): a drag in an empty corner, which brushes nothing.
    yield from stroke_events(win, region, [(20 + 5 * i, 20) for i in range(4)])
    check(not controller.workflow.frames[0]["strokes"], "a drag off the mesh records no stroke")

    # keyframe 0: four horizontal strokes across the front of the sphere
    mw = obj.matrix_world
    heights = [-0.45, -0.15, 0.15, 0.45]
    for h in heights:
        xs = np.linspace(-0.5, 0.5, 14)
        world = [mw @ Vector((x, -math.sqrt(max(1 - x * x - h * h, 0.0)), h)) for x in xs]
        yield from stroke_events(win, region, project(region, rv3d, world))
    w = controller.workflow
    f0 = w.frames[0]
    check(len(f0["strokes"]) == 4, "keyframe 0 recorded 4 strokes (got %d)" % len(f0["strokes"]))
    ok_samples = all(len(s["samples"]) >= 8 for s in f0["strokes"])
    check(ok_samples, "every recorded stroke has >= 8 samples")
    radii = [np.linalg.norm(np.array(x["p"])) for s in f0["strokes"] for x in s["samples"]]
    check(bool(radii) and 0.9 < min(radii) and max(radii) < 1.3,
          "recorded samples lie on the sphere, object space (|p| in %.3f..%.3f)" % (min(radii or [0]), max(radii or [0])))
    check(all(s["brush"] == "draw" and s["origin"] == "manual" for s in f0["strokes"]), "strokes are manual draw strokes")
    zs = [np.mean([x["p"][2] for x in s["samples"]]) for s in f0["strokes"]]
    check(all(abs(z - h) < 0.08 for z, h in zip(zs, heights)), "strokes are at the brushed heights %s" % np.round(zs, 3))
    yield from wait_for_hints(controller, 0)
    check(controller.hints == [], "no across-frame hints in the first keyframe")
    shot0 = screenshot("no_hints.png")

    # keyframe 1 at frame 10, after rotating the shape 20 degrees about z
    bpy.context.scene.frame_set(10)
    with override():
        bpy.ops.autosculpt.add_keyframe()
        bpy.ops.object.mode_set(mode='OBJECT')
    R = Matrix.Rotation(math.radians(20), 4, 'Z')
    obj.data.transform(R)
    obj.data.update()
    with override():
        bpy.ops.object.mode_set(mode='SCULPT')
    yield 0.2
    check(len(w.frames) == 2 and w.current == 1, "keyframe 1 added and current")
    # re-brush the first and the third stroke where they are now
    for s in (f0["strokes"][0], f0["strokes"][2]):
        pts = [mw @ (R @ Vector(x["p"])) for x in s["samples"]]
        yield from stroke_events(win, region, project(region, rv3d, pts))
    check(len(w.frames[1]["strokes"]) == 2, "keyframe 1 recorded 2 strokes")
    before = controller.updates
    yield from wait_for_hints(controller, before - 1)
    hints = [h for h in controller.hints if h.tool == "across"]
    ids = [s["id"] for s in f0["strokes"]]
    check(sorted(h.source for h in hints) == [ids[1], ids[3]], "across-frame hints for the strokes not redone: %s"
          % [h.source for h in hints])
    for h in hints:
        src = next(s for s in f0["strokes"] if s["id"] == h.source)
        truth = np.array([list(R.to_3x3() @ Vector(x["p"])) for x in src["samples"]])
        d = np.linalg.norm(h.positions[:, None, :] - truth[None, :, :], axis=2).min(axis=1)
        check(d.mean() < src["radius"], "hint for %d lies on the rotated source stroke (mean %.4f < radius %.4f)"
              % (h.source, d.mean(), src["radius"]))
    check(controller.last_update_ms is not None and controller.last_update_ms > 0,
          "update time measured: %.1f ms" % (controller.last_update_ms or -1))
    for _ in range(3):
        overlay_redraw()
        yield 0.1
    shot1 = screenshot("hints.png")
    y0, y1 = yellow_pixels(shot0), yellow_pixels(shot1)
    check(y0 < 50 and y1 > 500, "viewport shows yellow hints (yellow pixels: %d without, %d with)" % (y0, y1))
    if args.screenshot:
        img = bpy.data.images.load(shot1)
        img.scale(img.size[0] // 2, img.size[1] // 2)
        img.filepath_raw = args.screenshot
        img.file_format = 'PNG'
        img.save()

    with open(os.path.join(args.out, "addon_hints.json"), "w") as f:
        json.dump([{"source": h.source, "p": h.positions.tolist()} for h in hints], f)
    # export, validate, predict with the CLI: same hints
    session_path = os.path.join(args.out, "blob.autosculpt.json")
    with override():
        bpy.ops.autosculpt.export_session(filepath=session_path)
    v = subprocess.run([args.cli, "validate", session_path], capture_output=True, text=True)
    check(v.returncode == 0, "autosculpt validate accepts the export (%s)" % (v.stderr.strip() or v.stdout.strip()))
    p = subprocess.run([args.cli, "predict", session_path, "--frame", "10"], capture_output=True, text=True)
    check(p.returncode == 0, "autosculpt predict runs (%s)" % p.stderr.strip())
    if p.returncode == 0:
        cli = json.loads(p.stdout)["hints"]
        same = [x["source"] for x in cli] == [h.source for h in hints] and all(
            np.allclose(np.array([s["p"] for s in x["samples"]]), h.positions, atol=1e-9, rtol=0)
            for x, h in zip(cli, hints))
        diff = max((np.abs(np.array([s["p"] for s in x["samples"]]) - h.positions).max()
                    for x, h in zip(cli, hints) if len(x["samples"]) == len(h.positions)), default=-1)
        check(same, "autosculpt predict gives the add-on's hints (sources %s, max difference %g)"
              % ([x["source"] for x in cli], diff))

    # accept all: real sculpt strokes, recorded with origin hint
    co_pre = mesh_co(obj)
    with override():
        r = bpy.ops.autosculpt.accept()
    check(r == {'FINISHED'}, "accept finished")
    co_post = mesh_co(obj)
    fr1 = w.frames[1]["strokes"]
    check(len(fr1) == 4 and [s["origin"] for s in fr1[2:]] == ["hint", "hint"],
          "keyframe 1 has the 2 accepted strokes with origin hint")
    moved = np.linalg.norm(co_post - co_pre, axis=1)
    far = np.ones(len(co_pre), dtype=bool)
    for h in hints:
        dist = np.linalg.norm(co_pre[:, None, :] - h.positions[None, :, :], axis=2).min(axis=1)
        near = dist < 0.5 * h.radius
        far &= dist > 1.5 * h.radius
        check(near.any() and moved[near].min() > 1e-3,
              "the accepted stroke for %d moved the mesh under it (min %.4f)" % (h.source, moved[near].min()))
    check(far.any() and moved[far].max() < 1e-6, "the mesh away from the hints did not move (max %.2g)"
          % moved[far].max())
    yield from wait_for_hints(controller, controller.updates)
    check(not [h for h in controller.hints if h.tool == "across"], "no across-frame hints left after accepting")

    # the workflow survives save and reopen
    blend = os.path.join(args.out, "blob.blend")
    n_before = [len(f["strokes"]) for f in w.frames]
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    bpy.ops.wm.open_mainfile(filepath=blend)
    yield 0.3
    w2 = controller.workflow
    check(w2 is not None and [len(f["strokes"]) for f in w2.frames] == n_before and w2.current == 1,
          "the reopened .blend continues the workflow (%s)" % (None if w2 is None else [len(f["strokes"]) for f in w2.frames]))


def overlay_redraw():
    from autosculpt_addon import overlay
    overlay.redraw_views()


_gen = None


def tick():
    global _gen
    try:
        if _gen is None:
            _gen = scenario()
        return next(_gen)
    except StopIteration:
        pass
    except Exception:
        traceback.print_exc()
        failures.append("exception")
    log("%d failures, %.1f s" % (len(failures), time.monotonic() - t_start))
    sys.stdout.flush()
    os._exit(1 if failures else 0)


bpy.app.timers.register(tick, first_interval=0.5, persistent=True)
