"""Bad command lines, table-driven: each ends with one line on standard error naming the problem, and its
exit code (2 for a problem the user can fix); internal errors with a log file and exit code 1."""

from __future__ import annotations

import shutil
import time

import pytest

from broken_model import energy_pumping_joints
from hbexu.cli import main, run_command
from hbexu.results import read_results, write_results
from hbexu.scenarios.pedestrian_van import ImpactConfig

# the short results every bad invocation below is tried against (real runs, shared by the module)
RUNS = {
    "done": ["--end-time", "0.1"],              # the head impact happens at 0.084 s
    "nohead": ["--end-time", "0.05"],           # the van has struck, the head not yet
    "failed": ["--end-time", "0.1"],            # with joints that create energy: stopped by the energy guard
}


def diverged_copy(failed, out):
    """The failed result with the poses a diverged run leaves: a segment kilometres away."""
    import numpy as np

    document, channels = read_results(failed, allow_failed=True)
    poses = dict(np.load(failed / "poses.npz"))
    key = next(k for k in poses if k.endswith("_position_m"))
    poses[key] = poses[key] * 1e4
    document = {k: v for k, v in document.items() if k != "files"}
    write_results(out, {**document, "error": "diverged at t = 0.05 s"}, channels, poses)
    return out


@pytest.fixture(scope="module")
def place(tmp_path_factory):
    """Result folders, a test exported from one, and hostile files, by name."""
    root = tmp_path_factory.mktemp("cli-faults")
    paths = {"root": root}
    for name, options in RUNS.items():
        command = ["simulate", "pedestrian-van", *options, "--quiet", "--out", str(root / name)]
        if name == "failed":
            with energy_pumping_joints(ImpactConfig()):
                assert main(command) == 3
        else:
            assert main(command) == 0
        paths[name] = root / name
    paths["diverged"] = diverged_copy(root / "failed", root / "diverged")
    assert main(["export-mme", str(root / "done"), "--out", str(root / "test")]) == 0
    paths["test"] = root / "test"
    doubled = root / "doubled"
    shutil.copytree(root / "test", doubled)
    mme = next(doubled.glob("*.mme"))
    shutil.copyfile(mme, doubled / "SECOND.mme")
    paths["doubled"] = doubled
    twice = root / "twice"
    shutil.copytree(root / "test", twice)
    chn = next((twice / "Channel").glob("*.chn"))
    lines = chn.read_text(encoding="latin-1").splitlines()
    chn.write_text("\n".join(lines + [lines[2]]) + "\n", encoding="latin-1")  # channel 001 listed again
    paths["twice"] = twice
    for name, content in {"file": b"x", "binary.toml": b"\x00\xff\xfe\x01", "latin1.toml": "# né\n".encode("latin-1"),
                          "table.toml": b"van = 5\n", "typed.toml": b"[solver]\nend_time_s = 'long'\n",
                          "one_column.csv": b"0.0\n0.1\n", "tall.toml":
                              b"[scenario]\nname = 'pedestrian-van'\n[vary]\nstature_m = [1.8, 5.0]\n",
                          "huge.toml": b"[scenario]\nname = 'pedestrian-van'\n[vary]\n" + b"speed_kmh = [" +
                              ", ".join(str(20 + i / 100) for i in range(100)).encode() + b"]\n" +
                              b"deceleration_m_s2 = [" + ", ".join(str(i / 100) for i in range(100)).encode() +
                              b"]\ninitial_gap_m = [" + ", ".join(str(i / 1000) for i in range(100)).encode() + b"]\n",
                          "vary.toml": b"vary = 5\n[scenario]\nname = 'pedestrian-van'\n",
                          "speeds.toml": b"[scenario]\nname = 'pedestrian-van'\n[vary]\nspeed_kmh = [20, 28]\n"}.items():
        (root / name).write_bytes(content)
        paths[name] = root / name
    corrupt = root / "corrupt"
    shutil.copytree(root / "done", corrupt)
    (corrupt / "results.json").write_text('{"status": "completed",')
    paths["corrupt"] = corrupt
    mixed = root / "mixed"
    shutil.copytree(root / "done", mixed)
    shutil.copyfile(root / "nohead" / "channels.npz", mixed / "channels.npz")
    shutil.copyfile(root / "nohead" / "poses.npz", mixed / "poses.npz")
    paths["mixed"] = mixed
    return paths


#: (command line with {name} for the paths above, exit code, what the one line must say)
BAD = [
    ("simulate pedestrian-van --out {file}", 2, "--out '.*file' exists and is not a folder"),
    ("simulate pedestrian-van --out {file}/sub", 2, "cannot be created: Not a directory"),
    ("simulate pedestrian-van --out=", 2, "--out must name a folder or file, got ''"),
    ("simulate pedestrian-van --config {root} --out {root}/x", 2, "configuration file .* is a folder, not a file"),
    ("simulate pedestrian-van --config {root}/none.toml --out {root}/x", 2, "does not exist"),
    ("simulate pedestrian-van --config {binary.toml} --out {root}/x", 2, "is not UTF-8 text"),
    ("simulate pedestrian-van --config {latin1.toml} --out {root}/x", 2, "is not UTF-8 text"),
    ("simulate pedestrian-van --config {table.toml} --out {root}/x", 2, r"van must be a table .*got van = 5"),
    ("simulate pedestrian-van --config {typed.toml} --out {root}/x", 2, "solver.end_time_s must be a float"),
    ("simulate pedestrian-van --end-time 0.002 --out {root}/x", 2, r"end_time_s must be >= 0.0032 s"),
    ("simulate pedestrian-van --end-time nan --out {root}/x", 2, "--end-time: must be a finite number"),
    ("simulate pedestrian-van --solver euler --out {root}/x", 2, "invalid choice: 'euler'"),
    ("bench model --repeats 0", 2, "--repeats: must be an integer >= 1, got 0"),
    ("bench study --workers 1 99 --cases 2", 2, "--workers 99 is more than the limit of"),
    ("bench study --rounds 0", 2, "--rounds: must be an integer >= 1, got 0"),
    ("calibrate pedestrian-van --max-evaluations 0 --out {root}/c.toml", 2, "--max-evaluations: must be an integer"),
    ("calibrate pedestrian-van --out {root}", 2, "--out .* is a folder; give a file name"),
    ("report {nohead}", 2, "the head strikes nothing within the simulated 0.05 s"),
    ("report {failed}", 2, r"the run did not complete \(physically broken run: the body gained"),
    ("report {corrupt}", 2, "results.json .* is not valid JSON"),
    ("report {mixed}", 2, "channels.npz does not match the checksum"),
    ("report {root}/none", 2, "result folder .* does not exist"),
    ("report {done} --out {file}", 2, "--out .* exists and is not a folder"),
    ("render --motion {mixed} --out {root}/r", 2, "poses.npz does not match the checksum"),
    ("render --motion {failed} --out {root}/r", 2, "did not complete .* --allow-failed"),
    ("render --motion {diverged} --allow-failed --out {root}/r", 2, "not the pose of a body"),
    ("render --width 10 --out {root}/r", 2, r"image width must be an integer in \[16, 4096\]"),
    ("render --at 0.1 --out {root}/r", 2, "render --at needs --motion"),
    ("export-mme {failed} --out {root}/m", 2, "did not complete"),
    ("export-mme {done} --out=", 2, "ISO-MME output must name a folder or file"),
    ("export-mme {done} --out {test}", 2, "exists; pass --overwrite"),
    ("compare {done} --test {root}/none.zip", 2, "test .*none.zip does not exist"),
    ("compare {done} --test {doubled}", 2, "expected exactly one .mme file"),
    ("compare {done} --test {twice}", 2, "lists channel 001 .* more than once"),
    ("compare {done} --test {test} --channel D0HEAD0000VHACXX", 2, "no channel 'D0HEAD0000VHACXX'"),
    ("compare {done} --test {test} --channel HEAD", 2, "a channel code has 16 characters"),
    ("compare {done} --test {one_column.csv}", 2, "expected two columns"),
    ("compare {done} --test {test} --max-samples 100", 2, "beyond the limit max_samples = 100 .* --max-samples"),
    ("compare {failed} --test {test}", 2, "did not complete"),
    ("uncertainty pedestrian-van --samples 0 --out {root}/u", 2, "--samples: must be an integer >= 1, got 0"),
    ("uncertainty pedestrian-van --samples 2 --seed -1 --out {root}/u", 2, "--seed: must be an integer >= 0, got -1"),
    ("uncertainty pedestrian-van --samples 2 --parameters {table.toml} --out {root}/u", 2,
     r"expected \[\[parameter\]\] tables only"),
    ("report {done} --uncertainty {root}", 2, "uncertainty.json does not exist"),
    ("sweep {tall.toml} --out {root}/s --list", 2, r"stature_m must be in \[1, 2.3\] m, got 5.0"),
    ("sweep {huge.toml} --out {root}/s --list", 2, "1000000 cases, more than the limit of 10000; .*--max-cases"),
    ("sweep {vary.toml} --out {root}/s --list", 2, "vary must be a table"),
    ("sweep {binary.toml} --out {root}/s", 2, "study file .* is not UTF-8 text"),
    ("sweep {speeds.toml} --out {root}/s --workers 1000", 2, "more than the limit of .* --max-workers 1000"),
    ("sweep {speeds.toml} --out {file}", 2, "--out .* exists and is not a folder"),
    ("sweep {speeds.toml} --out {root}/s --scheduler tcp://127.0.0.1:9", 2, "cannot reach the Dask scheduler"),
    ("sweep {speeds.toml} --out {root}/s --scheduler nowhere", 2, "cannot reach the Dask scheduler|not an address"),
    ("model --mass -3", 2, r"mass must be in \[30.0, 250.0\] kg, got -3.0"),
    ("simulation", 2, "invalid choice: 'simulation'"),
]


@pytest.mark.parametrize("line, code, message", BAD, ids=[b[0].split(" {")[0][:40] + f" [{i}]" for i, b in enumerate(BAD)])
def test_a_bad_invocation_is_one_line_and_its_exit_code(place, capsys, line, code, message):
    import re

    argv = [part.format(**{k.replace(".", "_"): v for k, v in place.items()})
            for part in line.replace(".toml}", "_toml}").replace(".csv}", "_csv}").split(" ")]
    started = time.perf_counter()
    assert main(argv) == code
    elapsed = time.perf_counter() - started
    captured = capsys.readouterr()
    lines = [text for text in captured.err.splitlines() if text.strip()]
    assert len(lines) == 1, captured.err
    assert re.search(message, lines[0]), lines[0]
    assert lines[0].startswith("hbexu"), lines[0]
    assert "Traceback" not in captured.err + captured.out
    assert elapsed < 10.0, f"{line}: took {elapsed:.1f} s to fail"  # before any computation


def test_allowed_failed_results_are_marked_as_failed(place, capsys, tmp_path):
    import json

    from hbexu.analysis import read_isomme

    failed = tmp_path / "failed"
    shutil.copytree(place["failed"], failed)
    assert main(["export-mme", str(failed), "--allow-failed", "--out", str(tmp_path / "m")]) == 0
    info = read_isomme(tmp_path / "m")
    assert info.info("Title").startswith("FAILED RUN: ") and info.info("Comments").startswith("FAILED RUN (physically broken run")
    assert main(["compare", str(failed), "--test", str(place["test"]), "--allow-failed"]) == 0
    assert json.loads((failed / "comparison.json").read_text())["result_status"] == "failed"
    assert main(["compare", str(place["done"]), "--test", str(place["test"])]) == 0
    assert json.loads((place["done"] / "comparison.json").read_text())["result_status"] == "completed"


def test_an_internal_error_is_one_line_with_a_log_of_its_traceback(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("HBEXU_LOG_DIR", str(tmp_path / "logs"))

    def broken() -> int:
        return {}["missing"]

    assert run_command(broken, ["simulate", "pedestrian-van"]) == 1
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("hbexu: internal error: KeyError: 'missing'; the traceback is in ")
    log = tmp_path / "logs" / line.rsplit(" ", 1)[1].rsplit("/", 1)[1]
    text = log.read_text()
    assert "Traceback (most recent call last)" in text and "broken" in text and "hbexu simulate pedestrian-van" in text


def test_interruption_and_solver_failure_have_their_own_exit_codes(capsys):
    from hbexu.errors import SolverFailure

    def interrupted() -> int:
        raise KeyboardInterrupt

    def failing() -> int:
        raise SolverFailure("solver stopped at t = 0.01 s", 0.01)

    assert run_command(interrupted, []) == 130
    assert run_command(failing, []) == 3
    assert capsys.readouterr().err.splitlines() == ["hbexu: interrupted",
                                                     "hbexu: simulation failed: solver stopped at t = 0.01 s"]
