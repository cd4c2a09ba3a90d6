"""The side panel (3D Viewport > Sidebar > Autosculpt) and its operators."""
import json
import os

import bpy

from . import overlay
from .controller import controller, lib
from .recorder import perform_hint
from .workflow import WorkflowError


def _object_mode(context):
    """Switches the tracked object to object mode (which writes a dyntopo sculpt into the
    mesh); returns what _back_to needs to go back: the mode, and whether dyntopo was on."""
    obj = context.object
    mode = obj.mode if obj else 'OBJECT'
    dyntopo = mode == 'SCULPT' and obj.use_dynamic_topology_sculpting
    if mode != 'OBJECT':
        bpy.ops.object.mode_set(mode='OBJECT')
    return mode, dyntopo


def _back_to(context, state):
    """Re-enters the mode _object_mode left. Sculpt Mode entered from Python comes back with
    dyntopo off (Blender 3.4), so dyntopo is switched on again when it was on (an undo step)."""
    mode, dyntopo = state
    bpy.ops.object.mode_set(mode=mode)
    obj = context.object
    if dyntopo and obj is not None and obj.mode == 'SCULPT' and not obj.use_dynamic_topology_sculpting:
        bpy.ops.sculpt.dynamic_topology_toggle()


def _fail(op, e):
    controller.error = str(e)
    op.report({'ERROR'}, str(e))
    return {'CANCELLED'}


class AUTOSCULPT_OT_track(bpy.types.Operator):
    """Start recording the active mesh: the current shape becomes the keyframe at the current frame"""
    bl_idname = "autosculpt.track"
    bl_label = "Track Active Object"

    def execute(self, context):
        try:
            state = _object_mode(context) if context.object else ('OBJECT', False)
            controller.start(context.active_object, context.scene.frame_current)
            _back_to(context, state)
        except WorkflowError as e:
            return _fail(self, e)
        return {'FINISHED'}


class AUTOSCULPT_OT_add_keyframe(bpy.types.Operator):
    """Add a keyframe at the current frame, starting as a copy of the shown keyframe"""
    bl_idname = "autosculpt.add_keyframe"
    bl_label = "Add Keyframe"

    @classmethod
    def poll(cls, context):
        return controller.workflow is not None

    def execute(self, context):
        try:
            state = _object_mode(context)
            controller.add_keyframe(context.scene.frame_current)
            _back_to(context, state)
        except WorkflowError as e:
            return _fail(self, e)
        controller.request_update()
        return {'FINISHED'}


class AUTOSCULPT_OT_goto_keyframe(bpy.types.Operator):
    """Show and sculpt this keyframe"""
    bl_idname = "autosculpt.goto_keyframe"
    bl_label = "Go to Keyframe"
    position: bpy.props.IntProperty()

    def execute(self, context):
        try:
            state = _object_mode(context)
            controller.goto(self.position)
            context.scene.frame_set(controller.workflow.frame()["index"])
            _back_to(context, state)
        except (WorkflowError, IndexError) as e:
            return _fail(self, e)
        return {'FINISHED'}


class AUTOSCULPT_OT_accept(bpy.types.Operator):
    """Perform the hinted strokes as sculpt strokes (all of them, or the one given)"""
    bl_idname = "autosculpt.accept"
    bl_label = "Accept Hints"
    which: bpy.props.IntProperty(default=-1, description="hint to accept; -1: all")

    @classmethod
    def poll(cls, context):
        return bool(controller.hints)

    def execute(self, context):
        hints = controller.hints if self.which < 0 else controller.hints[self.which:self.which + 1]
        done = 0
        try:
            for h in hints:
                perform_hint(context, h)
                done += 1
        except WorkflowError as e:
            return _fail(self, e)
        finally:
            if done:
                controller.save_current_shape()
                controller.save()
                controller.hints = []
                controller.request_update()
                overlay.redraw_views()
        self.report({'INFO'}, "autosculpt: %d hinted strokes performed" % done)
        return {'FINISHED'}


class AUTOSCULPT_OT_ignore(bpy.types.Operator):
    """Hide the current hints (they come back after the next stroke)"""
    bl_idname = "autosculpt.ignore"
    bl_label = "Ignore Hints"

    def execute(self, context):
        controller.hints = []
        overlay.redraw_views()
        return {'FINISHED'}


class AUTOSCULPT_OT_update(bpy.types.Operator):
    """Recompute the hints now"""
    bl_idname = "autosculpt.update"
    bl_label = "Update Hints"

    @classmethod
    def poll(cls, context):
        return controller.workflow is not None

    def execute(self, context):
        controller.request_update()
        return {'FINISHED'}


class AUTOSCULPT_OT_export_session(bpy.types.Operator):
    """Write the workflow as an autosculpt session file (docs/session-format.md)"""
    bl_idname = "autosculpt.export_session"
    bl_label = "Export Session"
    filepath: bpy.props.StringProperty(subtype='FILE_PATH')

    @classmethod
    def poll(cls, context):
        return controller.workflow is not None

    def invoke(self, context, event):
        if not self.filepath:
            base = bpy.data.filepath[:-6] if bpy.data.filepath.endswith(".blend") else os.path.join(
                bpy.app.tempdir, "untitled")
            self.filepath = base + ".autosculpt.json"
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        try:
            d = controller.session_dict()
        except WorkflowError as e:
            return _fail(self, e)
        with open(bpy.path.abspath(self.filepath), "w") as f:
            json.dump(d, f)
        self.report({'INFO'}, "autosculpt: wrote " + self.filepath)
        return {'FINISHED'}


class AUTOSCULPT_OT_apply_manipulation(bpy.types.Operator):
    """Pose the new keyframe as the manipulation hint suggests (the earlier keyframes' motion, continued)"""
    bl_idname = "autosculpt.apply_manipulation"
    bl_label = "Apply Manipulation Hint"

    @classmethod
    def poll(cls, context):
        return controller.workflow is not None and bool(controller.info.get("manipulation"))

    def execute(self, context):
        from mathutils import Matrix
        w = controller.workflow
        if w.frame()["strokes"]:
            return _fail(self, WorkflowError("autosculpt: the manipulation hint poses a keyframe before its "
                                             "first stroke; this one has strokes already"))
        obj = controller.obj()
        if obj is None:
            return _fail(self, WorkflowError("the tracked object %r is gone" % w.object_name))
        m = Matrix(controller.info["manipulation"])
        with context.temp_override(active_object=obj, object=obj):
            state = _object_mode(context)
            obj.data.transform(m)
            obj.data.update()
            _back_to(context, state)
        controller.info["manipulation"] = None
        controller.request_update()
        self.report({'INFO'}, "autosculpt: keyframe posed by the manipulation hint")
        return {'FINISHED'}


class AUTOSCULPT_OT_interpolate(bpy.types.Operator):
    """Add in-between shapes between the shown keyframe and the one before it, as shape keys of a new object"""
    bl_idname = "autosculpt.interpolate"
    bl_label = "Interpolate"

    @classmethod
    def poll(cls, context):
        return controller.workflow is not None and controller.workflow.current > 0

    def execute(self, context):
        try:
            session = lib.parse_session(json.dumps(controller.session_dict()))
            cur = controller.workflow.current
            mids = lib.interpolate(session, cur - 1, cur, context.scene.autosculpt_interpolation_count)
        except (WorkflowError, lib.Error, ValueError) as e:
            return _fail(self, e)
        for k, b in enumerate(mids):
            m = bpy.data.meshes.new("AS.%s.inbetween.%.3f" % (controller.workflow.object_name, b.t))
            m.from_pydata(b.mesh.vertices.tolist(), [], b.mesh.triangles.tolist())
            o = bpy.data.objects.new(m.name, m)
            o.matrix_world = controller.obj().matrix_world
            context.collection.objects.link(o)
            o.hide_set(True)
        self.report({'INFO'}, "autosculpt: %d in-betweens added (hidden objects AS.*.inbetween.*)" % len(mids))
        return {'FINISHED'}


class AUTOSCULPT_PT_panel(bpy.types.Panel):
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Autosculpt"
    bl_label = "Autosculpt"

    def draw(self, context):
        lay = self.layout
        scene = context.scene
        if controller.error:
            box = lay.box()
            for line in _wrap(controller.error, 40):
                box.label(text=line, icon='ERROR' if line is not None else 'NONE')
        if lib is None:
            return
        w = controller.workflow
        if w is None:
            lay.operator("autosculpt.track")
            return
        lay.label(text="Object: " + w.object_name)
        obj = context.active_object
        if obj is None or obj.name != w.object_name:
            lay.label(text="Select %s to sculpt it" % w.object_name, icon='INFO')
        elif context.mode != 'SCULPT':
            lay.label(text="Enter Sculpt Mode to record strokes", icon='INFO')
        lay.prop(scene, "autosculpt_record")
        col = lay.column(align=True)
        col.label(text="Keyframes")
        for i, f in enumerate(w.frames):
            row = col.row(align=True)
            op = row.operator("autosculpt.goto_keyframe", text="Frame %d: %d strokes" % (f["index"], len(f["strokes"])),
                              depress=(i == w.current))
            op.position = i
        col.operator("autosculpt.add_keyframe", icon='ADD')
        col = lay.column(align=True)
        col.label(text="Tools")
        col.prop(scene, "autosculpt_across")
        col.prop(scene, "autosculpt_within")
        col.prop(scene, "autosculpt_manipulation")
        col.prop(scene, "autosculpt_propagation")
        row = col.row(align=True)
        row.prop(scene, "autosculpt_interpolation_count")
        row.operator("autosculpt.interpolate")
        lay.label(text="Hints: %d" % len(controller.hints))
        row = lay.row(align=True)
        row.operator("autosculpt.accept", text="Accept All (Alt+A)").which = -1
        row.operator("autosculpt.ignore")
        lay.operator("autosculpt.update")
        m = controller.info.get("manipulation")
        if m:
            lay.operator("autosculpt.apply_manipulation")
        elif scene.autosculpt_manipulation:
            lay.label(text="Manipulation hint: no move (needs 2 earlier posed keyframes)")
        if controller.busy():
            lay.label(text="Updating...")
        elif controller.last_update_ms is not None:
            lay.label(text="Last update: %.1f ms" % controller.last_update_ms)
        lay.operator("autosculpt.export_session")


def _wrap(text, n):
    words, line, out = text.split(), "", []
    for wd in words:
        if len(line) + len(wd) + 1 > n and line:
            out.append(line)
            line = wd
        else:
            line = (line + " " + wd).strip()
    if line:
        out.append(line)
    return out


classes = (AUTOSCULPT_OT_track, AUTOSCULPT_OT_add_keyframe, AUTOSCULPT_OT_goto_keyframe, AUTOSCULPT_OT_accept,
           AUTOSCULPT_OT_ignore, AUTOSCULPT_OT_update, AUTOSCULPT_OT_export_session, AUTOSCULPT_OT_apply_manipulation, AUTOSCULPT_OT_interpolate,
           AUTOSCULPT_PT_panel)
