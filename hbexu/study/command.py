"""The ``hbexu sweep`` subcommand: run a parameter study on Dask, with a progress bar (hbexu.progress)."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING, Any, Callable

from hbexu.arguments import finite_float, non_negative_int, positive_int

if TYPE_CHECKING:
    from hbexu.progress import Progress
    from hbexu.study.runner import CaseEvent


def case_progress(bar: "Progress") -> "Callable[[CaseEvent], None]":
    """A :func:`hbexu.study.runner.run_study` progress callback that moves ``bar`` (one unit per case) and
    shows how many cases were resumed and how many failed."""
    counts = {"resumed": 0, "failed": 0}

    def report(event: "CaseEvent") -> None:
        counts["resumed"] += event.resumed
        counts["failed"] += event.status == "failed"
        bar.note(**counts)
        bar.advance_to(event.done)

    return report


def _sweep(args: argparse.Namespace) -> int:
    from hbexu.files import output_dir
    from hbexu.progress import Progress
    from hbexu.study.definition import load_study
    from hbexu.study.executors import check_scheduler_reachable, check_workers, dask_executor
    from hbexu.study.report import write_study_report
    from hbexu.study.runner import run_study
    from hbexu.study.store import study_lock

    study = load_study(args.study, args.max_cases)
    if args.list:
        for case in study.cases:
            print(case.case_id, " ".join(f"{name}={value!r}" for name, value in case.values))
        return 0
    check_workers(args.workers, args.scheduler, args.max_workers)
    if args.scheduler is not None:
        check_scheduler_reachable(args.scheduler)
    with study_lock(output_dir(args.out, "--out")):
        pass  # fail now, not after the cluster started, when another sweep runs there (run_study locks again)
    if not args.quiet:
        where = args.scheduler or f"a local Dask cluster of {args.workers or 'one worker per core'}"
        print(f"{study.scenario}: {len(study.cases)} cases ({study.method}) on {where}; results in {args.out}",
              file=sys.stderr, flush=True)
    try:
        with dask_executor(args.scheduler, args.workers, args.max_workers) as executor, \
                Progress(len(study.cases), "sweep", "case", quiet=args.quiet) as bar:
            summary = run_study(study, args.out, executor, case_progress(bar) if bar.shown else None,
                                args.retry_failed)
    except KeyboardInterrupt:
        print(f"\nhbexu: interrupted; the finished cases are in {args.out}/cases; the same command resumes",
              file=sys.stderr)
        return 130
    report = write_study_report(args.out)
    print(f"{len(summary.computed)} case(s) run, {len(summary.resumed)} resumed, {len(summary.failed)} failed "
          f"of {summary.total}; {summary.wall_time_s:.1f} s ({summary.cases_per_minute:.1f} cases/min)")
    for path in summary.outputs + (report,):
        print(f"wrote {path}")
    if summary.failed:
        print(f"hbexu: {len(summary.failed)} case(s) failed (error in their results.json): "
              + ", ".join(summary.failed), file=sys.stderr)
        return 3
    return 0


def _uncertainty(args: argparse.Namespace) -> int:
    from hbexu.files import output_dir
    from hbexu.progress import Progress
    from hbexu.study.executors import check_scheduler_reachable, check_workers, dask_executor
    from hbexu.study.store import study_lock
    from hbexu.study.uncertainty import load_uncertain_parameters, run_uncertainty, uncertain_parameters

    parameters = load_uncertain_parameters(args.parameters) if args.parameters else uncertain_parameters()
    base = {"solver": {"end_time_s": args.end_time}} if args.end_time is not None else {}
    check_workers(args.workers, args.scheduler, args.max_workers)
    if args.scheduler is not None:
        check_scheduler_reachable(args.scheduler)
    with study_lock(output_dir(args.out, "--out")):
        pass  # refused now, not after the cluster started, when another study runs there
    if not args.quiet:
        where = args.scheduler or f"a local Dask cluster of {args.workers or 'one worker per core'}"
        print(f"uncertainty of pedestrian-van: {args.samples} samples of {len(parameters)} inputs (seed {args.seed}) "
              f"on {where}; results in {args.out}", file=sys.stderr, flush=True)
    try:
        with dask_executor(args.scheduler, args.workers, args.max_workers) as executor, \
                Progress(args.samples, "uncertainty", "case", quiet=args.quiet) as bar:
            run = run_uncertainty(args.out, args.samples, args.seed, executor, parameters, base,
                                  case_progress(bar) if bar.shown else None)
    except KeyboardInterrupt:
        print(f"\nhbexu: interrupted; the finished cases are in {args.out}/cases; the same command resumes",
              file=sys.stderr)
        return 130
    summary = run.summary
    peak = summary["metrics"]["head_acceleration_peak_cfc1000_g"]
    if peak["n"]:
        print(f"head peak (CFC 1000) over {peak['n']} cases: 5 % {peak['p05']:.0f} g, median {peak['p50']:.0f} g, "
              f"95 % {peak['p95']:.0f} g; the experiment's 638.12 g lies at the "
              f"{summary['experiment']['peak_percentile']:.0f}th percentile")
    print(f"{run.computed} case(s) run, {run.resumed} resumed, {len(summary['failed'])} failed; "
          f"{run.wall_time_s:.1f} s")
    for path in run.outputs:
        print(f"wrote {path}")
    if summary["failed"]:
        print(f"hbexu: {len(summary['failed'])} case(s) failed (error in their results.json): "
              + ", ".join(summary["failed"]), file=sys.stderr)
        return 3
    return 0


def add_uncertainty_command(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``uncertainty`` to the subcommands of the ``hbexu`` parser; its handler returns 0, or 3 when a case
    failed."""
    command = subparsers.add_parser(
        "uncertainty", help="sample every uncertain input of the validation case over its range (on Dask)",
        description="Run the validation case with every uncertain input sampled over its documented range (a "
                    "seeded Latin hypercube; inputs, distributions and sources in "
                    "hbexu/data/uncertainty_pedestrian_van.toml or --parameters FILE) on Dask, as a sweep does "
                    "(the same command resumes). Writes OUT/uncertainty.json (percentiles of the criteria, where the "
                    "experiment falls, rank correlations, the prediction band), OUT/band.png, OUT/tornado.png, and "
                    "the sweep's OUT/cases/, results.csv, plots/ and study.json.")
    command.add_argument("scenario", choices=["pedestrian-van"],
                         help="the scenario (pedestrian-van: its inputs' ranges are documented for the validation case)")
    command.add_argument("--samples", type=positive_int, required=True, help="number of samples")
    command.add_argument("--out", required=True, help="study directory (created if needed)")
    command.add_argument("--seed", type=non_negative_int, default=0, help="seed of the sampling (0)")
    command.add_argument("--parameters", help="uncertain inputs (TOML, the format of the shipped file)")
    command.add_argument("--end-time", type=finite_float, default=None,
                         help="simulated time of every case, s (default the validation case's)")
    _executor_options(command)
    command.set_defaults(run=_uncertainty)
    return command


def _executor_options(command: argparse.ArgumentParser) -> None:
    command.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://host:8786")
    command.add_argument("--workers", type=positive_int, help="worker processes of the local cluster (one per "
                                                              "core); with --scheduler, wait for this many workers")
    command.add_argument("--max-workers", type=positive_int, default=None,
                         help="limit on local workers (default: 4 per core, as many as the free memory holds)")
    command.add_argument("--quiet", action="store_true",
                         help="no progress bar (none is drawn either when standard error is not a terminal)")


def add_sweep_command(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``sweep`` to the subcommands of the ``hbexu`` parser (``subparsers`` from ``add_subparsers``).

    The command sets ``run`` to its handler, which returns 0, or 3 when a case failed.
    """
    sweep = subparsers.add_parser(
        "sweep", help="run a parameter study (one simulation per case) on a Dask cluster",
        description="Run the cases of a study file on Dask: a local cluster by default, an existing one with "
                    "--scheduler. Each finished case is written at once to OUT/cases/<id>/results.json; running "
                    "the same command again resumes. Writes OUT/results.csv (and results.parquet with pyarrow), "
                    "OUT/plots/*.png, OUT/study.json and OUT/report.md.")
    sweep.add_argument("study", help="study file (TOML: [scenario], [vary], optional [base] and [sampling])")
    sweep.add_argument("--out", required=True, help="study directory (created if needed)")
    from hbexu.study.definition import MAX_CASES

    _executor_options(sweep)
    sweep.add_argument("--max-cases", type=positive_int, default=MAX_CASES,
                       help=f"refuse studies with more cases ({MAX_CASES})")
    sweep.add_argument("--retry-failed", action="store_true", help="run failed cases again")
    sweep.add_argument("--list", action="store_true", help="print the cases (id and values) and exit")
    sweep.set_defaults(run=_sweep)
    return sweep
