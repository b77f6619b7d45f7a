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
