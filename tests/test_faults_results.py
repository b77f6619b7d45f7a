"""Result directories under faults: a write killed at every step, files from another run, corrupt files.

Readers must see the old result or none, never a mixture: new channels under an old results.json is the
failure this guards against (a report that shows one run's peak beside another run's curves).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from hbexu.analysis import Channel
from hbexu.errors import FailedResultError, HbexuInputError, IncompleteResultError
from hbexu.render.motion import load_motion
from hbexu.results import MANIFEST_KEY, read_result_document, read_results, write_results
import hbexu.results as results_module


def pose_arrays(offset_m: float) -> dict[str, np.ndarray]:
    """A standing subject's poses at two instants, shifted by ``offset_m`` along x (a stored motion)."""
    from hbexu.kinematics import place_on_floor
    from hbexu.subject import make_subject

    subject = make_subject()
    poses = place_on_floor(subject.segments, subject.joints, {})
    arrays = {"time_s": np.array([0.0, 0.001])}
    for name, pose in poses.items():
        arrays[f"{name}_position_m"] = np.array([pose.position_m + [offset_m, 0, 0]] * 2)
        arrays[f"{name}_rotation"] = np.array([pose.rotation] * 2)
    return arrays


def result(label: float) -> tuple[dict, dict, dict]:
    """A small result whose every number says which run it belongs to (``label``)."""
    time = np.arange(5) * 1e-3
    channels = {"head_acceleration_g": Channel("head_acceleration_g", "g", time, np.full((5, 3), label)),
                "vehicle_speed": Channel("vehicle_speed", "m/s", time, np.full(5, label))}
    document = {"scenario": "pedestrian-van", "status": "completed", "peak_g": label}
    return document, channels, pose_arrays(label)


def written(directory, label):
    document, channels, poses = result(label)
    return write_results(directory, document, channels, poses)


def seen_label(directory) -> float | None:
    """The run a reader sees (its label), or None when every reader refuses the directory; fails on a mixture."""
    try:
        document, channels = read_results(directory)
    except IncompleteResultError:
        with pytest.raises(IncompleteResultError):
            load_motion(directory)
        return None
    labels = {document["peak_g"], float(channels["vehicle_speed"].values[0]),
              float(np.unique(channels["head_acceleration_g"].values)[0]),
              float(load_motion(directory).positions_m["pelvis"][0, 0] - pose_arrays(0.0)["pelvis_position_m"][0, 0])}
    assert len({round(v, 9) for v in labels}) == 1, f"a mixture of runs: {labels}"
    return document["peak_g"]


class Killed(Exception):
    """Stands for the process being killed at a write step."""


#: the atomic file replacements of write_results with poses: marker, channels.npz, channels.csv, poses.npz,
#: results.json
WRITE_STEPS = 5


@pytest.mark.parametrize("when", ["before", "after"])
@pytest.mark.parametrize("step", range(1, WRITE_STEPS + 1))
def test_a_write_killed_at_any_step_leaves_the_old_result_or_none(tmp_path, monkeypatch, step, when):
    written(tmp_path, 1.0)
    assert seen_label(tmp_path) == 1.0
    real = results_module.atomic_write_bytes
    calls = []

    def faulty(path, data):
        calls.append(path.name)
        if len(calls) == step and when == "before":
            raise Killed(path.name)
        real(path, data)
        if len(calls) == step:
            raise Killed(path.name)

    monkeypatch.setattr(results_module, "atomic_write_bytes", faulty)
    with pytest.raises(Killed):
        written(tmp_path, 2.0)
    monkeypatch.undo()
    seen = seen_label(tmp_path)
    if step == 1 and when == "before":
        assert seen == 1.0  # nothing was touched yet
    elif step == WRITE_STEPS and when == "after":
        assert seen == 2.0  # everything was written
    else:
        assert seen is None
    assert calls[0] == "results.json"  # the old result is invalidated before anything else changes
    written(tmp_path, 3.0)  # the next write repairs the directory
    assert seen_label(tmp_path) == 3.0


def test_a_real_kill_during_the_write_leaves_no_mixture(tmp_path):
    """SIGKILL (no Python clean-up at all) right after the new channels are in place."""
    written(tmp_path, 1.0)
    script = textwrap.dedent(f"""
        import os, signal, sys
        sys.path.insert(0, {os.path.dirname(__file__)!r})
        import hbexu.results as results
        from test_faults_results import result
        real = results.atomic_write_bytes
        def killing(path, data):
            real(path, data)
            if path.name == "channels.npz":
                os.kill(os.getpid(), signal.SIGKILL)
        results.atomic_write_bytes = killing
        document, channels, poses = result(2.0)
        results.write_results({str(tmp_path)!r}, document, channels, poses)
    """)
    completed = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert completed.returncode == -signal.SIGKILL, completed.stderr
    assert seen_label(tmp_path) is None
    with pytest.raises(IncompleteResultError, match="writing it was interrupted"):
        read_result_document(tmp_path)


def test_data_files_of_another_run_are_refused(tmp_path):
    first, second = written(tmp_path / "a", 1.0), written(tmp_path / "b", 2.0)
    for name in ("channels.npz", "poses.npz"):
        (first / name).write_bytes((second / name).read_bytes())
        with pytest.raises(IncompleteResultError, match=f"{name} does not match the checksum"):
            read_results(first) if name == "channels.npz" else load_motion(first)
        written(first, 1.0)


@pytest.mark.parametrize("content, message", [
    (b"\xff\xfe\x00binary", "not UTF-8"),
    (b'{"status": "completed", ', "not valid JSON"),
    (b"[1, 2, 3]", "JSON list, not an object"),
    (b'{"status": "done"}', "status must be one of"),
    (b'{"status": "completed"}', "lists no checksums"),
])
def test_corrupt_results_json_is_an_incomplete_result(tmp_path, content, message):
    written(tmp_path, 1.0)
    (tmp_path / "results.json").write_bytes(content)
    with pytest.raises(IncompleteResultError, match=message):
        read_results(tmp_path)
    with pytest.raises(IncompleteResultError, match=message):
        load_motion(tmp_path)


@pytest.mark.parametrize("name", ["channels.npz", "poses.npz"])
def test_truncated_data_files_are_refused(tmp_path, name):
    written(tmp_path, 1.0)
    path = tmp_path / name
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    with pytest.raises(IncompleteResultError, match=f"{name} does not match"):
        read_results(tmp_path) if name == "channels.npz" else load_motion(tmp_path)
    path.unlink()
    with pytest.raises(IncompleteResultError, match=f"{name} cannot be read"):
        read_results(tmp_path) if name == "channels.npz" else load_motion(tmp_path)


def test_a_failed_run_is_read_only_when_asked(tmp_path):
    document, channels, poses = result(1.0)
    write_results(tmp_path, {**document, "status": "failed", "error": "diverged at t = 0.05 s"}, channels, poses)
    with pytest.raises(FailedResultError, match=r"did not complete \(diverged at t = 0.05 s\).*--allow-failed"):
        read_results(tmp_path)
    with pytest.raises(FailedResultError):
        load_motion(tmp_path)
    assert read_results(tmp_path, allow_failed=True)[0]["status"] == "failed"
    assert load_motion(tmp_path, allow_failed=True).frame_count == 2


def test_a_result_without_poses_removes_an_older_poses_file(tmp_path):
    written(tmp_path, 1.0)
    document, channels, _ = result(2.0)
    write_results(tmp_path, document, channels)
    assert not (tmp_path / "poses.npz").exists()
    assert set(read_result_document(tmp_path)[MANIFEST_KEY]) == {"channels.npz", "channels.csv"}


def test_the_manifest_key_is_reserved_and_nothing_is_written_for_bad_documents(tmp_path):
    document, channels, poses = result(1.0)
    with pytest.raises(HbexuInputError, match="must not hold the key 'files'"):
        write_results(tmp_path / "a", {**document, MANIFEST_KEY: {}}, channels)
    with pytest.raises(ValueError):
        write_results(tmp_path / "b", {**document, "peak_g": float("nan")}, channels)
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


@pytest.mark.parametrize("out, message", [("", "must name a folder"), ("file", "exists and is not a folder")])
def test_output_location_is_checked_before_anything_is_written(tmp_path, out, message):
    (tmp_path / "file").write_text("x")
    document, channels, poses = result(1.0)
    with pytest.raises(HbexuInputError, match=message):
        write_results(str(tmp_path / out) if out else out, document, channels, poses)
    assert [p.name for p in tmp_path.iterdir()] == ["file"]
