"""Joint loads from Exudyn's joint and connector outputs against the Newton-Euler balance of a swinging segment,
for both joint formulations and both joint kinds: m (a - g) = F and I alpha + w x I w = M + r x F (head frame,
about the CG), with F, M the load the parent (here the ground) exerts on the child."""

from __future__ import annotations

import numpy as np
import pytest

from hbexu import SolverSettings, run
from hbexu.assembly.joint_loads import add_joint_load_sensors, joint_load_on_child
from hbexu.units import STANDARD_GRAVITY_M_S2
from single_joint import hang_segment


def _swing(subject, joint_name, formulation, angle, omega):
    import exudyn as exu
    from exudyn.itemInterface import SensorBody

    mbs = exu.SystemContainer().AddSystem()
    items, joint_items = hang_segment(mbs, subject, joint_name, angle, omega, formulation=formulation)
    limit_item = joint_items.limit if formulation == "constraints" else None
    loads = add_joint_load_sensors(mbs, subject.joints[joint_name], formulation, joint_items.joint, limit_item)
    body = {q: mbs.AddSensor(SensorBody(bodyNumber=items.body, outputVariableType=getattr(exu.OutputVariableType, q),
                                        storeInternal=True))
            for q in ("Acceleration", "RotationMatrix", "AngularVelocityLocal", "AngularAccelerationLocal")}
    run(mbs, SolverSettings(end_time_s=0.25, time_step_s=1e-4))

    def stored(sensor):
        return mbs.GetSensorStoredData(sensor)[:, 1:]

    rotation = stored(body["RotationMatrix"]).reshape(-1, 3, 3)
    ground = np.broadcast_to(np.eye(3), rotation.shape)
    force, moment = joint_load_on_child(loads, stored, ground, rotation)
    return stored, body, rotation, force, moment


def _moment_balance(subject, joint_name, stored, body, rotation, force, moment):
    """Both sides of the child's moment balance about its CG, child frame: the loads' moment (the joint's moment
    plus its force's about the CG) and I alpha + w x I w."""
    joint = subject.joints[joint_name]
    inertia = subject.segments[joint.child].inertia_kg_m2
    omega, alpha = stored(body["AngularVelocityLocal"]), stored(body["AngularAccelerationLocal"])
    euler = np.einsum("ij,nj->ni", inertia, alpha) + np.cross(omega, np.einsum("ij,nj->ni", inertia, omega))
    local = np.einsum("nji,nj->ni", rotation, moment) + np.cross(joint.child_position_m,
                                                                  np.einsum("nji,nj->ni", rotation, force))
    return local, euler


@pytest.mark.parametrize("formulation", ["constraints", "penalty"])
@pytest.mark.parametrize("joint_name, angle, omega", [
    ("right_knee", (0.0, 0.6, 0.0), (0.0, 3.0, 0.0)),           # revolute: flexion swing, at its limit late on
    ("head_neck", (0.2, 0.3, -0.1), (1.0, 2.0, 0.5)),            # spherical: a tumbling swing into its limits
])
def test_the_load_on_the_child_balances_its_motion(subject, formulation, joint_name, angle, omega):
    stored, body, rotation, force, moment = _swing(subject, joint_name, formulation, angle, omega)
    segment = subject.segments[subject.joints[joint_name].child]
    needed_force = segment.mass_kg * (stored(body["Acceleration"]) - [0.0, 0.0, -STANDARD_GRAVITY_M_S2])
    about_cg, euler = _moment_balance(subject, joint_name, stored, body, rotation, force, moment)
    later = slice(5, None)  # the generalized-alpha start-up
    np.testing.assert_allclose(force[later], needed_force[later], atol=1e-6 * np.abs(needed_force).max() + 1e-9)
    np.testing.assert_allclose(about_cg[later], euler[later], atol=1e-5 * np.abs(euler).max() + 1e-9)
    assert np.abs(moment).max() > 0.5  # the limits and (revolute) the locked axes carry moments


def test_a_penalty_knee_carries_moments_about_its_locked_axes(subject):
    """Spun about all three axes, the revolute penalty knee holds the shank on its axis with moments about x and
    z (the lateral bending and torsion a knee carries), which balance the shank's motion."""
    stored, body, rotation, force, moment = _swing(subject, "right_knee", "penalty", (0.0, 0.6, 0.0), (0.8, 3.0, 0.6))
    about_cg, euler = _moment_balance(subject, "right_knee", stored, body, rotation, force, moment)
    np.testing.assert_allclose(about_cg[5:], euler[5:], atol=1e-5 * np.abs(euler).max())
    locked = np.einsum("nji,nj->ni", rotation, moment)[:, [0, 2]]
    assert np.abs(locked).max() > 5.0


def test_penalty_loads_computed_from_the_motion_equal_the_connectors_outputs(subject):
    """The penalty joints' loads computed after the run from the segments' recorded motion
    (:class:`hbexu.assembly.joint_loads.PenaltyJointLoad`, what the impact channels use) equal Exudyn's own
    connector outputs, for every joint of a whole body tumbling into its limits."""
    import exudyn as exu
    from exudyn.itemInterface import SensorBody

    from hbexu.assembly.joint_loads import model_joint_load_sensors
    from hbexu.assembly.model import build_model
    from hbexu.posture import named_posture

    mbs = exu.SystemContainer().AddSystem()
    model = build_model(mbs, subject, named_posture("walking_mid_stance", subject.joints), formulation="penalty",
                        initial_angular_velocity_rad_s=(4.0, -6.0, 3.0), initial_velocity_m_s=(1.0, 0.0, 2.0))
    computed = {name: model_joint_load_sensors(mbs, model, name) for name in subject.joints}
    read = {name: add_joint_load_sensors(mbs, subject.joints[name], "penalty", model.joints[name])
            for name in subject.joints}
    pose = {(name, q): mbs.AddSensor(SensorBody(bodyNumber=model.bodies[name], storeInternal=True,
                                                outputVariableType=getattr(exu.OutputVariableType, q)))
            for name in subject.segments for q in ("Position", "RotationMatrix")}
    run(mbs, SolverSettings(end_time_s=0.2, time_step_s=1e-4, solver="velocity_verlet"))

    def stored(sensor):
        return mbs.GetSensorStoredData(sensor)[:, 1:]

    loaded = 0
    for name, joint in subject.joints.items():
        rotation = {s: stored(pose[s, "RotationMatrix"]).reshape(-1, 3, 3) for s in (joint.parent, joint.child)}
        position = {s: stored(pose[s, "Position"]) for s in (joint.parent, joint.child)}
        expected = joint_load_on_child(read[name], stored, rotation[joint.parent], rotation[joint.child])
        got = joint_load_on_child(computed[name], stored, rotation[joint.parent], rotation[joint.child],
                                  position[joint.parent], position[joint.child])
        for want, have in zip(expected, got):
            np.testing.assert_allclose(have, want, rtol=0, atol=1e-9 * np.abs(want).max() + 1e-9)
        loaded += np.abs(expected[1]).max() > 1.0
    assert loaded >= 10, loaded  # most joints carry moments: limits and locked axes are exercised


@pytest.mark.parametrize("scale", [0.0, 1e-9, 5e-5, 1e-4, 2e-4, 1e-2, 1.0, 3.0])
def test_the_closed_form_se3_displacement_solves_its_equation(scale):
    """``se3_displacement`` gives the u of ``T(phi)^T u = relative`` (Exudyn's TExpSO3, built here from its series
    and closed form) to rounding, from no rotation through the series' switch to nearly pi."""
    from hbexu.assembly.joint_loads import se3_displacement

    rng = np.random.default_rng(7)
    direction = rng.normal(size=(50, 3))
    phi = scale * direction / np.linalg.norm(direction, axis=1)[:, None]
    relative = rng.normal(size=(50, 3))
    u = se3_displacement(phi, relative)
    angle = np.linalg.norm(phi, axis=1)[:, None, None]
    skew = np.zeros((50, 3, 3))
    skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -phi[:, 2], phi[:, 1], -phi[:, 0]
    skew -= skew.transpose(0, 2, 1)
    series = angle < 1e-2  # (x - sin x) / x^3 loses digits below this in closed form
    safe = np.where(series, 1.0, angle)
    c1 = np.where(series, 0.5 - angle**2 / 24 + angle**4 / 720, (1 - np.cos(safe)) / safe**2)
    c2 = np.where(series, 1 / 6 - angle**2 / 120 + angle**4 / 5040, (safe - np.sin(safe)) / safe**3)
    tangent = np.eye(3) - c1 * skew + c2 * skew @ skew
    np.testing.assert_allclose(np.einsum("nji,nj->ni", tangent, u), relative, rtol=0, atol=1e-14)
    if scale == 0.0:
        np.testing.assert_array_equal(u, relative)
