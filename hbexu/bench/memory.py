"""Memory per case: resident memory after each of many identical runs in one process (or a Dask worker)."""

from __future__ import annotations

from typing import Any

from hbexu.config import check_count


def resident_memory_mb() -> float:
    """Resident memory of this process, MiB (from ``/proc/self/statm``, or psutil elsewhere)."""
    import os

    try:
        with open("/proc/self/statm") as stream:
            return int(stream.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        import psutil

        return psutil.Process().memory_info().rss / 2**20


def _case_then_memory(configuration: dict[str, Any]) -> float:
    """Run one pedestrian-van case, then return the process's resident memory, MiB (a picklable task)."""
    from hbexu.study.cases import run_pedestrian_van_case

    run_pedestrian_van_case(configuration)
    return resident_memory_mb()


def memory_per_case(config: Any = None, cases: int = 30, warm_up: int = 3, in_worker: bool = False) -> dict[str, Any]:
    """Resident memory after each of ``cases`` identical pedestrian-van runs in one process, and its growth
    per case (least-squares slope after the first ``warm_up`` cases, MiB per case).

    ``in_worker`` runs the cases as a study does: on the one worker process of a local Dask cluster.
    """
    import gc

    import numpy as np

    from hbexu.scenarios.pedestrian_van import ImpactConfig

    check_count(cases, "memory benchmark cases", warm_up + 2)
    configuration = (config or ImpactConfig()).as_dict()
    if in_worker:
        from hbexu.study.executors import dask_executor

        with dask_executor(workers=1) as executor:
            rss = [executor.submit(_case_then_memory, configuration).result() for _ in range(cases)]
    else:
        rss = []
        for _ in range(cases):
            _case_then_memory(configuration)
            gc.collect()
            rss.append(resident_memory_mb())
    steady = np.array(rss[warm_up:])
    slope = float(np.polyfit(np.arange(steady.size), steady, 1)[0])
    return {"cases": cases, "rss_mb": rss, "per_case_mb": slope, "growth_mb": rss[-1] - rss[warm_up - 1],
            "where": "a local Dask worker" if in_worker else "this process"}
