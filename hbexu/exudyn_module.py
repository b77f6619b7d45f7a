"""Which of Exudyn's two compiled modules hbexu computes with, chosen before Exudyn is first imported.

Exudyn's wheel ships ``exudynCPP``, built for the baseline x86-64 instruction set with range checks, and
``exudynCPPfast``, built for AVX2 without range checks (and without Exudyn's timers). The two round
differently: the validation impact's results agree to about 1e-12 and the van's run to rest's throw distance to
micrometres, while a run to rest with a late tumble amplifies the rounding to centimetres (the README's set-up
section). The fast one solves sooner, so hbexu asks for it unless
``$HBEXU_EXUDYN_MODULE`` says ``checked``. Exudyn itself falls back to
``exudynCPP`` on a processor without AVX2. A program that imported Exudyn before hbexu keeps the module it
has (Exudyn cannot load the other one into the same process).
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
import warnings

from hbexu.errors import HbexuInputError, HbexuWarning

#: the environment variable that chooses the module (worker processes inherit it)
EXUDYN_MODULE_VARIABLE = "HBEXU_EXUDYN_MODULE"
#: its values and the compiled module each asks for
EXUDYN_MODULES = {"fast": "exudynCPPfast", "checked": "exudynCPP"}
#: the value when the variable is unset or empty
DEFAULT_EXUDYN_MODULE = "fast"


def requested_exudyn_module() -> str:
    """``"fast"`` or ``"checked"`` as ``$HBEXU_EXUDYN_MODULE`` says (``"fast"`` when unset or empty).

    Raises :class:`HbexuInputError` for any other value."""
    given = os.environ.get(EXUDYN_MODULE_VARIABLE, "")
    choice = given.strip().lower() or DEFAULT_EXUDYN_MODULE
    if choice not in EXUDYN_MODULES:
        raise HbexuInputError(f"{EXUDYN_MODULE_VARIABLE}={given!r} is not an Exudyn module hbexu knows: use "
                              f"{' or '.join(EXUDYN_MODULES)} (or leave it unset for {DEFAULT_EXUDYN_MODULE})")
    return choice


def loaded_exudyn_module() -> str | None:
    """The name of the compiled Exudyn module this process computes with (``"exudynCPPfast"`` or
    ``"exudynCPP"``), or None before Exudyn is imported."""
    for name in EXUDYN_MODULES.values():
        if f"exudyn.{name}" in sys.modules or name in sys.modules:
            return name
    return None


def import_exudyn() -> None:
    """Import Exudyn with the module ``$HBEXU_EXUDYN_MODULE`` asks for, unless it is imported already or the
    program set ``sys.exudynFast`` itself (Exudyn's own switch).

    Exudyn prints which module it loaded; that line is kept off standard output (a command's output is its
    results), and the module is recorded with the library versions instead. A processor without AVX2 gets
    ``exudynCPP`` (the same results, slower); when ``$HBEXU_EXUDYN_MODULE`` itself asked for ``fast`` that is an
    :class:`hbexu.errors.HbexuWarning` with Exudyn's reason (the default says nothing: the hardware decides)."""
    if "exudyn" in sys.modules or hasattr(sys, "exudynFast"):
        return
    choice = requested_exudyn_module()
    sys.exudynFast = choice == "fast"
    said = io.StringIO()
    with contextlib.redirect_stdout(said):
        import exudyn  # noqa: F401
    loaded = loaded_exudyn_module()
    asked = bool(os.environ.get(EXUDYN_MODULE_VARIABLE, "").strip())  # not the default: the variable chose
    if loaded != EXUDYN_MODULES[choice] and asked:
        warnings.warn(f"Exudyn's {EXUDYN_MODULES[choice]} was asked for ({EXUDYN_MODULE_VARIABLE}={choice}) but "
                      f"{loaded} was loaded: the same results, slower. Exudyn said: {said.getvalue().strip()}",
                      HbexuWarning, stacklevel=2)


def exudyn_keeps_timers() -> bool:
    """Whether the loaded Exudyn module fills its solver's timers (``exudynCPPfast`` is built without them)."""
    return loaded_exudyn_module() == EXUDYN_MODULES["checked"]
