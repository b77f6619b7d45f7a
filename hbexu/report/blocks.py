"""The pieces a report is made of: values taken from ``results.json``, paragraphs, tables, figures, sections.

A section is a title plus an ordered tuple of blocks; the HTML and the PDF writers render the same blocks,
so a number appears in both with the same text. Every number that comes from ``results.json`` is a
:class:`Value`: it keeps its key (a dotted path into the document), the raw value, the display scale and
the number of decimals, so that a reader of the HTML (or a test) can trace each printed number back.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Union

from hbexu.errors import HbexuInputError


@dataclass(frozen=True)
class Value:
    """A number from ``results.json`` as printed: ``value * scale`` with ``decimals`` decimals and a unit.

    Attributes
    ----------
    key : str
        Dotted path of the number in ``results.json`` (list items by index), e.g. ``"convergence.peak_cfc1000_g.1"``.
    value : float
        The number as stored (SI units, or the unit the key names).
    scale : float
        Display factor: 1000 shows seconds as ms, 100 shows a ratio as %.
    decimals : int or None
        Decimals shown; None prints 6 significant digits (configuration values as given).
    unit : str
        Unit shown after the number ("" for none).
    signed : bool
        Always print the sign (errors and changes).
    """

    key: str
    value: float
    scale: float = 1.0
    decimals: int | None = 2
    unit: str = ""
    signed: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.value, (int, float)) or isinstance(self.value, bool) or not math.isfinite(self.value):
            raise HbexuInputError(f"results.json {self.key!r}: expected a finite number, got {self.value!r}")

    @property
    def number_text(self) -> str:
        """The printed number without its unit."""
        shown = self.value * self.scale
        sign = "+" if self.signed else ""
        if self.decimals is None:
            return f"{shown:{sign}.6g}"
        return f"{shown:{sign}.{self.decimals}f}"

    @property
    def text(self) -> str:
        """The printed number with its unit."""
        return f"{self.number_text}\u00a0{self.unit}" if self.unit else self.number_text


#: running text: a string, or strings and values in reading order
Text = Union[str, Value, tuple[Union[str, Value], ...]]
Cell = Text


def text_parts(text: Text) -> tuple[Union[str, Value], ...]:
    """A text as a tuple of strings and values."""
    return text if isinstance(text, tuple) else (text,)


def plain_text(text: Text) -> str:
    """A text as printed (values with their units)."""
    return "".join(part.text if isinstance(part, Value) else part for part in text_parts(text))


def text_values(text: Text) -> list[Value]:
    """The values in a text."""
    return [part for part in text_parts(text) if isinstance(part, Value)]


_NUMBER = re.compile(r"^[+-]?\d+(\.\d+)?$")


def is_number(text: Text) -> bool:
    """Whether a text is only values (and blanks) or a plain number."""
    parts = text_parts(text)
    if len(parts) == 1 and isinstance(parts[0], str):
        return bool(_NUMBER.match(parts[0].strip()))
    return any(isinstance(p, Value) for p in parts) and all(isinstance(p, Value) or not p.strip() for p in parts)


#: unit suffixes of configuration keys, left out of a parameter's label
UNIT_SUFFIXES = ("_N_per_m", "_m_s2", "_m_s", "_kmh", "_kg", "_m", "_s")


def parameter_label(name: str) -> str:
    """A configuration entry in words: ``vehicle.windscreen_frame_stiffness_N_per_m`` -> ``windscreen frame stiffness``."""
    key = name.rsplit(".", 1)[-1]
    for suffix in UNIT_SUFFIXES:
        if key.endswith(suffix):
            key = key[: -len(suffix)]
            break
    return key.replace("_", " ")


PARAGRAPH_KINDS = ("text", "note", "code", "heading")


@dataclass(frozen=True)
class Paragraph:
    """Running text. ``kind``: ``"text"``; ``"note"`` (smaller, remarks); ``"code"`` (monospace, lines kept);
    ``"heading"`` (a sub-heading inside a section)."""

    text: Text
    kind: str = "text"

    def __post_init__(self) -> None:
        if self.kind not in PARAGRAPH_KINDS:
            raise HbexuInputError(f"paragraph kind must be one of {PARAGRAPH_KINDS}, got {self.kind!r}")


@dataclass(frozen=True)
class Table:
    """A table of cells (strings or :class:`Value`).

    Attributes
    ----------
    title : str
        Caption above the table.
    header : tuple of str
        Column titles (units in brackets).
    rows : tuple of tuple of Cell
        One tuple per row, as many cells as header columns; a cell is a :data:`Text`.
    wrap : tuple of int
        Columns whose text may wrap (long descriptions); the others keep their natural width.
    note : str
        Remark below the table ("" for none).
    """

    title: str
    header: tuple[str, ...]
    rows: tuple[tuple[Cell, ...], ...]
    wrap: tuple[int, ...] = ()
    note: str = ""

    def __post_init__(self) -> None:
        for number, row in enumerate(self.rows):
            if len(row) != len(self.header):
                raise HbexuInputError(f"table {self.title!r}: row {number} has {len(row)} cells, "
                                      f"the header {len(self.header)}")
        for column in self.wrap:
            if not 0 <= column < len(self.header):
                raise HbexuInputError(f"table {self.title!r}: wrap column {column} does not exist")

    def numeric_columns(self) -> tuple[bool, ...]:
        """Per column, whether every non-empty cell is a number (such columns are right-aligned)."""
        flags = []
        for column in range(len(self.header)):
            cells = [row[column] for row in self.rows if plain_text(row[column]).strip()]
            flags.append(bool(cells) and all(is_number(cell) for cell in cells))
        return tuple(flags)

    def values(self) -> list[Value]:
        """Every :class:`Value` in the table, row by row."""
        return [value for row in self.rows for cell in row for value in text_values(cell)]


#: image types a figure may carry: the file signature, its media type and file extension
IMAGE_TYPES = {b"\x89PNG": ("image/png", "png"), b"GIF8": ("image/gif", "gif")}
FIGURE_MEDIA = ("all", "screen")


@dataclass(frozen=True)
class Figure:
    """An image (PNG, or an animated GIF) with a caption.

    Attributes
    ----------
    name : str
        File-name stem (``head_acceleration`` -> ``head_acceleration.png``).
    caption : str
        Text below the figure.
    image : bytes
        The PNG or GIF file.
    width_fraction : float
        Share of the text width the figure takes (0 < f <= 1).
    media : str
        ``"all"``: in the HTML and the PDF; ``"screen"``: in the HTML only (an animation), the PDF says where
        to find it.
    """

    name: str
    caption: str
    image: bytes = field(repr=False)
    width_fraction: float = 1.0
    media: str = "all"

    def __post_init__(self) -> None:
        if not any(self.image.startswith(signature) for signature in IMAGE_TYPES):
            raise HbexuInputError(f"figure {self.name!r}: not a PNG or GIF image")
        if not 0.0 < self.width_fraction <= 1.0:
            raise HbexuInputError(f"figure {self.name!r}: width_fraction must be in (0, 1], got {self.width_fraction}")
        if self.media not in FIGURE_MEDIA:
            raise HbexuInputError(f"figure {self.name!r}: media must be one of {FIGURE_MEDIA}, got {self.media!r}")

    def _image_type(self) -> tuple[str, str]:
        return next(kind for signature, kind in IMAGE_TYPES.items() if self.image.startswith(signature))

    @property
    def media_type(self) -> str:
        """``"image/png"`` or ``"image/gif"``."""
        return self._image_type()[0]

    @property
    def file_name(self) -> str:
        """``<name>.png`` or ``<name>.gif``."""
        return f"{self.name}.{self._image_type()[1]}"


Block = Union[Paragraph, Table, Figure]


@dataclass(frozen=True)
class Section:
    """A titled part of the report.

    Attributes
    ----------
    key : str
        Identifier (HTML anchor), e.g. ``"validation"``.
    title : str
        Heading.
    blocks : tuple of Block
        Content in reading order.
    new_page : bool
        In the PDF, start on a new page.

    A new part of the report is one more function returning a Section (see
    :data:`hbexu.report.sections.SECTIONS`); the templates render any sequence of blocks.
    """

    key: str
    title: str
    blocks: tuple[Block, ...]
    new_page: bool = True

    def figures(self) -> list[Figure]:
        """The figures of the section."""
        return [b for b in self.blocks if isinstance(b, Figure)]

    def tables(self) -> list[Table]:
        """The tables of the section."""
        return [b for b in self.blocks if isinstance(b, Table)]

    def values(self) -> list[Value]:
        """Every :class:`Value` of the section (paragraphs and tables), in reading order."""
        found: list[Value] = []
        for block in self.blocks:
            if isinstance(block, Table):
                found += block.values()
            elif isinstance(block, Paragraph):
                found += text_values(block.text)
        return found
