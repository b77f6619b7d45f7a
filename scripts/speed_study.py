"""Head CG acceleration peak (CFC 1000) and HIC15 against the van's impact speed.

    python scripts/speed_study.py --out out/speed-study [--speeds 20 28 36] [--quick]

Writes a CSV table and a plot; for hundreds of cases on several cores or a cluster use `hbexu sweep`.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--speeds", type=float, nargs="+", default=[20.0, 28.0, 36.0], help="van speeds, km/h")
    parser.add_argument("--quick", action="store_true", help="two speeds, 0.12 s each (for CI)")
    args = parser.parse_args(argv)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hbexu.scenarios.impact import simulate_pedestrian_van
    from hbexu.scenarios.pedestrian_van import ImpactConfig

    speeds = [24.0, 28.0] if args.quick else args.speeds
    end_time = 0.12 if args.quick else 0.3
    rows = []
    for speed in speeds:
        result = simulate_pedestrian_van(ImpactConfig().replace(vehicle={"speed_kmh": speed},
                                                                solver={"end_time_s": end_time}))
        if result.error:
            print(f"{speed:g} km/h failed: {result.error}", file=sys.stderr)
            continue
        m = result.metrics
        rows.append({"speed_kmh": speed, "head_acceleration_peak_cfc1000_g": m["head_acceleration_peak_cfc1000_g"],
                     "head_acceleration_peak_cfc1000_time_s": m["head_acceleration_peak_cfc1000_time_s"],
                     "hic15": m["hic15"]})
        print(f"{speed:5.1f} km/h: head peak {m['head_acceleration_peak_cfc1000_g']:7.1f} g at "
              f"{m['head_acceleration_peak_cfc1000_time_s']:.4f} s from first contact, HIC15 {m['hic15']:7.0f}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with (out / "speed_study.csv").open("w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    figure, (left, right) = plt.subplots(1, 2, figsize=(9, 3.5), constrained_layout=True)
    x = [r["speed_kmh"] for r in rows]
    left.plot(x, [r["head_acceleration_peak_cfc1000_g"] for r in rows], "o-")
    left.set(xlabel="van speed [km/h]", ylabel="head CG acceleration peak, CFC 1000 [g]")
    right.plot(x, [r["hic15"] for r in rows], "s-", color="tab:red")
    right.set(xlabel="van speed [km/h]", ylabel="HIC15 [-]")
    figure.savefig(out / "speed_study.png", dpi=120)
    print(f"written {out / 'speed_study.csv'} and {out / 'speed_study.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
