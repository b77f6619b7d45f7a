"""Every command that writes, on a full and on a read-only file system (small tmpfs mounts; root only):
one line, exit code 2, before any computation; a disk that fills during a write leaves a visibly
incomplete result, never new channels under an old results.json."""

from __future__ import annotations

import shutil
import subprocess
import time
from pathlib import Path

import pytest

from disk import fill, tmpfs
from hbexu.cli import main
from hbexu.errors import IncompleteResultError
from hbexu.results import read_results


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    """A finished short run, its ISO-MME export and a study file."""
    root = tmp_path_factory.mktemp("disk")
    assert main(["simulate", "pedestrian-van", "--end-time", "0.1", "--quiet", "--out", str(root / "run")]) == 0
    assert main(["export-mme", str(root / "run"), "--out", str(root / "test")]) == 0
    (root / "speeds.toml").write_text("[scenario]\nname = 'pedestrian-van'\n[vary]\nspeed_kmh = [20, 28]\n")
    return root


def commands(done: Path, out: Path) -> dict[str, list[str]]:
    """Every command that writes, with its output in ``out`` (``out/run`` holds a copy of the result)."""
    return {
        "simulate": ["simulate", "pedestrian-van", "--out", str(out / "new")],
        "calibrate": ["calibrate", "pedestrian-van", "--out", str(out / "calibration.toml")],
        "report": ["report", str(done / "run"), "--out", str(out / "report")],
        "render": ["render", "--out", str(out / "images")],
        "render --motion": ["render", "--motion", str(done / "run"), "--out", str(out / "frames")],
        "export-mme": ["export-mme", str(done / "run"), "--out", str(out / "mme")],
        "compare": ["compare", str(out / "run"), "--test", str(done / "test")],
        "sweep": ["sweep", str(done / "speeds.toml"), "--out", str(out / "study")],
    }


def check_all(done: Path, out: Path, capsys, problem: str) -> None:
    for name, argv in commands(done, out).items():
        started = time.perf_counter()
        assert main(argv) == 2, name
        elapsed = time.perf_counter() - started
        lines = capsys.readouterr().err.splitlines()
        assert len(lines) == 1 and lines[0].startswith("hbexu: error: ") and problem in lines[0], (name, lines)
        assert elapsed < 10.0, f"{name} failed only after {elapsed:.1f} s"


def test_every_command_refuses_a_full_disk_before_computing(done, tmp_path, capsys):
    with tmpfs(tmp_path / "full", "2m") as out:
        shutil.copytree(done / "run", out / "run", ignore=shutil.ignore_patterns("channels.csv"))
        fill(out)
        check_all(done, out, capsys, "No space left on device")


def test_every_command_refuses_a_read_only_folder_before_computing(done, tmp_path, capsys):
    with tmpfs(tmp_path / "ro", "4m") as out:
        shutil.copytree(done / "run", out / "run")
        subprocess.run(["mount", "-o", "remount,ro", str(out)], check=True)
        check_all(done, out, capsys, "Read-only file system")


def test_a_disk_that_fills_during_the_write_leaves_no_mixture(done, tmp_path, capsys):
    """The old result fits; the new one does not: readers then refuse the folder, they never see the old
    results.json with new channels."""
    with tmpfs(tmp_path / "small", "4m") as out:  # the 0.1 s result is 3.2 MB
        shutil.copytree(done / "run", out / "run")
        assert read_results(out / "run")[0]["status"] == "completed"
        code = main(["simulate", "pedestrian-van", "--end-time", "0.1", "--speed-kmh", "36", "--quiet",
                     "--out", str(out / "run")])
        lines = capsys.readouterr().err.splitlines()
        assert code == 2 and len(lines) == 1 and "No space left on device" in lines[0], lines
        with pytest.raises(IncompleteResultError, match="interrupted|holds no results.json"):
            read_results(out / "run")
        assert main(["report", str(out / "run")]) == 2
        assert "incomplete result" in capsys.readouterr().err
