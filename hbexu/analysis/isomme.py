"""ISO-MME (ISO/TS 13499) export and import of channels.

A test is a folder (or a .zip of one) holding::

    <test>.mme              test information
    Channel/<test>.chn      channel list
    Channel/<test>.001 ...  one file per channel: header, then one value per line

Header lines are a label left-justified to 28 characters, ``:``, then the
value or ``NOVALUE``. Channels are identified by a 16-character channel code,
see :class:`ChannelCode`. Only implicit time axes (first sample time plus a
uniform sampling interval) are written and read.

Files are written in ISO-8859-1 with LF line ends; reading accepts
UTF-8 or ISO-8859-1 and any line ends, so files of the open-source reader
``pyisomme`` round-trip too.

Reading is bounded (:class:`IsoMmeLimits`): the uncompressed bytes read in
total, the channels per test and the samples per channel are checked before
the data are parsed, so a hostile file (a zip bomb, a channel list naming
one file thousands of times, a header promising 1e9 samples) is refused
with an error naming the limit, in bounded memory.
"""

from __future__ import annotations

import re
import shutil
import tempfile
import zipfile
import zlib
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from types import MappingProxyType

import numpy as np

from hbexu.analysis import _checks
from hbexu.analysis.signals import Channel
from hbexu.config import check_count
from hbexu.errors import HbexuInputError

#: ISO-MME filter-class letter -> channel frequency class, Hz ("0" = unfiltered).
FILTER_CLASS_LETTERS = MappingProxyType({"A": 1000, "B": 600, "C": 180, "D": 60})
#: Fine location 3 codes of human body models (ISO/TS 13499 dummy codes).
HUMAN_MODEL_CODES = MappingProxyType(
    {
        "VH": "50th-percentile male human model",
        "VF": "5th-percentile female human model",
        "VM": "95th-percentile male human model",
    }
)

#: Width of a header label; the ':' follows in column 29.
LABEL_WIDTH = 28
NOVALUE = "NOVALUE"
_ENCODING = "iso-8859-1"
_FORMAT_EDITION = "1.6"
_DIRECTIONS = ("X", "Y", "Z", "R", "0")
_CODE_PART = re.compile(r"[0-9A-Z]+")
_TEST_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")
# Same shape as pyisomme's reader: label (no ':'), optional blanks, ':', value.
_HEADER_LINE = re.compile(r"([^:]*[^:\s])\s*:(.*)")
_CHANNEL_ENTRY = re.compile(r"Name of channel (\d+)")
_MAX_CHANNELS = 999
#: header lines a channel file may have before its data (the standard has about 20)
_MAX_HEADER_LINES = 1000
#: lines of a .mme file (test information)
_MAX_INFO_LINES = 10_000
#: files a test folder or .zip may hold (the channels plus photos, reports, ...)
_MAX_MEMBERS = 10_000


@dataclass(frozen=True)
class IsoMmeLimits:
    """What :func:`read_isomme` accepts; anything larger is refused before it is parsed.

    Attributes
    ----------
    max_bytes : int
        Uncompressed bytes of all files read (.mme, .chn, channel files), default 64 MiB.
    max_samples : int
        Samples per channel, default 1 000 000 (100 s at 10 kHz).
    max_channels : int
        Channels per test, at most 999 (ISO/TS 13499).
    """

    max_bytes: int = 64 * 2**20
    max_samples: int = 1_000_000
    max_channels: int = _MAX_CHANNELS
    how_to_raise: str = field(default="read_isomme(..., limits=IsoMmeLimits(...)), or hbexu compare "
                                      "--max-megabytes / --max-samples", repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("max_bytes", "max_samples", "max_channels"):
            check_count(getattr(self, name), f"IsoMmeLimits.{name}")
        if self.max_channels > _MAX_CHANNELS:
            raise HbexuInputError(f"IsoMmeLimits.max_channels must be <= {_MAX_CHANNELS} (ISO/TS 13499), "
                                  f"got {self.max_channels}")

    def refuse(self, where: str, what: str, limit: str) -> HbexuInputError:
        """The error for an input beyond a limit: names it and how to raise it."""
        return HbexuInputError(f"{where}: {what}, beyond the limit {limit}; raise it with {self.how_to_raise}")


class _Budget:
    """Reads members of a test through one allowance of uncompressed bytes (:attr:`IsoMmeLimits.max_bytes`)."""

    def __init__(self, limits: IsoMmeLimits, where: str) -> None:
        self.limits = limits
        self.where = where
        self.left = limits.max_bytes

    def check(self, name: str, size: int) -> None:
        if size > self.left:
            raise self.limits.refuse(
                f"{self.where}: {name}", f"{size} bytes (uncompressed) with {self.limits.max_bytes - self.left} "
                "read before", f"max_bytes = {self.limits.max_bytes} bytes in total")

    def take(self, name: str, data: bytes) -> bytes:
        self.check(name, len(data))
        self.left -= len(data)
        return data

# (field name, length) of the 16-character channel code, in order.
_CODE_FIELDS = (
    ("test_object", 1),
    ("position", 1),
    ("main_location", 4),
    ("fine_location_1", 2),
    ("fine_location_2", 2),
    ("fine_location_3", 2),
    ("dimension", 2),
    ("direction", 1),
    ("filter_class", 1),
)


def filter_class_letter(cfc: float | None) -> str:
    """ISO-MME filter-class letter of a channel frequency class.

    Parameters
    ----------
    cfc : {1000, 600, 180, 60} or None
        Channel frequency class, Hz; None for unfiltered data.

    Returns
    -------
    str
        ``"A"``, ``"B"``, ``"C"``, ``"D"``, or ``"0"`` for None.
    """
    if cfc is None:
        return "0"
    for letter, value in FILTER_CLASS_LETTERS.items():
        if not isinstance(cfc, bool) and cfc == value:
            return letter
    raise HbexuInputError(f"cfc must be one of 1000, 600, 180, 60 Hz or None (unfiltered), got {cfc!r}")


@dataclass(frozen=True)
class ChannelCode:
    """The 16-character ISO-MME channel code, by its parts.

    Attributes
    ----------
    test_object : str
        1 character, e.g. ``"D"``.
    position : str
        1 character, e.g. ``"0"``.
    main_location : str
        4 characters, e.g. ``"HEAD"``, ``"CHST"``, ``"PELV"``.
    fine_location_1, fine_location_2 : str
        2 characters each, e.g. ``"00"``.
    fine_location_3 : str
        2 characters, the dummy code: ``"VH"`` 50th male, ``"VF"`` 5th female,
        ``"VM"`` 95th male human model.
    dimension : str
        2 characters: ``"AC"`` acceleration, ``"VE"`` velocity, ``"DS"``
        displacement, ``"FO"`` force, ``"MO"`` moment, ``"AN"`` angle,
        ``"AV"`` angular velocity, ...
    direction : str
        1 character: ``"X"``, ``"Y"``, ``"Z"``, ``"R"`` (resultant), ...
    filter_class : str
        1 character: ``"A"`` CFC 1000, ``"B"`` 600, ``"C"`` 180, ``"D"`` 60,
        ``"0"`` unfiltered.

    Notes
    -----
    Every part is checked for its length and for the characters 0-9, A-Z
    only, so codes from other laboratories parse too; use
    :func:`build_channel_code` for the stricter checks of new codes.
    """

    test_object: str
    position: str
    main_location: str
    fine_location_1: str
    fine_location_2: str
    fine_location_3: str
    dimension: str
    direction: str
    filter_class: str

    def __post_init__(self) -> None:
        for name, length in _CODE_FIELDS:
            value = getattr(self, name)
            if not isinstance(value, str) or len(value) != length or not _CODE_PART.fullmatch(value):
                raise HbexuInputError(
                    f"channel code part {name} must be {length} character(s) from 0-9, A-Z, got {value!r}"
                )

    @classmethod
    def parse(cls, code: str) -> ChannelCode:
        """Split a 16-character code such as ``"D0HEAD0000VHACRA"`` into its parts."""
        if not isinstance(code, str) or len(code) != 16:
            raise HbexuInputError(f"a channel code has 16 characters, got {code!r}")
        parts = {}
        offset = 0
        for name, length in _CODE_FIELDS:
            parts[name] = code[offset : offset + length]
            offset += length
        try:
            return cls(**parts)
        except ValueError as error:
            raise HbexuInputError(f"invalid channel code {code!r}: {error}") from None

    @property
    def code(self) -> str:
        """The 16-character code."""
        return "".join(getattr(self, name) for name, _ in _CODE_FIELDS)

    def __str__(self) -> str:
        return self.code

    @property
    def cfc(self) -> int | None:
        """Channel frequency class of the filter letter, Hz; None if unfiltered or not A-D."""
        return FILTER_CLASS_LETTERS.get(self.filter_class)

    def with_cfc(self, cfc: float | None) -> ChannelCode:
        """Return this code with the filter letter of `cfc` (1000, 600, 180, 60 or None)."""
        parts = {name: getattr(self, name) for name, _ in _CODE_FIELDS}
        parts["filter_class"] = filter_class_letter(cfc)
        return ChannelCode(**parts)


def build_channel_code(
    main_location: str,
    dimension: str,
    direction: str,
    *,
    cfc: float | None = None,
    test_object: str = "D",
    position: str = "0",
    fine_location_1: str = "00",
    fine_location_2: str = "00",
    fine_location_3: str = "VH",
) -> ChannelCode:
    """Build a channel code of the human body model from its parts, with validation.

    Parameters
    ----------
    main_location : str
        4 characters, e.g. ``"HEAD"``.
    dimension : str
        2 characters, e.g. ``"AC"``.
    direction : {"X", "Y", "Z", "R", "0"}
        Axis, ``"R"`` for a resultant, ``"0"`` for none.
    cfc : {1000, 600, 180, 60} or None, optional
        Filter applied, Hz; None (default) for unfiltered data.
    test_object, position : str, optional
        1 character each; default ``"D"`` and ``"0"``.
    fine_location_1, fine_location_2 : str, optional
        2 characters each; default ``"00"``.
    fine_location_3 : str, optional
        Dummy code, default ``"VH"`` (50th-percentile male human model).

    Returns
    -------
    ChannelCode
        E.g. ``build_channel_code("HEAD", "AC", "R", cfc=1000)`` is
        ``D0HEAD0000VHACRA``.
    """
    if direction not in _DIRECTIONS:
        raise HbexuInputError(f"direction must be one of {', '.join(_DIRECTIONS)}, got {direction!r}")
    return ChannelCode(
        test_object=test_object,
        position=position,
        main_location=main_location,
        fine_location_1=fine_location_1,
        fine_location_2=fine_location_2,
        fine_location_3=fine_location_3,
        dimension=dimension,
        direction=direction,
        filter_class=filter_class_letter(cfc),
    )


Header = tuple[tuple[str, str | None], ...]


@dataclass(frozen=True, eq=False)
class IsoMmeChannel:
    """One ISO-MME channel: its code and its signal.

    Attributes
    ----------
    code : ChannelCode
        Channel code; a 16-character string is parsed.
    channel : Channel
        Scalar, uniformly sampled signal (name and unit go to the header).
    data_source : str
        Value of the ``Data source`` header, default ``"Simulation"``.
    header : tuple of (str, str or None)
        Header lines as read (``None`` for ``NOVALUE``); empty for channels
        made in code. The writer builds the header from the other fields.
    comments : str or None
        Value of the ``Comments`` header line (one line), e.g. the frame and
        what the signal is; None writes ``NOVALUE``.
    """

    code: ChannelCode
    channel: Channel
    data_source: str = "Simulation"
    header: Header = ()
    comments: str | None = None

    def __post_init__(self) -> None:
        if isinstance(self.code, str):
            object.__setattr__(self, "code", ChannelCode.parse(self.code))
        elif not isinstance(self.code, ChannelCode):
            raise HbexuInputError(f"code must be a ChannelCode or a 16-character string, got {self.code!r}")
        if not isinstance(self.channel, Channel):
            raise HbexuInputError(f"channel must be a Channel, got {type(self.channel).__name__}")
        _checks.label(self.data_source, "data_source")
        object.__setattr__(self, "header", tuple((str(k), v) for k, v in self.header))

    @property
    def cfc(self) -> int | None:
        """Channel frequency class from the code's filter letter, Hz; None if unfiltered."""
        return self.code.cfc


@dataclass(frozen=True, eq=False)
class IsoMmeTest:
    """An ISO-MME test as read back: name, test information, channels.

    Attributes
    ----------
    test_name : str
        Stem of the .mme file.
    test_info : tuple of (str, str or None)
        Lines of the .mme file (``None`` for ``NOVALUE``), in file order.
    channels : tuple of IsoMmeChannel
        Channels in the order of the .chn list.
    """

    test_name: str
    test_info: Header
    channels: tuple[IsoMmeChannel, ...]

    @property
    def codes(self) -> tuple[str, ...]:
        """Channel codes in channel order."""
        return tuple(entry.code.code for entry in self.channels)

    def channel(self, code: str | ChannelCode) -> Channel:
        """Return the signal of the (first) channel with this code."""
        wanted = str(code)
        for entry in self.channels:
            if entry.code.code == wanted:
                return entry.channel
        raise KeyError(f"no channel {wanted!r} in test {self.test_name!r}; codes: {', '.join(self.codes)}")

    def info(self, label: str) -> str | None:
        """Return the value of the first .mme line with this label (None for ``NOVALUE``)."""
        for key, value in self.test_info:
            if key == label:
                return value
        raise KeyError(f"no line {label!r} in {self.test_name}.mme")


def _header_line(label: str, value: object) -> str:
    if len(label) > LABEL_WIDTH or ":" in label:
        raise HbexuInputError(f"header label must be at most {LABEL_WIDTH} characters without ':', got {label!r}")
    text = NOVALUE if value is None else str(value)
    if "\n" in text or "\r" in text:
        raise HbexuInputError(f"header value of {label!r} must be a single line, got {text!r}")
    return f"{label:<{LABEL_WIDTH}}:{text}"


def _number(value: float) -> str:
    # repr is the shortest text that reads back as the same float.
    return repr(float(value))


def _channel_file_text(entry: IsoMmeChannel) -> str:
    channel = entry.channel
    values = channel.values
    i_max = int(np.argmax(values))
    i_min = int(np.argmin(values))
    cfc = entry.cfc
    lines = [
        _header_line("Name of the channel", channel.name),
        _header_line("Laboratory channel code", None),
        _header_line("Customer channel code", None),
        _header_line("Channel code", entry.code.code),
        _header_line("Data source", entry.data_source),
        _header_line("Channel frequency class", None if cfc is None else cfc),
        _header_line("Unit", channel.unit),
        _header_line("Sampling interval", _number(channel.sample_interval_s)),
        _header_line("Time of first sample", _number(channel.time_s[0])),
        _header_line("Number of samples", channel.n_samples),
        _header_line("Reference channel", "implicit"),
        _header_line("First global maximum value", _number(values[i_max])),
        _header_line("Time of maximum value", _number(channel.time_s[i_max])),
        _header_line("First global minimum value", _number(values[i_min])),
        _header_line("Time of minimum value", _number(channel.time_s[i_min])),
        _header_line("Comments", entry.comments),
    ]
    lines.extend(map(repr, values.tolist()))
    return "\n".join(lines) + "\n"


def _mme_text(test_name: str, test_info: Sequence[tuple[str, object]]) -> str:
    defaults: dict[str, object] = {
        "Data format edition number": _FORMAT_EDITION,
        "Laboratory name": None,
        "Laboratory test ref. number": test_name,
        "Title": None,
        "Date of the test": None,
        "Type of the test": None,
        "Number of test objects": 1,
        "Name of test object 1": "hbexu human body model",
    }
    extra: list[tuple[str, object]] = []
    for label, value in test_info:
        if not isinstance(label, str):
            raise HbexuInputError(f"test_info labels must be strings, got {label!r}")
        if label in defaults:
            defaults[label] = value
        else:
            extra.append((label, value))
    lines = [_header_line(label, value) for label, value in [*defaults.items(), *extra]]
    return "\n".join(lines) + "\n"


def _chn_text(entries: Sequence[IsoMmeChannel]) -> str:
    lines = [
        _header_line("Instrumentation standard", None),
        _header_line("Number of channels", len(entries)),
    ]
    for number, entry in enumerate(entries, start=1):
        lines.append(_header_line(f"Name of channel {number:03d}", f"{entry.code.code} / {entry.channel.name}"))
    return "\n".join(lines) + "\n"


def _encode(text: str, what: str) -> bytes:
    try:
        return text.encode(_ENCODING)
    except UnicodeEncodeError as error:
        raise HbexuInputError(
            f"{what} holds {text[error.start : error.end]!r}, which ISO-MME files ({_ENCODING}) cannot store"
        ) from None


def _test_files(
    test_name: str, entries: Sequence[IsoMmeChannel], test_info: Sequence[tuple[str, object]]
) -> dict[str, bytes]:
    files = {f"{test_name}.mme": _encode(_mme_text(test_name, test_info), "test_info")}
    files[f"Channel/{test_name}.chn"] = _encode(_chn_text(entries), "a channel name")
    for number, entry in enumerate(entries, start=1):
        files[f"Channel/{test_name}.{number:03d}"] = _encode(_channel_file_text(entry), f"channel {entry.code.code}")
    return files


def write_isomme(
    path: str | Path,
    test_name: str,
    channels: Iterable[IsoMmeChannel],
    *,
    test_info: Iterable[tuple[str, object]] = (),
    overwrite: bool = False,
    extra_files: Mapping[str, bytes] | None = None,
) -> Path:
    """Write channels as an ISO-MME test folder, or a .zip of it, atomically.

    Parameters
    ----------
    path : str or Path
        Test folder to create (holding ``<test_name>.mme`` and ``Channel/``),
        or a file ending in ``.zip``. Its parent folder must exist.
    test_name : str
        Test number used as file stem: letters, digits, ``_``, ``.``, ``-``.
    channels : iterable of IsoMmeChannel
        1 to 999 scalar, uniformly sampled channels with distinct codes.
    test_info : iterable of (str, value), optional
        Lines of the .mme file, added to or replacing the defaults
        (``Title``, ``Laboratory name``, ``Date of the test``, ...); ``None``
        values are written as ``NOVALUE``.
    overwrite : bool, optional
        Replace an existing `path` (default: raise FileExistsError).
    extra_files : mapping of str to bytes, optional
        Further files of the test folder, by plain file name (no folders),
        e.g. the configuration a comment refers to.

    Returns
    -------
    Path
        `path`.

    Notes
    -----
    Everything is first written into a temporary sibling of `path`, which is
    then renamed, so readers never see a half-written test.
    """
    target = Path(path)
    if not isinstance(test_name, str) or not _TEST_NAME.fullmatch(test_name):
        raise HbexuInputError(
            f"test_name must start with a letter or digit and hold only letters, digits, '_', '.', '-', "
            f"got {test_name!r}"
        )
    entries = tuple(channels)
    if not 1 <= len(entries) <= _MAX_CHANNELS:
        raise HbexuInputError(f"an ISO-MME test holds 1 to {_MAX_CHANNELS} channels, got {len(entries)}")
    seen: set[str] = set()
    for entry in entries:
        if not isinstance(entry, IsoMmeChannel):
            raise HbexuInputError(f"channels must be IsoMmeChannel values, got {type(entry).__name__}")
        code = entry.code.code
        if code in seen:
            raise HbexuInputError(f"channel code {code} appears more than once")
        seen.add(code)
        if entry.channel.n_components != 1:
            raise HbexuInputError(
                f"channel {code} ({entry.channel.name!r}) has shape {entry.channel.values.shape}; "
                "ISO-MME stores one component per channel: write .component(...) or .resultant()"
            )
        _ = entry.channel.sample_interval_s  # raises a clear error when not uniform
    files = _test_files(test_name, entries, tuple(test_info))
    for name, data in (extra_files or {}).items():
        if not isinstance(name, str) or not _TEST_NAME.fullmatch(name) or name.casefold() in {
                n.casefold() for n in files}:
            raise HbexuInputError(f"extra file name must be a plain file name (letters, digits, '_', '.', '-') "
                                  f"that is not a test file, got {name!r}")
        files[name] = bytes(data)

    parent = target.parent
    if not parent.is_dir():
        raise FileNotFoundError(f"parent folder {parent} of {target} does not exist")
    if target.exists() and not overwrite:
        raise FileExistsError(f"{target} exists; pass overwrite=True to replace it")
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=parent))
    try:
        if target.suffix.lower() == ".zip":
            staged = staging / target.name
            with zipfile.ZipFile(staged, "w", compression=zipfile.ZIP_DEFLATED) as archive:
                for name, data in files.items():
                    archive.writestr(name, data)
            if target.is_dir():
                raise IsADirectoryError(f"{target} is a folder; cannot replace it with a .zip")
            staged.replace(target)
        else:
            staged = staging / "test"
            (staged / "Channel").mkdir(parents=True)
            for name, data in files.items():
                (staged / name).write_bytes(data)
            if target.exists():
                if not target.is_dir():
                    raise FileExistsError(f"{target} exists and is not a folder")
                retired = staging / "replaced"
                target.rename(retired)
                try:
                    staged.rename(target)
                except BaseException:
                    retired.rename(target)  # put the old test back before failing
                    raise
            else:
                staged.rename(target)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return target


def _decode(data: bytes) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode(_ENCODING)


def _parse_header(text: str) -> tuple[Header, list[str]]:
    """Split a file into header pairs (None for NOVALUE) and the remaining data lines."""
    lines = text.splitlines()
    header: list[tuple[str, str | None]] = []
    start = len(lines)
    for index, line in enumerate(lines):
        stripped = line.strip()
        if not stripped:
            continue
        match = _HEADER_LINE.fullmatch(stripped)
        if match is None:
            start = index
            break
        value = match.group(2).strip()
        header.append((match.group(1), None if value.upper() == NOVALUE or not value else value))
    data = [line.strip() for line in lines[start:] if line.strip()]
    return tuple(header), data


def _lookup(header: Header, label: str) -> str | None:
    for key, value in header:
        if key == label:
            return value
    return None


def _required_number(header: Header, label: str, source: str) -> float:
    text = _lookup(header, label)
    if text is None:
        raise HbexuInputError(f"{source}: header line {label!r} is missing or NOVALUE")
    try:
        return _checks.finite_number(text, label)
    except ValueError:
        raise HbexuInputError(f"{source}: {label!r} must be a finite number, got {text!r}") from None


def _check_lines(text: str, max_lines: int, source: str, limits: IsoMmeLimits, limit: str) -> None:
    """Refuse a text with more lines than ``max_lines`` before it is split into lines."""
    lines = text.count("\n") + text.count("\r") + 1  # an upper bound, whatever the line ends
    if lines > max_lines:
        raise limits.refuse(source, f"{lines} lines", limit)


def _parse_channel_file(text: str, source: str, limits: IsoMmeLimits | None = None) -> IsoMmeChannel:
    limits = limits or IsoMmeLimits()
    _check_lines(text, limits.max_samples + _MAX_HEADER_LINES, source, limits,
                 f"max_samples = {limits.max_samples} samples per channel")
    header, data = _parse_header(text)
    promised = _lookup(header, "Number of samples")
    if promised is not None and promised.strip().isdigit() and int(promised) > limits.max_samples:
        raise limits.refuse(source, f"Number of samples {promised.strip()}",
                            f"max_samples = {limits.max_samples} samples per channel")
    if len(data) > limits.max_samples:
        raise limits.refuse(source, f"{len(data)} samples", f"max_samples = {limits.max_samples} samples per channel")
    code = _lookup(header, "Channel code")
    if code is None:
        raise HbexuInputError(f"{source}: header line 'Channel code' is missing")
    reference = _lookup(header, "Reference channel")
    if reference is not None and reference.strip().lower() != "implicit":
        raise HbexuInputError(f"{source}: only implicit time axes are supported, got Reference channel = {reference!r}")
    unit = _lookup(header, "Unit")
    if unit is None:
        raise HbexuInputError(f"{source}: header line 'Unit' is missing or NOVALUE")
    interval_s = _required_number(header, "Sampling interval", source)
    first_s = _required_number(header, "Time of first sample", source)
    try:
        values = np.array(data, dtype=float)
    except ValueError:
        bad = next(line for line in data if not _is_float(line))
        raise HbexuInputError(f"{source}: data line {bad!r} is not a number") from None
    count = _lookup(header, "Number of samples")
    if count is not None and count.strip() != str(values.size):
        raise HbexuInputError(f"{source}: header says {count} samples, the file holds {values.size}")
    time_s = first_s + interval_s * np.arange(values.size)
    name = _lookup(header, "Name of the channel") or code.strip()
    try:
        channel = Channel(name=name, unit=unit, time_s=time_s, values=values)
        return IsoMmeChannel(
            code=code.strip().upper(),
            channel=channel,
            data_source=_lookup(header, "Data source") or "NOVALUE",
            header=header,
        )
    except ValueError as error:
        raise HbexuInputError(f"{source}: {error}") from None


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def read_isomme(path: str | Path, limits: IsoMmeLimits | None = None) -> IsoMmeTest:
    """Read an ISO-MME test folder, .zip or .mme file back into channels.

    Parameters
    ----------
    path : str or Path
        Test folder (searched for exactly one ``.mme`` file), a ``.zip``
        holding one, or the ``.mme`` file itself. File names are matched
        without regard to case.
    limits : IsoMmeLimits, optional
        Sizes beyond which the test is refused (default :class:`IsoMmeLimits`).

    Returns
    -------
    IsoMmeTest
        Channels in .chn order, with times ``Time of first sample + k *
        Sampling interval``.

    Raises
    ------
    FileNotFoundError
        If the .mme, .chn or a listed channel file is missing.
    HbexuInputError
        If a file is malformed (the message names the file), or the test is
        beyond ``limits`` (the message names the limit).
    """
    limits = limits or IsoMmeLimits()
    source = Path(path)
    if not source.exists():
        raise FileNotFoundError(f"{source} does not exist")
    budget = _Budget(limits, str(source))
    if source.is_file() and source.suffix.lower() == ".zip":
        try:
            with zipfile.ZipFile(source) as archive:
                members = [info for info in archive.infolist() if not info.is_dir()]
                _check_members(len(members), str(source), limits)
                by_name = {info.filename: info for info in members}

                def read_member(name: str) -> bytes:
                    info = by_name[name]
                    budget.check(name, info.file_size)  # the declared size; the data read are counted too
                    with archive.open(info) as stream:
                        return budget.take(name, stream.read(info.file_size + 1))

                return _read_test(list(by_name), read_member, str(source), limits=limits)
        except (zipfile.BadZipFile, zipfile.LargeZipFile, NotImplementedError, EOFError, RuntimeError,
                zlib.error) as error:
            raise HbexuInputError(f"{source}: not a readable .zip file: {error}") from None
    if source.is_file() and source.suffix.lower() == ".mme":
        root = source.parent
        return _read_test(_folder_names(root, limits), _folder_reader(root, budget), str(root), source.name, limits)
    if source.is_dir():
        return _read_test(_folder_names(source, limits), _folder_reader(source, budget), str(source), limits=limits)
    raise HbexuInputError(f"{source}: expected a test folder, a .zip or a .mme file")


def _check_members(count: int, where: str, limits: IsoMmeLimits) -> None:
    if count > _MAX_MEMBERS:
        raise limits.refuse(where, f"{count} files", f"of {_MAX_MEMBERS} files in a test")


def _folder_names(root: Path, limits: IsoMmeLimits) -> list[str]:
    names = []
    for p in root.rglob("*"):
        if p.is_file():
            names.append(p.relative_to(root).as_posix())
            _check_members(len(names), str(root), limits)
    return names


def _folder_reader(root: Path, budget: _Budget) -> Callable[[str], bytes]:
    def read(name: str) -> bytes:
        path = root / name
        size = path.stat().st_size
        budget.check(name, size)
        with path.open("rb") as stream:
            return budget.take(name, stream.read(size + 1))  # a file that grew meanwhile is counted too

    return read


def _read_test(
    names: Sequence[str],
    read: Callable[[str], bytes],
    where: str,
    mme_name: str | None = None,
    limits: IsoMmeLimits | None = None,
) -> IsoMmeTest:
    """Read a test from member names relative to a root and a function returning their bytes."""
    limits = limits or IsoMmeLimits()
    by_key: dict[str, str] = {}
    for name in names:
        by_key.setdefault(name.casefold(), name)
    if mme_name is None:
        candidates = [name for name in names if name.casefold().endswith(".mme")]
        if len(candidates) != 1:
            found = ", ".join(candidates) or "none"
            raise FileNotFoundError(f"{where}: expected exactly one .mme file, found {found}")
        mme_name = candidates[0]
    mme_path = PurePosixPath(mme_name)
    test_name = mme_path.stem
    root = mme_path.parent

    def member(relative: str) -> str:
        key = (root / relative).as_posix().casefold()
        key = key[2:] if key.startswith("./") else key
        if key not in by_key:
            raise FileNotFoundError(f"{where}: {(root / relative).as_posix()} is missing")
        return by_key[key]

    mme_text = _decode(read(mme_name))
    _check_lines(mme_text, _MAX_INFO_LINES, mme_name, limits, f"of {_MAX_INFO_LINES} lines in a .mme file")
    test_info, _ = _parse_header(mme_text)
    chn_name = member(f"Channel/{test_name}.chn")
    chn_text = _decode(read(chn_name))
    _check_lines(chn_text, limits.max_channels + _MAX_HEADER_LINES, chn_name, limits,
                 f"max_channels = {limits.max_channels}")
    channel_list, _ = _parse_header(chn_text)
    count = _lookup(channel_list, "Number of channels")
    if count is not None and count.strip().isdigit() and int(count) > limits.max_channels:
        raise limits.refuse(chn_name, f"Number of channels {count.strip()}", f"max_channels = {limits.max_channels}")
    entries = []
    seen: set[str] = set()
    for label, value in channel_list:
        match = _CHANNEL_ENTRY.fullmatch(label)
        if match is None:
            continue
        if len(entries) >= limits.max_channels:
            raise limits.refuse(chn_name, "more channels listed", f"max_channels = {limits.max_channels}")
        file_name = member(f"Channel/{test_name}.{match.group(1)}")
        if file_name in seen:
            raise HbexuInputError(f"{chn_name}: lists channel {match.group(1)} ({file_name}) more than once")
        seen.add(file_name)
        entry = _parse_channel_file(_decode(read(file_name)), file_name, limits)
        listed = (value or "").split()[0].split("/")[0] if value else ""
        if listed and listed.upper() != entry.code.code:
            raise HbexuInputError(
                f"{chn_name}: lists {listed} for channel {match.group(1)}, but {file_name} holds {entry.code.code}"
            )
        entries.append(entry)
    if count is not None and count.strip() != str(len(entries)):
        raise HbexuInputError(f"{chn_name}: says {count} channels but lists {len(entries)}")
    return IsoMmeTest(test_name=test_name, test_info=test_info, channels=tuple(entries))
