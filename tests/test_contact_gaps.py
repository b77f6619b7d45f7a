"""The pair gaps: the compiled path (``hbexu/contact/_gapkernel.c``) against the numpy path and against the exact
distances, on the pedestrian-van case's 3 787 pairs (road and van triangles, sphere pairs, layers) in postures
no run reaches (every segment and the van turned at random, up to 3 rad, and at no rotation), and its refusal of
arrays it cannot take."""

from __future__ import annotations

import numpy as np
import pytest

import hbexu.contact.pairs as pairs_module
from hbexu.contact.pairs import _point_triangle_distance
from hbexu.versions import gap_kernel

compiled = pytest.mark.skipif(gap_kernel() is None, reason="the gap kernel was not built (no C compiler)")


@pytest.fixture(scope="module")
def van_pairs():
    import exudyn as exu

    from hbexu.scenarios.pedestrian_van import ImpactConfig, build_pedestrian_van

    container = exu.SystemContainer()
    mbs = container.AddSystem()
    system = build_pedestrian_van(mbs, ImpactConfig())
    mbs.Assemble()
    yield mbs, system.recorder.pairs, container
    mbs.Reset()


def _set_state(mbs, pairs, rng, turn_rad):
    """Every node of the pairs moved by up to 0.3 m and turned by up to ``turn_rad`` (0: no rotation at all)."""
    states = pairs.states
    q = np.array(mbs.systemData.GetODE2Coordinates())
    for node in states.nodes:
        start = int(mbs.systemData.GetNodeLTGODE2(node)[0])
        reference = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), dtype=float)
        q[start:start + 3] = rng.uniform(-0.3, 0.3, 3)
        axis = rng.normal(size=3)
        q[start + 3:start + 6] = -reference[3:] + turn_rad * rng.uniform(0, 1) * axis / np.linalg.norm(axis)
    mbs.systemData.SetODE2Coordinates(q.tolist())
    states._time = None  # the same time as before: read anew


def _exact_gaps(pairs):
    centres = pairs.sphere_centres_m()
    triangles = pairs._triangles_global()[pairs._st_triangle_global]
    st = _point_triangle_distance(centres[pairs._st_sphere], triangles) - pairs._st_radius
    ss = np.linalg.norm(centres[pairs._ss_a] - centres[pairs._ss_b], axis=1) - pairs._ss_touch
    return st, ss


@compiled
@pytest.mark.parametrize("turn_rad", [0.0, 0.5, 3.0])
def test_compiled_gaps_equal_the_numpy_gaps_and_bound_the_exact_ones(van_pairs, turn_rad):
    mbs, pairs, _ = van_pairs
    rng = np.random.default_rng(int(10 * turn_rad))
    for _ in range(5):
        _set_state(mbs, pairs, rng, turn_rad)
        gaps, reference = pairs.gaps_m(), pairs.gaps_numpy_m()
        assert pairs_module.GAP_KERNEL == "compiled" and gaps.shape == reference.shape == (pairs.count,)
        np.testing.assert_allclose(gaps, reference, rtol=0, atol=1e-14)
        st, ss = _exact_gaps(pairs)
        count = len(st)
        assert np.all(gaps[:count] <= st + 1e-12)  # a lower bound for triangles ...
        np.testing.assert_allclose(gaps[count:], ss, rtol=0, atol=1e-13)  # ... exact for two spheres
        assert np.mean(np.isclose(gaps[:count], st, rtol=0, atol=1e-12)) > 0.3  # the plane's distance often is


def test_without_the_extension_the_numpy_path_gives_the_gaps(van_pairs, monkeypatch):
    mbs, pairs, _ = van_pairs
    _set_state(mbs, pairs, np.random.default_rng(7), 1.0)
    monkeypatch.setattr(pairs_module, "_gapkernel", None)
    np.testing.assert_array_equal(pairs.gaps_m(), pairs.gaps_numpy_m())
    st, ss = _exact_gaps(pairs)
    np.testing.assert_allclose(pairs.gaps_m()[len(st):], ss, rtol=0, atol=1e-13)


def test_a_run_without_the_extension_says_so(monkeypatch):
    """Without the extension (no C compiler at installation) a run still works, on the numpy path, and says so: a
    slower path is not chosen silently. With it installed nothing is said, even when a process asks for numpy."""
    import warnings

    import exudyn as exu

    from hbexu.errors import HbexuWarning

    mbs = exu.SystemContainer().AddSystem()
    monkeypatch.setattr(pairs_module, "GAP_KERNEL", "numpy")
    monkeypatch.setattr(pairs_module, "_gapkernel", None)
    with pytest.warns(HbexuWarning, match="compiled extension is not installed.*numpy.*slower"):
        pairs_module.PairContacts(mbs, 0.02, 1e-3, 0.1)
    monkeypatch.setattr(pairs_module, "GAP_KERNEL", "compiled")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pairs_module.PairContacts(mbs, 0.02, 1e-3, 0.1)


@compiled
def test_the_kernel_names_the_array_it_cannot_take(van_pairs):
    mbs, pairs, _ = van_pairs
    gaps = pairs.gaps_m()
    arrays = list(pairs._kernel_arrays())
    nodes = len(pairs.states.nodes)
    q = pairs.states.total_coordinates
    kernel = gap_kernel()

    def make(*changed):
        arguments = list(arrays)
        for index, value in changed:
            arguments[index] = value
        return kernel.tables(nodes, *arguments)

    def call(tables=None, state=q, out=None):
        kernel.gaps(make() if tables is None else tables, state, np.empty(pairs.count) if out is None else out)

    with pytest.raises(TypeError, match="q must be a float64 array"):
        call(state=q.astype(np.float32))
    with pytest.raises(TypeError, match="local must be a C-contiguous array"):
        make((1, np.asfortranarray(np.tile(arrays[1], (1, 2)))[:, :3]))
    with pytest.raises(TypeError, match="sphere_rows must be a int64 array"):
        make((0, arrays[0].astype(float)))
    with pytest.raises(TypeError, match="out must be a C-contiguous writable array"):
        out = np.empty(pairs.count)
        out.flags.writeable = False
        call(out=out)
    with pytest.raises(ValueError, match="sizes do not match"):
        call(out=np.empty(pairs.count - 1))
    with pytest.raises(ValueError, match="sizes do not match"):
        call(state=q[:-1])
    with pytest.raises(ValueError, match="sizes do not match"):
        make((9, arrays[9][:-1]))
    with pytest.raises(IndexError, match=r"st_flat\[0\] is out of the table"):
        bad = arrays[8].copy()
        bad[0] = 10**9
        make((8, bad))
    with pytest.raises(IndexError, match="sphere_rows"):
        bad = arrays[0].copy()
        bad[-1] = -1
        make((0, bad))
    with pytest.raises(TypeError, match="takes the node count and 14 arrays"):
        kernel.tables(nodes, q)
    with pytest.raises(TypeError, match="Tables"):
        kernel.gaps(arrays, q, np.empty(pairs.count))
    # the tables are copies: an array changed afterwards changes nothing (and cannot send an index astray)
    places = arrays[8].copy()
    tables = make((8, places))
    places[:] = 10**9
    out = np.empty(pairs.count)
    kernel.gaps(tables, q, out)
    np.testing.assert_array_equal(out, gaps)


def test_the_result_files_name_the_gap_path(monkeypatch):
    from hbexu.results import library_versions

    assert library_versions()["gap_kernel"] == pairs_module.GAP_KERNEL == pairs_module.gap_path()
    monkeypatch.setattr(pairs_module, "_gapkernel", pairs_module._gapkernel)  # restored after the test
    pairs_module.set_gap_path("numpy")
    assert pairs_module.gap_path() == library_versions()["gap_kernel"] == "numpy"
    with pytest.raises(pairs_module.HbexuInputError, match=r"gap path must be one of \['compiled', 'numpy'\], got 'fast'"):
        pairs_module.set_gap_path("fast")
    monkeypatch.setattr(pairs_module, "GAP_KERNEL", "numpy")  # an installation without a compiler
    with pytest.raises(pairs_module.HbexuInputError, match="needs hbexu/contact/_gapkernel.c built"):
        pairs_module.set_gap_path("compiled")


@compiled
def test_bench_impact_times_the_numpy_gaps_on_request(monkeypatch, tmp_path, capsys):
    import json

    from hbexu.cli import main

    monkeypatch.setattr(pairs_module, "_gapkernel", pairs_module._gapkernel)  # restored after the test
    record = tmp_path / "bench.json"
    assert main(["bench", "impact", "--end-time", "0.02", "--repeats", "1", "--solver", "velocity_verlet",
                 "--gaps", "numpy", "--json", str(record)]) == 0
    assert "pair switching with the numpy gaps" in capsys.readouterr().out
    written = json.loads(record.read_text())
    assert written["options"]["gaps"] == "numpy" and written["versions"]["gap_kernel"] == "numpy"
    pairs_module.set_gap_path("compiled")
    assert pairs_module.gap_path() == "compiled"


def test_the_set_up_builds_the_gap_kernel():
    """The README's set-up installs a C compiler and builds the extension: the tests above then check it (an
    installation without a compiler runs the numpy path, which the test above checks)."""
    assert gap_kernel() is not None, "hbexu/contact/_gapkernel.c was not built: bash scripts/setup.sh needs gcc"


@compiled
def test_the_compiled_switching_decides_as_the_numpy_one_to_the_last_bit():
    from hbexu.contact.pairs import switching, switching_numpy

    rng = np.random.default_rng(3)
    for case in range(200):
        n = int(rng.integers(0, 60))
        gaps = rng.normal(0.02, 0.03, n)
        margins = rng.choice([0.008, 0.02], n)
        closing = rng.normal(0.0, 5.0, n) if case % 3 else None
        initial = rng.random(n) < 0.1 if case % 4 == 0 else None
        active = rng.random(n) < 0.3
        if case % 10 == 5 and n:
            gaps[rng.integers(0, n)] = np.nan  # a broken state decides as numpy does (NaN propagates)
        if case % 10 == 7 and n and closing is not None:
            closing[rng.integers(0, n)] = np.nan
        if case % 7 == 0:
            active = switching_numpy(gaps, margins, closing, 2e-3, initial, active)[0]  # nothing to switch
        compiled_result, numpy_result = switching(gaps, margins, closing, 2e-3, initial, active), \
            switching_numpy(gaps, margins, closing, 2e-3, initial, active)
        np.testing.assert_array_equal(compiled_result[0], numpy_result[0])
        np.testing.assert_array_equal(compiled_result[1:3], numpy_result[1:3])  # NaN where numpy has NaN
        assert compiled_result[3] is numpy_result[3]


@compiled
def test_the_compiled_switching_names_the_array_it_cannot_take():
    kernel = gap_kernel()
    gaps, flags = np.zeros(4), np.zeros(4, dtype=bool)
    with pytest.raises(ValueError, match="margins has 3 items, gaps 4"):
        kernel.switching(gaps, np.zeros(3), None, 1e-3, None, flags, np.empty(4, dtype=bool))
    with pytest.raises(TypeError, match="active must be a bool array"):
        kernel.switching(gaps, gaps, None, 1e-3, None, gaps, np.empty(4, dtype=bool))
    with pytest.raises(TypeError, match="wanted must be a C-contiguous writable array"):
        kernel.switching(gaps, gaps, gaps, 1e-3, flags, flags, flags[::-1])


@compiled
def test_the_compiled_strike_check_finds_the_numpy_frequency(van_pairs):
    """The highest design frequency of the pairs that strike (switched on, closing faster than a speed, touching
    within a time at it), compiled and in numpy, over random switching states of the pedestrian-van pairs."""
    mbs, pairs, _ = van_pairs
    rng = np.random.default_rng(5)
    saved = pairs._active.copy(), pairs._closing, pairs._gaps
    try:
        for case in range(100):
            pairs._active = rng.random(pairs.count) < 0.05
            pairs._closing = rng.normal(0.0, 3.0, pairs.count)
            pairs._gaps = rng.normal(0.005, 0.01, pairs.count)
            for speed, within in ((0.5, 2e-3), (0.5, np.inf), (10.0, 1e-3)):
                assert pairs.striking_frequency_rad_s(speed, within) == \
                    pairs.striking_frequency_numpy_rad_s(speed, within)
        assert pairs.striking_frequency_rad_s(0.5, 2e-3) > 0  # the cases above do strike
    finally:
        pairs._active, pairs._closing, pairs._gaps = saved
    with pytest.raises(ValueError, match="closing has 3 items, active 4"):
        gap_kernel().striking(np.zeros(4, dtype=bool), np.zeros(3), np.zeros(4), np.zeros(4), 0.5, 1e-3)


@compiled
def test_an_impact_runs_the_same_with_either_gap_path(monkeypatch):
    """The validation impact through the van's strike and the head's (0.12 s) with the compiled gaps and with the
    numpy path: the same switchings, and every channel of the body the same to the last bit.

    The two paths may hand a pair a different object of its pool, and Exudyn adds the objects' forces on the van
    in object order: on exudynCPPfast the van's acceleration then differs at 1e-19 m/s^2, which the van's
    balance (mass times acceleration) turns into up to 2e-12 N (measured) of the summed contact force on the
    body, whose peak is kilonewtons."""
    from hbexu.scenarios.impact import simulate_pedestrian_van
    from hbexu.scenarios.pedestrian_van import ImpactConfig

    config = ImpactConfig().replace(solver={"end_time_s": 0.12})
    compiled_run = simulate_pedestrian_van(config)
    monkeypatch.setattr(pairs_module, "_gapkernel", None)
    numpy_run = simulate_pedestrian_van(config)
    assert compiled_run.channels.keys() == numpy_run.channels.keys()
    assert compiled_run.metrics["contact_switchings"] == numpy_run.metrics["contact_switchings"]
    for name, channel in compiled_run.channels.items():
        if name == "body_contact_force_global":
            np.testing.assert_allclose(channel.values, numpy_run.channels[name].values, rtol=0,
                                       atol=1e-12 * np.abs(channel.values).max(), err_msg=name)
        else:
            np.testing.assert_array_equal(channel.values, numpy_run.channels[name].values, err_msg=name)
    assert compiled_run.metrics["head_acceleration_peak_cfc1000_g"] > 100  # the head has struck the van


@compiled
def test_the_compiled_energies_equal_numpys_to_rounding():
    """The body's energies and speeds between two chunks (StepRecorder.energies_J), compiled against numpy, in
    random states: moved, turned by up to 3 rad, with random velocities and spins."""
    import exudyn as exu

    from hbexu.scenarios.pedestrian_van import ImpactConfig, build_pedestrian_van

    container = exu.SystemContainer()
    mbs = container.AddSystem()
    recorder = build_pedestrian_van(mbs, ImpactConfig()).recorder
    mbs.Assemble()
    rng = np.random.default_rng(11)
    for _ in range(20):
        _set_state(mbs, recorder.pairs, rng, 3.0)
        mbs.systemData.SetODE2Coordinates_t(rng.normal(scale=5.0, size=mbs.systemData.ODE2Size()).tolist())
        compiled_values = recorder.energies_J(mbs)
        np.testing.assert_allclose(compiled_values, recorder.energies_numpy(), rtol=1e-14)
        assert compiled_values[0] > 0 and compiled_values[2] >= compiled_values[3] > 0
    mbs.Reset()


@compiled
def test_the_compiled_energies_refuse_what_they_cannot_use():
    kernel = gap_kernel()
    q, rows = np.zeros((3, 6)), np.array([0, 2], dtype=np.int64)
    with pytest.raises(IndexError, match="energies: row 3 of 3 nodes"):
        kernel.energies(q, q, np.array([0, 3], dtype=np.int64), np.ones(2), np.zeros((2, 3, 3)), 9.81)
    with pytest.raises(ValueError, match=r"energies: q_t has 12 numbers, q 18; mass 1 and inertia 2 for 2 rows"):
        kernel.energies(q, np.zeros((2, 6)), rows, np.ones(1), np.zeros((2, 3, 3)), 9.81)
    with pytest.raises(TypeError, match="energies: rows must be a int64 array"):
        kernel.energies(q, q, rows.astype(np.int32), np.ones(2), np.zeros((2, 3, 3)), 9.81)
