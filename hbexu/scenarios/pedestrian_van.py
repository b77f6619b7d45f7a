"""The pedestrian scenarios: a standing pedestrian struck from the side by a vehicle; ``pedestrian-van``, the
paper's validation case (the flat-front van at 28 km/h), and ``pedestrian-vehicle``, any vehicle
(:mod:`hbexu.vehicles`), optionally to rest (:mod:`hbexu.scenarios.to_rest`).

Global frame: x in the vehicle's direction of travel, y to the left of it, z up; the road is z = 0 and the
pedestrian's pelvis CG starts above the origin. The vehicle's motion is imposed (as in the paper, its mass
is insignificant compared with its guidance; :mod:`hbexu.assembly.formulation`):
x(t) = x0 + v0 t - a t^2 / 2 until it stops. The body stands settled on the road with its posture held until
the vehicle arrives (:mod:`hbexu.scenarios.settling`). The body's contact spheres
(:mod:`hbexu.contact.spheres`) touch the vehicle's front faces, the road and each other through Exudyn pair
contacts (:mod:`hbexu.contact`): the region force-penetration curves in series, a restitution model,
regularised Coulomb friction.
"""

from __future__ import annotations

import tomllib
from dataclasses import asdict, dataclass, field
from types import MappingProxyType
from typing import Any, Callable, Mapping

import numpy as np

from hbexu.assembly.formulation import Formulation, VehicleMotion, formulation_for
from hbexu.assembly.model import HumanModel, build_model
from hbexu.config import check_choice, check_range, check_tables, section_from_mapping
from hbexu.contact.spheres import contact_spheres
from hbexu.data import data_text
from hbexu.errors import HbexuInputError
from hbexu.posture import POSTURE_NAMES, named_posture
from hbexu.scenarios.outputs import ACCELEROMETERS, LOAD_CELLS
from hbexu.simulation import SolverSettings
from hbexu.subject import MASS_RANGE_KG, STATURE_RANGE_M, make_subject
from hbexu.vehicles.catalog import SEED_VEHICLE, load_vehicle
from hbexu.vehicles.mesh import contact_triangles
from hbexu.vehicles.profile import VehicleGeometry

KMH_TO_M_S = 1.0 / 3.6
#: the fastest the body's own motion closes a contact pair, m/s (the proximity switching's margins)
BODY_CLOSING_SPEED_M_S = 5.0
#: explicit velocity Verlet: one force evaluation per step; RK44 (four) agrees within 2 % (tests)
DEFAULT_SOLVER = "velocity_verlet"
#: CFC 1000 (design frequency 2077.5 Hz) needs a Nyquist frequency above it
MAX_SAMPLE_INTERVAL_S = 2.4e-4
#: the penalty joints (4000 rad/s, hbexu.connectors.penalty) and the contact damping bounds are set for
#: steps of 1e-4 s; at 2e-4 s the standing body no longer settles
MAX_TIME_STEP_S = 1.25e-4
#: the shortest head-acceleration record the criteria take (the 3 ms clip), s
MIN_HEAD_RECORD_S = 0.003


CALIBRATION_FILE = "pedestrian_van_calibration.toml"
#: the table of the calibration file that records the fit itself (targets, what the fitted model gives)
FIT_TABLE = "fit"


def calibration_table() -> dict[str, dict[str, Any]]:
    """The calibrated parameters with value, plausible range and reason (pedestrian_van_calibration.toml)."""
    return {name: entry for name, entry in tomllib.loads(data_text(CALIBRATION_FILE)).items() if name != FIT_TABLE}


def calibration_fit() -> dict[str, Any]:
    """What the shipped calibration was fitted to and what the model gave with it (its ``[fit]`` table):
    the targets, the CFC 1000 head peak and time as ``simulate`` reports them, the residuals, the runs."""
    return dict(tomllib.loads(data_text(CALIBRATION_FILE))[FIT_TABLE])


def calibration_record(config: "ImpactConfig") -> dict[str, Any]:
    """What ``results.json`` says of the calibration: what was fitted to which target, the fit's residuals,
    and whether this run uses the calibrated values (``as_calibrated``; only then are its errors against the
    experiment the fit's residuals)."""
    sections = config.as_dict()
    used = {name: next(values[name] for values in sections.values() if name in values)
            for name in calibration_table()}
    return {"fitted": calibration_fit()["fitted"], "fit": calibration_fit(),
            "as_calibrated": all(value == calibration_table()[name]["value"] for name, value in used.items())}


def _calibrated(name: str) -> float:
    return float(calibration_table()[name]["value"])


#: keys of the vehicle section whose default is the vehicle's own value (None: as its file gives it)
VEHICLE_OWN_KEYS = ("friction_pedestrian_vehicle", "windscreen_frame_stiffness_N_per_m", "windscreen_stiffness_N_per_m",
                    "windscreen_frame_from_m")


@dataclass(frozen=True)
class VehicleConfig:
    """The vehicle: which one (a shipped name, see ``hbexu vehicles``, or a vehicle file), its speed at t = 0
    (km/h), braking deceleration (m/s^2, until it stops), the initial gap between its front and the nearest
    body point (m), the lateral offset of its centre line from the pelvis (m), the friction of the body on its
    front, and, to vary its windscreen zones, their stiffness (N/m; linear) and the height where the frame
    zone starts (m).

    The last four left unset (None) are the vehicle's own: its file's friction and zones, except the seed
    van's windscreen frame stiffness, which the data bound only from below and which is calibrated
    (``pedestrian_van_calibration.toml``) — as is ``initial_gap_m`` for every vehicle."""

    name: str = SEED_VEHICLE
    speed_kmh: float = 28.0
    deceleration_m_s2: float = 0.8
    initial_gap_m: float = field(default_factory=lambda: _calibrated("initial_gap_m"))
    lateral_offset_m: float = 0.0
    friction_pedestrian_vehicle: float | None = None
    windscreen_frame_stiffness_N_per_m: float | None = None
    windscreen_stiffness_N_per_m: float | None = None
    windscreen_frame_from_m: float | None = None

    def __post_init__(self) -> None:
        vehicle = load_vehicle(self.name)
        check_range(self.speed_kmh, 1.0, 80.0, "speed_kmh", "km/h")
        check_range(self.deceleration_m_s2, 0.0, 10.0, "deceleration_m_s2", "m/s^2")
        check_range(self.initial_gap_m, 0.0, 1.0, "initial_gap_m", "m")
        check_range(self.lateral_offset_m, -0.8, 0.8, "lateral_offset_m", "m")
        if self.windscreen_frame_stiffness_N_per_m is None and self.name == SEED_VEHICLE:
            object.__setattr__(self, "windscreen_frame_stiffness_N_per_m",
                               _calibrated("windscreen_frame_stiffness_N_per_m"))
        if self.friction_pedestrian_vehicle is None:
            if vehicle.friction_pedestrian_vehicle is None:
                raise HbexuInputError(f"vehicle {self.name!r} gives no friction_pedestrian_vehicle: set "
                                      f"vehicle.friction_pedestrian_vehicle")
            object.__setattr__(self, "friction_pedestrian_vehicle", vehicle.friction_pedestrian_vehicle)
        check_range(self.friction_pedestrian_vehicle, 0.0, 1.5, "friction_pedestrian_vehicle")
        if self.windscreen_frame_stiffness_N_per_m is not None:
            check_range(self.windscreen_frame_stiffness_N_per_m, 1e5, 1e9, "windscreen_frame_stiffness_N_per_m", "N/m")
        if self.windscreen_stiffness_N_per_m is not None:
            check_range(self.windscreen_stiffness_N_per_m, 1e4, 1e8, "windscreen_stiffness_N_per_m", "N/m")
        if self.windscreen_frame_from_m is not None:
            _, low, high = vehicle.zone_start_range("windscreen_frame")
            check_range(self.windscreen_frame_from_m, low, high, "windscreen_frame_from_m", "m")

    def geometry(self) -> VehicleGeometry:
        """The vehicle's front, with the windscreen zones changed where this configuration sets them (linear at
        the given stiffness; the frame zone starting at the given height)."""
        stiffness = {zone: value for zone, value in (("windscreen_frame", self.windscreen_frame_stiffness_N_per_m),
                                                     ("windscreen", self.windscreen_stiffness_N_per_m))
                     if value is not None}
        starts = {} if self.windscreen_frame_from_m is None else {"windscreen_frame": self.windscreen_frame_from_m}
        return load_vehicle(self.name).with_changes(stiffness, starts)


@dataclass(frozen=True)
class PedestrianConfig:
    """The pedestrian: stance (a posture name), the side that faces the van, stature (m) and mass (kg)."""

    stance: str = "standing"
    struck_side: str = "left"
    stature_m: float = 1.79
    mass_kg: float = 77.0

    def __post_init__(self) -> None:
        check_choice(self.stance, POSTURE_NAMES, "stance")
        check_choice(self.struck_side, ("left", "right"), "struck_side")
        check_range(self.stature_m, *STATURE_RANGE_M, "stature_m", "m")
        check_range(self.mass_kg, *MASS_RANGE_KG, "mass_kg", "kg")


def _restitution(key: str) -> float:
    from hbexu.contact.body import body_contact_data

    return body_contact_data().restitution[key]


@dataclass(frozen=True)
class ContactConfig:
    """Friction coefficients, coefficients of restitution (defaults: ``contact_regions.toml``, with sources),
    the friction regularisation speed, and factors on the forces of the body's loading curves (the head's
    and the rest's; 1: the curves as published).

    The force-penetration characteristics themselves are data (``contact_body_regions.csv`` for the body,
    the vehicle's zones, the road); the coefficients here are what a user or an uncertainty study varies.
    """

    friction_shoe_road: float = 0.6
    friction_body_road: float = 0.6
    friction_self_contact: float = field(default_factory=lambda: _self_friction())
    restitution_body_vehicle: float = field(default_factory=lambda: _restitution("body_vehicle"))
    restitution_head_vehicle: float = field(default_factory=lambda: _restitution("head_vehicle"))
    restitution_body_road: float = field(default_factory=lambda: _restitution("body_road"))
    restitution_foot_road: float = field(default_factory=lambda: _restitution("foot_road"))
    restitution_self_contact: float = field(default_factory=lambda: _restitution("self_contact"))
    friction_regularisation_m_s: float = 0.1
    body_curve_scale: float = 1.0
    head_curve_scale: float = 1.0

    def curve_scale(self, segment: str) -> float:
        """The factor on a segment's loading curve (the head's or the rest of the body's; the shoe sole on
        the road is not scaled)."""
        return self.head_curve_scale if segment == "head" else self.body_curve_scale

    def __post_init__(self) -> None:
        for label in ("friction_shoe_road", "friction_body_road", "friction_self_contact"):
            check_range(getattr(self, label), 0.0, 1.5, label)
        for label in ("restitution_body_vehicle", "restitution_head_vehicle", "restitution_body_road",
                      "restitution_foot_road", "restitution_self_contact"):
            check_range(getattr(self, label), 0.01, 1.0, label)
        check_range(self.friction_regularisation_m_s, 1e-4, 1.0, "friction_regularisation_m_s", "m/s")
        for label in ("body_curve_scale", "head_curve_scale"):
            check_range(getattr(self, label), 0.2, 5.0, label)


def _self_friction() -> float:
    from hbexu.contact.body import body_contact_data

    return body_contact_data().self_contact_friction


@dataclass(frozen=True)
class EventConfig:
    """How far the run goes: with ``to_rest``, until the body is at rest on the road (the vehicle impact, the
    flight or carry, the ground impact and the slide; ``solver.end_time_s`` is then the longest it may take),
    otherwise to ``solver.end_time_s``. ``rest_measure`` says what must have stopped
    (:data:`hbexu.scenarios.to_rest.REST_MEASURES`): ``body``, the whole-body CG (the slide has ended), or
    ``segments``, every segment's CG (the last limb has settled too)."""

    to_rest: bool = False
    rest_measure: str = "body"

    def __post_init__(self) -> None:
        from hbexu.scenarios.to_rest import REST_MEASURES

        check_choice(self.rest_measure, REST_MEASURES, "rest_measure")
        if self.rest_measure != "body" and not self.to_rest:
            raise HbexuInputError(f"rest_measure = {self.rest_measure!r} needs to_rest = true (a run "
                                  "without --to-rest ends at its end time)")


@dataclass(frozen=True)
class ImpactConfig:
    """Complete configuration of a pedestrian-vehicle run (the seed case by default: the flat-front van)."""

    vehicle: VehicleConfig = field(default_factory=VehicleConfig)
    pedestrian: PedestrianConfig = field(default_factory=PedestrianConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    event: EventConfig = field(default_factory=EventConfig)
    solver: SolverSettings = field(default_factory=lambda: SolverSettings(solver=DEFAULT_SOLVER, time_step_s=1e-4))

    def __post_init__(self) -> None:
        # sensors record at most once per step; the CFC 1000 head channel needs k * 1000 Hz below Nyquist
        if self.solver.time_step_s > MAX_TIME_STEP_S:
            raise HbexuInputError(
                f"solver: time_step_s must be at most {MAX_TIME_STEP_S:g} s for this model, got "
                f"{self.solver.time_step_s:g} s: its stiffest parts (penalty joints, contacts) are stepped stably "
                f"up to that, and converged (half the step changes the head peak by < 2 %) at 1e-4 s")
        interval = max(self.solver.time_step_s, 1.0 / self.solver.sample_rate_hz)
        if interval > MAX_SAMPLE_INTERVAL_S:
            raise HbexuInputError(
                f"solver: head channels would be sampled every {interval:g} s; CFC 1000 filtering needs at most "
                f"{MAX_SAMPLE_INTERVAL_S:g} s (SAE J211-1 recommends 1e-4 s): lower time_step_s or raise sample_rate_hz")
        # the 3 ms clip needs 3 ms of head acceleration (and a margin of two samples)
        shortest = MIN_HEAD_RECORD_S + 2 * interval
        if self.solver.end_time_s < shortest:
            raise HbexuInputError(f"solver: end_time_s must be >= {shortest:g} s (3 ms of head acceleration for the "
                                  f"3 ms clip, plus two samples), got {self.solver.end_time_s:g} s")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> "ImpactConfig":
        """Validate a nested mapping (sections vehicle, pedestrian, contact, event, solver)."""
        sections = {"vehicle": VehicleConfig, "pedestrian": PedestrianConfig, "contact": ContactConfig,
                    "event": EventConfig, "solver": SolverSettings}
        check_tables(data, sections)
        unknown = sorted(set(data) - set(sections))
        if unknown:
            raise HbexuInputError(f"unknown section(s) {unknown}; allowed: {list(sections)}")
        solver = dict(data.get("solver", {}))
        solver.setdefault("solver", DEFAULT_SOLVER)
        values = {name: section_from_mapping(kind, solver if name == "solver" else data.get(name), name)
                  for name, kind in sections.items()}
        return cls(**values)

    @classmethod
    def from_toml(cls, text: str, source: str = "configuration") -> "ImpactConfig":
        """Validate TOML text."""
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as error:
            raise HbexuInputError(f"{source}: not valid TOML: {error}") from None
        return cls.from_mapping(data)

    def replace(self, **sections: Mapping[str, Any]) -> "ImpactConfig":
        """A copy with some keys of some sections changed, e.g. ``replace(vehicle={"speed_kmh": 36})``. Another
        vehicle takes its own values of the keys that default to them (:data:`VEHICLE_OWN_KEYS`) unless given."""
        data = self.as_dict()
        for name, changes in sections.items():
            if name not in data:
                raise HbexuInputError(f"unknown section {name!r}; allowed: {list(data)}")
            if name == "vehicle" and changes.get("name", self.vehicle.name) != self.vehicle.name:
                for key in VEHICLE_OWN_KEYS:
                    data[name].pop(key)
            data[name].update(changes)
        return ImpactConfig.from_mapping(data)

    def as_dict(self) -> dict[str, dict[str, Any]]:
        """Plain nested values (what results store)."""
        return {"vehicle": asdict(self.vehicle), "pedestrian": asdict(self.pedestrian), "contact": asdict(self.contact),
                "event": asdict(self.event), "solver": self.solver.as_dict()}

    @property
    def formulation(self) -> Formulation:
        """The formulation the solver runs (:func:`hbexu.assembly.formulation.formulation_for`)."""
        return formulation_for(self.solver.solver)


#: what the generic pedestrian-vehicle scenario changes of the defaults: emergency braking (0.7 g, the level
#: accident reconstruction assumes for a braking car; engineering choice) so that the vehicle stops
GENERIC_VEHICLE_DEFAULTS = {"vehicle": {"deceleration_m_s2": 7.0}}


def scenario_config(scenario: str, mapping: Mapping[str, Any]) -> ImpactConfig:
    """The configuration of a pedestrian scenario from plain values: ``pedestrian-van`` is the seed case (its
    vehicle is the flat-front van, the defaults are the validation case's); ``pedestrian-vehicle`` needs a
    vehicle name (or file) and brakes at :data:`GENERIC_VEHICLE_DEFAULTS` unless configured. A run to rest
    without an end time runs at most ``default_end_time_s`` of ``event_to_rest.toml``."""
    from hbexu.scenarios.to_rest import rest_settings

    check_tables(mapping, tuple(mapping))
    data = {name: dict(values) for name, values in mapping.items()}
    vehicle = data.setdefault("vehicle", {})
    if scenario == "pedestrian-van":
        if vehicle.get("name", SEED_VEHICLE) != SEED_VEHICLE:
            raise HbexuInputError(f"pedestrian-van is the seed case with the {SEED_VEHICLE} vehicle, got vehicle "
                                  f"{vehicle['name']!r}: run other vehicles with hbexu simulate pedestrian-vehicle "
                                  f"--vehicle NAME")
    elif "name" not in vehicle:
        from hbexu.vehicles.catalog import vehicle_names

        raise HbexuInputError(f"pedestrian-vehicle needs a vehicle: --vehicle NAME (shipped: {list(vehicle_names())}) "
                              f"or a vehicle file, or name = ... in the [vehicle] table of --config")
    else:
        data["vehicle"] = {**GENERIC_VEHICLE_DEFAULTS["vehicle"], **vehicle}
    if data.get("event", {}).get("to_rest") is True and "end_time_s" not in data.get("solver", {}):
        data.setdefault("solver", {})["end_time_s"] = rest_settings().default_end_time_s
    return ImpactConfig.from_mapping(data)


@dataclass(frozen=True)
class ImpactSystem:
    """An assembled pedestrian-van system and what is needed to read it out.

    Attributes
    ----------
    model : HumanModel
        The pedestrian.
    van_body, van_node : Any
        Exudyn indices of the van.
    van_x0_m : float
        Initial x of the van reference point (foremost bumper point), global frame, m.
    sensors : Mapping[str, Any]
        Exudyn sensor index by channel name.
    joint_loads : Mapping[str, JointLoadSensors or PenaltyJointLoad]
        What gives each load cell's joint load (:data:`hbexu.scenarios.outputs.LOAD_CELLS`).
    recorder : StepRecorder
        Contact forces, energies, the hold's release, sampled after the steps.
    settled : SettledStance
        The stance the body starts from.
    release_time_s : float
        When the hold is released: first vehicle contact, from the geometry, s.
    vehicle_motion : VehicleMotion
        The van's imposed motion, as the formulation built it.
    """

    config: ImpactConfig
    model: HumanModel
    van_body: Any
    van_node: Any
    van_x0_m: float
    sensors: Mapping[str, Any]
    joint_loads: Mapping[str, Any]
    recorder: "StepRecorder"
    settled: "SettledStance"
    release_time_s: float
    vehicle_motion: VehicleMotion = field(repr=False)


def _heading(struck_side: str) -> float:
    """Body heading so that the struck side faces the approaching van (which travels in +x)."""
    return np.pi / 2 if struck_side == "left" else -np.pi / 2


def contact_switching(config: ImpactConfig) -> tuple[float, float, float, float]:
    """Margin (m), margin of the pairs with a fixed surface (the road, m), period (s) and the fastest closing
    speed (m/s) of the pair contacts' proximity switching for this vehicle speed: each margin covers 1.5 periods
    at its closing speed, the vehicle's speed plus the body's own motion (:data:`BODY_CLOSING_SPEED_M_S`), or
    on a fixed surface the body's motion alone."""
    from hbexu.contact.body import body_contact_data

    data = body_contact_data()
    period = data.switching_period_s
    closing = config.vehicle.speed_kmh * KMH_TO_M_S + BODY_CLOSING_SPEED_M_S
    return (max(data.switching_margin_m, 1.5 * closing * period),
            max(data.switching_fixed_surface_margin_m, 1.5 * BODY_CLOSING_SPEED_M_S * period), period, closing)


def release_time_s(config: ImpactConfig) -> float:
    """When the vehicle has closed the initial gap (x = v0 t - a t^2 / 2), s."""
    v0, a, gap = config.vehicle.speed_kmh * KMH_TO_M_S, config.vehicle.deceleration_m_s2, config.vehicle.initial_gap_m
    if a == 0:
        return gap / v0
    if v0**2 < 2 * a * gap:
        raise HbexuInputError(f"the vehicle stops ({v0:.2f} m/s braking at {a} m/s^2) before it closes the "
                              f"{gap} m gap")
    return (v0 - np.sqrt(v0**2 - 2 * a * gap)) / a


def build_pedestrian_van(mbs: Any, config: ImpactConfig,
                         report: Callable[[str], None] | None = None) -> ImpactSystem:
    """Add the pedestrian (settled on the road, posture held until first contact), the van, the road, all
    pair contacts and the sensors to ``mbs``."""
    import exudyn as exu
    from exudyn.itemInterface import MarkerBodyRigid, SensorBody, SensorNode

    from hbexu.assembly.hold import add_model_hold
    from hbexu.assembly.joint_loads import model_joint_load_sensors
    from hbexu.assembly.sensors import add_head_acceleration_sensor, add_segment_sensor
    from hbexu.contact.body import add_body_spheres, law_with_structure, self_contact_law
    from hbexu.contact.pairs import PairContacts, TriangleSurface
    from hbexu.contact.self_contact import self_contact_pairs
    from hbexu.scenarios.recorder import StepRecorder
    from hbexu.scenarios.road import add_road, add_road_pairs
    from hbexu.scenarios.settling import settle
    from hbexu.scenarios.to_rest import RestWatch

    pedestrian, contact = config.pedestrian, config.contact
    subject = make_subject(pedestrian.stature_m, pedestrian.mass_kg)
    posture = named_posture(pedestrian.stance, subject.joints)
    settled = settle(pedestrian.stature_m, pedestrian.mass_kg, pedestrian.stance, config.formulation,
                     config.solver.solver, config.solver.time_step_s, contact.friction_shoe_road,
                     contact.restitution_foot_road, contact.friction_regularisation_m_s)
    poses, support_rest = settled.placed((0.0, -config.vehicle.lateral_offset_m), _heading(pedestrian.struck_side))
    model = build_model(mbs, subject, posture, formulation=config.formulation, poses=poses)
    hold = add_model_hold(mbs, model, support_rest)

    margin, fixed_margin, period, closing = contact_switching(config)
    pairs = PairContacts(mbs, margin, period, contact.friction_regularisation_m_s, closing, settled.contact_data,
                         reference_speed_m_s=config.vehicle.speed_kmh * KMH_TO_M_S, fixed_margin_m=fixed_margin)
    spheres = add_body_spheres(mbs, model.bodies, model.nodes, {n: s.mass_kg for n, s in subject.segments.items()},
                               contact_spheres(subject))
    _, ground_marker, road = add_road(mbs)
    add_road_pairs(pairs, spheres, road, contact.friction_shoe_road, contact.friction_body_road,
                   contact.restitution_foot_road, contact.restitution_body_road, contact.curve_scale)

    # van: placed so that its front (the profile at each sphere's height) is initial_gap_m from the nearest
    # body sphere along the direction of travel
    geometry = config.vehicle.geometry()
    low, high = geometry.profile_m[0, 1], geometry.profile_m[-1, 1]
    clearances = []
    for name, segment_spheres in spheres.items():
        for sphere in segment_spheres:
            centre = poses[name].point(sphere.centre_local_m)
            if low <= centre[2] <= high:
                clearances.append(centre[0] - sphere.radius_m - geometry.front_x_m(float(centre[2])))
    x0 = min(clearances) - config.vehicle.initial_gap_m
    motion = config.formulation.add_vehicle_motion(mbs, ground_marker, x0, config.vehicle.speed_kmh * KMH_TO_M_S,
                                                   config.vehicle.deceleration_m_s2, name="van")
    van_node, van_body = motion.node, motion.body
    van_marker = mbs.AddMarker(MarkerBodyRigid(name="van_marker", bodyNumber=van_body, localPosition=[0, 0, 0]))
    from hbexu.contact.body import body_contact_data

    data = body_contact_data()
    bottoming = (data.bottoming_fraction, data.bottoming_stiffness_N_per_m)
    for region, (triangles, edges) in contact_triangles(geometry).items():
        surface = TriangleSurface(region, van_marker, van_node, triangles, edges)
        zone = geometry.zones[region].curve
        for name, segment_spheres in spheres.items():
            head = name == "head"
            law = law_with_structure(name, zone, contact.restitution_head_vehicle if head else
                                     contact.restitution_body_vehicle, config.vehicle.friction_pedestrian_vehicle,
                                     contact.curve_scale(name))
            for sphere in segment_spheres:
                pairs.add_sphere_surface(sphere, surface, law, "head_vehicle" if head else "body_vehicle", bottoming)

    for pair in self_contact_pairs(subject, contact_spheres(subject), poses):
        law = self_contact_law(pair.segment_a, pair.segment_b, contact.restitution_self_contact,
                               contact.friction_self_contact,
                               (contact.curve_scale(pair.segment_a), contact.curve_scale(pair.segment_b)))
        group = "head_self" if "head" in (pair.segment_a, pair.segment_b) else "body_self"
        pairs.add_sphere_pair(spheres[pair.segment_a][pair.index_a], spheres[pair.segment_b][pair.index_b], law, group)
    pairs.finish()

    # the fewest and cheapest sensors (each is evaluated at every sample): the segments' node coordinates give
    # their poses, the global CG accelerations and the head's body-frame angular velocity the rest (their other
    # frame is a rotation in the post-processing, hbexu.scenarios.impact.collect_channels)
    sensors = {"head_acceleration": add_head_acceleration_sensor(mbs, model)}
    for segment in ACCELEROMETERS:
        if segment != "head":
            sensors[f"{segment}_acceleration"] = add_segment_sensor(mbs, model, segment, "acceleration")
    sensors["head_angular_velocity_local"] = add_segment_sensor(mbs, model, "head", "angular_velocity_local")
    for name in subject.segments:
        sensors[f"{name}_coordinates"] = mbs.AddSensor(SensorNode(
            name=f"{name}_coordinates", nodeNumber=model.nodes[name], storeInternal=True, writeToFile=False,
            outputVariableType=exu.OutputVariableType.Coordinates))
    for quantity, variable in (("position", exu.OutputVariableType.Position),
                               ("velocity", exu.OutputVariableType.Velocity),
                               ("acceleration", exu.OutputVariableType.Acceleration)):
        sensors[f"vehicle_{quantity}"] = mbs.AddSensor(SensorBody(
            name=f"vehicle_{quantity}", bodyNumber=van_body, storeInternal=True, writeToFile=False,
            outputVariableType=variable))

    loads = {cell.joint: model_joint_load_sensors(mbs, model, cell.joint) for cell in LOAD_CELLS}

    # the hold is released at the first channel sample at or after first contact
    release = config.solver.sample_step_at_or_after(release_time_s(config)) * config.solver.time_step_s
    recorder = StepRecorder(pairs, model.nodes, {n: s.mass_kg for n, s in subject.segments.items()},
                            {n: s.inertia_kg_m2 for n, s in subject.segments.items()}, -model.gravity_m_s2[2],
                            period_s=period, hold=hold, release_time_s=release, vehicle_node=van_node,
                            end_time_s=config.solver.end_time_s, report=report,
                            vehicle_force_from_pairs=not motion.balance_gives_force,
                            time_step_s=config.solver.time_step_s,
                            rest_watch=RestWatch(release, measure=config.event.rest_measure)
                            if config.event.to_rest else None)
    mbs.Assemble()
    pairs.update(0.0, force=True)
    recorder.sample(mbs, 0.0)
    recorder.vehicle_work = motion.work_on_body(pairs.states)
    return ImpactSystem(config=config, model=model, van_body=van_body, van_node=van_node, van_x0_m=x0,
                        sensors=MappingProxyType(sensors), joint_loads=MappingProxyType(loads),
                        recorder=recorder, settled=settled,
                        release_time_s=release, vehicle_motion=motion)
