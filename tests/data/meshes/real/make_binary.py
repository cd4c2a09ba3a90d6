#!/usr/bin/env python3
"""Writes the binary PLY and glTF files of this folder (run from here)."""
import base64, json, struct

def ply(name, fmt, header_props, vertices, faces, vfmt, list_fmt, tail=b"", face_count=None,
        extra_header=""):
    end = "<" if fmt == "binary_little_endian" else ">"
    h = "ply\nformat %s 1.0\ncomment made by make_binary.py\n" % fmt
    h += "element vertex %d\n" % len(vertices) + header_props
    h += "element face %d\n" % (len(faces) if face_count is None else face_count)
    h += list_fmt[1] + extra_header + "end_header\n"
    body = b"".join(struct.pack(end + vfmt, *v) for v in vertices)
    for f in faces:
        body += struct.pack(end + list_fmt[0][0], len(f)) + struct.pack(end + list_fmt[0][1] * len(f), *f)
    open(name, "wb").write(h.encode() + body + tail)

cube_v = [(-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1), (-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1)]
cube_q = [(0, 1, 2, 3), (7, 6, 5, 4), (1, 5, 6, 2), (4, 0, 3, 7), (3, 2, 6, 7), (4, 5, 1, 0)]

# Blender: float xyz, normals, uv, uchar colours; list uchar uint.
props = "".join("property float %s\n" % p for p in ("x", "y", "z", "nx", "ny", "nz", "s", "t"))
props += "".join("property uchar %s\n" % p for p in ("red", "green", "blue", "alpha"))
verts = [v + (0.0, 0.0, 1.0, 0.5, 0.5, 200, 100, 50, 255) for v in cube_v]
ply("blender_binary_le.ply", "binary_little_endian", props, verts, cube_q, "ffffffffBBBB",
    ("BI", "property list uchar uint vertex_indices\n"))

# A scanner: big endian, double xyz, float confidence, list uint8 int32 vertex_index.
props = "".join("property double %s\n" % p for p in ("x", "y", "z")) + "property float confidence\n"
verts = [v + (0.75,) for v in cube_v]
ply("scanner_binary_be.ply", "binary_big_endian", props, verts, [(0, 1, 2), (0, 2, 3)] + [
    (a, b, c) for q in cube_q[1:] for (a, b, c) in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))],
    "dddf", ("Bi", "property list uint8 int32 vertex_index\n"))

# Truncated: the last face loses its final bytes.
props = "".join("property float %s\n" % p for p in ("x", "y", "z"))
ply("truncated_binary.ply", "binary_little_endian", props, cube_v, cube_q, "fff",
    ("BI", "property list uchar uint vertex_indices\n"))
data = open("truncated_binary.ply", "rb").read()
open("truncated_binary.ply", "wb").write(data[:-6])

# A header claiming 4e9 faces in a tiny file.
ply("huge_face_count.ply", "binary_little_endian", props, cube_v[:3], [(0, 1, 2)], "fff",
    ("BI", "property list uchar uint vertex_indices\n"), face_count=4000000000)
# Under the element limit, yet far more faces than the body holds.
ply("many_faces_short_body.ply", "binary_little_endian", props, cube_v[:3], [(0, 1, 2)], "fff",
    ("BI", "property list uchar uint vertex_indices\n"), face_count=200000000)

# ---------------------------------------------------------------- glTF

def f32(vals): return struct.pack("<%df" % len(vals), *vals)
def u16(vals): return struct.pack("<%dH" % len(vals), *vals)
def u8(vals): return struct.pack("<%dB" % len(vals), *vals)
def i16(vals): return struct.pack("<%dh" % len(vals), *vals)
def pad(b): return b + b"\0" * (-len(b) % 4)

class Doc:
    def __init__(self):
        self.bin = b""
        self.j = {"asset": {"version": "2.0", "generator": "make_binary.py"},
                  "buffers": [], "bufferViews": [], "accessors": [], "meshes": [], "nodes": []}
    def view(self, data, stride=None, target=None):
        self.bin = pad(self.bin)
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if stride: v["byteStride"] = stride
        if target: v["target"] = target
        self.bin += data
        self.j["bufferViews"].append(v)
        return len(self.j["bufferViews"]) - 1
    def accessor(self, view, ctype, count, typ, **kw):
        a = {"componentType": ctype, "count": count, "type": typ}
        if view is not None: a["bufferView"] = view
        a.update(kw)
        self.j["accessors"].append(a)
        return len(self.j["accessors"]) - 1
    def write_gltf(self, name, bin_name=None, uri=None):
        self.bin = pad(self.bin)
        if bin_name:
            open(bin_name, "wb").write(self.bin)
            buf = {"byteLength": len(self.bin), "uri": uri or bin_name}
        else:
            buf = {"byteLength": len(self.bin),
                   "uri": "data:application/octet-stream;base64," + base64.b64encode(self.bin).decode()}
        self.j["buffers"] = [buf]
        open(name, "w").write(json.dumps(self.j, indent=2) + "\n")
    def write_glb(self, name):
        self.bin = pad(self.bin)
        self.j["buffers"] = [{"byteLength": len(self.bin)}]
        js = json.dumps(self.j).encode()
        js += b" " * (-len(js) % 4)
        out = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(js) + 8 + len(self.bin))
        out += struct.pack("<II", len(js), 0x4E4F534A) + js
        out += struct.pack("<II", len(self.bin), 0x004E4942) + self.bin
        open(name, "wb").write(out)

FLOAT, U8, U16, U32, I16, I8 = 5126, 5121, 5123, 5125, 5122, 5120
quad = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]

# Blender-like: external .bin, NORMAL/TEXCOORD_0, u16 indices, a TRS parent
# with a matrix child, and a mesh no node uses (not part of the scene).
d = Doc()
p = d.accessor(d.view(f32(quad), target=34962), FLOAT, 4, "VEC3", min=[0, 0, 0], max=[1, 1, 0])
n = d.accessor(d.view(f32([0, 0, 1] * 4), target=34962), FLOAT, 4, "VEC3")
t = d.accessor(d.view(f32([0, 0, 1, 0, 1, 1, 0, 1]), target=34962), FLOAT, 4, "VEC2")
i = d.accessor(d.view(u16([0, 1, 2, 0, 2, 3]), target=34963), U16, 6, "SCALAR")
prim = {"attributes": {"POSITION": p, "NORMAL": n, "TEXCOORD_0": t}, "indices": i, "material": 0}
d.j["materials"] = [{"name": "Material", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1]}}]
d.j["meshes"] = [{"name": "Plane", "primitives": [prim]}, {"name": "Unused", "primitives": [prim]}]
d.j["nodes"] = [{"name": "Parent", "translation": [10, 0, 0], "rotation": [0, 0, 0.7071067811865476, 0.7071067811865476],
                 "scale": [2, 2, 2], "children": [1], "mesh": 0},
                {"name": "Child", "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1], "mesh": 0}]
d.j["scenes"] = [{"name": "Scene", "nodes": [0]}]
d.j["scene"] = 0
d.write_gltf("blender_hierarchy.gltf", "blender_hierarchy.bin")
# The same document pointing at a missing and at a too-short buffer file.
d.write_gltf("missing_bin.gltf", "blender_hierarchy.bin", uri="no_such_buffer.bin")
short = d.bin
open("short_bin.bin", "wb").write(short[:40])
d.j["buffers"][0]["uri"] = "short_bin.bin"
open("short_bin.gltf", "w").write(json.dumps(d.j, indent=2) + "\n")
d.j["buffers"][0]["uri"] = "../blender_hierarchy.bin"
open("escapes_folder.gltf", "w").write(json.dumps(d.j, indent=2) + "\n")
# Accessor larger than the (complete) buffer: count 40 for a 4-vertex view.
d.j["buffers"][0]["uri"] = "blender_hierarchy.bin"
d.j["accessors"][0]["count"] = 40
open("accessor_past_view.gltf", "w").write(json.dumps(d.j, indent=2) + "\n")

# three.js-like GLB: interleaved POSITION + NORMAL (byteStride 24), u8 indices.
d = Doc()
inter = []
for k in range(4): inter += quad[3 * k:3 * k + 3] + [0, 0, 1]
v = d.view(f32(inter), stride=24, target=34962)
p = d.accessor(v, FLOAT, 4, "VEC3", byteOffset=0)
n = d.accessor(v, FLOAT, 4, "VEC3", byteOffset=12)
i = d.accessor(d.view(u8([0, 1, 2, 0, 2, 3])), U8, 6, "SCALAR")
d.j["meshes"] = [{"primitives": [{"attributes": {"POSITION": p, "NORMAL": n}, "indices": i}]}]
d.j["nodes"] = [{"mesh": 0}]
d.j["scenes"] = [{"nodes": [0]}]
d.write_glb("threejs_interleaved.glb")

# Strips, fans, a non-indexed list, points and lines in one mesh.
d = Doc()
p = d.accessor(d.view(f32(quad)), FLOAT, 4, "VEC3")
strip = d.accessor(d.view(u16([1, 2, 0, 3])), U16, 4, "SCALAR")
fan = d.accessor(d.view(u32v := struct.pack("<4I", 0, 1, 2, 3)), U32, 4, "SCALAR")
tri = d.accessor(d.view(f32([0, 0, 1, 1, 0, 1, 0, 1, 1])), FLOAT, 3, "VEC3")
d.j["meshes"] = [{"primitives": [
    {"attributes": {"POSITION": p}, "indices": strip, "mode": 5},
    {"attributes": {"POSITION": p}, "indices": fan, "mode": 6},
    {"attributes": {"POSITION": tri}},
    {"attributes": {"POSITION": p}, "mode": 0},
    {"attributes": {"POSITION": p}, "indices": strip, "mode": 1},
    {"attributes": {"POSITION": p}, "mode": 2},
    {"attributes": {"POSITION": p}, "mode": 3}]}]
d.j["nodes"] = [{"mesh": 0}]
# Two scenes and no "scene": scene 0 is shown.
d.j["nodes"].append({"mesh": 0, "translation": [0, 0, 100]})
d.j["scenes"] = [{"nodes": [0]}, {"nodes": [1]}]
d.write_gltf("modes_and_scenes.gltf")
# Only points and lines.
d.j["meshes"][0]["primitives"] = d.j["meshes"][0]["primitives"][3:]
open("points_and_lines_only.gltf", "w").write(json.dumps(d.j, indent=2) + "\n")

# KHR_mesh_quantization: normalized SHORT positions scaled by the node, and
# plain UNSIGNED_BYTE positions.
d = Doc()
q16 = d.accessor(d.view(i16([0, 0, 0, 0, 32767, 0, 0, 0, 32767, 32767, 0, 0, -32768, 32767, 0, 0])), I16, 4,
                 "VEC3", normalized=True, byteOffset=0)
d.j["bufferViews"][-1]["byteStride"] = 8
q8 = d.accessor(d.view(u8([0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0])), U8, 3, "VEC3")
d.j["bufferViews"][-1]["byteStride"] = 4
i = d.accessor(d.view(u16([0, 1, 2, 0, 2, 3])), U16, 6, "SCALAR")
d.j["meshes"] = [{"primitives": [{"attributes": {"POSITION": q16}, "indices": i}]},
                 {"primitives": [{"attributes": {"POSITION": q8}}]}]
d.j["nodes"] = [{"mesh": 0, "scale": [4, 4, 4]}, {"mesh": 1, "translation": [0, 0, 10]}]
d.j["scenes"] = [{"nodes": [0, 1]}]
d.j["extensionsUsed"] = ["KHR_mesh_quantization"]
d.j["extensionsRequired"] = ["KHR_mesh_quantization"]
d.write_gltf("quantized_positions.gltf")
del d.j["extensionsUsed"]
del d.j["extensionsRequired"]
d.write_gltf("quantized_without_extension.gltf")

# Sparse accessors: one on top of a bufferView (moves vertex 2), one without
# a bufferView (zeros, then two vertices set).
d = Doc()
base = d.view(f32(quad))
si = d.view(u16([2]))
sv = d.view(f32([3, 3, 0]))
a = d.accessor(base, FLOAT, 4, "VEC3",
               sparse={"count": 1, "indices": {"bufferView": si, "componentType": U16},
                       "values": {"bufferView": sv}})
si2 = d.view(u8([1, 2]))
sv2 = d.view(f32([1, 0, 0, 0, 1, 0]))
b = d.accessor(None, FLOAT, 3, "VEC3",
               sparse={"count": 2, "indices": {"bufferView": si2, "componentType": U8},
                       "values": {"bufferView": sv2}})
i = d.accessor(d.view(u16([0, 1, 2, 0, 2, 3])), U16, 6, "SCALAR")
d.j["meshes"] = [{"primitives": [{"attributes": {"POSITION": a}, "indices": i},
                                 {"attributes": {"POSITION": b}}]}]
d.j["nodes"] = [{"mesh": 0}]
d.j["scenes"] = [{"nodes": [0]}]
d.write_gltf("sparse_positions.gltf")
# A sparse index past the accessor's count.
d.j["accessors"][b]["count"] = 2
d.j["meshes"][0]["primitives"] = d.j["meshes"][0]["primitives"][1:]
d.j["meshes"][0]["primitives"][0]["mode"] = 4
open("sparse_index_out_of_range.gltf", "w").write(json.dumps(d.j, indent=2) + "\n")

# Compressed geometry the reader cannot decode.
for ext, fname in (("KHR_draco_mesh_compression", "draco_required.gltf"),
                   ("EXT_meshopt_compression", "meshopt_required.gltf")):
    d = Doc()
    p = d.accessor(None, FLOAT, 3, "VEC3")
    d.view(b"\0" * 16)
    d.j["meshes"] = [{"primitives": [{"attributes": {"POSITION": p},
                                      "extensions": {ext: {"bufferView": 0, "attributes": {"POSITION": 0}}}}]}]
    d.j["nodes"] = [{"mesh": 0}]
    d.j["scenes"] = [{"nodes": [0]}]
    d.j["extensionsUsed"] = [ext]
    d.j["extensionsRequired"] = [ext]
    d.write_gltf(fname)

# Draco only in extensionsUsed and no uncompressed fallback.
d = Doc()
p = d.accessor(None, FLOAT, 3, "VEC3")
d.view(b"\0" * 16)
d.j["meshes"] = [{"primitives": [{"attributes": {"POSITION": p},
                                  "extensions": {"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}}}]}]
d.j["nodes"] = [{"mesh": 0}]
d.j["scenes"] = [{"nodes": [0]}]
d.j["extensionsUsed"] = ["KHR_draco_mesh_compression"]
d.write_gltf("draco_used_no_fallback.gltf")
