"""Package attributes imported on first use (PEP 562).

The command line builds every subcommand's options at start; with eager package ``__init__`` files, the
options of ``render``, ``report`` and ``sweep`` imported the renderer, the report builder and Dask's study
machinery into every ``hbexu simulate`` (60-100 ms). A package that lists its public names here imports the
module holding one when it is first used (``from hbexu.render import render_model`` works as before).
"""

from __future__ import annotations

import importlib
import sys
from typing import Any, Callable, Mapping


def lazy_attributes(package: str, sources: Mapping[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package``: ``sources`` maps each public name to its module."""

    def __getattr__(name: str) -> Any:
        if name not in sources:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(sources[name]), name)
        setattr(sys.modules[package], name, value)  # found directly from now on
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(sources))

    return __getattr__, __dir__
