"""The study table's Parquet file: its columns built from Arrow buffers equal what pyarrow's own conversion infers,
without the pandas import that conversion makes (0.22-0.29 s of a study's process, beside its workers)."""

from __future__ import annotations

import subprocess
import sys

import pytest

pa = pytest.importorskip("pyarrow")

COLUMNS = {
    "floats with gaps": [1.5, None, -0.0, 2e-310, 3.0],
    "ints with gaps": [3, None, -7, 2**62],
    "ints and floats": [1, 2.5, None],
    "bools": [True, None, False, True, True, True, True, True, False],
    "text": ["a3f9", None, "", "ärger €", "solver stopped at t = 0.1 s"],
    "all missing": [None, None],
    "empty": [],
    "one float": [0.25],
    "a long run of floats": [float(i) for i in range(1000)],
}


@pytest.mark.parametrize("name", COLUMNS)
def test_a_column_from_buffers_equals_pyarrows_own_conversion(name):
    from hbexu.study.table import arrow_array

    values = COLUMNS[name]
    built, inferred = arrow_array(values), pa.array(values)
    assert built.type == inferred.type and built.equals(inferred), (built, inferred)
    assert built.to_pylist() == values


def test_a_mixture_pyarrow_refuses_is_still_refused():
    from hbexu.study.table import arrow_array

    with pytest.raises((pa.ArrowInvalid, pa.ArrowTypeError)):
        arrow_array(["a", 1.0])
    with pytest.raises(OverflowError):
        arrow_array([2**70])


def test_writing_the_table_imports_no_pandas(tmp_path):
    """In a new process (this one may have pandas already): the table of a study with missing values, text and
    numbers written without importing pandas, and read back equal to a table of pyarrow's own conversion."""
    script = f"""
import sys
from pathlib import Path
from hbexu.study_record import StudyTable
from hbexu.study.table import prepare_parquet, write_table
prepare_parquet()
table = StudyTable(("case_id", "status", "speed_kmh", "hic15", "error"),
                   (("c1", "completed", 28.0, 2069.5, None), ("c2", "failed", 40.0, None, "solver stopped")))
write_table(table, Path({str(tmp_path)!r}))
assert "pandas" not in sys.modules, "pandas was imported"
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    expected = {"case_id": ["c1", "c2"], "status": ["completed", "failed"], "speed_kmh": [28.0, 40.0],
                "hic15": [2069.5, None], "error": [None, "solver stopped"]}
    import pyarrow.parquet as pq  # reading a Parquet file imports pandas (for its metadata): here, not in the child

    assert pq.read_table(tmp_path / "results.parquet").equals(pa.table({k: pa.array(v) for k, v in expected.items()}))
