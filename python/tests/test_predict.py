"""predict(): the CLI's hints bit for bit; hints as arrays; errors; the GIL released."""
import subprocess
import threading

import numpy as np
import pytest

import autosculpt as a


def load(path):
    s = a.read_session(str(path))
    a.replay_session(s)  # the shapes the strokes made, as the CLI loads them
    return s


@pytest.mark.parametrize("session,frame,method", [
    ("demo", 4, "semi-causal"),
    ("demo", 4, "causal"),
    ("demo", 4, "identity"),
    ("tadpole", 8, "semi-causal"),
    ("tadpole", 24, "semi-causal"),
])
def test_prediction_equals_the_cli_bit_for_bit(session, frame, method, cli, demo_path, tadpole_path, tmp_path):
    path = demo_path if session == "demo" else tadpole_path
    out = tmp_path / "cli.hints.json"
    subprocess.run([cli, "predict", str(path), "--frame", str(frame), "--method", method, "--output", str(out)],
                   check=True, capture_output=True)
    h = a.predict(load(path), frame, method=method)
    # The hints file records the prediction's wall time: take the CLI's, compare the rest.
    h.elapsed_ms = a.read_hints(str(out)).elapsed_ms
    assert a.serialize_hints(h) == out.read_text()


def test_hints_are_objects_with_arrays(demo_path):
    h = a.predict(load(demo_path), 4)
    assert (h.frame, h.source_frame, h.method) == (4, 0, "semi-causal")
    assert sorted((m.stroke, m.source) for m in h.matches) == [(8, 1), (9, 2), (10, 5)]
    assert sorted(x.source for x in h.hints) == [3, 4, 6]
    for x in h.hints:
        assert x.positions.shape == (len(x), 3) and x.positions.dtype == np.float64
        assert np.allclose(np.linalg.norm(x.normals, axis=1), 1.0)
        assert 0.0 <= x.confidence <= 1.0 and np.all(x.radii > 0)
    assert h.elapsed_ms > 0


def test_method_as_enum_or_name(demo_path):
    s = load(demo_path)
    by_enum = a.predict(s, 4, method=a.PredictMethod.Identity)
    by_name = a.predict(s, 4, method="identity")
    by_enum.elapsed_ms = by_name.elapsed_ms = 0
    assert a.serialize_hints(by_enum) == a.serialize_hints(by_name)


def test_prediction_errors(demo_path):
    s = load(demo_path)
    with pytest.raises(a.Error, match="^frame 7 is not in the session$"):
        a.predict(s, 7)
    with pytest.raises(a.Error, match="frame 0 has no earlier frame"):
        a.predict(s, 0)
    with pytest.raises(ValueError, match="unknown prediction method 'best'; expected one of semi-causal, causal, identity"):
        a.predict(s, 4, method="best")


def test_hints_file_round_trip(demo_path, tmp_path):
    h = a.predict(load(demo_path), 4)
    path = tmp_path / "x.hints.json"
    a.write_hints(h, str(path))
    back = a.read_hints(str(path))
    assert a.serialize_hints(back) == path.read_text()
    assert [x.source for x in back.hints] == [x.source for x in h.hints]
    assert np.array_equal(back.hints[0].positions, h.hints[0].positions)


def test_predictions_run_in_threads(demo_path):
    s = load(demo_path)
    expected = a.predict(s, 4)
    expected.elapsed_ms = 0
    results = [None] * 4

    def run(i):
        h = a.predict(s, 4)
        h.elapsed_ms = 0
        results[i] = a.serialize_hints(h)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == [a.serialize_hints(expected)] * 4
