"""HintJob: the add-on's hints on a library thread give what the tools give called one by one."""
import time

import numpy as np
import pytest

import autosculpt as a


def same_strokes(xs, ys):
    return len(xs) == len(ys) and all(
        np.array_equal(x.positions, y.positions) and np.array_equal(x.normals, y.normals) for x, y in zip(xs, ys))


def test_hint_job_gives_the_tools_hints(demo_path):
    text = demo_path.read_text()
    job = a.HintJob(text, 1, across=True, within=True, propagation=True, manipulation=True, name="demo")
    assert job.frame == 1
    assert job.wait(60.0) and job.done()
    r = job.result()
    assert set(r) == {"across", "propagation", "within", "manipulation", "elapsed_ms"}
    assert r["elapsed_ms"] > 0

    s = a.parse_session(text, name="demo")
    p = a.BrushPredictor()
    p.set_source(s.frames[0])
    ref = p.predict(s.frames[1])
    assert [x.source for x in r["across"].hints] == [x.source for x in ref.hints] and ref.hints
    assert same_strokes(r["across"].hints, ref.hints)
    prop = a.propagate_to_frame(s, 0, 1)
    assert same_strokes([x.stroke for x in r["propagation"].strokes], [x.stroke for x in prop.strokes])
    assert r["within"] is not None  # frame 1 has 4 strokes: the within-frame tool ran
    wf = a.hint_within_frame(s, 1, count=1)
    assert same_strokes([x.stroke for x in r["within"].strokes], [x.stroke for x in wf.strokes])
    assert r["manipulation"] is None  # needs two earlier frames


def test_hint_job_runs_only_what_is_asked(demo_path):
    r = a.HintJob(demo_path.read_text(), 0).result()
    assert r["across"] is None and r["within"] is None and r["propagation"] is None and r["manipulation"] is None
    r = a.HintJob(demo_path.read_text(), 1, across=False).result()
    assert r["across"] is None


def test_hint_job_errors_come_back_from_result(demo_path):
    job = a.HintJob('{"format": "autosculpt-session", "version": 1, "frames": [', 0, name="broken.json")
    with pytest.raises(a.Error, match="broken.json"):
        job.result()
    with pytest.raises(a.Error, match="frame position 5"):
        a.HintJob(demo_path.read_text(), 5).result()


def test_a_dropped_job_runs_to_its_end_without_harm(demo_path):
    text = demo_path.read_text()
    for _ in range(4):
        a.HintJob(text, 1)  # dropped at once, still running
    job = a.HintJob(text, 1)
    t0 = time.monotonic()
    while not job.done() and time.monotonic() - t0 < 60:
        time.sleep(0.01)
    assert job.done() and job.result()["across"] is not None


def test_wait_for_hint_jobs(demo_path):
    job = a.HintJob(demo_path.read_text(), 1)
    assert a.wait_for_hint_jobs(60.0) and job.done()
    assert a.wait_for_hint_jobs(0.0)  # none runs


def test_the_interpreter_exits_while_a_job_runs(demo_path, tmp_path):
    import subprocess
    import sys
    code = ("import autosculpt, sys; t = open(sys.argv[1]).read(); jobs = [autosculpt.HintJob(t, 1) for _ in range(3)]; "
            "print('started')")
    p = subprocess.run([sys.executable, "-c", code, str(demo_path)], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and p.stdout.strip() == "started", p.stderr
