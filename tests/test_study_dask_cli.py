"""A study on an existing Dask cluster, as a cluster is run: a scheduler and two workers started as separate
processes with Dask's own command-line tools (``dask scheduler``, ``dask worker``) on 127.0.0.1, not an
in-process LocalCluster. The same results as serial runs, from the library and from ``hbexu sweep``."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

import hbexu
from hbexu.cli import main
from hbexu.study import dask_executor, run_pedestrian_van_case, run_study, study_from_mapping
from hbexu.study.store import case_path

pytest.importorskip("distributed")

#: differ between runs of one case (timing), everything else in results.json must be equal
TIMING_KEYS = ("wall_time_s", "steps_per_second", "real_time_factor", "case_wall_time_s", "case")
START_TIMEOUT_S = 60.0


def _dask_command() -> str:
    command = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
    if command is None:
        pytest.skip("Dask's command-line tool 'dask' is not installed")
    return command


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """``dask scheduler`` on a free port of 127.0.0.1 and two ``dask worker`` processes (one thread each); the
    workers import this hbexu (its folder first on their path). Yields the scheduler's address."""
    dask = _dask_command()
    folder = tmp_path_factory.mktemp("dask-cluster")
    scheduler_file = folder / "scheduler.json"
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(Path(hbexu.__file__).resolve().parents[1]), os.environ.get("PYTHONPATH", "")]))
    # an idle timeout ends the scheduler, and a death timeout the workers, should this process die first
    commands = [[dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                 "--scheduler-file", str(scheduler_file), "--idle-timeout", "600"]]
    commands += [[dask, "worker", "--scheduler-file", str(scheduler_file), "--nworkers", "1", "--nthreads", "1",
                  "--no-dashboard", "--memory-limit", "0", "--death-timeout", "60", "--name", f"worker-{i}",
                  "--local-directory", str(folder / f"worker-{i}")] for i in range(2)]
    processes = []
    try:
        for index, command in enumerate(commands):
            log = open(folder / f"{command[1]}-{index}.log", "wb")
            processes.append(subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=environment,
                                              cwd=folder))
            log.close()
            if index == 0:  # the workers read the scheduler's address from its file
                deadline = time.monotonic() + START_TIMEOUT_S
                while not scheduler_file.exists() or not scheduler_file.read_text().strip():
                    assert processes[0].poll() is None, (folder / "scheduler-0.log").read_text()
                    assert time.monotonic() < deadline, "dask scheduler did not start"
                    time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        yield address
    finally:
        for process in reversed(processes):  # only the processes this fixture started
            process.terminate()
        for process in processes:
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def _without_timing(document):
    return {key: value for key, value in document.items() if key not in TIMING_KEYS}


def test_a_study_on_a_cluster_started_with_dasks_tools_equals_serial_runs(cluster, tmp_path):
    study = study_from_mapping({"scenario": {"name": "pedestrian-van"}, "base": {"solver": {"end_time_s": 0.1}},
                                "vary": {"speed_kmh": [24, 32]}})
    with dask_executor(scheduler=cluster, workers=2) as executor:  # waits until both workers are connected
        summary = run_study(study, tmp_path, executor)
    assert len(summary.computed) == 2 and not summary.failed
    for case in study.cases:
        stored = json.loads(case_path(tmp_path, case.case_id).read_text())
        serial = json.loads(json.dumps(run_pedestrian_van_case(case.configuration)))  # as stored: JSON values
        assert stored["status"] == "completed"
        assert _without_timing(stored) == _without_timing(serial)


def test_the_sweep_command_runs_on_the_cluster(cluster, tmp_path, capsys):
    study = tmp_path / "study.toml"
    study.write_text('[scenario]\nname = "pedestrian-van"\n[base]\nsolver = { end_time_s = 0.05 }\n'
                     '[vary]\n"pedestrian.struck_side" = ["left", "right"]\n')
    out = tmp_path / "out"
    assert main(["sweep", str(study), "--out", str(out), "--scheduler", cluster, "--workers", "2", "--quiet"]) == 0
    assert "2 case(s) run, 0 resumed, 0 failed of 2" in capsys.readouterr().out
    assert len((out / "results.csv").read_text().splitlines()) == 3
