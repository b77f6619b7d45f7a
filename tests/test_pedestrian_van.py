"""The pedestrian-van validation case: the body at rest, the imposed van motion, balance laws, contacts,
the physical checks, convergence, every pedestrian size, and the validation numbers."""

from __future__ import annotations

import json

import numpy as np
import pytest

from broken_model import energy_pumping_joints
from hbexu import HbexuInputError, make_subject
from hbexu.results import read_channels_dataframe, read_results
from hbexu.scenarios.impact import output_channels, reference_values, result_document, simulate_pedestrian_van
from hbexu.scenarios.pedestrian_van import KMH_TO_M_S, ImpactConfig
from hbexu.units import STANDARD_GRAVITY_M_S2

G = STANDARD_GRAVITY_M_S2


@pytest.fixture(scope="module")
def default_run():
    """A fresh run of the validation case with the shipped configuration."""
    return simulate_pedestrian_van(ImpactConfig())


def _masses(config):
    subject = make_subject(config.pedestrian.stature_m, config.pedestrian.mass_kg)
    return {name: s.mass_kg for name, s in subject.segments.items()}


def test_the_body_stands_at_rest_on_the_road_when_the_van_arrives(default_run):
    """Settled, held until first contact: the road carries the weight (2 %), nothing moves (1 mm/s)."""
    metrics = default_run.metrics
    assert default_run.error is None
    assert abs(metrics["first_contact_road_force_ratio_to_weight"] - 1.0) < 0.02
    assert metrics["first_contact_max_segment_speed_m_s"] < 1e-3
    assert 0.0 < metrics["settling_time_s"] < 3.0
    time_s = default_run.channels["road_contact_force_global"].time_s
    before = (time_s > time_s[0] + 0.002) & (time_s < metrics["hold_release_time_s"] - 1e-3)
    weight = sum(_masses(default_run.config).values()) * G
    np.testing.assert_allclose(default_run.channels["road_contact_force_global"].values[before, 2], weight, rtol=0.02)
    assert np.all(np.linalg.norm(default_run.channels["body_contact_force_global"].values[before], axis=1) < 1.0)


def test_van_follows_the_imposed_motion(default_run):
    config = default_run.config
    time_s = default_run.channels["vehicle_position_x"].time_s + default_run.metrics["time_zero"]["simulation_time_s"]
    v0, a = config.vehicle.speed_kmh * KMH_TO_M_S, config.vehicle.deceleration_m_s2
    position = default_run.channels["vehicle_position_x"].values
    np.testing.assert_allclose(position - position[0], v0 * (time_s - time_s[0]) - 0.5 * a * (time_s**2 - time_s[0]**2),
                               atol=1e-4)
    np.testing.assert_allclose(default_run.channels["vehicle_speed"].values, v0 - a * time_s, atol=1e-4)


def test_implicit_van_on_its_translational_joint_follows_the_imposed_motion_exactly():
    config = ImpactConfig().replace(solver={"solver": "generalized_alpha", "end_time_s": 0.02})
    result = simulate_pedestrian_van(config)
    assert result.error is None
    time_s = result.channels["vehicle_position_x"].time_s - result.channels["vehicle_position_x"].time_s[0]
    v0, a = config.vehicle.speed_kmh * KMH_TO_M_S, config.vehicle.deceleration_m_s2
    displacement = result.channels["vehicle_position_x"].values - result.channels["vehicle_position_x"].values[0]
    np.testing.assert_allclose(displacement, v0 * (time_s - time_s[0]) - 0.5 * a * (time_s**2 - time_s[0]**2), atol=1e-9)


def test_first_contact_comes_when_the_van_has_closed_the_gap(default_run):
    """Time zero is first vehicle contact: on the simulation clock when the van has closed the gap; every time axis
    runs from it, with a sample exactly at T0 and one at the start of the simulation."""
    config = default_run.config
    v0, a, gap = config.vehicle.speed_kmh * KMH_TO_M_S, config.vehicle.deceleration_m_s2, config.vehicle.initial_gap_m
    arrival = (v0 - np.sqrt(v0**2 - 2 * a * gap)) / a
    zero = default_run.metrics["time_zero"]
    assert zero["simulation_time_s"] == pytest.approx(arrival, abs=1.5e-3)
    assert "first vehicle contact" in zero["definition"] and zero["threshold_N"] == 50.0
    assert default_run.metrics["first_vehicle_contact_time_s"] == 0.0
    assert default_run.metrics["hold_release_time_s"] + zero["simulation_time_s"] == pytest.approx(arrival, abs=1e-4)
    for channel in default_run.channels.values():
        assert channel.time_s[0] == -zero["simulation_time_s"] and 0.0 in channel.time_s
    force = np.linalg.norm(default_run.channels["body_contact_force_global"].values, axis=1)
    at = int(np.flatnonzero(default_run.channels["body_contact_force_global"].time_s == 0.0)[0])
    assert force[at] >= 50.0 and np.all(force[:at] < 50.0)
    poses = default_run.poses["time_s"]
    assert poses[0] == -zero["simulation_time_s"] and 0.0 in poses
    assert poses[-1] == pytest.approx(config.solver.end_time_s - zero["simulation_time_s"], abs=1e-12)


def test_pedestrian_momentum_balances_the_contact_impulses(default_run):
    """From the release on, m (x_cg(t) - x_cg(t0)) = double integral of (vehicle + road force + m g), the
    body starting at rest: the vehicle force from the van's own balance, the road's from its pairs."""
    from scipy.integrate import cumulative_trapezoid

    masses = _masses(default_run.config)
    total = sum(masses.values())
    poses = default_run.poses
    cg = sum(mass * poses[f"{name}_position_m"] for name, mass in masses.items()) / total
    channels = default_run.channels
    start = default_run.metrics["hold_release_time_s"]
    time_s = channels["body_contact_force_global"].time_s
    after = time_s >= start
    load = channels["body_contact_force_global"].values + channels["road_contact_force_global"].values + total * np.array([0, 0, -G])
    velocity = cumulative_trapezoid(load[after], time_s[after], axis=0, initial=0.0) / total
    displacement = cumulative_trapezoid(velocity, time_s[after], axis=0, initial=0.0)
    pose_after = poses["time_s"] >= time_s[after][0]
    predicted = np.column_stack([np.interp(poses["time_s"][pose_after], time_s[after], displacement[:, i]) for i in range(3)])
    measured = cg[pose_after] - cg[pose_after][0]
    scale = np.abs(measured).max()
    assert scale > 0.5  # the body was thrown
    np.testing.assert_allclose(measured, predicted - predicted[0], atol=0.02 * scale)


def test_the_head_pair_forces_equal_the_heads_balance(default_run):
    """The head's contact force from Newton-Euler (m a = contacts + neck + m g, the neck force from its joint)
    equals the head-vehicle pair forces sampled with the switching, wherever only the vehicle touches it
    (within 10 % of the force or 5 % of its peak: velocity Verlet evaluates the damping part of the acceleration
    at the half step, the pair's force output at the full step; that part is largest where the head is fast, at
    the start and the end of the strike, where the force itself is small)."""
    channels = default_run.channels
    sampled = np.linalg.norm(channels["head_vehicle_contact_force_global"].values, axis=1)
    balance = np.linalg.norm(channels["head_contact_force_global"].values, axis=1)
    time_s = channels["head_contact_force_global"].time_s
    grid = _switching_grid(default_run, time_s)
    loaded = grid & (sampled > 1000.0)
    assert loaded.sum() >= 2
    np.testing.assert_allclose(sampled[loaded], balance[loaded], rtol=0.1, atol=0.05 * balance.max())


def _switching_grid(run, time_s):
    """Whether each time (from T0) is one at which the pair switching sampled the pair forces (every 1 ms of the
    simulation clock)."""
    milliseconds = ((time_s + run.metrics["time_zero"]["simulation_time_s"]) * 1e3) % 1.0
    return np.isclose(milliseconds, 0.0, atol=1e-6) | np.isclose(milliseconds, 1.0, atol=1e-6)


J211 = np.diag([1.0, -1.0, -1.0])  # hbexu segment frame (x forward, y left, z up) -> SAE J211 (y right, z down)


def _at_poses(run, name):
    """A channel's samples at the pose times (poses are a subset of the channel samples)."""
    channel = run.channels[name]
    index = np.searchsorted(channel.time_s, run.poses["time_s"])
    np.testing.assert_array_equal(channel.time_s[index], run.poses["time_s"])
    return channel.values[index]


def test_the_j211_head_channels_are_the_global_ones_in_the_turned_heads_frame(default_run):
    """The body is turned 90 deg to the van. The head's J211 channels (from Exudyn's body-fixed sensors) equal the
    global ones (from its global sensors) in the head frame of the stored poses, turned to x forward, y right,
    z down; an accelerometer at the head reads -1 g along z while the body stands, and the head's x axis points
    where the body faces (global +y for the left side struck)."""
    rotation = default_run.poses["head_rotation"]
    for local, global_ in (("head_acceleration_j211", "head_acceleration_global"),
                           ("head_angular_velocity_j211", "head_angular_velocity_global")):
        expected = np.einsum("ij,nkj,nk->ni", J211, rotation, _at_poses(default_run, global_))
        np.testing.assert_allclose(_at_poses(default_run, local), expected, atol=1e-9 * np.abs(expected).max())
    gravity = np.einsum("ij,nkj,k->ni", J211, rotation, [0.0, 0.0, -G])
    accelerometer = _at_poses(default_run, "head_accelerometer_j211")
    np.testing.assert_allclose(accelerometer, _at_poses(default_run, "head_acceleration_j211") - gravity, atol=1e-9)
    assert accelerometer[0] == pytest.approx([0.0, 0.0, -G], abs=0.05)
    np.testing.assert_allclose(rotation[0] @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=0.05)
    peak = np.linalg.norm(default_run.channels["head_acceleration_j211"].values, axis=1).max()
    assert peak == pytest.approx(np.linalg.norm(default_run.channels["head_acceleration_global"].values, axis=1).max())


def test_the_upper_neck_load_balances_the_heads_motion(default_run):
    """Newton-Euler on the head, independently of how the load is read from the joint connector: from time zero
    until 2 ms before the head strikes, nothing but the neck and gravity act on the head, so the upper-neck force
    (what the neck exerts on the head, head J211 frame) turned to global is m a - m g, and the moment about the
    head CG, I alpha + w x I w, is the neck moment plus the neck force's moment about the CG. (During the strike,
    m a - m g - neck force is the head-van pair force: test_the_head_pair_forces_equal_the_heads_balance.)"""
    run = default_run
    head = make_subject(run.config.pedestrian.stature_m, run.config.pedestrian.mass_kg).segments["head"]
    joint = make_subject(run.config.pedestrian.stature_m, run.config.pedestrian.mass_kg).joints["head_neck"]
    rotation = run.poses["head_rotation"]
    time_s = run.poses["time_s"]
    force = np.einsum("nij,jk,nk->ni", rotation, J211, _at_poses(run, "upper_neck_force_j211"))
    moment_local = _at_poses(run, "upper_neck_moment_j211") @ J211
    inertial = head.mass_kg * (_at_poses(run, "head_acceleration_global") - [0.0, 0.0, -G])
    free = (time_s > 0.005) & (time_s < run.metrics["head_first_contact_time_s"] - 0.002)
    assert free.sum() > 40
    scale = np.abs(inertial[free]).max()
    assert scale > 300.0
    np.testing.assert_allclose(force[free], inertial[free], atol=0.02 * scale)
    omega_local = run.channels["head_angular_velocity_j211"].values @ J211
    alpha_local = np.gradient(omega_local, run.channels["head_angular_velocity_j211"].time_s, axis=0)
    index = np.searchsorted(run.channels["head_angular_velocity_j211"].time_s, time_s)
    inertia = head.inertia_kg_m2
    euler = np.einsum("ij,nj->ni", inertia, alpha_local[index]) + np.cross(omega_local[index],
                                                                           np.einsum("ij,nj->ni", inertia, omega_local[index]))
    force_local = np.einsum("nji,nj->ni", rotation, force)
    about_cg = moment_local + np.cross(joint.child_position_m, force_local)
    np.testing.assert_allclose(about_cg[free], euler[free], atol=0.05 * np.abs(euler[free]).max())


def test_the_criteria_are_computed_from_the_channels(default_run):
    """Every criterion is there with its sources; Nij from the CFC 600 upper-neck loads with the intercepts scaled
    to this subject; BrIC from the head angular velocity; the knees' bending moments are the peaks of |Mx|."""
    from hbexu.analysis import cfc_filter
    from hbexu.analysis.bric import bric
    from hbexu.analysis.nij import nij, nij_intercepts

    metrics, channels = default_run.metrics, default_run.channels
    criteria = metrics["injury_criteria"]
    for name in ("hic", "nij", "bric", "knee", "lumbar", "wad"):
        assert all(key in metrics for key in criteria[name]["values"]), name
    subject = make_subject(default_run.config.pedestrian.stature_m, default_run.config.pedestrian.mass_kg)
    assert criteria["nij"]["length_ratio"] == subject.length_factor
    fz = cfc_filter(channels["upper_neck_force_j211"], 600).component(2)
    my = cfc_filter(channels["upper_neck_moment_j211"], 600).component(1)
    expected = nij(fz.with_values(fz.values, unit="N"), my.with_values(my.values, unit="N m"),
                   nij_intercepts(length_ratio=subject.length_factor))
    assert metrics["nij_max"] == expected.maximum and 0.0 < expected.maximum < 5.0
    assert metrics["bric"] == bric(cfc_filter(channels["head_angular_velocity_j211"], 60)).value
    bending = np.abs(cfc_filter(channels["left_knee_moment_j211"], 600).values[:, 0]).max()
    assert metrics["left_knee_bending_moment_peak_Nm"] == bending > 100.0  # the struck knee is bent by the bumper
    assert 0.0 <= metrics["hic15_ais3plus_risk"] <= metrics["hic15_ais2plus_risk"] <= 1.0
    assert metrics["hic36_ais4plus_risk_prasad_mertz"] <= metrics["hic36_ais3plus_risk_prasad_mertz"]


def test_contacts_follow_the_body_curves_and_absorb_energy(default_run):
    """The van does work on the body; the body keeps less than that (contacts, stops and friction absorb it),
    and never more (the energy check)."""
    metrics = default_run.metrics
    assert metrics["energy_vehicle_work_J"] > 1000.0
    assert metrics["energy_excess_max_J"] <= metrics["energy_tolerance_J"]
    assert metrics["energy_dissipated_and_stored_end_J"] > 0.2 * metrics["energy_vehicle_work_J"]


def test_the_body_is_carried_at_about_the_vans_speed(default_run):
    """A flat-front vehicle projects the pedestrian forward at about its impact speed (nearly plastic
    exchange); the earlier linear contacts threw it at 1.25 times."""
    ratio = default_run.metrics["projection_speed_ratio_to_impact_speed"]
    assert 0.95 < ratio < 1.15


def test_segments_do_not_pass_through_each_other(default_run):
    """The deepest overlap of two spheres of segments that share no joint, over the whole run: soft tissue
    compressed on its curves (within their data), not a pass-through (without self-contact it was 105-130 mm);
    pairs the self-contact table leaves out never come close."""
    metrics = default_run.metrics
    depth = metrics["self_contact_penetration_max_m"]
    assert depth < 0.06, metrics["self_contact_penetration_max_pair"]
    assert depth <= metrics["self_contact_penetration_max_curve_end_m"]
    assert 500.0 < metrics["self_contact_penetration_max_force_N"] < 5000.0
    assert metrics["self_overlap_without_contact_max_m"] < 0.01


def test_pooled_pair_objects_give_the_run_of_one_object_per_pair(default_run, monkeypatch):
    """The pairs share pools of Exudyn objects (:mod:`hbexu.contact.pairs`), a pool object handed on only out
    of contact and moved between segments: the run is the one with an object for every pair (to rounding: a
    moved object adds its force to its segments in another order, about 1e-12 of a channel's peak), on a
    sixth of the objects, and no pool ran short."""
    import hbexu.contact.pairs

    config = default_run.config.replace(solver={"end_time_s": 0.1})  # through the primary impact and the head strike
    pooled = simulate_pedestrian_van(config)
    monkeypatch.setattr(hbexu.contact.pairs, "POOL_MINIMUM", 10**6)
    one_each = simulate_pedestrian_van(config)
    assert one_each.metrics["contact_pair_objects"] == one_each.metrics["contact_pairs"]
    assert pooled.metrics["contact_pair_objects"] < one_each.metrics["contact_pairs"] / 6
    assert pooled.metrics["contact_pair_object_moves"] > 0 == one_each.metrics["contact_pair_object_moves"]
    assert pooled.metrics["contact_pool_shortfalls"] == 0 == default_run.metrics["contact_pool_shortfalls"]
    assert pooled.metrics["contact_switchings"] == one_each.metrics["contact_switchings"]
    for name in ("head_acceleration_global", "head_position_relative_to_vehicle", "body_contact_force_global",
                 "road_contact_force_global"):
        values = one_each.channels[name].values
        np.testing.assert_allclose(pooled.channels[name].values, values, rtol=0, atol=1e-9 * np.abs(values).max())


def test_halving_the_time_step_changes_peak_and_time_by_less_than_2_percent(default_run):
    finer = simulate_pedestrian_van(default_run.config.replace(solver={"time_step_s": 5e-5}))
    for key in ("head_acceleration_peak_cfc1000_g", "head_acceleration_peak_cfc1000_time_s"):
        assert finer.metrics[key] == pytest.approx(default_run.metrics[key], rel=0.02), key


def test_rk44_agrees_with_velocity_verlet(default_run):
    """Also at the first sample, the start of the simulation: RK44 has no accelerations of its own there, hbexu
    gives it the initial state's (M^-1 f)."""
    other = simulate_pedestrian_van(default_run.config.replace(solver={"solver": "rk44"}))
    for key in ("head_acceleration_peak_cfc1000_g", "head_acceleration_peak_cfc1000_time_s", "nij_max", "bric"):
        assert other.metrics[key] == pytest.approx(default_run.metrics[key], rel=0.02), key
    first, reference = (run.channels["head_acceleration_global"].values[0] for run in (other, default_run))
    assert np.linalg.norm(first) > 0.0
    np.testing.assert_allclose(first, reference, atol=1e-3)
    assert other.metrics["time_zero"]["simulation_time_s"] == default_run.metrics["time_zero"]["simulation_time_s"]


def test_struck_side_right_is_the_mirror_image(default_run):
    mirrored = simulate_pedestrian_van(default_run.config.replace(pedestrian={"struck_side": "right"}))
    assert mirrored.metrics["head_acceleration_peak_cfc1000_g"] == pytest.approx(
        default_run.metrics["head_acceleration_peak_cfc1000_g"], rel=0.02)
    head, head_mirrored = (r.channels["head_position_relative_to_vehicle"].values for r in (default_run, mirrored))
    np.testing.assert_allclose(head_mirrored * [1, -1, 1], head, atol=0.01)


@pytest.mark.parametrize("stature, mass, stance, side", [
    (1.52, 50.0, "standing", "left"),             # about a 5th-percentile female
    (1.52, 50.0, "walking_mid_stance", "right"),
    (1.90, 100.0, "walking_mid_stance", "left"),  # about a 95th-percentile male
    (1.95, 110.0, "standing", "right"),
])
def test_every_pedestrian_size_completes_and_converges(stature, mass, stance, side):
    config = ImpactConfig().replace(pedestrian={"stature_m": stature, "mass_kg": mass, "stance": stance,
                                                "struck_side": side})
    run = simulate_pedestrian_van(config)
    assert run.error is None
    assert run.metrics["first_contact_max_segment_speed_m_s"] < 1e-3
    assert abs(run.metrics["first_contact_road_force_ratio_to_weight"] - 1.0) < 0.02
    finer = simulate_pedestrian_van(config.replace(solver={"time_step_s": 5e-5}))
    assert finer.metrics["head_acceleration_peak_cfc1000_g"] == pytest.approx(
        run.metrics["head_acceleration_peak_cfc1000_g"], rel=0.02)


def test_the_strike_region_is_measured_and_follows_the_stature():
    """Where the head strikes comes from the contact geometry: a short pedestrian's head reaches the glass,
    the average male's the stiff zone near the frame, a tall one's the roof header; the reported height lies
    in the reported region of the van profile."""
    profile = ImpactConfig().vehicle.geometry()
    heights = list(profile.profile_m[:, 1]) + [np.inf]
    regions = {}
    for stature, mass in ((1.52, 50.0), (1.79, 77.0), (1.95, 110.0)):
        run = simulate_pedestrian_van(ImpactConfig().replace(pedestrian={"stature_m": stature, "mass_kg": mass},
                                                             solver={"end_time_s": 0.13}))
        metrics = run.metrics
        index = list(profile.point_regions).index(metrics["head_strike_region"])
        assert heights[index] - 1e-6 <= metrics["head_strike_height_m"] <= heights[index + 1] + 1e-6
        assert metrics["head_strike_wrap_around_distance_m"] > metrics["head_strike_height_m"]
        regions[stature] = (metrics["head_strike_region"], metrics["head_strike_height_m"])
    assert regions[1.52][1] < regions[1.79][1] < regions[1.95][1]
    assert [regions[s][0] for s in (1.52, 1.79, 1.95)] == ["windscreen", "windscreen_frame", "roof_header"]


def test_the_energy_guard_fires_on_a_broken_model_and_keeps_what_was_computed():
    config = ImpactConfig()
    with energy_pumping_joints(config):
        broken = simulate_pedestrian_van(config)
    assert broken.error is not None and "physically broken run" in broken.error and "gained" in broken.error
    assert 0.03 < broken.channels["head_acceleration_global"].time_s[-1] < 0.3
    assert np.all(np.isfinite(broken.channels["head_acceleration_global"].values))


def test_reproduces_the_experiment_time_and_reports_the_peak_against_it(default_run):
    """The gap is calibrated so that the peak comes at the experiment's time (on its clock, whose origin the gap
    puts at the start of the simulation, experiment_time_origin_s from T0); the peak itself is a prediction (the
    head's curve is data), reported against the experiment, not tuned to it."""
    experiment = reference_values()["experiment"]
    metrics = default_run.metrics
    origin = metrics["experiment_time_origin_s"]
    assert origin == -metrics["time_zero"]["simulation_time_s"]
    on_clock = metrics["head_acceleration_peak_cfc1000_time_s"] - origin
    assert metrics["head_acceleration_peak_cfc1000_time_on_experiment_clock_s"] == on_clock
    assert abs(on_clock - experiment["peak_time_s"]) < 0.002
    assert metrics["peak_cfc1000_time_error_vs_experiment_s"] == on_clock - experiment["peak_time_s"]
    assert metrics["reference_experiment_peak_time_from_t0_s"] == experiment["peak_time_s"] + origin
    assert metrics["peak_cfc1000_error_vs_experiment_relative"] == pytest.approx(
        metrics["head_acceleration_peak_cfc1000_g"] / experiment["peak_value"] - 1)


def test_results_are_written_with_configuration_versions_and_channels(default_run, tmp_path):
    from hbexu.results import write_results

    document = result_document(default_run)
    out = write_results(tmp_path / "run", document, output_channels(default_run), default_run.poses)
    stored, channels = read_results(out)
    for key in ("head_acceleration_peak_g", "head_acceleration_peak_time_s", "head_acceleration_peak_cfc1000_g",
                "reference_experiment_peak_g", "peak_cfc1000_error_vs_experiment_relative", "wall_time_s", "steps",
                "hic15", "hic15_t1_s", "hic15_t2_s", "hic36", "head_3ms_clip_g", "head_impact_time_s",
                "head_impact_speed_m_s"):
        assert key in stored, key
    assert stored["configuration"] == default_run.config.as_dict()
    assert set(stored["versions"]) >= {"hbexu", "exudyn", "numpy", "python"}
    assert ImpactConfig.from_mapping(stored["configuration"]) == default_run.config
    np.testing.assert_array_equal(channels["head_acceleration_global"].values, default_run.channels["head_acceleration_global"].values)
    assert channels["head_acceleration_cfc1000_resultant_g"].unit == "g"
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary files left
    header = (out / "channels.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time_s [s from T0]" and "head_acceleration_j211_x [m/s^2]" in header
    assert stored["channels"]["head_acceleration_j211"]["frame"].startswith("head SAE J211 frame")
    assert "kinematic" in stored["channels"]["head_acceleration_j211"]["description"]
    assert "accelerometer" in stored["channels"]["head_accelerometer_j211"]["description"]
    assert set(stored["channels"]) == set(channels), "every written channel has its metadata"
    with np.load(out / "channels.npz", allow_pickle=False) as arrays:
        assert float(arrays["time_zero_simulation_time_s"]) == stored["time_zero"]["simulation_time_s"]
        assert "first vehicle contact" in str(arrays["time_zero_definition"])
    frame = read_channels_dataframe(out)
    assert frame.index.name == "time_s [s from T0]" and frame.index[0] == channels["vehicle_speed"].time_s[0]
    assert list(frame.columns) == header[1:]
    np.testing.assert_array_equal(frame["upper_neck_force_j211_z [N]"].to_numpy(),
                                  channels["upper_neck_force_j211"].values[:, 2])
    assert frame.loc[0.0, "vehicle_speed [m/s]"] == channels["vehicle_speed"].values[channels["vehicle_speed"].time_s == 0.0][0]
    assert frame.attrs["units"]["upper_neck_moment_j211"] == "N m"
    assert frame.attrs["time_zero"] == stored["time_zero"]
    with np.load(out / "poses.npz", allow_pickle=False) as poses:
        assert poses["head_rotation"].shape[1:] == (3, 3)


@pytest.mark.parametrize("data, message", [
    ({"vehicle": {"speed": 28}}, "unknown key(s) ['vehicle.speed']"),
    ({"vehicle": {"speed_kmh": 500.0}}, "speed_kmh must be in [1, 80] km/h, got 500.0"),
    ({"vehicle": {"speed_kmh": "fast"}}, "vehicle.speed_kmh must be a float, got 'fast'"),
    ({"pedestrian": {"struck_side": "front"}}, "struck_side must be one of ['left', 'right'], got 'front'"),
    ({"solver": {"time_step_s": 1.0}}, "time_step_s must be in"),
    ({"solver": {"solver": "euler"}}, "solver must be one of"),
    ({"solver": {"time_step_s": 2e-4}}, "time_step_s must be at most 0.000125 s"),
    ({"contact": {"restitution_body_vehicle": 0.0}}, "restitution_body_vehicle must be in [0.01, 1]"),
    ({"truck": {}}, "unknown section(s) ['truck']"),
])
def test_configuration_errors_name_the_value(data, message):
    with pytest.raises(HbexuInputError) as error:
        ImpactConfig.from_mapping(data)
    assert message in str(error.value)


def test_configuration_from_toml():
    config = ImpactConfig.from_toml('[vehicle]\nspeed_kmh = 36\n[pedestrian]\nstance = "walking_mid_stance"\n')
    assert config.vehicle.speed_kmh == 36.0 and config.pedestrian.stance == "walking_mid_stance"
    with pytest.raises(HbexuInputError, match="not valid TOML"):
        ImpactConfig.from_toml("[van\nspeed_kmh = 1")


def test_a_broken_run_reports_when_and_keeps_what_was_computed(tmp_path):
    from hbexu.cli import main

    out = tmp_path / "failed"
    with energy_pumping_joints(ImpactConfig()):
        code = main(["simulate", "pedestrian-van", "--quiet", "--out", str(out)])
    assert code == 3
    stored, channels = read_results(out, allow_failed=True)
    assert stored["status"] == "failed"
    assert "physically broken" in stored["error"] and "at t =" in stored["error"]
    assert 0 < channels["head_acceleration_global"].time_s[-1] < 0.3
    assert np.all(np.isfinite(channels["head_acceleration_global"].values))


def test_command_line_run_writes_results(tmp_path, capsys):
    from hbexu.cli import main

    out = tmp_path / "run"
    assert main(["simulate", "pedestrian-van", "--end-time", "0.1", "--quiet", "--out", str(out)]) == 0
    stored = json.loads((out / "results.json").read_text())
    assert stored["configuration"]["solver"]["end_time_s"] == 0.1
    assert "head CG acceleration peak" in capsys.readouterr().out
