"""The kinematic-tree body that ``hbexu bench kinematic-tree`` times against the penalty joints is the same
body: its segment CGs where the model puts them in any posture and heading, its mass the model's, and it
falls freely as a rigid body does (closed form)."""

from __future__ import annotations

import numpy as np
import pytest

from hbexu.bench.kinematic_tree import add_kinematic_tree, build_case, tree_cg_positions_m
from hbexu.cli import main
from hbexu.kinematics import place_on_floor
from hbexu.posture import POSTURE_NAMES, named_posture
from hbexu.simulation import SolverSettings, run
from hbexu.subject import make_subject
from hbexu.units import STANDARD_GRAVITY_M_S2 as GRAVITY_M_S2


@pytest.mark.parametrize("posture", POSTURE_NAMES)
def test_the_tree_places_every_segment_cg_as_the_model_does_and_falls_freely(posture):
    import exudyn as exu

    subject = make_subject()
    poses = place_on_floor(subject.segments, subject.joints, named_posture(posture, subject.joints).joint_angles_rad,
                           heading_rad=0.7)
    mbs = exu.SystemContainer().AddSystem()
    tree = add_kinematic_tree(mbs, subject, poses, GRAVITY_M_S2)
    mbs.Assemble()
    assert tree.coordinates == 40  # 6 base axes, 3 per spherical joint (10), 1 per knee and elbow (4)
    masses = mbs.GetObjectParameter(tree.item, "linkMasses")
    assert sum(masses) == pytest.approx(sum(s.mass_kg for s in subject.segments.values()), rel=1e-12)
    start = tree_cg_positions_m(mbs, tree)
    for name, pose in poses.items():
        np.testing.assert_allclose(start[name], pose.position_m, atol=1e-12, err_msg=name)
    # at rest in uniform gravity no joint loads arise: every CG falls g t^2 / 2 (velocity Verlet is exact here)
    run(mbs, SolverSettings(end_time_s=0.05, time_step_s=1e-4, solver="velocity_verlet"))
    drop = np.array([0.0, 0.0, -0.5 * GRAVITY_M_S2 * 0.05**2])
    for name, position in tree_cg_positions_m(mbs, tree).items():
        np.testing.assert_allclose(position, poses[name].position_m + drop, atol=1e-9, err_msg=name)


def test_both_cases_carry_the_asked_pairs():
    import exudyn as exu

    for kind in ("penalty", "tree"):
        mbs = exu.SystemContainer().AddSystem()
        before = mbs.systemData.NumberOfObjects()
        build_case(mbs, make_subject(), kind, 3)
        # (Exudyn 1.13.6 names a sphere-triangle pair's objectType "ContactSphereSphere": its triangle tells it)
        contacts = [i for i in range(before, mbs.systemData.NumberOfObjects()) if "trianglePoints" in mbs.GetObject(i)]
        assert len(contacts) == 3 and all(mbs.GetObjectParameter(i, "activeConnector") for i in contacts)
    with pytest.raises(ValueError, match="'penalty' or 'tree'"):
        build_case(exu.SystemContainer().AddSystem(), make_subject(), "minimal", 0)


def test_the_benchmark_prints_both_formulations_per_pair_count(capsys):
    assert main(["bench", "kinematic-tree", "--pairs", "0", "2", "--steps", "20", "--repeats", "1"]) == 0
    out = capsys.readouterr().out
    assert out.count("us a step") == 4 and "0 switched-on pairs" in out and "2 switched-on pairs" in out
    assert main(["bench", "kinematic-tree", "--pairs", "-1"]) == 2
    assert "argument --pairs: must be an integer >= 0, got -1" in capsys.readouterr().err
