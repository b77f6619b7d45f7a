"""The shipped vehicles, by name, and vehicle files of one's own.

``flat_front_van`` is the seed paper's van (``hbexu/data/van_flat_front.toml``); the four generic fronts
(``hbexu/data/vehicles/``) are hbexu's engineering choices in the spirit of the Euro NCAP generic vehicles
(family car, SUV, MPV, roadster), not copies of them (see their README).
"""

from __future__ import annotations

import tomllib
from functools import lru_cache
from pathlib import Path
from typing import Any

from hbexu.data import data_text
from hbexu.errors import HbexuInputError
from hbexu.vehicles.profile import VehicleGeometry, vehicle_from_mapping

#: catalogue name -> shipped file (in hbexu/data)
VEHICLE_FILES = {
    "flat_front_van": "van_flat_front.toml",
    "family_car": "vehicles/generic_family_car.toml",
    "suv": "vehicles/generic_suv.toml",
    "mpv": "vehicles/generic_mpv.toml",
    "roadster": "vehicles/generic_roadster.toml",
}
SEED_VEHICLE = "flat_front_van"


def vehicle_names() -> tuple[str, ...]:
    """The shipped vehicles' names."""
    return tuple(VEHICLE_FILES)


def _first_source_line(text: str) -> str:
    for line in text.splitlines():
        if line.startswith("# source:"):
            return line.removeprefix("# source:").strip()
    return ""


@lru_cache(maxsize=None)
def load_vehicle(name_or_path: str = SEED_VEHICLE) -> VehicleGeometry:
    """A shipped vehicle by name, or a vehicle file (TOML, the format of ``hbexu/data/vehicles/README.md``)."""
    from hbexu.files import read_text_file

    if name_or_path in VEHICLE_FILES:
        text, name = data_text(VEHICLE_FILES[name_or_path]), name_or_path
    elif name_or_path.endswith(".toml") or "/" in name_or_path:
        text, name = read_text_file(name_or_path, "vehicle file"), str(Path(name_or_path))
    else:
        raise HbexuInputError(f"unknown vehicle {name_or_path!r}; shipped: {list(VEHICLE_FILES)}, or a .toml file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise HbexuInputError(f"vehicle {name!r} is not valid TOML: {error}") from None
    data.setdefault("source", _first_source_line(text))
    return vehicle_from_mapping(data, name, kind=name)


def vehicle_summary(name_or_path: str) -> dict[str, Any]:
    """What ``hbexu vehicles`` lists of a vehicle: name, kind, the heights of its bumper top, leading edge and
    roof (m), its windscreen's angle from the horizontal (deg), width (m), friction, and its source."""
    vehicle = load_vehicle(name_or_path)
    points, regions = vehicle.profile_m, vehicle.point_regions
    bumper = [i for i, region in enumerate(regions) if region == "bumper"]
    return {"name": vehicle.name, "kind": vehicle.kind, "verified": vehicle.verified,
            "bumper_top_m": float(points[bumper[-1] + 1, 1]) if bumper and bumper[-1] + 1 < len(points) else None,
            "leading_edge_height_m": vehicle.leading_edge_height_m(),
            "windscreen_angle_deg": vehicle.zone_angle_deg("windscreen") if "windscreen" in regions else None,
            "roof_height_m": float(points[-1, 1]), "width_m": vehicle.width_m,
            "friction": vehicle.friction_pedestrian_vehicle, "source": vehicle.source}
