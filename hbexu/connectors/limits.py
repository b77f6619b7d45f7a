"""Joint-limit torques of the paper, as Exudyn connectors with compiled symbolic user functions.

Per joint axis with range [lower, upper], stiffness k, transition width delta and angle theta:

    T = -k (theta - upper) STEP(theta, upper, 0, upper + delta, 1)
        -k (theta - lower) STEP(theta, lower - delta, 1, lower, 0)
        -(c_joint + c_stop (s_upper + s_lower)) omega

where s_upper and s_lower are the two STEP switches. The stop torque starts at zero at the limit
and grows smoothly over delta to the full linear law. Damping: ``c_joint`` (GEBOD's 0.647 N m s/rad)
acts everywhere; ``c_stop`` is ramped in with the same switch, because damping switched on abruptly
at a limit makes implicit Newton steps slow or fail (``reference exudyn_notes``).

Spherical joints: theta is a component of the relative rotation vector (child relative to parent,
joint frame) and omega the matching component of the relative angular velocity, both as passed by
``ObjectConnectorRigidBodySpringDamper`` with ``useIntrinsicFormulation=True``. Revolute joints:
the rotation and angular velocity about the axis, from ``ObjectConnectorTorsionalSpringDamper``.
Exudyn applies the value a user function returns as a restoring quantity (like ``k theta + d omega``),
so the functions below return ``-T``.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np

from hbexu.connectors.step import NUMPY_OPS, PYTHON_OPS, Ops, smooth_ramp, symbolic_ops
from hbexu.joints.specs import AxisLimit, JointSpec, RevoluteJointSpec, SphericalJointSpec

LIMIT_MODES = ("symbolic", "python", "off")


def axis_resistance(theta: Any, omega: Any, limit: AxisLimit, ops: Ops = NUMPY_OPS) -> Any:
    """Restoring torque ``-T`` of one axis (N m) at angle ``theta`` (rad) and rate ``omega`` (rad/s).

    The law of the module docstring, evaluated in three branches: inside the range both switches are exactly 0
    and the law is the joint damping alone; past the upper limit the lower switch is exactly 0 (and past the
    lower one the upper), so each branch computes only its own switch, the same numbers to the last bit as the
    full law (tested). A compiled function evaluates only the branch chosen, and a symbolic expression
    re-evaluates a switch wherever it appears: the full law held each switch twice (past a stop about 160
    expression nodes against 70)."""
    upper, lower, delta = limit.upper_rad, limit.lower_rad, limit.transition_rad
    k, c_joint, c_stop = limit.stiffness_Nm_per_rad, limit.joint_damping_Nms_per_rad, limit.stop_damping_Nms_per_rad
    start = lower - delta

    def past_upper() -> Any:
        # STEP(theta, upper, 0, upper + delta, 1): the ramp's argument is > 0 here, so only its cap is needed
        s = smooth_ramp(ops.minimum((theta - upper) / ((upper + delta) - upper), 1.0))
        return k * (theta - upper) * s + (c_joint + c_stop * s) * omega

    def past_lower() -> Any:
        # STEP(theta, lower - delta, 1, lower, 0): the ramp's argument is <= 1 here, so only its floor is needed
        s = 1.0 - smooth_ramp(ops.maximum((theta - start) / (lower - start), 0.0))
        return k * (theta - lower) * s + (c_joint + c_stop * s) * omega

    return ops.choose(theta > upper, past_upper,
                      lambda: ops.choose(theta < lower, past_lower, lambda: c_joint * omega))


def limit_torque(theta_rad: Any, omega_rad_s: Any, limit: AxisLimit) -> Any:
    """Physical limit torque T on the child about one axis, N m (numpy; for checks and plots)."""
    return -axis_resistance(np.asarray(theta_rad, dtype=float), np.asarray(omega_rad_s, dtype=float), limit)


def spherical_user_function(limits: Sequence[AxisLimit], ops: Ops) -> Callable[..., list[Any]]:
    """``springForceTorqueUserFunction`` of a spherical joint's limit connector."""
    by_index = {limit.index: limit for limit in limits}

    def spherical_limit(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity,
                        stiffness, damping, rotJ0, rotJ1, offset):
        torques = [axis_resistance(rotation[i], angularVelocity[i], by_index[i], ops) if i in by_index else 0.0
                   for i in range(3)]
        return [0.0, 0.0, 0.0] + torques

    return spherical_limit


def revolute_user_function(limit: AxisLimit, ops: Ops) -> Callable[..., Any]:
    """``springTorqueUserFunction`` of a revolute joint's limit connector."""

    def revolute_limit(mbs, t, itemNumber, rotation, angularVelocity, stiffness, damping, offset):
        return axis_resistance(rotation, angularVelocity, limit, ops)

    return revolute_limit


def attach_user_function(mbs: Any, connector: Any, function_name: str,
                         make_function: Callable[[Ops], Callable[..., Any]], mode: str) -> Any:
    """Set a connector's user function, compiled (``"symbolic"``) or plain Python (``"python"``).

    Returns the object that must be kept alive as long as the system is used (the symbolic
    expression tree), or the Python function.

    A symbolic function keeps a reference to the system it is recorded with. Recorded with ``mbs`` itself,
    that is a reference cycle through C++ that Python's garbage collector cannot see: the system, with all
    its stored sensor data, was never freed (7-9 MB per pedestrian-van case in a loop of runs). The
    function is therefore recorded with a private empty system; the limit functions do not use their
    ``mbs`` argument.
    """
    if mode == "python":
        function = make_function(PYTHON_OPS)
    elif mode == "symbolic":
        import exudyn as exu
        from exudyn.advancedUtilities import CreateSymbolicUserFunction

        recording = exu.SystemContainer().AddSystem()
        item_type = "Object" + mbs.GetObject(connector)["objectType"]
        function = CreateSymbolicUserFunction(recording, make_function(symbolic_ops()), function_name,
                                              itemTypeName=item_type)
    else:
        raise ValueError(f"limit mode must be one of {LIMIT_MODES[:2]} here, got {mode!r}")
    mbs.SetObjectParameter(connector, function_name, function)
    return function


def add_limit_connector(mbs: Any, joint: JointSpec, parent_marker: Any, child_marker: Any, mode: str,
                        prefix: str = "") -> tuple[Any, Any]:
    """Add the limit connector of one joint between its joint-frame markers.

    Returns the connector's object index and the user-function object to keep alive.
    """
    from exudyn.itemInterface import (ObjectConnectorRigidBodySpringDamper, ObjectConnectorTorsionalSpringDamper,
                                      VObjectConnectorRigidBodySpringDamper,
                                      VObjectConnectorTorsionalSpringDamper)

    name = f"{prefix}{joint.name}_limit"
    if isinstance(joint, SphericalJointSpec):
        zeros = np.zeros((6, 6))
        connector = mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
            name=name, markerNumbers=[parent_marker, child_marker], stiffness=zeros, damping=zeros,
            useIntrinsicFormulation=True, visualization=VObjectConnectorRigidBodySpringDamper(show=False)))
        keep = attach_user_function(mbs, connector, "springForceTorqueUserFunction",
                                    lambda ops: spherical_user_function(joint.limits, ops), mode)
    elif isinstance(joint, RevoluteJointSpec):
        connector = mbs.AddObject(ObjectConnectorTorsionalSpringDamper(
            name=name, markerNumbers=[parent_marker, child_marker],
            visualization=VObjectConnectorTorsionalSpringDamper(show=False)))
        keep = attach_user_function(mbs, connector, "springTorqueUserFunction",
                                    lambda ops: revolute_user_function(joint.limits[0], ops), mode)
    else:
        raise TypeError(f"joint {joint.name!r}: unsupported joint kind {type(joint).__name__}")
    return connector, keep
