"""Study files: which configuration parameters a parameter study varies, and the cases it runs.

A study file (TOML) names the scenario, optional overrides of its configuration for every case, the
parameters to vary and how to sample them::

    [scenario]
    name = "pedestrian-van"
    [base]                       # optional: section overrides for every case
    solver = { end_time_s = 0.2 }
    [vary]                       # bare keys unique across the sections, or dotted "section.key"
    speed_kmh = [20, 28, 36]
    "pedestrian.struck_side" = ["left", "right"]
    [sampling]                   # optional; method "grid" (default), "list" or "random"
    method = "grid"

``grid`` runs every combination of the listed values, ``list`` runs the i-th values of every list together
(lists of equal length), ``random`` draws ``samples`` cases with the generator seeded by ``seed``: a range
``{low = 20, high = 40}`` is sampled uniformly, a list uniformly among its entries. Every case is validated
here, before anything runs; a case is identified by a hash of its complete configuration. A study has at
most ``max_cases`` cases (:data:`MAX_CASES` unless raised: ``hbexu sweep --max-cases``), counted before
any case is made.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from hbexu.config import check_count, check_tables
from hbexu.errors import HbexuInputError
from hbexu.scenarios.registry import get_scenario, scenario_names

SAMPLING_METHODS = ("grid", "list", "random")
TABLES = ("scenario", "base", "vary", "sampling")
#: length of a case id (hex digits of the SHA-256 of the case's configuration)
CASE_ID_LENGTH = 16
#: the most cases a study may have unless the caller raises the limit
MAX_CASES = 10_000


@dataclass(frozen=True)
class Parameter:
    """A varied configuration value: ``name`` as written in the study file, and where it lives."""

    name: str
    section: str
    key: str

    @property
    def path(self) -> str:
        """``section.key``."""
        return f"{self.section}.{self.key}"


@dataclass(frozen=True)
class Range:
    """A closed interval sampled uniformly by the ``random`` method, in the parameter's unit."""

    low: float
    high: float


@dataclass(frozen=True)
class Case:
    """One independent simulation of a study.

    Attributes
    ----------
    case_id : str
        Hash of the scenario name and the complete configuration (``CASE_ID_LENGTH`` hex digits).
    values : tuple of (str, value)
        The varied values by parameter name (as in the study file), in the configuration's units.
    config : the scenario's configuration (as its ``configure`` returns it)
        The complete, validated configuration of the case.
    """

    case_id: str
    values: tuple[tuple[str, Any], ...]
    config: Any

    @property
    def configuration(self) -> dict[str, dict[str, Any]]:
        """The configuration as plain nested values (what the case function receives)."""
        return self.config.as_dict()


@dataclass(frozen=True)
class Study:
    """A validated parameter study.

    Attributes
    ----------
    scenario : str
        Scenario name (one of :func:`hbexu.scenarios.registry.scenario_names`).
    parameters : tuple of Parameter
        The varied parameters, in file order.
    method : str
        Sampling method (one of ``SAMPLING_METHODS``).
    cases : tuple of Case
        The distinct cases, in generation order (cases with identical configurations are one case).
    definition : str
        The study's input as canonical JSON (scenario, base, vary, sampling), for ``study.json``.
    """

    scenario: str
    parameters: tuple[Parameter, ...]
    method: str
    cases: tuple[Case, ...]
    definition: str

    def as_dict(self) -> dict[str, Any]:
        """The definition, the resolved parameters and every case's id and values (JSON-ready)."""
        return {**json.loads(self.definition),
                "parameters": {p.name: p.path for p in self.parameters},
                "cases": [{"id": c.case_id, "values": dict(c.values)} for c in self.cases]}


def case_id(scenario: str, configuration: Mapping[str, Any]) -> str:
    """Deterministic id of a case: SHA-256 of the scenario name and the configuration as canonical JSON."""
    text = json.dumps({"scenario": scenario, "configuration": configuration}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:CASE_ID_LENGTH]


def resolve_parameter(name: str, base: Any) -> Parameter:
    """Where the study parameter ``name`` lives: ``section.key``, or a bare key unique across the sections."""
    sections = base.as_dict()
    dotted = [f"{section}.{key}" for section, values in sections.items() for key in values]
    owners = [section for section, values in sections.items() if name in values]
    if "." in name:
        section, _, key = name.partition(".")
        if section in sections and key in sections[section]:
            return Parameter(name, section, key)
    elif len(owners) == 1:
        return Parameter(name, owners[0], name)
    elif len(owners) > 1:
        raise HbexuInputError(f"[vary] {name!r} is ambiguous (in sections {owners}); write one of "
                              f"{[f'{s}.{name}' for s in owners]}")
    bare = sorted(key for key in {k for values in sections.values() for k in values}
                  if sum(key in values for values in sections.values()) == 1)
    raise HbexuInputError(f"[vary] unknown parameter {name!r}; allowed: {bare} or dotted {dotted}")


def _flatten_vary(vary: Mapping[str, Any], sections: tuple[str, ...]) -> dict[str, Any]:
    """TOML turns ``vehicle.speed_kmh = [...]`` into a nested table; bring it back to ``"vehicle.speed_kmh"``."""
    flat: dict[str, Any] = {}
    for name, spec in vary.items():
        if name in sections and isinstance(spec, dict):
            flat.update({f"{name}.{key}": value for key, value in spec.items()})
        else:
            flat[name] = spec
    return flat


def _scalar(value: Any, name: str) -> Any:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise HbexuInputError(f"[vary] {name}: values must be numbers or strings, got {value!r}")
    if isinstance(value, float) and not math.isfinite(value):
        raise HbexuInputError(f"[vary] {name}: values must be finite, got {value!r}")
    return value


def _spec(name: str, spec: Any, method: str) -> tuple[Any, ...] | Range:
    """A list of values, or (random sampling only) a range table ``{low, high}``."""
    if isinstance(spec, dict):
        if method != "random":
            raise HbexuInputError(f"[vary] {name}: a range {spec!r} needs [sampling] method = \"random\"; "
                                  f"with {method!r} give a list of values")
        if set(spec) != {"low", "high"}:
            raise HbexuInputError(f"[vary] {name}: a range has exactly the keys 'low' and 'high', got {sorted(spec)}")
        low, high = (_scalar(spec[k], name) for k in ("low", "high"))
        if isinstance(low, str) or isinstance(high, str) or not low < high:
            raise HbexuInputError(f"[vary] {name}: a range needs numbers low < high, got low = {low!r}, high = {high!r}")
        return Range(float(low), float(high))
    if not isinstance(spec, list) or not spec:
        raise HbexuInputError(f"[vary] {name}: give a non-empty list of values"
                              f"{' or a range {low, high}' if method == 'random' else ''}, got {spec!r}")
    values = tuple(_scalar(v, name) for v in spec)
    if method == "grid" and len(set(values)) != len(values):
        raise HbexuInputError(f"[vary] {name}: values repeat in {list(values)}; a grid needs distinct values")
    return values


def _case_count(specs: Mapping[str, tuple[Any, ...] | Range], sampling: Mapping[str, Any], method: str) -> int:
    """How many cases the sampling makes (before duplicates are merged); checks ``samples``."""
    if method == "grid":
        return math.prod(len(values) for values in specs.values())  # type: ignore[arg-type]
    if method == "list":
        return max(len(values) for values in specs.values())  # type: ignore[arg-type]
    return check_count(sampling.get("samples"), "[sampling] samples")


def _combinations(specs: Mapping[str, tuple[Any, ...] | Range], sampling: Mapping[str, Any],
                  method: str) -> list[tuple[Any, ...]]:
    """The varied values of every case, in parameter order."""
    if method == "grid":
        return list(itertools.product(*specs.values()))
    if method == "list":
        lengths = {name: len(values) for name, values in specs.items()}
        if len(set(lengths.values())) != 1:
            raise HbexuInputError(f"[vary] the 'list' method needs lists of equal length, got lengths {lengths}")
        return list(zip(*specs.values()))
    import numpy as np

    samples, seed = _case_count(specs, sampling, method), sampling.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise HbexuInputError(f"[sampling] seed must be an integer >= 0, got {seed!r}")
    generator = np.random.default_rng(seed)
    rows = []
    for _ in range(samples):
        rows.append(tuple(float(generator.uniform(s.low, s.high)) if isinstance(s, Range)
                          else s[int(generator.integers(len(s)))] for s in specs.values()))
    return rows


def study_from_mapping(data: Mapping[str, Any], source: str = "study", max_cases: int = MAX_CASES) -> Study:
    """Validate a study given as a mapping (the parsed TOML file); ``source`` names it in errors.

    More than ``max_cases`` cases is an error, raised before any case is made.
    """
    check_count(max_cases, "max_cases")
    check_tables(data, TABLES, source)
    unknown = sorted(set(data) - set(TABLES))
    if unknown:
        raise HbexuInputError(f"{source}: unknown table(s) {unknown}; allowed: {list(TABLES)}")
    scenario_table = dict(data.get("scenario", {}))
    scenario = scenario_table.pop("name", None)
    if scenario not in scenario_names():
        raise HbexuInputError(f"{source}: [scenario] name must be one of {list(scenario_names())}, got {scenario!r}")
    if scenario_table:
        raise HbexuInputError(f"{source}: unknown key(s) {sorted(scenario_table)} in [scenario]; allowed: ['name']")
    sampling = dict(data.get("sampling", {}))
    unknown = sorted(set(sampling) - {"method", "samples", "seed"})
    if unknown:
        raise HbexuInputError(f"{source}: unknown key(s) {unknown} in [sampling]; allowed: ['method', 'samples', 'seed']")
    method = sampling.get("method", "grid")
    if method not in SAMPLING_METHODS:
        raise HbexuInputError(f"{source}: [sampling] method must be one of {list(SAMPLING_METHODS)}, got {method!r}")
    if method != "random" and set(sampling) & {"samples", "seed"}:
        raise HbexuInputError(f"{source}: [sampling] samples and seed apply to method \"random\" only, not {method!r}")
    base_table = data.get("base", {})
    base = get_scenario(scenario).configure(base_table)
    vary = _flatten_vary(data.get("vary", {}), tuple(base.as_dict()))
    if not vary:
        raise HbexuInputError(f"{source}: [vary] names no parameter; allowed: the keys of the configuration "
                              f"sections {list(base.as_dict())}")
    parameters = tuple(resolve_parameter(name, base) for name in vary)
    paths = [p.path for p in parameters]
    repeated = sorted({p for p in paths if paths.count(p) > 1})
    if repeated:
        raise HbexuInputError(f"{source}: [vary] names {repeated} more than once")
    specs = {name: _spec(name, spec, method) for name, spec in vary.items()}
    count = _case_count(specs, sampling, method)
    if count > max_cases:
        raise HbexuInputError(f"{source}: the study has {count} cases, more than the limit of {max_cases}; "
                              f"raise it with hbexu sweep --max-cases {count} (study_from_mapping(..., max_cases=))")

    cases: dict[str, Case] = {}
    for row in _combinations(specs, sampling, method):
        changes: dict[str, dict[str, Any]] = {}
        for parameter, value in zip(parameters, row):
            changes.setdefault(parameter.section, {})[parameter.key] = value
        try:
            config = base.replace(**changes)
        except HbexuInputError as error:
            values = ", ".join(f"{p.name} = {v!r}" for p, v in zip(parameters, row))
            raise HbexuInputError(f"{source}: the case {values} is not a valid configuration: {error}") from None
        configuration = config.as_dict()
        values = tuple((p.name, configuration[p.section][p.key]) for p in parameters)
        identifier = case_id(scenario, configuration)
        cases.setdefault(identifier, Case(identifier, values, config))
    definition = json.dumps({"scenario": {"name": scenario}, "base": base_table, "vary": vary,
                             "sampling": {"method": method, **{k: v for k, v in sampling.items() if k != "method"}}},
                            sort_keys=True)
    return Study(scenario, parameters, method, tuple(cases.values()), definition)


def load_study(path: str | Path, max_cases: int = MAX_CASES) -> Study:
    """Read and validate a study file (TOML); see :func:`study_from_mapping`."""
    from hbexu.files import read_text_file

    text = read_text_file(path, "study file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise HbexuInputError(f"{path}: not valid TOML: {error}") from None
    return study_from_mapping(data, str(path), max_cases)
