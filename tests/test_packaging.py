"""The package builds as an sdist and a wheel (``python -m build``: the wheel is built from the sdist, so the
sdist is complete too) and installs into a clean virtual environment with its data, meshes and templates:
the installed command line runs the model, a short impact and its report from an unrelated folder.

The slowest test of the suite (about a minute): it builds in isolation and installs the dependencies into
the new environment from the package index.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: package data a working installation needs (paths inside the wheel)
PACKAGE_DATA = ("hbexu/py.typed", "hbexu/data/PROVENANCE.md", "hbexu/data/gebod_50th_male_segments.csv",
                "hbexu/data/validation_pedestrian_van.toml", "hbexu/data/meshes/head.obj",
                "hbexu/report/templates/report.html", "hbexu/report/templates/blocks.html",
                "hbexu/report/templates/report.css")
#: what a clone does not have: the environment, outputs, build leftovers (at the top) and caches (anywhere)
TOP_LEVEL_IGNORED = {".venv", "out", ".git", "build", "dist"}
CACHES = shutil.ignore_patterns("__pycache__", "*.egg-info", ".pytest_cache", "*.so")


def source_ignored(folder, names):
    return set(CACHES(folder, names)) | (TOP_LEVEL_IGNORED & set(names) if Path(folder) == ROOT else set())


def run(command, cwd, timeout=600):
    completed = subprocess.run([str(c) for c in command], cwd=cwd, capture_output=True, text=True, timeout=timeout)
    assert completed.returncode == 0, f"{command} failed:\n{completed.stdout[-3000:]}\n{completed.stderr[-3000:]}"
    return completed.stdout


def test_wheel_and_sdist_build_and_install_into_a_clean_environment(tmp_path):
    source = tmp_path / "source"
    shutil.copytree(ROOT, source, ignore=source_ignored)  # the tree as cloned, without build leftovers
    run([sys.executable, "-m", "build", "--outdir", tmp_path / "dist", source], tmp_path)
    (wheel,) = (tmp_path / "dist").glob("hbexu-*.whl")  # for this platform: the gap kernel is compiled
    (sdist,) = (tmp_path / "dist").glob("hbexu-*.tar.gz")
    assert sdist.stat().st_size > 100_000
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
    missing = [name for name in PACKAGE_DATA if name not in names]
    assert not missing, f"the wheel lacks {missing}"
    assert sum(name.startswith("hbexu/data/meshes/") and name.endswith(".obj") for name in names) == 15
    assert any(name.startswith("hbexu/contact/_gapkernel") for name in names), "the wheel lacks the gap kernel"

    venv = tmp_path / "venv"
    run([sys.executable, "-m", "venv", venv], tmp_path)
    run([venv / "bin" / "python", "-m", "pip", "install", "--quiet", wheel], tmp_path, timeout=900)

    elsewhere = tmp_path / "elsewhere"  # nothing of the repository here: data come from the installation
    elsewhere.mkdir()
    where = run([venv / "bin" / "python", "-c", "import hbexu; print(hbexu.__file__)"], elsewhere)
    assert str(venv) in where
    assert run([venv / "bin" / "python", "-c", "import hbexu.contact.pairs as p; print(p.GAP_KERNEL)"],
               elsewhere).strip() == "compiled"
    assert '"segments"' in run([venv / "bin" / "hbexu", "model", "--json"], elsewhere)
    run([venv / "bin" / "hbexu", "simulate", "pedestrian-van", "--end-time", "0.09", "--quiet", "--out", "run"],
        elsewhere)
    printed = run([venv / "bin" / "hbexu", "report", "run"], elsewhere)
    assert "report.pdf" in printed
    assert (elsewhere / "run" / "report.pdf").read_bytes().startswith(b"%PDF-")
    assert "data:image/gif;base64," in (elsewhere / "run" / "report.html").read_text(encoding="utf-8")
