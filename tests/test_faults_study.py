"""Studies under faults: a second sweep into a folder in use, a sweep killed with SIGKILL and resumed, corrupt
case files and study.json, an unreachable scheduler, limits on cases and workers."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import warnings
from concurrent.futures import ThreadPoolExecutor

import pytest

from hbexu.cli import main
from hbexu.errors import HbexuInputError, HbexuWarning
from hbexu.study import run_study, study_from_mapping
from hbexu.study.store import case_path, study_lock

pytest.importorskip("distributed")

SPEEDS = [20, 22, 24, 26, 28, 30]
STUDY = ("[scenario]\nname = 'pedestrian-van'\n[base]\nsolver = { end_time_s = 0.1 }\n[vary]\n"
         f"speed_kmh = {SPEEDS}\n")


def study():
    return study_from_mapping({"scenario": {"name": "pedestrian-van"}, "base": {"solver": {"end_time_s": 0.1}},
                               "vary": {"speed_kmh": SPEEDS}})


def wait_for(condition, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.02)


def running_record(out) -> bool:
    try:
        runs = json.loads((out / "study.json").read_text())["runs"]
    except (FileNotFoundError, json.JSONDecodeError, KeyError):
        return False
    return bool(runs) and runs[-1]["status"] == "running"


def test_a_concurrent_sweep_is_refused_and_a_killed_one_is_recognised_and_resumed(tmp_path, capsys):
    out = tmp_path / "study"
    (tmp_path / "speeds.toml").write_text(STUDY)
    sweep = subprocess.Popen([sys.executable, "-m", "hbexu", "sweep", str(tmp_path / "speeds.toml"), "--out", str(out),
                              "--workers", "1", "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                             start_new_session=True)  # its own process group: the Dask workers die with it
    try:
        wait_for(lambda: running_record(out) or sweep.poll() is not None, 120, "the sweep to start its cases")
        assert sweep.poll() is None, sweep.stderr.read().decode()
        # a second sweep into the same folder, while the first computes
        started = time.perf_counter()
        assert main(["sweep", str(tmp_path / "speeds.toml"), "--out", str(out), "--workers", "1", "--quiet"]) == 2
        (line,) = capsys.readouterr().err.splitlines()
        assert f"is in use by another hbexu sweep (pid {sweep.pid} on " in line
        assert time.perf_counter() - started < 5.0
        # kill -9 once a case is written
        wait_for(lambda: any((out / "cases").glob("*/results.json")), 120, "the first case")
        os.killpg(sweep.pid, signal.SIGKILL)
        sweep.wait(timeout=30)
    finally:
        if sweep.poll() is None:
            os.killpg(sweep.pid, signal.SIGKILL)
            sweep.wait(timeout=30)
    record = json.loads((out / "study.json").read_text())["runs"][-1]
    assert record["status"] == "running" and record["pid"] == sweep.pid  # nothing could record the kill
    with ThreadPoolExecutor(max_workers=1) as executor:
        summary = run_study(study(), out, executor)
    assert len(summary.resumed) >= 1 and len(summary.resumed) + len(summary.computed) == len(SPEEDS)
    assert not summary.failed
    runs = json.loads((out / "study.json").read_text())["runs"]
    assert [r["status"] for r in runs] == ["abandoned", "finished"]
    assert "killed" in runs[0]["note"] and runs[1]["cases_computed"] == len(summary.computed)


def test_a_folder_locked_by_another_process_is_refused_before_a_cluster_starts(tmp_path, capsys):
    (tmp_path / "speeds.toml").write_text(STUDY)
    (tmp_path / "study").mkdir()
    with study_lock(tmp_path / "study") as holder:  # as another sweep holds it
        started = time.perf_counter()
        assert main(["sweep", str(tmp_path / "speeds.toml"), "--out", str(tmp_path / "study")]) == 2
        assert time.perf_counter() - started < 2.0
    assert f"(pid {holder['pid']} on " in capsys.readouterr().err
    with study_lock(tmp_path / "study"):  # released: taken again at once
        pass


def test_corrupt_case_files_and_study_json_are_rerun_with_warnings(tmp_path):
    cases = study().cases[:3]
    small = study_from_mapping({"scenario": {"name": "pedestrian-van"}, "base": {"solver": {"end_time_s": 0.1}},
                                "vary": {"speed_kmh": SPEEDS[:3]}})
    assert [c.case_id for c in small.cases] == [c.case_id for c in cases]
    with ThreadPoolExecutor(max_workers=1) as executor:
        run_study(small, tmp_path, executor)
        case_path(tmp_path, cases[0].case_id).write_bytes(b"\xff\xfe\x00 not text")
        case_path(tmp_path, cases[1].case_id).write_text("[1, 2, 3]")
        (tmp_path / "study.json").write_text('{"runs": [')
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            summary = run_study(small, tmp_path, executor)
    messages = [str(w.message) for w in caught if issubclass(w.category, HbexuWarning)]
    assert any(f"case {cases[0].case_id}" in m and "not UTF-8" in m and "runs again" in m for m in messages)
    assert any(f"case {cases[1].case_id}" in m and "JSON list" in m for m in messages)
    assert any("study.json" in m and "kept as study.json.corrupt-" in m for m in messages)
    assert sorted(summary.computed) == sorted(c.case_id for c in cases[:2])
    assert summary.resumed == (cases[2].case_id,)
    assert len(list(tmp_path.glob("study.json.corrupt-*"))) == 1
    assert [r["status"] for r in json.loads((tmp_path / "study.json").read_text())["runs"]] == ["finished"]


def test_an_unreachable_scheduler_fails_at_once(tmp_path):
    from hbexu.study import dask_executor

    started = time.perf_counter()
    with pytest.raises(HbexuInputError, match="cannot reach the Dask scheduler at tcp://127.0.0.1:9"):
        with dask_executor("tcp://127.0.0.1:9"):
            pass
    assert time.perf_counter() - started < 3.0


def test_study_size_and_workers_are_bounded_before_anything_starts():
    from hbexu.study.executors import check_workers, max_local_workers

    values = list(range(20, 60))
    with pytest.raises(HbexuInputError, match="64000 cases, more than the limit of 10000"):
        study_from_mapping({"scenario": {"name": "pedestrian-van"},
                            "vary": {"speed_kmh": values, "deceleration_m_s2": [v / 10 for v in values],
                                     "initial_gap_m": [v / 1000 for v in values]}})
    assert len(study_from_mapping({"scenario": {"name": "pedestrian-van"}, "vary": {"speed_kmh": values}},
                                  max_cases=40).cases) == 40
    with pytest.raises(HbexuInputError, match="the study has 2000000 cases"):
        study_from_mapping({"scenario": {"name": "pedestrian-van"}, "sampling": {"method": "random",
                            "samples": 2_000_000}, "vary": {"speed_kmh": {"low": 20, "high": 40}}})
    with pytest.raises(HbexuInputError, match="stature_m must be in"):
        study_from_mapping({"scenario": {"name": "pedestrian-van"}, "vary": {"stature_m": [1.8, 5.0]}})
    limit = max_local_workers()
    with pytest.raises(HbexuInputError, match=f"limit of {limit} local worker processes.*; raise it with "
                                              f"--max-workers {limit + 1}$"):
        check_workers(limit + 1, None)
    with pytest.raises(HbexuInputError, match=f"; raise it with max_workers={limit + 1}$"):
        check_workers(limit + 1, None, raise_with="max_workers={}")
    with pytest.raises(HbexuInputError, match=r"local worker processes \([^)]*\)$"):  # nothing to raise it with
        check_workers(limit + 1, None, raise_with=None)
    assert check_workers(limit + 1, None, max_workers=limit + 1) == limit + 1
    assert check_workers(1000, "tcp://host:8786") == 1000  # remote workers are the cluster's business
