"""Studies on a real local Dask cluster of two worker processes: the same results as serial runs, resuming
after an interruption, failed cases recorded while the others finish; the ``sweep`` command end to end."""

from __future__ import annotations

import argparse
import json
from concurrent.futures import Executor, Future, ThreadPoolExecutor

import pytest

from hbexu.errors import HbexuInputError
from hbexu.report.study_section import study_section
from hbexu.study import run_pedestrian_van_case, run_study, study_from_mapping, study_table
from hbexu.study.command import add_sweep_command
from hbexu.study.store import case_path

pytest.importorskip("distributed")

#: differ between runs of one case (timing), everything else in results.json must be equal
TIMING_KEYS = ("wall_time_s", "steps_per_second", "real_time_factor", "case_wall_time_s")
SHORT = {"solver": {"end_time_s": 0.1}}  # the head impact happens before 0.1 s at these speeds


def speed_study(speeds, **extra_vary):
    return study_from_mapping({"scenario": {"name": "pedestrian-van"}, "base": SHORT,
                               "vary": {"speed_kmh": list(speeds), **extra_vary}})


@pytest.fixture(scope="module")
def speeds_run(executor, tmp_path_factory):
    out = tmp_path_factory.mktemp("speeds")
    study = speed_study([20, 28, 36])
    events = []
    return study, out, run_study(study, out, executor, events.append), events


def without_timing(document):
    return {k: v for k, v in document.items() if k not in TIMING_KEYS and k != "case"}


def test_cluster_results_equal_serial_runs(speeds_run):
    study, out, summary, _ = speeds_run
    assert summary.total == 3 and len(summary.computed) == 3 and not summary.failed
    for case in study.cases:
        stored = json.loads(case_path(out, case.case_id).read_text())
        assert stored["case"] == {"id": case.case_id, "values": {"speed_kmh": case.config.vehicle.speed_kmh}}
        serial = json.loads(json.dumps(run_pedestrian_van_case(case.configuration)))  # as stored: JSON values
        assert without_timing(stored) == without_timing(serial)
    # the head peak grows with the speed (physics, not only bookkeeping)
    peaks = study_table(study, out).column("head_acceleration_peak_cfc1000_g")
    assert peaks[0] < peaks[1] < peaks[2]


def test_outputs_table_plots_and_study_record(speeds_run):
    study, out, summary, events = speeds_run
    assert [e.done for e in events] == [1, 2, 3] and not any(e.resumed for e in events)
    rows = (out / "results.csv").read_text().splitlines()
    header = rows[0].split(",")
    assert len(rows) == 4 and header[:3] == ["case_id", "status", "speed_kmh"]
    for name in ("head_acceleration_peak_g", "head_acceleration_peak_cfc1000_g", "hic15", "hic15_t1_s", "hic36",
                 "head_3ms_clip_g", "head_impact_time_s", "head_impact_speed_m_s"):
        assert name in header  # the names of results.json
    assert {p.name for p in out.glob("plots/*.png")} == {"speed_kmh.png"}
    record = json.loads((out / "study.json").read_text())
    assert [c["id"] for c in record["cases"]] == [c.case_id for c in study.cases]
    assert record["runs"][-1]["status"] == "finished" and record["runs"][-1]["cases_computed"] == 3
    # the table and plots are written after the last case, a part of the study's wall time
    assert 0 < record["runs"][-1]["outputs_wall_time_s"] == summary.outputs_wall_time_s < summary.wall_time_s
    assert "exudyn" in record["versions"]
    pyarrow = pytest.importorskip("pyarrow.parquet")
    assert pyarrow.read_table(out / "results.parquet").num_rows == 3


def test_local_workers_run_without_the_statistical_profiler(executor):
    """The local cluster's workers skip Dask's profiler and sample their system monitor every 5 s, and every Dask
    server of the cluster (workers and scheduler) watches its event loop once a second (threads that would take
    the GIL from the cases every 10, 500 and 20 ms)."""
    from hbexu.study.executors import LOCAL_WORKER_CONFIG

    def callbacks(dask_worker):
        periodic = dask_worker.periodic_callbacks
        return "profile" in periodic, periodic["monitor"].callback_time, periodic["tick"].callback_time

    client = executor._client  # the Dask client behind the executor
    state = client.run(callbacks)
    assert len(state) == 2 and LOCAL_WORKER_CONFIG["distributed.admin.system-monitor.interval"] == "5s"
    assert all(not profiled and monitor == 5000 and tick == 1000 for profiled, monitor, tick in state.values()), state
    assert client.run_on_scheduler(lambda dask_scheduler: dask_scheduler.periodic_callbacks["tick"].callback_time) == 1000


def test_a_local_cluster_stops_its_workers_heartbeats_before_it_closes(executor):
    """A heartbeat on its way while a worker closes is logged as an error with a traceback (dask/distributed#7105);
    the local cluster stops them first. Here on the shared cluster's real workers, restarted afterwards."""
    from hbexu.study.executors import stop_heartbeat

    def heartbeat_running(dask_worker):
        return dask_worker.periodic_callbacks["heartbeat"].is_running()

    client = executor._client
    assert all(client.run(heartbeat_running).values())
    try:
        client.run(stop_heartbeat)
        assert not any(client.run(heartbeat_running).values())
    finally:
        client.run(lambda dask_worker: dask_worker.periodic_callbacks["heartbeat"].start())
    assert all(client.run(heartbeat_running).values())


def test_resume_runs_only_the_missing_cases(speeds_run, executor):
    study, out, _, _ = speeds_run
    deleted = study.cases[1]
    kept = {c.case_id: case_path(out, c.case_id).stat().st_mtime_ns for c in study.cases if c is not deleted}
    case_path(out, deleted.case_id).unlink()
    summary = run_study(study, out, executor)
    assert summary.computed == (deleted.case_id,)
    assert set(summary.resumed) == set(kept)
    assert {k: case_path(out, k).stat().st_mtime_ns for k in kept} == kept  # not rewritten
    assert len(json.loads((out / "study.json").read_text())["runs"]) == 2


class Interrupted(Exception):
    pass


def test_an_interrupted_study_resumes_where_it_stopped(executor, tmp_path):
    study = speed_study([22, 26, 30, 34])

    def stop_after_first(event):
        raise Interrupted

    with pytest.raises(Interrupted):
        run_study(study, tmp_path, executor, stop_after_first)
    written = [c.case_id for c in study.cases if case_path(tmp_path, c.case_id).exists()]
    assert len(written) == 1  # each case is written as soon as it finishes, before the progress report
    assert json.loads((tmp_path / "study.json").read_text())["runs"][-1]["status"] == "interrupted"
    summary = run_study(study, tmp_path, executor)
    assert summary.resumed == tuple(written) and len(summary.computed) == 3
    assert study_table(study, tmp_path).column("status") == ("completed",) * 4


def test_a_failing_case_is_recorded_and_the_others_finish(tmp_path, monkeypatch):
    # in this process (the broken model is a patch): the 34 km/h case runs with joints that create energy,
    # so the energy guard stops it; the 22 km/h case is healthy
    import hbexu.scenarios.impact as impact
    from broken_model import energy_pumping_joints

    healthy = impact.simulate_pedestrian_van

    def simulate(config, *args, **kwargs):
        if config.vehicle.speed_kmh != 34:
            return healthy(config, *args, **kwargs)
        with energy_pumping_joints(config):
            return healthy(config, *args, **kwargs)

    monkeypatch.setattr(impact, "simulate_pedestrian_van", simulate)
    study = speed_study([22, 34])
    with ThreadPoolExecutor(max_workers=1) as executor:
        summary = run_study(study, tmp_path, executor)
        good, bad = study.cases
        assert summary.failed == (bad.case_id,) and len(summary.computed) == 2
        failed = json.loads(case_path(tmp_path, bad.case_id).read_text())
        assert failed["status"] == "failed" and failed["failure_kind"] == "solver"
        assert failed["error"].startswith("physically broken run: the body gained")
        assert failed["configuration"] == bad.configuration
        table = study_table(study, tmp_path)
        assert table.column("status") == ("completed", "failed")
        assert table.column("hic15")[1] is None and table.column("error")[1] == failed["error"]
        assert table.column("hic15")[0] > 0
        # deterministic failures are kept on resume, unless asked to retry them
        assert run_study(study, tmp_path, executor).computed == ()
        assert run_study(study, tmp_path, executor, retry_failed=True).computed == (bad.case_id,)


class LostWorkers(Executor):
    """An executor whose every case is lost (as when a worker process dies)."""

    def submit(self, fn, /, *args, **kwargs):
        future = Future()
        future.set_exception(RuntimeError("worker lost"))
        return future


def test_any_executor_drives_the_study_and_lost_cases_are_retried(tmp_path):
    study = speed_study([28])
    summary = run_study(study, tmp_path, LostWorkers())
    document = json.loads(case_path(tmp_path, study.cases[0].case_id).read_text())
    assert summary.failed == summary.computed and document["failure_kind"] == "executor"
    assert document["error"] == "RuntimeError: worker lost"
    with ThreadPoolExecutor(max_workers=1) as threads:  # an executor lost a case: run it again
        summary = run_study(study, tmp_path, threads)
    assert len(summary.computed) == 1 and not summary.failed


def test_the_sweep_command_end_to_end(tmp_path, capsys):
    study = tmp_path / "study.toml"
    study.write_text('[scenario]\nname = "pedestrian-van"\n[base]\nsolver = { end_time_s = 0.1 }\n'
                     '[vary]\n"pedestrian.struck_side" = ["left", "right"]\n')
    parser = argparse.ArgumentParser()
    add_sweep_command(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["sweep", str(study), "--out", str(tmp_path / "out"), "--workers", "2"])
    assert args.run(args) == 0
    out = capsys.readouterr()
    assert "2 case(s) run, 0 resumed, 0 failed of 2" in out.out
    assert "2/2" not in out.err  # standard error is not a terminal here: no progress bar (tests/test_progress.py)
    report = (tmp_path / "out" / "report.md").read_text()
    assert "Parameter study: pedestrian-van" in report and "plots/pedestrian.struck_side.png" in report
    assert report.count("| completed |") == 2
    args = parser.parse_args(["sweep", str(study), "--out", str(tmp_path / "out"), "--list"])
    assert args.run(args) == 0 and len(capsys.readouterr().out.splitlines()) == 2


def test_the_study_benchmark_prints_the_throughput_of_each_worker_count(capsys):
    from hbexu.cli import main

    assert main(["bench", "study", "--cases", "2", "--workers", "1", "2", "--end-time", "0.01"]) == 0
    out = capsys.readouterr().out
    assert "each in a new process" in out and "1 worker: " in out and "2 workers: " in out
    assert out.count("cases/min") == 2 and out.count("table and plots") == 2
    assert "2 / 1 worker: " in out and "x the throughput" in out


def test_the_study_benchmark_command_refuses_bad_cases_before_it_prints_anything(capsys):
    from hbexu.cli import main

    assert main(["bench", "study", "--cases", "31"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "cases must be an integer in [1, 30], got 31" in captured.err
    assert main(["bench", "study", "--cluster", "slurm"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "cluster must be one of ['local', 'command-line'], got 'slurm'" in captured.err
    assert main(["bench", "study", "--workers", "1", "500"]) == 2  # bench has no --max-workers to suggest
    captured = capsys.readouterr()
    assert captured.out == "" and "--workers 500 is more than the limit of" in captured.err
    assert "raise it" not in captured.err


def test_the_study_benchmark_on_command_line_clusters_needs_dasks_tool(monkeypatch, capsys):
    import hbexu.study.command_line_cluster as command_line
    from hbexu.cli import main

    monkeypatch.setattr(command_line.shutil, "which", lambda *args, **kwargs: None)
    assert main(["bench", "study", "--cluster", "command-line", "--cases", "1"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "Dask's command-line tool 'dask' is not installed" in captured.err


def test_each_count_of_the_study_benchmark_runs_in_a_new_process(monkeypatch):
    """A count run after another in one process would find the table's and plots' libraries imported (0.8 s of a
    study of 8 cases); the rounds alternate the counts and give their medians."""
    import hbexu.bench.study as bench

    calls = []

    def fake(workers, cases, end_time_s, cluster):
        assert cluster == "local"
        calls.append(workers)
        return {"workers": workers, "cases": cases, "startup_s": 1.0, "wall_time_s": 2.0 + len(calls),
                "cases_per_minute": 60.0 * cases / (2.0 + len(calls)), "mean_case_wall_time_s": 0.5,
                "outputs_wall_time_s": 0.2}

    slowdowns = iter([{2: 1.25}, {2: 1.15}])
    monkeypatch.setattr(bench, "_in_new_process", fake)
    monkeypatch.setattr(bench, "machine_slowdown", lambda counts, end_time_s: next(slowdowns))
    rows = bench.sweep_benchmark((1, 2), 4, 0.01, rounds=2)
    assert calls == [1, 2, 1, 2]
    assert [r["wall_time_s"] for r in rows] == [4.0, 5.0] and rows[0]["cases_per_minute_range"] == (48.0, 80.0)
    assert rows[0]["cases_per_minute_runs"] == [80.0, 48.0] and rows[1]["cases_per_minute_runs"] == [60.0, 40.0]
    assert "machine_slowdown" not in rows[0] and rows[1]["machine_slowdown_runs"] == [1.25, 1.15]
    from hbexu.bench.command import study_lines

    # the ratio of the medians (50 / 64), then each round's own (60 / 80 and 40 / 48); what the machine allowed
    lines = study_lines(rows)
    assert lines[-2] == "  2 / 1 worker: 0.78 x the throughput (of the medians; round by round 0.75, 0.83)"
    assert lines[-1] == ("  the machine then: a validation solve in each of 2 plain processes side by side took 1.20 x "
                         "its time alone (round by round 1.25, 1.15), so 2 workers could give at most 1.67 x one "
                         "worker's throughput here")
    with pytest.raises(HbexuInputError, match="rounds must be an integer >= 1, got 0"):
        bench.sweep_benchmark((1,), 4, rounds=0)
    with pytest.raises(HbexuInputError, match="cases must be an integer in"):
        bench.sweep_benchmark((1,), 0)
    with pytest.raises(HbexuInputError, match="--workers 99 is more than the limit"):
        bench.sweep_benchmark((1, 99), 4)
    assert calls == [1, 2, 1, 2]  # the errors before any process


def test_the_machine_slowdown_times_real_processes_alone_and_side_by_side():
    """Two new processes each solve short validation impacts at once, after one alone: their ratio is a time ratio
    of real runs (positive, finite), for each count above 1."""
    import hbexu.bench.study as bench

    slowdown = bench.machine_slowdown([1, 2], solves=1, end_time_s=0.01)
    assert list(slowdown) == [2] and 0.2 < slowdown[2] < 20.0
    assert bench.machine_slowdown([1]) == {}  # nothing to compare: no process started


def test_a_study_benchmark_process_that_fails_says_so():
    import hbexu.bench.study as bench

    with pytest.raises(RuntimeError, match="process for 1 worker"):
        bench._in_new_process(1, 0, 0.01, "local")  # 0 cases: the child's error
    with pytest.raises(RuntimeError, match="side-by-side solve process failed"):
        bench._solo_processes(1, 0, 0.01, "")  # no timed solve: the child's error


def test_a_study_is_a_section_of_hbexu_report(speeds_run):
    blocks = pytest.importorskip("hbexu.report.blocks")
    study, out, _, _ = speeds_run
    section = study_section(out)
    assert isinstance(section, blocks.Section) and section.title == "Parameter study: pedestrian-van"
    (table,) = section.tables()
    assert table.header[:2] == ("case", "speed_kmh") and len(table.rows) == 3
    peaks = study_table(study, out).column("head_acceleration_peak_cfc1000_g")
    assert [v.value for v in section.values() if v.key.endswith(".head_acceleration_peak_cfc1000_g")] == list(peaks)
    assert [f.name for f in section.figures()] == ["study_speed_kmh"]
