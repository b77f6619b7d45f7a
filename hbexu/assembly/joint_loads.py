"""Joint loads from Exudyn's outputs: the force and moment the parent segment exerts on the child segment at
the joint centre, in global axes, for both joint formulations (:func:`hbexu.assembly.model.build_model`).

What the Exudyn items report and how it becomes the load on the child (Exudyn 1.13.6; every rule is checked
against the Newton-Euler balance of a swinging segment, for each formulation and joint kind, in
``tests/test_joint_loads.py``):

- a penalty joint, and a spherical joint's limit connector (``ObjectConnectorRigidBodySpringDamper``, intrinsic
  formulation): ``ForceLocal`` and ``TorqueLocal`` in the mid-frame of the two joint markers (the rotation
  halfway between them, :func:`hbexu.rotation_stacks.halfway`); the child receives minus them;
- ``ObjectJointSpherical``: ``Force`` in global axes; the child receives minus it;
- ``ObjectJointRevoluteZ``: ``ForceLocal`` in the parent's joint frame J0, the child receiving minus it;
  ``TorqueLocal`` ``(m0, m1, 0)`` holds the two constraint moments, which act on the child as the moment
  ``(-m1, m0, 0)`` in the child's joint frame J1 (its components about the locked axes x1, y1);
- ``ObjectConnectorTorsionalSpringDamper`` (a revolute joint's limit): ``TorqueLocal``, the moment about the
  joint axis (z of J0); the child receives minus it.

The joint frames are the markers' frames: the segment frame, turned by
:data:`hbexu.joints.exudyn_joints.REVOLUTE_MARKER_ROTATION` for a revolute constraint (its z along the segment y).
The moment is about the joint centre (the child's marker). A load-cell reading in a segment's SAE J211 frame is
:func:`hbexu.analysis.j211.to_j211`.

A penalty joint's load is not read from sensors but computed after the run from its two segments' recorded
motion with the connector's own law (:class:`PenaltyJointLoad`): a sensor on a connector evaluates the connector
again at every sample (about 1.7 us each, two per joint: a tenth of the validation impact's solve), while
the motion costs one node sensor per segment. The values are the connector's ``ForceLocal`` and ``TorqueLocal``
to rounding (``tests/test_joint_loads.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

from hbexu.assembly.formulation import Formulation, formulation_named
from hbexu.assembly.model import HumanModel
from hbexu.connectors.limits import axis_resistance
from hbexu.connectors.penalty import JointPenalty
from hbexu.joints.exudyn_joints import REVOLUTE_MARKER_ROTATION
from hbexu.joints.specs import JointSpec, RevoluteJointSpec
from hbexu.rotation_stacks import halfway, matrices, products, rotate, vectors

#: how each kind of output becomes a load on the child: (Exudyn output, frame, force or moment)
_OUTPUTS = {
    "connector_force": ("ForceLocal", "mid", "force"),
    "connector_torque": ("TorqueLocal", "mid", "moment"),
    "spherical_force": ("Force", "global", "force"),
    "revolute_force": ("ForceLocal", "parent", "force"),
    "revolute_torque": ("TorqueLocal", "child", "moment"),
    "axis_torque": ("TorqueLocal", "parent", "moment"),
}


@dataclass(frozen=True)
class JointLoadSensors:
    """The sensors that give one joint's load.

    Attributes
    ----------
    joint : str
        Joint name.
    marker_rotation : (3, 3) float
        Rotation of the joint markers' frames in their segment frames.
    parts : tuple of (str, sensor index)
        Each output kind (a key of ``_OUTPUTS``) and its Exudyn sensor.
    """

    joint: str
    marker_rotation: NDArray[np.float64]
    parts: tuple[tuple[str, Any], ...]


@dataclass(frozen=True)
class PenaltyJointLoad:
    """What gives a penalty joint's load after the run: the joint, its penalty and the sensors of its two
    segments' velocity coordinates (a rotation-vector Lie-group node's: velocity, global frame, and angular
    velocity, segment frame; None for a fixed parent such as the ground).

    Attributes
    ----------
    spec : JointSpec
    penalty : JointPenalty
    velocity_sensors : (parent, child) sensor indices or None
    """

    spec: JointSpec
    penalty: JointPenalty
    velocity_sensors: tuple[Any, Any]


def model_joint_load_sensors(mbs: Any, model: HumanModel, joint: str) -> JointLoadSensors | PenaltyJointLoad:
    """What gives the load of a joint of a built model: :func:`add_joint_load_sensors` (joint constraints) or
    :func:`add_penalty_joint_load` (penalty joints)."""
    spec = model.subject.joint(joint)
    if not model.formulation.constraint_joints:
        penalty = model.penalty.joint_values(model.subject.segments[spec.parent], model.subject.segments[spec.child])
        return add_penalty_joint_load(mbs, spec, penalty, model.nodes[spec.parent], model.nodes[spec.child])
    return add_joint_load_sensors(mbs, spec, model.formulation, model.joints[joint], model.limits.get(joint))


def add_penalty_joint_load(mbs: Any, spec: JointSpec, penalty: JointPenalty, parent_node: Any | None,
                           child_node: Any) -> PenaltyJointLoad:
    """The velocity-coordinate sensors (stored in memory) of a penalty joint's segment nodes; ``parent_node`` None
    for a fixed parent. A node that already has one (the neck, between the upper and the lower neck load cell)
    keeps it: every sensor is evaluated at every sample."""
    import exudyn as exu
    from exudyn.itemInterface import SensorNode

    def velocities(node: Any) -> Any:
        name = f"{mbs.GetNode(node)['name']}_velocity_coordinates"
        found = mbs.GetSensorNumber(name)
        if int(found) >= 0:
            return found
        return mbs.AddSensor(SensorNode(name=name, nodeNumber=node, storeInternal=True, writeToFile=False,
                                        outputVariableType=exu.OutputVariableType.Coordinates_t))

    return PenaltyJointLoad(spec, penalty, tuple(None if node is None else velocities(node)
                                                 for node in (parent_node, child_node)))


def penalty_connector_outputs(spec: JointSpec, penalty: JointPenalty, parent: tuple[np.ndarray, ...],
                              child: tuple[np.ndarray, ...], angle_rad: np.ndarray | None = None
                              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A penalty joint's connector outputs from its segments' motion, as Exudyn's
    ``ObjectConnectorRigidBodySpringDamper`` (intrinsic formulation) computes them: the mid-frame (n, 3, 3) and
    ``ForceLocal``, ``TorqueLocal`` (n, 3) in it.

    ``parent`` and ``child``: CG position (n, 3), rotation (n, 3, 3, segment to global), CG velocity (n, 3) and
    angular velocity in the segment frame (n, 3). The joint markers sit at the joint centre in each segment with
    the segment's axes. The relative motion of the child's marker frame seen from the parent's is the SE(3)
    logarithm: rotation vector ``phi`` of ``A0^T A1`` and displacement ``u`` with ``T(phi)^T u = A0^T (p1 - p0)``,
    ``T(phi) = I - (1 - cos|phi|)/|phi|^2 [phi] + (|phi| - sin|phi|)/|phi|^3 [phi]^2`` (Exudyn's ``TExpSO3``;
    :func:`se3_displacement`);
    the mid-frame is ``A0 exp(phi / 2)``; the velocities are the markers' relative velocity and angular velocity
    in it. ``angle_rad``, when given, is ``phi`` (the joint-angle channel, worked out once for both).
    """
    def marker(state: tuple[np.ndarray, ...], offset: np.ndarray) -> tuple[np.ndarray, ...]:
        position, rotation, velocity, omega_local = state
        arm = rotate(rotation, offset)
        omega = rotate(rotation, omega_local)
        return position + arm, rotation, velocity + np.cross(omega, arm), omega

    p0, a0, v0, w0 = marker(parent, np.asarray(spec.parent_position_m, dtype=float))
    p1, a1, v1, w1 = marker(child, np.asarray(spec.child_position_m, dtype=float))
    phi = vectors(products(a0, a1, transpose_a=True)) if angle_rad is None else angle_rad
    u = se3_displacement(phi, rotate(a0, p1 - p0, transpose=True))
    mid = products(a0, matrices(0.5 * phi))
    velocity = rotate(mid, v1 - v0, transpose=True)
    omega = rotate(mid, w1 - w0, transpose=True)
    force = penalty.translational_stiffness_N_per_m * u + penalty.translational_damping_Ns_per_m * velocity
    limits = {limit.index: limit for limit in spec.limits}
    torque = np.column_stack([
        axis_resistance(phi[:, i], omega[:, i], limits[i]) if i in limits else
        penalty.rotational_stiffness_Nm_per_rad * phi[:, i] + penalty.rotational_damping_Nms_per_rad * omega[:, i]
        for i in range(3)])
    return mid, force, torque


def se3_displacement(phi: np.ndarray, relative: np.ndarray) -> np.ndarray:
    """The displacement ``u`` of the SE(3) logarithm, ``T(phi)^T u = relative``, (n, 3) each: with
    ``T^-1 = I + [phi] / 2 + c [phi]^2``, ``c = 1 / |phi|^2 - (1 + cos|phi|) / (2 |phi| sin|phi|)`` (Exudyn's
    ``TExpSO3Inv``) and ``[phi]^T = -[phi]``, ``u = relative - phi x relative / 2 + c phi x (phi x relative)``:
    two cross products instead of a 3 x 3 solve per sample (this form of ``c`` loses only eps / |phi|^2, which
    the ``|phi|^2`` of ``[phi]^2`` takes back)."""
    angle = np.linalg.norm(phi, axis=1)
    small = angle < 1e-4  # the series of the coefficient, to rounding
    safe = np.where(small, 1.0, angle)
    c = np.where(small, 1 / 12 + angle**2 / 720, 1 / safe**2 - (1 + np.cos(safe)) / (2 * safe * np.sin(safe)))
    turned = np.cross(phi, relative)
    return relative - 0.5 * turned + c[:, None] * np.cross(phi, turned)


def add_joint_load_sensors(mbs: Any, spec: JointSpec, formulation: Formulation | str, joint_item: Any,
                           limit_item: Any | None = None) -> JointLoadSensors:
    """Sensors (stored in memory) for the load of a joint: its penalty connector (penalty joints, ``joint_item``),
    or its constraint (``joint_item``) and limit connector (``limit_item``, None without limits); ``formulation``
    is the model's (:mod:`hbexu.assembly.formulation`) or its name."""
    import exudyn as exu
    from exudyn.itemInterface import SensorObject

    joint = spec.name
    revolute = isinstance(spec, RevoluteJointSpec)
    if not formulation_named(formulation).constraint_joints:
        kinds = [("connector_force", joint_item), ("connector_torque", joint_item)]
        rotation = np.eye(3)
    else:
        kinds = [("revolute_force", joint_item), ("revolute_torque", joint_item)] if revolute \
            else [("spherical_force", joint_item)]
        if limit_item is not None:
            kinds.append(("axis_torque" if revolute else "connector_torque", limit_item))
        rotation = REVOLUTE_MARKER_ROTATION if revolute else np.eye(3)
    parts = []
    for kind, item in kinds:
        variable = getattr(exu.OutputVariableType, _OUTPUTS[kind][0])
        parts.append((kind, mbs.AddSensor(SensorObject(name=f"{joint}_load_{kind}", objectNumber=item,
                                                       outputVariableType=variable, storeInternal=True,
                                                       writeToFile=False))))
    return JointLoadSensors(joint, np.array(rotation), tuple(parts))


def joint_load_on_child(sensors: JointLoadSensors | PenaltyJointLoad, stored: Callable[[Any], np.ndarray],
                        parent_rotation: np.ndarray, child_rotation: np.ndarray,
                        parent_position_m: np.ndarray | None = None, child_position_m: np.ndarray | None = None,
                        angle_rad: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Force (N) and moment about the joint centre (N m) that the parent exerts on the child, global axes, (n, 3)
    each.

    Parameters
    ----------
    stored : callable
        The stored values of a sensor, (n, k) without the time column, on the samples of the rotations.
    parent_rotation, child_rotation : (n, 3, 3) float
        Segment rotation matrices (segment frame to global) of the parent and the child.
    parent_position_m, child_position_m : (n, 3) float
        Segment CG positions, global frame (needed for a :class:`PenaltyJointLoad`).
    angle_rad : (n, 3) float, optional
        The joint angle (rotation vector of the child's rotation relative to the parent's), if it is known
        already: a :class:`PenaltyJointLoad` needs it.
    """
    if isinstance(sensors, PenaltyJointLoad):
        if parent_position_m is None or child_position_m is None:
            raise ValueError(f"joint {sensors.spec.name!r}: a penalty joint's load needs the segment positions")
        count = len(parent_rotation)

        def motion(position: np.ndarray, rotation: np.ndarray, sensor: Any) -> tuple[np.ndarray, ...]:
            velocity = np.zeros((count, 6)) if sensor is None else np.asarray(stored(sensor), dtype=float)[:count]
            return np.asarray(position, dtype=float)[:count], rotation, velocity[:, :3], velocity[:, 3:]

        parent_sensor, child_sensor = sensors.velocity_sensors
        mid, force, torque = penalty_connector_outputs(
            sensors.spec, sensors.penalty, motion(parent_position_m, parent_rotation, parent_sensor),
            motion(child_position_m, child_rotation, child_sensor), angle_rad)
        return -rotate(mid, force), -rotate(mid, torque)
    frames = {"parent": np.einsum("nij,jk->nik", parent_rotation, sensors.marker_rotation),
              "child": np.einsum("nij,jk->nik", child_rotation, sensors.marker_rotation)}
    frames["mid"] = halfway(frames["parent"], frames["child"])
    count = len(parent_rotation)
    load = {"force": np.zeros((count, 3)), "moment": np.zeros((count, 3))}
    for kind, sensor in sensors.parts:
        values = np.asarray(stored(sensor), dtype=float)[:count]
        _, frame, quantity = _OUTPUTS[kind]
        if kind == "axis_torque":
            values = np.column_stack([np.zeros(count), np.zeros(count), values.reshape(count)])
        if kind == "revolute_torque":
            on_child = np.column_stack([-values[:, 1], values[:, 0], np.zeros(count)])
        else:
            on_child = -values
        load[quantity] += on_child if frame == "global" else rotate(frames[frame], on_child)
    return load["force"], load["moment"]
