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
ap.add_argument("--scenario", choices=["main", "dyntopo"], default="main")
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


def stroke_events(win, region, points, ctrl=False):
    """Yields while simulating a left-button drag through region points (x, y), Ctrl held if ctrl."""
    x0, y0 = points[0]
    if ctrl:
        win.event_simulate('LEFT_CTRL', 'PRESS', x=region.x + int(x0), y=region.y + int(y0), ctrl=True)
        yield 0.02
    win.event_simulate('MOUSEMOVE', 'NOTHING', x=region.x + int(x0), y=region.y + int(y0), ctrl=ctrl)
    yield 0.1
    win.event_simulate('LEFTMOUSE', 'PRESS', x=region.x + int(x0), y=region.y + int(y0), ctrl=ctrl)
    yield 0.05
    for (x, y) in points[1:]:
        win.event_simulate('MOUSEMOVE', 'NOTHING', x=region.x + int(x), y=region.y + int(y), ctrl=ctrl)
        yield 0.02
    x1, y1 = points[-1]
    win.event_simulate('LEFTMOUSE', 'RELEASE', x=region.x + int(x1), y=region.y + int(y1), ctrl=ctrl)
    if ctrl:
        yield 0.02
        win.event_simulate('LEFT_CTRL', 'RELEASE', x=region.x + int(x1), y=region.y + int(y1))
    yield 0.5  # longer than the double-click time: the next press is a press


def key(win, region, k, **mods):
    """A key press and release with the pointer in the viewport (e.g. key(win, region, 'Z', ctrl=True))."""
    x, y = region.x + region.width // 2, region.y + region.height // 2
    win.event_simulate(k, 'PRESS', x=x, y=y, **mods)
    win.event_simulate(k, 'RELEASE', x=x, y=y, **mods)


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

    # keyframe 0: four horizontal strokes across the front of the sphere, the last with Ctrl (invert)
    mw = obj.matrix_world
    heights = [-0.45, -0.15, 0.15, 0.45]
    co_sphere = mesh_co(obj)
    for k, h in enumerate(heights):
        yield from stroke_events(win, region, project(region, rv3d, front_row(mw, h)), ctrl=(k == 3))
    w = controller.workflow
    f0 = w.frames[0]
    check(len(f0["strokes"]) == 4, "keyframe 0 recorded 4 strokes (got %d)" % len(f0["strokes"]))
    ok_samples = all(len(s["samples"]) >= 8 for s in f0["strokes"])
    check(ok_samples, "every recorded stroke has >= 8 samples")
    radii = [np.linalg.norm(np.array(x["p"])) for s in f0["strokes"] for x in s["samples"]]
    check(bool(radii) and 0.9 < min(radii) and max(radii) < 1.3,
          "recorded samples lie on the sphere, object space (|p| in %.3f..%.3f)" % (min(radii or [0]), max(radii or [0])))
    check(all(s["brush"] == "draw" and s["origin"] == "manual" for s in f0["strokes"]), "strokes are manual draw strokes")
    check([bool(s.get("invert")) for s in f0["strokes"]] == [False, False, False, True],
          "only the Ctrl stroke is recorded inverted: %s" % [bool(s.get("invert")) for s in f0["strokes"]])
    co0 = mesh_co(obj)
    out0 = [normal_push(co_sphere, co0, np.array([x["p"] for x in s["samples"]]), s["radius"]) for s in f0["strokes"]]
    check(all(d > 1e-3 for d in out0[:3]) and out0[3] < -1e-3,
          "the draw strokes pushed the sphere out, the Ctrl stroke in (%s)" % np.round(out0, 4))
    zs = [np.mean([x["p"][2] for x in s["samples"]]) for s in f0["strokes"]]
    check(all(abs(z - h) < 0.08 for z, h in zip(zs, heights)), "strokes are at the brushed heights %s" % np.round(zs, 3))
    yield from wait_for_hints(controller, 0)
    check(controller.hints == [], "no across-frame hints in the first keyframe")
    shot0 = screenshot("no_hints.png")

    # within-frame hint (the panel's checkbox): the next stroke of the row, as the library predicts it
    scene = bpy.context.scene
    before = controller.updates
    scene.autosculpt_within = True
    yield from wait_for_hints(controller, before)
    within = [h for h in controller.hints if h.tool == "within"]
    check(len(within) == 1, "within-frame hint after 4 strokes in a row: %d hint" % len(within))
    wpath = os.path.join(args.out, "frame0.autosculpt.json")
    with override():
        bpy.ops.autosculpt.export_session(filepath=wpath)
    cli = run_cli("hint-within", wpath, "--frame", str(f0["index"]))
    check(cli is not None and same_hints(cli["hints"], within),
          "autosculpt hint-within gives the add-on's within-frame hint (sources %s / %s)"
          % (cli and [x["source"] for x in cli["hints"]], [h.source for h in within]))
    if within:
        zw = float(np.mean(within[0].positions[:, 2]))
        check(zw > 0.6 or zw < -0.6, "the within-frame hint continues the row beyond its ends (z %.3f)" % zw)
    # accept it (Alt+A), then undo it (Ctrl+Z): the stroke goes from the workflow too
    co_a = mesh_co(obj)
    key(win, region, 'A', alt=True)
    yield 0.3
    check(len(f0["strokes"]) == 5 and f0["strokes"][-1]["origin"] == "hint",
          "Alt+A performed the within-frame hint (%d strokes)" % len(f0["strokes"]))
    co_b = mesh_co(obj)
    check(np.abs(co_b - co_a).max() > 1e-3, "the accepted within-frame hint moved the mesh")
    log("before undo: mesh vs after stroke 4 %.3g" % np.abs(mesh_co(obj) - co_a).max())
    key(win, region, 'Z', ctrl=True)
    yield 0.3
    log("after undo: mesh vs after stroke 4 %.3g, vs accepted %.3g" % (np.abs(mesh_co(obj) - co_a).max(), np.abs(mesh_co(obj) - co_b).max()))
    check(len(f0["strokes"]) == 4 and np.allclose(mesh_co(obj), co_a, atol=1e-6),
          "Ctrl+Z took the accepted stroke back from the mesh and the workflow (%d strokes)" % len(f0["strokes"]))
    scene.autosculpt_within = False
    yield from wait_for_hints(controller, controller.updates)

    # undo and redo of a manual stroke
    n0 = [s["id"] for s in f0["strokes"]]
    yield from stroke_events(win, region, project(region, rv3d, front_row(mw, 0.0)))
    co_c = mesh_co(obj)
    check(len(f0["strokes"]) == 5 and np.abs(co_c - co_a).max() > 1e-3, "a fifth stroke recorded")
    key(win, region, 'Z', ctrl=True)
    yield 0.3
    check([s["id"] for s in f0["strokes"]] == n0 and np.allclose(mesh_co(obj), co_a, atol=1e-6),
          "Ctrl+Z removed the stroke from the mesh and the workflow (%d strokes)" % len(f0["strokes"]))
    key(win, region, 'Z', ctrl=True, shift=True)
    yield 0.3
    check(len(f0["strokes"]) == 5 and np.allclose(mesh_co(obj), co_c, atol=1e-6),
          "Ctrl+Shift+Z brought it back (%d strokes)" % len(f0["strokes"]))
    key(win, region, 'Z', ctrl=True)
    yield 0.3
    check([s["id"] for s in f0["strokes"]] == n0, "Ctrl+Z removed it again")
    yield from wait_for_hints(controller, controller.updates)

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
    check([h.invert for h in sorted(hints, key=lambda h: h.source)] == [False, True],
          "the hint of the Ctrl stroke is inverted, the other not")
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
    push = {h.source: normal_push(co_pre, co_post, h.positions, h.radius) for h in hints}
    check(push.get(ids[1], 0) > 1e-3 and push.get(ids[3], 0) < -1e-3,
          "the accepted hint of the draw stroke pushed out, of the Ctrl stroke in (%s)" % push)
    check([bool(s.get("invert")) for s in fr1[2:]] == [h.invert for h in hints],
          "the accepted strokes are recorded with their hints' sign")
    yield from wait_for_hints(controller, controller.updates)
    check(not [h for h in controller.hints if h.tool == "across"], "no across-frame hints left after accepting")

    # interpolation (the panel's In-betweens count and Interpolate button) against the library
    scene.autosculpt_interpolation_count = 3
    s1 = os.path.join(args.out, "frame1.autosculpt.json")
    with override():
        bpy.ops.autosculpt.export_session(filepath=s1)
        r = bpy.ops.autosculpt.interpolate()
    check(r == {'FINISHED'}, "Interpolate finished")
    mids = sorted((o for o in bpy.data.objects if o.name.startswith("AS.Blob.inbetween.")), key=lambda o: o.name)
    with open(s1) as f:
        ref = lib.interpolate(lib.parse_session(f.read()), 0, 1, 3)
    check(len(mids) == 3 and len(ref) == 3, "3 in-between objects (%d), the library makes %d" % (len(mids), len(ref)))
    k0, k1 = np.array(controller.store().arrays(w.frames[0]["shape"])[0]), mesh_co(obj)
    for o, b in zip(mids, ref):
        v = mesh_co(o)
        ok = v.shape == b.mesh.vertices.shape and np.allclose(v, b.mesh.vertices, atol=1e-5)
        check(ok, "in-between t=%.2f equals autosculpt's interpolate" % b.t)
        d0, d1 = nearest_mean(v, k0), nearest_mean(v, k1)
        check(d0 > 1e-3 and d1 > 1e-3, "in-between t=%.2f (%d vertices) lies between the keyframes (%d), not on "
              "one (mean nearest distances %.4f, %.4f)" % (b.t, len(v), len(k0), d0, d1))

    # keyframe 2: the manipulation hint continues the 20 degree turn of keyframe 1 (the export
    # writes keyframe 1 as a copy of keyframe 0 and a rotation); Apply poses the new keyframe
    scene.autosculpt_across = False
    scene.frame_set(20)
    with override():
        bpy.ops.autosculpt.add_keyframe()
    before = controller.updates
    scene.autosculpt_manipulation = True
    yield from wait_for_hints(controller, before)
    m = controller.info.get("manipulation")
    check(m is not None and np.allclose(np.array(m)[:3, :3], np.array(R.to_3x3()), atol=1e-3),
          "the manipulation hint suggests the 20 degree turn again (%s)" % (None if m is None else np.round(m, 3).tolist()))
    sm = os.path.join(args.out, "frame2_start.autosculpt.json")
    with override():
        bpy.ops.autosculpt.export_session(filepath=sm)
    with open(sm) as f:
        ref = lib.manipulation_hint(lib.parse_session(f.read()), 2)
    check(m is not None and np.allclose(np.array(ref.start_to_suggested), np.array(m), atol=1e-12),
          "autosculpt's manipulation_hint on the export gives the same map")
    co_s = mesh_co(obj)
    with override():
        r = bpy.ops.autosculpt.apply_manipulation() if m is not None else None
    co_m = mesh_co(obj)
    check(np.abs(co_m - co_s).max() > 0.1, "Apply Manipulation Hint moved the mesh (max %.3f)" % np.abs(co_m - co_s).max())
    check(r == {'FINISHED'} and bpy.context.mode == 'SCULPT' and np.allclose(co_m, ref.initial_shape.vertices, atol=1e-5),
          "Apply Manipulation Hint posed the keyframe as the library's initial shape (max %.2g)"
          % np.abs(co_m - np.asarray(ref.initial_shape.vertices)).max())
    scene.autosculpt_manipulation = False

    # propagation at keyframe 2: the strokes of keyframe 1, deformed
    before = controller.updates
    scene.autosculpt_propagation = True
    yield from wait_for_hints(controller, before)
    prop = [h for h in controller.hints if h.tool == "propagation"]
    src1 = {s["id"]: s for s in w.frames[1]["strokes"]}
    check(sorted(h.source for h in prop) == sorted(src1), "propagation hints every stroke of keyframe 1: %s"
          % [h.source for h in prop])
    s2 = os.path.join(args.out, "frame2.autosculpt.json")
    with override():
        bpy.ops.autosculpt.export_session(filepath=s2)
    with open(s2) as f:
        sg = lib.propagate_to_frame(lib.parse_session(f.read()), 1, 2)
    refp = [x.stroke for x in sg.strokes]
    check(len(refp) == len(prop) and all(np.allclose(np.asarray(a.positions), h.positions, atol=1e-9)
                                         for a, h in zip(refp, prop)),
          "the add-on's propagation equals autosculpt's propagate_to_frame")
    check(all(h.invert == bool(src1[h.source].get("invert")) for h in prop if h.source in src1),
          "propagated hints keep their source's sign")
    for h in prop:
        truth = np.array([list(R.to_3x3() @ Vector(x["p"])) for x in src1[h.source]["samples"]]) if h.source in src1 else None
        if truth is not None:
            d = np.linalg.norm(h.positions[:, None, :] - truth[None, :, :], axis=2).min(axis=1)
            check(d.mean() < src1[h.source]["radius"], "propagated %d lies on the rotated stroke (mean %.4f)"
                  % (h.source, d.mean()))
    with override():
        r = bpy.ops.autosculpt.accept()
    fr2 = w.frames[2]["strokes"]
    check(r == {'FINISHED'} and len(fr2) == len(prop) and all(s["origin"] == "propagation" for s in fr2),
          "accepting performed the propagated strokes (origin propagation, %d)" % len(fr2))
    scene.autosculpt_propagation = False

    # the workflow survives save and reopen
    blend = os.path.join(args.out, "blob.blend")
    n_before = [len(f["strokes"]) for f in w.frames]
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    bpy.ops.wm.open_mainfile(filepath=blend)
    yield 0.3
    w2 = controller.workflow
    check(w2 is not None and [len(f["strokes"]) for f in w2.frames] == n_before and w2.current == 2,
          "the reopened .blend continues the workflow (%s)" % (None if w2 is None else [len(f["strokes"]) for f in w2.frames]))


def surface_distance(co, tris, points):
    """Distance of each point to the triangle mesh (co, tris), via a BVH tree."""
    from mathutils.bvhtree import BVHTree
    tree = BVHTree.FromPolygons([tuple(v) for v in co], [tuple(int(i) for i in t) for t in tris])
    return np.array([(tree.find_nearest(Vector(p))[3]) for p in points])


def flushed_surface(obj):
    """The sculpted surface as dyntopo has it now (the test's own flush), object space."""
    with override():
        bpy.ops.ed.flush_edits()
    m = obj.data
    m.calc_loop_triangles()
    t = np.empty(len(m.loop_triangles) * 3, dtype=np.int32)
    m.loop_triangles.foreach_get("vertices", t)
    return mesh_co(obj), t.reshape(-1, 3)


def dyntopo_scenario():
    """Dyntopo: the keyframe's new topology, samples on the new surface, across-frame hints."""
    import addon_utils
    addon_utils.enable("autosculpt_addon", default_set=True, handle_error=None)
    from autosculpt_addon.controller import controller, lib
    check(lib is not None, "the add-on imports the autosculpt module (%s)" % (controller.error or "ok"))
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3, radius=1.0, location=(0.3, 0.0, 0.0))
    obj = bpy.context.active_object
    obj.name = "Blob"
    win, area, region = view3d()
    rv3d = area.spaces.active.region_3d
    rv3d.view_perspective = 'ORTHO'
    rv3d.view_rotation = Quaternion(Vector((1, 0, 0)), math.pi / 2)
    rv3d.view_location = obj.location
    rv3d.view_distance = 3.0
    yield 0.2
    n_sphere = len(obj.data.vertices)
    co_sphere, tri_sphere = flushed_surface(obj)
    with override():
        bpy.ops.autosculpt.track()
        bpy.ops.object.mode_set(mode='SCULPT')
        bpy.ops.sculpt.dynamic_topology_toggle()
    check(obj.use_dynamic_topology_sculpting, "dyntopo is on")
    ts = bpy.context.tool_settings
    ts.sculpt.detail_size = 6.0  # pixels (relative detail): the strokes subdivide the sphere
    ts.unified_paint_settings.size = 40
    yield 0.3
    for _ in range(3):
        win.event_simulate('MOUSEMOVE', 'NOTHING', x=region.x + region.width // 2, y=region.y + region.height // 2)
        yield 0.05
    yield from stroke_events(win, region, [(20 + 5 * i, 20) for i in range(4)])  # the dropped first press
    w = controller.workflow
    f0 = w.frames[0]
    mw = obj.matrix_world
    heights = [-0.4, 0.0, 0.4]
    before = (co_sphere, tri_sphere)
    counts = []
    for k, h in enumerate(heights):
        yield from stroke_events(win, region, project(region, rv3d, front_row(mw, h)))
        check(len(f0["strokes"]) == k + 1, "dyntopo stroke %d recorded (%d strokes)" % (k, len(f0["strokes"])))
        if len(f0["strokes"]) != k + 1:
            return
        n_addon = len(obj.data.vertices)  # as the add-on left the mesh data
        after = flushed_surface(obj)
        counts.append(len(after[0]))
        pts = np.array([x["p"] for x in f0["strokes"][-1]["samples"]])
        d_new = surface_distance(after[0], after[1], pts)
        d_old = surface_distance(before[0], before[1], pts)
        d_stale = surface_distance(co_sphere, tri_sphere, pts)
        check(n_addon == len(after[0]), "after stroke %d the add-on's mesh data has the sculpted topology (%d / %d "
              "vertices)" % (k, n_addon, len(after[0])))
        check(len(pts) >= 8 and d_new.max() < 1e-3 and d_old.mean() > 2e-3 and d_stale.mean() > 2e-3,
              "stroke %d: %d samples on the sculpted surface (max %.2g; mean to the surface before the stroke %.4f, "
              "to the sphere %.4f)" % (k, len(pts), d_new.max(), d_old.mean(), d_stale.mean()))
        before = after
    check(counts and counts[-1] != n_sphere, "dyntopo changed the vertex count: %d -> %s" % (n_sphere, counts))
    # the keyframe's shape: a mesh of its own with the sculpted topology (as the add-on stored it)
    shape = f0["shape"]
    stored = bpy.data.meshes.get(shape["name"]) if shape["kind"] == "mesh" else None
    check(stored is not None and len(stored.vertices) == counts[-1] and np.allclose(
        controller.store().arrays(shape)[0], before[0], atol=1e-6),
        "keyframe 0 is stored as mesh %r with the sculpted %d vertices (%s)"
        % (shape["name"], counts[-1], stored and len(stored.vertices)))
    yield from wait_for_hints(controller, controller.updates - 1)

    # keyframe 1: dyntopo stays on, re-brush the first stroke; the other two are hinted
    bpy.context.scene.frame_set(10)
    with override():
        bpy.ops.autosculpt.add_keyframe()
    yield 0.2
    check(len(w.frames) == 2 and w.current == 1 and bpy.context.mode == 'SCULPT' and obj.use_dynamic_topology_sculpting,
          "keyframe 1 added, Sculpt Mode and dyntopo on again")
    start1 = w.frames[1]["start"]
    check(start1["kind"] == "mesh" and len(controller.store().arrays(start1)[0]) == counts[-1],
          "keyframe 1 starts as a mesh with keyframe 0's %d vertices" % counts[-1])
    before = flushed_surface(obj)
    ids = [s["id"] for s in f0["strokes"]]
    n_up = controller.updates
    pts = [mw @ Vector(x["p"]) for x in f0["strokes"][0]["samples"]]
    yield from stroke_events(win, region, project(region, rv3d, pts))
    fr1 = w.frames[1]["strokes"]
    check(len(fr1) == 1, "keyframe 1 recorded the stroke (%d)" % len(fr1))
    after = flushed_surface(obj)
    if fr1:
        d_new = surface_distance(after[0], after[1], np.array([x["p"] for x in fr1[0]["samples"]]))
        check(d_new.max() < 1e-3, "keyframe 1's stroke lies on its sculpted surface (max %.2g)" % d_new.max())
    yield from wait_for_hints(controller, n_up)
    hints = [h for h in controller.hints if h.tool == "across"]
    check(sorted(h.source for h in hints) == ids[1:], "across-frame hints for the strokes not redone: %s (of %s)"
          % ([h.source for h in hints], ids))
    session_path = os.path.join(args.out, "dyntopo.autosculpt.json")
    with override():
        bpy.ops.autosculpt.export_session(filepath=session_path)
    with open(session_path) as f:
        sess = json.load(f)
    nv = [len(fr["mesh"]["positions"]) // 3 for fr in sess["frames"]]
    check(nv == [counts[-1], len(after[0])], "the export's keyframe meshes have the sculpted vertex counts %s" % nv)
    v = subprocess.run([args.cli, "validate", session_path], capture_output=True, text=True)
    check(v.returncode == 0, "autosculpt validate accepts the export (%s)" % (v.stderr.strip() or v.stdout.strip()))
    cli = run_cli("predict", session_path, "--frame", "10")
    check(cli is not None and bool(hints) and same_hints(cli["hints"], hints),
          "autosculpt predict gives the add-on's hints (sources %s / %s)"
          % (cli and [x["source"] for x in cli["hints"]], [h.source for h in hints]))


def front_row(mw, h):
    """World points of a horizontal row at height h across the front (-y) of the unit sphere."""
    xs = np.linspace(-0.5, 0.5, 14)
    return [mw @ Vector((x, -math.sqrt(max(1 - x * x - h * h, 0.0)), h)) for x in xs]


def normal_push(co_before, co_after, positions, radius):
    """Mean displacement along the outward (radial) direction of the vertices under a stroke."""
    dist = np.linalg.norm(co_before[:, None, :] - np.asarray(positions)[None, :, :], axis=2).min(axis=1)
    near = dist < 0.5 * radius
    if not near.any():
        return 0.0
    n = co_before[near] / np.linalg.norm(co_before[near], axis=1)[:, None]
    return float(np.mean(np.sum((co_after[near] - co_before[near]) * n, axis=1)))


def nearest_mean(a, b):
    """Mean distance from each point of a to the nearest point of b."""
    return float(np.mean([np.linalg.norm(b - p, axis=1).min() for p in a]))


def run_cli(*a):
    p = subprocess.run([args.cli] + list(a), capture_output=True, text=True)
    if p.returncode != 0:
        log("autosculpt %s: %s" % (" ".join(a), p.stderr.strip()))
        return None
    return json.loads(p.stdout)


def same_hints(cli_hints, hints):
    return [x["source"] for x in cli_hints] == [h.source for h in hints] and all(
        len(x["samples"]) == len(h.positions) and
        np.allclose(np.array([s["p"] for s in x["samples"]]), h.positions, atol=1e-9, rtol=0)
        for x, h in zip(cli_hints, hints))


def overlay_redraw():
    from autosculpt_addon import overlay
    overlay.redraw_views()


_gen = None


def tick():
    global _gen
    try:
        if _gen is None:
            _gen = dyntopo_scenario() if args.scenario == "dyntopo" else scenario()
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
