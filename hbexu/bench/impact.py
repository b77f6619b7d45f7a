"""The pedestrian-van impact: where the time of one run goes.

:func:`impact_benchmark` runs a case once to warm up (imports, the settled stance, both paid once per
process) and then ``repeats`` times, as ``hbexu simulate`` runs it, and gives the median and the best of
each figure: build, solve and post-processing wall time; steps per second, *equivalent* (the nominal steps,
simulated time / time step, per second of solve: the issue's measure) and *taken* (the strike refinement's
finer steps included); the real-time factor (simulated time / solve wall time); and the solve's breakdown:
Exudyn's timers and the Python work between the step chunks.
"""

from __future__ import annotations

import statistics
import time
from typing import Any

from hbexu.config import check_count
from hbexu.errors import SolverFailure
from hbexu.exudyn_module import exudyn_keeps_timers, loaded_exudyn_module

#: Exudyn's solver timers in the breakdown, with what they time in this case
SOLVE_PARTS = {"ODE2RHS": "forces (joints, switched-on pairs)", "postNewton": "contact states",
               "writeSolution": "sensors", "integrationFormula": "integration", "massMatrix": "mass matrix"}


def impact_run(config: Any) -> dict[str, Any]:
    """One timed run of a pedestrian-van case (build, solve with Exudyn's timers where its module keeps them:
    ``exudyn_timers_s`` is empty on ``exudynCPPfast``, post-processing)."""
    import exudyn as exu

    from hbexu.scenarios.checks import physical_checks
    from hbexu.scenarios.impact import collect_channels, impact_metrics, solve
    from hbexu.scenarios.pedestrian_van import build_pedestrian_van
    from hbexu.simulation import exudyn_settings, release_system

    started = time.perf_counter()
    mbs = exu.SystemContainer().AddSystem()
    system = build_pedestrian_van(mbs, config)
    built = time.perf_counter()
    settings = exudyn_settings(config.solver, config.formulation.constant_mass_matrix)
    settings.show.computationTime = True  # fills the solver's timers (their printout is suppressed)
    exu.config.printToConsole = False
    try:
        info, error = solve(mbs, system, config, settings)
    finally:
        exu.config.printToConsole = True
    if info is None or error:
        raise SolverFailure(f"the benchmark's run failed: {error}", float(mbs.systemData.GetTime()))
    solved = time.perf_counter()
    channels, poses, zero = collect_channels(mbs, system)
    physical_checks(system, channels, poses, zero.simulation_time_s)
    timer = mbs.sys["dynamicSolver"].timer
    timers = {name: float(getattr(timer, name)) for name in SOLVE_PARTS} if exudyn_keeps_timers() else {}
    pairs = system.recorder.pairs
    release_system(mbs)
    impact_metrics(config, channels, zero)
    finished = time.perf_counter()
    # a run to rest stops before end_time_s: count the steps and the real-time factor of the time it ran
    solve_s = info.wall_time_s
    nominal = int(round(info.end_time_s / config.solver.time_step_s))
    return {"build_s": built - started, "solve_s": solve_s, "postprocess_s": finished - solved,
            "steps_nominal": nominal, "steps_taken": info.steps, "steps_per_second": nominal / solve_s,
            "steps_taken_per_second": info.steps / solve_s, "real_time_factor": info.end_time_s / solve_s,
            "simulated_s": info.end_time_s,
            "between_s": info.between_time_s, "exudyn_s": solve_s - info.between_time_s, "exudyn_timers_s": timers,
            "other_s": solve_s - info.between_time_s - sum(timers.values()),
            "refined_time_s": system.recorder.refined_time_s, "pairs": pairs.count, "pair_objects": pairs.object_count,
            "pairs_switched_on_mean": pairs.mean_switched_on(info.end_time_s)}


def impact_benchmark(config: Any = None, repeats: int = 3) -> dict[str, Any]:
    """A pedestrian-van case (default: the validation case) run once to warm up, then ``repeats`` times.

    Returns
    -------
    dict
        ``runs`` (each :func:`impact_run`'s figures), ``median`` (the median of every figure over the runs),
        ``best`` (the run with the shortest solve) and ``exudyn_module`` (the compiled module that ran them).
    """
    from hbexu.scenarios.pedestrian_van import ImpactConfig

    check_count(repeats, "benchmark repeats")
    config = config or ImpactConfig()
    impact_run(config)
    runs = [impact_run(config) for _ in range(repeats)]
    return {"runs": runs, "median": _median(runs), "best": min(runs, key=lambda run: run["solve_s"]),
            "exudyn_module": loaded_exudyn_module()}


def _median(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """The median of every figure (and of every timer) over some runs."""
    median: dict[str, Any] = {}
    for key, value in runs[0].items():
        if isinstance(value, dict):
            median[key] = {name: statistics.median(run[key][name] for run in runs) for name in value}
        else:
            median[key] = statistics.median(run[key] for run in runs)
    return median
