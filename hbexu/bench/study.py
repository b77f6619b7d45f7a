"""Benchmark of parameter studies: cases per minute on Dask clusters of 1, 2, ... worker processes, local ones or
clusters started as on a cluster's machines (Dask's command-line tools, :mod:`hbexu.study.command_line_cluster`).

Every worker count runs in a process of its own (``python -m hbexu.bench.study``): a count run after another in
the same process would find the libraries of the study's table and plots imported already (0.8 s of a study
of 8 cases: the first count measured paid them, the later ones not).
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Any, Sequence

from hbexu.bench.child import run_child
from hbexu.errors import HbexuInputError
from hbexu.study.definition import Study, study_from_mapping

#: the clusters a study can be timed on: a local cluster (``LocalCluster``, started by the study's process), or a
#: scheduler and workers each started as a process of its own with ``dask scheduler`` / ``dask worker``
CLUSTERS = ("local", "command-line")
#: what a row of :func:`sweep_benchmark` gives as the median over its rounds
MEDIAN_KEYS = ("startup_s", "wall_time_s", "cases_per_minute", "mean_case_wall_time_s", "outputs_wall_time_s")


def speed_study(cases: int, end_time_s: float = 0.3) -> Study:
    """``cases`` van speeds from 20 km/h in steps of 2 km/h, the validation case otherwise (``list`` method)."""
    if isinstance(cases, bool) or not isinstance(cases, int) or not 1 <= cases <= 30:
        raise HbexuInputError(f"cases must be an integer in [1, 30], got {cases!r}")
    return study_from_mapping({"scenario": {"name": "pedestrian-van"},
                               "base": {"solver": {"end_time_s": end_time_s}},
                               "vary": {"speed_kmh": [20.0 + 2.0 * i for i in range(cases)]},
                               "sampling": {"method": "list"}}, "benchmark study")


def study_throughput(workers: int, cases: int = 8, end_time_s: float = 0.3, cluster: str = "local") -> dict[str, Any]:
    """Run the benchmark study once, in this process, on a new Dask cluster (``cluster``, one of :data:`CLUSTERS`)
    of ``workers`` processes with an empty settled-stance cache (:mod:`hbexu.cache`: every worker settles the
    subject once, as a first run does). A command-line cluster's processes get the local cluster's Dask settings
    (:data:`hbexu.study.executors.LOCAL_WORKER_CONFIG`) as environment variables, as the README says to start
    them.

    Returns
    -------
    dict
        ``workers``, ``cases``, ``startup_s`` (cluster start and imports on the workers, s), ``wall_time_s``
        (the study, s), ``cases_per_minute`` (without the start-up), ``mean_case_wall_time_s`` (one case in its
        worker: build, solve, post-processing, s) and ``outputs_wall_time_s`` (the table and plots after the
        last case, s).
    """
    import os
    from contextlib import nullcontext

    from hbexu.cache import CACHE_DIR_VARIABLE
    from hbexu.config import check_choice
    from hbexu.study.command_line_cluster import command_line_cluster, dask_environment
    from hbexu.study.executors import LOCAL_WORKER_CONFIG, dask_executor
    from hbexu.study.runner import run_study
    from hbexu.study.store import case_path

    check_choice(cluster, CLUSTERS, "cluster")
    study = speed_study(cases, end_time_s)
    previous = os.environ.get(CACHE_DIR_VARIABLE)
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as directory, \
            tempfile.TemporaryDirectory() as logs:
        os.environ[CACHE_DIR_VARIABLE] = cache  # the workers inherit it when they start
        try:
            processes = command_line_cluster(workers, logs, {**os.environ, **dask_environment(LOCAL_WORKER_CONFIG)}) \
                if cluster == "command-line" else nullcontext(None)
            with processes as scheduler, dask_executor(scheduler, workers) as executor:
                startup = time.perf_counter() - started
                summary = run_study(study, directory, executor)
        finally:
            if previous is None:
                os.environ.pop(CACHE_DIR_VARIABLE, None)
            else:
                os.environ[CACHE_DIR_VARIABLE] = previous
        case_times = [json.loads(case_path(directory, c.case_id).read_text())["case_wall_time_s"]
                      for c in study.cases]
    return {"workers": workers, "cluster": cluster, "cases": len(study.cases), "startup_s": startup,
            "wall_time_s": summary.wall_time_s, "cases_per_minute": summary.cases_per_minute,
            "mean_case_wall_time_s": sum(case_times) / len(case_times), "outputs_wall_time_s": summary.outputs_wall_time_s}


def _in_new_process(workers: int, cases: int, end_time_s: float, cluster: str) -> dict[str, Any]:
    """:func:`study_throughput` in a new Python process (:func:`hbexu.bench.child.run_child`: interrupted, it is
    interrupted in turn and stops the clusters it started)."""
    command = [sys.executable, "-m", "hbexu.bench.study", str(workers), str(cases), repr(end_time_s), cluster]
    out = run_child(command, f"the study benchmark's process for {workers} worker(s)")
    return json.loads(out.strip().splitlines()[-1])


def solo_solves(solves: int, end_time_s: float) -> float:
    """The median solve time (s) of ``solves`` validation impacts of ``end_time_s`` run in this process one after
    the other, after one that warms it up (:func:`hbexu.bench.impact.impact_benchmark`)."""
    from hbexu.bench.impact import impact_benchmark
    from hbexu.scenarios.pedestrian_van import ImpactConfig

    config = ImpactConfig().replace(solver={"end_time_s": end_time_s})
    return float(impact_benchmark(config, repeats=solves)["median"]["solve_s"])


def _solo_processes(count: int, solves: int, end_time_s: float, cache: str) -> list[float]:
    """:func:`solo_solves` in ``count`` new processes started together (sharing the settled-stance cache
    ``cache``); each one's median."""
    import os

    from hbexu.cache import CACHE_DIR_VARIABLE

    command = [sys.executable, "-m", "hbexu.bench.study", "solo", str(solves), repr(end_time_s)]
    environment = {**os.environ, CACHE_DIR_VARIABLE: cache}
    started = [subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=environment)
               for _ in range(count)]
    medians = []
    for process in started:
        out, err = process.communicate()
        if process.returncode != 0:
            last = (err.strip().splitlines() or ["no message"])[-1]
            raise RuntimeError(f"a side-by-side solve process failed (exit code {process.returncode}): {last}")
        medians.append(float(json.loads(out.strip().splitlines()[-1])))
    return medians


def machine_slowdown(counts: Sequence[int], solves: int = 6, end_time_s: float = 0.3) -> dict[int, float]:
    """How much slower a validation solve (of ``end_time_s``, as the study's cases) runs in each of ``count`` plain
    processes side by side than in one process alone, just before (the median of the processes' medians over the
    one's), for each count above 1:
    what the machine gives more workers whatever they run (a shared machine's other load, shared caches). A study
    on ``count`` workers can reach at most ``count / slowdown`` times one worker's throughput."""
    if all(count <= 1 for count in counts):
        return {}
    with tempfile.TemporaryDirectory() as cache:
        alone = _solo_processes(1, solves, end_time_s, cache)[0]
        return {count: statistics.median(_solo_processes(count, solves, end_time_s, cache)) / alone
                for count in counts if count > 1}


def check_study_benchmark(workers: Sequence[int], cases: int, end_time_s: float, rounds: int, cluster: str) -> None:
    """Raise :class:`HbexuInputError` for inputs :func:`sweep_benchmark` cannot run (before it starts anything)."""
    from hbexu.config import check_choice, check_count
    from hbexu.study.executors import check_workers

    check_count(rounds, "rounds")
    check_choice(cluster, CLUSTERS, "cluster")
    if cluster == "command-line":
        from hbexu.study.command_line_cluster import dask_command

        dask_command()  # installed
    speed_study(cases, end_time_s)
    for count in workers:
        check_workers(count, None, raise_with=None)  # the benchmark times the local limit at most


def sweep_benchmark(workers: Sequence[int] = (1, 2), cases: int = 8, end_time_s: float = 0.3,
                    rounds: int = 1, cluster: str = "local") -> list[dict[str, Any]]:
    """Run the same study from scratch for each worker count, each in a new process and on a new cluster
    (:func:`study_throughput`), the counts in turn for ``rounds`` rounds (a drift of the machine's speed falls
    on all of them).

    Returns
    -------
    list of dict
        Per worker count: ``workers``, ``cases``, ``rounds``, the median over the rounds of each of
        :data:`MEDIAN_KEYS`, ``cases_per_minute_range`` (lowest, highest) and ``cases_per_minute_runs`` (each
        round's, in order: the counts of a round ran one after the other, so their ratio compares like with like
        on a machine whose speed drifts); for each count above 1 also ``machine_slowdown_runs``, each round's
        :func:`machine_slowdown` measured right after its studies, and their median ``machine_slowdown``.
    """
    check_study_benchmark(workers, cases, end_time_s, rounds, cluster)  # here, not in a child process
    runs: dict[int, list[dict[str, Any]]] = {count: [] for count in workers}
    slowdowns: dict[int, list[float]] = {count: [] for count in workers if count > 1}
    for _ in range(rounds):
        for count in workers:
            runs[count].append(_in_new_process(count, cases, end_time_s, cluster))
        for count, slowdown in machine_slowdown(list(slowdowns), end_time_s=end_time_s).items():
            slowdowns[count].append(slowdown)
    rows = []
    for count, results in runs.items():
        rates = [r["cases_per_minute"] for r in results]
        rows.append({"workers": count, "cluster": cluster, "cases": results[0]["cases"], "rounds": rounds,
                     **{key: statistics.median(r[key] for r in results) for key in MEDIAN_KEYS},
                     "cases_per_minute_range": (min(rates), max(rates)), "cases_per_minute_runs": rates})
        if count in slowdowns:
            rows[-1].update(machine_slowdown=statistics.median(slowdowns[count]),
                            machine_slowdown_runs=slowdowns[count])
    return rows


if __name__ == "__main__":  # for sweep_benchmark: a count's study (workers, cases, end time, cluster: its row as
    # JSON), or "solo" with solves and end time (solo_solves' median)
    if sys.argv[1] == "solo":
        print(json.dumps(solo_solves(int(sys.argv[2]), float(sys.argv[3]))))
    else:
        print(json.dumps(study_throughput(int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), sys.argv[4])))
