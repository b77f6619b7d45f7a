"""Joint-limit connectors: the paper's law, and the same law acting in Exudyn simulations."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from hbexu import build_model, joint_angles_rad, limit_torque, run, standing
from hbexu.connectors.limits import axis_resistance
from hbexu.rotations import matrix_to_rotation_vector
from hbexu.simulation import SolverSettings
from single_joint import hang_segment


def test_torque_is_zero_inside_the_range(subject):
    for joint in subject.joints.values():
        for limit in joint.limits:
            theta = np.linspace(limit.lower_rad, limit.upper_rad, 2001)
            np.testing.assert_array_equal(limit_torque(theta, 0.0, limit), 0.0)


def test_every_stop_stiffness_matches_the_gebod_stop_10_degrees_past_it(subject):
    """The linear stops give GEBOD's stop torque 10 deg past the stop: flexural stops for x and y, the
    torsional stop for z (the deck's K1, K2 per joint, gebod_50th_male_joints.csv; subject not scaled)."""
    from hbexu.data import read_table
    from hbexu.joints.specs import gebod_joints

    beyond = np.radians(10.0)
    deck = {row["joint"]: row for row in read_table("gebod_50th_male_joints.csv")}
    for name, joint in gebod_joints().items():
        row = deck[name]
        for limit in joint.limits:
            if limit.axis == "z":
                torque = float(row["tors_K1_Nm_per_rad"]) * beyond + float(row["tors_K2_Nm_per_rad2"]) * beyond**2
            else:
                torque = float(row["flex_K2_Nm_per_rad2"]) * beyond**2
            assert limit.stiffness_Nm_per_rad * beyond == pytest.approx(torque, rel=0.02), (name, limit.axis)


def test_torque_is_linear_beyond_the_transition_and_restoring(subject):
    for joint in subject.joints.values():
        for limit in joint.limits:
            k, delta = limit.stiffness_Nm_per_rad, limit.transition_rad
            beyond = np.linspace(delta, 3 * delta, 11)
            np.testing.assert_allclose(limit_torque(limit.upper_rad + beyond, 0.0, limit), -k * beyond, rtol=1e-13)
            np.testing.assert_allclose(limit_torque(limit.lower_rad - beyond, 0.0, limit), k * beyond, rtol=1e-13)
            # inside the transition: between zero and the linear law, continuous at both ends
            inside = np.linspace(0, delta, 101)
            torque = -limit_torque(limit.upper_rad + inside, 0.0, limit)
            assert np.all(torque >= 0) and np.all(torque <= k * inside + 1e-12)
            assert np.all(np.diff(torque) >= 0)


def test_damping_everywhere_and_ramped_in_at_the_stops(subject):
    limit = subject.joints["right_hip"].limit("y")
    omega = 2.0
    assert limit_torque(0.0, omega, limit) == pytest.approx(-limit.joint_damping_Nms_per_rad * omega)
    beyond = limit.upper_rad + 2 * limit.transition_rad
    stiff = limit_torque(beyond, 0.0, limit)
    assert limit_torque(beyond, omega, limit) - stiff == pytest.approx(
        -(limit.joint_damping_Nms_per_rad + limit.stop_damping_Nms_per_rad) * omega)


def _sensors(mbs, body, connector):
    import exudyn as exu
    from exudyn.itemInterface import SensorBody, SensorObject

    out = exu.OutputVariableType
    kinds = {"rotation": (SensorBody, out.RotationMatrix), "omega": (SensorBody, out.AngularVelocity),
             "velocity": (SensorBody, out.Velocity), "torque": (SensorObject, out.TorqueLocal)}
    sensors = {}
    for key, (kind, variable) in kinds.items():
        target = {"bodyNumber": body} if kind is SensorBody else {"objectNumber": connector}
        sensors[key] = mbs.AddSensor(kind(name=f"test_{key}", outputVariableType=variable, storeInternal=True,
                                          writeToFile=False, **target))
    return sensors


def _hung_run(mbs, subject, joint, angle, omega, settings, limit_mode="symbolic"):
    items, joint_items = hang_segment(mbs, subject, joint, angle, omega, gravity=False, limit_mode=limit_mode)
    connector = joint_items.limit
    sensors = _sensors(mbs, items.body, connector)
    run(mbs, settings)
    data = {key: mbs.GetSensorStoredData(s)[:, 1:] for key, s in sensors.items()}
    data["time"] = mbs.GetSensorStoredData(sensors["torque"])[:, 0]
    data["rotation"] = data["rotation"].reshape(-1, 3, 3)
    return data


SHORT = SolverSettings(end_time_s=0.12, time_step_s=1e-4, sample_rate_hz=10_000)


def test_revolute_limit_torque_in_a_simulation_equals_the_law(mbs, subject):
    """The knee driven into its flexion stop: Exudyn's connector torque equals the law evaluated
    independently from the body's angle and angular velocity."""
    limit = subject.joints["right_knee"].limit("y")
    data = _hung_run(mbs, subject, "right_knee", (0, limit.upper_rad - 0.05, 0), (0, 8.0, 0), SHORT)
    theta = np.array([matrix_to_rotation_vector(r)[1] for r in data["rotation"]])
    assert theta.max() > limit.upper_rad + limit.transition_rad  # the stop was fully engaged
    expected = -limit_torque(theta, data["omega"][:, 1], limit)
    np.testing.assert_allclose(data["torque"][:, 0], expected, atol=1e-6 * np.abs(expected).max())
    assert theta[-1] < theta.max()  # and it pushed the shank back


def test_spherical_limit_torque_in_a_simulation_equals_the_law(mbs, subject):
    """The thigh thrown into its hip stops about all three axes at once."""
    joint = subject.joints["right_hip"]
    start = np.array([0.4, -1.9, 0.6])
    data = _hung_run(mbs, subject, "right_hip", start, (-6.0, -4.0, 5.0), SHORT)
    theta = np.array([matrix_to_rotation_vector(r) for r in data["rotation"]])
    # the relative angular velocity as the intrinsic connector sees it: in the mid frame exp(theta/2)
    from hbexu.rotations import rotation_vector_to_matrix
    omega_mid = np.array([rotation_vector_to_matrix(t / 2).T @ w for t, w in zip(theta, data["omega"])])
    engaged = 0
    for axis, limit in enumerate(joint.limits):
        expected = axis_resistance(theta[:, axis], omega_mid[:, axis], limit)
        np.testing.assert_allclose(data["torque"][:, axis], expected, atol=1e-6 * max(1.0, np.abs(expected).max()))
        engaged += np.any((theta[:, axis] > limit.upper_rad) | (theta[:, axis] < limit.lower_rad))
    assert engaged >= 2


def test_symbolic_and_python_user_functions_give_the_same_motion(subject):
    import exudyn as exu

    results = []
    for mode in ("symbolic", "python"):
        mbs = exu.SystemContainer().AddSystem()
        results.append(_hung_run(mbs, subject, "right_hip", (0.4, -1.9, 0.6), (-6.0, -4.0, 5.0), SHORT, mode))
    for key in ("rotation", "omega", "torque"):
        np.testing.assert_allclose(results[0][key], results[1][key], rtol=0, atol=1e-9)


def _stop_energy(theta, limit):
    """Elastic energy stored in the stop, J: integral of the restoring torque at zero rate."""
    grid = np.linspace(0.0, theta.max() + 0.01, 20001)
    energy = cumulative_trapezoid(axis_resistance(grid, 0.0, limit), grid, initial=0.0)
    return np.interp(theta, grid, energy)


@pytest.mark.parametrize("damped", [True, False])
def test_energy_is_conserved_without_damping_and_only_dissipated_with_it(subject, damped):
    """Knee against its flexion stop, no gravity: kinetic + stop energy is constant without damping and
    never increases with it."""
    import exudyn as exu

    from hbexu.joints.specs import RevoluteJointSpec

    knee = subject.joints["right_knee"]
    limit = knee.limit("y")
    if not damped:
        limit = dataclasses.replace(limit, joint_damping_Nms_per_rad=0.0, stop_damping_Nms_per_rad=0.0)
    joints = dict(subject.joints)
    joints["right_knee"] = RevoluteJointSpec(knee.name, knee.parent, knee.child, knee.parent_position_m,
                                             knee.child_position_m, (limit,))
    custom = dataclasses.replace(subject, joints=joints)
    mbs = exu.SystemContainer().AddSystem()
    settings = SolverSettings(end_time_s=0.3, time_step_s=1e-4, spectral_radius=1.0)
    data = _hung_run(mbs, custom, "right_knee", (0, 2.0, 0), (0, 6.0, 0), settings)
    segment = subject.segments[knee.child]
    kinetic = 0.5 * segment.mass_kg * np.sum(data["velocity"] ** 2, axis=1) + 0.5 * np.einsum(
        "ni,nij,njk,nlk,nl->n", data["omega"], data["rotation"], np.broadcast_to(segment.inertia_kg_m2, (len(data["time"]), 3, 3)),
        data["rotation"], data["omega"])
    theta = np.array([matrix_to_rotation_vector(r)[1] for r in data["rotation"]])
    assert theta.max() > limit.upper_rad + limit.transition_rad
    energy = kinetic + _stop_energy(theta, limit)
    if damped:
        assert np.all(np.diff(energy) <= 1e-6 * energy[0])
        assert energy[-1] < 0.9 * energy[0]
    else:
        np.testing.assert_allclose(energy, energy[0], rtol=2e-3)


# joints that share no light segment, so that neighbouring stops do not push against each other
NON_ADJACENT_GROUPS = (
    ("lumbar", "lower_neck", "right_knee", "left_knee", "right_shoulder", "left_shoulder"),
    ("waist", "head_neck", "right_hip", "left_hip", "right_elbow", "left_elbow"),
    ("right_ankle", "left_ankle"),
)


@pytest.mark.parametrize("group", NON_ADJACENT_GROUPS)
@pytest.mark.parametrize("side", ["upper", "lower"])
@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_every_stop_of_the_assembled_model_pushes_back(subject, axis, side, group):
    """Joints started 6 deg beyond one stop (one axis, one side) without gravity: every stop drives
    its joint back towards the range, on both body sides."""
    import exudyn as exu

    motions = {}
    for name in group:
        joint = subject.joints[name]
        if axis in joint.free_axes:
            limit = joint.limit(axis)
            angle = (limit.upper_rad if side == "upper" else limit.lower_rad) + np.radians(6 if side == "upper" else -6)
            motions[name] = (limit.upper_motion if angle > 0 else limit.lower_motion, abs(angle))
    posture = standing().with_joint_angles(subject.joints, {n: {m: a} for n, (m, a) in motions.items()})
    mbs = exu.SystemContainer().AddSystem()
    model = build_model(mbs, subject, posture, gravity=False)
    run(mbs, SolverSettings(end_time_s=0.01, time_step_s=1e-4))
    after = joint_angles_rad(mbs, model)
    for name in motions:
        index = "xyz".index(axis)
        before = posture.angle(name)[index]
        assert abs(after[name][index]) < abs(before), (name, before, after[name][index])


@pytest.mark.parametrize("stature_m, mass_kg", [(1.79, 77.0), (1.5, 50.0), (1.0, 30.0), (2.3, 30.0), (1.0, 250.0),
                                                (2.3, 250.0)])
def test_no_segment_gets_more_stop_damping_than_an_explicit_step_carries(stature_m, mass_kg):
    """With every stop of its joints on, a segment's damping (joint plus stop damping, the largest axis of each
    joint) times the reference step, over its least moment of inertia, is at most DAMPING_STEP_PRODUCT; the
    1.79 m / 77 kg subject keeps the table's values (its abdomen is at 0.89 of the bound)."""
    from hbexu.joints.specs import gebod_joints
    from hbexu.stability import DAMPING_STEP_PRODUCT, REFERENCE_STEP_S
    from hbexu.subject import make_subject

    subject = make_subject(stature_m, mass_kg)
    for name, segment in subject.segments.items():
        damping = sum(max(limit.joint_damping_Nms_per_rad + limit.stop_damping_Nms_per_rad for limit in joint.limits)
                      for joint in subject.joints.values() if name in (joint.parent, joint.child) and joint.limits)
        product = damping * REFERENCE_STEP_S / np.linalg.eigvalsh(segment.inertia_kg_m2).min()
        assert product <= DAMPING_STEP_PRODUCT * (1 + 1e-12), name
    if (stature_m, mass_kg) == (1.79, 77.0):
        assert all(joint.limits == table.limits for joint, table in zip(subject.joints.values(), gebod_joints().values()))


def test_a_small_subjects_spine_released_past_both_stops_comes_back_without_spinning_up():
    """The 1.50 m / 50 kg subject, weightless, released with the lumbar and the waist joint 22-24 deg about every
    axis (past every stop of both): the stops push the spine back and damp it. With the table's stop damping
    the light abdomen between the two stops was damped faster than the step allows and spun up to 300 rad/s
    (a family car at 40 km/h threw such a subject and the run stopped with the lumbar joint 5.3 mm open)."""
    import exudyn as exu

    from hbexu.assembly.state import NodeStates
    from hbexu.posture import Posture
    from hbexu.subject import make_subject

    subject = make_subject(1.5, 50.0)
    angle = np.radians([-22.0, -24.0, -24.0])
    mbs = exu.SystemContainer().AddSystem()
    model = build_model(mbs, subject, Posture("spine past its stops", {"lumbar": angle, "waist": angle}),
                        gravity=False, formulation="penalty")
    mbs.Assemble()
    states = NodeStates(mbs, list(model.nodes.values()))
    abdomen = list(model.nodes).index("abdomen")
    spin = []

    def between(m, t):
        states.read()
        spin.append(float(np.linalg.norm(states.angular_velocities_local_rad_s[abdomen])))
        return True

    run(mbs, SolverSettings(end_time_s=0.2, time_step_s=1e-4, solver="velocity_verlet"), between=between,
        period_s=1e-3)
    assert max(spin) < 10.0  # 2 rad/s now; 309 rad/s with the table's stop damping
    assert spin[-1] < 0.5 * max(spin)


def test_joints_without_stop_damping_come_back_unchanged_however_damped():
    """Only stop damping is reduced: joints that have none (a table of one's own) are returned as they are, even
    where their joint damping alone is above the bound (it used to divide by their zero stop damping)."""
    from hbexu.subject import make_subject, stable_stop_damping

    subject = make_subject(1.0, 30.0)
    joints = {name: dataclasses.replace(joint, limits=tuple(
        dataclasses.replace(limit, stop_damping_Nms_per_rad=0.0, joint_damping_Nms_per_rad=10.0)
        for limit in joint.limits)) for name, joint in subject.joints.items()}
    stable = stable_stop_damping(subject.segments, joints)
    assert all(stable[name] is joints[name] for name in joints)


def test_the_three_branch_law_is_the_full_step_law_to_the_last_bit(subject):
    """``axis_resistance`` evaluates only the switch of the side it is on; the module docstring's law with both
    STEP switches (written out here) gives the same numbers to the last bit for every axis of the model, from deep
    past either stop through both transitions (and one ulp either side of each edge) to inside the range, with
    numpy arrays and with plain floats (the compiled functions are checked against the Python ones elsewhere)."""
    from hbexu.connectors.step import PYTHON_OPS, adams_step

    def full_law(theta, omega, limit):
        upper, lower, delta = limit.upper_rad, limit.lower_rad, limit.transition_rad
        s_upper = adams_step(theta, upper, 0.0, upper + delta, 1.0)
        s_lower = adams_step(theta, lower - delta, 1.0, lower, 0.0)
        damping = limit.joint_damping_Nms_per_rad + limit.stop_damping_Nms_per_rad * (s_upper + s_lower)
        k = limit.stiffness_Nm_per_rad
        return k * (theta - upper) * s_upper + k * (theta - lower) * s_lower + damping * omega

    rng = np.random.default_rng(11)
    for joint in subject.joints.values():
        for limit in joint.limits:
            edges = [limit.lower_rad - limit.transition_rad, limit.lower_rad, limit.upper_rad,
                     limit.upper_rad + limit.transition_rad]
            theta = np.concatenate([rng.uniform(limit.lower_rad - 0.5, limit.upper_rad + 0.5, 400), edges,
                                    np.nextafter(edges, np.inf), np.nextafter(edges, -np.inf)])
            omega = rng.normal(0.0, 20.0, len(theta))
            np.testing.assert_array_equal(axis_resistance(theta, omega, limit), full_law(theta, omega, limit))
            for t, w in zip(theta[::7], omega[::7]):
                assert axis_resistance(float(t), float(w), limit, PYTHON_OPS) == full_law(theta=np.float64(t),
                                                                                         omega=w, limit=limit)
