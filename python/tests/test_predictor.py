"""BrushPredictor and FrameMatcher: a host's loop, and the same answers as predict()."""
import numpy as np
import pytest

import autosculpt as a

RADIUS = 0.08


def latitude_stroke(id, surface, lat, lon0, lon1, n):
    """A clay stroke along a latitude of the egg, on its mesh (closest points)."""
    lon = np.linspace(lon0, lon1, n)
    d = np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.full(n, np.sin(lat))], axis=1)
    p, nrm, _, _ = surface.closest(d)
    return a.Stroke(p, id=id, brush=a.BrushType.Clay, radius=RADIUS, normals=nrm, pressures=np.full(n, 0.8))


def test_host_loop_one_hint_fewer_per_stroke():
    sphere = a.make_icosphere(4)
    egg = a.TriangleMesh(sphere.vertices * np.array([1.3, 1.0, 0.8]), sphere.triangles)
    q = a.SurfaceQuery(egg)
    source = a.Keyframe(0, [latitude_stroke(1, q, 0.5, 0.0, 0.9, 8), latitude_stroke(2, q, 0.1, 0.3, 0.9, 6),
                            latitude_stroke(3, q, -0.3, -0.2, 1.2, 10), latitude_stroke(4, q, -0.7, 0.4, 1.0, 5)],
                        mesh=egg)
    c, s = np.cos(0.436), np.sin(0.436)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    T = np.array([0.2, 0.0, 0.1])
    target = a.Keyframe(1, [], mesh=a.TriangleMesh(egg.vertices @ R.T + T, egg.triangles))

    predictor = a.BrushPredictor()
    predictor.set_source(source)
    counts = []
    for st in source.strokes():
        moved = a.Stroke(st.positions @ R.T + T, id=st.id + 10, brush=st.brush, radius=st.radius,
                         normals=st.normals @ R.T, pressures=st.pressures)
        target.operations = target.operations + [moved]
        h = predictor.predict(target)
        counts.append(len(h.hints))
        for hint in h.hints:  # each hint lies where the moved source stroke is
            truth = source.strokes()[hint.source - 1].positions @ R.T + T
            d = np.linalg.norm(hint.positions[:, None, :] - truth[None, :, :], axis=2).min(axis=1)
            assert d.mean() < RADIUS
        t = predictor.timings
        assert t["total"] > 0
        # Every bucket is a part of the update.
        assert t["surface"] >= 0
        parts = sum(t[k] for k in ("matching", "alignment", "surface", "backward", "forward", "output"))
        assert parts <= t["total"] * 1.0001
    assert counts == [3, 2, 1, 0]
    assert [(m.stroke, m.source) for m in predictor.stroke_pairs] == [(11, 1), (12, 2), (13, 3), (14, 4)]


def test_surface_query():
    m = a.make_icosphere(3)
    q = a.SurfaceQuery(m)
    pts = np.array([[0.0, 0.0, 2.0], [0.5, 0.0, 0.0]])
    p, n, tri, dist = q.closest(pts)
    assert p.shape == (2, 3) and n.shape == (2, 3) and tri.shape == (2,) and np.all(tri >= 0)
    assert np.allclose(np.linalg.norm(p, axis=1), 1.0, atol=1e-2) and np.allclose(dist, [1.0, 0.5], atol=1e-2)
    with pytest.raises(ValueError, match=r"expected an array of shape \(n, 3\), got \(3,\)"):
        q.closest(np.zeros(3))


def test_brush_predictor_gives_predicts_hints(demo_path):
    s = a.read_session(str(demo_path))
    a.replay_session(s)
    p = a.BrushPredictor()
    p.set_source(s.frames[0])  # frame 4 starts as a copy of frame 0: seen as it is
    h = p.predict(s.frames[1])
    ref = a.predict(s, 4)
    assert [x.source for x in h.hints] == [x.source for x in ref.hints]
    for x, y in zip(h.hints, ref.hints):
        assert np.array_equal(x.positions, y.positions) and np.array_equal(x.normals, y.normals)
    # The analogous change moves hints, never adds or drops one.
    off = a.predict(s, 4, analogous_change=False)
    assert [x.source for x in off.hints] == [x.source for x in ref.hints]


def test_portable_kernel_gives_the_same_hints_to_rounding(demo_path):
    s = a.read_session(str(demo_path))
    a.replay_session(s)
    ref = a.predict(s, 4)
    por = a.predict(s, 4, portable_kernel=True)
    assert [x.source for x in por.hints] == [x.source for x in ref.hints]
    for x, y in zip(por.hints, ref.hints):
        assert np.allclose(x.positions, y.positions, rtol=0, atol=1e-6)
    # Each kernel is deterministic.
    again = a.predict(s, 4, portable_kernel=True)
    for x, y in zip(por.hints, again.hints):
        assert np.array_equal(x.positions, y.positions)
    p = a.BrushPredictor(portable_kernel=True)
    p.set_source(s.frames[0])
    h = p.predict(s.frames[1])
    for x, y in zip(h.hints, por.hints):
        assert np.array_equal(x.positions, y.positions)


def test_brush_predictor_options():
    assert a.BrushPredictor(method="causal", refine=True) is not None
    assert a.BrushPredictor(analogous_change=False) is not None
    assert a.BrushPredictor(portable_kernel=True) is not None
    with pytest.raises(ValueError, match="identity"):
        a.BrushPredictor(method="identity")


def test_frame_matcher_stroke_by_stroke(demo_path):
    s = a.read_session(str(demo_path))
    m = a.FrameMatcher()
    m.set_source(s.frames[0])
    assert m.source_stroke_count == 6
    primaries = []
    for st in s.frames[1].strokes():
        at = m.add_stroke(st)
        c = m.result().primary(at)
        primaries.append((c.current_id, c.source_id))
    assert primaries == [(8, 1), (9, 2), (10, 5)]
    once = a.match_frames(s.frames[0], s.frames[1])
    assert [(c.current_id, c.source_id, c.score) for c in once.strokes] == \
        [(c.current_id, c.source_id, c.score) for c in m.result().strokes]
    per_sample = m.result().current_sources()
    assert len(per_sample) == 3 and per_sample[0].shape == (8, 3)
    assert m.result().primary(99) is None


def test_frame_matcher_takes_strokes_lists(demo_path):
    s = a.read_session(str(demo_path))
    m = a.FrameMatcher()
    m.set_source(s.frames[0].strokes())
    m.set_current(s.frames[1].strokes()[:2])
    assert m.current_stroke_count == 2
    m.set_current(s.frames[1].strokes())  # a prefix: only the last stroke is added
    assert m.current_stroke_count == 3
    m.clear_current()
    assert m.current_stroke_count == 0
