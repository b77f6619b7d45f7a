"""Running a study on any ``concurrent.futures.Executor``, writing each case as soon as it finishes.

Output directory::

    DIR/study.json                the definition, the cases, library versions, and every run's timing
    DIR/cases/<case id>/results.json   one case's results.json (hbexu.scenarios.impact.result_document),
                                  or status "failed" with failure_kind and error; written atomically
    DIR/results.csv, results.parquet   the table of all cases (Parquet when pyarrow is installed)
    DIR/plots/<parameter>.png     head peak acceleration and HIC15 against each varied parameter

A case whose ``results.json`` exists with the same configuration is not run again, so an interrupted study
resumes where it stopped. Failed cases stay recorded (solver failures and exceptions are deterministic)
unless ``retry_failed``; cases lost by the executor (a worker died) are always run again, and so are case
files that cannot be read (with a warning).

One process at a time runs a study in a folder (:func:`hbexu.study.store.study_lock`; a second one is
refused at once). Every run is recorded in ``study.json`` with its process id and host; a record still
``"running"`` when the next run takes the lock belongs to a process that was killed, and is marked
``"abandoned"``. An unreadable ``study.json`` is kept aside as ``study.json.corrupt-<time>`` (a warning)
and a new one is started.
"""

from __future__ import annotations

import json
import threading
import time
import warnings
from concurrent.futures import CancelledError, Executor, Future, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from hbexu.errors import HbexuInputError, HbexuWarning
from hbexu.files import atomic_write_bytes, output_dir, read_json_object
from hbexu.results import library_versions
from hbexu.study.cases import failed_document, run_scenario_case
from hbexu.study.definition import Case, Study
from hbexu.study.store import now, read_case, study_lock, write_case


@dataclass(frozen=True)
class CaseEvent:
    """Progress of a study, reported once per case: resumed cases first, then each as it finishes.

    Attributes
    ----------
    done, total : int
        Cases with results so far (this one included) and cases of the study.
    case_id : str
    status : str
        ``"completed"`` or ``"failed"``.
    resumed : bool
        True when the case's results were already on disk (not run again).
    """

    done: int
    total: int
    case_id: str
    status: str
    resumed: bool


@dataclass(frozen=True)
class StudySummary:
    """What a call of :func:`run_study` did.

    Attributes
    ----------
    out_dir : Path
    total : int
        Cases of the study.
    computed, resumed : tuple of str
        Ids of the cases run in this call, and of those found on disk.
    failed : tuple of str
        Ids of all failed cases of the study (this call's and resumed ones).
    wall_time_s : float
        Wall time of this call, s (without starting the executor).
    outputs : tuple of Path
        The table files and plots written.
    outputs_wall_time_s : float
        Of the wall time, writing the table and the plots after the last case, s.
    """

    out_dir: Path
    total: int
    computed: tuple[str, ...]
    resumed: tuple[str, ...]
    failed: tuple[str, ...]
    wall_time_s: float
    outputs: tuple[Path, ...]
    outputs_wall_time_s: float = 0.0

    @property
    def cases_per_minute(self) -> float:
        """Cases run in this call per minute of wall time."""
        return 60.0 * len(self.computed) / self.wall_time_s if self.wall_time_s > 0 else float("nan")


def _finished(document: dict[str, Any] | None, retry_failed: bool) -> bool:
    if document is None:
        return False
    if document.get("status") != "failed":
        return True
    return not retry_failed and document.get("failure_kind") != "executor"


def _prepare_outputs() -> None:
    """Import the libraries of the table and the plots (matplotlib 0.55 s, pyarrow 0.13 s), run in a
    thread while the cases run: after the last case every worker would otherwise wait for them. An error is
    left to the import where the outputs are written, which raises it."""
    from hbexu.study.plots import prepare_plotting
    from hbexu.study.table import prepare_parquet

    for prepare in (prepare_parquet, prepare_plotting):
        try:
            prepare()
        except Exception:  # noqa: BLE001 - raised again, with its message, where the outputs are written
            pass


def _write_study_json(out_dir: Path, study: Study, runs: list[dict[str, Any]]) -> None:
    document = {**study.as_dict(), "versions": library_versions(), "runs": runs}
    atomic_write_bytes(out_dir / "study.json", (json.dumps(document, indent=2) + "\n").encode())


def _previous_runs(out_dir: Path) -> list[dict[str, Any]]:
    """The run records of ``study.json``; records left ``"running"`` are marked ``"abandoned"`` (the caller
    holds the study lock, so no other process is running); an unreadable file is kept aside."""
    path = out_dir / "study.json"
    if not path.exists():
        return []
    try:
        runs = read_json_object(path, "study record").get("runs", [])
        if not (isinstance(runs, list) and all(isinstance(r, dict) for r in runs)):
            raise HbexuInputError(f"study record {str(path)!r}: 'runs' is not a list of records")
    except HbexuInputError as error:
        kept = path.with_name(f"study.json.corrupt-{now().replace(':', '')}")
        path.replace(kept)
        warnings.warn(f"{error}; kept as {kept.name}, a new study.json is started (earlier run records are lost)",
                      HbexuWarning, stacklevel=3)
        return []
    for record in runs:
        if record.get("status") == "running":
            record.update(status="abandoned", found_abandoned=now(),
                          note="the process ended without recording its end (killed); its finished cases are kept")
    return runs


def run_study(study: Study, out_dir: str | Path, executor: Executor | None = None,
              progress: Callable[[CaseEvent], None] | None = None, retry_failed: bool = False,
              case_function: Callable[[str, dict[str, Any]], dict[str, Any]] | None = None) -> StudySummary:
    """Run the cases of ``study`` that have no results in ``out_dir`` yet, then write the table and plots.

    Parameters
    ----------
    study : Study
        From :func:`hbexu.study.definition.load_study` or ``study_from_mapping``.
    out_dir : str or Path
        Study directory (created if needed; an earlier run's results there are reused).
    executor : concurrent.futures.Executor, optional
        Runs the cases (``submit`` and futures are all that is used). Default: a local Dask cluster
        with one worker process per core (:func:`hbexu.study.executors.dask_executor`).
    progress : callable, optional
        Called with a :class:`CaseEvent` after each case's results are written. An exception it raises
        stops the study (pending cases are cancelled) and propagates; a new call resumes.
    retry_failed : bool
        Run failed cases again instead of keeping their recorded failure.
    case_function : callable, optional
        A picklable top-level function of the scenario's name and a case's configuration returning its
        document; default :func:`hbexu.study.cases.run_scenario_case` (the registered scenario's run).

    Returns
    -------
    StudySummary
    """
    out = output_dir(out_dir, "study folder")
    with study_lock(out) as holder:
        if executor is None:
            from hbexu.study.executors import dask_executor

            with dask_executor() as own:
                return _run_locked(study, out, own, progress, retry_failed, holder, case_function)
        return _run_locked(study, out, executor, progress, retry_failed, holder, case_function)


def _run_locked(study: Study, out: Path, executor: Executor, progress: Callable[[CaseEvent], None] | None,
                retry_failed: bool, holder: dict[str, Any],
                case_function: Callable[[str, dict[str, Any]], dict[str, Any]] | None = None) -> StudySummary:
    (out / "cases").mkdir(parents=True, exist_ok=True)
    runs = _previous_runs(out)
    run_record: dict[str, Any] = {"started": now(), "status": "running", "executor": type(executor).__name__,
                                  "pid": holder["pid"], "host": holder["host"]}
    _write_study_json(out, study, runs + [run_record])
    started = time.perf_counter()
    total = len(study.cases)
    statuses: dict[str, str] = {}
    resumed: list[str] = []
    computed: list[str] = []
    futures: dict[Future, Case] = {}

    def record(case: Case, status: str, was_resumed: bool) -> None:
        statuses[case.case_id] = status
        (resumed if was_resumed else computed).append(case.case_id)
        if progress:
            progress(CaseEvent(len(statuses), total, case.case_id, status, was_resumed))

    try:
        pending = []
        for case in study.cases:
            document = read_case(out, case)
            if _finished(document, retry_failed):
                record(case, document["status"], True)
            else:
                pending.append(case)
        function = case_function or run_scenario_case
        futures.update({executor.submit(function, study.scenario, case.configuration): case for case in pending})
        threading.Thread(target=_prepare_outputs, name="hbexu-study-outputs", daemon=True).start()
        for future in as_completed(futures):
            case = futures[future]
            error = CancelledError("the executor cancelled the case") if future.cancelled() else future.exception()
            document = future.result() if error is None else failed_document(
                study.scenario, case.configuration, error, "executor")
            record(case, write_case(out, study.scenario, case, document)["status"], False)
    except BaseException:
        for future in futures:
            future.cancel()
        run_record.update(status="interrupted", finished=now(), cases_computed=len(computed),
                          wall_time_s=time.perf_counter() - started)
        _write_study_json(out, study, runs + [run_record])
        raise

    from hbexu.study.plots import plot_study
    from hbexu.study.table import study_table, write_table

    writing_started = time.perf_counter()
    table = study_table(study, out)
    outputs = write_table(table, out) + plot_study(study, table, out / "plots")
    writing = time.perf_counter() - writing_started
    wall = time.perf_counter() - started
    failed = tuple(c.case_id for c in study.cases if statuses.get(c.case_id) == "failed")
    run_record.update(status="finished", finished=now(), wall_time_s=wall, cases_computed=len(computed),
                      cases_resumed=len(resumed), cases_failed=len(failed), outputs_wall_time_s=writing,
                      cases_per_minute=60.0 * len(computed) / wall if wall > 0 else None)
    _write_study_json(out, study, runs + [run_record])
    return StudySummary(out, total, tuple(computed), tuple(resumed), failed, wall, tuple(outputs), writing)
