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


def lazy_attributes(package: str, sources: Mapping[str, tuple[str, ...]]
                    ) -> tuple[Callable[[str], Any], Callable[[], list[str]], list[str]]:
    """``__getattr__``, ``__dir__`` and ``__all__`` for ``package``: ``sources`` maps each module to the public
    names it holds."""
    origin = {name: module for module, names in sources.items() for name in names}

    def __getattr__(name: str) -> Any:
        if name not in origin:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(origin[name]), name)
        setattr(sys.modules[package], name, value)  # found directly from now on
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(origin))

    return __getattr__, __dir__, sorted(origin)
