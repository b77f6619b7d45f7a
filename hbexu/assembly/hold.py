"""The posture hold of an assembled model (:mod:`hbexu.connectors.hold`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from hbexu.assembly.model import HumanModel
from hbexu.bodies.pose import SegmentPose
from hbexu.connectors.hold import add_ground_damping, add_posture_hold, add_support
from hbexu.rotations import rotation_vector_to_matrix


def add_model_hold(mbs: Any, model: HumanModel, support_rest: SegmentPose | None = None) -> dict[str, Any]:
    """The hold of ``model`` (:mod:`hbexu.connectors.hold`): posture springs by joint name, the thorax
    support at rest in ``support_rest`` (default: the initial thorax pose) as ``"support"``, and the
    ground damping as ``"<segment>_damping"``."""
    rest, inertia = {}, {}
    for name, joint in model.subject.joints.items():
        rest[name] = rotation_vector_to_matrix(model.posture.angle(name))
        inertia[name] = min(float(np.linalg.eigvalsh(model.subject.segments[segment].inertia_kg_m2).min())
                            for segment in (joint.parent, joint.child))
    connectors = add_posture_hold(mbs, model.subject.joints, model.bodies, rest, inertia)
    thorax, pose = model.subject.segments["thorax"], support_rest or model.initial_poses["thorax"]
    connectors["support"] = add_support(mbs, model.bodies["thorax"], pose.position_m, pose.rotation,
                                        float(np.linalg.eigvalsh(thorax.inertia_kg_m2).min()), "thorax_support")
    for name, segment in model.subject.segments.items():
        connectors[f"{name}_damping"] = add_ground_damping(
            mbs, f"{name}_hold_damping", model.bodies[name], model.initial_poses[name].position_m, segment.mass_kg,
            float(np.linalg.eigvalsh(segment.inertia_kg_m2).min()))
    return connectors
