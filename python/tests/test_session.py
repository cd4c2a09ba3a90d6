"""Sessions: read, write, round trips, and errors with the library's message."""
import json

import numpy as np
import pytest

import autosculpt as a


def test_read_demo(demo_path):
    s = a.read_session(str(demo_path))
    assert [f.index for f in s.frames] == [0, 4]
    assert [len(f.strokes()) for f in s.frames] == [6, 3]
    f4 = s.frames[1]
    assert f4.start_kind == "copy" and f4.copy_of == 0 and s.frames[0].start_kind == "base"
    ops = f4.operations
    assert isinstance(ops[0], a.Manipulation) and ops[0].op == a.ManipulationOp.Rotate
    assert isinstance(ops[1], a.Stroke) and ops[1].brush == a.BrushType.Clay
    st = s.frames[0].strokes()[0]
    assert st.positions.shape == (8, 3) and np.allclose(st.pressures, 0.8)
    assert st.samples[0].frame == 0 and st.samples[3].index == 3  # reindexed on read


def test_save_load_save_is_byte_identical(demo_path, tmp_path):
    s = a.read_session(str(demo_path))
    first = tmp_path / "a.autosculpt.json"
    a.write_session(s, str(first))
    back = a.read_session(str(first))
    assert a.sessions_equal(s, back), a.session_difference(s, back)
    second = tmp_path / "b.autosculpt.json"
    a.write_session(back, str(second))
    assert first.read_bytes() == second.read_bytes()
    assert a.serialize_session(back) == first.read_text()


def test_session_built_in_python_round_trips(tmp_path):
    t = np.linspace(0.0, 0.5, 6)
    p = np.stack([np.cos(t), np.sin(t), np.full(6, 0.1)], axis=1)
    p /= np.linalg.norm(p, axis=1)[:, None]
    f0 = a.Keyframe(0, [a.Stroke(p, id=1, brush=a.BrushType.Clay, radius=0.1, normals=p)])
    f1 = a.Keyframe(3, [a.Manipulation.rotate([0, 0, 1], 0.25, id=2),
                        a.Stroke(p[:4], id=3, brush=a.BrushType.Clay, radius=0.1, normals=p[:4])], copy_of=0)
    s = a.Session()
    s.frames = [f0, f1]
    s.reindex()
    path = tmp_path / "built.autosculpt.json"
    a.write_session(s, str(path))
    back = a.read_session(str(path))
    assert a.sessions_equal(s, back), a.session_difference(s, back)
    assert np.array_equal(back.frames[1].strokes()[0].positions, p[:4])
    assert back.frames[1].copy_of == 0
    assert s.next_id() == 4


def test_editing_through_copies(demo_path):
    s = a.read_session(str(demo_path))
    frames = s.frames
    f = frames[1]
    f.operations = f.operations[:2]
    frames[1] = f
    s.frames = frames
    assert len(s.frames[1].operations) == 2
    other = a.read_session(str(demo_path))
    assert not a.sessions_equal(s, other)
    assert "operations" in a.session_difference(s, other)


def test_error_names_file_json_path_and_problem(demo_path, tmp_path):
    d = json.loads(demo_path.read_text())
    d["frames"][0]["operations"][0]["samples"][0]["p"] = [1, 2]
    bad = tmp_path / "bad.autosculpt.json"
    bad.write_text(json.dumps(d))
    with pytest.raises(a.Error) as e:
        a.read_session(str(bad))
    assert e.value.file == str(bad)
    assert e.value.path == "frames[0].operations[0].samples[0].p"
    assert e.value.message == "expected an array of 3 numbers, got an array of 2 elements"
    assert str(e.value) == f"{bad}: frames[0].operations[0].samples[0].p: {e.value.message}"


def test_errors_on_bad_input(tmp_path):
    with pytest.raises(a.Error, match="nowhere.autosculpt.json"):
        a.read_session(str(tmp_path / "nowhere.autosculpt.json"))
    with pytest.raises(a.Error, match=r"^x.json: line 1, column"):
        a.parse_session("{ not json", "x.json")
    with pytest.raises(a.Error) as e:
        a.parse_session('{"format": "autosculpt.session", "version": 7, "frames": []}', "v.json")
    assert e.value.path == "version"
    assert isinstance(e.value, Exception) and not isinstance(e.value, ValueError)


def test_write_refuses_what_the_reader_would_reject(tmp_path):
    p = np.array([[0.0, 0.0, 1.0], [np.nan, 0.0, 1.0]])
    s = a.Session()
    s.frames = [a.Keyframe(0, [a.Stroke(p, id=1, radius=0.1)])]
    with pytest.raises(a.Error, match=r"frames\[0\]\.operations\[0\]\.samples\[1\]\.p"):
        a.write_session(s, str(tmp_path / "nan.autosculpt.json"))
    assert not (tmp_path / "nan.autosculpt.json").exists()


def test_replay_gives_the_sculpted_shape(demo_path):
    s = a.read_session(str(demo_path))
    start = s.frames[0].current_mesh  # read: the base shape, no strokes
    assert start == a.make_icosphere(5)
    a.replay_session(s)
    sculpted = s.frames[0].current_mesh
    assert sculpted != start and sculpted.vertices.shape[1] == 3
    assert s.frames[1].start_mesh == sculpted  # frame 4 starts as a copy of frame 0
