"""Sensors on body segments: position, velocity, acceleration of any point, stored in memory."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from hbexu.assembly.model import HumanModel
from hbexu.errors import HbexuInputError

QUANTITIES = {
    "position": ("Position", "m"),
    "velocity": ("Velocity", "m/s"),
    "acceleration": ("Acceleration", "m/s^2"),
    "angular_velocity": ("AngularVelocity", "rad/s"),
    "acceleration_local": ("AccelerationLocal", "m/s^2"),
    "angular_velocity_local": ("AngularVelocityLocal", "rad/s"),
}


def add_segment_sensor(mbs: Any, model: HumanModel, segment: str, quantity: str = "acceleration",
                       local_position_m: ArrayLike = (0.0, 0.0, 0.0), name: str | None = None) -> Any:
    """Add a sensor for a point of a segment, stored in memory.

    Parameters
    ----------
    segment : str
        Segment name.
    quantity : {"position", "velocity", "acceleration", "angular_velocity", "acceleration_local", "angular_velocity_local"}
        What to record (SI units): global frame, or with ``_local`` in the segment frame (x forward, y left,
        z up in the standing posture; :mod:`hbexu.analysis.j211` turns it into the SAE J211 frame).
    local_position_m : (3,) float
        The point in the segment frame (origin at the CG), m.
    name : str, optional
        Sensor name; default ``"<segment>_<quantity>"``.

    The sampling period is set for all sensors by the simulation settings
    (:class:`hbexu.simulation.SolverSettings`, 10 kHz by default).
    """
    import exudyn as exu
    from exudyn.itemInterface import SensorBody

    if quantity not in QUANTITIES:
        raise HbexuInputError(f"sensor quantity must be one of {list(QUANTITIES)}, got {quantity!r}")
    point = np.asarray(local_position_m, dtype=float).reshape(3)
    if not np.all(np.isfinite(point)):
        raise HbexuInputError(f"sensor local position must be finite, got {point.tolist()}")
    variable = getattr(exu.OutputVariableType, QUANTITIES[quantity][0])
    return mbs.AddSensor(SensorBody(name=name or f"{segment}_{quantity}",
                                    bodyNumber=model.body(segment), localPosition=list(point),
                                    outputVariableType=variable, storeInternal=True, writeToFile=False))


def add_head_acceleration_sensor(mbs: Any, model: HumanModel) -> Any:
    """Sensor of the head centre-of-gravity acceleration, global frame, m/s^2."""
    return add_segment_sensor(mbs, model, "head", "acceleration", name="head_cg_acceleration")
