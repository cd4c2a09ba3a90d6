"""Draws the hints in the 3D viewport: transparent yellow discs along each
hinted stroke, joined by a line, drawn over the mesh (no depth test)."""
import math

import bpy
import gpu
import numpy as np
from gpu_extras.batch import batch_for_shader

from .controller import controller

HINT_COLOR = (1.0, 0.85, 0.0, 0.45)
LINE_COLOR = (1.0, 0.9, 0.1, 0.9)
_handle = None
_SEGMENTS = 12


def _geometry(hints, mw):
    tris, lines = [], []
    m = np.array(mw, dtype=np.float64)
    ang = np.linspace(0.0, 2.0 * math.pi, _SEGMENTS, endpoint=False)
    for h in hints:
        if len(h.positions) == 0:
            continue
        pw = h.positions @ m[:3, :3].T + m[:3, 3]
        scale = np.cbrt(abs(np.linalg.det(m[:3, :3]))) or 1.0
        for i, (p, n, r) in enumerate(zip(pw, h.normals, h.radii)):
            n = m[:3, :3] @ n
            n /= (np.linalg.norm(n) or 1.0)
            a = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
            a /= np.linalg.norm(a)
            b = np.cross(n, a)
            rr = 0.5 * r * scale
            ring = p + rr * (np.cos(ang)[:, None] * a + np.sin(ang)[:, None] * b)
            for k in range(_SEGMENTS):
                tris += [p, ring[k], ring[(k + 1) % _SEGMENTS]]
            if i > 0:
                lines += [pw[i - 1], p]
    return tris, lines


def draw():
    if not controller.hints or controller.workflow is None:
        return
    obj = controller.obj()
    if obj is None or bpy.context.active_object != obj:
        return
    tris, lines = _geometry(controller.hints, obj.matrix_world)
    shader = gpu.shader.from_builtin('3D_UNIFORM_COLOR')
    gpu.state.blend_set('ALPHA')
    gpu.state.depth_test_set('NONE')
    if tris:
        batch = batch_for_shader(shader, 'TRIS', {"pos": [tuple(x) for x in tris]})
        shader.bind()
        shader.uniform_float("color", HINT_COLOR)
        batch.draw(shader)
    if lines:
        gpu.state.line_width_set(2.0)
        batch = batch_for_shader(shader, 'LINES', {"pos": [tuple(x) for x in lines]})
        shader.bind()
        shader.uniform_float("color", LINE_COLOR)
        batch.draw(shader)
        gpu.state.line_width_set(1.0)
    gpu.state.blend_set('NONE')


def register():
    global _handle
    if _handle is None:
        _handle = bpy.types.SpaceView3D.draw_handler_add(draw, (), 'WINDOW', 'POST_VIEW')


def unregister():
    global _handle
    if _handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_handle, 'WINDOW')
        _handle = None


def redraw_views():
    wm = bpy.context.window_manager
    for win in wm.windows:
        for area in win.screen.areas:
            if area.type == 'VIEW_3D':
                area.tag_redraw()
