"""Whole-model dynamics: free fall, conservation laws, a closed-form pendulum, determinism, naming."""

from __future__ import annotations

import re

import numpy as np
import pytest

from hbexu import SolverSettings, add_segment_sensor, build_model, named_posture, run
from hbexu.rotations import matrix_to_rotation_vector
from hbexu.units import STANDARD_GRAVITY_M_S2
from single_joint import hang_segment


def test_free_fall_centre_of_gravity_accelerates_at_g(mbs, subject):
    """Whatever the joints do, the body's CG falls at g: internal forces cancel."""
    model = build_model(mbs, subject, named_posture("walking_mid_stance", subject.joints))
    sensors = {name: add_segment_sensor(mbs, model, name, "acceleration") for name in subject.segments}
    run(mbs, SolverSettings(end_time_s=0.3, time_step_s=1e-4, sample_rate_hz=1000))
    total = sum(s.mass_kg for s in subject.segments.values())
    cg_acceleration = sum(subject.segments[n].mass_kg * mbs.GetSensorStoredData(s)[:, 1:] for n, s in sensors.items()) / total
    np.testing.assert_allclose(cg_acceleration, np.tile([0.0, 0.0, -STANDARD_GRAVITY_M_S2], (len(cg_acceleration), 1)), atol=1e-6)


def _momenta(mbs, model, configuration):
    import exudyn as exu

    kind = exu.ConfigurationType.Initial if configuration == "initial" else exu.ConfigurationType.Current
    out = exu.OutputVariableType
    linear, angular = np.zeros(3), np.zeros(3)
    for name, node in model.nodes.items():
        segment = model.subject.segments[name]
        position = np.array(mbs.GetNodeOutput(node, out.Position, configuration=kind))
        velocity = np.array(mbs.GetNodeOutput(node, out.Velocity, configuration=kind))
        rotation = np.array(mbs.GetNodeOutput(node, out.RotationMatrix, configuration=kind)).reshape(3, 3)
        omega = np.array(mbs.GetNodeOutput(node, out.AngularVelocity, configuration=kind))
        linear += segment.mass_kg * velocity
        angular += segment.mass_kg * np.cross(position, velocity) + rotation @ segment.inertia_kg_m2 @ rotation.T @ omega
    return linear, angular


def test_momentum_conserved_in_zero_gravity_without_limits(mbs, subject):
    """Zero gravity, no damping, limits off, an initial spin: the segments flail, but linear and angular
    momentum of the whole body stay constant."""
    model = build_model(mbs, subject, named_posture("walking_mid_stance", subject.joints), gravity=False,
                        limit_mode="off", initial_velocity_m_s=(1.0, -0.5, 2.0),
                        initial_angular_velocity_rad_s=(3.0, -2.0, 4.0))
    run(mbs, SolverSettings(end_time_s=0.5, time_step_s=2e-4, spectral_radius=1.0, newton_relative_tolerance=1e-10))
    linear0, angular0 = _momenta(mbs, model, "initial")
    linear1, angular1 = _momenta(mbs, model, "current")
    assert np.linalg.norm(angular0) > 5.0
    np.testing.assert_allclose(linear1, linear0, rtol=0, atol=1e-8 * np.linalg.norm(linear0))
    np.testing.assert_allclose(angular1, angular0, rtol=0, atol=1e-5 * np.linalg.norm(angular0))
    # the motion was not rigid: joints moved
    from hbexu import joint_angles_rad
    moved = joint_angles_rad(mbs, model)
    assert max(np.linalg.norm(moved[n] - model.posture.angle(n)) for n in moved) > 0.1


def test_shank_pendulum_period_equals_the_closed_form(mbs, subject):
    """The lower leg swinging on the knee (thigh fixed): small-angle period 2 pi sqrt(I_knee / (m g d))."""
    knee = subject.joints["right_knee"]
    shank = subject.segments["right_lower_leg"]
    arm = -knee.child_position_m  # knee -> CG in the shank frame
    rest = np.arctan2(arm[0], -arm[2])  # the CG hangs straight below the knee
    items, _ = hang_segment(mbs, subject, "right_knee", (0.0, rest + np.radians(2.0), 0.0), limit_mode="off")
    import exudyn as exu
    from exudyn.itemInterface import SensorBody
    sensor = mbs.AddSensor(SensorBody(name="shank_rotation", bodyNumber=items.body, storeInternal=True,
                                      writeToFile=False, outputVariableType=exu.OutputVariableType.RotationMatrix))
    run(mbs, SolverSettings(end_time_s=3.0, time_step_s=1e-3, sample_rate_hz=1000, spectral_radius=1.0))
    data = mbs.GetSensorStoredData(sensor)
    swing = np.array([matrix_to_rotation_vector(r.reshape(3, 3))[1] for r in data[:, 1:]]) - rest
    crossings = data[1:, 0][np.diff(np.sign(swing)) != 0]
    period = 2 * np.mean(np.diff(crossings))
    d = np.hypot(arm[0], arm[2])  # distance of the CG from the knee axis (y)
    inertia = shank.inertia_kg_m2[1, 1] + shank.mass_kg * d**2
    expected = 2 * np.pi * np.sqrt(inertia / (shank.mass_kg * STANDARD_GRAVITY_M_S2 * d))
    assert period == pytest.approx(expected, rel=2e-3)


def test_two_identical_runs_give_identical_results(subject):
    import exudyn as exu

    results = []
    for _ in range(2):
        mbs = exu.SystemContainer().AddSystem()
        model = build_model(mbs, subject, named_posture("walking_mid_stance", subject.joints),
                            initial_angular_velocity_rad_s=(0.0, 0.0, 2.0))
        sensor = add_segment_sensor(mbs, model, "head", "acceleration")
        run(mbs, SolverSettings(end_time_s=0.2))
        results.append(mbs.GetSensorStoredData(sensor))
    np.testing.assert_array_equal(results[0], results[1])


def test_every_exudyn_item_has_a_unique_meaningful_name(mbs, subject):
    model = build_model(mbs, subject)
    add_segment_sensor(mbs, model, "head", "acceleration")
    default = re.compile(r"^(node|object|marker|load|sensor)\d+$")
    names = []
    for count, getter in ((mbs.systemData.NumberOfNodes(), mbs.GetNode),
                          (mbs.systemData.NumberOfObjects(), mbs.GetObject),
                          (mbs.systemData.NumberOfMarkers(), mbs.GetMarker),
                          (mbs.systemData.NumberOfLoads(), mbs.GetLoad),
                          (mbs.systemData.NumberOfSensors(), mbs.GetSensor)):
        names += [getter(i)["name"] for i in range(count)]
    assert not [n for n in names if default.match(n) or not n]
    assert len(names) == len(set(names))
    assert "left_knee_limit" in names and "head_neck_joint" in names and "right_foot" in names


@pytest.mark.parametrize("solver", ["velocity_verlet", "rk44"])
def test_penalty_joints_conserve_momentum_and_start_as_a_rigid_spin(mbs, subject, solver):
    """The penalty formulation (rotation-vector nodes, explicit solvers): an initial rigid-body spin leaves
    the joint angles unchanged at first, and linear and angular momentum stay constant without gravity
    (joint forces, limits and their damping are internal)."""
    from hbexu import joint_angles_rad

    posture = named_posture("walking_mid_stance", subject.joints)
    model = build_model(mbs, subject, posture, gravity=False, formulation="penalty",
                        initial_velocity_m_s=(1.0, -0.5, 2.0), initial_angular_velocity_rad_s=(3.0, -2.0, 4.0))
    run(mbs, SolverSettings(end_time_s=0.001, time_step_s=5e-5, solver=solver))
    early = joint_angles_rad(mbs, model)
    assert max(np.linalg.norm(early[n] - posture.angle(n)) for n in early) < 1e-4
    linear0, angular0 = _momenta(mbs, model, "initial")
    run(mbs, SolverSettings(end_time_s=0.3, time_step_s=5e-5, solver=solver))  # again from the initial state
    linear1, angular1 = _momenta(mbs, model, "current")
    np.testing.assert_allclose(linear1, linear0, rtol=0, atol=1e-6 * np.linalg.norm(linear0))
    np.testing.assert_allclose(angular1, angular0, rtol=0, atol=1e-3 * np.linalg.norm(angular0))
