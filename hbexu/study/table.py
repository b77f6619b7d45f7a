"""The study table: one row per case with its varied values and its criteria, rebuilt from the case files.

Columns: ``case_id``, ``status``, the varied parameters (named as in the study file, in the configuration's
units), then every numeric value of the cases' ``results.json`` under the same name (criteria such as
``head_acceleration_peak_cfc1000_g``, ``hic15``, ``hic15_t1_s``, timing such as ``wall_time_s``), then
``failure_kind`` and ``error``. A value a case does not have (a failed case's criteria) is empty.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hbexu.results import atomic_write_bytes
from hbexu.study.definition import Study
from hbexu.study.store import read_case
from hbexu.study_record import CASE_KEYS, StudyTable, table_csv


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def study_table(study: Study, out_dir: str | Path) -> StudyTable:
    """The table of ``study`` from ``out_dir/cases``; a case without results has status ``"missing"``."""
    names = [p.name for p in study.parameters]
    documents = [read_case(out_dir, case) or {"status": "missing"} for case in study.cases]
    criteria: dict[str, None] = {}
    for document in documents:
        criteria.update({key: None for key, value in document.items()
                         if (_is_number(value) or value is None) and key not in CASE_KEYS and key not in names})
    columns = ("case_id", "status", *names, *criteria, "failure_kind", "error")
    rows = []
    for case, document in zip(study.cases, documents):
        values = dict(case.values)
        rows.append((case.case_id, document["status"], *(values[n] for n in names),
                     *(document.get(key) if _is_number(document.get(key)) else None for key in criteria),
                     document.get("failure_kind"), document.get("error")))
    return StudyTable(columns, tuple(rows))


def prepare_parquet() -> None:
    """Import pyarrow ahead of :func:`write_table` (the study runner calls this in a thread while the cases run);
    nothing without pyarrow."""
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return


def arrow_array(values: list[Any]) -> Any:
    """A table column as the Arrow array that ``pyarrow.array`` infers for it (null, bool, int64, float64 for ints
    and floats together, or string, with None as missing), built from its buffers: pyarrow's own conversion
    imports pandas when it is installed (0.22-0.29 s of CPU time in a study's process, beside the workers), its
    buffers do not. Any other mixture of values goes to ``pyarrow.array``."""
    import numpy as np
    import pyarrow as pa

    count = len(values)
    valid = np.array([value is not None for value in values], dtype=bool)
    kinds = {type(value) for value in values if value is not None}
    bitmap = None if valid.all() else pa.py_buffer(np.packbits(valid, bitorder="little"))
    if not kinds:
        return pa.nulls(count)
    if kinds == {bool}:
        bits = np.packbits(np.array([bool(value) for value in values], dtype=bool), bitorder="little")
        return pa.Array.from_buffers(pa.bool_(), count, [bitmap, pa.py_buffer(bits)])
    if kinds <= {int, float}:
        kind = (np.int64, pa.int64()) if kinds == {int} else (np.float64, pa.float64())
        try:
            data = np.array([0 if value is None else value for value in values], dtype=kind[0])
        except OverflowError:  # an int beyond int64: pyarrow's own error
            return pa.array(values)
        return pa.Array.from_buffers(kind[1], count, [bitmap, pa.py_buffer(data)])
    if kinds == {str}:
        encoded = [b"" if value is None else value.encode() for value in values]
        offsets = np.concatenate([[0], np.cumsum([len(item) for item in encoded])])
        if offsets[-1] < 2**31:
            return pa.Array.from_buffers(pa.string(), count, [bitmap, pa.py_buffer(offsets.astype(np.int32)),
                                                             pa.py_buffer(b"".join(encoded))])
    return pa.array(values)


def write_table(table: StudyTable, out_dir: str | Path) -> list[Path]:
    """Write ``results.csv`` and, when pyarrow is importable, ``results.parquet``; returns the paths."""
    out = Path(out_dir)
    paths = [out / "results.csv"]
    atomic_write_bytes(paths[0], table_csv(table).encode())
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return paths
    arrow = pa.Table.from_arrays([arrow_array(list(table.column(name))) for name in table.columns],
                                 names=list(table.columns))
    buffer = pa.BufferOutputStream()
    pq.write_table(arrow, buffer)
    paths.append(out / "results.parquet")
    atomic_write_bytes(paths[1], buffer.getvalue().to_pybytes())
    return paths
