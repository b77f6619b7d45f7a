"""The work of one case, as run on a worker: plain top-level functions of plain values (picklable).

Worker processes of an executor (Dask, ``mpi4py.futures``, ``ProcessPoolExecutor``) are reused, so the
imports inside these functions are paid once per worker, not once per case.
"""

from __future__ import annotations

import time
import traceback
from typing import Any, Mapping

def warm_up() -> str:
    """Import the simulation stack (Exudyn, hbexu's scenario and analysis, scipy's optimize package that the
    contact-law fits import on first use: 0.3 s, which the first case of every worker would pay otherwise);
    returns hbexu's version."""
    import exudyn  # noqa: F401
    import scipy.optimize  # noqa: F401

    import hbexu.scenarios.impact  # noqa: F401
    from hbexu import __version__

    return __version__


def failed_document(scenario: str, configuration: Mapping[str, Any], error: BaseException, kind: str) -> dict[str, Any]:
    """The ``results.json`` content of a case that raised instead of returning a result. ``kind`` is its
    ``failure_kind``: ``"exception"`` (the case function raised) or ``"executor"`` (the executor lost the case:
    a worker died, it was cancelled; only these are retried on resume); a solver failure is ``"solver"``."""
    from hbexu.results import library_versions

    return {"scenario": scenario, "status": "failed", "failure_kind": kind,
            "error": f"{type(error).__name__}: {error}", "error_type": type(error).__name__,
            "traceback": "".join(traceback.format_exception(error)),
            "configuration": dict(configuration), "versions": library_versions()}


def run_scenario_case(scenario: str, configuration: Mapping[str, Any], curve: bool = False) -> dict[str, Any]:
    """Run one case of a registered scenario (:mod:`hbexu.scenarios.registry`) and return its ``results.json``
    document.

    Parameters
    ----------
    scenario : str
        The scenario's name.
    configuration : mapping
        The complete configuration as nested plain values (its ``as_dict()``).
    curve : bool
        Add the CFC 1000 resultant head acceleration (g) as ``curves`` (``time_start_s``, ``time_step_s``,
        ``head_acceleration_cfc1000_resultant_g``; for prediction bands).

    Returns
    -------
    dict
        The scenario's ``results.json`` document of the run, plus ``case_wall_time_s`` (build, solve and
        post-processing, s) and, when it failed, ``failure_kind``.
        A solver failure is recorded by the result itself; any exception raised while building, running or
        post-processing is caught and recorded with its type, message and traceback.
    """
    started = time.perf_counter()
    try:
        from hbexu.scenarios.registry import get_scenario

        runner = get_scenario(scenario)
        result = runner.simulate(runner.configure(configuration), None)
        document = runner.document(result, None)
        if curve and not result.error:
            head = runner.channels(result)["head_acceleration_cfc1000_resultant_g"]
            document["curves"] = {"time_start_s": float(head.time_s[0]),
                                  "time_step_s": float(head.time_s[1] - head.time_s[0]),
                                  "head_acceleration_cfc1000_resultant_g": [round(float(v), 3) for v in head.values]}
    except Exception as error:  # recorded, so that the study goes on
        document = failed_document(scenario, configuration, error, "exception")
    # a case keeps no channels, and the criteria's constants and sources are the same for every case
    for key in ("channels", "injury_criteria"):
        document.pop(key, None)
    if document["status"] == "failed":
        document.setdefault("failure_kind", "solver")
    document["case_wall_time_s"] = time.perf_counter() - started
    return document


def run_pedestrian_van_case(configuration: Mapping[str, Any], curve: bool = False) -> dict[str, Any]:
    """:func:`run_scenario_case` of the pedestrian-van validation case."""
    return run_scenario_case("pedestrian-van", configuration, curve)


def run_scenario_case_with_curve(scenario: str, configuration: Mapping[str, Any]) -> dict[str, Any]:
    """:func:`run_scenario_case` with the head acceleration curve (the uncertainty study's cases)."""
    return run_scenario_case(scenario, configuration, curve=True)
