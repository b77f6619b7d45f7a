"""The ``hbexu`` command line: one entry point, a subcommand per stage, one error path.

Exit codes: 0 success; 2 a problem the user can fix (a bad value or file, an unusable output folder, a
full disk), reported in one line ``hbexu: error: ...``; 3 the solver failed (what was computed is kept);
1 an internal error, reported in one line with the path of a log file holding the traceback
(:func:`log_folder`); 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import warnings
from pathlib import Path
from typing import Any, Callable, Sequence

from hbexu import __version__
from hbexu.arguments import add_allow_failed_option, finite_float, positive_int
from hbexu.errors import HbexuInputError, SolverFailure
from hbexu.subject import ROBBINS_AVERAGE_MALE_MASS_KG, ROBBINS_AVERAGE_MALE_STATURE_M

EXIT_OK, EXIT_INTERNAL, EXIT_USER, EXIT_SOLVER, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
#: environment variable naming the folder for internal-error logs
LOG_DIR_VARIABLE = "HBEXU_LOG_DIR"


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (``prog: error: ... (see prog --help)``), exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_USER, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


#: 128 + SIGPIPE, as a shell reports a process ended by a closed pipe
BROKEN_PIPE_EXIT_CODE = 141


def _model(args: argparse.Namespace) -> int:
    import exudyn as exu

    from hbexu.assembly.model import build_model
    from hbexu.assembly.state import measured_stature_m
    from hbexu.subject import make_subject
    from hbexu.summary import model_summary, model_text

    subject = make_subject(args.stature, args.mass)
    mbs = exu.SystemContainer().AddSystem()
    model = build_model(mbs, subject)
    mbs.Assemble()
    summary = model_summary(subject, measured_stature_m(mbs, model))
    print(json.dumps(summary, indent=2) if args.json else model_text(summary))
    return 0


def _impact_config(args: argparse.Namespace):
    """The scenario's defaults, then the TOML file, then the command-line options."""
    import tomllib

    from hbexu.files import read_text_file
    from hbexu.scenarios.registry import get_scenario

    mapping: dict[str, dict[str, object]] = {}
    if args.config is not None:
        text = read_text_file(args.config, "configuration file")
        try:
            mapping = tomllib.loads(text)
        except tomllib.TOMLDecodeError as error:
            raise HbexuInputError(f"{args.config}: not valid TOML: {error}") from None
    from hbexu.config import check_tables

    check_tables(mapping, tuple(mapping), str(args.config))
    mapping = {name: dict(values) if isinstance(values, dict) else values for name, values in mapping.items()}
    for option, section, key in (("vehicle", "vehicle", "name"), ("speed_kmh", "vehicle", "speed_kmh"),
                                 ("deceleration", "vehicle", "deceleration_m_s2"), ("to_rest", "event", "to_rest"),
                                 ("rest_measure", "event", "rest_measure"),
                                 ("end_time", "solver", "end_time_s"), ("time_step", "solver", "time_step_s"),
                                 ("solver", "solver", "solver"), ("stance", "pedestrian", "stance"),
                                 ("struck_side", "pedestrian", "struck_side")):
        value = getattr(args, option, None)
        if value is not None and value is not False:
            mapping.setdefault(section, {})[key] = value
    return get_scenario(args.scenario).configure(mapping)


def _simulate(args: argparse.Namespace) -> int:
    from hbexu.progress import Progress
    from hbexu.results import RESULT_FILES, write_results
    from hbexu.scenarios.registry import get_scenario

    from hbexu.files import output_dir

    scenario = get_scenario(args.scenario)
    config = _impact_config(args)
    pedestrian = hasattr(config, "vehicle")
    if (args.convergence or args.checks) and not pedestrian:
        raise HbexuInputError(f"--convergence and --checks are for the pedestrian scenarios, not {scenario.name!r}")
    output_dir(args.out, "--out")
    end_s = config.solver.end_time_s
    label = f"simulate {config.vehicle.name} {config.vehicle.speed_kmh:g} km/h" if pedestrian else f"simulate {scenario.name}"
    with Progress(end_s, label, "s", quiet=args.quiet) as bar:
        result = scenario.simulate(config, bar.callback("time"))
        if not result.error:
            bar.advance_to(end_s)
    extra = {}
    if args.convergence and not result.error:
        from hbexu.scenarios.impact import convergence_check

        with Progress(1, "convergence: the same run at half the time step", "run", quiet=args.quiet) as bar:
            extra["convergence"] = convergence_check(config, result)
            bar.advance()
    if args.checks and not result.error:
        from hbexu.scenarios.pedestrian_van import calibration_table
        from hbexu.scenarios.validation_checks import CHECK_SPEEDS_KMH, literature_checks, sensitivity

        runs = len(CHECK_SPEEDS_KMH) + 2 * len(calibration_table())
        with Progress(runs, "checks: published figures and sensitivity", "run", quiet=args.quiet) as bar:
            extra["literature_checks"] = literature_checks(config, result.metrics, progress=bar.callback("step"))
            extra["sensitivity"] = sensitivity(config, result.metrics, progress=bar.callback("step"))
    document = scenario.document(result, extra)
    out = write_results(args.out, document, scenario.channels(result), result.poses)
    if result.error:
        print(f"hbexu: simulation failed: {result.error}; what was computed is in {out}", file=sys.stderr)
        return EXIT_SOLVER
    if pedestrian:
        _print_pedestrian_summary(document, config)
    else:
        print(f"{scenario.name}: completed ({end_s:g} s simulated)")
    print(f"wrote {', '.join(RESULT_FILES)} in {out}")
    return 0


def _print_pedestrian_summary(document: dict[str, Any], config: Any) -> None:
    """The lines ``simulate`` prints of a pedestrian run: head peak, references, criteria, speed; to rest also
    the trajectory, throw and ground impact; and what --convergence and --checks found."""
    from hbexu.scenarios.validation_case import references_apply

    reference = ""
    if references_apply(document["configuration"]):
        reference = (f"; {document['head_acceleration_peak_cfc1000_time_on_experiment_clock_s']:.4f} s on the "
                     f"experiment's clock, experiment {document['reference_experiment_peak_g']:.2f} g at "
                     f"{document['reference_experiment_peak_time_s']:.4f} s")
    zero = "first vehicle contact" if document["first_vehicle_contact_time_s"] is not None else \
        "the start (no vehicle contact)"
    print(f"head CG acceleration peak (CFC 1000): {document['head_acceleration_peak_cfc1000_g']:.2f} g at "
          f"{document['head_acceleration_peak_cfc1000_time_s']:.4f} s from {zero}{reference}; raw "
          f"{document['head_acceleration_peak_g']:.2f} g; HIC15 {document['hic15']:.0f}; solved in "
          f"{document['wall_time_s']:.2f} s wall ({document['real_time_factor']:.2f} x real time)")
    if config.event.to_rest:
        rest = (f"at rest {document['rest_time_s']:.2f} s after first contact ({document['rest_criterion']}; "
                f"fastest segment then {document['rest_fastest_segment_speed_m_s']:.2f} m/s)") if document["at_rest"] \
            else f"not at rest by the end ({config.solver.end_time_s:g} s)"
        ground = (f"head ground impact at {document['ground_impact_time_s']:.3f} s, "
                  f"{document['ground_impact_head_speed_m_s']:.1f} m/s, peak "
                  f"{document['ground_impact_head_acceleration_peak_cfc1000_g']:.0f} g, HIC15 "
                  f"{document['ground_impact_hic15']:.0f}") if document["ground_impact_time_s"] is not None else \
            "no head ground impact"
        print(f"{document['trajectory_class']}: thrown {document['throw_distance_m']:.2f} m, {rest}; {ground}")
    if "convergence" in document:
        c = document["convergence"]
        print(f"half time step: peak {c['peak_change_relative']:+.2%}, time {c['peak_time_change_relative']:+.2%}")
        if "event" in c:
            from hbexu.scenarios.impact import EVENT_CONVERGENCE_KEYS

            changes = c["event_change_relative"]
            print("half time step, the whole event: " + "; ".join(
                f"{label} {'n/a' if changes[key] is None else format(changes[key], '+.1%')}"
                for key, label in EVENT_CONVERGENCE_KEYS.items()))
    if "literature_checks" in document:
        checks = document["literature_checks"]
        print(f"published figures: {checks['inside']} of {checks['total']} inside their range "
              f"(speeds {', '.join(f'{v:g}' for v in checks['speeds_kmh'])} km/h)")


def _vehicles(args: argparse.Namespace) -> int:
    from hbexu.vehicles.catalog import vehicle_summary, vehicle_names

    rows = [vehicle_summary(name) for name in vehicle_names()]
    if args.json:
        print(json.dumps({"vehicles": rows}, indent=2))
        return 0
    for row in rows:
        print(f"{row['name']:<16} {row['kind']:<22} bumper {row['bumper_top_m']:.2f} m, leading edge "
              f"{row['leading_edge_height_m']:.2f} m, windscreen {row['windscreen_angle_deg']:.0f} deg, roof "
              f"{row['roof_height_m']:.2f} m, width {row['width_m']:.2f} m; friction {row['friction']:g}")
        print(f"{'':<16} source: {row['source']}")
    return 0


def _calibrate(args: argparse.Namespace) -> int:
    from hbexu.progress import Progress
    from hbexu.scenarios.calibration import calibrate, write_calibration

    from hbexu.files import output_file

    config = _impact_config(args)
    output_file(args.out, "--out")
    with Progress(args.max_evaluations, "calibrate", "run", quiet=args.quiet) as bar:
        result = calibrate(config, args.parameters, args.max_evaluations, bar.callback("step"))
    path = write_calibration(args.out, result)
    print("calibrated: " + ", ".join(f"{k} = {v:.6g}" for k, v in result.values.items()) +
          f"; peak {result.reported_peak_g:.2f} g at {result.reported_peak_time_s:.4f} s (experiment's clock) after "
          f"{result.evaluations}"
          f" runs" + (f" (at the end of its range: {', '.join(result.at_bound)})" if result.at_bound else "") +
          f"; written to {path} (it is the default once it replaces hbexu/data/pedestrian_van_calibration.toml)")
    return 0


def _export_mme(args: argparse.Namespace) -> int:
    from hbexu.exchange import export_isomme

    path = export_isomme(args.result, args.out, overwrite=args.overwrite, allow_failed=args.allow_failed)
    print(f"ISO-MME test written to {path}")
    return 0


def _compare(args: argparse.Namespace) -> int:
    from pathlib import Path

    from hbexu.exchange import COMPARISON_FILE, compare_with_test

    from hbexu.analysis.isomme import IsoMmeLimits

    limits = IsoMmeLimits(max_samples=args.max_samples, max_bytes=int(args.max_megabytes * 2**20))
    r = compare_with_test(args.result, args.test, args.channel, allow_failed=args.allow_failed, limits=limits)
    print(f"ISO/TS 18571 rating of {r['simulation_channel']} against {r['test_channel']}: "
          f"R = {r['overall']:.3f} ({r['grade']}); corridor {r['corridor']:.3f}, phase {r['phase']:.3f}, "
          f"magnitude {r['magnitude']:.3f}, slope {r['slope']:.3f}")
    for component in r["components"].values():
        print(f"  {component['test_code']} against {component['simulation_channel']}: R = {component['overall']:.3f} "
              f"({component['grade']})")
    print(f"wrote {Path(args.result) / COMPARISON_FILE}")
    return 0


def _add_impact_options(command: argparse.ArgumentParser, scenarios: Sequence[str]) -> None:
    from hbexu.scenarios.registry import get_scenario

    command.add_argument("scenario", choices=scenarios, help="the scenario: " + "; ".join(
        f"{name}: {get_scenario(name).summary}" for name in scenarios))
    command.add_argument("--config", help="TOML file with sections vehicle, pedestrian, contact, event, solver")
    command.add_argument("--vehicle", help="pedestrian-vehicle: a shipped vehicle (hbexu vehicles) or a vehicle file "
                                           "(.toml)")
    command.add_argument("--speed-kmh", type=finite_float, help="vehicle speed at t = 0, km/h (28)")
    command.add_argument("--deceleration", type=finite_float,
                         help="vehicle braking deceleration until it stops, m/s^2 (pedestrian-van 0.8, "
                              "pedestrian-vehicle 7)")
    command.add_argument("--to-rest", action="store_true", default=None,
                         help="run until the body is at rest on the road (ground impact, throw distance, "
                              "trajectory class); --end-time is then the longest it may take (5 s)")
    command.add_argument("--rest-measure", choices=["body", "segments"],
                         help="with --to-rest, what must have stopped: body, the whole-body CG (the slide has "
                              "ended; default), or segments, every segment's CG (the last limb has settled too: a "
                              "later, far more chaotic time)")
    command.add_argument("--end-time", type=finite_float, help="simulated time, s (0.3)")
    command.add_argument("--time-step", type=finite_float, help="time step, s (1e-4)")
    command.add_argument("--solver", choices=["velocity_verlet", "rk44", "generalized_alpha"],
                         help="time integration (velocity_verlet)")
    command.add_argument("--stance", choices=["standing", "walking_mid_stance"], help="pedestrian posture (standing)")
    command.add_argument("--struck-side", choices=["left", "right"], help="side facing the vehicle (left)")
    command.add_argument("--quiet", action="store_true",
                         help="no progress bar (none is drawn either when standard error is not a terminal)")


def parser() -> argparse.ArgumentParser:
    """The argument parser of ``hbexu``."""
    from hbexu.analysis.isomme import IsoMmeLimits

    main = OneLineParser(prog="hbexu", description="Human body model for dynamical simulations on Exudyn.",
                         epilog="Exit codes: 0 success, 2 a problem with the input or the output location "
                                "(one line on standard error), 3 the solver failed, 1 an internal error (its "
                                f"traceback in a log file; folder: ${LOG_DIR_VARIABLE} or {default_log_folder()}).")
    main.add_argument("--version", action="version", version=f"hbexu {__version__}")
    commands = main.add_subparsers(dest="command", required=True)

    model = commands.add_parser("model", help="print the subject, segment and joint tables",
                                description="Print the subject, its segment table and its joint table (text, or "
                                            "one JSON object with --json); writes no file.")
    model.add_argument("--stature", type=finite_float, default=ROBBINS_AVERAGE_MALE_STATURE_M, help="stature, m (1.79)")
    model.add_argument("--mass", type=finite_float, default=ROBBINS_AVERAGE_MALE_MASS_KG, help="body mass, kg (77)")
    model.add_argument("--json", action="store_true", help="print one JSON object")
    model.set_defaults(run=_model)

    vehicles = commands.add_parser("vehicles", help="list the shipped vehicles",
                                   description="List the shipped vehicles (name, kind, the heights and angles of "
                                               "their front, where the numbers come from); writes no file.")
    vehicles.add_argument("--json", action="store_true", help="print one JSON object")
    vehicles.set_defaults(run=_vehicles)

    from hbexu.scenarios.registry import scenario_names

    simulate = commands.add_parser(
        "simulate", help="run a scenario and write its results",
        description="Run a scenario (the pedestrian-van validation case, or pedestrian-vehicle with any vehicle, to "
                    "rest with --to-rest) and write DIR/results.json (metrics, injury criteria, references, "
                    "time zero, channel metadata, configuration, versions), DIR/channels.npz and DIR/channels.csv "
                    "(every channel with its unit, SAE J211 frames for body channels) and DIR/poses.npz (segment "
                    "poses for hbexu render and hbexu report); every time is from time zero, first vehicle contact.")
    _add_impact_options(simulate, scenario_names())
    simulate.add_argument("--convergence", action="store_true", help="also run at half the time step and compare")
    simulate.add_argument("--checks", action="store_true",
                          help="also compare with published figures nobody fitted (runs at 20, 30 and 40 km/h) "
                               "and measure the sensitivity of the head peak to each calibrated parameter")
    simulate.add_argument("--out", required=True, metavar="DIR",
                          help="result directory: results.json, channels.npz, channels.csv, poses.npz")
    simulate.set_defaults(run=_simulate)

    calibrate = commands.add_parser(
        "calibrate", help="fit the calibrated parameters to the experiment",
        description="Fit the calibrated parameters (Nelder-Mead, one simulation per evaluation) so that the CFC 1000 "
                    "head peak matches the experiment; writes the fitted table as FILE.toml.")
    _add_impact_options(calibrate, ("pedestrian-van",))
    calibrate.add_argument("--parameters", nargs="+", default=["windscreen_frame_stiffness_N_per_m", "initial_gap_m"],
                           help="parameters to fit")
    calibrate.add_argument("--max-evaluations", type=positive_int, default=40, help="simulation runs at most (40)")
    calibrate.add_argument("--out", required=True, metavar="FILE.toml",
                           help="TOML file to write (the format of hbexu/data/pedestrian_van_calibration.toml)")
    calibrate.set_defaults(run=_calibrate)

    export = commands.add_parser("export-mme", help="write a simulation result as an ISO-MME test",
                                 description="Write the channels of a result directory as an ISO-MME test: a "
                                             "folder (or a .zip) with the .mme file, one channel file each (ISO/TS "
                                             "13499 codes, SAE J211 frames, filtered at their channel class, times "
                                             "from first vehicle contact) and hbexu_configuration.json.")
    export.add_argument("result", help="result directory of hbexu simulate")
    export.add_argument("--out", required=True, help="ISO-MME test folder (or .zip) to write")
    export.add_argument("--overwrite", action="store_true", help="replace an existing test")
    add_allow_failed_option(export)
    export.set_defaults(run=_export_mme)

    compare = commands.add_parser(
        "compare", help="ISO/TS 18571 rating of a simulation against a test",
        description="Rate a result directory against a test curve (ISO/TS 18571: corridor, phase, magnitude, slope, "
                    "overall and grade), like with like: the simulated channel of the test channel's code, in its "
                    "frame, filter class and unit; by default the head resultant at CFC 1000 and the test's J211 head "
                    "components; writes DIR/comparison.json.")
    compare.add_argument("result", metavar="DIR", help="result directory of hbexu simulate; comparison.json is "
                                                       "written into it")
    compare.add_argument("--test", required=True, help="ISO-MME folder/.zip, or CSV of time (s) and head acceleration (g)")
    compare.add_argument("--channel", help="ISO-MME channel code of the test curve (default: head resultant, CFC 1000)")
    compare.add_argument("--max-samples", type=positive_int, default=IsoMmeLimits.max_samples,
                         help=f"refuse test channels with more samples ({IsoMmeLimits.max_samples})")
    compare.add_argument("--max-megabytes", type=finite_float, default=IsoMmeLimits.max_bytes / 2**20,
                         help="refuse tests whose files (uncompressed) are larger in total, MiB "
                              f"({IsoMmeLimits.max_bytes / 2**20:g})")
    add_allow_failed_option(compare)
    compare.set_defaults(run=_compare)

    from hbexu.bench.command import add_bench_command

    add_bench_command(commands)

    from hbexu.render.command import add_render_command

    add_render_command(commands)

    from hbexu.report.command import add_report_command

    add_report_command(commands)

    from hbexu.study.command import add_sweep_command, add_uncertainty_command

    add_sweep_command(commands)
    add_uncertainty_command(commands)
    return main


def default_log_folder() -> Path:
    """Folder of internal-error logs when ``$HBEXU_LOG_DIR`` is not set: ``$XDG_STATE_HOME/hbexu/logs``
    (``~/.local/state/hbexu/logs``)."""
    state = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local", "state")
    return Path(state) / "hbexu" / "logs"


def log_folder() -> Path:
    """Where internal-error logs go: ``$HBEXU_LOG_DIR``, else :func:`default_log_folder`."""
    return Path(os.environ.get(LOG_DIR_VARIABLE) or default_log_folder())


def write_error_log(error: BaseException, argv: Sequence[str]) -> Path | None:
    """Write the traceback of an internal error with the command line and versions to a new log file;
    returns its path (in :func:`log_folder`, else the temporary folder), or None when no log can be written."""
    import datetime
    import platform
    import tempfile
    import traceback

    from hbexu.exudyn_module import loaded_exudyn_module

    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    # the Exudyn module too: exudynCPPfast has no range checks (HBEXU_EXUDYN_MODULE=checked to rule that out)
    text = (f"hbexu {__version__}, Python {platform.python_version()}, {platform.platform()}, Exudyn module "
            f"{loaded_exudyn_module()}\n"
            f"command: hbexu {' '.join(argv)}\n\n" + "".join(traceback.format_exception(error)))
    for folder in (log_folder(), Path(tempfile.gettempdir()) / "hbexu-logs"):
        try:
            folder.mkdir(parents=True, exist_ok=True)
            path = folder / f"hbexu-{stamp}-{os.getpid()}.log"
            path.write_text(text, encoding="utf-8")
            return path
        except OSError:
            continue
    return None


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def _show_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                  file: Any = None, line: str | None = None) -> None:
    print(f"hbexu: warning: {_one_line(message)}", file=sys.stderr)


def run_command(run: Callable[[], int], argv: Sequence[str]) -> int:
    """Run a command handler on the single error path; returns the exit code (see the module docstring)."""
    from hbexu.render.display import DisplayError

    with warnings.catch_warnings():
        warnings.showwarning = _show_warning
        try:
            return run()
        except (HbexuInputError, DisplayError) as error:
            print(f"hbexu: error: {_one_line(error)}", file=sys.stderr)
            return EXIT_USER
        except SolverFailure as error:
            print(f"hbexu: simulation failed: {_one_line(error)}", file=sys.stderr)
            return EXIT_SOLVER
        except OSError as error:  # the file system: a missing, unreadable or unwritable path, a full disk
            where = f"{error.filename}: " if error.filename else ""
            print(f"hbexu: error: {where}{_one_line(error.strerror or error)}", file=sys.stderr)
            return EXIT_USER
        except KeyboardInterrupt:
            print("hbexu: interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        except Exception as error:
            log = write_error_log(error, argv)
            where = f"; the traceback is in {log}" if log else " (no log file could be written)"
            print(f"hbexu: internal error: {type(error).__name__}: {_one_line(error)[:300]}{where}", file=sys.stderr)
            return EXIT_INTERNAL


def _end_quietly_on_broken_pipe() -> int:
    """The reader of standard output went away (``hbexu model | head``): no traceback, and no second error
    when Python flushes standard output at exit; the exit code of a process ended by SIGPIPE."""

    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return BROKEN_PIPE_EXIT_CODE


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (0, 1 internal error, 2 user error, 3 solver failure)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = parser().parse_args(argv)
    except SystemExit as done:  # --help, --version, or a one-line usage error (OneLineParser)
        return done.code if isinstance(done.code, int) else EXIT_USER

    def run() -> int:
        try:
            code = args.run(args)
            sys.stdout.flush()  # a closed pipe shows here, not in Python's own flush at exit
            return code
        except BrokenPipeError:
            return _end_quietly_on_broken_pipe()

    return run_command(run, argv)
