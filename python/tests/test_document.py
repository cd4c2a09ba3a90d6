"""SculptDocument: sculpt, undo exactly, accept a suggestion, replay, export glTF."""
import struct

import numpy as np
import pytest

import autosculpt as a
from test_autocomplete import meridian, on_sphere, stroke


def test_sculpt_undo_redo_is_exact():
    doc = a.SculptDocument()
    assert doc.add_frame_from_base(0) == 0 and doc.current_frame == 0
    base = doc.mesh()
    assert base == a.make_icosphere(5)
    doc.apply(stroke(0, a.BrushType.Clay, 0.15, on_sphere(0.3, np.linspace(-0.6, 0.6, 8))))
    clay = doc.mesh()
    ids = doc.apply(stroke(0, a.BrushType.Drag, 0.2, [[0, 0, 1], [0, 0, 1.3], [0, 0, 1.6]]))
    assert len(ids) == 1 and doc.mesh().vertices[:, 2].max() > 1.4
    assert doc.undo() and doc.mesh() == clay and doc.can_redo
    assert doc.redo() and doc.mesh().vertices[:, 2].max() > 1.4
    assert doc.undo() and doc.undo() and doc.mesh() == base and not doc.undo()


def test_bad_stroke_changes_nothing():
    doc = a.SculptDocument()
    doc.add_frame_from_base(0)
    with pytest.raises(a.Error):
        doc.apply(stroke(0, a.BrushType.Clay, -1.0, on_sphere(0.3, [0.0, 0.2])))
    assert not doc.can_undo and len(doc.session().frames[0].operations) == 0


def test_accepted_clone_replays_to_the_same_shape(tmp_path):
    doc = a.SculptDocument()
    doc.add_frame_from_base(0)
    for lat in (-0.4, 0.0, 0.4):
        doc.apply(stroke(0, a.BrushType.Draw, 0.07, on_sphere(lat, [-0.15, 0.0, 0.15])))
    clone = a.clone_workflow(doc.session(), meridian(0, 0.0), meridian(0, 2.0))
    assert len(a.accept(doc, clone, strokes=[0, 2])) == 2
    s = doc.session()
    assert [st.origin for st in s.frames[0].strokes()][-2:] == [a.StrokeOrigin.Clone] * 2
    doc.add_frame_copy(12, 0)
    doc.apply(a.Manipulation.rotate([0, 0, 1], 0.7))
    s = doc.session()
    path = tmp_path / "doc.autosculpt.json"
    a.write_session(s, str(path))
    back = a.read_session(str(path))
    a.replay_session(back)  # the document's invariant: the file replays to its shapes
    assert [f.current_mesh for f in back.frames] == [f.current_mesh for f in s.frames]
    again = a.SculptDocument(back)
    assert again.frame_count == 2 and again.mesh(1) == doc.mesh(1)


def test_animation_export(tmp_path):
    doc = a.SculptDocument()
    doc.add_frame_from_base(0)
    doc.apply(stroke(0, a.BrushType.Clay, 0.15, on_sphere(0.3, np.linspace(-0.6, 0.6, 8))))
    doc.add_frame_copy(10, 0)
    doc.apply(a.Manipulation.translate([0.5, 0.0, 0.0]))
    glb = a.serialize_animation_glb(doc.session(), frame_rate=30.0)
    magic, version, length = struct.unpack("<4sII", glb[:12])
    assert (magic, version, length) == (b"glTF", 2, len(glb))
    path = tmp_path / "anim.glb"
    a.write_animation_glb(doc.session(), str(path), frame_rate=30.0)
    assert path.read_bytes() == glb
    back, first = a.read_mesh(str(path)), doc.session().frames[0].current_mesh  # the morph targets' base
    assert np.array_equal(back.triangles, first.triangles)
    assert np.allclose(back.vertices, first.vertices, rtol=0, atol=1e-6)  # stored as float32
    with pytest.raises(a.Error):
        a.serialize_animation_glb(a.Session())
