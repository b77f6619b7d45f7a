"""hbexu: a human body model for dynamical simulations, built on the Exudyn multibody library.

The paper's model (Robbins 1983 average male, 77 kg, 1.79 m) as 15 rigid segments and 14 joints with
physiological joint limits. Data flow: anthropometric data -> segments -> joints and limit connectors
-> assembled Exudyn system -> scenario -> solver -> sensors -> analysis -> report.
"""

__version__ = "0.1.0"

# Exudyn's compiled module is chosen at its first import, so before any hbexu module imports it
from hbexu.exudyn_module import import_exudyn

import_exudyn()

from hbexu.assembly.formulation import Formulation, formulation_for
from hbexu.assembly.model import HumanModel, build_model
from hbexu.assembly.sensors import add_head_acceleration_sensor, add_segment_sensor
from hbexu.assembly.state import joint_angles_rad, measured_stature_m, segment_poses
from hbexu.bodies.pose import SegmentPose
from hbexu.bodies.segments import SEGMENT_NAMES, SegmentParameters
from hbexu.connectors.limits import limit_torque
from hbexu.connectors.step import adams_step
from hbexu.errors import (FailedResultError, HbexuInputError, HbexuOutputError, HbexuWarning, IncompleteResultError,
                          SolverFailure)
from hbexu.joints.specs import JOINT_NAMES, AxisLimit, JointSpec, RevoluteJointSpec, SphericalJointSpec
from hbexu.posture import Posture, named_posture, standing
from hbexu.simulation import RunInfo, SolverSettings, run
from hbexu.subject import Subject, make_subject

#: the scenario API, imported on first use (it loads the contact and analysis modules)
_LAZY = {
    "ImpactConfig": "hbexu.scenarios.pedestrian_van",
    "simulate_pedestrian_van": "hbexu.scenarios.impact",
    "read_results": "hbexu.results",
    "write_results": "hbexu.results",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'hbexu' has no attribute {name!r}")

__all__ = [
    "__version__",
    "AxisLimit", "FailedResultError", "Formulation", "HbexuOutputError", "ImpactConfig", "IncompleteResultError", "read_results", "simulate_pedestrian_van", "write_results", "HbexuInputError", "HbexuWarning", "HumanModel", "JOINT_NAMES", "JointSpec", "Posture",
    "RevoluteJointSpec", "RunInfo", "SEGMENT_NAMES", "SegmentParameters", "SegmentPose", "SolverFailure",
    "SolverSettings", "SphericalJointSpec", "Subject", "adams_step", "add_head_acceleration_sensor",
    "add_segment_sensor", "build_model", "formulation_for", "joint_angles_rad", "limit_torque", "make_subject",
    "measured_stature_m", "named_posture", "run", "segment_poses", "standing",
]
