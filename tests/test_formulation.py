"""The joint formulations: which solver runs which, invalid pairings, and the imposed vehicle motion of each
(exact before the stop, at rest after it, the heavy vehicle's work bookkeeping through the stop)."""

from __future__ import annotations

import numpy as np
import pytest

from hbexu import HbexuInputError, build_model
from hbexu.assembly.formulation import (FORMULATIONS, HEAVY_VEHICLE_MASS_KG, JOINT_CONSTRAINTS, PENALTY_JOINTS,
                                        formulation_for, formulation_named)
from hbexu.assembly.state import NodeStates
from hbexu.scenarios.pedestrian_van import ImpactConfig
from hbexu.simulation import EXPLICIT_SOLVERS, SOLVERS, SolverSettings, run

#: 28 km/h braking hard enough to stop within a short run
SPEED_M_S = 28.0 / 3.6
DECELERATION_M_S2 = 70.0
TIME_STEP_S = 1e-4


@pytest.mark.parametrize("solver, name", [("generalized_alpha", "constraints"), ("rk44", "penalty"),
                                          ("velocity_verlet", "penalty")])
def test_each_solver_runs_the_formulation_that_serves_it(solver, name):
    formulation = formulation_for(solver)
    assert formulation.name == name and solver in formulation.solvers
    assert formulation_for(solver, name) is formulation is formulation_named(name)
    assert formulation.constraint_joints == (solver not in EXPLICIT_SOLVERS)


def test_every_solver_is_served_by_exactly_one_formulation():
    for solver in SOLVERS:
        assert [f.name for f in FORMULATIONS if solver in f.solvers] == [formulation_for(solver).name]


@pytest.mark.parametrize("solver, name, allowed", [("generalized_alpha", "penalty", "'constraints'"),
                                                   ("rk44", "constraints", "'penalty'"),
                                                   ("velocity_verlet", JOINT_CONSTRAINTS, "'penalty'")])
def test_an_invalid_pairing_names_both_and_what_is_allowed(solver, name, allowed):
    with pytest.raises(HbexuInputError) as error:
        formulation_for(solver, name)
    message = str(error.value)
    asked = formulation_named(name)
    assert f"formulation {asked.name!r}" in message and f"solver {solver!r}" in message
    assert str(list(asked.solvers)) in message and f"takes formulation {allowed}" in message


def test_unknown_formulations_and_solvers_are_rejected():
    with pytest.raises(HbexuInputError, match=r"formulation must be one of \['constraints', 'penalty'\], got 'lagrange'"):
        formulation_for("rk44", "lagrange")
    with pytest.raises(HbexuInputError, match="solver must be one of .*got 'euler'"):
        formulation_for("euler")


def test_settling_refuses_a_formulation_its_solver_does_not_serve():
    from hbexu.scenarios.settling import settle

    with pytest.raises(HbexuInputError, match="formulation 'constraints' does not serve solver 'velocity_verlet'"):
        settle(1.79, 77.0, "standing", "constraints", "velocity_verlet", 1e-4, 0.6, 0.3, 0.1)


def test_the_scenario_takes_its_formulation_from_the_solver():
    assert ImpactConfig().formulation is PENALTY_JOINTS
    assert ImpactConfig().replace(solver={"solver": "rk44"}).formulation is PENALTY_JOINTS
    assert ImpactConfig().replace(solver={"solver": "generalized_alpha"}).formulation is JOINT_CONSTRAINTS


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_build_model_takes_the_formulation_or_its_name(subject, formulation):
    import exudyn as exu

    by_object = build_model(exu.SystemContainer().AddSystem(), subject, formulation=formulation)
    by_name = build_model(exu.SystemContainer().AddSystem(), subject, formulation=formulation.name)
    assert by_object.formulation is by_name.formulation is formulation
    assert list(by_object.joints) == list(by_name.joints) == list(subject.joints)
    assert (by_object.limits == by_object.joints) == (not formulation.constraint_joints)


def test_penalty_joints_need_the_limit_law(subject, mbs):
    with pytest.raises(HbexuInputError, match="formulation 'penalty' carries the joint limits"):
        build_model(mbs, subject, formulation=PENALTY_JOINTS, limit_mode="off")


def _vehicle_alone(solver, end_time_s):
    """Run the imposed vehicle motion of the solver's formulation, alone; returns the motion, the sampled time
    (s), x position (m) and x velocity (m/s) of the vehicle, its y-z position (m), and for a vehicle whose
    balance gives it, its work on the body (J) at the end (else None)."""
    import exudyn as exu
    from exudyn.itemInterface import MarkerBodyRigid, ObjectGround, SensorBody

    mbs = exu.SystemContainer().AddSystem()
    ground = mbs.AddObject(ObjectGround(name="ground"))
    ground_marker = mbs.AddMarker(MarkerBodyRigid(name="ground_marker", bodyNumber=ground, localPosition=[0, 0, 0]))
    motion = formulation_for(solver).add_vehicle_motion(mbs, ground_marker, -1.0, SPEED_M_S, DECELERATION_M_S2)
    sensors = [mbs.AddSensor(SensorBody(name=f"vehicle_{kind}", bodyNumber=motion.body, storeInternal=True,
                                        outputVariableType=getattr(exu.OutputVariableType, kind)))
               for kind in ("Position", "Velocity")]
    mbs.Assemble()
    work = motion.work_on_body(NodeStates(mbs, [motion.node]))
    run(mbs, SolverSettings(end_time_s=end_time_s, time_step_s=TIME_STEP_S, sample_rate_hz=1.0 / TIME_STEP_S,
                            solver=solver))
    position, velocity = (mbs.GetSensorStoredData(sensor) for sensor in sensors)
    return motion, position[:, 0], position[:, 1], velocity[:, 1], position[:, 2:], work() if work else None


@pytest.mark.parametrize("solver", SOLVERS)
def test_the_imposed_vehicle_motion_stops_at_zero_speed_and_stays_at_rest(solver):
    """x(t) = x0 + v0 t - a t^2 / 2 until v0 / a, then at rest at x0 + v0^2 / (2 a): exact on the translational
    joint; for the heavy braked body within what switching the brake off inside one step leaves (a speed
    below a h, h the time step)."""
    motion, time_s, x_m, v_m_s, lateral_m, _ = _vehicle_alone(solver, 0.25)
    stop = SPEED_M_S / DECELERATION_M_S2
    assert motion.stop_time_s == pytest.approx(stop) and time_s[-1] > 2 * stop
    assert np.all(lateral_m == 0.0)
    rest = -1.0 + SPEED_M_S**2 / (2 * DECELERATION_M_S2)
    np.testing.assert_allclose(motion.position_at_m(time_s[-1]), rest, rtol=0, atol=1e-15)
    braking, after = time_s < stop - TIME_STEP_S, time_s > stop + 5 * TIME_STEP_S
    if motion.balance_gives_force:  # explicit: a heavy body, braked by a load until the stop
        slip = DECELERATION_M_S2 * TIME_STEP_S
        np.testing.assert_allclose(v_m_s[braking], motion.speed_at_m_s(time_s[braking]), rtol=0, atol=1e-9)
        np.testing.assert_allclose(x_m[braking], motion.position_at_m(time_s[braking]), rtol=0, atol=1e-9)
        assert np.max(np.abs(v_m_s[after])) < slip
        np.testing.assert_allclose(v_m_s[after], v_m_s[-1], rtol=0, atol=1e-12)  # no load: it stays as it stopped
        assert abs(x_m[-1] - rest) < slip * (time_s[-1] - stop) + slip * TIME_STEP_S
    else:  # implicit: the displacement imposed along the translational joint
        np.testing.assert_allclose(x_m, motion.position_at_m(time_s), rtol=0, atol=1e-12)
        # generalized-alpha's velocity rings about the exact one after the start and the stop, decaying
        np.testing.assert_allclose(v_m_s[braking], motion.speed_at_m_s(time_s[braking]), rtol=0, atol=1e-4)
        assert np.max(np.abs(v_m_s[after])) < 1e-3 and np.max(np.abs(v_m_s[time_s > stop + 0.01])) < 1e-6
        assert np.max(np.abs(v_m_s[-10:])) < 1e-10
        assert x_m[-1] == pytest.approx(rest, abs=1e-12)
    # and it does not drive backwards: it never gets behind its rest position by more than the explicit slip
    assert np.min(x_m[after]) > rest - DECELERATION_M_S2 * TIME_STEP_S * time_s[-1]


@pytest.mark.parametrize("solver", EXPLICIT_SOLVERS)
def test_the_heavy_vehicle_does_no_work_alone_through_its_stop(solver):
    """With nothing to push, the heavy vehicle's work on the body stays zero while it brakes and after it has
    stopped (the brake off: the travel under braking ends at the stop), to the energy the brake's switching
    inside one step leaves, M a^2 h^2 per step, against its initial kinetic energy of 3e8 J."""
    motion, time_s, _, v_m_s, _, work_J = _vehicle_alone(solver, 0.25)
    kinetic_J = 0.5 * HEAVY_VEHICLE_MASS_KG * SPEED_M_S**2
    step_J = HEAVY_VEHICLE_MASS_KG * (DECELERATION_M_S2 * TIME_STEP_S)**2
    assert motion.mass_kg == HEAVY_VEHICLE_MASS_KG and kinetic_J > 3e8
    assert abs(work_J) < step_J
    # counted as braked all the way (the drift after the stop included), it would be off by far more
    drift_J = HEAVY_VEHICLE_MASS_KG * DECELERATION_M_S2 * abs(v_m_s[-1]) * (time_s[-1] - motion.stop_time_s)
    assert drift_J > 10 * step_J


def test_a_guided_vehicle_leaves_the_force_and_work_to_its_contacts():
    motion, *_, work_J = _vehicle_alone("generalized_alpha", 0.01)
    assert not motion.balance_gives_force and work_J is None
    assert motion.contact_force_N(np.zeros(1), np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3))) is None


@pytest.mark.parametrize("solver", ["velocity_verlet", "generalized_alpha"])
def test_the_van_brakes_to_rest_during_an_impact_and_stays_there(solver):
    """10 km/h braking at 10 m/s^2: the van stops at 0.28 s, inside a 0.5 s run, having travelled v0^2 / (2 a);
    it stays at rest with the pedestrian against it, and the body's energy balance holds through the stop."""
    from hbexu.scenarios.impact import simulate_pedestrian_van
    from hbexu.scenarios.pedestrian_van import KMH_TO_M_S

    config = ImpactConfig().replace(vehicle={"speed_kmh": 10.0, "deceleration_m_s2": 10.0},
                                    solver={"solver": solver, "end_time_s": 0.5})
    result = simulate_pedestrian_van(config)
    assert result.error is None
    v0, a = config.vehicle.speed_kmh * KMH_TO_M_S, config.vehicle.deceleration_m_s2
    time_s = result.channels["vehicle_speed"].time_s + result.metrics["time_zero"]["simulation_time_s"]
    speed, position = result.channels["vehicle_speed"].values, result.channels["vehicle_position_x"].values
    stop, slip = v0 / a, a * config.solver.time_step_s
    assert time_s[0] == pytest.approx(0.0, abs=1e-12) and time_s[-1] > stop + 0.2
    assert np.max(np.abs(speed[time_s > stop + 0.002])) < slip
    assert abs(position[-1] - position[0] - v0**2 / (2 * a)) < slip * (time_s[-1] - stop)
    assert result.metrics["energy_excess_max_J"] < result.metrics["energy_tolerance_J"]


def _mass_matrix(mbs, solver, coordinates=None):
    """The system mass matrix as ``solver``'s main solver computes it at the initial state, or with the ODE2
    ``coordinates`` set."""
    import exudyn as exu

    from hbexu.simulation import exudyn_settings, exudyn_solver_type

    settings = SolverSettings(solver=solver)
    simulation = exudyn_settings(settings)
    simulation.timeIntegration.solverType = exudyn_solver_type(settings)
    main = exu.MainSolverExplicit() if settings.explicit else exu.MainSolverImplicitSecondOrder()
    main.InitializeSolver(mbs, simulation)
    try:
        if coordinates is not None:
            mbs.systemData.SetODE2Coordinates(coordinates, exu.ConfigurationType.Current)
        main.ComputeMassMatrix(mbs)
        return np.array(main.GetSystemMassMatrix())
    finally:
        main.FinalizeSolver(mbs, simulation)


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_a_formulation_says_its_mass_matrix_is_constant_only_when_no_pose_changes_it(subject, formulation):
    """The solver may compute and invert the mass matrix once (Exudyn's reuseConstantMassMatrix) only when it is
    the same in every pose: rotation-vector Lie-group nodes at the CG (diag(m I, J), J in the body frame), not
    Euler-parameter nodes (G^T J G, which turns with the body)."""
    import exudyn as exu

    mbs = exu.SystemContainer().AddSystem()
    build_model(mbs, subject, formulation=formulation, limit_mode="symbolic")
    mbs.Assemble()
    solver = formulation.solvers[0]
    standing = _mass_matrix(mbs, solver)
    turned = np.array(mbs.systemData.GetODE2Coordinates())
    per_node = 6 if formulation.node_type == "rotation_vector" else 7
    rng = np.random.default_rng(3)
    for start in range(0, len(turned), per_node):  # every segment turned by up to 1 rad about a random axis
        turned[start + 3:start + per_node] += rng.uniform(-0.6, 0.6, per_node - 3)
    assert np.abs(standing).max() > 0 and standing.shape == (len(turned), len(turned))
    assert np.array_equal(_mass_matrix(mbs, solver, turned), standing) == formulation.constant_mass_matrix


def test_a_run_that_computes_the_mass_matrix_once_is_the_run_that_computes_it_at_every_step(subject):
    """The tumbling body (limits, joints and gravity on, thrown with a spin about no principal axis): the same
    motion to the last bit whether the explicit solver computes and inverts the mass matrix once or at every step."""
    import exudyn as exu

    finals = []
    for once in (False, True):
        mbs = exu.SystemContainer().AddSystem()
        build_model(mbs, subject, formulation=PENALTY_JOINTS, initial_velocity_m_s=(1.0, 0.0, 2.0),
                    initial_angular_velocity_rad_s=(4.0, -7.0, 3.0))
        mbs.Assemble()
        run(mbs, SolverSettings(end_time_s=0.05, time_step_s=TIME_STEP_S, solver="velocity_verlet"),
            constant_mass_matrix=once)
        finals.append((np.array(mbs.systemData.GetODE2Coordinates()), np.array(mbs.systemData.GetODE2Coordinates_t())))
    assert np.abs(finals[0][1]).max() > 1.0  # it moved
    for computed, reused in zip(*finals):
        assert np.array_equal(computed, reused)
