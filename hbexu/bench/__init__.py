"""Benchmarks: wall time, steps per second and where the time goes (printed numbers, never timed tests).

One module per benchmark, each a function returning plain values: :mod:`~hbexu.bench.model` (the free model
with its joint-limit functions), :mod:`~hbexu.bench.impact` (the pedestrian-van impact), :mod:`~hbexu.bench.memory`
(resident memory per case), :mod:`~hbexu.bench.process` (whole simulate processes, with and without the
disk cache), :mod:`~hbexu.bench.study` (parameter-study throughput per worker count).
``hbexu bench CASE`` (:mod:`~hbexu.bench.command`) prints them.
"""

from hbexu.bench.impact import impact_benchmark
from hbexu.bench.memory import memory_per_case, resident_memory_mb
from hbexu.bench.model import free_fall_benchmark

__all__ = ["free_fall_benchmark", "impact_benchmark", "memory_per_case", "resident_memory_mb"]
