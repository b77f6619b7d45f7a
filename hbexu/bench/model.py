"""The free model falling with its joint-limit connectors: the cost of the limit functions."""

from __future__ import annotations

from typing import Any

from hbexu.config import check_count
from hbexu.simulation import SolverSettings, release_system, run
from hbexu.subject import make_subject


def free_fall_benchmark(limit_mode: str, settings: SolverSettings, repeats: int = 3) -> dict[str, Any]:
    """The free model falling from standing with joint-limit connectors; best of ``repeats`` runs.

    ``real_time_factor`` is simulated time / wall time (above 1: faster than real time).

    The limit connectors are evaluated at every Newton iteration whether or not a stop is engaged,
    so this measures their cost.
    """
    import exudyn as exu

    from hbexu.assembly.model import build_model

    check_count(repeats, "benchmark repeats")
    subject = make_subject()
    best = None
    for _ in range(repeats):
        container = exu.SystemContainer()
        mbs = container.AddSystem()
        build_model(mbs, subject, limit_mode=limit_mode)
        info = run(mbs, settings)
        release_system(mbs)
        if best is None or info.wall_time_s < best.wall_time_s:
            best = info
    assert best is not None
    return {"limit_mode": limit_mode, "wall_time_s": best.wall_time_s, "steps": best.steps,
            "steps_per_second": best.steps_per_second,
            "real_time_factor": settings.end_time_s / best.wall_time_s}
