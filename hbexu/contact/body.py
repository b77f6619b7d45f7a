"""The body's contact characteristics: which curve each segment has, and the laws of its pairings with
a vehicle zone, the road and another segment (``hbexu/data/contact_regions.toml``)."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np

from hbexu.bodies.segments import side_free_name
from hbexu.contact.laws import ContactLaw, LoadingCurve, contact_law, linear_curve
from hbexu.contact.pairs import MAX_ONSET_FRACTION, Sphere
from hbexu.contact.spheres import ContactSphere
from hbexu.data import data_text, read_table
from hbexu.errors import HbexuInputError

CONTACT_FILE = "contact_regions.toml"
RESTITUTION_KEYS = ("body_vehicle", "head_vehicle", "body_road", "foot_road", "self_contact")


@lru_cache(maxsize=None)
def loading_curves() -> Mapping[str, LoadingCurve]:
    """The body-region loading curves of ``contact_body_regions.csv`` by region name."""
    curves = {}
    for row in read_table("contact_body_regions.csv"):
        pairs = [pair.split(":") for pair in row["penetration_mm_force_kN_pairs"].split()]
        try:
            penetration = np.array([float(p) for p, _ in pairs]) * 1e-3
            force = np.array([float(f) for _, f in pairs]) * 1e3
        except ValueError:
            raise HbexuInputError(f"contact_body_regions.csv: region {row['region']!r}: pairs must be "
                                  f"'penetration_mm:force_kN', got {row['penetration_mm_force_kN_pairs']!r}") from None
        curves[row["region"]] = LoadingCurve(row["region"], penetration, force)
    return MappingProxyType(curves)


@dataclass(frozen=True)
class BodyContactData:
    """The shipped body contact table.

    Attributes
    ----------
    segment_curve : Mapping[str, str]
        Loading curve of each segment kind (``head``, ``upper_leg``, ...).
    foot_road_curve : str
        Curve of the shoe sole on the road.
    road_stiffness_N_per_m : float
        The road surface, in series with the body, N/m.
    restitution : Mapping[str, float]
        Default coefficients of restitution by pairing (:data:`RESTITUTION_KEYS`).
    self_contact_friction : float
        Friction coefficient of segment on segment.
    switching_period_s, switching_margin_m, switching_fixed_surface_margin_m : float
        Proximity switching of the pair contacts (the last for pairs with a surface fixed in space).
    bottoming_fraction, bottoming_stiffness_N_per_m : float
        Where (a fraction of the sphere's radius) and how much a sphere's contact with a vehicle surface
        stiffens so that its centre never crosses the surface (a numerical stop; see the data file).
    """

    segment_curve: Mapping[str, str]
    foot_road_curve: str
    road_stiffness_N_per_m: float
    restitution: Mapping[str, float]
    self_contact_friction: float
    switching_period_s: float
    switching_margin_m: float
    switching_fixed_surface_margin_m: float
    bottoming_fraction: float
    bottoming_stiffness_N_per_m: float


@lru_cache(maxsize=None)
def body_contact_data() -> BodyContactData:
    """The validated ``contact_regions.toml``."""
    table = tomllib.loads(data_text(CONTACT_FILE))
    curves = loading_curves()
    for kind, region in {**table["segments"], "road foot": table["road"]["foot"]}.items():
        if region not in curves:
            raise HbexuInputError(f"{CONTACT_FILE}: {kind}: unknown curve {region!r}; known: {sorted(curves)}")
    restitution = {key: float(table["restitution"][key]) for key in RESTITUTION_KEYS}
    for key, value in restitution.items():
        if not 0 < value <= 1:
            raise HbexuInputError(f"{CONTACT_FILE}: restitution.{key} must be in (0, 1], got {value}")
    fraction = float(table["bottoming"]["fraction"])
    if not 0 < fraction <= MAX_ONSET_FRACTION:
        raise HbexuInputError(f"{CONTACT_FILE}: bottoming.fraction must be in (0, {MAX_ONSET_FRACTION:g}] (the deepest "
                              f"layer onset the pair contacts take), got {fraction}")
    return BodyContactData(
        segment_curve=MappingProxyType(dict(table["segments"])), foot_road_curve=table["road"]["foot"],
        road_stiffness_N_per_m=float(table["road"]["stiffness_N_per_m"]),
        restitution=MappingProxyType(restitution), self_contact_friction=float(table["friction"]["self_contact"]),
        switching_period_s=float(table["switching"]["period_s"]),
        switching_margin_m=float(table["switching"]["margin_m"]),
        switching_fixed_surface_margin_m=float(table["switching"]["fixed_surface_margin_m"]),
        bottoming_fraction=fraction,
        bottoming_stiffness_N_per_m=float(table["bottoming"]["stiffness_N_per_m"]))


@lru_cache(maxsize=None)
def segment_curve(segment: str, scale: float = 1.0) -> LoadingCurve:
    """The loading curve of a segment (by its side-free kind), its forces times ``scale``."""
    curve = loading_curves()[body_contact_data().segment_curve[side_free_name(segment)]]
    return curve if scale == 1.0 else curve.scaled(scale)


#: segment on segment: at most two layers for the two curves in series (the pairs are many; the softer side
#: governs and the fit error is reported by the law)
SELF_CONTACT_LAYERS = 2


@lru_cache(maxsize=4096)
def _law(curves: tuple[LoadingCurve, ...], restitution: float, friction: float, max_layers: int = 3) -> ContactLaw:
    return contact_law(curves, restitution, friction, max_layers)


def law_with_structure(segment: str, structure: LoadingCurve, restitution: float, friction: float,
                       scale: float = 1.0) -> ContactLaw:
    """A segment (its curve times ``scale``) against a structure (a vehicle zone) given by its own curve."""
    return _law((segment_curve(segment, scale), structure), restitution, friction)


def road_law(segment: str, restitution: float, friction: float, scale: float = 1.0) -> ContactLaw:
    """A segment on the road: the shoe sole for the feet, the segment's curve (times ``scale``) otherwise, the
    rigid road in series."""
    data = body_contact_data()
    foot = side_free_name(segment) == "foot"
    body = loading_curves()[data.foot_road_curve] if foot else segment_curve(segment, scale)
    return _law((body, linear_curve("road", data.road_stiffness_N_per_m)), restitution, friction)


def self_contact_law(segment_a: str, segment_b: str, restitution: float, friction: float,
                     scales: tuple[float, float] = (1.0, 1.0)) -> ContactLaw:
    """Two segments pressed together: both curves (times their ``scales``) in series."""
    return _law((segment_curve(segment_a, scales[0]), segment_curve(segment_b, scales[1])), restitution, friction,
                SELF_CONTACT_LAYERS)


def add_body_spheres(mbs: Any, bodies: Mapping[str, Any], nodes: Mapping[str, Any], masses_kg: Mapping[str, float],
                     spheres: Mapping[str, tuple[ContactSphere, ...]], prefix: str = "") -> dict[str, tuple[Sphere, ...]]:
    """A rigid-body marker at every contact sphere's centre; the spheres as the pair contacts see them."""
    from exudyn.itemInterface import MarkerBodyRigid

    result = {}
    for name, segment_spheres in spheres.items():
        items = []
        for index, sphere in enumerate(segment_spheres):
            marker = mbs.AddMarker(MarkerBodyRigid(name=f"{prefix}{name}_contact_sphere_{index}",
                                                   bodyNumber=bodies[name], localPosition=list(sphere.centre_m)))
            items.append(Sphere(name, sphere.region, nodes[name], marker, sphere.centre_m, sphere.radius_m,
                                masses_kg[name]))
        result[name] = tuple(items)
    return result
