"""Recording the user's sculpt strokes, and performing hinted strokes.

Blender's sculpt operator does not register itself (it keeps its own undo), so no
callback reports a finished stroke. The add-on binds AUTOSCULPT_OT_sculpt_stroke
to the left mouse button in the Sculpt keymap: it starts Blender's own
`sculpt.brush_stroke` (so sculpting looks and feels as usual), watches the same
mouse events, and on release records the stroke: each mouse event is cast onto
the mesh (object space) for the sample position and normal; pressure comes from
the event, the radius from the brush size in pixels at the hit's depth.
"""
import os
import time

import bpy
from bpy_extras import view3d_utils
from mathutils import Vector

from . import brushes
from .controller import controller
from .workflow import WorkflowError


_DEBUG = bool(os.environ.get("AUTOSCULPT_DEBUG"))


def _debug(*a):
    if _DEBUG:
        print("[autosculpt]", *a, flush=True)


def active_brush(context):
    return context.tool_settings.sculpt.brush


def _pixel_size(context, brush):
    ups = context.tool_settings.unified_paint_settings
    return ups.size if ups.use_unified_size else brush.size


def _strength(context, brush):
    ups = context.tool_settings.unified_paint_settings
    return ups.strength if ups.use_unified_strength else brush.strength


def world_radius(region, rv3d, world_point, pixels):
    """The scene length that `pixels` covers at world_point's depth."""
    c = view3d_utils.location_3d_to_region_2d(region, rv3d, world_point)
    if c is None:
        return None
    q = view3d_utils.region_2d_to_location_3d(region, rv3d, (c.x + pixels, c.y), world_point)
    return (q - world_point).length


def tracking(context):
    obj = context.active_object
    return (controller.workflow is not None and obj is not None and obj.name == controller.workflow.object_name
            and context.mode == 'SCULPT' and context.scene.autosculpt_record)


class AUTOSCULPT_OT_sculpt_stroke(bpy.types.Operator):
    """Sculpt with the active brush and record the stroke for autocomplete"""
    bl_idname = "autosculpt.sculpt_stroke"
    bl_label = "Sculpt and Record"
    bl_options = {'INTERNAL'}

    mode: bpy.props.EnumProperty(items=[('NORMAL', "Normal", ""), ('INVERT', "Invert", ""),
                                        ('SMOOTH', "Smooth", "")], default='NORMAL')

    @classmethod
    def poll(cls, context):
        return context.area is not None and context.area.type == 'VIEW_3D'

    def invoke(self, context, event):
        _debug("invoke", tracking(context), context.region and context.region.type, event.mouse_region_x,
               event.mouse_region_y)
        if not tracking(context) or context.region is None or context.region.type != 'WINDOW':
            return {'PASS_THROUGH'}  # Blender's own keymap item sculpts, nothing is recorded
        obj = context.active_object
        brush = active_brush(context)
        if brush is None:
            return {'PASS_THROUGH'}
        self.obj, self.region, self.rv3d = obj, context.region, context.region_data
        self.brush_name = "smooth" if self.mode == 'SMOOTH' else brushes.brush_of_tool(brush.sculpt_tool)
        # the stroke's sign: Ctrl flips the brush's direction (freeform brushes have none)
        self.invert = (self.mode != 'SMOOTH' and brushes.mode_of(self.brush_name) == "surface"
                       and (self.mode == 'INVERT') != brushes.brush_negative(brush))
        self.pixels = _pixel_size(context, brush)
        self.locked = brush.use_locked_size == 'SCENE'
        self.unprojected = (context.tool_settings.unified_paint_settings.unprojected_radius
                            if context.tool_settings.unified_paint_settings.use_unified_size
                            else brush.unprojected_radius)
        self.strength = _strength(context, brush)
        self.t0 = time.monotonic()
        self.events = []
        self.first_depth_point = None
        try:
            controller.capture_start_if_fresh()
        except WorkflowError as e:
            controller.error = str(e)
        self._sample(event)
        r = bpy.ops.sculpt.brush_stroke('INVOKE_DEFAULT', mode=self.mode)
        _debug("brush_stroke", r)
        if 'RUNNING_MODAL' not in r and 'FINISHED' not in r:
            return {'PASS_THROUGH'}
        context.window_manager.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def _sample(self, event):
        self.events.append((event.mouse_region_x, event.mouse_region_y, event.pressure, time.monotonic() - self.t0))

    def modal(self, context, event):
        if event.type in {'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE'}:
            self._sample(event)
        elif event.type == 'LEFTMOUSE' and event.value == 'RELEASE':
            self._sample(event)
            if self.obj.use_dynamic_topology_sculpting:
                # This handler sees the release before brush_stroke's (the newer modal handler
                # runs first): the stroke is still running and dyntopo's BMesh cannot be written
                # into the mesh yet. A timer records it once brush_stroke has finished.
                stroke = _Stroke(self)
                bpy.app.timers.register(lambda: _record_after_stroke(stroke), first_interval=0.0)
            else:
                _record(self)
            return {'FINISHED', 'PASS_THROUGH'}
        elif event.type in {'ESC', 'RIGHTMOUSE'}:
            return {'CANCELLED', 'PASS_THROUGH'}
        return {'PASS_THROUGH'}


class _Stroke:
    """What _record needs of a finished AUTOSCULPT_OT_sculpt_stroke (the operator is gone when a
    timer records it)."""
    FIELDS = ("obj", "region", "rv3d", "brush_name", "invert", "pixels", "locked", "unprojected", "strength", "events")

    def __init__(self, op):
        for k in self.FIELDS:
            setattr(self, k, getattr(op, k))


def _record_after_stroke(stroke):
    try:
        _record(stroke)
    except Exception as e:  # a timer must not raise: shown in the panel
        controller.error = "autosculpt: recording the stroke: %s" % e
    return None


def _record(self):
    """Records a finished stroke: casts its mouse events onto the mesh as it is now."""
    obj, region, rv3d = self.obj, self.region, self.rv3d
    # dyntopo: the mesh data has the topology of Sculpt Mode's entry until flushed
    dyntopo = controller.flush_dyntopo()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    mw = obj.matrix_world
    inv = mw.inverted()
    inv3 = inv.to_3x3()
    scale = sum(mw.to_scale()) / 3.0
    freeform = brushes.mode_of(self.brush_name) == "freeform"
    samples, depth_point = [], None
    for (x, y, pressure, t) in self.events:
        o = view3d_utils.region_2d_to_origin_3d(region, rv3d, (x, y))
        d = view3d_utils.region_2d_to_vector_3d(region, rv3d, (x, y))
        hit, loc, nrm, _ = obj.ray_cast(inv @ o, (inv3 @ d).normalized(), depsgraph=depsgraph)
        if hit:
            p_world = mw @ loc
            n = nrm.normalized()
        elif freeform and depth_point is not None:
            p_world = view3d_utils.region_2d_to_location_3d(region, rv3d, (x, y), depth_point)
            loc, n = inv @ p_world, Vector(samples[-1]["n"])
        else:
            continue  # a surface sample off the mesh: Blender does not brush there either
        if depth_point is None:
            depth_point = p_world
            if freeform:  # freeform strokes leave the surface after their first sample
                hit = False
        if freeform and len(samples) > 0:
            p_world = view3d_utils.region_2d_to_location_3d(region, rv3d, (x, y), depth_point)
            loc = inv @ p_world
        if self.locked:
            r = self.unprojected
        else:
            r = world_radius(region, rv3d, p_world, self.pixels) or 0.0
        r /= max(scale, 1e-12)
        if r <= 0:
            continue
        samples.append({"p": list(loc), "n": list(n), "pressure": float(min(max(pressure, 0.0), 1.0)),
                        "radius": r, "t": t})
    _debug("stroke", len(self.events), "events", len(samples), "samples", "dyntopo" if dyntopo else "",
           len(obj.data.vertices), "vertices")
    if not samples:
        return  # the stroke never touched the mesh: Blender brushed nothing
    radius = sum(s["radius"] for s in samples) / len(samples)
    try:
        controller.record(self.brush_name, radius, self.strength, samples, invert=self.invert)
    except WorkflowError as e:
        controller.error = str(e)


# ---------------------------------------------------------------- performing hints

def find_brush(tool):
    """A sculpt brush of Blender's tool `tool` (the first one, by name)."""
    cands = sorted((b for b in bpy.data.brushes if b.use_paint_sculpt and b.sculpt_tool == tool), key=lambda b: b.name)
    return cands[0] if cands else None


def view3d_of(context):
    win = context.window or (context.window_manager.windows[0] if context.window_manager.windows else None)
    if win is None:
        return None
    for area in win.screen.areas:
        if area.type == 'VIEW_3D':
            for region in area.regions:
                if region.type == 'WINDOW':
                    return win, area, region
    return None


def perform_hint(context, hint):
    """Performs `hint` as a real Blender sculpt stroke and records it (origin from the hint)."""
    obj = controller.obj()
    if obj is None or context.mode != 'SCULPT' or context.active_object != obj:
        raise WorkflowError("enter Sculpt Mode on %r to accept hints" % controller.workflow.object_name)
    found = view3d_of(context)
    if found is None:
        raise WorkflowError("accepting hints needs a 3D Viewport")
    win, area, region = found
    rv3d = area.spaces.active.region_3d
    tool = brushes.BRUSH_TO_TOOL.get(hint.brush)
    brush = find_brush(tool) if tool else None
    if brush is None:
        raise WorkflowError("no Blender sculpt brush for the hint's brush %r" % hint.brush)
    sculpt = context.tool_settings.sculpt
    previous = sculpt.brush
    mw = obj.matrix_world
    scale = sum(mw.to_scale()) / 3.0
    right = rv3d.view_rotation @ Vector((1.0, 0.0, 0.0))
    items = []
    for i, (p, r, pr) in enumerate(zip(hint.positions, hint.radii, hint.pressures)):
        pw = mw @ Vector(p)
        c = view3d_utils.location_3d_to_region_2d(region, rv3d, pw)
        e = view3d_utils.location_3d_to_region_2d(region, rv3d, pw + right * (r * scale))
        if c is None or e is None:
            continue
        items.append({"name": "", "location": tuple(p), "mouse": (c.x, c.y), "mouse_event": (c.x, c.y),
                      "pressure": float(pr), "size": max((e - c).length, 1.0), "pen_flip": False,
                      "time": 0.02 * i, "is_start": not items, "x_tilt": 0.0, "y_tilt": 0.0})
    if not items:
        raise WorkflowError("the hint is outside the view")
    controller.capture_start_if_fresh()
    try:
        sculpt.brush = brush
        if hint.brush == "smooth" and tool != 'SMOOTH':
            mode = 'SMOOTH'
        elif brushes.mode_of(hint.brush) == "surface" and hint.invert != brushes.brush_negative(brush):
            mode = 'INVERT'  # the hinted stroke's sign, whichever way the brush is set
        else:
            mode = 'NORMAL'
        with context.temp_override(window=win, area=area, region=region):
            # undo=True: a stroke called from Python pushes no undo step of its own otherwise
            # (Blender counts it as nested), and Ctrl+Z would take it back with the stroke before
            bpy.ops.sculpt.brush_stroke('EXEC_DEFAULT', True, stroke=items, mode=mode)
    finally:
        sculpt.brush = previous
    controller.flush_dyntopo()  # the stroke is done: dyntopo's new topology into the mesh data
    samples = [{"p": [float(c) for c in p], "n": [float(c) for c in n], "pressure": float(pr), "radius": float(r),
                "t": 0.02 * i}
               for i, (p, n, pr, r) in enumerate(zip(hint.positions, hint.normals, hint.pressures, hint.radii))]
    st = controller.workflow.add_stroke(hint.brush, hint.radius, hint.strength, samples, origin=hint.origin,
                                        invert=hint.invert and brushes.mode_of(hint.brush) == "surface")
    controller.remember(st)
    return st
