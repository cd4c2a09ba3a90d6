"""The recorded workflow of one sculpted object: its keyframes and their strokes.

Keyframe shapes live in the .blend: a shape key on a storage mesh
("AS.<object>.store", a copy of the object's mesh with a fake user) when the
shape has the storage mesh's topology, a mesh datablock of its own
("AS.<object>.<name>") when dyntopo or a remesh changed it. The object's own mesh
carries no shape keys, so dyntopo stays available. The strokes and the keyframe
list are JSON in the text datablock TEXT_NAME, saved with the .blend.
"""
import json

import bpy
import numpy as np

from . import brushes

TEXT_NAME = "autosculpt_workflow.json"
VERSION = 1


class WorkflowError(Exception):
    """A clear, user-facing problem (shown in the panel, not as a traceback)."""


# ---------------------------------------------------------------- mesh arrays

def mesh_arrays(mesh):
    """(vertices (n, 3) float64, triangles (m, 3) int32) of a Blender mesh, in object space."""
    n = len(mesh.vertices)
    co = np.empty(n * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    mesh.calc_loop_triangles()
    t = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", t)
    return co.reshape(n, 3).astype(np.float64), t.reshape(-1, 3)


def _topology_key(mesh):
    loops = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", loops)
    return len(mesh.vertices), len(mesh.polygons), loops


def same_topology(a, b):
    ka, kb = _topology_key(a), _topology_key(b)
    return ka[0] == kb[0] and ka[1] == kb[1] and np.array_equal(ka[2], kb[2])


def _coords(mesh):
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    return co


class ShapeStore:
    """Stores and restores named shapes of one object (see the module doc)."""

    def __init__(self, obj):
        self.obj = obj
        self.prefix = "AS." + obj.name + "."

    @property
    def store(self):
        return bpy.data.meshes.get(self.prefix + "store")

    def _ensure_store(self, mesh):
        st = self.store
        if st is None:
            st = mesh.copy()
            st.name = self.prefix + "store"
            st.use_fake_user = True
            if st.shape_keys is None or st.shape_keys.reference_key is None:
                holder = bpy.data.objects.new(self.prefix + "holder", st)
                holder.shape_key_add(name="Basis", from_mix=False)
                bpy.data.objects.remove(holder)
            st.shape_keys.use_relative = True
        return st

    def save(self, name, mesh=None):
        """Stores the object's mesh (or `mesh`) as shape `name`; returns its descriptor."""
        mesh = mesh or self.obj.data
        st = self._ensure_store(mesh)
        old = bpy.data.meshes.get(self.prefix + name)
        if same_topology(st, mesh):
            if old is not None:
                bpy.data.meshes.remove(old)
            kb = st.shape_keys.key_blocks.get(name)
            if kb is None:
                holder = bpy.data.objects.new(self.prefix + "holder", st)
                kb = holder.shape_key_add(name=name, from_mix=False)
                bpy.data.objects.remove(holder)
            kb.relative_key = kb  # independent of the basis: sculpting one key moves no other
            kb.data.foreach_set("co", _coords(mesh))
            st.update()
            return {"kind": "key", "name": name}
        kb = st.shape_keys.key_blocks.get(name)
        if kb is not None:
            holder = bpy.data.objects.new(self.prefix + "holder", st)
            holder.shape_key_remove(kb)
            bpy.data.objects.remove(holder)
        m = mesh.copy()
        if old is not None:
            bpy.data.meshes.remove(old)
        m.name = self.prefix + name
        m.use_fake_user = True
        return {"kind": "mesh", "name": m.name}

    def _key_coords(self, desc):
        """(storage mesh, flat float32 coordinates) of a stored shape key."""
        st = self.store
        kb = st.shape_keys.key_blocks.get(desc["name"]) if st and st.shape_keys else None
        if kb is None:
            raise WorkflowError("the stored shape %r is missing from the .blend" % desc["name"])
        co = np.empty(len(kb.data) * 3, dtype=np.float32)
        kb.data.foreach_get("co", co)
        return st, co

    def arrays(self, desc):
        """(vertices, triangles) of a stored shape."""
        if desc["kind"] == "key":
            st, co = self._key_coords(desc)
            _, tris = mesh_arrays(st)
            return co.reshape(-1, 3).astype(np.float64), tris
        m = bpy.data.meshes.get(desc["name"])
        if m is None:
            raise WorkflowError("the stored mesh %r is missing from the .blend" % desc["name"])
        return mesh_arrays(m)

    def load(self, desc):
        """Gives the object the stored shape (object mode only)."""
        obj = self.obj
        if desc["kind"] == "key":
            st, co = self._key_coords(desc)
            if not same_topology(st, obj.data):
                old = obj.data
                new = st.copy()
                new.name = old.name
                obj.data = new
                obj.shape_key_clear()
                if old.users == 0:
                    bpy.data.meshes.remove(old)
            obj.data.vertices.foreach_set("co", co)
        else:
            m = bpy.data.meshes.get(desc["name"])
            if m is None:
                raise WorkflowError("the stored mesh %r is missing from the .blend" % desc["name"])
            old = obj.data
            new = m.copy()
            new.use_fake_user = False
            new.name = old.name
            obj.data = new
            if old.users == 0:
                bpy.data.meshes.remove(old)
        obj.data.update()


# ---------------------------------------------------------------- poses

MANIPULATION_ID_BASE = 1 << 40  # the exported manipulations' ids: 2^40 + 8 * frame position + k
POSE_TOLERANCE = 1e-5  # of the shape's size: a fit this close is a manipulation, not an edit


def fit_pose(prev, start):
    """The manipulations (session-format operations, without ids) taking the shape `prev`
    to `start` when a similarity does (same topology, fit within POSE_TOLERANCE): scale and
    rotate about prev's centroid, then translate. [] for the identity, None for no fit."""
    (a, ta), (b, tb) = prev, start
    if a.shape != b.shape or not np.array_equal(ta, tb) or len(a) < 3:
        return None
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    x, y = a - ca, b - cb
    size = np.sqrt((x * x).sum(axis=1).mean())
    if size <= 0:
        return None
    u, sv, vt = np.linalg.svd(y.T @ x)
    d = np.sign(np.linalg.det(u @ vt)) or 1.0
    rot = u @ np.diag([1.0, 1.0, d]) @ vt
    scale = (sv * [1.0, 1.0, d]).sum() / (x * x).sum()
    err = np.sqrt(((scale * x @ rot.T - y) ** 2).sum(axis=1).mean())
    if err > POSE_TOLERANCE * size or scale <= 0:
        return None
    ops = []
    c = [float(v) for v in ca]
    if abs(scale - 1.0) > 1e-7:
        ops.append({"type": "manipulation", "op": "scale", "factor": float(scale), "center": c})
    angle = float(np.arccos(np.clip((np.trace(rot) - 1.0) / 2.0, -1.0, 1.0)))
    if angle > 1e-7:
        axis = np.array([rot[2, 1] - rot[1, 2], rot[0, 2] - rot[2, 0], rot[1, 0] - rot[0, 1]])
        if np.linalg.norm(axis) < 1e-9:  # 180 degrees: the axis is rot's eigenvector for 1
            w, v = np.linalg.eigh((rot + rot.T) / 2.0)
            axis = v[:, np.argmax(w)]
        axis /= np.linalg.norm(axis)
        ops.append({"type": "manipulation", "op": "rotate", "axis": [float(v) for v in axis], "angle": angle,
                    "center": c})
    t = cb - ca
    if np.linalg.norm(t) > 1e-9 * size:
        ops.append({"type": "manipulation", "op": "translate", "translation": [float(v) for v in t]})
    return ops


# ---------------------------------------------------------------- the workflow

class Workflow:
    """Keyframes and strokes of one object, as plain data (saved as JSON)."""

    def __init__(self, object_name):
        self.object_name = object_name
        self.frames = []  # dicts: index, start (shape desc), shape (desc), strokes (list)
        self.current = None  # position in self.frames
        self.next_id = 1

    # -- persistence
    def to_json(self):
        return json.dumps({"version": VERSION, "object": self.object_name, "current": self.current,
                           "next_id": self.next_id, "frames": self.frames})

    @staticmethod
    def from_json(text):
        d = json.loads(text)
        if d.get("version") != VERSION:
            raise WorkflowError("autosculpt: the saved workflow has version %r, this add-on reads %d"
                                % (d.get("version"), VERSION))
        w = Workflow(d["object"])
        w.frames, w.current, w.next_id = d["frames"], d["current"], d["next_id"]
        return w

    def save_to_blend(self):
        t = bpy.data.texts.get(TEXT_NAME) or bpy.data.texts.new(TEXT_NAME)
        t.from_string(self.to_json())

    @staticmethod
    def load_from_blend():
        t = bpy.data.texts.get(TEXT_NAME)
        return Workflow.from_json(t.as_string()) if t is not None else None

    # -- keyframes
    def frame(self, pos=None):
        return self.frames[self.current if pos is None else pos]

    def position_of(self, index):
        for i, f in enumerate(self.frames):
            if f["index"] == index:
                return i
        return None

    def add_stroke(self, brush, radius, strength, samples, origin="manual", invert=False):
        """samples: list of dicts p, n, pressure, radius, t (object space). Returns the stroke.

        invert: the stroke had the opposite of its brush's default sign (Ctrl, or a
        brush set to Subtract/Deflate); the library has no sign, so the add-on keeps it.
        """
        st = {"id": self.next_id, "brush": brush, "mode": brushes.mode_of(brush), "radius": float(radius),
              "strength": float(min(max(strength, 0.0), 1.0)), "origin": origin, "samples": samples}
        if invert:
            st["invert"] = True
        self.next_id += 1
        self.frame()["strokes"].append(st)
        return st

    def inverted_ids(self):
        return {s["id"] for f in self.frames for s in f["strokes"] if s.get("invert")}

    def stroke_by_id(self, sid):
        for f in self.frames:
            for s in f["strokes"]:
                if s["id"] == sid:
                    return s
        return None

    def known_strokes(self, pos):
        return [s for s in self.frames[pos]["strokes"] if brushes.is_known(s["brush"])]

    # -- the session format
    def gather_shapes(self, store, current_arrays=None, upto=None):
        """Per frame (up to position `upto`): (start arrays, current arrays), read on the main thread.

        current_arrays: the frame being edited as the object has it now; the stored
        shape is used for every other frame.
        """
        last = len(self.frames) - 1 if upto is None else upto
        out = []
        for i, f in enumerate(self.frames[:last + 1]):
            now = current_arrays if (i == self.current and current_arrays is not None) else store.arrays(f["shape"])
            out.append((store.arrays(f["start"]), now))
        return out

    def session_dict(self, shapes):
        """The workflow in the session format (docs/session-format.md), meshes inline.

        shapes: from gather_shapes(); plain data only, so a worker thread may call this.
        Strokes of unmapped brushes are left out (the format has no unknown brush).
        An inverted stroke carries "invert": true, a field the format does not define
        (the library ignores it; the add-on reads it back).
        """
        def inline(arrays):
            v, t = arrays
            return {"positions": v.ravel().tolist(), "triangles": t.ravel().tolist()}

        frames = []
        for i, (start, now) in enumerate(shapes):
            ops = []
            start_field = inline(start)
            if i > 0:
                pose = fit_pose(shapes[i - 1][1], start)
                if pose is not None:  # posed from the keyframe before: a copy of it and the manipulations
                    start_field = {"copy": self.frames[i - 1]["index"]}
                    for k, op in enumerate(pose):  # ids apart from the strokes' (next_id counts those)
                        ops.append(dict(op, id=MANIPULATION_ID_BASE + 8 * i + k))
            for s in self.known_strokes(i):
                ops.append({"type": "stroke", "id": s["id"], "brush": s["brush"], "mode": s["mode"],
                            "radius": s["radius"], "strength": s["strength"], "origin": s["origin"],
                            **({"invert": True} if s.get("invert") else {}),
                            "samples": [{"p": [float(c) for c in x["p"]], "n": [float(c) for c in x["n"]],
                                         "pressure": float(min(max(x["pressure"], 0.0), 1.0)),
                                         "radius": float(x["radius"])} for x in s["samples"]]})
            frames.append({"index": self.frames[i]["index"], "start": start_field,
                           "mesh": inline(now), "operations": ops})
        return {"format": "autosculpt.session", "version": 1, "frames": frames}
