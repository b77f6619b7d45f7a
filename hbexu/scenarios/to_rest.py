"""The whole event to rest: when the body is at rest, the head's ground impact, the throw distance and the
trajectory class (settings and sources: ``hbexu/data/event_to_rest.toml``).

Times are from T0 (first vehicle contact); positions are global (x along the vehicle's travel, y left, z up).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Mapping

import numpy as np

from hbexu.analysis import Channel, hic15, peak
from hbexu.config import check_choice
from hbexu.data import data_text
from hbexu.scenarios.time_zero import CONTACT_THRESHOLD_N
from hbexu.vehicles.profile import VehicleGeometry

EVENT_FILE = "event_to_rest.toml"


@dataclass(frozen=True)
class RestSettings:
    """When the body is at rest and how the head's ground impact is found."""

    speed_m_s: float
    body_speed_m_s: float
    hold_s: float
    min_after_contact_s: float
    default_end_time_s: float
    ground_force_N: float
    window_before_s: float
    window_after_contact_s: float


@lru_cache(maxsize=1)
def rest_settings() -> RestSettings:
    """The settings of ``event_to_rest.toml``."""
    data = tomllib.loads(data_text(EVENT_FILE))
    rest, ground = data["rest"], data["ground_impact"]
    return RestSettings(rest["speed_m_s"], rest["body_speed_m_s"], rest["hold_s"], rest["min_after_contact_s"],
                        rest["default_end_time_s"],
                        ground["force_N"], ground["window_before_s"], data["vehicle_phase"]["window_after_contact_s"])


#: what must be slower than the rest speed: ``body``, the whole-body CG (its slide has ended; a limb may still
#: settle), or ``segments``, every segment's CG (the last limb has settled too: a later and far more chaotic
#: time, README "Any vehicle, and the whole event to rest")
REST_MEASURES = ("body", "segments")


def rest_criterion(measure: str, settings: RestSettings | None = None) -> str:
    """The rest criterion in words (results.json ``rest_criterion``)."""
    settings = settings or rest_settings()
    if measure == "body":
        return f"whole-body CG below {settings.body_speed_m_s:g} m/s for {settings.hold_s:g} s"
    return f"fastest segment CG below {settings.speed_m_s:g} m/s for {settings.hold_s:g} s"


class RestWatch:
    """Called between the solver's step chunks with the whole-body CG speed and the fastest segment CG speed:
    True once the ``measure`` (:data:`REST_MEASURES`) has stayed slower than its rest speed for the hold time
    (not before the minimum time after contact)."""

    def __init__(self, contact_time_s: float, settings: RestSettings | None = None, measure: str = "body") -> None:
        check_choice(measure, REST_MEASURES, "rest measure")
        self._settings = settings or rest_settings()
        self.measure = measure
        self._earliest = contact_time_s + self._settings.min_after_contact_s
        self._since: float | None = None
        #: simulation time from which the body stayed at rest, s (None until it is at rest)
        self.rest_time_s: float | None = None

    def __call__(self, t: float, body_m_s: float, fastest_m_s: float) -> bool:
        speed, limit = (body_m_s, self._settings.body_speed_m_s) if self.measure == "body" else \
            (fastest_m_s, self._settings.speed_m_s)
        if t < self._earliest or speed >= limit:
            self._since = None
            return False
        self._since = t if self._since is None else self._since
        if t - self._since >= self._settings.hold_s - 1e-12:
            self.rest_time_s = self._since
            return True
        return False


def _window(channel: Channel, low_s: float, high_s: float = math.inf) -> Channel | None:
    keep = (channel.time_s >= low_s) & (channel.time_s <= high_s)
    if keep.sum() < 2:
        return None
    return Channel(channel.name, channel.unit, channel.time_s[keep], channel.values[keep])


def ground_impact_time_s(channels: Mapping[str, Channel], settings: RestSettings | None = None) -> float | None:
    """First time after T0 at which the head's road contact force reaches the threshold, s (None: never)."""
    settings = settings or rest_settings()
    force = channels["head_road_contact_force_global"]
    hits = np.flatnonzero((force.time_s > 0.0) & (np.linalg.norm(force.values, axis=1) >= settings.ground_force_N))
    return float(force.time_s[hits[0]]) if hits.size else None


def vehicle_contact_s(channels: Mapping[str, Channel]) -> tuple[float, float] | None:
    """The first and the last time the body's vehicle contact force is at least the time-zero threshold, s from
    T0 (None: the body never touched the vehicle)."""
    force = channels["body_contact_force_global"]
    touching = np.flatnonzero(np.linalg.norm(force.values, axis=1) >= CONTACT_THRESHOLD_N)
    return (float(force.time_s[touching[0]]), float(force.time_s[touching[-1]])) if touching.size else None


def vehicle_phase(channels: Mapping[str, Channel], ground: float | None,
                  settings: RestSettings | None = None) -> dict[str, Channel]:
    """The channels while the body touches the vehicle and shortly after (``window_after_contact_s``), but
    not later than shortly before the head's ground impact at ``ground`` (s from T0, or None): what the
    vehicle-impact criteria are computed from."""
    settings = settings or rest_settings()
    ends = [] if ground is None else [ground - settings.window_before_s]
    contact = vehicle_contact_s(channels)
    if contact is not None:
        ends.append(contact[1] + settings.window_after_contact_s)
    if not ends:
        return dict(channels)
    cut = {name: _window(channel, -math.inf, min(ends)) for name, channel in channels.items()}
    return {name: channel for name, channel in cut.items() if channel is not None}


def body_cg_m(poses: Mapping[str, np.ndarray], masses_kg: Mapping[str, float]) -> np.ndarray:
    """Whole-body CG at each pose sample, global, m, (N, 3)."""
    total = sum(masses_kg.values())
    return sum(masses_kg[name] * poses[f"{name}_position_m"] for name in masses_kg) / total


def event_metrics(channels: Mapping[str, Channel], head_acceleration_cfc1000_g: Channel,
                  poses: Mapping[str, np.ndarray], masses_kg: Mapping[str, float], geometry: VehicleGeometry,
                  rest_time_s: float | None, ground: float | None, rest_measure: str = "body",
                  fastest_segment_at_end_m_s: float | None = None,
                  settings: RestSettings | None = None) -> dict[str, Any]:
    """What the whole event adds to the results: rest, throw distance, the head's ground impact (time, speed
    and criteria) and the trajectory class. ``head_acceleration_cfc1000_g`` is the filtered resultant over the
    whole run; ``rest_time_s`` and ``ground`` (:func:`ground_impact_time_s`) are from T0 (None when the body
    was not at rest by the end, when the head never struck the road); ``rest_measure`` is the watch's
    (:data:`REST_MEASURES`) and ``fastest_segment_at_end_m_s`` the fastest segment CG speed at the end of the run
    (a limb still settling when the body is at rest)."""
    settings = settings or rest_settings()
    time_s = poses["time_s"]
    cg = body_cg_m(poses, masses_kg)
    at_contact = cg[int(np.argmin(np.abs(time_s)))]
    at_end = cg[-1]
    metrics: dict[str, Any] = {
        "at_rest": rest_time_s is not None,
        "rest_time_s": rest_time_s,
        "rest_criterion": rest_criterion(rest_measure, settings),
        "rest_measure": rest_measure,
        "rest_fastest_segment_speed_m_s": fastest_segment_at_end_m_s,
        "throw_distance_m": float(np.hypot(*(at_end - at_contact)[:2])),
        "throw_distance_x_m": float(at_end[0] - at_contact[0]),
        "rest_position_m": at_end.tolist(),
        "first_contact_body_cg_m": at_contact.tolist(),
    }
    metrics["ground_impact_time_s"] = ground
    metrics["ground_impact_head_speed_m_s"] = None
    metrics["ground_impact_head_acceleration_peak_cfc1000_g"] = None
    metrics["ground_impact_head_acceleration_peak_cfc1000_time_s"] = None
    metrics["ground_impact_hic15"] = None
    if ground is not None:
        head = channels["head_position_relative_to_vehicle"]
        vehicle_x = channels["vehicle_position_x"].values
        position = head.values + np.column_stack([vehicle_x, np.zeros((len(vehicle_x), 2))])
        velocity = np.gradient(position, head.time_s, axis=0)
        index = int(np.searchsorted(head.time_s, ground))
        metrics["ground_impact_head_speed_m_s"] = float(np.linalg.norm(velocity[max(index - 1, 0)]))
        window = _window(head_acceleration_cfc1000_g, ground - settings.window_before_s)
        if window is not None:
            top = peak(window)
            metrics["ground_impact_head_acceleration_peak_cfc1000_g"] = top.value
            metrics["ground_impact_head_acceleration_peak_cfc1000_time_s"] = top.time_s
            metrics["ground_impact_hic15"] = hic15(window).value
    metrics["trajectory_class"] = trajectory_class(geometry, float(at_contact[2]), at_end,
                                                   float(channels["vehicle_position_x"].values[-1]))
    metrics["vehicle_leading_edge_height_m"] = geometry.leading_edge_height_m()
    return metrics


def trajectory_class(geometry: VehicleGeometry, cg_height_at_contact_m: float, rest_position_m: np.ndarray,
                     vehicle_front_x_m: float) -> str:
    """Ravani et al. (1981): fender vault or roof vault when the body comes to rest behind the vehicle's front
    (beside it or not), otherwise forward projection when the front's leading edge is above the body's CG
    at first contact and wrap when it is below."""
    if rest_position_m[0] < vehicle_front_x_m:
        return "fender vault" if abs(rest_position_m[1]) > 0.5 * geometry.width_m else "roof vault"
    edge = geometry.leading_edge_height_m()
    return "forward projection" if edge >= cg_height_at_contact_m else "wrap"
