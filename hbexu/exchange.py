"""Exchange with test data: ISO-MME export of a simulation, and the ISO/TS 18571 rating of a simulation
against a test (ISO-MME folder or a two-column CSV of time and value).

What is exported, under which ISO/TS 13499 code and at which filter class, is declared with the channels
(:mod:`hbexu.scenarios.outputs`): body accelerations, angular velocity and loads in their segment's SAE J211
frame, filtered at their channel class (the head acceleration raw too), positions in the vehicle's J211 axes.
Every time axis starts at the simulation start, negative, and runs from time zero (first vehicle contact), as a
test's does. The run's configuration and versions go into ``hbexu_configuration.json`` in the test folder.

A test channel is compared with the simulated channel of the same code (location, dimension, direction), in
the same frame, filtered at the test channel's class and converted to its unit: like with like.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from hbexu.analysis import (Channel, ChannelCode, IsoMmeChannel, IsoMmeLimits, build_channel_code, cfc_filter,
                            iso18571_rating, read_isomme, write_isomme)
from hbexu.errors import HbexuInputError
from hbexu.files import atomic_write_bytes, output_location, probe_writable
from hbexu.results import read_results
from hbexu.scenarios.outputs import ChannelInfo, IsoMmeExport, channel_catalogue
from hbexu.units import STANDARD_GRAVITY_M_S2 as G_M_S2

#: the test's head resultant acceleration the rating looks for without --channel (any test object and dummy)
HEAD_RESULTANT = ("HEAD", "00", "AC", "R", "A")
#: the rating :func:`compare_with_test` writes into the result directory
COMPARISON_FILE = "comparison.json"
#: the file of an exported test that holds the run's configuration, versions and time zero
CONFIGURATION_FILE = "hbexu_configuration.json"
#: units a test channel may be in, by the unit of the exported channel: factor from the test's unit to it
UNIT_FACTORS = {
    "g": {"g": 1.0, "m/s^2": 1 / G_M_S2, "m/s**2": 1 / G_M_S2, "m/s2": 1 / G_M_S2},
    "N": {"N": 1.0, "kN": 1000.0},
    "Nm": {"Nm": 1.0, "N m": 1.0, "N*m": 1.0, "Nxm": 1.0, "kNm": 1000.0},
    "m": {"m": 1.0, "mm": 1e-3},
    "m/s": {"m/s": 1.0, "km/h": 1 / 3.6},
    "rad/s": {"rad/s": 1.0, "deg/s": np.pi / 180.0},
}


@dataclass(frozen=True)
class _Exported:
    """One exported ISO-MME channel: its code, and where its samples come from."""

    code: ChannelCode
    info: ChannelInfo
    export: IsoMmeExport
    direction: str


def _exported() -> Iterator[_Exported]:
    for info in channel_catalogue().values():
        for export in info.exports:
            for direction in export.components + (("R",) if export.resultant else ()):
                code = build_channel_code(export.main_location, export.dimension, direction, cfc=export.cfc,
                                          test_object=export.test_object, position=export.position,
                                          fine_location_1=export.fine_location_1, fine_location_3=export.dummy)
                yield _Exported(code, info, export, direction)


def _samples(channels: dict[str, Channel], item: _Exported, cfc: int | None) -> Channel:
    """The exported channel's samples: in the export's unit and axes, filtered at ``cfc`` (each component
    first, then the resultant)."""
    channel = channels[item.info.name]
    values = np.asarray(channel.values, dtype=float) * item.export.scale
    if values.ndim == 2:
        values = values * np.asarray(item.export.axes)
    scaled = channel.with_values(values, unit=item.export.unit)
    if cfc is not None:
        scaled = cfc_filter(scaled, cfc)
    values = scaled.values
    if item.direction == "R":
        values = np.linalg.norm(values, axis=1)
    elif values.ndim == 2:
        values = values[:, "XYZ".index(item.direction)]
    return Channel(f"{item.info.name} {item.direction}", item.export.unit, channel.time_s, values)


def simulation_isomme_channels(channels: dict[str, Channel]) -> list[IsoMmeChannel]:
    """ISO-MME channels (one component each, X, Y, Z and the resultant R where declared) of a simulation."""
    entries = []
    for item in _exported():
        comment = f"{item.info.description}; {item.info.document()['frame']}; time from T0 (first vehicle contact)"
        entries.append(IsoMmeChannel(item.code, _samples(channels, item, item.export.cfc), comments=comment))
    return entries


def export_isomme(result_dir: str | Path, out: str | Path, overwrite: bool = False,
                  allow_failed: bool = False) -> Path:
    """Write a simulation result as an ISO-MME test (folder, or .zip by the name's ending).

    A failed run is exported only with ``allow_failed``, and then says so in its title and comments.
    """
    results, channels = read_results(result_dir, allow_failed)
    target = output_location(out, "ISO-MME output")
    if target.exists() and not overwrite:
        raise HbexuInputError(f"ISO-MME output {str(target)!r} exists; pass --overwrite (overwrite=True) to replace it")
    test_name = "HBEXU_" + str(results.get("scenario", "simulation")).upper().replace("-", "_")
    failed = results.get("status") == "failed"
    marker = f"FAILED RUN ({results.get('error', 'no error recorded')}) " if failed else ""
    zero = results.get("time_zero") or {}
    info = [("Title", f"{'FAILED RUN: ' if failed else ''}hbexu {results.get('scenario', '')} simulation"),
            ("Laboratory name", "hbexu simulation"),
            ("Comments", f"{marker}configuration, versions and time zero in {CONFIGURATION_FILE}; times from T0, "
                         f"{zero.get('definition', 'the start of the simulation')}"),
            (".Time zero", zero.get("definition")),
            (".Time zero simulation time", zero.get("simulation_time_s"))]
    needed = sorted({item.info.name for item in _exported()})
    missing = [name for name in needed if name not in channels]
    if missing:
        raise HbexuInputError(f"{result_dir}: the result lacks channel(s) {missing} (a run that failed before "
                              "the post-processing, or written by an older hbexu); nothing to export")
    configuration = {key: results.get(key) for key in ("scenario", "status", "error", "time_zero", "configuration",
                                                       "versions") if key in results}
    return write_isomme(out, test_name, simulation_isomme_channels(channels), test_info=info, overwrite=overwrite,
                        extra_files={CONFIGURATION_FILE: (json.dumps(configuration, indent=2) + "\n").encode()})


def _counterpart(code: ChannelCode) -> _Exported:
    """The exported channel of the same location, dimension and direction as ``code`` (any filter)."""
    for item in _exported():
        mine = item.code
        if (mine.main_location, mine.fine_location_1, mine.fine_location_2, mine.dimension, mine.direction) == (
                code.main_location, code.fine_location_1, code.fine_location_2, code.dimension, code.direction):
            return item
    known = sorted({f"{i.code.main_location}{i.code.fine_location_1}{i.code.fine_location_2}..{i.code.dimension}"
                    f"{i.code.direction}" for i in _exported()})
    raise HbexuInputError(f"test channel {code.code}: hbexu simulates no channel of this location, dimension and "
                          f"direction; simulated: {', '.join(known)}")


def _in_unit(test: Channel, unit: str) -> Channel:
    factors = UNIT_FACTORS.get(unit, {unit: 1.0})
    factor = factors.get(test.unit.strip()) or factors.get(test.unit.strip().replace(" ", ""))
    if factor is None:
        raise HbexuInputError(f"test channel {test.name!r} is in {test.unit!r}; the simulated channel is in {unit!r} "
                              f"(accepted: {', '.join(factors)})")
    return test.with_values(np.asarray(test.values) * factor, unit=unit)


def read_test_channel(path: str | Path, code: str | None = None, limits: IsoMmeLimits | None = None) -> Channel:
    """The test signal to rate against: an ISO-MME folder/.zip (channel ``code``, default the head resultant
    acceleration at CFC 1000 of any dummy, ``??HEAD0000??ACRA``) or a CSV of time (s) and head acceleration (g).

    ISO-MME tests are read within ``limits`` (:class:`hbexu.analysis.IsoMmeLimits`)."""
    return _test_channels(path, code, limits)[0][1]


def _test_channels(path: str | Path, code: str | None,
                   limits: IsoMmeLimits | None) -> list[tuple[ChannelCode | None, Channel]]:
    """The test channels to rate: the one named (or the head resultant; for a CSV its one curve), then, without
    ``code``, the test's J211 head acceleration components at the resultant's filter class."""
    from hbexu.files import read_text_file

    source = Path(path)
    if code is not None:
        ChannelCode.parse(code)  # a malformed code fails before the test is read
    if source.suffix.lower() == ".csv":
        text = read_text_file(source, "test file")
        try:
            table = np.loadtxt(text.splitlines(), delimiter=",", comments="#", ndmin=2,
                               skiprows=_header_rows(text))
        except ValueError as error:
            raise HbexuInputError(f"{source}: expected two numeric columns, time (s) and value: {error}") from None
        if table.shape[1] != 2 or table.shape[0] < 2:
            raise HbexuInputError(f"{source}: expected two columns (time s, value) and two rows or more, got "
                                  f"{table.shape[1]} column(s), {table.shape[0]} row(s)")
        return [(None, Channel(source.stem, "g", table[:, 0], table[:, 1]))]
    try:
        test = read_isomme(source, limits)
    except FileNotFoundError as error:
        raise HbexuInputError(f"test {error}" if "does not exist" in str(error) else str(error)) from None
    if code is not None:
        try:
            return [(ChannelCode.parse(code), test.channel(code))]
        except KeyError:
            raise HbexuInputError(f"{source}: no channel {code!r}; codes: {', '.join(test.codes)}") from None
    found = [(entry.code, entry.channel) for entry in test.channels
             if (entry.code.main_location, entry.code.fine_location_1, entry.code.dimension, entry.code.direction,
                 entry.code.filter_class) == HEAD_RESULTANT]
    if not found:
        raise HbexuInputError(f"{source}: no head resultant acceleration at CFC 1000 (HEAD..AC R A); "
                              f"codes: {', '.join(test.codes)}; name one with --channel")
    components = [(entry.code, entry.channel) for entry in test.channels
                  if (entry.code.main_location, entry.code.fine_location_1, entry.code.dimension,
                      entry.code.filter_class) == HEAD_RESULTANT[:3] + HEAD_RESULTANT[4:]
                  and entry.code.direction in "XYZ"]
    return found[:1] + components


def _header_rows(text: str) -> int:
    first = text.splitlines()[:1]
    try:
        [float(x) for x in first[0].split(",")] if first else None
        return 0
    except ValueError:
        return 1


def _rating(test: Channel, simulation: Channel) -> dict[str, Any]:
    rating = iso18571_rating(test, simulation)
    return {"corridor": rating.corridor, "phase": rating.phase, "magnitude": rating.magnitude, "slope": rating.slope,
            "overall": rating.overall, "grade": rating.grade, "phase_shift_samples": rating.phase_shift_samples,
            "samples": rating.n_samples}


def compare_with_test(result_dir: str | Path, test_path: str | Path, code: str | None = None,
                      allow_failed: bool = False, limits: IsoMmeLimits | None = None) -> dict[str, Any]:
    """ISO/TS 18571 rating of the simulation against a test, like with like (the module docstring): the channel
    ``code`` of an ISO-MME test, or by default its head resultant acceleration at CFC 1000 and, when the test has
    them, its head acceleration components in the head's J211 frame (``components``); a CSV is a head resultant
    acceleration in g. Written to ``result_dir/comparison.json`` and returned. A failed run is rated only with
    ``allow_failed`` (the document then says ``result_status = "failed"``)."""
    results, channels = read_results(result_dir, allow_failed)
    probe_writable(Path(result_dir), "result folder (comparison.json goes there)")
    ratings = []
    for test_code, test in _test_channels(test_path, code, limits):
        item = _counterpart(test_code or ChannelCode.parse("D0HEAD0000VHACRA"))
        cfc = test_code.cfc if test_code is not None else 1000
        if item.info.name not in channels:
            raise HbexuInputError(f"{result_dir}: the result lacks channel {item.info.name!r} (a run that failed "
                                  "before the post-processing, or written by an older hbexu); nothing to rate")
        simulation = _samples(channels, item, cfc)
        rating = _rating(_in_unit(test, item.export.unit), simulation)
        ratings.append({"test_channel": test.name, "test_code": test_code.code if test_code else None,
                        "simulation_channel": f"{simulation.name}, {item.info.frame.split(':')[0]}, "
                                              f"{'CFC ' + str(cfc) if cfc else 'unfiltered'}", **rating})
    main, *components = ratings
    document = {"test": str(test_path), **main, "result_status": results["status"],
                "time_axes": "both from time zero (first contact), as SAE J211 sets it for tests",
                "components": {entry["test_code"]: entry for entry in components}}
    atomic_write_bytes(Path(result_dir) / COMPARISON_FILE, (json.dumps(document, indent=2) + "\n").encode())
    return document
