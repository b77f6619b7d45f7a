"""Running the pedestrian-van case: channels, injury-relevant metrics and the comparison with the paper."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

from hbexu.analysis import STANDARD_GRAVITY_M_PER_S2, Channel, cfc_filter, clip_3ms, hic15, hic36, peak
from hbexu.analysis.j211 import accelerometer_j211, local_to_j211, to_j211
from hbexu.assembly.joint_loads import joint_load_on_child
from hbexu.assembly.state import rigid_node_poses
from hbexu.contact.spheres import contact_spheres
from hbexu.data import data_text
from hbexu.errors import SolverFailure
from hbexu.rotation_stacks import products, rotate, vectors
from hbexu.scenarios.outputs import ACCELEROMETERS, LOAD_CELLS, channel_metadata
from hbexu.scenarios.pedestrian_van import (ImpactConfig, ImpactSystem, build_pedestrian_van, calibration_record,
                                            calibration_table)
from hbexu.scenarios.time_zero import CONTACT_THRESHOLD_N, TimeZero, find_time_zero, from_time_zero, pose_indices
from hbexu.scenarios.validation_case import references_apply
from hbexu.simulation import RunInfo, release_system, run

G_M_S2 = STANDARD_GRAVITY_M_PER_S2


def reference_values() -> dict[str, Any]:
    """The paper's validation numbers (``validation_pedestrian_van.toml``)."""
    return tomllib.loads(data_text("validation_pedestrian_van.toml"))


@dataclass(frozen=True)
class ImpactResult:
    """Outcome of one pedestrian-van run.

    Attributes
    ----------
    config : ImpactConfig
    channels : Mapping[str, Channel]
        Every recorded channel on one time axis, s from time zero (first vehicle contact,
        :mod:`hbexu.scenarios.time_zero`); the name says the frame (:mod:`hbexu.scenarios.outputs`).
    poses : Mapping[str, ndarray]
        ``time_s`` (from time zero) and per segment ``<segment>_position_m`` (N, 3) and ``<segment>_rotation``
        (N, 3, 3) at 1 kHz, with the first and last channel sample.
    metrics : dict
        Peak values, criteria and errors against the references (JSON-ready).
    info : RunInfo or None
        Wall time and steps (None when the solver failed before the end).
    error : str or None
        What stopped the solver, when it failed; the channels then hold what was computed until then.
    """

    config: ImpactConfig
    channels: Mapping[str, Channel] = field(repr=False)
    poses: Mapping[str, np.ndarray] = field(repr=False)
    metrics: dict[str, Any]
    info: RunInfo | None
    error: str | None = None


def _resampled(time_s: np.ndarray, sample_time_s: list[float], values: list[np.ndarray]) -> np.ndarray:
    """Samples (n, k) interpolated onto ``time_s`` (zeros when there are none)."""
    array = np.array(values, dtype=float).reshape(len(sample_time_s), -1)
    if not len(sample_time_s):
        return np.zeros((len(time_s), array.shape[1] or 3))
    return np.column_stack([np.interp(time_s, sample_time_s, array[:, i]) for i in range(array.shape[1])])


def collect_channels(mbs: Any, system: ImpactSystem) -> tuple[dict[str, Channel], dict[str, np.ndarray], TimeZero]:
    """Channels, poses and time zero of a solved (or stopped) pedestrian-van run, from the stored sensor data.

    The channels (each with its unit, SI) run up to the last sample at which every sensor is finite (a
    diverged run is cut there), their times from time zero. The poses are the ``poses.npz`` arrays: times
    from time zero at the pose interval, each segment's CG position (m) and rotation matrix (segment to
    global), the van position (m), and the subject's stature (m) and mass (kg). Time zero is first vehicle
    contact, or the start when the van never touches the body (:func:`hbexu.scenarios.time_zero.find_time_zero`).
    Used by :func:`simulate_pedestrian_van` and the impact benchmark, so that both post-process a run alike.
    """
    sensors = system.sensors
    subject = system.model.subject

    def data(name: str) -> np.ndarray:
        return mbs.GetSensorStoredData(sensors[name])

    # every sensor has a row at the start (the initial state) and one per sample; a diverged run is cut before
    # its first non-finite sample
    acceleration = data("head_acceleration")
    finite = np.all(np.isfinite(acceleration), axis=1)
    for name in sensors:
        stored = data(name)[:len(acceleration)]
        finite[:len(stored)] &= np.all(np.isfinite(stored), axis=1)
    count = int(np.argmin(finite)) if not finite.all() else len(acceleration)
    time_s = acceleration[:count, 0]

    def values(name: str) -> np.ndarray:
        return data(name)[:count, 1:]

    channels: dict[str, Channel] = {}
    axis = [time_s]  # the first channel's checked copy, which the others then share

    def add(name: str, unit: str, samples: np.ndarray) -> None:
        channels[name] = Channel(name, unit, axis[0], samples)
        axis[0] = channels[name].time_s

    positions, rotations = {}, {}
    for name, node in system.model.nodes.items():
        reference = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), dtype=float)
        positions[name], rotations[name] = rigid_node_poses(values(f"{name}_coordinates") + reference)
    gravity = np.asarray(system.model.gravity_m_s2)
    van_position, van_velocity = values("vehicle_position"), values("vehicle_velocity")
    add("vehicle_position_x", "m", van_position[:, 0])
    add("vehicle_speed", "m/s", van_velocity[:, 0])
    for segment in ACCELEROMETERS:
        global_acceleration = values(f"{segment}_acceleration")
        add(f"{segment}_acceleration_global", "m/s^2", global_acceleration)
        local = rotate(rotations[segment], global_acceleration, transpose=True)
        add(f"{segment}_acceleration_j211", "m/s^2", local_to_j211(local))
        add(f"{segment}_accelerometer_j211", "m/s^2", accelerometer_j211(global_acceleration, gravity, rotations[segment]))
        add(f"{segment}_position_relative_to_vehicle", "m", positions[segment] - van_position)
    head_omega = values("head_angular_velocity_local")
    add("head_angular_velocity_global", "rad/s", rotate(rotations["head"], head_omega))
    add("head_angular_velocity_j211", "rad/s", local_to_j211(head_omega))
    head_velocity = np.gradient(channels["head_position_relative_to_vehicle"].values, time_s, axis=0) if count > 1 \
        else np.zeros((count, 3))
    add("head_velocity_relative_to_vehicle", "m/s", head_velocity)

    # joint angles: the rotation vector of each child relative to its parent (the penalty loads need them too)
    angles = {name: vectors(products(rotations[joint.parent], rotations[joint.child], transpose_a=True))
              for name, joint in subject.joints.items()}
    on_child = {}
    for cell in LOAD_CELLS:
        joint = subject.joints[cell.joint]
        force, moment = joint_load_on_child(system.joint_loads[cell.joint],
                                            lambda sensor: mbs.GetSensorStoredData(sensor)[:count, 1:],
                                            rotations[joint.parent], rotations[joint.child],
                                            positions[joint.parent], positions[joint.child], angles[cell.joint])
        on_child[cell.joint] = force
        below_on_above = 1.0 if cell.parent_is_below else -1.0
        add(f"{cell.name}_force_j211", "N", below_on_above * to_j211(force, rotations[cell.segment]))
        add(f"{cell.name}_moment_j211", "N m", below_on_above * to_j211(moment, rotations[cell.segment]))

    recorder = system.recorder
    # the head's balance gives all its contact forces at the channel rate: m a = contacts + neck + m g
    head_mass = subject.segments["head"].mass_kg
    head_contacts = head_mass * (channels["head_acceleration_global"].values - gravity) - on_child["head_neck"]
    head_vehicle = _resampled(time_s, recorder.time_s, recorder.head_vehicle_force_N)
    if system.vehicle_motion.balance_gives_force:
        # the heavy van's own balance gives the contact force on it at the channel rate
        on_van = system.vehicle_motion.contact_force_N(time_s, van_position, van_velocity, values("vehicle_acceleration"))
        body_vehicle = -on_van - head_vehicle
    else:
        body_vehicle = _resampled(time_s, recorder.time_s, recorder.body_vehicle_force_N)
    add("head_contact_force_global", "N", head_contacts)
    add("head_vehicle_contact_force_global", "N", head_vehicle)
    add("body_contact_force_global", "N", head_vehicle + body_vehicle)
    add("road_contact_force_global", "N", _resampled(time_s, recorder.time_s, recorder.road_force_N))
    add("head_road_contact_force_global", "N", _resampled(time_s, recorder.time_s, recorder.head_road_force_N))
    for key in ("kinetic_energy_J", "potential_energy_J"):
        add("body_" + key[:-2], "J", _resampled(time_s, recorder.time_s, getattr(recorder, key))[:, 0])

    head_sphere = contact_spheres(subject)["head"][0].centre_m
    add("head_sphere_relative_to_vehicle", "m", channels["head_position_relative_to_vehicle"].values +
        rotate(rotations["head"], head_sphere))
    for name in subject.joints:
        add(f"{name}_angle", "rad", angles[name])

    zero = find_time_zero(time_s, channels["body_contact_force_global"].values)
    interval = system.config.solver.steps_per_sample * system.config.solver.time_step_s
    kept = pose_indices(count, zero, interval)
    poses = {"time_s": time_s[kept] - zero.simulation_time_s}
    for name in system.model.bodies:
        poses[f"{name}_position_m"] = positions[name][kept]
        poses[f"{name}_rotation"] = rotations[name][kept]
    poses["vehicle_position_m"] = van_position[kept]
    poses["vehicle"] = np.array(system.config.vehicle.name)
    # the renderer rebuilds the subject from these
    poses["stature_m"] = np.array(system.config.pedestrian.stature_m)
    poses["mass_kg"] = np.array(system.config.pedestrian.mass_kg)
    return from_time_zero(channels, zero), poses, zero


def _first_time(time_s: np.ndarray, mask: np.ndarray) -> float | None:
    index = np.flatnonzero(mask)
    return float(time_s[index[0]]) if len(index) else None


def head_acceleration_g(channels: Mapping[str, Channel], frame: str = "global") -> tuple[Channel, Channel]:
    """The head CG acceleration in g (``frame``: ``"global"`` or ``"j211"`` components): raw, and CFC 1000 (each
    component filtered)."""
    acceleration = channels[f"head_acceleration_{frame}"]
    raw = acceleration.with_values(acceleration.values / G_M_S2, name=f"head_acceleration_{frame}_g", unit="g")
    filtered = cfc_filter(raw, 1000)
    return raw, filtered.with_values(filtered.values, name=f"head_acceleration_{frame}_cfc1000_g")


#: how results.json states the experiment's time origin
EXPERIMENT_TIME_ORIGIN_NOTE = (
    "The experiment's time origin is not stated; the fitted initial gap assumes it lies at the start of the "
    "simulation, experiment_time_origin_s from time zero (T0). The validation compares the peak time on the "
    "experiment's clock, t - experiment_time_origin_s for a time t from T0; every other time is from T0.")


def impact_metrics(config: ImpactConfig, channels: Mapping[str, Channel], zero: TimeZero) -> dict[str, Any]:
    """Peaks (raw and CFC 1000), criteria, head impact and where it strikes, the unit-plausibility
    estimate, and the errors against the experiment and the paper's simulation; ``channels`` run from time
    zero ``zero``."""
    from hbexu.scenarios.checks import strike_point
    from hbexu.scenarios.injury import injury_metrics

    time_s = channels["head_acceleration_global"].time_s
    raw_g, filtered_g = head_acceleration_g(channels)
    raw_peak, filtered_peak = peak(raw_g.resultant()), peak(filtered_g.resultant())
    resultant = filtered_g.resultant()
    h15, h36 = hic15(resultant), hic36(resultant)
    clip_cumulative, clip_continuous = clip_3ms(resultant, "cumulative"), clip_3ms(resultant, "continuous")

    # which contact the head has is sampled with the pair switching (1 kHz); its force, from the head's
    # balance, at the channel rate: head impact is the first channel sample above the threshold in the
    # millisecond in which the head's vehicle pairs carry load
    head_force = np.linalg.norm(channels["head_contact_force_global"].values, axis=1)
    vehicle_force = np.linalg.norm(channels["body_contact_force_global"].values, axis=1)
    first_contact_s = _first_time(time_s, vehicle_force >= CONTACT_THRESHOLD_N)
    head_vehicle = np.linalg.norm(channels["head_vehicle_contact_force_global"].values, axis=1) >= CONTACT_THRESHOLD_N
    head_contact_s = None
    if head_vehicle.any():
        onset = int(np.flatnonzero(head_vehicle)[0])
        window = (time_s > time_s[onset] - 1.5e-3) & (time_s <= time_s[onset]) & (head_force >= CONTACT_THRESHOLD_N)
        head_contact_s = _first_time(time_s, window) or float(time_s[onset])
    head_speed = None
    if head_contact_s is not None:
        index = int(np.searchsorted(time_s, head_contact_s))
        head_speed = float(np.linalg.norm(channels["head_velocity_relative_to_vehicle"].values[max(index - 1, 0)]))
    after = time_s >= (head_contact_s if head_contact_s is not None else np.inf)
    peak_index = int(np.argmax(np.where(after, head_force, -1.0))) if after.any() else None
    peak_force = float(head_force[peak_index]) if peak_index is not None else 0.0
    strike = strike_point(config, channels["head_sphere_relative_to_vehicle"].values[peak_index]) \
        if peak_index is not None else None

    references = reference_values()
    experiment, seed = references["experiment"], references["seed_simulation"]
    # the references' times are on the experiment's clock, whose origin the fitted gap puts at the simulation start
    origin_s = 0.0 - zero.simulation_time_s
    metrics: dict[str, Any] = {
        "time_zero": zero.document(time_s),
        "head_acceleration_peak_g": raw_peak.value,
        "head_acceleration_peak_time_s": raw_peak.time_s,
        "head_acceleration_peak_cfc1000_g": filtered_peak.value,
        "head_acceleration_peak_cfc1000_time_s": filtered_peak.time_s,
        "validation_uses": "CFC 1000 resultant head-CG acceleration, as test data are read (SAE J211-1)",
        "experiment_time_origin_s": origin_s,
        "experiment_time_origin_note": EXPERIMENT_TIME_ORIGIN_NOTE,
        "head_acceleration_peak_cfc1000_time_on_experiment_clock_s": filtered_peak.time_s - origin_s,
        "reference_experiment_peak_g": experiment["peak_value"],
        "reference_experiment_peak_time_s": experiment["peak_time_s"],
        "reference_experiment_peak_time_from_t0_s": experiment["peak_time_s"] + origin_s,
        "reference_seed_simulation_peak_g": seed["peak_value"],
        "reference_seed_simulation_peak_time_s": seed["peak_time_s"],
        "reference_seed_simulation_peak_time_from_t0_s": seed["peak_time_s"] + origin_s,
        "hic15": h15.value, "hic15_t1_s": h15.t1_s, "hic15_t2_s": h15.t2_s,
        "hic36": h36.value, "hic36_t1_s": h36.t1_s, "hic36_t2_s": h36.t2_s,
        "head_3ms_clip_g": clip_cumulative.level,
        "head_3ms_clip_method": "cumulative (FMVSS 208 wording)",
        "head_3ms_clip_continuous_g": clip_continuous.level,
        "first_vehicle_contact_time_s": first_contact_s,
        "head_impact_time_s": (head_contact_s - first_contact_s) if None not in (head_contact_s, first_contact_s) else None,
        "head_first_contact_time_s": head_contact_s,
        "head_impact_speed_m_s": head_speed,
        "head_contact_force_peak_N": peak_force,
        "head_contact_force_peak_time_s": float(time_s[peak_index]) if peak_index is not None else None,
        "unit_plausibility_deformation_estimate_m": (head_speed**2 / (filtered_peak.value * G_M_S2))
        if head_speed else None,
    }
    if strike is not None:
        metrics.update(strike.metrics(peak_force))
    for label, value, when in (("experiment", experiment["peak_value"], experiment["peak_time_s"]),
                               ("seed_simulation", seed["peak_value"], seed["peak_time_s"])):
        metrics[f"peak_cfc1000_error_vs_{label}_relative"] = filtered_peak.value / value - 1.0
        metrics[f"peak_cfc1000_time_error_vs_{label}_s"] = (filtered_peak.time_s - origin_s) - when
        metrics[f"peak_raw_error_vs_{label}_relative"] = raw_peak.value / value - 1.0
        metrics[f"peak_raw_time_error_vs_{label}_s"] = (raw_peak.time_s - origin_s) - when
    metrics.update(injury_metrics(config, channels, metrics))
    return metrics


def solve(mbs: Any, system: ImpactSystem, config: ImpactConfig,
          simulation_settings: Any | None = None) -> tuple[RunInfo | None, str | None]:
    """Solve a built pedestrian-van system with its recorder (pair switching, release, guards); the run's
    info and, when it failed or the online guards stopped it, why."""
    info, error = None, None
    try:
        info = run(mbs, config.solver, simulation_settings, between=system.recorder,
                   period_s=system.recorder.period_s, events_s=[system.release_time_s],
                   step_divisor=system.recorder.step_divisor, done=system.recorder.at_rest,
                   constant_mass_matrix=config.formulation.constant_mass_matrix)
    except SolverFailure as failure:
        error = str(failure)
    if system.recorder.diverged:
        error = f"diverged: {system.recorder.diverged} (time step {config.solver.time_step_s:g} s)"
    if system.recorder.broken:
        error = f"physically broken run: {system.recorder.broken}"
    return info, error


def simulate_pedestrian_van(config: ImpactConfig, progress: Callable[[str], None] | None = None) -> ImpactResult:
    """Build and run one pedestrian-van impact. A solver failure does not raise: the result carries the
    error, the time reached and the channels computed until then; so does a run that the physical checks
    (:mod:`hbexu.scenarios.checks`) find broken."""
    import exudyn as exu

    from hbexu.scenarios.checks import physical_checks

    mbs = exu.SystemContainer().AddSystem()
    system = build_pedestrian_van(mbs, config, progress)
    info, error = solve(mbs, system, config)
    channels, poses, zero = collect_channels(mbs, system)
    checks, broken = physical_checks(system, channels, poses, zero.simulation_time_s)
    if error is None and broken:
        error = f"physically broken run: {broken}"
    release_system(mbs)  # the post-step recorder and symbolic functions refer back to mbs: free it now
    time_s = channels["head_acceleration_global"].time_s
    if error is not None:
        metrics = {"time_zero": zero.document(time_s), "time_reached_s": float(time_s[-1]) if time_s.size else 0.0}
    elif config.event.to_rest:
        metrics = _event_metrics(system, channels, poses, zero)
    else:
        metrics = impact_metrics(config, channels, zero)
    metrics.update(checks)
    return ImpactResult(config, channels, poses, metrics, info, error)


def _event_metrics(system: ImpactSystem, channels: Mapping[str, Channel], poses: Mapping[str, np.ndarray],
                   zero: TimeZero) -> dict[str, Any]:
    """A run to rest: the vehicle-impact metrics up to shortly before the head's ground impact, then the
    event's (:func:`hbexu.scenarios.to_rest.event_metrics`) with the ground impact's head criteria."""
    from hbexu.scenarios.to_rest import event_metrics, ground_impact_time_s, vehicle_phase

    config = system.config
    ground = ground_impact_time_s(channels)
    metrics = impact_metrics(config, vehicle_phase(channels, ground), zero)
    watch = system.recorder.rest_watch
    rest_s = None if watch.rest_time_s is None else watch.rest_time_s - zero.simulation_time_s
    filtered = head_acceleration_g(channels)[1].resultant()
    masses = {name: segment.mass_kg for name, segment in system.model.subject.segments.items()}
    metrics.update(event_metrics(channels, filtered, poses, masses, config.vehicle.geometry(), rest_s, ground,
                                 watch.measure, system.recorder.max_segment_speed_m_s[-1]))
    return metrics


def result_document(result: ImpactResult, extra: Mapping[str, Any] | None = None,
                    scenario: str = "pedestrian-van") -> dict[str, Any]:
    """JSON-ready ``results.json`` content of a run of a pedestrian scenario (its name: ``scenario``)."""
    from hbexu.results import library_versions

    document: dict[str, Any] = {"scenario": scenario, "status": "failed" if result.error else "completed"}
    if result.error:
        document["error"] = result.error
    document.update(result.metrics)
    if result.info:
        document.update({"wall_time_s": result.info.wall_time_s, "steps": result.info.steps,
                         "steps_per_second": result.info.steps_per_second,
                         "real_time_factor": result.info.end_time_s / result.info.wall_time_s})
    document["calibrated_parameters"] = calibration_table()
    document["channels"] = channel_metadata(output_channels(result))
    document["calibration"] = calibration_record(result.config)
    if references_apply(result.config.as_dict()):
        document["experiment_comparison"] = (
            "fit residual: the calibrated parameters were fitted to the experiment's peak value and time"
            if document["calibration"]["as_calibrated"] else
            "the calibrated parameters were changed: neither a fit residual nor a prediction")
    document.update(extra or {})
    document["configuration"] = result.config.as_dict()
    document["versions"] = library_versions()
    return document


def output_channels(result: ImpactResult) -> dict[str, Channel]:
    """The channels written to disk: the recorded ones plus the head acceleration in g, raw and CFC 1000
    (filtered per component, then the resultant), in global and in head J211 components."""
    channels = dict(result.channels)
    if channels["head_acceleration_global"].time_s.size < 2:
        return channels
    in_g, filtered = head_acceleration_g(channels)
    channels["head_acceleration_global_g"] = in_g
    channels["head_acceleration_resultant_g"] = in_g.resultant()
    channels["head_acceleration_global_cfc1000_g"] = filtered
    channels["head_acceleration_cfc1000_resultant_g"] = filtered.resultant().with_values(
        filtered.resultant().values, name="head_acceleration_cfc1000_resultant_g")
    channels["head_acceleration_j211_cfc1000_g"] = head_acceleration_g(channels, "j211")[1]
    channels["head_contact_force_resultant"] = channels["head_contact_force_global"].resultant().with_values(
        np.linalg.norm(channels["head_contact_force_global"].values, axis=1), name="head_contact_force_resultant")
    return channels


def convergence_check(config: ImpactConfig, result: ImpactResult) -> dict[str, Any]:
    """Run again at half the time step; the relative changes of the CFC 1000 peak value and time."""
    finer = config.replace(solver={"time_step_s": config.solver.time_step_s / 2})
    half = simulate_pedestrian_van(finer)
    if half.error:
        return {"time_step_s": config.solver.time_step_s, "half_step_error": half.error}
    keys = ("head_acceleration_peak_cfc1000_g", "head_acceleration_peak_cfc1000_time_s")
    check = {
        "time_step_s": config.solver.time_step_s,
        "half_time_step_s": finer.solver.time_step_s,
        "peak_cfc1000_g": [result.metrics[keys[0]], half.metrics[keys[0]]],
        "peak_cfc1000_time_s": [result.metrics[keys[1]], half.metrics[keys[1]]],
        "peak_change_relative": half.metrics[keys[0]] / result.metrics[keys[0]] - 1.0,
        "peak_time_change_relative": half.metrics[keys[1]] / result.metrics[keys[1]] - 1.0,
        "converged_within_2_percent": bool(abs(half.metrics[keys[0]] / result.metrics[keys[0]] - 1.0) < 0.02
                                           and abs(half.metrics[keys[1]] / result.metrics[keys[1]] - 1.0) < 0.02),
    }
    if config.event.to_rest:
        # after the vehicle the body tumbles for a second or more: how far the ground impact and the rest are
        # converged is a result of its own (the head peak above is the vehicle phase's)
        check["event"] = {key: [result.metrics.get(key), half.metrics.get(key)] for key in EVENT_CONVERGENCE_KEYS}
        check["event_change_relative"] = {
            key: (b / a - 1.0 if isinstance(a, float) and isinstance(b, float) and a else None)
            for key, (a, b) in check["event"].items()}
    return check


#: the figures of a run to rest whose change at half the time step ``convergence_check`` reports, and what they
#: are called in the report and in ``simulate``'s output
EVENT_CONVERGENCE_KEYS = {"ground_impact_time_s": "head ground impact, time",
                          "ground_impact_head_acceleration_peak_cfc1000_g": "head ground impact, peak CFC 1000",
                          "ground_impact_hic15": "head ground impact, HIC15", "throw_distance_m": "throw distance",
                          "rest_time_s": "time to rest"}
