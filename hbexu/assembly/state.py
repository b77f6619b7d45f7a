"""Reading the state of an assembled model back from Exudyn."""

from __future__ import annotations

from typing import Any

import numpy as np

from hbexu.assembly.model import HumanModel
from hbexu.bodies.pose import SegmentPose
from hbexu.kinematics import body_height_range_m
from hbexu.rotation_stacks import matrices
from hbexu.rotations import euler_parameters_to_matrix, matrix_to_rotation_vector, rotation_vector_to_matrix

CONFIGURATIONS = ("initial", "current")


def segment_poses(mbs: Any, model: HumanModel, configuration: str = "current") -> dict[str, SegmentPose]:
    """Global pose of every segment as Exudyn has it (``"initial"`` or ``"current"`` configuration)."""
    import exudyn as exu

    if configuration not in CONFIGURATIONS:
        raise ValueError(f"configuration must be one of {CONFIGURATIONS}, got {configuration!r}")
    kind = exu.ConfigurationType.Initial if configuration == "initial" else exu.ConfigurationType.Current
    poses = {}
    for name, node in model.nodes.items():
        position = np.array(mbs.GetNodeOutput(node, exu.OutputVariableType.Position, configuration=kind))
        rotation = np.array(mbs.GetNodeOutput(node, exu.OutputVariableType.RotationMatrix,
                                              configuration=kind)).reshape(3, 3)
        poses[name] = SegmentPose(position, rotation)
    return poses


def measured_stature_m(mbs: Any, model: HumanModel, configuration: str = "initial") -> float:
    """Floor-to-vertex height of the assembled model (contact ellipsoids), m."""
    lowest, highest = body_height_range_m(model.subject.segments, segment_poses(mbs, model, configuration))
    return highest - lowest


def joint_angles_rad(mbs: Any, model: HumanModel, configuration: str = "current") -> dict[str, np.ndarray]:
    """Joint angles (relative rotation vector of child to parent, joint frame, rad) from the body poses."""
    poses = segment_poses(mbs, model, configuration)
    return {name: matrix_to_rotation_vector(poses[joint.parent].rotation.T @ poses[joint.child].rotation)
            for name, joint in model.subject.joints.items()}


class NodeStates:
    """Poses and velocities of many rigid-body nodes at once, from Exudyn's coordinate vectors.

    Two vector reads instead of four calls per node (``GetNodeOutput``), for code that runs between the
    solver's step chunks. Rotation-vector Lie-group nodes: position = reference + q[0:3], rotation =
    exp(reference + q[3:6]), q_t = (velocity, body-frame angular velocity); Euler-parameter nodes:
    position = reference + q[0:3], parameters = reference + q[3:7] (normalised), angular velocity from
    their rate (tests compare both with Exudyn's node outputs).
    """

    def __init__(self, mbs: Any, nodes: list[Any]) -> None:
        self._mbs = mbs
        self.nodes = list(nodes)
        self._index = {node: i for i, node in enumerate(self.nodes)}
        references, starts, sizes = [], [], []
        for node in self.nodes:
            reference = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), dtype=float)
            references.append(reference)
            starts.append(int(mbs.systemData.GetNodeLTGODE2(node)[0]))
            sizes.append(len(reference))
        if set(sizes) - {6, 7} or len(set(sizes)) > 1:
            raise ValueError(f"NodeStates needs rigid-body nodes of one kind (6 or 7 coordinates), got sizes {sizes}")
        self._size = sizes[0] if sizes else 6
        self._reference = np.array(references).reshape(-1, self._size)
        self._columns = np.array(starts)[:, None] + np.arange(self._size)[None, :]
        self._time: float | None = None
        self._rotations: np.ndarray | None = None

    @property
    def time_s(self) -> float:
        """The time of the state last read, s (NaN before the first :meth:`read`)."""
        return float("nan") if self._time is None else self._time

    def index(self, node: Any) -> int:
        """Row of ``node`` in the arrays."""
        return self._index[node]

    def read(self) -> None:
        """Read the current state (once per time; later calls at the same time reuse it)."""
        t = float(self._mbs.systemData.GetTime())
        if t == self._time:
            return
        self._time = t
        #: every ODE2 coordinate of the system (not only these nodes'), as Exudyn has them now
        self.coordinates = np.asarray(self._mbs.systemData.GetODE2Coordinates())
        q = self.coordinates[self._columns] + self._reference
        #: each node's total coordinates (reference + current), (n, 6) or (n, 7)
        self.total_coordinates = q
        q_t = np.asarray(self._mbs.systemData.GetODE2Coordinates_t())[self._columns]
        #: each node's velocity coordinates, (n, 6) or (n, 7)
        self.velocities_and_rates = q_t
        self.velocities_m_s = q_t[:, :3]
        if self._size == 6:
            # the rotation matrices on first use: the compiled pair gaps make their own
            self.positions_m, self._rotations = q[:, :3], None
            self.angular_velocities_local_rad_s = q_t[:, 3:]
        else:
            e = q[:, 3:] / np.linalg.norm(q[:, 3:], axis=-1, keepdims=True)  # normalised once, for both
            self.positions_m, self._rotations = q[:, :3], euler_parameters_to_matrix(e, normalised=True)
            e0, e1, e2, e3 = e.T
            g = np.stack([np.stack([-e1, e0, e3, -e2], 1), np.stack([-e2, -e3, e0, e1], 1),
                          np.stack([-e3, e2, -e1, e0], 1)], 1)  # (n, 3, 4): body-frame G of Euler parameters
            self.angular_velocities_local_rad_s = 2.0 * np.einsum("nij,nj->ni", g, q_t[:, 3:])

    @property
    def rotations(self) -> np.ndarray:
        """Rotation matrices of the nodes (n, 3, 3), global from node frame, at the state last read."""
        if self._rotations is None:
            self._rotations = rotation_vector_to_matrix(self.total_coordinates[:, 3:])
        return self._rotations


def rigid_node_poses(coordinates: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions (n, 3) and rotation matrices (n, 3, 3) of rigid-body nodes from their total coordinates
    (reference + Exudyn's coordinates) over a finished run, (n, 6) for rotation-vector Lie-group nodes
    (:func:`hbexu.rotation_stacks.matrices`), (n, 7) for Euler-parameter nodes (normalised here)."""
    q = np.asarray(coordinates, dtype=float)
    if q.shape[1] == 6:
        return q[:, :3], matrices(q[:, 3:])
    return q[:, :3], euler_parameters_to_matrix(q[:, 3:])
