"""Constants of injury criteria and injury-risk curves, read from ``hbexu/data/injury_criteria.toml`` (each
entry there gives its source and whether the number was checked, ``verified``).

Risk-curve forms (the file's header): ``logistic`` P = 1 / (1 + exp(a - b x)); ``lognormal``
P = Phi((ln x - mu) / sigma); ``weibull`` P = 1 - exp(-((x - location) / scale)^shape) (0 at or below the
location); ``prasad_mertz`` P = 1 / (1 + exp(a + 200 / HIC - b HIC)).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType
from typing import Any, Mapping

from hbexu.analysis import _checks
from hbexu.errors import HbexuInputError

FORMS = ("logistic", "lognormal", "weibull", "prasad_mertz")


@lru_cache(maxsize=1)
def _table() -> Mapping[str, Any]:
    from hbexu.data import data_text

    return MappingProxyType(tomllib.loads(data_text("injury_criteria.toml")))


def criteria_entry(path: str) -> dict[str, Any]:
    """The table at a dotted path of ``injury_criteria.toml`` (a copy), e.g.
    ``"nij.intercepts.hybrid3_50th_male_in_position"``."""
    node: Any = _table()
    for part in path.split("."):
        if not isinstance(node, Mapping) or part not in node:
            raise HbexuInputError(f"injury_criteria.toml has no entry {path!r} (no {part!r})")
        node = node[part]
    if not isinstance(node, Mapping):
        raise HbexuInputError(f"injury_criteria.toml: {path!r} is a value, not a table")
    return dict(node)


@dataclass(frozen=True)
class RiskCurve:
    """One injury-risk curve: its form and parameters (the module docstring), where it comes from and whether
    its numbers were checked against a stored source.

    Attributes
    ----------
    name : str
        The entry, e.g. ``"hic.risk.ais3plus_lognormal"`` or ``"bric.risk.mps_based:ais3plus"``.
    form : str
        One of :data:`FORMS`.
    parameters : Mapping[str, float]
        ``a, b`` (logistic, prasad_mertz), ``mu, sigma`` (lognormal), ``location, shape, scale`` (weibull).
    source : str
    verified : bool
    """

    name: str
    form: str
    parameters: Mapping[str, float]
    source: str
    verified: bool

    def probability(self, x: float) -> float:
        """The probability of the injury level at criterion value ``x`` (>= 0), in [0, 1]."""
        value = _checks.finite_number(x, f"{self.name} criterion value")
        if value < 0:
            raise HbexuInputError(f"{self.name}: the criterion value must be >= 0, got {value!r}")
        p = self.parameters
        if self.form == "logistic":
            return 1.0 / (1.0 + math.exp(p["a"] - p["b"] * value))
        if value == 0.0:
            return 0.0
        if self.form == "lognormal":
            return 0.5 * math.erfc(-((math.log(value) - p["mu"]) / p["sigma"]) / math.sqrt(2.0))
        if self.form == "weibull":
            excess = value - p["location"]
            return 1.0 - math.exp(-((excess / p["scale"]) ** p["shape"])) if excess > 0 else 0.0
        return 1.0 / (1.0 + math.exp(min(p["a"] + 200.0 / value - p["b"] * value, 700.0)))  # prasad_mertz

    def document(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {"curve": self.name, "form": self.form, "parameters": dict(self.parameters), "source": self.source,
                "verified": self.verified}


def risk_curve(path: str, level: str | None = None) -> RiskCurve:
    """The risk curve at ``path`` of ``injury_criteria.toml``; ``level`` (e.g. ``"ais3plus"``) picks one curve
    of a family (the Weibull scales of BrIC, the Prasad-Mertz levels)."""
    entry = criteria_entry(path)
    form = entry.get("form")
    if form not in FORMS:
        raise HbexuInputError(f"injury_criteria.toml: {path!r} is not a risk curve of a known form {list(FORMS)}, "
                              f"got form {form!r}")
    name = path if level is None else f"{path}:{level}"
    if form == "prasad_mertz" or form == "weibull":
        family = entry.get(level) if form == "prasad_mertz" else entry.get("scale", {}).get(level)
        if level is None or family is None:
            levels = [k for k, v in entry.items() if isinstance(v, Mapping)] if form == "prasad_mertz" \
                else list(entry.get("scale", {}))
            raise HbexuInputError(f"{path} is a family of curves: level must be one of {levels}, got {level!r}")
        parameters = dict(family) if form == "prasad_mertz" else {"location": entry["location"],
                                                                   "shape": entry["shape"], "scale": family}
    else:
        keys = ("a", "b") if form == "logistic" else ("mu", "sigma")
        parameters = {key: entry[key] for key in keys}
    return RiskCurve(name, form, MappingProxyType({k: float(v) for k, v in parameters.items()}),
                     str(entry.get("source", "")), bool(entry.get("verified", False)))
