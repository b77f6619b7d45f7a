"""Minimal coordinates measured against hbexu's penalty joints: the body as one Exudyn ``ObjectKinematicTree``.

The issue of speed names Exudyn's kinematic tree (one object, 40 joint coordinates: a free-floating base of
three prismatic and three revolute axes, three revolute axes per spherical joint, one per knee and elbow)
as a faster way to hold 15 segments together than 15 free bodies with 14 penalty connectors. This module
builds the same body both ways in the same standing posture (same masses, inertias, joint centres and initial
pose: :func:`tree_cg_positions_m` gives the tree's segment CGs to compare) and times a free fall with the
explicit solver hbexu uses (velocity Verlet, 1e-4 s), alone and with switched-on sphere-triangle pairs on the
segments (away from their triangle: each pair then costs what a pair costs before it touches, its markers'
position and Jacobian). The tree is only measured: its joints carry no limit law (a linear joint-space
damper instead), so it is not a model to run impacts with.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from hbexu.bodies.pose import SegmentPose
from hbexu.config import check_count
from hbexu.subject import Subject
from hbexu.units import STANDARD_GRAVITY_M_S2

#: joint-space damping of the tree's rotation axes, N m s/rad (the cost of a compiled joint law)
TREE_JOINT_DAMPING = 2.0
#: the pairs' triangle lies this far below every segment (the pairs never touch)
FAR_BELOW_M = 10.0


@dataclass(frozen=True)
class KinematicTree:
    """The body as one kinematic tree: its Exudyn object and node, and the link of each segment."""

    item: int
    node: int
    links: Mapping[str, int]
    #: a rigid marker at each segment's CG
    cg_markers: Mapping[str, int]
    coordinates: int


def _cardan_xyz(rotation: np.ndarray) -> np.ndarray:
    """Angles (a, b, c) with rotation = R_x(a) R_y(b) R_z(c), rad (the tree's three revolute axes)."""
    r = rotation
    return np.array([np.arctan2(-r[1, 2], r[2, 2]), np.arcsin(np.clip(r[0, 2], -1.0, 1.0)),
                     np.arctan2(-r[0, 1], r[0, 0])])


def add_kinematic_tree(mbs: Any, subject: Subject, poses: Mapping[str, SegmentPose],
                       gravity_m_s2: float = STANDARD_GRAVITY_M_S2) -> KinematicTree:
    """Add the body as one ``ObjectKinematicTree`` in the given segment poses, at rest.

    Link frames are segment-aligned with their origin at the segment's proximal joint centre (the pelvis: at
    its CG); each joint's offset is its centre in the parent's link frame; the initial coordinates are the
    pelvis position and the Cardan x-y-z angles of every relative rotation."""
    import exudyn as exu
    from exudyn.itemInterface import MarkerKinematicTreeRigid, NodeGenericODE2, ObjectKinematicTree

    kinds, parents, offsets, masses, cgs, inertias, initial = [], [], [], [], [], [], []
    zero3 = np.zeros(3)

    def link(kind: Any, parent: int, offset: np.ndarray, coordinate: float, segment: str | None = None,
             cg: np.ndarray = zero3) -> int:
        kinds.append(kind)
        parents.append(parent)
        offsets.append([float(v) for v in offset])
        initial.append(float(coordinate))
        masses.append(subject.segments[segment].mass_kg if segment else 0.0)
        inertias.append(subject.segments[segment].inertia_kg_m2 if segment else np.zeros((3, 3)))
        cgs.append([float(v) for v in cg])
        return len(kinds) - 1

    axes = (exu.JointType.RevoluteX, exu.JointType.RevoluteY, exu.JointType.RevoluteZ)
    pelvis = poses["pelvis"]
    last = -1
    for axis, kind in enumerate((exu.JointType.PrismaticX, exu.JointType.PrismaticY, exu.JointType.PrismaticZ)):
        last = link(kind, last, zero3, pelvis.position_m[axis])
    angles = _cardan_xyz(pelvis.rotation)
    for axis in range(2):
        last = link(axes[axis], last, zero3, angles[axis])
    links = {"pelvis": link(axes[2], last, zero3, angles[2], "pelvis")}
    origin = {"pelvis": zero3}  # each link frame's origin in its segment frame (CG-centred), m
    pending = list(subject.joints.values())
    while pending:
        ready = [joint for joint in pending if joint.parent in links]
        for joint in ready:
            pending.remove(joint)
            relative = poses[joint.parent].rotation.T @ poses[joint.child].rotation
            offset = np.asarray(joint.parent_position_m) - origin[joint.parent]
            cg = -np.asarray(joint.child_position_m)
            if len(joint.limits) == 1:  # knee, elbow: about the segment y axis
                links[joint.child] = link(axes[1], links[joint.parent], offset, _cardan_xyz(relative)[1],
                                          joint.child, cg)
            else:
                a, b, c = _cardan_xyz(relative)
                first = link(axes[0], links[joint.parent], offset, a)
                second = link(axes[1], first, zero3, b)
                links[joint.child] = link(axes[2], second, zero3, c, joint.child, cg)
            origin[joint.child] = np.asarray(joint.child_position_m)
    n = len(kinds)
    damping = [0.0] * 6 + [TREE_JOINT_DAMPING] * (n - 6)
    node = mbs.AddNode(NodeGenericODE2(name="tree_coordinates", referenceCoordinates=[0.0] * n,
                                       initialCoordinates=initial, initialCoordinates_t=[0.0] * n,
                                       numberOfODE2Coordinates=n))
    item = mbs.AddObject(ObjectKinematicTree(
        name="tree", nodeNumber=node, jointTypes=kinds, linkParents=parents,
        jointTransformations=exu.Matrix3DList([np.eye(3)] * n), jointOffsets=exu.Vector3DList(offsets),
        linkInertiasCOM=exu.Matrix3DList(inertias), linkCOMs=exu.Vector3DList(cgs), linkMasses=masses,
        gravity=[0.0, 0.0, -gravity_m_s2], jointPControlVector=[0.0] * n, jointDControlVector=damping,
        jointPositionOffsetVector=[0.0] * n, jointVelocityOffsetVector=[0.0] * n))
    markers = {name: int(mbs.AddMarker(MarkerKinematicTreeRigid(name=f"tree_{name}_cg", objectNumber=item,
                                                                 linkNumber=index, localPosition=cgs[index])))
               for name, index in links.items()}
    return KinematicTree(int(item), int(node), dict(links), markers, n)


def tree_cg_positions_m(mbs: Any, tree: KinematicTree) -> dict[str, np.ndarray]:
    """Global CG of every segment of the tree now, m."""
    import exudyn as exu

    return {name: np.asarray(mbs.GetMarkerOutput(marker, exu.OutputVariableType.Position))
            for name, marker in tree.cg_markers.items()}


def _add_far_pairs(mbs: Any, markers: list[int]) -> None:
    """One switched-on sphere-triangle pair per marker, against a ground triangle far below (never touching)."""
    import exudyn as exu
    from exudyn.itemInterface import MarkerBodyRigid, NodeGenericData, ObjectContactSphereTriangle, ObjectGround

    ground = mbs.AddObject(ObjectGround(name="far_ground"))
    surface = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localPosition=[0.0, 0.0, -FAR_BELOW_M]))
    triangle = exu.Vector3DList([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]])
    for marker in markers:
        data = mbs.AddNode(NodeGenericData(numberOfDataCoordinates=4, initialCoordinates=[1.0, 0.0, 0.0, 0.0]))
        mbs.AddObject(ObjectContactSphereTriangle(markerNumbers=[marker, surface], nodeNumber=data, sphereRadius=0.05,
                                                  trianglePoints=triangle, contactStiffness=1e5, impactModel=2,
                                                  restitutionCoefficient=0.5, minimumImpactVelocity=5.0,
                                                  dynamicFriction=0.3, frictionProportionalZone=1e-3,
                                                  activeConnector=True))


def build_case(mbs: Any, subject: Subject, kind: str, pairs: int) -> Any:
    """The standing body as ``"penalty"`` (hbexu's 15 bodies and penalty joints) or ``"tree"``, with ``pairs``
    switched-on pairs spread over the segments; returns the model (:class:`~hbexu.assembly.model.HumanModel`
    or :class:`KinematicTree`)."""
    from exudyn.itemInterface import MarkerBodyRigid

    from hbexu.assembly.model import build_model

    if kind not in ("penalty", "tree"):
        raise ValueError(f"kind must be 'penalty' or 'tree', got {kind!r}")
    if kind == "penalty":
        model = build_model(mbs, subject, formulation="penalty")
        bodies = list(model.bodies.values())
        markers = [mbs.AddMarker(MarkerBodyRigid(bodyNumber=bodies[i % len(bodies)])) for i in range(pairs)]
    else:
        from hbexu.kinematics import place_on_floor
        from hbexu.posture import standing

        model = add_kinematic_tree(mbs, subject, place_on_floor(subject.segments, subject.joints,
                                                                standing().joint_angles_rad))
        cgs = list(model.cg_markers.values())
        markers = [cgs[i % len(cgs)] for i in range(pairs)]
    if pairs:
        _add_far_pairs(mbs, markers)
    return model


def step_cost_us(subject: Subject, kind: str, pairs: int, steps: int = 3000, repeats: int = 3) -> float:
    """Median wall time of a free-fall step (velocity Verlet, 1e-4 s), microseconds, over ``repeats`` runs."""
    import exudyn as exu

    from hbexu.simulation import SolverSettings, release_system, run

    check_count(repeats, "benchmark repeats")
    check_count(steps, "benchmark steps")
    settings = SolverSettings(end_time_s=steps * 1e-4, time_step_s=1e-4, solver="velocity_verlet")
    times = []
    for _ in range(repeats):
        mbs = exu.SystemContainer().AddSystem()
        build_case(mbs, subject, kind, pairs)
        mbs.Assemble()  # not timed: run times the solve only
        times.append(run(mbs, settings).wall_time_s)
        release_system(mbs)
    return statistics.median(times) / steps * 1e6
