"""Physical checks of an impact run, and the quantities a physical argument can check.

A run is *physically broken*, whatever the solver says, when

- the body gains energy that the vehicle did not give it: kinetic plus potential energy may never exceed
  the initial energy plus the work the vehicle's contact forces did on the body (contacts, joints and
  stops store energy, friction and damping dissipate it; none of them creates it);
- a penalty joint opens wider than :data:`MAX_JOINT_SEPARATION_M` (tens of kilonewtons through one joint:
  numerical, not physical);
- a contact pair was switched on already deeper than :data:`MAX_LATE_ACTIVATION_M` (it missed the start
  of its impact).

The checks also report the state at first contact (the settled stance), the body's projection speed and
where the head strikes the vehicle.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from hbexu.analysis import Channel
from hbexu.scenarios.to_rest import body_cg_m, vehicle_contact_s

#: energy the integration may create, relative to the vehicle's work (plus an absolute floor, J)
ENERGY_TOLERANCE_RELATIVE = 0.02
ENERGY_TOLERANCE_J = 5.0
MAX_JOINT_SEPARATION_M = 0.005
MAX_LATE_ACTIVATION_M = 0.001


def _cumulative_trapezoid(values: np.ndarray, time_s: np.ndarray) -> np.ndarray:
    increments = 0.5 * (values[1:] + values[:-1]) * np.diff(time_s)
    return np.concatenate([[0.0], np.cumsum(increments)])


def energy_balance(channels: Mapping[str, Channel]) -> dict[str, Any]:
    """Kinetic plus potential energy against the initial energy plus the vehicle's work on the body.

    The vehicle only translates (along global x), so its work is the integral of its contact force on
    the body times its speed.
    """
    time_s = channels["body_kinetic_energy"].time_s
    energy = channels["body_kinetic_energy"].values + channels["body_potential_energy"].values
    power = channels["body_contact_force_global"].values[:, 0] * channels["vehicle_speed"].values
    work = _cumulative_trapezoid(power, time_s)
    excess = energy - energy[0] - work
    tolerance = ENERGY_TOLERANCE_RELATIVE * float(np.max(np.abs(work), initial=0.0)) + ENERGY_TOLERANCE_J
    index = int(np.argmax(excess))
    return {"energy_vehicle_work_J": float(work[-1]),
            "energy_kinetic_end_J": float(channels["body_kinetic_energy"].values[-1]),
            "energy_dissipated_and_stored_end_J": float(-excess[-1]),
            "energy_excess_max_J": float(excess[index]), "energy_excess_max_time_s": float(time_s[index]),
            "energy_tolerance_J": tolerance}


def joint_separation_m(system: Any, poses: Mapping[str, np.ndarray]) -> tuple[float, str]:
    """Widest opening of any joint over the stored poses (the two joint centres apart), m, and the joint."""
    worst, which = 0.0, ""
    for name, joint in system.model.subject.joints.items():
        parent = poses[f"{joint.parent}_position_m"] + np.einsum("nij,j->ni", poses[f"{joint.parent}_rotation"],
                                                                  joint.parent_position_m)
        child = poses[f"{joint.child}_position_m"] + np.einsum("nij,j->ni", poses[f"{joint.child}_rotation"],
                                                                joint.child_position_m)
        separation = float(np.linalg.norm(parent - child, axis=1).max(initial=0.0))
        if separation > worst:
            worst, which = separation, name
    return worst, which


def self_penetration(system: Any, poses: Mapping[str, np.ndarray]) -> dict[str, Any]:
    """The deepest overlap of two contact spheres of segments that share no joint, over the stored poses, m,
    where, and what the self-contact law makes of it: the force at that overlap (soft tissue compressed on
    its curves) or, for a pair the self-contact table leaves out, none (the segments passing through)."""
    from hbexu.contact.body import self_contact_law
    from hbexu.contact.self_contact import self_contact_segment_pairs
    from hbexu.contact.spheres import contact_spheres

    subject = system.model.subject
    joined = {frozenset((joint.parent, joint.child)) for joint in subject.joints.values()}
    in_table = {frozenset(pair) for pair in self_contact_segment_pairs(subject)}
    spheres = [(name, index, sphere) for name, items in contact_spheres(subject).items()
               for index, sphere in enumerate(items)]
    names = list(dict.fromkeys(name for name, _, _ in spheres))
    members = {name: np.array([k for k, (n, _, _) in enumerate(spheres) if n == name]) for name in names}
    radii = np.array([sphere.radius_m for _, _, sphere in spheres])
    local = np.array([sphere.centre_m for _, _, sphere in spheres])
    # two segments whose CGs are farther apart than their spheres reach cannot overlap: each segment pair is
    # checked only at the samples where they are within reach (a long run's poses against every sphere pair
    # would be most of the post-processing); outside them every depth is negative
    reach = {name: float(np.max(np.linalg.norm(local[members[name]], axis=1) + radii[members[name]]))
             for name in names}
    centres: dict[str, np.ndarray] = {}  # each segment's sphere centres at every sample, (samples, spheres, 3)

    def segment_centres(name: str, rows: np.ndarray) -> np.ndarray:
        if name not in centres:
            centres[name] = poses[f"{name}_position_m"][:, None, :] + \
                np.einsum("nij,kj->nki", poses[f"{name}_rotation"], local[members[name]])
        return centres[name][rows]

    # per segment pair: its deepest overlap (depth, sample, first sphere, second sphere, in the table)
    found = []
    for k, first in enumerate(names):
        for second in names[k + 1:]:
            if frozenset((first, second)) in joined:
                continue
            distance = np.linalg.norm(poses[f"{first}_position_m"] - poses[f"{second}_position_m"], axis=1)
            rows = np.flatnonzero(distance < reach[first] + reach[second])
            if not len(rows):
                continue
            depth = radii[members[first]][None, :, None] + radii[members[second]][None, None, :] - np.linalg.norm(
                segment_centres(first, rows)[:, :, None] - segment_centres(second, rows)[:, None, :], axis=3)
            row, i, j = np.unravel_index(int(np.argmax(depth)), depth.shape)
            found.append((float(depth[row, i, j]), int(rows[row]), int(members[first][i]), int(members[second][j]),
                          frozenset((first, second)) in in_table))
    positive = [entry for entry in found if entry[0] > 0.0]
    if not positive:
        return {"self_contact_penetration_max_m": 0.0, "self_contact_penetration_max_pair": None,
                "self_contact_penetration_max_time_s": None, "self_contact_penetration_max_force_N": None,
                "self_contact_penetration_max_curve_end_m": None, "self_overlap_without_contact_max_m": 0.0}
    # the deepest; of equal depths the earliest sample, then the first sphere pair
    deepest, sample, a, b, contact = min(positive, key=lambda entry: (-entry[0], entry[1], entry[2], entry[3]))
    first, second = spheres[a], spheres[b]
    law = self_contact_law(first[0], second[0], 0.5, 0.0) if contact else None
    return {"self_contact_penetration_max_m": deepest,
            "self_contact_penetration_max_pair": f"{first[0]} sphere {first[1]} / {second[0]} sphere {second[1]}",
            "self_contact_penetration_max_time_s": float(poses["time_s"][sample]),
            "self_contact_penetration_max_force_N": float(law.force_N([deepest])[0]) if law else None,
            "self_contact_penetration_max_curve_end_m": float(law.curve.penetration_m[-1]) if law else None,
            "self_overlap_without_contact_max_m": max([entry[0] for entry in positive if not entry[4]], default=0.0)}


def projection(system: Any, channels: Mapping[str, Channel], poses: Mapping[str, np.ndarray]) -> dict[str, Any]:
    """The body's horizontal CG speed when its vehicle contact ends (or at the end of the run), and its ratio
    to the vehicle's speed at first contact (the impact speed, as accident reconstruction relates throw
    speed to impact speed; the vehicle brakes meanwhile)."""
    time_s = poses["time_s"]
    if len(time_s) < 3:
        return {}
    masses = {name: segment.mass_kg for name, segment in system.model.subject.segments.items()}
    velocity = np.gradient(body_cg_m(poses, masses), time_s, axis=0)
    contact = vehicle_contact_s(channels)
    if contact is None:
        return {}
    # the pose samples at the first contact and the first after the last one
    first, after = int(np.searchsorted(time_s, contact[0])), int(np.searchsorted(time_s, contact[1], side="right"))
    ended = after < len(time_s)
    index = after if ended else len(time_s) - 1
    van = channels["vehicle_speed"]
    van_speed = float(np.interp(time_s[index], van.time_s, van.values))
    impact_speed = float(np.interp(time_s[min(first, len(time_s) - 1)], van.time_s, van.values))
    speed = float(np.linalg.norm(velocity[index, :2]))
    return {"projection_time_s": float(time_s[index]), "projection_contact_ended": ended,
            "projection_speed_m_s": speed, "projection_vehicle_speed_m_s": van_speed,
            "projection_vehicle_impact_speed_m_s": impact_speed,
            "projection_speed_ratio_to_impact_speed": speed / impact_speed if impact_speed > 0 else None,
            "projection_speed_relative_to_vehicle_m_s": speed - van_speed,
            "body_cg_speed_max_m_s": float(np.linalg.norm(velocity[:, :2], axis=1).max())}


def physical_checks(system: Any, channels: Mapping[str, Channel], poses: Mapping[str, np.ndarray],
                    time_zero_s: float = 0.0) -> tuple[dict[str, Any], str | None]:
    """The checks' results (JSON-ready) and the reason the run is broken, or None; ``time_zero_s`` is the
    simulation time of the channels' and poses' time zero (:mod:`hbexu.scenarios.time_zero`)."""
    recorder, settled = system.recorder, system.settled
    results: dict[str, Any] = {
        "settling_time_s": settled.settling_time_s, "hold_release_time_s": system.release_time_s - time_zero_s,
        "contact_pairs": recorder.pairs.count, "contact_pair_objects": recorder.pairs.object_count,
        "contact_switchings": recorder.pairs.switchings, "contact_pool_shortfalls": recorder.pairs.pool_shortfalls,
        "contact_pair_object_moves": recorder.pairs.object_moves,
        "contact_late_activation_m": recorder.pairs.late_activation_m,
    }
    reasons = []
    if len(channels["body_kinetic_energy"].time_s) > 1:
        balance = energy_balance(channels)
        results.update(balance)
        if balance["energy_excess_max_J"] > balance["energy_tolerance_J"]:
            reasons.append(f"the body gained {balance['energy_excess_max_J']:.1f} J more than the vehicle gave it "
                           f"(tolerance {balance['energy_tolerance_J']:.1f} J) at t = "
                           f"{balance['energy_excess_max_time_s']:.4f} s")
    separation, joint = joint_separation_m(system, poses)
    results.update({"joint_separation_max_m": separation, "joint_separation_max_joint": joint})
    if separation > MAX_JOINT_SEPARATION_M:
        reasons.append(f"joint {joint} opened by {separation * 1e3:.1f} mm (allowed {MAX_JOINT_SEPARATION_M * 1e3:g} mm)")
    if recorder.pairs.late_activation_m > MAX_LATE_ACTIVATION_M:
        reasons.append(f"a contact pair was switched on {recorder.pairs.late_activation_m * 1e3:.1f} mm deep "
                       f"(allowed {MAX_LATE_ACTIVATION_M * 1e3:g} mm)")
    slow = np.array(recorder.time_s)
    if len(slow) and slow[-1] >= system.release_time_s:
        at = max(int(np.searchsorted(slow, system.release_time_s)) - 1, 0)  # the last sample before contact
        results["first_contact_road_force_ratio_to_weight"] = float(recorder.road_force_N[at][2] / settled.weight_N)
        results["first_contact_max_segment_speed_m_s"] = float(recorder.max_segment_speed_m_s[at])
    results.update(projection(system, channels, poses))
    if len(poses["time_s"]):
        results.update(self_penetration(system, poses))
    return results, "; ".join(reasons) or None


@dataclass(frozen=True)
class StrikePoint:
    """Where a sphere touches the vehicle: region, height, wrap-around distance, and the two sides'
    deformations at a force."""

    region: str
    height_m: float
    wrap_around_distance_m: float
    x_m: float
    zone_curve: Any

    def metrics(self, force_N: float) -> dict[str, Any]:
        """JSON-ready metrics of the head strike at its peak force ``force_N``."""
        from hbexu.contact.body import segment_curve

        return {"head_strike_region": self.region, "head_strike_height_m": self.height_m,
                "head_strike_wrap_around_distance_m": self.wrap_around_distance_m,
                "head_deformation_peak_m": float(segment_curve("head").penetration_at(force_N)),
                "vehicle_deformation_peak_m": float(self.zone_curve.penetration_at(force_N))}


def strike_point(config: Any, centre_relative_to_vehicle_m: np.ndarray) -> StrikePoint:
    """The point of the vehicle's side profile nearest to a sphere centre (vehicle frame: x along travel, z up).

    The wrap-around distance is measured as pedestrian test protocols define it: along the front contour
    in the vertical longitudinal plane, from the ground below the foremost point (GTR 9 / Euro NCAP).
    """
    geometry = config.vehicle.geometry()
    points = geometry.outline_m()
    centre = np.array([centre_relative_to_vehicle_m[0], centre_relative_to_vehicle_m[2]])
    best = (np.inf, 0, 0.0)
    for i in range(len(points) - 1):
        a, b = points[i], points[i + 1]
        t = float(np.clip(np.dot(centre - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0))
        distance = float(np.linalg.norm(centre - (a + t * (b - a))))
        if distance < best[0]:
            best = (distance, i, t)
    _, index, t = best
    point = points[index] + t * (points[index + 1] - points[index])
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    wad = float(points[0, 1] + lengths[:index].sum() + t * lengths[index])  # the roof too, unlike the front's WAD
    region = geometry.point_regions[index]
    return StrikePoint(region, float(point[1]), wad, float(point[0]), geometry.zones[region].curve)
