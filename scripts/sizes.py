"""Every pedestrian size with the default settings: head peak, strike region, projection, settling and
step-size convergence, as a Markdown table (the README's table).

    python scripts/sizes.py [--out sizes.md] [--quick]

The subjects pedestrian-safety work uses: about a 5th-percentile female (1.52 m, 50 kg), 1.60 m / 60 kg,
the seed's 1.79 m / 77 kg, a 95th-percentile male (1.90 m, 100 kg) and 1.95 m / 110 kg; both stances; the
smallest and the tallest struck from both sides. Each case runs again at half the time step.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

SUBJECTS = ((1.52, 50.0), (1.60, 60.0), (1.79, 77.0), (1.90, 100.0), (1.95, 110.0))
STANCES = ("standing", "walking_mid_stance")
HEADER = ("stature, mass", "stance", "struck side", "head peak CFC 1000", "time from T0", "strikes", "strike height",
          "HIC15", "Nij", "BrIC", "knee bending", "projection / van speed", "road force / weight at contact",
          "fastest segment at contact", "half step: peak change")


def cases(quick: bool) -> list[tuple[float, float, str, str]]:
    if quick:
        return [(1.52, 50.0, "standing", "left")]
    both_sides = {SUBJECTS[0], SUBJECTS[-1]}
    return [(stature, mass, stance, side) for stature, mass in SUBJECTS for stance in STANCES
            for side in (("left", "right") if (stature, mass) in both_sides else ("left",))]


def row(stature: float, mass: float, stance: str, side: str, end_time_s: float) -> tuple[str, ...]:
    from hbexu.scenarios.impact import simulate_pedestrian_van
    from hbexu.scenarios.pedestrian_van import ImpactConfig

    config = ImpactConfig().replace(pedestrian={"stature_m": stature, "mass_kg": mass, "stance": stance,
                                                "struck_side": side}, solver={"end_time_s": end_time_s})
    result = simulate_pedestrian_van(config)
    label = (f"{stature:.2f} m, {mass:.0f} kg", stance.replace("_", " "), side)
    if result.error:
        return label + (f"FAILED: {result.error}",) + ("",) * (len(HEADER) - 4)
    half = simulate_pedestrian_van(config.replace(solver={"time_step_s": config.solver.time_step_s / 2}))
    m = result.metrics
    peak = m["head_acceleration_peak_cfc1000_g"]
    change = "FAILED" if half.error else f"{half.metrics['head_acceleration_peak_cfc1000_g'] / peak - 1:+.2%}"
    projection = m.get("projection_speed_ratio_to_impact_speed")
    return label + (f"{peak:.0f} g", f"{m['head_acceleration_peak_cfc1000_time_s'] * 1e3:.1f} ms",
                    str(m.get("head_strike_region", "nothing")).replace("_", " "),
                    f"{m['head_strike_height_m']:.2f} m" if "head_strike_height_m" in m else "",
                    f"{m['hic15']:.0f}", f"{m['nij_max']:.2f}", f"{m['bric']:.2f}",
                    f"{m['knee_bending_moment_peak_Nm']:.0f} N m",
                    f"{projection:.2f}" if projection is not None else "",
                    f"{m['first_contact_road_force_ratio_to_weight']:.4f}",
                    f"{m['first_contact_max_segment_speed_m_s'] * 1e3:.2f} mm/s", change)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="also write the table to this Markdown file")
    parser.add_argument("--quick", action="store_true", help="the smallest subject only, 0.12 s (for CI)")
    args = parser.parse_args(argv)
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    print(lines[0], lines[1], sep="\n", flush=True)
    for case in cases(args.quick):
        lines.append("| " + " | ".join(row(*case, end_time_s=0.12 if args.quick else 0.3)) + " |")
        print(lines[-1], flush=True)
    if args.out:
        Path(args.out).write_text("\n".join(lines) + "\n", encoding="utf-8")
    return 0 if not any("FAILED" in line for line in lines) else 1


if __name__ == "__main__":
    sys.exit(main())
