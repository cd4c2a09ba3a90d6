"""Autosculpt: autocomplete for keyframe-based animated sculpting in Blender.

Records the sculpt strokes of a tracked mesh per keyframe, predicts the strokes
still missing (libautosculpt's across-frame and within-frame predictors, run in
a thread of the library's own that runs no Python), draws them in yellow, and
performs them on request.
"""
bl_info = {
    "name": "Autosculpt",
    "author": "libautosculpt",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D Viewport > Sidebar > Autosculpt",
    "description": "Autocomplete hints for animated sculpting (libautosculpt)",
    "category": "Sculpt",
}

import os
import sys

# The zip carries the compiled module in lib/; a build tree puts it on PYTHONPATH.
_lib_dir = os.path.join(os.path.dirname(__file__), "lib")
if os.path.isdir(_lib_dir) and _lib_dir not in sys.path:
    sys.path.insert(0, _lib_dir)

import bpy  # noqa: E402
from bpy.app.handlers import persistent  # noqa: E402

from . import overlay, recorder, ui  # noqa: E402
from .controller import controller  # noqa: E402
from .workflow import WorkflowError  # noqa: E402

_keymaps = []


def _poll_timer():
    try:
        if controller.poll():
            overlay.redraw_views()
    except Exception as e:  # never let the timer die: show it
        controller.error = "autosculpt: %s" % e
    return 0.05


def _on_update(self, context):
    controller.request_update()


@persistent
def _on_load(_):
    try:
        controller.load()
        if controller.workflow is not None:
            controller.request_update()
    except (WorkflowError, ValueError, KeyError) as e:
        controller.workflow = None
        controller.error = "autosculpt: could not read the saved workflow: %s" % e


@persistent
def _on_undo(_):
    """Ctrl+Z / Ctrl+Shift+Z: the recorded strokes follow the mesh (see Controller.sync_with_mesh)."""
    try:
        if controller.sync_with_mesh():
            overlay.redraw_views()
    except Exception as e:  # shown in the panel, never a traceback from a handler
        controller.error = "autosculpt: after undo: %s" % e


@persistent
def _on_save(_):
    controller.save()


def _props():
    S = bpy.types.Scene
    P = bpy.props
    S.autosculpt_record = P.BoolProperty(name="Record Strokes", default=True,
                                         description="Record the strokes sculpted on the tracked object")
    S.autosculpt_across = P.BoolProperty(name="Across-Frame Hint", default=True, update=_on_update,
                                         description="Hint the strokes of the previous keyframe not redone yet")
    S.autosculpt_within = P.BoolProperty(name="Within-Frame Hint", default=False, update=_on_update,
                                         description="Hint the next stroke of a repeated pattern in this keyframe")
    S.autosculpt_manipulation = P.BoolProperty(name="Manipulation Hint", default=False, update=_on_update,
                                               description="Suggest the next move from the earlier keyframes")
    S.autosculpt_propagation = P.BoolProperty(name="Propagation", default=False, update=_on_update,
                                              description="Hint all strokes of the previous keyframe, deformed")
    S.autosculpt_interpolation_count = P.IntProperty(name="In-betweens", default=1, min=1, max=32)
    return ("autosculpt_record", "autosculpt_across", "autosculpt_within", "autosculpt_manipulation",
            "autosculpt_propagation", "autosculpt_interpolation_count")


_prop_names = ()


def register():
    global _prop_names
    bpy.utils.register_class(recorder.AUTOSCULPT_OT_sculpt_stroke)
    for c in ui.classes:
        bpy.utils.register_class(c)
    _prop_names = _props()
    kc = bpy.context.window_manager.keyconfigs.addon
    if kc is not None:
        km = kc.keymaps.new(name="Sculpt", space_type='EMPTY')
        for mode, kw in (('NORMAL', {}), ('INVERT', {"ctrl": True}), ('SMOOTH', {"shift": True})):
            kmi = km.keymap_items.new("autosculpt.sculpt_stroke", 'LEFTMOUSE', 'PRESS', **kw)
            kmi.properties.mode = mode
            _keymaps.append((km, kmi))
        kmi = km.keymap_items.new("autosculpt.accept", 'A', 'PRESS', alt=True)
        _keymaps.append((km, kmi))
    overlay.register()
    bpy.app.timers.register(_poll_timer, first_interval=0.1, persistent=True)
    bpy.app.handlers.load_post.append(_on_load)
    bpy.app.handlers.save_pre.append(_on_save)
    bpy.app.handlers.undo_post.append(_on_undo)
    bpy.app.handlers.redo_post.append(_on_undo)
    bpy.app.timers.register(lambda: _on_load(None), first_interval=0.0)  # bpy.data is restricted here


def unregister():
    if bpy.app.timers.is_registered(_poll_timer):
        bpy.app.timers.unregister(_poll_timer)
    for h, lst in ((_on_load, bpy.app.handlers.load_post), (_on_save, bpy.app.handlers.save_pre),
                   (_on_undo, bpy.app.handlers.undo_post), (_on_undo, bpy.app.handlers.redo_post)):
        if h in lst:
            lst.remove(h)
    overlay.unregister()
    for km, kmi in _keymaps:
        km.keymap_items.remove(kmi)
    _keymaps.clear()
    for name in _prop_names:
        delattr(bpy.types.Scene, name)
    for c in reversed(ui.classes):
        bpy.utils.unregister_class(c)
    bpy.utils.unregister_class(recorder.AUTOSCULPT_OT_sculpt_stroke)
