"""The example scripts run once each with their quick option, through their main(argv)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


def _main(name):
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.main


@pytest.mark.parametrize("name, outputs", [
    ("speed_study", ["speed_study.csv", "speed_study.png"]),
    ("joint_limits", ["joint_limits.png"]),
])
def test_script_writes_its_outputs(name, outputs, tmp_path):
    assert _main(name)(["--quick", "--out", str(tmp_path)]) == 0
    for output in outputs:
        path = tmp_path / output
        if path.suffix == ".csv":
            assert len(path.read_text().splitlines()) == 3  # header and the two quick speeds
        else:
            assert path.stat().st_size > 10_000


def test_compare_script_rates_a_simulation_against_its_own_export(capsys):
    assert _main("compare_with_test")(["--quick"]) == 0
    assert "R = 1.000 (excellent)" in capsys.readouterr().out


def test_memory_benchmark_prints_the_memory_per_case(capsys):
    assert _main("bench_memory")(["--quick"]) == 0
    out = capsys.readouterr().out
    assert "resident memory after each case" in out and "MiB per case" in out


def test_sizes_script_prints_a_completed_row(capsys):
    assert _main("sizes")(["--quick"]) == 0
    rows = capsys.readouterr().out.splitlines()
    assert len(rows) == 3 and rows[2].startswith("| 1.52 m, 50 kg | standing | left | ") and "FAILED" not in rows[2]


def test_event_table_prints_a_row_to_rest(capsys):
    assert _main("event_table")(["--quick"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("| vehicle | km/h | trajectory") and lines[2].startswith("| family_car | 28 | wrap |")
