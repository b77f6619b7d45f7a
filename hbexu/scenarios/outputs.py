"""What a pedestrian-van run records and writes: every channel with its unit, frame and meaning, the channel
frequency class (CFC) engineers read it at, its ISO-MME (ISO/TS 13499) code, and the joints whose loads are
recorded like load cells.

One declaration serves the sensors (:mod:`hbexu.scenarios.pedestrian_van`), the channel metadata of
``results.json`` and ``channels.npz`` (:func:`channel_metadata`), the ISO-MME export and the comparison with a
test (:mod:`hbexu.exchange`).

Frames: *global* is x along the vehicle's travel, y to its left, z up; *vehicle* is the vehicle frame (origin
on the road below the vehicle's foremost bumper point, axes parallel to the global ones); a segment's *J211* frame is x
forward, y right, z down, turning with the segment (:mod:`hbexu.analysis.j211`). Every time axis runs from
time zero, first vehicle contact (:mod:`hbexu.scenarios.time_zero`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType
from typing import Any, Mapping

from hbexu.errors import HbexuInputError
from hbexu.units import STANDARD_GRAVITY_M_S2 as G_M_S2

FRAMES = {
    "global": "global axes: x along the vehicle's travel, y to its left, z up",
    "vehicle": "vehicle frame: origin on the road below the vehicle's foremost bumper point, x along its travel, y left, "
               "z up",
    "scalar": "no frame (a scalar)",
    "joint": "joint frame (the parent's standing frame): rotation vector of the child relative to the parent",
}


def j211_frame(segment: str) -> str:
    """The description of a segment's SAE J211 frame."""
    return f"{segment} SAE J211 frame: x forward, y to the right, z down, turning with the {segment}"


@dataclass(frozen=True)
class LoadCell:
    """A joint whose load is recorded as a load cell there reads it (SAE J211 signs).

    Attributes
    ----------
    joint : str
        The model's joint.
    name : str
        The load cell's name, e.g. ``"upper_neck"``.
    segment : str
        The segment whose J211 frame the load is expressed in.
    parent_is_below : bool
        Whether the joint's parent segment lies below its child in the standing body (neck, trunk): the load is
        then the parent's on the child, else (knees) the child's on the parent — always the part below on the
        part above, as a J211 load cell reads.
    where : str
        Where the load acts.
    """

    joint: str
    name: str
    segment: str
    parent_is_below: bool
    where: str


LOAD_CELLS = (
    LoadCell("head_neck", "upper_neck", "head", True, "head-neck joint centre (occipital condyles)"),
    LoadCell("lower_neck", "lower_neck", "neck", True, "neck-thorax joint centre (C7-T1)"),
    LoadCell("lumbar", "lumbar", "abdomen", True, "pelvis-abdomen joint centre (lumbar spine)"),
    LoadCell("right_knee", "right_knee", "right_lower_leg", False, "right knee joint centre"),
    LoadCell("left_knee", "left_knee", "left_lower_leg", False, "left knee joint centre"),
)
#: segments whose CG acceleration is recorded in their J211 frame
ACCELEROMETERS = ("head", "thorax", "pelvis")


@dataclass(frozen=True)
class IsoMmeExport:
    """How a channel is written to ISO-MME: code parts, the filter applied and the unit written.

    ``components`` are the ISO directions of the channel's columns (X, Y, Z; a scalar channel has one); with
    ``resultant`` an R channel is added. ``scale`` converts the channel's unit to ``unit``; ``axes`` turns
    vehicle-frame vectors into the vehicle's J211 axes (x forward, y right, z down)."""

    main_location: str
    fine_location_1: str
    dimension: str
    cfc: int | None
    unit: str
    scale: float = 1.0
    resultant: bool = False
    test_object: str = "D"
    position: str = "0"
    dummy: str = "VH"
    components: tuple[str, ...] = ("X", "Y", "Z")
    axes: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass(frozen=True)
class ChannelInfo:
    """One channel's metadata: name, unit, frame (a key of :data:`FRAMES` or a J211 frame), what it is, the CFC
    it is read at (None: not filtered for criteria), and its ISO-MME exports."""

    name: str
    unit: str
    frame: str
    description: str
    cfc: int | None = None
    exports: tuple[IsoMmeExport, ...] = ()

    def document(self) -> dict[str, Any]:
        """JSON-ready metadata."""
        return {"unit": self.unit, "frame": FRAMES.get(self.frame, self.frame), "description": self.description,
                "cfc": self.cfc, "iso_mme": [_code_pattern(export) for export in self.exports]}


def _code_pattern(export: IsoMmeExport) -> str:
    from hbexu.analysis import filter_class_letter

    directions = "".join(export.components) + ("R" if export.resultant else "")
    return (f"{export.test_object}{export.position}{export.main_location}{export.fine_location_1}00{export.dummy}"
            f"{export.dimension}[{directions}]{filter_class_letter(export.cfc)}")


_VEHICLE_J211 = (1.0, -1.0, -1.0)


def _acceleration(segment: str, cfc: int, location: str, raw_export: bool = False) -> tuple[ChannelInfo, ...]:
    exports = [IsoMmeExport(location, "00", "AC", cfc, "g", 1.0 / G_M_S2, resultant=True)]
    if raw_export:
        exports.insert(0, IsoMmeExport(location, "00", "AC", None, "g", 1.0 / G_M_S2, resultant=True))
    where = "CG" if segment == "head" else "CG (the segment origin)"
    return (
        ChannelInfo(f"{segment}_acceleration_global", "m/s^2", "global",
                    f"{segment} {where} acceleration, kinematic (no gravity)", cfc),
        ChannelInfo(f"{segment}_acceleration_j211", "m/s^2", j211_frame(segment),
                    f"{segment} {where} acceleration, kinematic (no gravity: the second derivative of the position)",
                    cfc, tuple(exports)),
        ChannelInfo(f"{segment}_accelerometer_j211", "m/s^2", j211_frame(segment),
                    f"what an accelerometer at the {segment} {where} reads: the specific force a - g (-9.80665 m/s^2 "
                    "along z at rest upright)", cfc),
    )


def _load_cell(cell: LoadCell) -> tuple[ChannelInfo, ...]:
    side = {"right_knee": "RI", "left_knee": "LE"}.get(cell.name, "00")
    location = {"upper_neck": ("NECK", "UP"), "lower_neck": ("NECK", "LO"), "lumbar": ("LUSP", "00")}.get(
        cell.name, ("KNEE", side))
    force_cfc = 1000 if "neck" in cell.name else 600
    whom = "the part below on the part above (SAE J211 load-cell sign: tension +Fz)"
    return (
        ChannelInfo(f"{cell.name}_force_j211", "N", j211_frame(cell.segment),
                    f"{cell.name.replace('_', ' ')} force at the {cell.where}: {whom}", force_cfc,
                    (IsoMmeExport(location[0], location[1], "FO", force_cfc, "N"),)),
        ChannelInfo(f"{cell.name}_moment_j211", "N m", j211_frame(cell.segment),
                    f"{cell.name.replace('_', ' ')} moment about the {cell.where}: {whom}" +
                    ("; My > 0 flexion" if "neck" in cell.name else "; Mx: lateral (valgus-varus) bending, "
                                                                       "Mz: torsion, My: flexion"), 600,
                    (IsoMmeExport(location[0], location[1], "MO", 600, "Nm"),)),
    )


def _catalogue(joint_names: tuple[str, ...]) -> dict[str, ChannelInfo]:
    infos: list[ChannelInfo] = [
        *_acceleration("head", 1000, "HEAD", raw_export=True),
        *_acceleration("thorax", 180, "CHST"),
        *_acceleration("pelvis", 1000, "PELV"),
        ChannelInfo("head_acceleration_global_g", "g", "global", "head CG acceleration, kinematic, in g (raw)"),
        ChannelInfo("head_acceleration_global_cfc1000_g", "g", "global",
                    "head CG acceleration, kinematic, in g, each component CFC 1000", 1000),
        ChannelInfo("head_acceleration_j211_cfc1000_g", "g", j211_frame("head"),
                    "head CG acceleration, kinematic, in g, each component CFC 1000", 1000),
        ChannelInfo("head_acceleration_resultant_g", "g", "scalar", "resultant head CG acceleration, kinematic, raw"),
        ChannelInfo("head_acceleration_cfc1000_resultant_g", "g", "scalar",
                    "resultant of the CFC 1000 head CG acceleration components (the validation signal)", 1000),
        ChannelInfo("head_angular_velocity_global", "rad/s", "global", "head angular velocity"),
        ChannelInfo("head_angular_velocity_j211", "rad/s", j211_frame("head"),
                    "head angular velocity (for BrIC: filtered CFC 60 there)", 1000,
                    (IsoMmeExport("HEAD", "00", "AV", 1000, "rad/s"),)),
        *(info for cell in LOAD_CELLS for info in _load_cell(cell)),
        ChannelInfo("vehicle_position_x", "m", "global", "vehicle reference point (foremost bumper point) x", None,
                    (IsoMmeExport("VEHC", "00", "DS", None, "m", test_object="1", dummy="00", components=("X",)),)),
        ChannelInfo("vehicle_speed", "m/s", "global", "vehicle speed along x", None,
                    (IsoMmeExport("VEHC", "00", "VE", None, "m/s", test_object="1", dummy="00", components=("X",)),)),
        ChannelInfo("head_velocity_relative_to_vehicle", "m/s", "vehicle", "head CG velocity relative to the vehicle"),
        ChannelInfo("head_sphere_relative_to_vehicle", "m", "vehicle",
                    "centre of the head's contact sphere relative to the vehicle"),
        ChannelInfo("head_contact_force_global", "N", "global",
                    "all contact forces on the head, from its Newton-Euler balance: m a - m g - neck force"),
        ChannelInfo("head_contact_force_resultant", "N", "scalar", "resultant of head_contact_force_global"),
        ChannelInfo("head_vehicle_contact_force_global", "N", "global",
                    "head-vehicle pair forces on the head, sampled with the pair switching (1 kHz), interpolated"),
        ChannelInfo("body_contact_force_global", "N", "global", "every vehicle contact force on the body (head included)"),
        ChannelInfo("road_contact_force_global", "N", "global", "every road contact force on the body"),
        ChannelInfo("head_road_contact_force_global", "N", "global",
                    "head-road pair forces on the head, sampled with the pair switching (1 kHz), interpolated"),
        ChannelInfo("body_kinetic_energy", "J", "scalar", "kinetic energy of the body (sampled at 1 kHz, interpolated)"),
        ChannelInfo("body_potential_energy", "J", "scalar", "potential energy of the body (sampled at 1 kHz, interpolated)"),
    ]
    location = {"head": "HEAD", "thorax": "CHST", "pelvis": "PELV"}
    for segment in ACCELEROMETERS:
        infos.append(ChannelInfo(
            f"{segment}_position_relative_to_vehicle", "m", "vehicle", f"{segment} CG position relative to the vehicle "
            "(ISO-MME: in the vehicle's J211 axes, x forward, y right, z down)", None,
            (IsoMmeExport(location[segment], "00", "DS", None, "m", axes=_VEHICLE_J211),)))
    for joint in joint_names:
        infos.append(ChannelInfo(f"{joint}_angle", "rad", "joint", f"{joint.replace('_', ' ')} joint angle"))
    return {info.name: info for info in infos}


@lru_cache(maxsize=1)
def channel_catalogue() -> Mapping[str, ChannelInfo]:
    """Every channel a pedestrian-van run may write, by name (read-only)."""
    from hbexu.joints.specs import JOINT_NAMES

    return MappingProxyType(_catalogue(JOINT_NAMES))


def channel_info(name: str) -> ChannelInfo:
    """The metadata of channel ``name``."""
    catalogue = channel_catalogue()
    if name not in catalogue:
        raise HbexuInputError(f"unknown channel {name!r}; known: {sorted(catalogue)}")
    return catalogue[name]


def channel_metadata(names: Mapping[str, Any] | list[str]) -> dict[str, dict[str, Any]]:
    """JSON-ready metadata of the named channels (``results.json`` key ``channels``)."""
    catalogue = channel_catalogue()
    return {name: catalogue[name].document() for name in names if name in catalogue}
