"""``hbexu bench CASE``: one subcommand per benchmark, from the table :data:`BENCHMARKS` (a new benchmark,
such as the whole event to rest, is one module in :mod:`hbexu.bench` and one entry here)."""

from __future__ import annotations

import argparse
import math
from typing import Any, Callable, NamedTuple

from hbexu.arguments import finite_float, non_negative_int, positive_int
from hbexu.exudyn_module import EXUDYN_MODULES


class Benchmark(NamedTuple):
    """One ``hbexu bench`` subcommand: its help line, its options and what it runs (returns the exit code)."""

    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


def _print(line: str) -> None:
    print(line, flush=True)  # a long benchmark shows each path as it finishes


def _count(value: float) -> str:
    """A count with a space between thousands, as the README writes them (9 800)."""
    return f"{value:,.0f}".replace(",", " ")


def _timing_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--end-time", type=finite_float, default=0.3, help="simulated time, s (0.3)")
    parser.add_argument("--time-step", type=finite_float, default=1e-4, help="time step, s (1e-4)")
    parser.add_argument("--repeats", type=positive_int, default=3, help="counted runs per case (3)")


def _model(args: argparse.Namespace) -> int:
    from hbexu.bench.model import free_fall_benchmark
    from hbexu.simulation import SolverSettings

    settings = SolverSettings(end_time_s=args.end_time, time_step_s=args.time_step)
    _print(f"free fall of the standing model, {settings.end_time_s} s, h = {settings.time_step_s} s, "
           f"generalized-alpha, limits active; best of {args.repeats}")
    for mode in ("symbolic", "python"):
        r = args.results[mode] = free_fall_benchmark(mode, settings, args.repeats)
        _print(f"  limit user functions {mode:<9}: wall {r['wall_time_s']:.3f} s, {r['steps_per_second']:.0f} steps/s, "
               f"{r['real_time_factor']:.2f} x real time")
    return 0


#: the solver paths ``bench impact`` times by default: the default and the other explicit solver
IMPACT_SOLVERS = ("velocity_verlet", "rk44")


def _impact_arguments(parser: argparse.ArgumentParser) -> None:
    from hbexu.simulation import SOLVERS

    _timing_arguments(parser)
    parser.add_argument("--solver", nargs="+", choices=SOLVERS, default=list(IMPACT_SOLVERS),
                        help=f"the solver paths to time ({' '.join(IMPACT_SOLVERS)}; generalized_alpha, the "
                             "implicit solver on rigid joints, takes about 3 s a run)")
    parser.add_argument("--exudyn-module", nargs="+", choices=list(EXUDYN_MODULES), help="Exudyn's compiled modules "
                        "to time them on: fast (exudynCPPfast, the default, no timers) and checked (exudynCPP, with "
                        "the breakdown of Exudyn's time); one other than this process's runs in a new process "
                        "(the one HBEXU_EXUDYN_MODULE chose)")
    _gaps_argument(parser)


def _gaps_argument(parser: argparse.ArgumentParser) -> None:
    from hbexu.versions import GAP_PATHS

    parser.add_argument("--gaps", choices=GAP_PATHS, help="how the pair gaps and their switching are worked out: "
                        "compiled (the default where built) or numpy (the fallback, for a comparison)")


def _set_gaps(args: argparse.Namespace) -> None:
    if args.gaps:
        from hbexu.contact.pairs import set_gap_path

        set_gap_path(args.gaps)


def impact_lines(solver: str, default: bool, result: dict[str, Any]) -> list[str]:
    """What ``bench impact`` prints for one solver path (:func:`hbexu.bench.impact.impact_benchmark`)."""
    from hbexu.bench.impact import SOLVE_PARTS
    from hbexu.contact.pairs import gap_path

    m, best, module = result["median"], result["best"], result["exudyn_module"]
    if m["exudyn_timers_s"]:
        parts = ", ".join(f"{label} {m['exudyn_timers_s'][name]:.3f} s" for name, label in SOLVE_PARTS.items())
        rest = f", the rest {m['other_s']:.3f} s"
    else:
        parts = (f"Exudyn {m['exudyn_s']:.3f} s ({module} keeps no timers: HBEXU_EXUDYN_MODULE=checked, or bench "
                 "impact --exudyn-module checked, times its parts on the slower module)")
        rest = ""
    return [f"  {solver} ({'default' if default else f'--solver {solver}'}) on {module}: solve "
            f"{m['solve_s']:.3f} s, "
            f"{_count(m['steps_per_second'])} steps/s equivalent, {m['real_time_factor']:.2f} x real time "
            f"({_count(m['steps_taken'])} steps taken with the strike refinement, {_count(m['steps_taken_per_second'])} "
            f"steps/s); build {m['build_s']:.3f} s, post-processing {m['postprocess_s']:.3f} s",
            f"    where the solve goes: {parts}, Python between the step chunks (pair switching with the "
            f"{gap_path()} gaps, energies, guards) {m['between_s']:.3f} s{rest}; {_count(m['pair_objects'])} Exudyn pair "
            f"objects for {_count(m['pairs'])} pairs, {m['pairs_switched_on_mean']:.1f} switched on on average (each "
            "costs at every step, touching or not)",
            f"    best run: solve {best['solve_s']:.3f} s ({_count(best['steps_per_second'])} steps/s equivalent)"]


def _impact(args: argparse.Namespace) -> int:
    from hbexu.bench.impact import impact_benchmark
    from hbexu.exudyn_module import loaded_exudyn_module
    from hbexu.scenarios.pedestrian_van import ImpactConfig

    _set_gaps(args)
    config = ImpactConfig().replace(solver={"end_time_s": args.end_time, "time_step_s": args.time_step})
    _print(f"pedestrian-van validation case: {config.solver.end_time_s} s at h = {config.solver.time_step_s} s "
           f"({config.solver.steps} steps); median of {args.repeats} run{'s' if args.repeats > 1 else ''} after a "
           "warm-up run")
    default = ImpactConfig().solver.solver
    own = next(key for key, name in EXUDYN_MODULES.items() if name == loaded_exudyn_module())
    for module in dict.fromkeys(args.exudyn_module or [own]):
        if module != own:
            args.results.setdefault("other_exudyn_modules", {})[EXUDYN_MODULES[module]] = \
                _impact_in_new_process(module, args)
            continue
        for solver in dict.fromkeys(args.solver):
            result = args.results[solver] = impact_benchmark(config.replace(solver={"solver": solver}), args.repeats)
            for line in impact_lines(solver, solver == default, result):
                _print(line)
    return 0


def _impact_in_new_process(module: str, args: argparse.Namespace) -> dict[str, Any]:
    """``bench impact``'s solver paths on Exudyn's ``module`` (fast or checked) in a new process, as that process
    prints them (without its heading and machine line); its results record."""
    import json
    import os
    import sys
    import tempfile
    from pathlib import Path

    from hbexu.bench.child import run_child
    from hbexu.exudyn_module import EXUDYN_MODULE_VARIABLE

    with tempfile.TemporaryDirectory() as folder:
        record = Path(folder) / "impact.json"
        command = [sys.executable, "-m", "hbexu", "bench", "impact", "--end-time", repr(args.end_time), "--time-step",
                   repr(args.time_step), "--repeats", str(args.repeats), "--solver", *dict.fromkeys(args.solver),
                   "--json", str(record)] + (["--gaps", args.gaps] if args.gaps else [])
        out = run_child(command, f"the impact benchmark's process on Exudyn's {EXUDYN_MODULES[module]}",
                        {**os.environ, EXUDYN_MODULE_VARIABLE: module})
        for line in out.splitlines()[1:]:
            if not line.startswith(("  machine: ", "wrote ")):
                _print(line)
        return json.loads(record.read_text())["results"]


def _event_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--vehicle", default="flat_front_van", help="a shipped vehicle or a vehicle file "
                        "(flat_front_van)")
    parser.add_argument("--speed-kmh", type=finite_float, default=28.0, help="vehicle speed, km/h (28)")
    parser.add_argument("--repeats", type=positive_int, default=1, help="timed runs after a warm-up run (1)")
    _gaps_argument(parser)


def _event(args: argparse.Namespace) -> int:
    from hbexu.bench.impact import impact_benchmark
    from hbexu.scenarios.pedestrian_van import scenario_config

    _set_gaps(args)
    config = scenario_config("pedestrian-vehicle", {
        "vehicle": {"name": args.vehicle, "speed_kmh": args.speed_kmh}, "event": {"to_rest": True}})
    result = args.results[config.solver.solver] = impact_benchmark(config, args.repeats)
    m = result["median"]
    _print(f"the whole event to rest: {config.vehicle.name} at {config.vehicle.speed_kmh:g} km/h braking at "
           f"{config.vehicle.deceleration_m_s2:g} m/s^2 (pedestrian-vehicle --to-rest); median of {args.repeats} "
           f"run{'s' if args.repeats > 1 else ''} after a warm-up run")
    _print(f"  {m['simulated_s']:.2f} s simulated (to rest) in {m['build_s'] + m['solve_s'] + m['postprocess_s']:.2f} s "
           f"of wall time: {(m['build_s'] + m['solve_s'] + m['postprocess_s']) / m['simulated_s']:.2f} s per "
           f"simulated second")
    for line in impact_lines(config.solver.solver, True, result):
        _print(line)
    return 0


def _study_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--cases", type=positive_int, default=8, help="cases of the study: van speeds from "
                        "20 km/h in steps of 2 km/h (8)")
    parser.add_argument("--workers", type=positive_int, nargs="+", default=[1, 2], help="worker counts (1 2)")
    parser.add_argument("--end-time", type=finite_float, default=0.3, help="simulated time per case, s (0.3)")
    parser.add_argument("--rounds", type=positive_int, default=1, help="runs of each worker count, in turn; "
                        "the medians are printed (1)")
    parser.add_argument("--cluster", default="local", help="'local': a local Dask cluster the study's process "
                        "starts; 'command-line': a scheduler and workers, each a process started with Dask's "
                        "command-line tools (dask scheduler, dask worker) on 127.0.0.1, as on a cluster (local)")


def study_lines(rows: list[dict[str, Any]]) -> list[str]:
    """What ``bench study`` prints (:func:`hbexu.bench.study.sweep_benchmark`'s rows)."""
    lines = []
    for row in rows:
        low, high = row["cases_per_minute_range"]
        spread = f" (runs {low:.1f}-{high:.1f})" if row["rounds"] > 1 else ""
        lines.append(f"  {row['workers']} worker{'s' if row['workers'] > 1 else ''}: {row['cases_per_minute']:.1f} "
                     f"cases/min{spread}: {row['wall_time_s']:.2f} s for {row['cases']} cases, "
                     f"{row['mean_case_wall_time_s']:.2f} s per case in its worker, table and plots "
                     f"{row['outputs_wall_time_s']:.2f} s; cluster start-up {row['startup_s']:.1f} s, not counted")
    first = rows[0]
    for row in rows[1:]:
        rounds = [f"{mine / theirs:.2f}" for mine, theirs in zip(row["cases_per_minute_runs"],
                                                                 first["cases_per_minute_runs"])]
        each = f" (of the medians; round by round {', '.join(rounds)})" if len(rounds) > 1 else ""
        lines.append(f"  {row['workers']} / {first['workers']} worker{'s' if first['workers'] > 1 else ''}: "
                     f"{row['cases_per_minute'] / first['cases_per_minute']:.2f} x the throughput{each}")
    for row in rows:
        if "machine_slowdown" in row:
            count, slowdown = row["workers"], row["machine_slowdown"]
            each = (f" (round by round {', '.join(f'{s:.2f}' for s in row['machine_slowdown_runs'])})"
                    if len(row["machine_slowdown_runs"]) > 1 else "")
            lines.append(f"  the machine then: a validation solve in each of {count} plain processes side by side "
                         f"took {slowdown:.2f} x its time alone{each}, so {count} workers could give at most "
                         f"{count / slowdown:.2f} x one worker's throughput here")
    return lines


def _study(args: argparse.Namespace) -> int:
    from hbexu.bench.study import check_study_benchmark, sweep_benchmark

    check_study_benchmark(args.workers, args.cases, args.end_time, args.rounds, args.cluster)  # before the heading
    where = ("a local Dask cluster" if args.cluster == "local" else "a Dask cluster started with Dask's "
             "command-line tools (a scheduler and the workers each a process of its own)")
    _print(f"pedestrian-van study: {args.cases} cases of {args.end_time} s each (van speeds from 20 km/h), from "
           f"scratch on {where} of each worker count, each in a new process"
           + (f"; medians of {args.rounds} rounds" if args.rounds > 1 else ""))
    rows = args.results["worker_counts"] = sweep_benchmark(args.workers, args.cases, args.end_time, args.rounds,
                                                           args.cluster)
    for line in study_lines(rows):
        _print(line)
    return 0


def _process_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--end-time", type=finite_float, default=0.3, help="simulated time, s (0.3)")
    parser.add_argument("--repeats", type=positive_int, default=3, help="timed processes per setting (3)")


def _process(args: argparse.Namespace) -> int:
    from hbexu.bench.process import process_benchmark, summary

    _print(f"whole 'hbexu simulate pedestrian-van --end-time {args.end_time:g}' processes, start to exit (imports, "
           f"settling or the stored stance, build, solve, post-processing, files); median of {args.repeats} per "
           "setting, the settings in turn, after one run that fills a fresh cache")
    results = args.results["settings"] = process_benchmark(args.repeats, args.end_time)
    for line in summary(results):
        _print(line)
    return 0


def _tree_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--pairs", type=non_negative_int, nargs="+", default=[0, 20], help="switched-on contact pairs on the "
                        "segments, not touching (0 20; the validation impact has about 18 switched on)")
    parser.add_argument("--steps", type=positive_int, default=3000, help="time steps of 1e-4 s per run (3000)")
    parser.add_argument("--repeats", type=positive_int, default=3, help="timed runs per case (3)")


def _tree(args: argparse.Namespace) -> int:
    from hbexu.bench.kinematic_tree import step_cost_us
    from hbexu.subject import make_subject

    subject = make_subject()
    _print(f"free fall of the standing body, velocity Verlet, {args.steps} steps of 1e-4 s; median of "
           f"{args.repeats} runs: hbexu's 15 bodies and 14 penalty joints (with the limit law) against one "
           f"kinematic tree of 40 joint coordinates (linear joint damping, no limit law)")
    for pairs in args.pairs:
        penalty = step_cost_us(subject, "penalty", pairs, args.steps, args.repeats)
        tree = step_cost_us(subject, "tree", pairs, args.steps, args.repeats)
        args.results[f"{pairs}_pairs"] = {"penalty_step_us": penalty, "tree_step_us": tree}
        _print(f"  {pairs} switched-on pairs: penalty joints {penalty:.1f} us a step, kinematic tree {tree:.1f} us "
               f"a step ({tree / penalty:.1f} x)")
    return 0


BENCHMARKS = {
    "model": Benchmark("free fall of the model: compiled against plain-Python joint-limit functions",
                       _timing_arguments, _model),
    "impact": Benchmark("the pedestrian-van validation impact: steps/s, real-time factor and where the time goes, "
                        "per solver path", _impact_arguments, _impact),
    "event": Benchmark("the whole pedestrian-vehicle event to rest (vehicle, flight, ground, slide): wall time "
                       "per simulated second and where the time goes", _event_arguments, _event),
    "kinematic-tree": Benchmark("minimal coordinates (one Exudyn kinematic tree) against the penalty joints: "
                                "the cost of a step, alone and with switched-on contact pairs", _tree_arguments, _tree),
    "study": Benchmark("parameter-study throughput (cases per minute) with 1 and 2 Dask workers",
                       _study_arguments, _study),
    "process": Benchmark("a whole simulate process, start to exit, with the cache filled, for a new subject and with "
                         "the cache off", _process_arguments, _process),
}


def machine() -> dict[str, Any]:
    """What a benchmark's numbers depend on besides the code: the processor, the cores this process may use, and
    the load when it finished (the machine may be shared)."""
    import os
    import platform

    from hbexu.study.executors import default_workers

    processor = platform.processor()
    try:  # Linux names the model only here (processors of one architecture round differently: README, Performance)
        with open("/proc/cpuinfo") as info:
            processor = next((line.split(":", 1)[1].strip() for line in info if line.startswith("model name")),
                             processor)
    except OSError:
        pass
    return {"platform": platform.platform(), "processor": processor or platform.machine(),
            "cpus": os.cpu_count(), "usable_cpus": default_workers(), "load_average_1_5_15_min": list(os.getloadavg())}


def machine_line(record: dict[str, Any]) -> str:
    """The last line of every benchmark: the processor, the usable cores and the load average when it finished, by
    which to read its figures on a shared machine."""
    one, five, fifteen = record["load_average_1_5_15_min"]
    return (f"  machine: {record['processor']}, {record['usable_cpus']} of {record['cpus']} cores usable; load average "
            f"{one:.2f} / {five:.2f} / {fifteen:.2f} over 1 / 5 / 15 min when it finished (this benchmark's own "
            "processes count in it; on a shared machine compare runs made in turn)")


def json_ready(value: Any) -> Any:
    """``value`` as strict JSON takes it: numpy numbers and arrays as numbers and lists, tuples as lists, and a
    number that is not finite (a rate of a run too short to time) as null."""
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: json_ready(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(item) for item in value]
    return value


def _with_record(benchmark: Benchmark) -> Callable[[argparse.Namespace], int]:
    """The benchmark's run, then, with ``--json FILE``, its numbers written there (atomically) with the options,
    the library versions and the machine; the file's folder is checked before the benchmark starts."""

    def run(args: argparse.Namespace) -> int:
        import json
        import time

        from hbexu.files import atomic_write_bytes, output_file
        from hbexu.results import library_versions

        target = None if args.json is None else output_file(args.json, "benchmark record")
        args.results = {}
        code = benchmark.run(args)
        where = machine()
        _print(machine_line(where))
        if target is not None:
            options = {key: value for key, value in vars(args).items() if key not in ("run", "results", "json")}
            document = {"benchmark": args.case, "options": options, "results": args.results,
                        "versions": library_versions(), "machine": where,
                        "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
            atomic_write_bytes(target, (json.dumps(json_ready(document), indent=2, allow_nan=False) + "\n").encode())
            _print(f"wrote {target}")
        return code

    return run


def add_bench_command(commands: Any) -> None:
    """Add ``hbexu bench`` with one subcommand per entry of :data:`BENCHMARKS`."""
    bench = commands.add_parser("bench", help="benchmarks (wall time, steps per second, where the time goes)",
                                description="Time a simulation or a study and print wall time, steps per second, "
                                            "how many times real time it runs (simulated time / wall time) and "
                                            "where the time goes; writes no file but the --json record.")
    cases = bench.add_subparsers(dest="case", required=True, metavar="CASE")
    for name, benchmark in BENCHMARKS.items():
        parser = cases.add_parser(name, help=benchmark.help, description=benchmark.help[0].upper() + benchmark.help[1:]
                                  + "; writes no file but the --json record.")
        benchmark.add_arguments(parser)
        parser.add_argument("--json", metavar="FILE", help="also write every number of the benchmark to FILE (JSON: "
                            "the options, the results, the library versions and the machine)")
        parser.set_defaults(run=_with_record(benchmark))
