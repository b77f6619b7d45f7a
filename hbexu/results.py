"""Writing and reading simulation results: a result directory is complete or visibly incomplete, never mixed.

A result directory holds ``results.json`` (metrics, references, configuration, versions, and the manifest
``files``: size and SHA-256 of every data file), ``channels.npz`` (time and every channel, with names and
units, and, for a run with a time zero, ``time_zero_simulation_time_s`` and ``time_zero_definition``; no
pickles), ``channels.csv`` (the same as text) and ``poses.npz`` (segment poses for rendering).
:func:`read_channels_dataframe` gives the channels as a pandas DataFrame.

:func:`write_results` goes in steps, each an atomic replacement of one file:

1. ``results.json`` is replaced by a marker with ``status = "incomplete"``: the old result is invalidated
   before any of its files changes;
2. the data files are written (a ``poses.npz`` of an older result that the new one lacks is removed);
3. ``results.json`` is written with the manifest.

A process killed at any step leaves the old result (before step 1) or a directory that every reader refuses
as incomplete, never new channels under an old ``results.json``. Readers (:func:`read_results`,
:func:`read_result_document`, :func:`result_file_bytes`) accept a ``results.json`` only when every data
file they read matches its checksum, so two writers into one directory cannot produce a mixture either,
and they refuse a failed run unless asked (``allow_failed=True``).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import platform
import socket
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from hbexu.analysis import Channel
from hbexu.errors import FailedResultError, HbexuInputError, IncompleteResultError
from hbexu.files import atomic_write_bytes, output_dir, read_json_object

RESULTS_FILE = "results.json"
DATA_FILES = ("channels.npz", "channels.csv", "poses.npz")
#: key of results.json that lists every data file's size and checksum
MANIFEST_KEY = "files"
#: results.json ``status`` values of a finished write; a marker being written says "incomplete"
FINISHED_STATUSES = ("completed", "failed")
INCOMPLETE_STATUS = "incomplete"

__all__ = ["atomic_write_bytes", "channels_arrays", "channels_dataframe", "library_versions", "read_channels_dataframe",
           "read_result_document", "read_results", "result_file_bytes", "write_results"]


#: the files :func:`write_results` writes into a result directory (``poses.npz`` when poses are given)
RESULT_FILES = ("results.json", "channels.npz", "channels.csv", "poses.npz")


def library_versions() -> dict[str, str]:
    """Versions of hbexu, Exudyn, numpy, scipy and Python, Exudyn's compiled module (``exudyn_module``:
    ``"exudynCPPfast"`` or ``"exudynCPP"``, which round differently: :mod:`hbexu.exudyn_module`) and the path the
    pair gaps are worked out by (``gap_kernel``: ``"compiled"`` or ``"numpy"``, which agree to rounding:
    :func:`hbexu.contact.pairs.gap_path`)."""
    import exudyn

    from hbexu import __version__
    from hbexu.contact.pairs import gap_path
    from hbexu.exudyn_module import loaded_exudyn_module
    from hbexu.versions import scipy_version

    return {"hbexu": __version__, "exudyn": exudyn.__version__, "exudyn_module": loaded_exudyn_module(),
            "numpy": np.__version__, "scipy": scipy_version(), "python": platform.python_version(),
            "gap_kernel": gap_path()}


def _npz_bytes(arrays: Mapping[str, np.ndarray]) -> bytes:
    # stored, not deflated: float64 channels deflate by only 13 %, at 28 times the time (1.2 s for a 3.3 s run to
    # rest at 10 kHz, more than its post-processing)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return buffer.getvalue()


def channels_arrays(channels: Mapping[str, Channel]) -> dict[str, np.ndarray]:
    """Channels on one common time axis as plain arrays: ``time_s``, one array per channel, and
    ``channel_names`` / ``channel_units`` (unicode arrays)."""
    names = list(channels)
    time = channels[names[0]].time_s
    for name in names:
        if not np.array_equal(channels[name].time_s, time):
            raise HbexuInputError(f"channel {name!r} is not on the common time axis")
    arrays = {"time_s": np.asarray(time)}
    arrays.update({name: np.asarray(channels[name].values) for name in names})
    arrays["channel_names"] = np.array(names)
    arrays["channel_units"] = np.array([channels[n].unit for n in names])
    return arrays


def _columns(channels: Mapping[str, Channel]) -> list[tuple[str, np.ndarray]]:
    """Every channel component as a unit-suffixed column: ``"<name> [<unit>]"``, ``"<name>_x [<unit>]"`` ..."""
    columns = []
    for name, channel in channels.items():
        values = np.asarray(channel.values)
        if values.ndim == 1:
            columns.append((f"{name} [{channel.unit}]", values))
        else:
            columns.extend((f"{name}_{axis} [{channel.unit}]", values[:, index]) for index, axis in enumerate("xyz"))
    return columns


def _time_label(time_zero: Mapping[str, Any] | None) -> str:
    return "time_s [s from T0]" if time_zero else "time_s"


def _csv_text(channels: Mapping[str, Channel], time_zero: Mapping[str, Any] | None = None) -> str:
    columns = _columns(channels)
    table = np.column_stack([channels[next(iter(channels))].time_s] + [values for _, values in columns])
    buffer = io.StringIO()
    np.savetxt(buffer, table, delimiter=",", header=",".join([_time_label(time_zero)] + [label for label, _ in columns]),
               comments="", fmt="%.9g")
    return buffer.getvalue()


def channels_dataframe(channels: Mapping[str, Channel], time_zero: Mapping[str, Any] | None = None) -> Any:
    """The channels as a ``pandas.DataFrame``: index the common time axis (``time_s``, s; from T0 when
    ``time_zero``, the ``results.json`` entry, is given), one unit-suffixed column per component (the
    ``channels.csv`` header, e.g. ``head_acceleration_j211_x [m/s^2]``). ``attrs`` holds ``units`` (per channel)
    and ``time_zero``."""
    import pandas as pd

    columns = _columns(channels)
    time = channels[next(iter(channels))].time_s
    frame = pd.DataFrame({label: values for label, values in columns},
                         index=pd.Index(np.asarray(time), name=_time_label(time_zero)))
    frame.attrs["units"] = {name: channel.unit for name, channel in channels.items()}
    frame.attrs["time_zero"] = dict(time_zero or {})
    return frame


def _manifest_entry(data: bytes) -> dict[str, Any]:
    return {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}


def _incomplete_marker(scenario: Any) -> bytes:
    marker = {"status": INCOMPLETE_STATUS, "scenario": scenario,
              "note": "hbexu is writing this result; if this file stays, the write was interrupted and the other "
                      "files may belong to two results: run the simulation again",
              "writer": {"pid": os.getpid(), "host": socket.gethostname(),
                         "started": datetime.now(timezone.utc).isoformat(timespec="seconds")}}
    return (json.dumps(marker, indent=2) + "\n").encode()


def write_results(out_dir: str | Path, results: Mapping[str, Any], channels: Mapping[str, Channel],
                  poses: Mapping[str, np.ndarray] | None = None) -> Path:
    """Write a result directory (in the steps of the module docstring); returns its path.

    ``results`` must be JSON-serialisable (without NaN or infinity) and must not use the key ``files``.
    Raises :class:`hbexu.errors.HbexuOutputError` when the folder cannot be written (checked first).
    """
    if MANIFEST_KEY in results:
        raise HbexuInputError(f"results must not hold the key {MANIFEST_KEY!r}: write_results adds the manifest")
    json.dumps(results, allow_nan=False)  # fail before anything is written
    directory = output_dir(out_dir, "result folder")
    arrays = channels_arrays(channels)
    time_zero = results.get("time_zero")
    if isinstance(time_zero, Mapping):
        arrays["time_zero_simulation_time_s"] = np.array(float(time_zero["simulation_time_s"]))
        arrays["time_zero_definition"] = np.array(str(time_zero["definition"]))
    files = {"channels.npz": _npz_bytes(arrays), "channels.csv": _csv_text(channels, time_zero).encode()}
    if poses is not None:
        files["poses.npz"] = _npz_bytes(poses)
    document = {**results, MANIFEST_KEY: {name: _manifest_entry(data) for name, data in files.items()}}
    text = json.dumps(document, indent=2, allow_nan=False) + "\n"
    atomic_write_bytes(directory / RESULTS_FILE, _incomplete_marker(results.get("scenario")))
    for name in DATA_FILES:
        if name in files:
            atomic_write_bytes(directory / name, files[name])
        else:
            (directory / name).unlink(missing_ok=True)
    atomic_write_bytes(directory / RESULTS_FILE, text.encode())
    return directory


def read_result_document(out_dir: str | Path, allow_failed: bool = False) -> dict[str, Any]:
    """``results.json`` of a complete result directory (the data files are checked when read, see
    :func:`result_file_bytes`).

    Raises
    ------
    IncompleteResultError
        No folder or no ``results.json``, an unreadable one, an interrupted write, or no manifest.
    FailedResultError
        The run failed and ``allow_failed`` is False.
    """
    directory = Path(out_dir)
    if not directory.is_dir():
        raise IncompleteResultError(f"result folder {str(directory)!r} does not exist"
                                    if not directory.exists() else f"{directory} is not a result folder")
    path = directory / RESULTS_FILE
    if not path.exists():
        raise IncompleteResultError(f"{directory} holds no {RESULTS_FILE} (not a finished hbexu result)")
    try:
        document = read_json_object(path, RESULTS_FILE)
    except HbexuInputError as error:
        raise IncompleteResultError(f"{directory}: {error}") from None
    status = document.get("status")
    if status == INCOMPLETE_STATUS:
        raise IncompleteResultError(f"{directory} is an incomplete result: writing it was interrupted "
                                    f"({document.get('writer', {})}); run the simulation again")
    if status not in FINISHED_STATUSES:
        raise IncompleteResultError(f"{path}: status must be one of {list(FINISHED_STATUSES)}, got {status!r}")
    manifest = document.get(MANIFEST_KEY)
    if not (isinstance(manifest, dict) and all(isinstance(v, dict) for v in manifest.values())):
        raise IncompleteResultError(f"{path} lists no checksums of its data files ({MANIFEST_KEY!r}; written by "
                                    "an older hbexu or by hand), so its channels cannot be told apart from another "
                                    "run's: run the simulation again")
    if status == "failed" and not allow_failed:
        raise FailedResultError(f"{directory}: the run did not complete ({document.get('error', 'no error recorded')}); "
                                "pass --allow-failed (allow_failed=True) to read it anyway")
    return document


def result_file_bytes(out_dir: str | Path, document: Mapping[str, Any], name: str) -> bytes:
    """The bytes of data file ``name`` of a result directory, checked against the manifest of its
    ``results.json`` ``document`` (:func:`read_result_document`); a missing or different file is an
    :class:`IncompleteResultError`."""
    directory = Path(out_dir)
    expected = document[MANIFEST_KEY].get(name)
    if expected is None:
        raise IncompleteResultError(f"{directory}/{RESULTS_FILE} lists no {name}: this result has none")
    try:
        data = (directory / name).read_bytes()
    except OSError as error:
        raise IncompleteResultError(f"{directory}/{name} cannot be read ({error.strerror}): the result is "
                                    "incomplete") from None
    if _manifest_entry(data) != {"bytes": expected.get("bytes"), "sha256": expected.get("sha256")}:
        raise IncompleteResultError(f"{directory}/{name} does not match the checksum in {RESULTS_FILE}: it belongs "
                                    "to another run or was changed; run the simulation again")
    return data


def load_npz(data: bytes, source: str) -> dict[str, np.ndarray]:
    """Every array of an ``.npz`` file's bytes (no pickles); a corrupt file is an :class:`HbexuInputError`."""
    import zipfile

    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as archive:
            return {name: archive[name] for name in archive.files}
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as error:
        raise HbexuInputError(f"{source} is not a readable .npz file: {error}") from None


def read_channels_dataframe(out_dir: str | Path, allow_failed: bool = False) -> Any:
    """The channels of a complete result directory as a ``pandas.DataFrame`` (:func:`channels_dataframe`; time
    from T0, unit-suffixed columns), checked as :func:`read_results` checks them."""
    results, channels = read_results(out_dir, allow_failed)
    return channels_dataframe(channels, results.get("time_zero"))


def read_results(out_dir: str | Path, allow_failed: bool = False) -> tuple[dict[str, Any], dict[str, Channel]]:
    """Read ``results.json`` and ``channels.npz`` of a complete result directory, checked as described in the
    module docstring; a failed run only with ``allow_failed``."""
    directory = Path(out_dir)
    results = read_result_document(directory, allow_failed)
    source = f"{directory}/channels.npz"
    data = load_npz(result_file_bytes(directory, results, "channels.npz"), source)
    try:
        time = data["time_s"]
        channels = {str(name): Channel(str(name), str(unit), time, data[str(name)])
                    for name, unit in zip(data["channel_names"], data["channel_units"])}
    except (KeyError, ValueError) as error:
        raise HbexuInputError(f"{source} does not hold hbexu channels: {error}") from None
    return results, channels
