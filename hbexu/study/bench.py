"""Benchmark of parameter studies: cases per minute on local Dask clusters of 1, 2, ... worker processes."""

from __future__ import annotations

import tempfile
import time
from typing import Any, Sequence

from hbexu.errors import HbexuInputError
from hbexu.study.definition import Study, study_from_mapping


def speed_study(cases: int, end_time_s: float = 0.3) -> Study:
    """``cases`` van speeds from 20 km/h in steps of 2 km/h, the validation case otherwise (``list`` method)."""
    if isinstance(cases, bool) or not isinstance(cases, int) or not 1 <= cases <= 30:
        raise HbexuInputError(f"cases must be an integer in [1, 30], got {cases!r}")
    return study_from_mapping({"scenario": {"name": "pedestrian-van"},
                               "base": {"solver": {"end_time_s": end_time_s}},
                               "vary": {"speed_kmh": [20.0 + 2.0 * i for i in range(cases)]},
                               "sampling": {"method": "list"}}, "benchmark study")


def sweep_benchmark(workers: Sequence[int] = (1, 2), cases: int = 8, end_time_s: float = 0.3) -> list[dict[str, Any]]:
    """Run the same study from scratch on a local Dask cluster of each worker count (each with an empty
    settled-stance cache, :mod:`hbexu.cache`: every worker settles the subject once, as a first run does).

    Returns
    -------
    list of dict
        Per worker count: ``workers``, ``cases``, ``startup_s`` (cluster start and imports on the workers, s),
        ``wall_time_s`` (the study, s), ``cases_per_minute`` (without the start-up) and
        ``mean_case_wall_time_s`` (one case in its worker: build, solve, post-processing, s).
    """
    import json
    import os

    from hbexu.cache import CACHE_DIR_VARIABLE
    from hbexu.study.executors import dask_executor
    from hbexu.study.runner import run_study
    from hbexu.study.store import case_path

    study = speed_study(cases, end_time_s)
    rows = []
    previous = os.environ.get(CACHE_DIR_VARIABLE)
    for count in workers:
        started = time.perf_counter()
        with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as directory:
            os.environ[CACHE_DIR_VARIABLE] = cache  # the workers inherit it when they start
            try:
                with dask_executor(workers=count) as executor:
                    startup = time.perf_counter() - started
                    summary = run_study(study, directory, executor)
            finally:
                if previous is None:
                    os.environ.pop(CACHE_DIR_VARIABLE, None)
                else:
                    os.environ[CACHE_DIR_VARIABLE] = previous
            case_times = [json.loads(case_path(directory, c.case_id).read_text())["case_wall_time_s"]
                          for c in study.cases]
        rows.append({"workers": count, "cases": len(study.cases), "startup_s": startup,
                     "wall_time_s": summary.wall_time_s, "cases_per_minute": summary.cases_per_minute,
                     "mean_case_wall_time_s": sum(case_times) / len(case_times)})
    return rows
