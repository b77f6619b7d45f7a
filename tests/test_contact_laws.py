"""Contact laws and pair contacts: the curves, their series combination, restitution, loading, friction."""

from __future__ import annotations

import numpy as np
import pytest

from hbexu import HbexuInputError
from hbexu.contact.body import loading_curves, road_law, segment_curve, self_contact_law
from hbexu.contact.laws import LoadingCurve, contact_law, fit_layers, in_series, linear_curve
from hbexu.contact.pairs import PairContacts, Sphere, TriangleSurface, restitution_factor
from hbexu.simulation import SolverSettings, run

PLATE = np.array([[[-2.0, -2.0, 0.0], [2.0, -2.0, 0.0], [0.0, 2.0, 0.0]]])


def test_every_region_curve_is_followed_within_its_stated_error():
    from hbexu.contact.body import body_contact_data

    used = set(body_contact_data().segment_curve.values()) | {body_contact_data().foot_road_curve}
    for name, curve in loading_curves().items():
        layers, error = fit_layers(curve)
        law = contact_law([curve], 0.5, 0.0)
        assert law.fit_error == pytest.approx(error)
        fitted = law.force_N(curve.penetration_m)
        scale = np.maximum(curve.force_N, 0.02 * curve.force_N[-1])
        assert np.all(np.abs(fitted - curve.force_N) <= error * scale + 1e-9), name
        assert error < (0.12 if name in used else 0.25), name
        assert 1 <= len(layers) <= 3


def test_a_stiffening_table_is_followed_between_its_points_too():
    """The thigh's table (linear to 30 mm, then doubling every few millimetres): two ramps and a power law
    follow it at and between its points."""
    thigh = loading_curves()["thigh"]
    law = contact_law([thigh], 0.5, 0.0)
    np.testing.assert_allclose(law.force_N(thigh.penetration_m), thigh.force_N, rtol=0.035)
    middle = 0.5 * (thigh.penetration_m[:-1] + thigh.penetration_m[1:])
    np.testing.assert_allclose(law.force_N(middle), thigh.force_at(middle), rtol=0.2)
    np.testing.assert_allclose(law.force_N([0.01, 0.02]), [500.0, 1000.0], rtol=0.02)  # 50 N/mm first


def test_the_head_curve_is_cubic():
    law = contact_law([loading_curves()["head"]], 0.5, 0.0)
    assert len(law.layers) == 1 and law.layers[0].exponent == pytest.approx(3.0, abs=0.02)
    assert law.fit_error < 0.02


def test_two_sides_in_series_add_their_penetrations():
    a, b = linear_curve("a", 1.0e5), linear_curve("b", 4.0e5)
    combined = in_series([a, b])
    np.testing.assert_allclose(combined.force_N / combined.penetration_m, 1.0 / (1 / 1e5 + 1 / 4e5))
    head = segment_curve("head")
    with_zone = in_series([head, linear_curve("zone", 5e6)])
    force = with_zone.force_N
    np.testing.assert_allclose(with_zone.penetration_m, head.penetration_at(force) + force / 5e6)


def test_bad_curves_and_coefficients_are_rejected():
    with pytest.raises(HbexuInputError, match="increase strictly"):
        LoadingCurve("bad", np.array([1e-3, 1e-3]), np.array([1.0, 2.0]))
    with pytest.raises(HbexuInputError, match="must be finite and > 0"):
        LoadingCurve("bad", np.array([-1e-3]), np.array([1.0]))
    with pytest.raises(HbexuInputError, match="restitution must be in"):
        contact_law([linear_curve("a", 1e5)], 0.0, 0.3)


def _ball(mbs, mass_kg=4.0, radius_m=0.05, height_m=0.2, velocity=(0.0, 0.0, -5.0), x_m=0.0, segment="head"):
    from exudyn.itemInterface import LoadMassProportional, MarkerBodyMass, MarkerBodyRigid, NodeRigidBodyRotVecLG, \
        ObjectRigidBody

    inertia = 0.4 * mass_kg * radius_m**2
    node = mbs.AddNode(NodeRigidBodyRotVecLG(referenceCoordinates=[x_m, 0, height_m, 0, 0, 0],
                                             initialVelocities=list(velocity) + [0, 0, 0]))
    body = mbs.AddObject(ObjectRigidBody(nodeNumber=node, mass=mass_kg, inertia=[inertia] * 3 + [0, 0, 0]))
    mbs.AddLoad(LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=body)),
                                     loadVector=[0, 0, -9.81]))
    marker = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body))
    return node, body, Sphere(segment, "head", node, marker, np.zeros(3), radius_m, mass_kg)


def _plate(mbs):
    from exudyn.itemInterface import MarkerBodyRigid, ObjectGround

    ground = mbs.AddObject(ObjectGround())
    return TriangleSurface("plate", mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground)), None, PLATE, np.array([7]))


def _solve(mbs, pairs, end_time_s, step_s, **settings):
    """Assemble and run (velocity Verlet unless ``solver`` says), the pairs switched every 1 ms (the first
    switching forced)."""
    mbs.Assemble()
    pairs.update(0.0, force=True)
    settings = {"solver": "velocity_verlet", **settings}
    run(mbs, SolverSettings(end_time_s=end_time_s, time_step_s=step_s, **settings),
        between=lambda m, t: pairs.update(t) or True, period_s=1e-3)


def _drop(mbs, law, speed_m_s, end_time_s=0.05, step_s=2.5e-5):
    import exudyn as exu
    from exudyn.itemInterface import SensorBody

    node, body, sphere = _ball(mbs, height_m=0.05 + 1e-4, velocity=(0, 0, -speed_m_s))
    pairs = PairContacts(mbs, 0.02, 1e-3, 0.1)
    pairs.add_sphere_surface(sphere, _plate(mbs), law, "test")
    pairs.finish()
    velocity = mbs.AddSensor(SensorBody(bodyNumber=body, outputVariableType=exu.OutputVariableType.Velocity,
                                        storeInternal=True))
    _solve(mbs, pairs, end_time_s, step_s)
    return mbs.GetSensorStoredData(velocity)[:, 3].max()  # upward, just after the rebound (before gravity slows it)


@pytest.mark.parametrize("restitution", [0.3, 0.5, 0.8])
def test_a_sphere_dropped_on_a_plate_rebounds_with_the_stated_restitution(mbs, restitution):
    """The head's law (one cubic layer) on a rigid plate at 5 m/s: the rebound speed is e times the impact
    speed (Exudyn's impact model 2)."""
    law = contact_law([loading_curves()["head"], linear_curve("plate", 1e9)], restitution, 0.0)
    assert len(law.layers) == 1
    velocity = _drop(mbs, law, 5.0)
    assert velocity / 5.0 == pytest.approx(restitution, abs=0.01)


def test_a_layered_contact_rebounds_close_to_the_stated_restitution(mbs):
    """The thigh's law has three layers, each an impact of its own with the stated coefficient; the
    deeper layers start at lower speeds, so the whole rebound is near, not at, the coefficient."""
    law = contact_law([loading_curves()["thigh"], linear_curve("plate", 1e9)], 0.3, 0.0)
    assert len(law.layers) == 3
    velocity = _drop(mbs, law, 5.0)
    assert velocity / 5.0 == pytest.approx(0.3, abs=0.08)


def test_an_impact_slower_than_the_pairs_minimum_speed_is_damped_as_at_that_speed(mbs):
    """Below its minimum impact speed a pair's damping is bounded (for a stable explicit step): a slow
    impact then rebounds more than the stated coefficient, never less."""
    from hbexu.contact.pairs import minimum_impact_speed_m_s

    law = contact_law([loading_curves()["head"], linear_curve("plate", 1e9)], 0.3, 0.0)
    slowest = minimum_impact_speed_m_s(law, 4.0)
    speed = 0.5 * slowest
    velocity = _drop(mbs, law, speed)
    assert 0.3 + 0.02 < velocity / speed < 1.0


def test_pressed_into_the_plate_the_contact_force_follows_the_curve(mbs):
    """A sphere pressed into the plate by a growing load: the pair's force equals the law at the
    penetration (restitution 1: no damping term, the elastic part alone; the drop tests check the
    damping)."""
    import exudyn as exu
    from exudyn.itemInterface import LoadForceVector, MarkerBodyRigid, ObjectConnectorCartesianSpringDamper, \
        ObjectGround, SensorBody, SensorObject

    law = contact_law([loading_curves()["thigh"]], 1.0, 0.0)
    node, body, sphere = _ball(mbs, mass_kg=2.0, radius_m=0.08, height_m=0.08, velocity=(0, 0, 0))
    pairs = PairContacts(mbs, 0.02, 1e-3, 0.1)
    pairs.add_sphere_surface(sphere, _plate(mbs), law, "test")
    pairs.finish()
    # a viscous damper to the ground keeps the pressing quasi-static; the load grows to 10 kN in 1 s
    ground = mbs.AddMarker(MarkerBodyRigid(bodyNumber=mbs.AddObject(ObjectGround(referencePosition=[0, 0, 0.08]))))
    mbs.AddObject(ObjectConnectorCartesianSpringDamper(markerNumbers=[ground, sphere.marker], stiffness=[0, 0, 0],
                                                       damping=[2e3, 2e3, 2e3]))
    mbs.AddLoad(LoadForceVector(markerNumber=sphere.marker, loadVector=[0, 0, 0],
                                loadVectorUserFunction=lambda mbs, t, load: [0, 0, -1e4 * t]))
    position = mbs.AddSensor(SensorBody(bodyNumber=body, outputVariableType=exu.OutputVariableType.Position,
                                        storeInternal=True))
    forces = [mbs.AddSensor(SensorObject(objectNumber=int(i), outputVariableType=exu.OutputVariableType.Force,
                                         storeInternal=True)) for i in pairs.objects]
    _solve(mbs, pairs, 1.0, 1e-4, sample_rate_hz=1000)
    penetration = 0.08 - mbs.GetSensorStoredData(position)[1:, 3]
    force = sum(mbs.GetSensorStoredData(s)[1:, 3] for s in forces)
    loaded = force > 500.0
    np.testing.assert_allclose(force[loaded], law.force_N(penetration[loaded]), rtol=0.02, atol=20.0)
    assert force.max() > 9000.0  # the curve was followed into its steep part (45 mm: 12 kN)


def test_the_restitution_factor_of_exudyns_model():
    """Exudyn's impact model 2: 3/2 (1 - e)(11 - e)/(1 + 9 e) above e = 1/3, (1 - e^2)/e below; continuous."""
    assert restitution_factor(1.0 / 3.0 + 1e-9) == pytest.approx(restitution_factor(1.0 / 3.0 - 1e-9), rel=1e-6)
    assert restitution_factor(1.0) == 0.0


def test_a_sliding_sphere_decelerates_at_mu_g_until_it_rolls(mbs):
    """A solid sphere launched sliding: friction decelerates it at mu g and spins it up until it rolls,
    at 5/7 of the launch speed after 2 v0 / (7 mu g) (closed form)."""
    import exudyn as exu
    from exudyn.itemInterface import SensorBody

    mu, v0 = 0.6, 3.0
    law = road_law("head", 0.3, mu)
    node, body, sphere = _ball(mbs, height_m=0.05 - 7e-4, velocity=(v0, 0.0, 0.0))
    pairs = PairContacts(mbs, 0.02, 1e-3, 0.01)
    pairs.add_sphere_surface(sphere, _plate(mbs), law, "test")
    pairs.finish()
    velocity = mbs.AddSensor(SensorBody(bodyNumber=body, outputVariableType=exu.OutputVariableType.Velocity,
                                        storeInternal=True))
    _solve(mbs, pairs, 0.3, 1e-4)
    data = mbs.GetSensorStoredData(velocity)
    time_s, vx = data[:, 0], data[:, 1]
    rolling_from = 2 * v0 / (7 * mu * 9.81)
    window = (time_s > 0.02) & (time_s < 0.8 * rolling_from)
    deceleration = -np.polyfit(time_s[window], vx[window], 1)[0]
    assert deceleration == pytest.approx(mu * 9.81, rel=0.05)
    assert vx[-1] == pytest.approx(5.0 / 7.0 * v0, rel=0.02)


def test_self_contact_law_is_both_curves_in_series():
    law = self_contact_law("right_upper_arm", "thorax", 0.3, 0.3)
    expected = in_series([segment_curve("right_upper_arm"), segment_curve("thorax")])
    np.testing.assert_allclose(law.curve.penetration_m, expected.penetration_m)
    assert law.fit_error < 0.3


def test_a_falling_arm_stops_on_the_thorax_as_its_curves_say(mbs):
    """The seed subject's upper arm (its mass, its largest sphere) falls at 3 m/s onto a thorax sphere held
    in place. No pass-through: the deepest overlap stays below the one that would store all the arm's
    kinetic energy in the two curves in series (the damping takes some); at rest the overlap is the one the
    law gives at the arm's weight, and the law follows the curves at their points (within its fit error;
    below the first point, 35 mm, the data say nothing and the law is a power law through zero)."""
    from scipy.integrate import cumulative_trapezoid

    import exudyn as exu
    from exudyn.itemInterface import MarkerBodyRigid, NodeRigidBodyRotVecLG, ObjectRigidBody, SensorBody

    from hbexu.contact.spheres import contact_spheres
    from hbexu.subject import make_subject

    subject = make_subject()
    arm, thorax = "right_upper_arm", "thorax"
    mass = subject.segments[arm].mass_kg
    r_arm = max(s.radius_m for s in contact_spheres(subject)[arm])
    r_thorax = max(s.radius_m for s in contact_spheres(subject)[thorax])
    law = self_contact_law(arm, thorax, 0.3, 0.0)
    speed = 3.0
    # the thorax: a body 10^6 times the arm's mass, without gravity (held in place)
    node_t = mbs.AddNode(NodeRigidBodyRotVecLG(referenceCoordinates=[0.0] * 6))
    body_t = mbs.AddObject(ObjectRigidBody(nodeNumber=node_t, mass=1e6 * mass, inertia=[1e6] * 3 + [0, 0, 0]))
    thorax_sphere = Sphere(thorax, thorax, node_t, mbs.AddMarker(MarkerBodyRigid(bodyNumber=body_t)), np.zeros(3),
                           r_thorax, 1e6 * mass)
    node, body, ball = _ball(mbs, mass, r_arm, r_arm + r_thorax + 1e-4, (0.0, 0.0, -speed))
    ball = Sphere(arm, arm, ball.node, ball.marker, ball.centre_local_m, r_arm, mass)
    pairs = PairContacts(mbs, 0.02, 1e-3, 0.1)
    pairs.add_sphere_pair(ball, thorax_sphere, law, "self")
    pairs.finish()
    position = mbs.AddSensor(SensorBody(bodyNumber=body, outputVariableType=exu.OutputVariableType.Position,
                                        storeInternal=True))
    _solve(mbs, pairs, 1.0, 2.5e-5)
    overlap = r_arm + r_thorax - mbs.GetSensorStoredData(position)[:, 3]
    curve = law.curve
    penetration, force = np.r_[0.0, curve.penetration_m], np.r_[0.0, curve.force_N]
    bound = np.interp(0.5 * mass * speed**2, cumulative_trapezoid(force, penetration, initial=0.0), penetration)
    assert 0.5 * bound < overlap.max() < bound < 0.5 * min(r_arm, r_thorax)  # 16 mm of at most 17 mm
    assert float(law.force_N([overlap[-1]])[0]) == pytest.approx(mass * 9.81, rel=0.01)  # at rest on the law
    np.testing.assert_allclose(law.force_N(curve.penetration_m), curve.force_N, rtol=law.fit_error + 1e-9)


def test_a_groups_force_reads_only_touching_pairs_and_equals_every_objects_force(mbs):
    """``group_force_N`` reads only the switched-on pairs whose gap bound is below contact when a switching is
    due (the others carry no force): through a layered drop its sum equals that of all the group's objects,
    while switched-on layers that do not touch yet are left out."""
    import exudyn as exu

    law = contact_law([loading_curves()["thigh"], linear_curve("plate", 1e9)], 0.3, 0.0)
    node, body, sphere = _ball(mbs, height_m=0.05 + 1e-4, velocity=(0, 0, -5.0))
    # a margin below the layers' onsets: the deeper layers switch on during the drop, so switchings are due
    pairs = PairContacts(mbs, 0.004, 1e-3, 0.1)
    pairs.add_sphere_surface(sphere, _plate(mbs), law, "test")
    pairs.finish()
    mbs.Assemble()
    pairs.update(0.0, force=True)
    seen = {"touching": 0, "apart": 0}

    def between(m, t):
        read = pairs.group_force_N("test", t)
        every = np.sum([m.GetObjectOutput(int(i), exu.OutputVariableType.Force) for i in pairs.objects],
                       axis=0)
        np.testing.assert_allclose(read, every, rtol=1e-12, atol=1e-9)
        state = [m.GetNodeOutput(pairs._slot_data[slot], exu.OutputVariableType.Coordinates)[0]
                 for slot in range(pairs.object_count)]
        on = [m.GetObjectParameter(int(i), "activeConnector") for i in pairs.objects]
        seen["touching"] += any(gap < 0 and active for gap, active in zip(state, on))
        seen["apart"] += any(gap > 0 and active for gap, active in zip(state, on))
        pairs.update(t)
        return True

    run(mbs, SolverSettings(end_time_s=0.03, time_step_s=2.5e-5, solver="velocity_verlet"), between=between,
        period_s=1e-3)
    assert seen["touching"] > 3 and seen["apart"] > 3


def test_a_pair_closing_faster_than_the_margin_allows_is_switched_on_before_it_touches(mbs):
    """Two spheres meeting at 60 m/s, four times the closing speed the switching was set up for (15 m/s, a
    20 mm margin per 1 ms; a third sphere resting 25 mm above a plate keeps the switching at every period, as
    the many near pairs of a body do): measured closing at that speed, the pair is switched on ahead and starts
    at its impact speed, not inside the other sphere."""
    law = contact_law([loading_curves()["head"], loading_curves()["head"]], 0.5, 0.0)
    _, _, a = _ball(mbs, height_m=1.0, velocity=(30.0, 0.0, 0.0), x_m=0.0, segment="left_foot")
    _, _, b = _ball(mbs, height_m=1.0, velocity=(-30.0, 0.0, 0.0), x_m=0.5, segment="right_foot")
    _, _, resting = _ball(mbs, height_m=0.05 + 0.025, velocity=(0.0, 0.0, 0.0), x_m=0.25, segment="pelvis")
    pairs = PairContacts(mbs, 0.02, 1e-3, 0.1, closing_speed_m_s=15.0)
    pairs.add_sphere_pair(a, b, law, "test")
    pairs.add_sphere_surface(resting, _plate(mbs), law, "plate")
    pairs.finish()
    _solve(mbs, pairs, 0.009, 1e-5)
    assert pairs.switchings >= 1 and pairs.late_activation_m == 0.0


def _moving_plate(mbs, height_m):
    """A heavy plate body (no gravity) whose triangle lies ``height_m`` above the fixed one."""
    from exudyn.itemInterface import MarkerBodyRigid, NodeRigidBodyRotVecLG, ObjectRigidBody

    node = mbs.AddNode(NodeRigidBodyRotVecLG(referenceCoordinates=[0, 0, height_m, 0, 0, 0]))
    body = mbs.AddObject(ObjectRigidBody(nodeNumber=node, mass=1e3, inertia=[1e3] * 3 + [0, 0, 0]))
    return TriangleSurface("moving plate", mbs.AddMarker(MarkerBodyRigid(bodyNumber=body)), node, PLATE,
                           np.array([7]))


@pytest.mark.parametrize("fixed_margin_m, switched_on", [(None, 3), (0.008, 2)])
def test_pairs_on_a_fixed_surface_switch_on_inside_their_own_margin(mbs, fixed_margin_m, switched_on):
    """Three balls, each 12 mm or 6 mm from a plate: the one 12 mm above the fixed plate is switched on with
    one 20 mm margin for all, not with 8 mm for fixed surfaces; the one 12 mm below the moving plate is switched
    on either way (a vehicle closes at its own speed), as is the one 6 mm above the fixed plate."""
    law = contact_law([loading_curves()["head"]], 0.5, 0.0)
    plate, moving = _plate(mbs), _moving_plate(mbs, 1.0)
    _, _, fixed_12 = _ball(mbs, height_m=0.05 + 0.012, velocity=(0, 0, 0), x_m=-0.5, segment="left_foot")
    _, _, fixed_6 = _ball(mbs, height_m=0.05 + 0.006, velocity=(0, 0, 0), x_m=0.5, segment="right_foot")
    _, _, under_moving = _ball(mbs, height_m=1.0 - 0.05 - 0.012, velocity=(0, 0, 0), segment="head")
    pairs = PairContacts(mbs, 0.02, 1e-3, 0.1, fixed_margin_m=fixed_margin_m)
    for ball in (fixed_12, fixed_6):
        pairs.add_sphere_surface(ball, plate, law, "road")
    pairs.add_sphere_surface(under_moving, moving, law, "vehicle")
    pairs.finish()
    mbs.Assemble()
    pairs.update(0.0, force=True)
    assert pairs.active_count == switched_on
    assert pairs.mean_switched_on(0.01) == switched_on  # switched on from the start
    with pytest.raises(HbexuInputError, match="margins"):
        PairContacts(mbs, 0.02, 1e-3, 0.1, fixed_margin_m=0.0)


def test_a_fall_onto_a_fixed_surface_inside_its_smaller_margin_rebounds_as_with_the_larger_one(mbs):
    """A ball falling at 9 m/s (a head reaching the road) onto the fixed plate closes 9 mm a period, more than
    an 8 mm margin: from 99 mm above it, its gap at one switching is 8.6 mm, at the next below zero (0.6 mm
    deep without the rule for fast pairs). Measured closing that fast, it is switched on ahead and rebounds
    exactly as with 20 mm."""
    import exudyn as exu
    from exudyn.itemInterface import SensorBody

    rebounds = []
    for fixed_margin_m in (None, 0.008):
        mbs.Reset()
        _, body, ball = _ball(mbs, height_m=0.05 + 0.099, velocity=(0, 0, -9.0))
        pairs = PairContacts(mbs, 0.02, 1e-3, 0.1, fixed_margin_m=fixed_margin_m)
        pairs.add_sphere_surface(ball, _plate(mbs), contact_law([loading_curves()["head"]], 0.5, 0.0), "road")
        pairs.finish()
        velocity = mbs.AddSensor(SensorBody(bodyNumber=body, outputVariableType=exu.OutputVariableType.Velocity,
                                            storeInternal=True))
        _solve(mbs, pairs, 0.03, 2.5e-5)
        assert pairs.late_activation_m == 0.0
        # off while it falls 80 mm and again once it has rebounded out of the margin
        assert 0.1 < pairs.mean_switched_on(0.03) < 0.9
        rebounds.append(mbs.GetSensorStoredData(velocity)[:, 3].max())
    assert rebounds[0] > 2.0 and rebounds[1] == rebounds[0]


def _two_placements(mbs, kind):
    """Two placements of one kind: pair A starts switched on and moving apart, pair B closes later (at 0.02 s)
    and is struck; returns the pair contacts and B's struck ball's body."""
    law = contact_law([loading_curves()["head"]], 0.5, 0.0)
    plate = _plate(mbs)
    if kind == "triangle":
        _, _, a = _ball(mbs, height_m=0.05 + 0.005, velocity=(0.0, 0.0, 2.0), x_m=0.0, segment="left_foot")
        _, body, b = _ball(mbs, height_m=0.05 + 0.06, velocity=(0.0, 0.0, -3.0), x_m=0.5, segment="right_foot")
        pairs = PairContacts(mbs, 0.02, 1e-3, 0.1)
        pairs.add_sphere_surface(a, plate, law, "test")
        pairs.add_sphere_surface(b, plate, law, "test")
    else:  # the balls fall together, so only their relative speed matters
        a1, a2 = (_ball(mbs, height_m=1.0, velocity=(v, 0.0, 0.0), x_m=x, segment=s)[2]
                  for v, x, s in ((-1.0, 0.0, "left_foot"), (1.0, 0.105, "right_foot")))
        _, _, b1 = _ball(mbs, height_m=1.0, velocity=(3.0, 0.0, 0.0), x_m=0.5, segment="left_hand")
        _, body, b2 = _ball(mbs, height_m=1.0, velocity=(0.0, 0.0, 0.0), x_m=0.66, segment="right_hand")
        pairs = PairContacts(mbs, 0.02, 1e-3, 0.1)
        pairs.add_sphere_pair(a1, a2, law, "test")
        pairs.add_sphere_pair(b1, b2, law, "test")
    pairs.finish()
    return pairs, body


@pytest.mark.parametrize("solver", ["velocity_verlet", "generalized_alpha"])
@pytest.mark.parametrize("kind", ["triangle", "sphere"])
def test_a_pool_object_moved_to_other_segments_pushes_them_as_their_own_object_would(monkeypatch, kind, solver):
    """A pool of one object serves two placements: it is moved from pair A (apart by then) to pair B, whose
    struck ball then moves exactly as with an object for each pair (Exudyn's coordinate lists are rebuilt
    after the move: without that the force would still go to A's segments), explicit or implicit."""
    import exudyn as exu
    from exudyn.itemInterface import SensorBody

    import hbexu.contact.pairs

    def struck_velocity(minimum, share):
        monkeypatch.setattr(hbexu.contact.pairs, "POOL_MINIMUM", minimum)
        monkeypatch.setattr(hbexu.contact.pairs, "POOL_SHARE", share)
        mbs = exu.SystemContainer().AddSystem()
        pairs, body = _two_placements(mbs, kind)
        sensor = mbs.AddSensor(SensorBody(bodyNumber=body, outputVariableType=exu.OutputVariableType.Velocity,
                                          storeInternal=True))
        _solve(mbs, pairs, 0.04, 2.5e-5, solver=solver)
        assert pairs.pool_shortfalls == 0 and pairs.late_activation_m == 0.0
        return pairs.object_count, pairs.object_moves, mbs.GetSensorStoredData(sensor)

    one_each = struck_velocity(10**6, 0.25)
    pooled = struck_velocity(1, 0.0)
    assert one_each[:2] == (2, 0) and pooled[:2] == (1, 1)
    axis = 3 if kind == "triangle" else 1  # B's ball: falling onto the plate, or struck sideways
    assert one_each[2][-1, axis] > 0.5  # it was struck
    np.testing.assert_allclose(pooled[2], one_each[2], rtol=0, atol=1e-12)
