"""The autocomplete tools on sessions built in Python and replayed."""
import numpy as np
import pytest

import autosculpt as a


def on_sphere(lat, lon):
    lat, lon = np.broadcast_arrays(np.asarray(lat, float), np.asarray(lon, float))
    return np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], axis=-1)


def stroke(id, brush, radius, points):
    points = np.asarray(points, float)
    return a.Stroke(points, id=id, brush=brush, radius=radius,
                    normals=points / np.linalg.norm(points, axis=1)[:, None])


def session(*frames):
    s = a.Session()
    s.frames = list(frames)
    s.reindex()
    a.replay_session(s)
    return s


def ribs():
    """Frame 0: three draw ribs across the meridian at longitude 0."""
    return a.Keyframe(0, [stroke(i + 1, a.BrushType.Draw, 0.07, on_sphere(lat, [-0.15, 0.0, 0.15]))
                          for i, lat in enumerate([-0.4, 0.0, 0.4])])


def meridian(frame, lon):
    return a.CloneGesture(frame, on_sphere(np.linspace(-0.6, 0.6, 13), lon))


def test_clone_onto_another_meridian():
    s = session(ribs())
    c = a.clone_workflow(s, meridian(0, 0.0), meridian(0, 2.0))
    assert c.tool == a.SuggestionTool.Clone and c.frame == 0 and len(c.strokes) == 3
    for sug, lat in zip(sorted(c.strokes, key=lambda x: x.stroke.centroid()[2]), [-0.4, 0.0, 0.4]):
        assert sug.provenance.tool == a.SuggestionTool.Clone and len(sug.provenance.source_strokes) == 1
        # the rib turned with the gesture: centred on longitude 2, at its latitude
        target = on_sphere(lat, 2.0)
        assert np.linalg.norm(sug.stroke.centroid() / np.linalg.norm(sug.stroke.centroid()) - target) < 0.07
    assert a.origin_of(a.SuggestionTool.Clone) == a.StrokeOrigin.Clone


def test_clone_refuses_bad_gestures():
    s = session(ribs())
    with pytest.raises(ValueError, match=r"CloneGesture.points: expected an array of shape \(n, 3\)"):
        a.CloneGesture(0, np.zeros((4, 2)))
    with pytest.raises(a.Error):
        a.clone_workflow(s, a.CloneGesture(0, np.zeros((2, 3))), meridian(0, 2.0))


def test_interpolation_grows_the_horn():
    f0 = ribs()
    f8 = a.Keyframe(8, [a.Manipulation.rotate([0, 0, 1], 0.6, id=10),
                        stroke(11, a.BrushType.Drag, 0.2, [[0, 0, 1], [0, 0, 1.25], [0, 0, 1.5]])], copy_of=0)
    s = session(f0, f8)
    tops = [b.mesh.vertices[:, 2].max() for b in a.interpolate(s, 0, 1, 3)]
    end = s.frames[1].current_mesh.vertices[:, 2].max()
    assert len(tops) == 3 and 1.0 < tops[0] < tops[1] < tops[2] < end
    b = a.interpolate(s, 0, 1, 1, method=a.InterpolationMethod.Workflow)[0]
    assert b.t == 0.5 and all(op.origin == a.StrokeOrigin.Interpolation for op in b.operations)


def test_blend_vertices():
    m = a.make_icosphere(2)
    big = a.TriangleMesh(m.vertices * 2.0, m.triangles)
    half = a.blend_vertices(m, big, 0.5)
    assert np.allclose(half.vertices, m.vertices * 1.5)
    with pytest.raises(a.Error):
        a.blend_vertices(m, a.make_icosphere(1), 0.5)


def test_within_frame_hint_continues_a_row():
    bumps = [stroke(i + 1, a.BrushType.Clay, 0.06, on_sphere([0.2, 0.2], [0.3 * i - 0.03, 0.3 * i + 0.03]))
             for i in range(4)]
    s = session(a.Keyframe(0, bumps))
    h = a.hint_within_frame(s, 0)
    assert h.tool == a.SuggestionTool.BrushHintWithin and len(h.strokes) == 1
    c = h.strokes[0].stroke.centroid()
    assert np.linalg.norm(c - on_sphere(0.2, 1.2)) < 0.06  # the fifth bump
    assert len(a.hint_within_frame(s, 0, count=3).strokes) == 3
    assert a.hint_within_frame(session(a.Keyframe(0, bumps[:2])), 0).empty()


def test_mirror_hint_gives_the_second_of_a_pair():
    eyes = [stroke(1, a.BrushType.Draw, 0.06, on_sphere(0.3, [0.5, 0.55])),
            stroke(2, a.BrushType.Draw, 0.06, on_sphere(0.3, [-0.5, -0.55]))]
    ear = stroke(3, a.BrushType.Clay, 0.08, on_sphere([0.6, 0.7], [0.9, 1.0]))
    s = session(a.Keyframe(0, eyes + [ear]))
    h = a.hint_mirror(s, 0)
    assert h.tool == a.SuggestionTool.BrushHintWithin and len(h.strokes) == 1
    c = h.strokes[0].stroke.centroid()
    want = np.mean(on_sphere([0.6, 0.7], [-0.9, -1.0]), axis=0)  # the ear mirrored across y = 0
    assert np.linalg.norm(c / np.linalg.norm(c) - want / np.linalg.norm(want)) < 0.03
    assert h.strokes[0].provenance.source_strokes == [3]
    assert a.hint_mirror(session(a.Keyframe(0, eyes)), 0).empty()  # nothing one-sided yet
    with pytest.raises(a.Error):
        a.hint_mirror(s, 3)


def test_manipulation_hint_extrapolates_the_turn():
    frames = [a.Keyframe(0, [stroke(1, a.BrushType.Clay, 0.1, on_sphere(0.3, [0.0, 0.2, 0.4]))])]
    for k in range(1, 4):
        ops = [a.Manipulation.rotate([0, 0, 1], 0.2, id=10 + k)] if k < 3 else []
        frames.append(a.Keyframe(4 * k, ops, copy_of=4 * (k - 1)))
    s = session(*frames)
    h = a.manipulation_hint(s, 3)
    assert h.frames_used >= 2 and h.suggestion.tool == a.SuggestionTool.ManipulationHint
    R = h.start_to_suggested[:3, :3]
    assert np.isclose(np.arctan2(R[1, 0], R[0, 0]), 0.2, atol=1e-6)
    assert h.initial_shape.vertex_count == s.frames[3].start_mesh.vertex_count


def test_propagation_across_frames(tadpole_path):
    s = a.read_session(str(tadpole_path))
    a.replay_session(s)
    p = a.propagate_to_frame(s, 0, 1)
    assert p.tool == a.SuggestionTool.Propagation and p.frame == 1
    sources = {st.id for st in s.frames[0].strokes()}
    for sug in p.strokes:
        assert set(sug.provenance.source_strokes) <= sources
    with pytest.raises(ValueError, match="unknown deformation"):
        a.propagate_to_frame(s, 0, 1, deformation="magic")
    with pytest.raises(a.Error):
        a.propagate_to_frame(s, 0, 0)


def test_clone_tool_keeps_the_source_between_targets():
    s = session(ribs())
    tool = a.CloneTool()
    tool.set_source(s, meridian(0, 0.0))
    assert tool.marked == [1, 2, 3] and tool.preview.empty()
    first = tool.set_target(s, meridian(0, 2.0))
    second = tool.set_target(s, meridian(0, -2.0))  # replaces the preview
    assert len(first.strokes) == len(second.strokes) == 3
    assert tool.preview.strokes[0].stroke.centroid()[1] < 0
    once = a.clone_workflow(s, meridian(0, 0.0), meridian(0, -2.0))
    assert [np.array_equal(x.stroke.positions, y.stroke.positions) for x, y in zip(once.strokes, second.strokes)] == [True] * 3
    tool.set_source(s, meridian(0, 0.0), strokes=[2])
    assert tool.marked == [2]
    tool.clear_target()
    assert tool.preview.empty()


def test_within_frame_hint_tool_and_alternatives():
    bumps = [stroke(i + 1, a.BrushType.Clay, 0.06, on_sphere([0.2, 0.2], [0.3 * i - 0.03, 0.3 * i + 0.03]))
             for i in range(4)]
    s = session(a.Keyframe(0, bumps))
    tool = a.WithinFrameHint()
    h = tool.update(s, 0)
    once = a.hint_within_frame(s, 0)
    assert np.array_equal(h.strokes[0].stroke.positions, once.strokes[0].stroke.positions)
    alts = tool.alternatives(s, 0, 3)
    assert 1 <= len(alts) <= 3 and all(x.tool == a.SuggestionTool.BrushHintWithin for x in alts)


def test_workflow_interpolator():
    f8 = a.Keyframe(8, [a.Manipulation.rotate([0, 0, 1], 0.6, id=10),
                        stroke(11, a.BrushType.Drag, 0.2, [[0, 0, 1], [0, 0, 1.25], [0, 0, 1.5]])], copy_of=0)
    s = session(ribs(), f8)
    w = a.WorkflowInterpolator(s, 0, 1)
    assert w.method == a.InterpolationMethod.Workflow
    assert w.at(0.5).mesh == a.interpolate(s, 0, 1, 1)[0].mesh
    assert w.at(1.0).mesh == s.frames[1].current_mesh  # t = 1 replays B's operations on A: B
    assert len(w.operations(0.5)) == 2
    with pytest.raises(a.Error):
        w.at(-1.0)
