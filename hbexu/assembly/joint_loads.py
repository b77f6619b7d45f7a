"""Joint loads from Exudyn's outputs: the force and moment the parent segment exerts on the child segment at
the joint centre, in global axes, for both joint formulations (:func:`hbexu.assembly.model.build_model`).

What the Exudyn items report and how it becomes the load on the child (Exudyn 1.13.6; every rule is checked
against the Newton-Euler balance of a swinging segment, for each formulation and joint kind, in
``tests/test_joint_loads.py``):

- a penalty joint, and a spherical joint's limit connector (``ObjectConnectorRigidBodySpringDamper``, intrinsic
  formulation): ``ForceLocal`` and ``TorqueLocal`` in the mid-frame of the two joint markers (the rotation
  halfway between them, :func:`hbexu.rotations.halfway_rotation`); the child receives minus them;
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
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

from hbexu.assembly.formulation import Formulation, formulation_named
from hbexu.assembly.model import HumanModel
from hbexu.joints.exudyn_joints import REVOLUTE_MARKER_ROTATION
from hbexu.joints.specs import JointSpec, RevoluteJointSpec
from hbexu.rotations import halfway_rotation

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


def model_joint_load_sensors(mbs: Any, model: HumanModel, joint: str) -> JointLoadSensors:
    """:func:`add_joint_load_sensors` for a joint of a built model."""
    constraint = model.formulation.constraint_joints
    return add_joint_load_sensors(mbs, model.subject.joint(joint), model.formulation, model.joints[joint],
                                  model.limits.get(joint) if constraint else None)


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


def joint_load_on_child(sensors: JointLoadSensors, stored: Callable[[Any], np.ndarray],
                        parent_rotation: np.ndarray, child_rotation: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Force (N) and moment about the joint centre (N m) that the parent exerts on the child, global axes, (n, 3)
    each.

    Parameters
    ----------
    stored : callable
        The stored values of a sensor, (n, k) without the time column, on the samples of the rotations.
    parent_rotation, child_rotation : (n, 3, 3) float
        Segment rotation matrices (segment frame to global) of the parent and the child.
    """
    frames = {"parent": np.einsum("nij,jk->nik", parent_rotation, sensors.marker_rotation),
              "child": np.einsum("nij,jk->nik", child_rotation, sensors.marker_rotation)}
    frames["mid"] = halfway_rotation(frames["parent"], frames["child"])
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
        load[quantity] += on_child if frame == "global" else np.einsum("nij,nj->ni", frames[frame], on_child)
    return load["force"], load["moment"]
