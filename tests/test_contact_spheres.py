"""Contact spheres: counts, fit to the GEBOD ellipsoids, standing on the floor, scaling, validation."""

from __future__ import annotations

import numpy as np
import pytest

from hbexu.bodies.segments import SEGMENT_NAMES
from hbexu.contact.spheres import CONTACT_FILE, REGIONS, ContactSphere, contact_spheres, sphere_rows
from hbexu.data import read_table
from hbexu.errors import HbexuInputError
from hbexu.kinematics import place_on_floor
from hbexu.posture import named_posture
from hbexu.subject import make_subject


@pytest.fixture(scope="module")
def spheres(subject):
    return contact_spheres(subject)


def ellipsoid_level(segment, points):
    """sqrt(sum(((p - c) / a)^2)): 1 on the ellipsoid surface, < 1 inside."""
    scaled = (np.asarray(points) - segment.ellipsoid_centre_m) / segment.ellipsoid_semi_axes_m
    return np.sqrt((scaled**2).sum(axis=-1))


def sphere_points(sphere, count=400, seed=1):
    directions = np.random.default_rng(seed).normal(size=(count, 3))
    return sphere.centre_m + sphere.radius_m * directions / np.linalg.norm(directions, axis=1, keepdims=True)


def test_counts_and_regions(spheres):
    assert list(spheres) == list(SEGMENT_NAMES)
    # the counts hbexu.contact.spheres states: 32 table rows, the limb rows serving left and right
    assert len(sphere_rows(read_table(CONTACT_FILE))) == 32
    assert sum(len(s) for s in spheres.values()) == 52
    assert len(spheres["head"]) == 1
    for name, items in spheres.items():
        assert 1 <= len(items) <= 6, name
        assert all(s.segment == name and s.region in REGIONS for s in items)
    assert {s.region for s in spheres["right_lower_leg"]} == {"lower_leg"}


@pytest.mark.parametrize("name", SEGMENT_NAMES)
def test_spheres_lie_in_their_ellipsoid(subject, spheres, name):
    segment = subject.segment(name)
    for sphere in spheres[name]:
        assert ellipsoid_level(segment, sphere.centre_m) < 1.0
        protrusion = ellipsoid_level(segment, sphere_points(sphere)).max()
        assert protrusion < 1.25, f"{name}: sphere reaches {protrusion:.2f} x the ellipsoid"


@pytest.mark.parametrize("name", [n for n in SEGMENT_NAMES if n not in ("head", "abdomen")])
def test_spheres_cover_their_ellipsoid(subject, spheres, name):
    segment = subject.segment(name)
    directions = np.random.default_rng(2).normal(size=(2000, 3))
    surface = segment.ellipsoid_centre_m + segment.ellipsoid_semi_axes_m * directions / np.linalg.norm(
        directions, axis=1, keepdims=True)
    gap = np.min([np.linalg.norm(surface - s.centre_m, axis=1) - s.radius_m for s in spheres[name]], axis=0)
    assert np.mean(gap < 0.025) > 0.85, f"{name}: {np.mean(gap < 0.025):.2f} of the surface within 25 mm"


def test_head_sphere_matches_front_side_and_top(subject, spheres):
    head = subject.segment("head")
    (sphere,) = spheres["head"]
    a, c = head.ellipsoid_semi_axes_m, head.ellipsoid_centre_m
    assert sphere.centre_m[0] + sphere.radius_m == pytest.approx(c[0] + a[0], abs=1e-3)
    assert sphere.centre_m[2] + sphere.radius_m == pytest.approx(c[2] + a[2], abs=1e-3)
    assert sphere.radius_m == pytest.approx(a[1], abs=0.012)


@pytest.mark.parametrize("posture", ["standing", "walking_mid_stance"])
def test_standing_model_stands_on_its_foot_spheres(subject, spheres, posture):
    poses = place_on_floor(subject.segments, subject.joints, named_posture(posture, subject.joints).joint_angles_rad)
    lowest = {name: min(poses[name].point(s.centre_m)[2] - s.radius_m for s in items)
              for name, items in spheres.items()}
    assert min(lowest.values()) > -0.003
    stance = ["right_foot", "left_foot"] if posture == "standing" else ["right_foot"]
    for foot in stance:
        bottoms = [poses[foot].point(s.centre_m)[2] - s.radius_m for s in spheres[foot]]
        assert max(bottoms) < 0.006, f"{foot}: heel, mid and toe spheres must all reach the floor, got {bottoms}"


def test_spheres_scale_with_the_subject(subject, spheres):
    tall = make_subject(2.0, 100.0)
    factor = tall.length_factor / subject.length_factor
    for name, items in contact_spheres(tall).items():
        for big, normal in zip(items, spheres[name]):
            assert big.radius_m == pytest.approx(factor * normal.radius_m, rel=1e-12)
            assert np.allclose(big.centre_m, factor * normal.centre_m, atol=1e-12)


def test_contact_sphere_is_validated_and_read_only():
    sphere = ContactSphere("head", np.zeros(3), 0.09, "head")
    with pytest.raises(ValueError):
        sphere.centre_m[0] = 1.0
    with pytest.raises(HbexuInputError, match="radius must be > 0 m, got -0.1"):
        ContactSphere("head", np.zeros(3), -0.1, "head")
    with pytest.raises(HbexuInputError, match="unknown contact region 'elbow'"):
        ContactSphere("head", np.zeros(3), 0.1, "elbow")
    with pytest.raises(HbexuInputError, match="unknown segment"):
        ContactSphere("tail", np.zeros(3), 0.1, "head")


def test_the_self_overlap_check_finds_what_every_sphere_pair_at_every_sample_finds(monkeypatch):
    """:func:`hbexu.scenarios.checks.self_penetration` looks at a segment pair only where their CGs come within
    reach: on tumbling random poses it must report the deepest overlap of all sphere pairs of unjoined segments
    at all samples (brute force here), with its pair, time and the overlap of the pairs outside the table (a
    table of half the shipped rows here: the shipped one pairs every two unjoined segments)."""
    from types import SimpleNamespace

    import hbexu.contact.self_contact as self_contact
    from hbexu.rotations import rotation_vector_to_matrix
    from hbexu.scenarios.checks import self_penetration

    shipped = self_contact.self_contact_segment_pairs
    monkeypatch.setattr(self_contact, "self_contact_segment_pairs", lambda subject: shipped(subject)[::2])
    self_contact_segment_pairs = self_contact.self_contact_segment_pairs
    subject = make_subject()
    rng = np.random.default_rng(7)
    samples = 60
    poses = {"time_s": np.arange(samples) * 1e-3}
    for name in subject.segments:  # segments scattered in a 0.5 m box: many near, some overlapping
        poses[f"{name}_position_m"] = rng.uniform(-0.25, 0.25, 3) + np.cumsum(rng.normal(0, 0.02, (samples, 3)), 0)
        poses[f"{name}_rotation"] = rotation_vector_to_matrix(rng.normal(0, 1.5, (samples, 3)))
    result = self_penetration(SimpleNamespace(model=SimpleNamespace(subject=subject)), poses)

    joined = {frozenset((j.parent, j.child)) for j in subject.joints.values()}
    in_table = {frozenset(pair) for pair in self_contact_segment_pairs(subject)}
    spheres = [(name, k, s) for name, items in contact_spheres(subject).items() for k, s in enumerate(items)]
    best, outside = (0.0, None, None), 0.0
    for i, (first, k, a) in enumerate(spheres):
        for second, m, b in spheres[i + 1:]:
            if first == second or frozenset((first, second)) in joined:
                continue
            ca = poses[f"{first}_position_m"] + poses[f"{first}_rotation"] @ a.centre_m
            cb = poses[f"{second}_position_m"] + poses[f"{second}_rotation"] @ b.centre_m
            depth = a.radius_m + b.radius_m - np.linalg.norm(ca - cb, axis=1)
            if depth.max() > best[0]:
                best = (float(depth.max()), f"{first} sphere {k} / {second} sphere {m}", float(np.argmax(depth)) * 1e-3)
            if frozenset((first, second)) not in in_table:
                outside = max(outside, float(depth.max()))
    assert best[0] > 0.01 and outside > 0.0  # the case exercises both kinds
    assert result["self_contact_penetration_max_m"] == pytest.approx(best[0], abs=1e-12)
    assert result["self_contact_penetration_max_pair"] == best[1]
    assert result["self_contact_penetration_max_time_s"] == pytest.approx(best[2])
    assert result["self_overlap_without_contact_max_m"] == pytest.approx(outside, abs=1e-12)


def test_the_self_overlap_check_finds_an_overlap_at_the_full_reach_of_two_segments():
    """Two unjoined segments far apart but for their outermost spheres, which overlap by 1 mm: the CGs are
    1 mm inside the segments' reach (the check's pruning must not leave them out); every other segment is far."""
    from types import SimpleNamespace

    from scipy.spatial.transform import Rotation

    from hbexu.scenarios.checks import self_penetration

    subject = make_subject()
    spheres = contact_spheres(subject)
    first, second = "left_lower_leg", "right_lower_arm"

    def outermost(name):
        return max(spheres[name], key=lambda s: np.linalg.norm(s.centre_m) + s.radius_m)

    a, b = outermost(first), outermost(second)
    u = a.centre_m / np.linalg.norm(a.centre_m)
    turn = Rotation.align_vectors([-u], [b.centre_m / np.linalg.norm(b.centre_m)])[0].as_matrix()
    place = {name: np.array([10.0 * k, 50.0, 0.0]) for k, name in enumerate(subject.segments)}
    place[first] = np.zeros(3)
    place[second] = u * (np.linalg.norm(a.centre_m) + a.radius_m + b.radius_m + np.linalg.norm(b.centre_m) - 1e-3)
    poses = {"time_s": np.zeros(1)}
    for name in subject.segments:
        poses[f"{name}_position_m"] = place[name][None]
        poses[f"{name}_rotation"] = (turn if name == second else np.eye(3))[None]
    result = self_penetration(SimpleNamespace(model=SimpleNamespace(subject=subject)), poses)
    assert result["self_contact_penetration_max_m"] == pytest.approx(1e-3, abs=1e-9)
    assert result["self_contact_penetration_max_pair"].startswith(first) and second in result["self_contact_penetration_max_pair"]


def test_every_two_segments_that_share_no_joint_can_touch():
    """The self-contact table (sides expanded) pairs every two segments of the body that share no joint (and
    some that do, such as the upper arm and the chest): in a whole event any part of the body may land on any
    other."""
    from hbexu.contact.self_contact import self_contact_segment_pairs

    subject = make_subject()
    joined = {frozenset((j.parent, j.child)) for j in subject.joints.values()}
    names = list(subject.segments)
    unjoined = {frozenset((a, b)) for k, a in enumerate(names) for b in names[k + 1:]} - joined
    assert unjoined <= {frozenset(pair) for pair in self_contact_segment_pairs(subject)}
