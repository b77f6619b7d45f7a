"""The whole event to rest (``--to-rest``): the body ends at rest on the road, the bookkeeping of momentum and
energy holds through the ground impact, the throw distance rises with the impact speed, and the trajectory
class follows the front's height (forward projection for the van, wrap for the car)."""

from __future__ import annotations

import numpy as np
import pytest

from hbexu.scenarios.impact import simulate_pedestrian_van
from hbexu.scenarios.pedestrian_van import scenario_config
from hbexu.scenarios.to_rest import RestSettings, RestWatch, body_cg_m, trajectory_class
from hbexu.subject import make_subject
from hbexu.vehicles.catalog import load_vehicle, vehicle_names


def to_rest(vehicle: str, speed_kmh: float = 28.0):
    config = scenario_config("pedestrian-vehicle", {"vehicle": {"name": vehicle, "speed_kmh": speed_kmh},
                                                    "event": {"to_rest": True}, "solver": {"end_time_s": 5.0}})
    result = simulate_pedestrian_van(config)
    assert result.error is None, result.error
    return result


@pytest.fixture(scope="module")
def van():
    return to_rest("flat_front_van")


@pytest.fixture(scope="module")
def car():
    return to_rest("family_car")


@pytest.mark.parametrize("name", ["van", "car"])
def test_the_body_ends_at_rest_on_the_road_after_its_head_strikes_the_ground(name, request):
    result = request.getfixturevalue(name)
    m = result.metrics
    assert m["at_rest"] and 0.5 < m["rest_time_s"] < 5.0
    # the run stops at rest: its last samples are those of a body lying still on the road
    pelvis = result.poses["pelvis_position_m"]
    assert pelvis[-1, 2] < 0.3 and np.linalg.norm(np.diff(pelvis[-20:], axis=0), axis=1).max() < 1e-3 * 0.1 * 2
    # the vehicle has stopped and stays stopped (no reversing under the braking load)
    assert abs(result.channels["vehicle_speed"].values[-1]) < 0.01
    assert result.channels["vehicle_speed"].values.min() > -0.01
    # the ground impact comes after the vehicle impact, at a speed of a fall from about head height or more
    assert m["ground_impact_time_s"] > m["head_impact_time_s"] > 0
    assert m["ground_impact_head_speed_m_s"] > np.sqrt(2 * 9.81 * 0.5)
    assert m["ground_impact_hic15"] > 0 and m["ground_impact_head_acceleration_peak_cfc1000_g"] > 0
    # the vehicle-impact criteria are of the vehicle phase: their peak comes before the ground impact
    assert m["head_acceleration_peak_cfc1000_time_s"] < m["ground_impact_time_s"]


@pytest.mark.parametrize("name", ["van", "car"])
def test_momentum_and_energy_bookkeeping_through_the_ground_impact(name, request):
    """After the body leaves the vehicle, only the road acts horizontally on it: the change of its horizontal
    momentum equals the road's horizontal impulse. The body never holds more energy than it was given."""
    result = request.getfixturevalue(name)
    config = result.config
    subject = make_subject(config.pedestrian.stature_m, config.pedestrian.mass_kg)
    masses = {n: s.mass_kg for n, s in subject.segments.items()}
    mass = sum(masses.values())
    poses = result.poses
    time_s = poses["time_s"]
    cg = body_cg_m(poses, masses)
    vehicle = np.linalg.norm(result.channels["body_contact_force_global"].values, axis=1)
    channel_time = result.channels["body_contact_force_global"].time_s
    last_vehicle = channel_time[np.flatnonzero(vehicle > 10.0)[-1]]
    start = np.searchsorted(time_s, last_vehicle + 0.05)
    velocity = np.gradient(cg[:, :2], time_s, axis=0)
    change = mass * (velocity[-1] - velocity[start])
    road = result.channels["road_contact_force_global"]
    window = (road.time_s >= time_s[start]) & (road.time_s <= time_s[-1])
    impulse = np.trapezoid(road.values[window, :2], road.time_s[window], axis=0)
    assert np.linalg.norm(change - impulse) < 0.05 * np.linalg.norm(change) + 2.0
    assert result.metrics["energy_excess_max_J"] < 1.0
    # at rest the body's CG is still (its translational energy below that of the rest speed); a limb may still
    # be settling (an arm falling off the trunk): a joule or two at most
    cg_speed = np.linalg.norm(np.gradient(cg[-20:], time_s[-20:], axis=0), axis=1).max()
    assert 0.5 * mass * cg_speed**2 < 0.5 * mass * 0.1**2
    kinetic = result.channels["body_kinetic_energy"].values
    assert kinetic[-1] < 2.0


def test_throw_distance_rises_with_impact_speed(car):
    slower, faster = to_rest("family_car", 20.0), to_rest("family_car", 40.0)
    throws = [r.metrics["throw_distance_m"] for r in (slower, car, faster)]
    assert throws[0] < throws[1] < throws[2]
    # a thrown body travels about v^2 / (2 mu g) on the road after it lands, plus its flight: at least that
    # order, and not beyond what the impact speed allows (the body never leaves faster than the vehicle)
    for result, speed in zip((slower, car, faster), (20.0, 28.0, 40.0)):
        v = speed / 3.6
        assert 0.2 * v**2 / (2 * 0.6 * 9.81) < result.metrics["throw_distance_m"] < 2.0 * v**2 / (2 * 0.3 * 9.81)


def test_the_trajectory_follows_the_height_of_the_front(van, car):
    assert van.metrics["trajectory_class"] == "forward projection"
    assert car.metrics["trajectory_class"] == "wrap"


def test_trajectory_classes_from_geometry_and_rest_position():
    car = load_vehicle("family_car")
    ahead = np.array([10.0, 0.0, 0.1])
    assert trajectory_class(car, 1.0, ahead, 5.0) == "wrap"  # leading edge 0.75 m below a 1.0 m CG
    assert trajectory_class(car, 0.6, ahead, 5.0) == "forward projection"  # a child's CG below it
    assert trajectory_class(car, 1.0, np.array([2.0, 0.3, 0.1]), 5.0) == "roof vault"
    assert trajectory_class(car, 1.0, np.array([2.0, 1.5, 0.1]), 5.0) == "fender vault"
    heights = {name: load_vehicle(name).leading_edge_height_m() for name in vehicle_names()}
    assert heights["flat_front_van"] == pytest.approx(1.95)  # a van's front is steep up to its roof
    assert heights["roadster"] < heights["family_car"] < heights["mpv"] < heights["suv"] < heights["flat_front_van"]


def test_the_vehicle_phase_ends_after_the_vehicle_contact_and_before_the_ground_impact():
    """The vehicle-impact criteria see the channels while the body touches the vehicle (and 5 ms more), never
    the head's ground impact, and never a head spike in flight between the two."""
    from hbexu.analysis import Channel
    from hbexu.scenarios.to_rest import vehicle_phase

    time_s = np.arange(0.0, 1.5, 1e-4)
    contact = np.zeros((len(time_s), 3))
    contact[(time_s > 0.0) & (time_s < 0.2), 0] = 800.0  # the body on the vehicle until 0.2 s
    head = np.where(np.abs(time_s - 0.6) < 1e-3, 400.0, 50.0)  # a spike in flight at 0.6 s
    channels = {"body_contact_force_global": Channel("body_contact_force_global", "N", time_s, contact),
                "head": Channel("head", "g", time_s, head)}
    assert vehicle_phase(channels, 1.0)["head"].time_s[-1] == pytest.approx(0.2049, abs=1e-9)
    assert vehicle_phase(channels, 1.0)["head"].values.max() == 50.0
    assert vehicle_phase(channels, 0.1)["head"].time_s[-1] == pytest.approx(0.095, abs=1e-9)  # ground first
    assert vehicle_phase(channels, None)["head"].time_s[-1] == pytest.approx(0.2049, abs=1e-9)
    channels["body_contact_force_global"] = Channel("body_contact_force_global", "N", time_s, 0.0 * contact)
    assert len(vehicle_phase(channels, None)["head"].time_s) == len(time_s)  # never touched: the whole run


def test_rest_needs_the_hold_time_below_the_speed_and_not_too_early():
    settings = RestSettings(speed_m_s=0.1, body_speed_m_s=0.1, hold_s=0.1, min_after_contact_s=0.5,
                            default_end_time_s=5.0, ground_force_N=10.0, window_before_s=0.005,
                            window_after_contact_s=0.005)
    watch = RestWatch(0.03, settings)
    assert not watch(0.2, 0.0, 0.0)  # before the body can have been thrown
    times = np.arange(0.6, 0.8, 0.001)
    results = [watch(t, 0.05 if t < 0.64 or t > 0.65 else 0.2, 1.0) for t in times]  # a jolt at 0.64-0.65 s
    stopped = times[results.index(True)]
    assert stopped == pytest.approx(0.651 + 0.1, abs=1.5e-3) and watch.rest_time_s == pytest.approx(0.651, abs=1.5e-3)
    # the segments measure waits for the fastest segment (here never slow enough), the body measure did not
    limbs = RestWatch(0.03, settings, measure="segments")
    assert not any(limbs(t, 0.0, 1.0) for t in times) and limbs.rest_time_s is None
    with pytest.raises(ValueError, match="rest measure must be one of"):
        RestWatch(0.03, settings, measure="limbs")


def test_the_rest_time_is_that_of_the_body_not_of_its_last_limb(van):
    """After the ground impact the body tumbles and slides; a micrometre to the side at the start changes which
    limb falls where at the end. The van at 28 km/h: the time its last segment settled moved by 0.27 s (3.19 ->
    2.92 s, README); the whole-body CG's rest, the end of its slide, and the throw hardly move. The segments
    measure waits for the last limb as well: here 0.6 s later, the body's CG by then a centimetre further."""
    config = van.config
    moved = simulate_pedestrian_van(config.replace(vehicle={"lateral_offset_m": 1e-6}))
    limbs = simulate_pedestrian_van(config.replace(event={"rest_measure": "segments"}))
    assert moved.error is None and limbs.error is None
    rest, throw = van.metrics["rest_time_s"], van.metrics["throw_distance_m"]
    assert van.metrics["rest_measure"] == "body" and limbs.metrics["rest_measure"] == "segments"
    assert abs(moved.metrics["rest_time_s"] - rest) < 0.03
    assert abs(moved.metrics["throw_distance_m"] - throw) < 0.01
    assert limbs.metrics["rest_time_s"] >= rest and limbs.metrics["rest_fastest_segment_speed_m_s"] < 0.1
    # the body's rest position is where its slide ended: a limb settling afterwards moves the CG by centimetres
    assert abs(limbs.metrics["throw_distance_m"] - throw) < 0.05


@pytest.mark.parametrize("name", ["van", "car"])
def test_no_contact_sphere_centre_enters_the_vehicle(name, request):
    """Exudyn's sphere-triangle contact pushes from the nearest point: a centre that crossed a surface would be
    pulled in and the limb carried inside (the bottoming stop of contact_regions.toml prevents it). At every
    pose sample, no sphere centre lies inside the vehicle's side outline within its width."""
    from matplotlib.path import Path as OutlinePath

    from hbexu.contact.spheres import contact_spheres

    result = request.getfixturevalue(name)
    geometry = result.config.vehicle.geometry()
    outline = geometry.outline_m()
    body = OutlinePath(np.vstack([outline, [[outline[-1, 0], outline[0, 1]]]]))  # closed behind, above the road
    subject = make_subject(result.config.pedestrian.stature_m, result.config.pedestrian.mass_kg)
    poses, vehicle = result.poses, result.poses["vehicle_position_m"]
    for segment, spheres in contact_spheres(subject).items():
        for sphere in spheres:
            centre = poses[f"{segment}_position_m"] + poses[f"{segment}_rotation"] @ sphere.centre_m - vehicle
            inside = body.contains_points(centre[:, [0, 2]]) & (np.abs(centre[:, 1]) < 0.5 * geometry.width_m)
            assert not inside.any(), f"{segment} sphere centre inside the {name} at t = {poses['time_s'][inside][0]} s"


@pytest.mark.parametrize("name", ["van", "car"])
def test_no_segment_passes_through_another_on_the_ground(name, request):
    """Tumbling on the road brings any limb against any part of the body (head onto a leg, neck onto the
    shoulder, chest onto the hip): no two segments overlap without a self-contact pair pushing them apart, and
    the deepest self-contact stays within its soft-tissue curve."""
    m = request.getfixturevalue(name).metrics
    assert m["self_overlap_without_contact_max_m"] == 0.0
    assert 0.0 < m["self_contact_penetration_max_m"] <= m["self_contact_penetration_max_curve_end_m"]
    assert m["self_contact_penetration_max_m"] < 0.07, m["self_contact_penetration_max_pair"]


def test_the_command_line_runs_to_rest_and_the_report_shows_the_event(tmp_path, capsys):
    from hbexu.cli import main
    from hbexu.report.data import load_report_data
    from hbexu.report.sections import event_section
    import json

    out = tmp_path / "mpv"
    assert main(["simulate", "pedestrian-vehicle", "--vehicle", "mpv", "--to-rest", "--quiet", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    results = json.loads((out / "results.json").read_text())
    assert results["scenario"] == "pedestrian-vehicle" and results["configuration"]["event"]["to_rest"]
    assert results["configuration"]["solver"]["end_time_s"] == 5.0  # --to-rest's longest run
    assert f"{results['trajectory_class']}: thrown {results['throw_distance_m']:.2f} m" in printed
    data = load_report_data(out)
    assert data.vehicle_description == "a generic mpv (mpv)"
    from hbexu.report.figures import event_figure

    figure = event_figure(data)
    assert figure.name == "event" and figure.image.startswith(b"\x89PNG")
    section = event_section(data, {"event": figure})
    shown = {value.key: value.value for value in section.values()}
    for key in ("throw_distance_m", "rest_time_s", "ground_impact_hic15", "vehicle_leading_edge_height_m",
                "rest_fastest_segment_speed_m_s"):
        assert shown[key] == results[key]
    assert results["rest_measure"] == "body" and "whole-body CG" in results["rest_criterion"]
    assert f"({results['rest_criterion']}; fastest segment then" in printed


def test_the_convergence_check_of_a_run_to_rest_covers_the_whole_event(van):
    """``--convergence`` on a run to rest also reruns the ground impact, the throw and the rest at half the step
    and reports each change (the vehicle phase's head peak converges; what follows need not, and the user sees
    by how much)."""
    from hbexu.scenarios.impact import EVENT_CONVERGENCE_KEYS, convergence_check

    check = convergence_check(van.config, van)
    assert abs(check["peak_change_relative"]) < 0.02
    assert set(check["event"]) == set(EVENT_CONVERGENCE_KEYS) == set(check["event_change_relative"])
    for key, (at_h, at_half) in check["event"].items():
        assert at_h == van.metrics[key]
        assert check["event_change_relative"][key] == pytest.approx(at_half / at_h - 1.0)
    assert check["event"]["ground_impact_time_s"][1] > 0.3  # the half-step run reached the ground too


def test_a_rest_measure_without_a_run_to_rest_is_an_error_naming_both(tmp_path, capsys):
    from hbexu.cli import main

    out = tmp_path / "suv"
    assert main(["simulate", "pedestrian-vehicle", "--vehicle", "suv", "--rest-measure", "segments", "--out",
                 str(out)]) == 2
    assert "rest_measure = 'segments' needs to_rest = true" in capsys.readouterr().err
    assert not out.exists()  # nothing half-written
