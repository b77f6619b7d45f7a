"""A study on an existing Dask cluster, as a cluster is run: a scheduler and two workers started as separate
processes with Dask's own command-line tools (``dask scheduler``, ``dask worker``) on 127.0.0.1, not an
in-process LocalCluster. The same results as serial runs, from the library and from ``hbexu sweep``."""

from __future__ import annotations

import json
import os
import socket
import sys

import pytest

from hbexu.cli import main
from hbexu.errors import HbexuInputError
from hbexu.study import dask_executor, run_pedestrian_van_case, run_study, study_from_mapping
from hbexu.study.command_line_cluster import command_line_cluster, dask_command
from hbexu.study.store import case_path

pytest.importorskip("distributed")

#: differ between runs of one case (timing), everything else in results.json must be equal
TIMING_KEYS = ("wall_time_s", "steps_per_second", "real_time_factor", "case_wall_time_s", "case")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """``dask scheduler`` on a free port of 127.0.0.1 and two ``dask worker`` processes (one thread each), started
    by :func:`hbexu.study.command_line_cluster.command_line_cluster`. Yields the scheduler's address."""
    try:
        dask_command()
    except HbexuInputError:
        pytest.skip("Dask's command-line tool 'dask' is not installed")
    with command_line_cluster(2, tmp_path_factory.mktemp("dask-cluster")) as address:
        assert address.startswith("tcp://127.0.0.1:")
        yield address


def test_the_cluster_processes_are_dasks_own_and_stop_with_the_block(tmp_path):
    """One scheduler and the workers asked for, each a process started with Dask's command-line tool, all gone
    after the block; the Dask settings reach them as the environment variables Dask reads."""
    from distributed import Client

    from hbexu.study.command_line_cluster import dask_environment

    environment = {**os.environ, **dask_environment({"distributed.admin.tick.interval": "1s"})}
    assert environment["DASK_DISTRIBUTED__ADMIN__TICK__INTERVAL"] == "1s"
    with command_line_cluster(1, tmp_path, environment) as address:
        with Client(address, timeout=30) as client:
            client.wait_for_workers(1, timeout=60)
            assert client.run_on_scheduler(lambda dask_scheduler: dask_scheduler.periodic_callbacks["tick"]
                                           .callback_time) == 1000
            assert list(client.run(lambda: sys.argv[0]).values())[0].endswith("dask")
        logs = sorted(p.name for p in tmp_path.glob("*.log"))
    assert logs == ["scheduler.log", "worker-0.log"]
    with pytest.raises(OSError):
        socket.create_connection(tuple(address.removeprefix("tcp://").rsplit(":", 1)), timeout=2).close()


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


def _dask_processes():
    """Running ``dask scheduler`` / ``dask worker`` processes started with a scheduler file (as hbexu starts them)."""
    import psutil

    return {p.pid for p in psutil.process_iter(["cmdline", "status"])
            if p.info["status"] != psutil.STATUS_ZOMBIE
            and any(part.endswith("dask") for part in (p.info["cmdline"] or [])[:2])
            and "--scheduler-file" in (p.info["cmdline"] or [])}


def test_the_study_benchmark_runs_on_clusters_started_with_dasks_tools(capsys):
    """``hbexu bench study --cluster command-line``: each worker count on a new scheduler and workers, each a
    process started with ``dask scheduler`` / ``dask worker``, all of them gone afterwards."""
    dask_processes = _dask_processes
    before = dask_processes()
    assert main(["bench", "study", "--cluster", "command-line", "--cases", "2", "--workers", "1", "2",
                 "--end-time", "0.01"]) == 0
    out = capsys.readouterr().out
    assert "started with Dask's command-line tools" in out and "1 worker: " in out and "2 workers: " in out
    assert "2 / 1 worker: " in out
    assert dask_processes() <= before


def test_an_interrupted_study_benchmark_stops_the_cluster_it_started(tmp_path):
    """An interrupt of the benchmark's process alone (not of its whole process group, as Ctrl-C would send) reaches
    the count's process, which stops its scheduler and workers: none is left running."""
    import signal
    import subprocess
    import time

    def start_new_session():
        os.setsid()
        signal.signal(signal.SIGINT, signal.SIG_DFL)  # as in a terminal, not ignored as in a background job

    before = _dask_processes()
    bench = subprocess.Popen([sys.executable, "-m", "hbexu", "bench", "study", "--cluster", "command-line",
                              "--cases", "30", "--workers", "1"], preexec_fn=start_new_session,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        deadline = time.monotonic() + 60
        while not _dask_processes() - before:  # the count's cluster is up
            assert bench.poll() is None and time.monotonic() < deadline, bench.stderr.read()
            time.sleep(0.2)
        bench.send_signal(signal.SIGINT)
        _, err = bench.communicate(timeout=120)
    finally:
        if bench.poll() is None:
            bench.kill()
    assert bench.returncode == 130 and "hbexu: interrupted" in err
    assert not _dask_processes() - before
