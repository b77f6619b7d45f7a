"""The scenarios hbexu runs, by name: what ``hbexu simulate``, parameter studies (``hbexu sweep``), the
uncertainty study and ``hbexu report`` read.

A scenario is a :class:`Scenario`: how a plain configuration (TOML tables, a study's case) becomes its
validated configuration, how one run goes, what its ``results.json`` holds and which channels it writes.
A new scenario is a module with those functions and one :func:`register` call (below, or in one's own
code before the run). Its configuration object needs ``as_dict()`` (plain nested values) and
``replace(**sections)`` (a copy with some keys of some sections changed), as parameter studies vary it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping

from hbexu.errors import HbexuInputError


@dataclass(frozen=True)
class Scenario:
    """One scenario.

    Attributes
    ----------
    name : str
        Its name on the command line and in ``results.json`` (``"pedestrian-van"``).
    summary : str
        One line: what it simulates.
    configure : callable
        A plain nested mapping (sections of keys; missing ones take the scenario's defaults) -> its
        validated configuration; a bad value raises :class:`hbexu.errors.HbexuInputError`.
    simulate : callable
        (configuration, progress callback or None) -> a result with ``error`` (None or why it failed),
        ``channels``, ``poses`` and ``metrics``; a solver failure is recorded in the result, not raised.
    document : callable
        (result, extra mapping or None) -> the ``results.json`` content (``scenario`` = this name).
    channels : callable
        result -> the channels written to ``channels.npz`` (name -> :class:`hbexu.analysis.Channel`).
    reported : bool
        Whether ``hbexu report`` gives its results the pedestrian report (model, impact, validation, criteria);
        the others get the generic one (:mod:`hbexu.report.generic`: every number, every channel, the run).
    """

    name: str
    summary: str
    configure: Callable[[Mapping[str, Any]], Any]
    simulate: Callable[[Any, Callable[[str], None] | None], Any]
    document: Callable[[Any, Mapping[str, Any] | None], dict[str, Any]]
    channels: Callable[[Any], Mapping[str, Any]]
    reported: bool = False


_SCENARIOS: dict[str, Scenario] = {}


def register(scenario: Scenario, replace: bool = False) -> Scenario:
    """Add a scenario to the registry (another of the same name only with ``replace``); returns it."""
    if scenario.name in _SCENARIOS and not replace:
        raise HbexuInputError(f"a scenario named {scenario.name!r} is registered already")
    _SCENARIOS[scenario.name] = scenario
    return scenario


def unregister(name: str) -> None:
    """Remove a scenario (one's own, registered for a while)."""
    _SCENARIOS.pop(name, None)


def scenario_names() -> tuple[str, ...]:
    """The registered scenarios' names."""
    return tuple(_SCENARIOS)


def get_scenario(name: str) -> Scenario:
    """The scenario of that name; an unknown name is an error listing the registered ones."""
    if name not in _SCENARIOS:
        raise HbexuInputError(f"unknown scenario {name!r}; registered: {list(_SCENARIOS)}")
    return _SCENARIOS[name]


def _pedestrian(name: str, summary: str) -> Scenario:
    def configure(mapping: Mapping[str, Any]) -> Any:
        from hbexu.scenarios.pedestrian_van import scenario_config

        return scenario_config(name, mapping)

    def simulate(config: Any, progress: Callable[[str], None] | None = None) -> Any:
        from hbexu.scenarios.impact import simulate_pedestrian_van

        return simulate_pedestrian_van(config, progress)

    def document(result: Any, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
        from hbexu.scenarios.impact import result_document

        return result_document(result, extra, scenario=name)

    def channels(result: Any) -> Mapping[str, Any]:
        from hbexu.scenarios.impact import output_channels

        return output_channels(result)

    return Scenario(name, summary, configure, simulate, document, channels, reported=True)


register(_pedestrian("pedestrian-van", "the seed paper's validation case: a standing pedestrian struck from the side "
                                       "by the flat-front van at 28 km/h braking at 0.8 m/s^2"))
register(_pedestrian("pedestrian-vehicle", "a pedestrian struck by any vehicle (--vehicle NAME or a vehicle file), "
                                           "braking at 7 m/s^2 unless configured; --to-rest runs to rest on the road"))
