"""Joint formulations: how a model is built for the solver that runs it.

One object per formulation, chosen once from the solver (:func:`formulation_for`), in the manner of
Exudyn's ``Robot``, which keeps one description and builds it one way per formulation:

- :data:`JOINT_CONSTRAINTS` (``"constraints"``): Exudyn joint constraints and Euler-parameter nodes, for
  the implicit solvers (they solve the algebraic equations); an imposed vehicle motion is a translational
  joint with the displacement prescribed along it.
- :data:`PENALTY_JOINTS` (``"penalty"``): penalty connectors carrying the limit law too
  (:mod:`hbexu.connectors.penalty`) and rotation-vector Lie-group nodes, for the explicit solvers (no
  algebraic equations); an imposed vehicle motion is a very heavy body, braked by a mass-proportional load
  and held on its line by stiff coordinate springs.

Either way the imposed motion is ``x(t) = x0 + v0 t - a t^2 / 2`` along global x until the vehicle stops at
``t = v0 / a``; then it stays at rest.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from hbexu.connectors.limits import add_limit_connector
from hbexu.connectors.penalty import PenaltyJointParameters, add_penalty_joint
from hbexu.errors import HbexuInputError
from hbexu.joints.exudyn_joints import add_joint
from hbexu.joints.specs import JointSpec
from hbexu.simulation import EXPLICIT_SOLVERS, IMPLICIT_SOLVERS, SOLVERS
from hbexu.subject import Subject

#: the vehicle on its translational joint: mass (kg) and principal inertia (kg m^2); its motion is imposed,
#: so they only enter the constraint forces
GUIDED_VEHICLE_MASS_KG = 2000.0
GUIDED_VEHICLE_INERTIA_KG_M2 = (1500.0, 3000.0, 3000.0)
#: for the explicit solvers the vehicle is a body this heavy, braked by a mass-proportional load: a
#: pedestrian's reaction changes its speed by about 1e-5 m/s
HEAVY_VEHICLE_MASS_KG = 1.0e7
#: the heavy vehicle's guide springs on y, z and the three rotations: stiffness (N/m, N m/rad) and damping
#: (N s/m, N m s/rad)
GUIDE_STIFFNESS = 1.0e10
GUIDE_DAMPING = 1.0e8
#: the stop time of a vehicle that does not brake, in the compiled user functions, s
NEVER_S = 1.0e9


@dataclass(frozen=True)
class JointItems:
    """What one body joint added: the joint's object (a constraint or a penalty connector), its limit
    connector (None without limits; for a penalty joint, the joint's own connector), its parent and child
    joint-frame markers and the user function to keep alive (or None)."""

    joint: Any
    limit: Any
    parent_marker: Any
    child_marker: Any
    user_function: Any


@dataclass(frozen=True)
class VehicleMotion:
    """A vehicle moving along global x as imposed: ``x(t) = x0 + v0 t - a t^2 / 2`` until it stops at
    ``t = v0 / a``, at rest after that.

    Attributes
    ----------
    node, body : Any
        Exudyn indices of the vehicle's node and rigid body.
    x0_m : float
        Initial x of the vehicle reference point, global frame, m.
    speed_m_s : float
        Initial speed v0 along +x, m/s.
    deceleration_m_s2 : float
        Braking deceleration a (0: constant speed), m/s^2.
    """

    node: Any
    body: Any
    x0_m: float
    speed_m_s: float
    deceleration_m_s2: float
    #: symbolic user functions that must outlive the system
    _keep_alive: tuple[Any, ...] = field(repr=False, default=())
    #: whether the vehicle's own balance gives the force and the work of the body on it
    #: (:meth:`contact_force_N`, :meth:`work_on_body`)
    balance_gives_force: bool = field(default=False, init=False)

    @property
    def stop_time_s(self) -> float:
        """When the vehicle stops, s (infinite without braking)."""
        a = self.deceleration_m_s2
        return self.speed_m_s / a if a > 0 else np.inf

    def position_at_m(self, time_s: Any) -> np.ndarray:
        """The imposed x of the reference point at ``time_s`` (s), m."""
        t = np.minimum(np.asarray(time_s, dtype=float), self.stop_time_s)
        return self.x0_m + self.speed_m_s * t - 0.5 * self.deceleration_m_s2 * t * t

    def speed_at_m_s(self, time_s: Any) -> np.ndarray:
        """The imposed speed along x at ``time_s`` (s), m/s."""
        t = np.minimum(np.asarray(time_s, dtype=float), self.stop_time_s)
        return self.speed_m_s - self.deceleration_m_s2 * t

    def contact_force_N(self, time_s: np.ndarray, position_m: np.ndarray, velocity_m_s: np.ndarray,
                        acceleration_m_s2: np.ndarray) -> np.ndarray | None:
        """The force of the body's contacts on the vehicle, global frame, N, shape (n, 3), from the vehicle's own
        balance, or None when the vehicle's balance does not give it (a guided vehicle: its guidance carries
        the reaction). The arguments are the vehicle's sampled motion, shape (n,) and (n, 3)."""
        return None

    def work_on_body(self, states: Any) -> Callable[[], float] | None:
        """A function giving the work the vehicle has done on the body so far, J, when its own balance gives
        it (else None); ``states`` is the :class:`hbexu.assembly.state.NodeStates` that holds its node."""
        return None


@dataclass(frozen=True)
class HeavyVehicleMotion(VehicleMotion):
    """The imposed motion of a very heavy free body (mass ``mass_kg``), braked by a mass-proportional load
    until it stops and held on its line by stiff coordinate springs: its own balance gives the force and
    the work of the body on it."""

    mass_kg: float = HEAVY_VEHICLE_MASS_KG
    balance_gives_force: bool = field(default=True, init=False)

    def braking_m_s2(self, time_s: np.ndarray) -> np.ndarray:
        """The braking deceleration acting at ``time_s`` (s): a until the stop, 0 after, m/s^2."""
        return np.where(np.asarray(time_s) < self.stop_time_s, self.deceleration_m_s2, 0.0)

    def contact_force_N(self, time_s: np.ndarray, position_m: np.ndarray, velocity_m_s: np.ndarray,
                        acceleration_m_s2: np.ndarray) -> np.ndarray:
        # m a = contact + braking + guide springs (y, z)
        zeros = np.zeros(len(time_s))
        braking = np.column_stack([self.braking_m_s2(time_s), zeros, zeros])
        return self.mass_kg * (acceleration_m_s2 + braking) + GUIDE_STIFFNESS * position_m * [0.0, 1.0, 1.0] + \
            GUIDE_DAMPING * velocity_m_s * [0.0, 1.0, 1.0]

    def work_on_body(self, states: Any) -> Callable[[], float]:
        """What the vehicle lost beyond its braking, -(delta(M v_x^2 / 2) + M a delta x_braked), J, with
        delta x_braked the travel while the brake acts (the guide springs act across x and do no work
        along it)."""
        states.read()
        row = states.index(self.node)
        x0, v0 = float(states.positions_m[row, 0]), float(states.velocities_m_s[row, 0])
        mass, a, stop = self.mass_kg, self.deceleration_m_s2, self.stop_time_s

        def work() -> float:
            states.read()
            x, v = float(states.positions_m[row, 0]), float(states.velocities_m_s[row, 0])
            # after the stop no load acts along x: the vehicle was where it is less its free drift since
            braked_to = x if states.time_s < stop else x - v * (states.time_s - stop)
            return -(0.5 * mass * (v * v - v0 * v0) + mass * a * (braked_to - x0))

        return work


class Formulation:
    """How the joints of a body model and an imposed vehicle motion are built for a kind of solver.

    Attributes
    ----------
    name : str
        What configurations and results call it.
    solvers : tuple of str
        The solvers (:data:`hbexu.simulation.SOLVERS`) that can run a model built this way.
    node_type : str
        The segments' rigid-body node kind (:func:`hbexu.bodies.exudyn_bodies.add_segment_body`).
    constraint_joints : bool
        Whether the joints are Exudyn constraints (otherwise penalty connectors).
    constant_mass_matrix : bool
        Whether the system's mass matrix stays what it is at the start, so that the solver may compute and invert
        it once (Exudyn's ``reuseConstantMassMatrix``).
    """

    name: str = ""
    solvers: tuple[str, ...] = ()
    node_type: str = ""
    constraint_joints: bool = True
    constant_mass_matrix: bool = False

    def __repr__(self) -> str:
        return f"<formulation {self.name!r} for {list(self.solvers)}>"

    def check_limit_mode(self, limit_mode: str) -> None:
        """Raise :class:`HbexuInputError` if the joints cannot be built with ``limit_mode``."""

    def add_body_joint(self, mbs: Any, subject: Subject, spec: JointSpec, bodies: dict[str, Any], limit_mode: str,
                       penalty: PenaltyJointParameters, prefix: str) -> JointItems:
        """Add one joint of ``subject`` between the segment ``bodies`` (Exudyn object indices by segment)."""
        raise NotImplementedError

    def add_vehicle_motion(self, mbs: Any, ground_marker: Any, x0_m: float, speed_m_s: float,
                           deceleration_m_s2: float, name: str = "vehicle") -> VehicleMotion:
        """Add a vehicle body moving along global x as imposed (see :class:`VehicleMotion`); its rigid
        body is named ``name`` and every other item ``name_...``. ``ground_marker`` is a rigid-body marker
        on the ground at the origin (the guided vehicle's joint)."""
        raise NotImplementedError


class JointConstraints(Formulation):
    """Exudyn joint constraints (Euler-parameter nodes); the vehicle on a translational joint."""

    name = "constraints"
    solvers = IMPLICIT_SOLVERS
    node_type = "euler_parameters"
    constraint_joints = True

    def add_body_joint(self, mbs: Any, subject: Subject, spec: JointSpec, bodies: dict[str, Any], limit_mode: str,
                       penalty: PenaltyJointParameters, prefix: str) -> JointItems:
        items = add_joint(mbs, spec, bodies[spec.parent], bodies[spec.child], prefix, constraint=True)
        limit, function = None, None
        if limit_mode != "off":
            limit, function = add_limit_connector(mbs, spec, items.parent_marker, items.child_marker, limit_mode,
                                                  prefix)
        return JointItems(items.joint, limit, items.parent_marker, items.child_marker, function)

    def add_vehicle_motion(self, mbs: Any, ground_marker: Any, x0_m: float, speed_m_s: float,
                           deceleration_m_s2: float, name: str = "vehicle") -> VehicleMotion:
        """A translational joint to the ground and the imposed displacement along it (a compiled offset)."""
        from exudyn.advancedUtilities import CreateSymbolicUserFunction
        from exudyn.itemInterface import (MarkerBodyRigid, MarkerNodeCoordinate, NodePointGround, NodeRigidBodyEP,
                                          ObjectConnectorCoordinate, ObjectJointPrismaticX, ObjectRigidBody)

        v0, a = speed_m_s, deceleration_m_s2
        node = mbs.AddNode(NodeRigidBodyEP(name=f"{name}_node", referenceCoordinates=[x0_m, 0, 0, 1, 0, 0, 0],
                                           initialVelocities=[v0, 0, 0, 0, 0, 0, 0]))
        body = mbs.AddObject(ObjectRigidBody(name=name, nodeNumber=node, mass=GUIDED_VEHICLE_MASS_KG,
                                             inertia=[*GUIDED_VEHICLE_INERTIA_KG_M2, 0, 0, 0]))
        marker = mbs.AddMarker(MarkerBodyRigid(name=f"{name}_guide_marker", bodyNumber=body, localPosition=[0, 0, 0]))
        mbs.AddObject(ObjectJointPrismaticX(name=f"{name}_guide", markerNumbers=[ground_marker, marker]))
        fixed = mbs.AddMarker(MarkerNodeCoordinate(name=f"{name}_motion_ground_marker",
                                                   nodeNumber=mbs.AddNode(NodePointGround(name=f"{name}_motion_ground")),
                                                   coordinate=0))
        moving = mbs.AddMarker(MarkerNodeCoordinate(name=f"{name}_motion_x_marker", nodeNumber=node, coordinate=0))
        motion = mbs.AddObject(ObjectConnectorCoordinate(name=f"{name}_motion", markerNumbers=[fixed, moving]))
        stop_s = v0 / a if a > 0 else NEVER_S

        def imposed_displacement(mbs, t, itemNumber, lOffset):
            import exudyn

            tt = exudyn.symbolic.min(t, stop_s)
            return v0 * tt - 0.5 * a * tt * tt

        function = CreateSymbolicUserFunction(mbs, imposed_displacement, "offsetUserFunction", motion)
        mbs.SetObjectParameter(motion, "offsetUserFunction", function)
        return VehicleMotion(node, body, float(x0_m), float(v0), float(a), (function,))


class PenaltyJoints(Formulation):
    """Penalty joints (rotation-vector Lie-group nodes); the vehicle a heavy, braked, spring-guided body."""

    name = "penalty"
    solvers = EXPLICIT_SOLVERS
    node_type = "rotation_vector"
    constraint_joints = False
    # every body a rigid body on a rotation-vector Lie-group node at its CG (segments and vehicle): its mass matrix
    # is diag(m I, J) with J in the body frame, whatever the body's pose (Euler-parameter nodes' is not)
    constant_mass_matrix = True

    def check_limit_mode(self, limit_mode: str) -> None:
        if limit_mode == "off":
            raise HbexuInputError(f"formulation {self.name!r} carries the joint limits in the joint connector; "
                                  "limit_mode must be 'symbolic' or 'python'")

    def add_body_joint(self, mbs: Any, subject: Subject, spec: JointSpec, bodies: dict[str, Any], limit_mode: str,
                       penalty: PenaltyJointParameters, prefix: str) -> JointItems:
        items = add_joint(mbs, spec, bodies[spec.parent], bodies[spec.child], prefix, constraint=False)
        joint_penalty = penalty.joint_values(subject.segments[spec.parent], subject.segments[spec.child])
        joint, function = add_penalty_joint(mbs, spec, items.parent_marker, items.child_marker, limit_mode,
                                            joint_penalty, prefix)
        return JointItems(joint, joint, items.parent_marker, items.child_marker, function)

    def add_vehicle_motion(self, mbs: Any, ground_marker: Any, x0_m: float, speed_m_s: float,
                           deceleration_m_s2: float, name: str = "vehicle") -> HeavyVehicleMotion:
        """Explicit solvers take no constraints: a very heavy vehicle, braked by a mass-proportional load
        (a compiled user function: -a until the stop, 0 after) and held on its line by stiff coordinate
        springs (y, z and the three rotations)."""
        from exudyn.advancedUtilities import CreateSymbolicUserFunction
        from exudyn.itemInterface import (LoadMassProportional, MarkerBodyMass, MarkerNodeCoordinate, NodePointGround,
                                          NodeRigidBodyRotVecLG, ObjectConnectorCoordinateSpringDamper, ObjectRigidBody)

        v0, a, mass = speed_m_s, deceleration_m_s2, HEAVY_VEHICLE_MASS_KG
        node = mbs.AddNode(NodeRigidBodyRotVecLG(name=f"{name}_node", referenceCoordinates=[x0_m, 0, 0, 0, 0, 0],
                                                 initialVelocities=[v0, 0, 0, 0, 0, 0]))
        body = mbs.AddObject(ObjectRigidBody(name=name, nodeNumber=node, mass=mass, inertia=[mass, mass, mass, 0, 0, 0]))
        mass_marker = mbs.AddMarker(MarkerBodyMass(name=f"{name}_mass_marker", bodyNumber=body))
        load = mbs.AddLoad(LoadMassProportional(name=f"{name}_braking", markerNumber=mass_marker,
                                                loadVector=[-a, 0, 0]))
        stop_s = v0 / a if a > 0 else NEVER_S

        def braking(mbs, t, loadVector):
            import exudyn

            symbolic = exudyn.symbolic
            return symbolic.IfThenElse(t < stop_s, symbolic.Real(1.0), symbolic.Real(0.0)) * loadVector

        function = CreateSymbolicUserFunction(mbs, braking, "loadVectorUserFunction", load)
        mbs.SetLoadParameter(load, "loadVectorUserFunction", function)
        ground = mbs.AddNode(NodePointGround(name=f"{name}_guide_ground"))
        ground_coordinate = mbs.AddMarker(MarkerNodeCoordinate(name=f"{name}_guide_ground_marker", nodeNumber=ground,
                                                               coordinate=0))
        for coordinate, label in zip(range(1, 6), ("y", "z", "rx", "ry", "rz")):
            vehicle_coordinate = mbs.AddMarker(MarkerNodeCoordinate(name=f"{name}_guide_{label}_marker",
                                                                    nodeNumber=node, coordinate=coordinate))
            mbs.AddObject(ObjectConnectorCoordinateSpringDamper(
                name=f"{name}_guide_{label}", markerNumbers=[ground_coordinate, vehicle_coordinate],
                stiffness=GUIDE_STIFFNESS, damping=GUIDE_DAMPING))
        return HeavyVehicleMotion(node, body, float(x0_m), float(v0), float(a), (function,), mass_kg=mass)


JOINT_CONSTRAINTS = JointConstraints()
PENALTY_JOINTS = PenaltyJoints()
#: every formulation, the first serving a solver being its default
FORMULATIONS: tuple[Formulation, ...] = (JOINT_CONSTRAINTS, PENALTY_JOINTS)


def formulation_named(name: str | Formulation) -> Formulation:
    """The formulation called ``name`` (a formulation is returned as it is)."""
    if isinstance(name, Formulation):
        return name
    for formulation in FORMULATIONS:
        if formulation.name == name:
            return formulation
    raise HbexuInputError(f"formulation must be one of {[f.name for f in FORMULATIONS]}, got {name!r}")


def formulation_for(solver: str, formulation: str | Formulation | None = None) -> Formulation:
    """The formulation a solver runs: the one that serves it, or the one asked for (by name or as an object)
    if it serves the solver; an invalid pairing raises :class:`HbexuInputError` naming both and what the
    solver allows."""
    if solver not in SOLVERS:
        raise HbexuInputError(f"solver must be one of {list(SOLVERS)}, got {solver!r}")
    serving = [f for f in FORMULATIONS if solver in f.solvers]
    if formulation is None:
        return serving[0]
    chosen = formulation_named(formulation)
    if solver not in chosen.solvers:
        raise HbexuInputError(f"formulation {chosen.name!r} does not serve solver {solver!r}: it serves "
                              f"{list(chosen.solvers)}; solver {solver!r} takes formulation "
                              f"{' or '.join(repr(f.name) for f in serving)}")
    return chosen
