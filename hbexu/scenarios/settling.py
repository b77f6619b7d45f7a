"""Settling: the body standing at rest on the road before the vehicle arrives.

The posture placed on the floor touches it without load; released like that the body would drop into
its sole contacts and bounce while the vehicle approaches. The settling run stands the body on the road
with the posture held (:mod:`hbexu.connectors.hold`) until the road carries its weight and it is at rest;
the impact starts from the settled segment poses with the hold still on, so the body is in static
equilibrium when the vehicle arrives. Settling is its own simulation: it is not part of the impact's
time axis. Its poses depend only on the subject, the posture, the sole contact and the formulation, so
they are computed once for each combination: kept in the process, and on disk (:mod:`hbexu.cache`) for
the next process, which reads them back equal to the last bit instead of settling again.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np

from hbexu.assembly.formulation import Formulation, formulation_for
from hbexu.bodies.pose import SegmentPose
from hbexu.errors import HbexuInputError, SolverFailure
from hbexu.rotations import rot_z
from hbexu.units import STANDARD_GRAVITY_M_S2 as GRAVITY_M_S2

#: settled when the road carries the weight within this fraction and no segment CG moves faster
FORCE_TOLERANCE = 0.002
SPEED_TOLERANCE_M_S = 7.0e-4
#: the settling run stops when settled, checked every CHECK_PERIOD_S, and fails after MAX_TIME_S
CHECK_PERIOD_S = 0.005
MAX_TIME_S = 3.0


@dataclass(frozen=True)
class SettledStance:
    """The body at rest on the road, at the origin, heading 0 (facing +x).

    Attributes
    ----------
    poses : Mapping[str, SegmentPose]
        Settled pose of every segment, global frame.
    settling_time_s : float
        Simulated time the settling took, s.
    road_force_N : float
        Vertical road force at the end, N.
    weight_N : float
        Body weight, N.
    max_speed_m_s : float
        Fastest segment CG at the end, m/s.
    support_rest : SegmentPose
        Rest pose of the thorax support (the thorax before settling): the support keeps the moment it
        carries at rest when the impact starts.
    contact_data : Mapping[str, tuple of float]
        State of the sole-road pairs at rest, by pair name: the impact system starts them from it (started
        afresh, a resting contact takes a few milliseconds to find its state again and shakes the body).
    """

    poses: Mapping[str, SegmentPose]
    settling_time_s: float
    road_force_N: float
    weight_N: float
    max_speed_m_s: float
    support_rest: SegmentPose
    contact_data: Mapping[str, tuple[float, ...]]

    def placed(self, position_xy_m: tuple[float, float], heading_rad: float) -> tuple[dict[str, SegmentPose], SegmentPose]:
        """The settled poses and the support's rest pose, turned by ``heading_rad`` about the vertical and
        moved to ``position_xy_m``."""
        turn = rot_z(heading_rad)
        shift = np.array([position_xy_m[0], position_xy_m[1], 0.0])

        def move(pose: SegmentPose) -> SegmentPose:
            return SegmentPose(turn @ pose.position_m + shift, turn @ pose.rotation)

        return {name: move(pose) for name, pose in self.poses.items()}, move(self.support_rest)


#: the kind of the settled stances' cache entries
CACHE_KIND = "settled-stance"


@lru_cache(maxsize=32)
def settle(stature_m: float, mass_kg: float, stance: str, formulation: Formulation | str, solver: str,
           time_step_s: float, friction_shoe_road: float, restitution_foot_road: float,
           friction_regularisation_m_s: float) -> SettledStance:
    """Stand the subject in the stance on the road until it is at rest (see the module docstring); the
    ``formulation`` (or its name) must serve the ``solver`` (:func:`hbexu.assembly.formulation.formulation_for`).

    A stance settled before with the same inputs, constants and code is read from the disk cache
    (:mod:`hbexu.cache`); a new one is stored there, and a process asking for it meanwhile waits for it."""
    from hbexu import cache

    inputs = (float(stature_m), float(mass_kg), stance, formulation_for(solver, formulation).name, solver,
              float(time_step_s), float(friction_shoe_road), float(restitution_foot_road),
              float(friction_regularisation_m_s))
    return cache.cached(CACHE_KIND, repr(inputs) + cache.module_constants(*_modules_settling_depends_on()),
                        lambda: _settle_run(stature_m, mass_kg, stance, formulation, solver, time_step_s,
                                            friction_shoe_road, restitution_foot_road, friction_regularisation_m_s),
                        _stance_arrays, _stance_from_arrays, wait_for_others=True)


def _modules_settling_depends_on() -> tuple[Any, ...]:
    """The modules whose constants the settling run uses (a changed constant is a new cache key)."""
    import hbexu.assembly.formulation
    import hbexu.connectors.hold
    import hbexu.connectors.limits
    import hbexu.connectors.penalty
    import hbexu.contact.body
    import hbexu.contact.laws
    import hbexu.contact.pairs
    import hbexu.contact.spheres
    import hbexu.scenarios.recorder
    import hbexu.scenarios.road
    import hbexu.simulation
    import hbexu.subject

    return (sys.modules[__name__], hbexu.assembly.formulation, hbexu.connectors.hold, hbexu.connectors.limits,
            hbexu.connectors.penalty, hbexu.contact.body, hbexu.contact.laws, hbexu.contact.pairs,
            hbexu.contact.spheres, hbexu.scenarios.recorder, hbexu.scenarios.road, hbexu.simulation, hbexu.subject)


def _stance_arrays(stance: SettledStance) -> dict[str, np.ndarray]:
    """A settled stance as plain arrays (for the disk cache)."""
    pairs = list(stance.contact_data.items())
    return {"segments": np.array(list(stance.poses)),
            "positions_m": np.array([pose.position_m for pose in stance.poses.values()]),
            "rotations": np.array([pose.rotation for pose in stance.poses.values()]),
            "scalars": np.array([stance.settling_time_s, stance.road_force_N, stance.weight_N, stance.max_speed_m_s]),
            "support_position_m": np.asarray(stance.support_rest.position_m, dtype=float),
            "support_rotation": np.asarray(stance.support_rest.rotation, dtype=float),
            "pairs": np.array([name for name, _ in pairs], dtype=str),
            "pair_sizes": np.array([len(values) for _, values in pairs], dtype=np.int64),
            "pair_values": np.array([v for _, values in pairs for v in values], dtype=float)}


def _stance_from_arrays(arrays: Mapping[str, np.ndarray]) -> SettledStance:
    """The settled stance of :func:`_stance_arrays`; raises ValueError when the arrays do not make one."""
    segments, positions, rotations = arrays["segments"], arrays["positions_m"], arrays["rotations"]
    sizes, values, scalars = arrays["pair_sizes"], arrays["pair_values"], arrays["scalars"]
    n = len(segments)
    shapes_fit = (positions.shape == (n, 3) and rotations.shape == (n, 3, 3) and scalars.shape == (4,)
                  and arrays["support_position_m"].shape == (3,) and arrays["support_rotation"].shape == (3, 3)
                  and sizes.shape == arrays["pairs"].shape and int(sizes.sum()) == len(values)
                  and len(set(segments.tolist())) == n > 0 and (sizes >= 0).all())
    numbers = (positions, rotations, scalars, values, arrays["support_position_m"], arrays["support_rotation"])
    if not shapes_fit or not all(np.isfinite(a).all() for a in numbers):
        raise ValueError("its arrays do not make a settled stance (shapes, names or non-finite values)")
    poses = {}
    for name, position, rotation in zip(segments.tolist(), positions, rotations):
        position, rotation = position.copy(), rotation.copy()
        position.setflags(write=False)
        rotation.setflags(write=False)
        poses[name] = SegmentPose(position, rotation)
    ends = np.cumsum(sizes)
    contact = {name: tuple(float(v) for v in values[end - size:end])
               for name, size, end in zip(arrays["pairs"].tolist(), sizes.tolist(), ends.tolist())}
    settling_time, road_force, weight, max_speed = (float(v) for v in scalars)
    return SettledStance(MappingProxyType(poses), settling_time, road_force, weight, max_speed,
                         SegmentPose(arrays["support_position_m"].copy(), arrays["support_rotation"].copy()),
                         MappingProxyType(contact))


def _settle_run(stature_m: float, mass_kg: float, stance: str, formulation: Formulation | str, solver: str,
                time_step_s: float, friction_shoe_road: float, restitution_foot_road: float,
                friction_regularisation_m_s: float) -> SettledStance:
    """The settling run of :func:`settle`."""
    import exudyn as exu

    from hbexu.assembly.hold import add_model_hold
    from hbexu.assembly.model import build_model
    from hbexu.contact.body import add_body_spheres, body_contact_data, road_law
    from hbexu.contact.pairs import PairContacts
    from hbexu.contact.spheres import contact_spheres
    from hbexu.posture import named_posture
    from hbexu.scenarios.recorder import StepRecorder
    from hbexu.scenarios.road import add_road, add_road_pairs
    from hbexu.simulation import SolverSettings, release_system, run
    from hbexu.subject import make_subject

    formulation = formulation_for(solver, formulation)
    subject = make_subject(stature_m, mass_kg)
    posture = named_posture(stance, subject.joints)
    mbs = exu.SystemContainer().AddSystem()
    data = body_contact_data()
    sole = road_law("left_foot", restitution_foot_road, friction_shoe_road)
    soles = sum(len(contact_spheres(subject)[name]) for name in ("left_foot", "right_foot"))
    # start with the soles pressed in as far as an even share of the weight presses them
    sink = _penetration_at(sole, subject.mass_kg * GRAVITY_M_S2 / soles)
    model = build_model(mbs, subject, posture, formulation=formulation, floor_z_m=-sink)
    hold = add_model_hold(mbs, model)
    pairs = PairContacts(mbs, data.switching_margin_m, data.switching_period_s, friction_regularisation_m_s, 1.0)
    spheres = add_body_spheres(mbs, model.bodies, model.nodes, {n: s.mass_kg for n, s in subject.segments.items()},
                               contact_spheres(subject))
    _, _, road = add_road(mbs)
    add_road_pairs(pairs, spheres, road, friction_shoe_road, friction_shoe_road, restitution_foot_road,
                   restitution_foot_road)
    pairs.finish()
    weight = subject.mass_kg * -model.gravity_m_s2[2]
    recorder = StepRecorder(pairs, model.nodes, {n: s.mass_kg for n, s in subject.segments.items()},
                            {n: s.inertia_kg_m2 for n, s in subject.segments.items()}, -model.gravity_m_s2[2],
                            period_s=CHECK_PERIOD_S, hold=hold, release_time_s=np.inf, vehicle_node=None,
                            end_time_s=MAX_TIME_S, vehicle_force_from_pairs=False)
    state = {"settled_at": None}

    def settled(mbs: Any, t: float) -> bool:
        if not recorder(mbs, t):
            return False
        force = recorder.road_force_N[-1][2]
        if t > 2 * CHECK_PERIOD_S and abs(force - weight) < FORCE_TOLERANCE * weight and \
                recorder.max_segment_speed_m_s[-1] < SPEED_TOLERANCE_M_S:
            state["settled_at"] = t
            return False
        return True

    mbs.Assemble()
    pairs.update(0.0, force=True)
    try:
        run(mbs, SolverSettings(end_time_s=MAX_TIME_S, time_step_s=time_step_s, sample_rate_hz=1.0 / CHECK_PERIOD_S,
                                solver=solver), between=settled, period_s=CHECK_PERIOD_S,
            constant_mass_matrix=formulation.constant_mass_matrix)
    except SolverFailure as failure:
        if state["settled_at"] is None:
            raise HbexuInputError(f"the {stature_m} m / {mass_kg} kg subject in stance {stance!r} did not settle on "
                                  f"the road: {failure}") from None
    if state["settled_at"] is None:
        raise HbexuInputError(f"the {stature_m} m / {mass_kg} kg subject in stance {stance!r} did not come to rest "
                              f"on the road within {MAX_TIME_S} s (road force {recorder.road_force_N[-1][2]:.1f} N, "
                              f"weight {weight:.1f} N, fastest segment {recorder.max_segment_speed_m_s[-1]:.2g} m/s)")
    poses = {}
    for name, node in model.nodes.items():
        position = np.asarray(mbs.GetNodeOutput(node, exu.OutputVariableType.Position), dtype=float)
        rotation = np.asarray(mbs.GetNodeOutput(node, exu.OutputVariableType.RotationMatrix), dtype=float).reshape(3, 3)
        position.setflags(write=False)
        rotation.setflags(write=False)
        poses[name] = SegmentPose(position, rotation)
    stance = SettledStance(MappingProxyType(poses), float(state["settled_at"]), float(recorder.road_force_N[-1][2]),
                           float(weight), float(recorder.max_segment_speed_m_s[-1]), model.initial_poses["thorax"],
                           MappingProxyType(pairs.data_state()))
    release_system(mbs)
    return stance


def _penetration_at(law: Any, force_N: float) -> float:
    """Penetration at which a contact law carries ``force_N``, m (bisection on the elastic force)."""
    low, high = 0.0, 0.05
    for _ in range(60):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if float(law.force_N(middle)) < force_N else (low, middle)
    return 0.5 * (low + high)
