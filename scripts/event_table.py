"""The whole event to rest with every shipped vehicle at 28 and 40 km/h: trajectory, the vehicle and the
ground impact of the head, throw distance and rest, as a Markdown table (the README's table).

    python scripts/event_table.py [--speeds 28 40] [--quick] [--lateral-offset-m 1e-6]

``--quick`` runs one vehicle at one speed (what the tests run). ``--lateral-offset-m`` places the pedestrian that
far to the side (``vehicle.lateral_offset_m``): a micrometre shows how much of the ground impact is chaos.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Sequence

HEADER = ("vehicle", "km/h", "trajectory", "head strikes", "vehicle phase: head peak / HIC15", "head ground impact",
          "ground: head peak / HIC15", "throw", "at rest after T0", "simulated in wall")


def row(vehicle: str, speed_kmh: float, lateral_offset_m: float = 0.0) -> tuple[str, ...]:
    """One vehicle at one speed, to rest (the pedestrian-vehicle scenario's defaults otherwise)."""
    from hbexu.scenarios.impact import simulate_pedestrian_van
    from hbexu.scenarios.pedestrian_van import scenario_config

    config = scenario_config("pedestrian-vehicle", {
        "vehicle": {"name": vehicle, "speed_kmh": speed_kmh, "lateral_offset_m": lateral_offset_m},
        "event": {"to_rest": True}})
    started = time.perf_counter()
    result = simulate_pedestrian_van(config)
    wall = time.perf_counter() - started
    if result.error:
        return (vehicle, f"{speed_kmh:g}", f"failed: {result.error}", *[""] * (len(HEADER) - 3))
    m = result.metrics
    ground, ground_criteria = "none", "-"
    if m["ground_impact_time_s"] is not None:
        ground = f"{m['ground_impact_time_s']:.2f} s, {m['ground_impact_head_speed_m_s']:.1f} m/s"
        ground_criteria = f"{m['ground_impact_head_acceleration_peak_cfc1000_g']:.0f} g / {m['ground_impact_hic15']:.0f}"
    return (vehicle, f"{speed_kmh:g}", m["trajectory_class"], m["head_strike_region"] or "-",
            f"{m['head_acceleration_peak_cfc1000_g']:.0f} g / {m['hic15']:.0f}", ground, ground_criteria,
            f"{m['throw_distance_m']:.2f} m", f"{m['rest_time_s']:.2f} s" if m["at_rest"] else "not at rest",
            f"{result.info.end_time_s:.2f} s in {wall:.1f} s")


def main(argv: Sequence[str] | None = None) -> int:
    from hbexu.vehicles.catalog import vehicle_names

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=float, nargs="+", default=[28.0, 40.0], help="impact speeds, km/h")
    parser.add_argument("--quick", action="store_true", help="the family car at 28 km/h only")
    parser.add_argument("--lateral-offset-m", type=float, default=0.0, help="pedestrian placed this far to the "
                        "side, m (0)")
    args = parser.parse_args(argv)
    runs = [("family_car", 28.0)] if args.quick else [(v, s) for s in args.speeds for v in vehicle_names()]
    print("| " + " | ".join(HEADER) + " |")
    print("|" + "---|" * len(HEADER))
    for vehicle, speed in runs:
        print("| " + " | ".join(row(vehicle, speed, args.lateral_offset_m)) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
