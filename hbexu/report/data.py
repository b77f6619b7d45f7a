"""Everything a report shows, read once from a result directory: ``ReportData``."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

from hbexu.analysis import Channel
from hbexu.errors import HbexuInputError
from hbexu.report.blocks import Value
from hbexu.subject import Subject

@dataclass(frozen=True)
class KeyInstant:
    """A moment of the impact shown in the images: label, time (s from T0) and the ``results.json`` key it comes
    from."""

    label: str
    time_s: float
    key: str | None


@dataclass(frozen=True)
class ReportData:
    """A finished simulation result and the model description it belongs to.

    Attributes
    ----------
    result_dir : Path
        The result directory (``results.json``, ``channels.npz``, ``poses.npz``).
    results : Mapping
        ``results.json`` (a private deep copy; read with :meth:`get` and :meth:`value`).
    channels : Mapping[str, Channel]
        Every stored channel (SI units unless the unit says otherwise).
    subject : Subject
        The pedestrian of the run, rebuilt from the configuration's stature and mass.
    summary : Mapping
        :func:`hbexu.summary.model_summary` of the subject (segments, joints, limit parameters).
    standing_cg_m : Mapping[str, tuple of float]
        CG of each segment in the standing posture, feet on the floor, facing +x (global frame, m).
    """

    result_dir: Path
    results: Mapping[str, Any] = field(repr=False)
    channels: Mapping[str, Channel] = field(repr=False)
    subject: Subject = field(repr=False)
    summary: Mapping[str, Any] = field(repr=False)
    standing_cg_m: Mapping[str, tuple[float, float, float]] = field(repr=False)

    def get(self, key: str) -> Any:
        """The entry at a dotted path of ``results.json`` (``"convergence.peak_cfc1000_g.0"``)."""
        node: Any = self.results
        for part in key.split("."):
            if isinstance(node, Mapping) and part in node:
                node = node[part]
            elif isinstance(node, list) and part.isdigit() and int(part) < len(node):
                node = node[int(part)]
            else:
                raise HbexuInputError(f"{self.result_dir / 'results.json'}: no entry {key!r}")
        return node

    def has(self, key: str) -> bool:
        """Whether ``results.json`` has an entry at ``key`` (and it is not null)."""
        try:
            return self.get(key) is not None
        except HbexuInputError:
            return False

    def value(self, key: str, scale: float = 1.0, decimals: int | None = 2, unit: str = "",
              signed: bool = False) -> Value:
        """A printed number from ``results.json`` (see :class:`hbexu.report.blocks.Value`)."""
        return Value(key, self.get(key), scale, decimals, unit, signed)

    @property
    def vehicle_description(self) -> str:
        """``"a flat-front van"`` for the seed's vehicle, else its kind and name (``"a generic suv (suv)"``)."""
        from hbexu.vehicles.catalog import SEED_VEHICLE, load_vehicle

        name = str(self.get("configuration.vehicle.name"))
        if name == SEED_VEHICLE:
            return "a flat-front van"
        return f"a {load_vehicle(name).kind.replace('_', ' ')} ({name})"

    @property
    def references_apply(self) -> bool:
        """Whether the run is the validation case, so that the experiment's and the paper's peaks are its
        references (:mod:`hbexu.scenarios.validation_case`)."""
        from hbexu.scenarios.validation_case import references_apply

        return references_apply(self.get("configuration"))

    def differences_from_validation_case(self) -> str:
        """How the run differs from the validation case ("" when it is that case)."""
        from hbexu.scenarios.validation_case import differences_from_validation_case, differences_text

        return differences_text(differences_from_validation_case(self.get("configuration")))

    @property
    def struck_side(self) -> str:
        """``"left"`` or ``"right"``: the pedestrian's side facing the vehicle."""
        return str(self.get("configuration.pedestrian.struck_side"))

    def key_instants(self) -> tuple[KeyInstant, ...]:
        """The start, first vehicle contact (T0), head impact (the CFC 1000 head acceleration peak) and the end of
        the run, times from T0."""
        instants = []
        for label, key in (("start", "time_zero.simulation_start_time_s"),
                           ("first vehicle contact", "first_vehicle_contact_time_s"),
                           ("head impact (acceleration peak)", "head_acceleration_peak_cfc1000_time_s"),
                           ("end of the simulation", "time_zero.simulation_end_time_s")):
            if self.has(key):
                instants.append(KeyInstant(label, float(self.get(key)), key))
        return tuple(instants)


def load_report_data(result_dir: str | Path) -> ReportData:
    """Read a result directory written by ``hbexu simulate`` (a scenario the report covers) for a report.

    Raises
    ------
    HbexuInputError
        When the directory holds no finished result, the run failed, or channels the report needs are missing.
    """
    from hbexu.kinematics import place_on_floor, standing_stature_m
    from hbexu.results import read_results
    from hbexu.scenarios.outputs import channel_catalogue
    from hbexu.scenarios.registry import get_scenario, scenario_names
    from hbexu.subject import make_subject
    from hbexu.summary import model_summary

    directory = Path(result_dir)
    results, channels = read_results(directory, allow_failed=True)  # refused below, with the report's reason
    reported = [name for name in scenario_names() if get_scenario(name).reported]
    if results.get("scenario") not in reported:
        raise HbexuInputError(f"{directory}: the report covers the scenarios {reported}, this result is "
                              f"{results.get('scenario')!r}")
    if results.get("status") != "completed":
        raise HbexuInputError(f"{directory}: the run did not complete ({results.get('error', 'no error recorded')}); "
                              f"a report needs a completed run")
    # a completed run writes every channel its scenario declares; the report plots some of them
    missing = [name for name in channel_catalogue() if name not in channels]
    if missing:
        raise HbexuInputError(f"{directory}/channels.npz lacks channel(s) {missing}")
    end_s = results.get("configuration", {}).get("solver", {}).get("end_time_s")
    for key, what in (("first_vehicle_contact_time_s", "the vehicle never touches the pedestrian"),
                      ("head_first_contact_time_s", "the head strikes nothing")):
        if results.get(key) is None:
            raise HbexuInputError(f"{directory}: {what} within the simulated {end_s} s ({key} is null); the report "
                                  "describes a head impact: simulate longer (--end-time) or closer (initial_gap_m)")
    pedestrian = results["configuration"]["pedestrian"]
    subject = make_subject(float(pedestrian["stature_m"]), float(pedestrian["mass_kg"]))
    summary = model_summary(subject, standing_stature_m(subject.segments, subject.joints))
    poses = place_on_floor(subject.segments, subject.joints, {})
    cg = {name: tuple(float(v) for v in pose.position_m) for name, pose in poses.items()}
    frozen = json.loads(json.dumps(results))  # a private deep copy
    return ReportData(directory, MappingProxyType(frozen), MappingProxyType(dict(channels)), subject,
                      MappingProxyType(summary), MappingProxyType(cg))
