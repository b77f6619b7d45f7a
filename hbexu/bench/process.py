"""A whole ``hbexu simulate`` process, start to exit, as a user or a cluster job runs it: with the settled stance
and the contact-law fits on disk, for a new subject (fits on disk, stance not), and with the cache off."""

from __future__ import annotations

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from hbexu.cache import CACHE_DIR_VARIABLE

#: what each timed setting finds in the cache when its process starts
SETTINGS = ("stance and fits on disk", "a new subject (fits on disk)", "cache off")


def _simulate(out: Path, cache: str, end_time_s: float) -> float:
    """Wall time of one ``python -m hbexu simulate pedestrian-van`` process, s."""
    command = [sys.executable, "-m", "hbexu", "simulate", "pedestrian-van", "--quiet", "--end-time",
               repr(end_time_s), "--out", str(out)]
    started = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, env={**os.environ, CACHE_DIR_VARIABLE: cache})
    wall = time.perf_counter() - started
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["no message"])[-1]
        raise RuntimeError(f"the benchmark's simulate process failed (exit code {done.returncode}): {last}")
    return wall


def process_benchmark(repeats: int = 3, end_time_s: float = 0.3) -> dict[str, dict[str, float]]:
    """Median, min and max wall time (s) of ``repeats`` simulate processes in each of :data:`SETTINGS` (in
    turn, so that a drift of the machine's speed falls on all three), after one run that fills the cache."""
    times: dict[str, list[float]] = {setting: [] for setting in SETTINGS}
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        cache = root / "cache"
        _simulate(root / "out", str(cache), end_time_s)
        for _ in range(repeats):
            times[SETTINGS[0]].append(_simulate(root / "out", str(cache), end_time_s))
            shutil.rmtree(cache / "settled-stance", ignore_errors=True)
            times[SETTINGS[1]].append(_simulate(root / "out", str(cache), end_time_s))
            times[SETTINGS[2]].append(_simulate(root / "out", "", end_time_s))
    return {setting: {"median_s": statistics.median(values), "min_s": min(values), "max_s": max(values)}
            for setting, values in times.items()}


def summary(results: dict[str, dict[str, float]]) -> list[str]:
    """One line per setting."""
    return [f"  {setting}: {r['median_s']:.2f} s (min {r['min_s']:.2f}, max {r['max_s']:.2f})"
            for setting, r in results.items()]
