"""Samples, strokes, manipulations and meshes: NumPy arrays in and out, wrong shapes refused."""
import numpy as np
import pytest

import autosculpt as a


def arc(n=5, radius=0.1):
    t = np.linspace(0.0, 1.0, n)
    p = np.stack([np.cos(t), np.sin(t), np.zeros(n)], axis=1)
    return p, p.copy()


def test_sample_vectors_are_float64_arrays():
    s = a.Sample(p=[1.0, 2.0, 3.0], n=(0.0, 1.0, 0.0), radius=0.2, pressure=0.5)
    assert s.p.dtype == np.float64 and s.p.shape == (3,)
    assert list(s.p) == [1.0, 2.0, 3.0] and list(s.n) == [0.0, 1.0, 0.0]
    s.p = np.array([4, 5, 6])  # integers are converted
    assert list(s.p) == [4.0, 5.0, 6.0]


def test_sample_wrong_shape_is_refused():
    with pytest.raises(ValueError, match=r"Sample.p: expected an array of shape \(3,\), got \(2,\)"):
        a.Sample(p=[1.0, 2.0])
    s = a.Sample()
    with pytest.raises(ValueError, match=r"Sample.n: expected an array of shape \(3,\), got \(1, 3\)"):
        s.n = np.zeros((1, 3))


def test_stroke_from_arrays_round_trips_bit_for_bit():
    p, n = arc(7)
    p[3] = [0.1 + 1e-17, np.nextafter(0.2, 1.0), -0.0]
    pressures = np.linspace(0.2, 0.9, 7)
    s = a.Stroke(p, id=4, brush=a.BrushType.Clay, radius=0.1, normals=n, pressures=pressures)
    assert len(s) == 7 and s.mode == a.StrokeMode.Surface and s.id == 4
    assert s.positions.shape == (7, 3) and s.positions.dtype == np.float64
    assert np.array_equal(s.positions, p) and np.array_equal(s.normals, n)
    assert np.array_equal(s.pressures, pressures) and np.all(s.radii == 0.1)
    assert [x.index for x in s.samples] == list(range(7))
    assert s.arc_length() == pytest.approx(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))
    assert a.Stroke(p[:2], brush=a.BrushType.Drag).mode == a.StrokeMode.Freeform


def test_stroke_wrong_shapes_are_refused():
    p, n = arc(5)
    with pytest.raises(ValueError, match=r"Stroke.positions: expected an array of shape \(n, 3\), got \(5, 2\)"):
        a.Stroke(p[:, :2])
    with pytest.raises(ValueError, match=r"Stroke.normals: expected an array of shape \(5, 3\), got \(4, 3\)"):
        a.Stroke(p, normals=n[:4])
    with pytest.raises(ValueError, match=r"Stroke.pressures: expected an array of shape \(5,\), got \(5, 1\)"):
        a.Stroke(p, pressures=np.ones((5, 1)))
    s = a.Stroke(p)
    with pytest.raises(ValueError, match=r"Stroke.normals: expected an array of shape \(5, 3\), got \(3,\)"):
        s.normals = np.zeros(3)
    with pytest.raises(ValueError, match=r"Stroke.positions: expected an array of shape \(n, 3\), got \(2, 2, 3\)"):
        s.positions = np.zeros((2, 2, 3))


def test_assigning_positions_resizes_samples():
    p, _ = arc(5)
    s = a.Stroke(p, radius=0.3)
    s.positions = p[:3]
    assert len(s) == 3 and np.array_equal(s.positions, p[:3])
    s.positions = np.vstack([p, p])
    assert len(s) == 10 and np.all(s.radii == 0.3)


def test_attributes_are_copies():
    p, _ = arc(4)
    s = a.Stroke(p)
    s.positions[0, 0] = 99.0  # a copy: the stroke is unchanged
    assert s.positions[0, 0] == p[0, 0]
    samples = s.samples
    samples[0].pressure = 0.1
    assert s.samples[0].pressure == 1.0
    s.samples = samples  # assigning back changes it
    assert s.samples[0].pressure == 0.1


def test_manipulations():
    r = a.Manipulation.rotate([0, 0, 1], 0.5, id=3)
    assert r.op == a.ManipulationOp.Rotate and r.angle == 0.5 and r.center is None and r.id == 3
    t = a.Manipulation.translate(np.array([1.0, 2.0, 3.0]))
    assert list(t.translation) == [1.0, 2.0, 3.0]
    sc = a.Manipulation.scale([2.0, 2.0, 2.0], center=[0.0, 0.0, 1.0])
    assert list(sc.center) == [0.0, 0.0, 1.0]
    sc.center = None
    assert sc.center is None
    with pytest.raises(ValueError, match=r"Manipulation.rotate axis: expected an array of shape \(3,\), got \(2,\)"):
        a.Manipulation.rotate([0, 1], 0.5)
    with pytest.raises(ValueError, match=r"Manipulation.translation: expected an array of shape \(3,\)"):
        t.translation = np.zeros((3, 1))


def test_mesh_arrays():
    m = a.make_icosphere(2)
    assert m.vertices.shape == (162, 3) and m.triangles.shape == (320, 3) and m.triangles.dtype == np.int32
    assert np.allclose(np.linalg.norm(m.vertices, axis=1), 1.0)
    copy = a.TriangleMesh(m.vertices, m.triangles)
    assert copy == m  # the same normals, computed the same way
    assert np.array_equal(copy.normals, m.normals)


def test_mesh_bad_input_is_refused():
    m = a.make_icosphere(1)
    bad = m.triangles.copy()
    bad[5, 1] = 42
    with pytest.raises(ValueError, match="triangle 5 refers to vertex 42 of 42"):
        a.TriangleMesh(m.vertices, bad)
    with pytest.raises(ValueError, match=r"TriangleMesh.triangles: expected an array of shape \(n, 3\), got \(80, 2\)"):
        a.TriangleMesh(m.vertices, m.triangles[:, :2])
    with pytest.raises(ValueError, match=r"TriangleMesh.normals: expected an array of shape \(42, 3\)"):
        a.TriangleMesh(m.vertices, m.triangles, normals=m.normals[:10])
    with pytest.raises(a.Error, match="subdivisions"):
        a.make_icosphere(12)


def test_spec_names():
    assert a.spec_name(a.BrushType.SnakeHook) == "snake_hook"
    assert a.spec_name(a.PredictMethod.SemiCausal) == "semi-causal"
    assert a.prediction_methods() == ["semi-causal", "causal", "identity"]
