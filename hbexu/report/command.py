"""The ``hbexu report`` subcommand: ``report.html`` and ``report.pdf`` of a result directory."""

from __future__ import annotations

import argparse
from typing import Any


def _run(args: argparse.Namespace) -> int:
    from hbexu.errors import HbexuInputError
    from hbexu.files import output_dir
    from hbexu.report.build import build_report, write_report
    from hbexu.report.data import load_report_data
    from hbexu.results import read_result_document
    from hbexu.scenarios.registry import get_scenario

    scenario = get_scenario(str(read_result_document(args.result_dir, allow_failed=True).get("scenario")))
    if scenario.reported:
        load_report_data(args.result_dir)  # a result that cannot be reported fails here, before any rendering
    elif args.study or args.uncertainty:
        raise HbexuInputError(f"--study and --uncertainty belong to the pedestrian scenarios' report, not to "
                              f"{scenario.name!r} (its report is the generic one: numbers, channels, run)")
    out = output_dir(args.result_dir if args.out is None else args.out, "--out" if args.out is not None else
                     "result folder (the report's default --out)")
    if scenario.reported:
        report = build_report(args.result_dir, studies=args.study, uncertainty=args.uncertainty)
    else:
        from hbexu.report.generic import build_generic_report

        report = build_generic_report(args.result_dir)
    files = write_report(report, out, figures=args.figures)
    print(f"wrote {files.html}")
    print(f"wrote {files.pdf} ({len(report.pdf_pages)} pages)")
    for path in files.figures:
        print(f"wrote {path}")
    return 0


def add_report_command(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``report`` to the subcommands of the ``hbexu`` parser (``subparsers`` from ``add_subparsers``).

    The command sets ``run`` to its handler (as the other subcommands do); input errors raise
    :class:`hbexu.HbexuInputError`, which the main entry point reports.
    """
    report = subparsers.add_parser(
        "report", help="validation report (HTML and PDF) of a simulation result",
        description="Write DIR/report.html (self-contained: figures and the animation of the impact embedded) and "
                    "DIR/report.pdf (the same document printed by WeasyPrint) of a result directory written by "
                    "'hbexu simulate': for the pedestrian scenarios the model, images of the model and of the impact (Exudyn, "
                    "off-screen), time histories, the validation against the experiment and the paper (for the "
                    "validation case), and the run metadata; for another registered scenario its numbers, a plot of "
                    "every channel and its configuration.")
    report.add_argument("result_dir", metavar="DIR", help="result directory (holds results.json)")
    report.add_argument("--out", default=None, help="folder for the report files (default: DIR)")
    report.add_argument("--figures", action="store_true",
                        help="also write every figure as <name>.png and the animation as animation.gif")
    report.add_argument("--study", action="append", default=[], metavar="STUDY_DIR",
                        help="add a parameter study written by 'hbexu sweep' (repeatable)")
    report.add_argument("--uncertainty", default=None, metavar="UNCERTAINTY_DIR",
                        help="add the uncertainty study written by 'hbexu uncertainty' (band, tornado, percentiles)")
    report.set_defaults(run=_run)
    return report
