"""Versions of the libraries that compute with hbexu, for result files and cache keys."""

from __future__ import annotations

import importlib
import importlib.util
import re
from pathlib import Path
from types import ModuleType

#: how scipy's version.py states its version
_SCIPY_VERSION = re.compile(r'^version = ["\']([^"\']+)["\']$', re.MULTILINE)


def scipy_version() -> str:
    """scipy's version, read from its version.py without importing scipy (15-70 ms, which a run whose contact-law
    fits are stored needs for nothing else); from ``scipy.__version__`` where that file does not say it."""
    spec = importlib.util.find_spec("scipy")
    for folder in (spec.submodule_search_locations or []) if spec else []:
        path = Path(folder) / "version.py"
        found = _SCIPY_VERSION.search(path.read_text()) if path.is_file() else None
        if found:
            return found[1]
    import scipy

    return scipy.__version__


#: the paths by which the pair gaps (and their switching) can be worked out: ``"compiled"``
#: (``hbexu/contact/_gapkernel.c``, one call) and ``"numpy"`` (:func:`hbexu.contact.pairs.set_gap_path`)
GAP_PATHS = ("compiled", "numpy")


def gap_kernel() -> ModuleType | None:
    """The pair gaps' compiled extension (``hbexu/contact/_gapkernel.c``), or None where it was not built (the
    extension is optional: without a C compiler the package installs and computes the gaps in numpy)."""
    try:
        return importlib.import_module("hbexu.contact._gapkernel")
    except ImportError:
        return None
