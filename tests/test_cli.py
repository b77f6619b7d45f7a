"""The command line: model tables and JSON, version, bad input, ``python -m hbexu``, benchmarks."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from hbexu import __version__
from hbexu.cli import main


def test_model_json_has_the_documented_fields(capsys):
    assert main(["model", "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert document["subject"]["mass_kg"] == pytest.approx(77.0)
    assert document["subject"]["stature_m"] == pytest.approx(1.79, abs=1e-9)
    assert len(document["segments"]) == 15 and len(document["joints"]) == 14
    for segment in document["segments"]:
        inertia = np.array(segment["inertia_kg_m2"])
        assert inertia.shape == (3, 3) and segment["mass_kg"] > 0 and segment["name"]
    kinds = {j["name"]: j["type"] for j in document["joints"]}
    assert kinds["left_knee"] == "revolute" and kinds["right_hip"] == "spherical"
    knee = next(j for j in document["joints"] if j["name"] == "right_knee")
    assert knee["parent"] == "right_upper_leg" and knee["child"] == "right_lower_leg"
    assert knee["range_deg"] == {"y": [pytest.approx(-5.0), pytest.approx(135.0)]}


def test_model_text_and_another_subject(capsys):
    assert main(["model", "--stature", "1.62", "--mass", "58"]) == 0
    text = capsys.readouterr().out
    assert "mass 58.00 kg, stature 1.6200 m" in text and "right_knee" in text and "revolute" in text


def test_bad_input_is_a_clear_error_and_exit_code_2(capsys):
    assert main(["model", "--mass", "-3"]) == 2
    assert "mass must be in [30.0, 250.0] kg, got -3.0" in capsys.readouterr().err


def test_version_and_python_dash_m():
    completed = subprocess.run([sys.executable, "-m", "hbexu", "--version"], capture_output=True, text=True,
                               check=True)
    assert completed.stdout.strip() == f"hbexu {__version__}"


def test_benchmark_prints_wall_time_and_steps_per_second(capsys):
    assert main(["bench", "model", "--end-time", "0.02", "--repeats", "1"]) == 0
    out = capsys.readouterr().out
    assert out.count("steps/s") == 2 and "symbolic" in out and "python" in out
    # the last line says on what and under which load the figures were measured
    last = out.strip().splitlines()[-1]
    assert last.startswith("  machine: ") and "cores usable; load average " in last and "/ 15 min" in last


def test_a_benchmark_record_holds_the_printed_numbers_with_options_versions_and_machine(capsys, tmp_path):
    import json

    record = tmp_path / "bench" / "impact.json"
    assert main(["bench", "impact", "--end-time", "0.02", "--repeats", "1", "--solver", "velocity_verlet",
                 "--json", str(record)]) == 0
    out = capsys.readouterr().out
    document = json.loads(record.read_text())
    assert document["benchmark"] == "impact" and document["options"]["solver"] == ["velocity_verlet"]
    median = document["results"]["velocity_verlet"]["median"]
    assert f"solve {median['solve_s']:.3f} s" in out and median["steps_nominal"] == 200
    assert document["versions"]["exudyn"] and document["machine"]["usable_cpus"] >= 1
    assert [p.name for p in record.parent.iterdir()] == ["impact.json"]  # written atomically: no temporary left


def test_a_benchmark_record_is_strict_json():
    import numpy as np

    from hbexu.bench.command import json_ready

    assert json_ready({"rate": float("inf"), "median": np.float64(2.5), "runs": (1, np.array([1.0, np.nan])),
                       "name": "impact", "ok": True}) == \
        {"rate": None, "median": 2.5, "runs": [1, [1.0, None]], "name": "impact", "ok": True}


def test_a_benchmark_record_in_a_folder_is_refused_before_the_benchmark_runs(capsys, tmp_path):
    assert main(["bench", "model", "--json", str(tmp_path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "benchmark record" in captured.err and "is a folder" in captured.err


IMPACT_BENCHMARK = ["bench", "impact", "--end-time", "0.02", "--repeats", "1", "--solver", "velocity_verlet", "rk44"]


def _prints_both_paths(out: str, module: str, parts: tuple[str, ...]) -> None:
    assert f"velocity_verlet (default) on {module}: solve" in out and f"rk44 (--solver rk44) on {module}: solve" in out
    assert out.count("steps/s equivalent") == 4 and out.count("x real time") == 2
    for part in parts + ("Python between the step chunks", "with the compiled gaps", "pair objects for",
                         "switched on on average"):
        assert out.count(part) == 2, part


def test_impact_benchmark_prints_each_solver_path_and_where_the_solve_goes(capsys):
    """Printed numbers only (speed belongs in benchmarks, not in timed tests): every path, its steps per second
    and real-time factor, and the solve's breakdown as far as the loaded Exudyn module times it."""
    from hbexu.exudyn_module import exudyn_keeps_timers, loaded_exudyn_module

    assert main(IMPACT_BENCHMARK) == 0
    module = loaded_exudyn_module()
    parts = ("forces", "contact states", "sensors", "integration", "mass matrix", "the rest") if exudyn_keeps_timers() \
        else (f"({module} keeps no timers: HBEXU_EXUDYN_MODULE=checked, or bench impact --exudyn-module checked, "
              "times its parts",)
    _prints_both_paths(capsys.readouterr().out, module, parts)


CHECKED_PARTS = ("forces (joints, switched-on pairs)", "contact states", "sensors", "integration", "mass matrix",
                 "the rest")


def test_impact_benchmark_on_the_checked_module_times_exudyn_s_parts():
    environment = dict(os.environ, HBEXU_EXUDYN_MODULE="checked")
    completed = subprocess.run([sys.executable, "-m", "hbexu", *IMPACT_BENCHMARK], capture_output=True, text=True,
                               env=environment, timeout=600)
    assert completed.returncode == 0, completed.stderr
    _prints_both_paths(completed.stdout, "exudynCPP", CHECKED_PARTS)


def test_impact_benchmark_times_the_other_exudyn_module_in_a_new_process(capsys, tmp_path):
    """``--exudyn-module fast checked``: this process's module here, the other one in a new process, printed and
    recorded after it (each with what its module times)."""
    from hbexu.exudyn_module import loaded_exudyn_module

    if loaded_exudyn_module() != "exudynCPPfast":
        pytest.skip("this process runs on exudynCPP (no AVX2): there is no other module to start")
    record = tmp_path / "impact.json"
    assert main(["bench", "impact", "--end-time", "0.02", "--repeats", "1", "--solver", "velocity_verlet",
                 "--exudyn-module", "fast", "checked", "--json", str(record)]) == 0
    out = capsys.readouterr().out
    fast, checked = out.split("  velocity_verlet (default) on exudynCPP: ")
    assert "velocity_verlet (default) on exudynCPPfast: solve" in fast and "keeps no timers" in fast
    assert all(part in checked for part in CHECKED_PARTS) and "keeps no timers" not in checked
    assert out.count("  machine: ") == 1 and out.count("pedestrian-van validation case") == 1
    written = json.loads(record.read_text())
    assert written["results"]["velocity_verlet"]["exudyn_module"] == "exudynCPPfast"
    other = written["results"]["other_exudyn_modules"]["exudynCPP"]["velocity_verlet"]
    assert other["exudyn_module"] == "exudynCPP" and set(other["median"]["exudyn_timers_s"]) >= {"ODE2RHS"}


def test_event_benchmark_prints_the_wall_time_per_simulated_second(capsys):
    assert main(["bench", "event", "--vehicle", "mpv"]) == 0
    out = capsys.readouterr().out
    assert "the whole event to rest: mpv at 28 km/h braking at 7 m/s^2" in out
    assert "s simulated (to rest) in" in out and "s per simulated second" in out and "where the solve goes" in out


def test_process_benchmark_prints_each_cache_setting(capsys):
    """Three settings of whole simulate processes, each with its median (the processes run for real)."""
    assert main(["bench", "process", "--end-time", "0.02", "--repeats", "1"]) == 0
    out = capsys.readouterr().out
    for setting in ("stance and fits on disk: ", "a new subject (fits on disk): ", "cache off: "):
        assert out.count(setting) == 1, setting
    assert out.count(" s (min ") == 3


def test_a_closed_pipe_ends_quietly():
    # hbexu model --json | head -c 1: the reader goes away before the output is written
    process = subprocess.Popen([sys.executable, "-m", "hbexu", "model", "--json"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE)
    process.stdout.read(1)
    process.stdout.close()
    _, err = process.communicate(timeout=60)
    assert b"Traceback" not in err and b"BrokenPipeError" not in err, err.decode()
    assert process.returncode in (0, 141)


@pytest.mark.parametrize("speed, shown", [(28.0, True), (40.0, False)])
def test_the_experiment_is_quoted_only_for_the_validation_case(tmp_path, capsys, speed, shown):
    assert main(["simulate", "pedestrian-van", "--speed-kmh", str(speed), "--end-time", "0.02", "--quiet",
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr()
    assert ("experiment 638.12 g" in out.out) == shown
    assert "x real time" in out.out and "results.json, channels.npz, channels.csv, poses.npz" in out.out
    assert out.err == ""  # --quiet (and no terminal): no progress output


def test_every_written_file_is_named_in_the_help():
    from hbexu.cli import parser

    commands = parser()._subparsers._group_actions[0].choices
    assert all(name in commands["simulate"].format_help() for name in ("results.json", "channels.npz", "poses.npz"))
    assert "comparison.json" in commands["compare"].format_help()
    assert "report.html" in commands["report"].format_help() and "report.pdf" in commands["report"].format_help()
    assert "FILE.toml" in commands["calibrate"].format_help()
    assert all(name in commands["render"].format_help() for name in ("render_info.json", "motion.gif", "key_frames.json"))
    assert all(name in commands["sweep"].format_help() for name in ("results.csv", "study.json", "report.md"))
