"""The disk cache (hbexu.cache) of settled stances and contact-law fits: read back equal to the last bit, in another process too;
a new key for new inputs, constants or code; damaged, foreign and unwritable entries warned about and
computed, never used."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import scipy

import hbexu.connectors.hold
import hbexu.scenarios.settling as settling
from disk import fill, tmpfs
from hbexu.cache import CACHE_DIR_VARIABLE, CacheWarning, cache_key
from hbexu.errors import HbexuInputError
from hbexu.scenarios.pedestrian_van import ImpactConfig

CONFIG = ImpactConfig()
ARGUMENTS = (CONFIG.pedestrian.stature_m, CONFIG.pedestrian.mass_kg, CONFIG.pedestrian.stance, CONFIG.formulation,
             CONFIG.solver.solver, CONFIG.solver.time_step_s, CONFIG.contact.friction_shoe_road,
             CONFIG.contact.restitution_foot_road, CONFIG.contact.friction_regularisation_m_s)


def same_stance(a: settling.SettledStance, b: settling.SettledStance) -> bool:
    """Every field equal to the last bit, in the same order."""
    return (list(a.poses) == list(b.poses)
            and all(np.array_equal(a.poses[n].position_m, b.poses[n].position_m)
                    and np.array_equal(a.poses[n].rotation, b.poses[n].rotation) for n in a.poses)
            and list(a.contact_data.items()) == list(b.contact_data.items())
            and (a.settling_time_s, a.road_force_N, a.weight_N, a.max_speed_m_s)
            == (b.settling_time_s, b.road_force_N, b.weight_N, b.max_speed_m_s)
            and np.array_equal(a.support_rest.position_m, b.support_rest.position_m)
            and np.array_equal(a.support_rest.rotation, b.support_rest.rotation))


@pytest.fixture(scope="module")
def settled():
    """The validation subject's stance, settled by the real run."""
    return settling._settle_run(*ARGUMENTS)


@pytest.fixture
def runs(monkeypatch, settled):
    """Count the settling runs; each returns the real stance at once."""
    calls = []
    monkeypatch.setattr(settling, "_settle_run", lambda *arguments: (calls.append(arguments), settled)[1])
    settling.settle.cache_clear()  # the in-process cache would answer first
    yield calls
    settling.settle.cache_clear()


def entries(folder, kind=settling.CACHE_KIND):
    """The cache entries of one kind in ``folder``."""
    return sorted((folder / kind).glob("*.npz"))


def test_a_stored_stance_is_read_back_bit_for_bit_in_another_process(tmp_path, monkeypatch, settled):
    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(tmp_path))
    settling.settle.cache_clear()
    try:
        first = settling.settle(*ARGUMENTS)  # the real run, stored
    finally:
        settling.settle.cache_clear()
    assert same_stance(first, settled)
    assert len(entries(tmp_path)) == 1
    # a new process may not settle: it reads the entry (the key is the same in every process)
    script = ("import sys, numpy as np\n"
              "import hbexu.scenarios.settling as s\n"
              "from test_disk_cache import ARGUMENTS\n"
              "def refuse(*a): raise SystemExit('settled again: the cache was not used')\n"
              "s._settle_run = refuse\n"
              "st = s.settle(*ARGUMENTS)\n"
              "np.save(sys.argv[1], np.array([p.position_m for p in st.poses.values()]))\n")
    out = tmp_path / "positions.npy"
    done = subprocess.run([sys.executable, "-c", script, str(out)], capture_output=True, text=True,
                          env={**os.environ, CACHE_DIR_VARIABLE: str(tmp_path), "PYTHONPATH": str(Path(__file__).parent)})
    assert done.returncode == 0, done.stderr
    assert np.array_equal(np.load(out), np.array([p.position_m for p in settled.poses.values()]))


def test_new_inputs_or_constants_are_new_keys(tmp_path, monkeypatch, runs):
    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(tmp_path))
    settling.settle(*ARGUMENTS)
    settling.settle.cache_clear()
    settling.settle(*ARGUMENTS)
    assert len(runs) == 1 and len(entries(tmp_path)) == 1  # the second came from disk
    settling.settle(1.6, *ARGUMENTS[1:])
    monkeypatch.setattr(hbexu.connectors.hold, "HOLD_STIFFNESS_NM_PER_RAD", 2.0e4)  # as a script would change it
    settling.settle.cache_clear()
    settling.settle(*ARGUMENTS)
    assert len(runs) == 3 and len(entries(tmp_path)) == 3


def test_the_key_holds_the_code_fingerprint(monkeypatch):
    import hbexu.cache

    key = cache_key("settled-stance", "inputs")
    hbexu.cache.code_fingerprint.cache_clear()
    monkeypatch.setattr(hbexu.cache.np, "__version__", "0.0-other")
    try:
        assert cache_key("settled-stance", "inputs") != key
    finally:
        hbexu.cache.code_fingerprint.cache_clear()


@pytest.mark.parametrize("damage", ["garbage", "truncated", "other key", "not finite", "array missing", "shapes",
                                    "pickled object"])
def test_a_damaged_or_foreign_entry_is_warned_about_and_replaced(tmp_path, monkeypatch, runs, settled, damage):
    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(tmp_path))
    settling.settle(*ARGUMENTS)
    settling.settle.cache_clear()
    (entry,) = entries(tmp_path)
    data = entry.read_bytes()
    stored = dict(np.load(entry))
    if damage == "garbage":
        entry.write_bytes(b"\x00not a zip" * 100)
    elif damage == "truncated":
        entry.write_bytes(data[: len(data) // 2])
    else:
        if damage == "other key":
            stored["cache_key"] = np.array("settled-stance\nsomething else")
        elif damage == "not finite":
            stored["positions_m"][3, 2] = np.nan
        elif damage == "array missing":
            del stored["rotations"]
        elif damage == "pickled object":  # a hostile file: loading it must not unpickle (run) anything
            stored["segments"] = np.array([{"code": "x"}] * len(stored["segments"]), dtype=object)
        else:
            stored["rotations"] = stored["rotations"][:, :2]
        np.savez(entry, **stored)
    with pytest.warns(CacheWarning, match="ignored"):
        again = settling.settle(*ARGUMENTS)
    assert len(runs) == 2 and same_stance(again, settled)  # settled again, not read
    settling.settle.cache_clear()
    assert same_stance(settling.settle(*ARGUMENTS), settled) and len(runs) == 2  # the entry was replaced


def test_no_cache_when_the_folder_variable_is_empty(tmp_path, monkeypatch, runs):
    monkeypatch.setenv(CACHE_DIR_VARIABLE, "")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setenv("HOME", str(tmp_path))
    settling.settle(*ARGUMENTS)
    settling.settle.cache_clear()
    settling.settle(*ARGUMENTS)
    assert len(runs) == 2 and not list(tmp_path.rglob("*.npz"))


def test_a_file_as_the_cache_folder_is_an_error_naming_it(tmp_path, monkeypatch, runs):
    file = tmp_path / "a_file"
    file.write_text("x")
    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(file))
    with pytest.raises(HbexuInputError, match=f"{CACHE_DIR_VARIABLE}=.*a_file.* is a file"):
        settling.settle(*ARGUMENTS)


@pytest.mark.parametrize("disk", ["full", "read-only"])
def test_an_unwritable_cache_is_warned_about_once_and_the_values_computed(tmp_path, monkeypatch, runs, settled,
                                                                            disk):
    import warnings

    import hbexu.cache

    monkeypatch.setattr(hbexu.cache, "_UNWRITABLE", set())
    with tmpfs(tmp_path / disk, "1m") as folder:
        if disk == "full":
            fill(folder)
        else:
            subprocess.run(["mount", "-o", "remount,ro", str(folder)], check=True)
        monkeypatch.setenv(CACHE_DIR_VARIABLE, str(folder / "cache"))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            stance = settling.settle(*ARGUMENTS)
            settling.settle(1.6, *ARGUMENTS[1:])  # a second entry: not warned about again
        messages = [str(w.message) for w in caught if w.category is CacheWarning]
        assert len(messages) == 1 and "cannot write the cache entry" in messages[0], messages
        assert same_stance(stance, settled) and not list(folder.rglob("*.npz")) and len(runs) == 2


# contact-law fits ------------------------------------------------------------------------------------------
def fresh_fit(curve, max_layers=3):
    """The fit of ``curve`` through the disk-cached path, the in-process cache emptied first."""
    import hbexu.contact.laws as laws

    laws._fit_of_values.cache_clear()
    return laws._fit_of_values(curve.penetration_m.tobytes(), curve.force_N.tobytes(), max_layers)


def test_a_stored_fit_is_read_back_bit_for_bit(tmp_path, monkeypatch):
    import hbexu.contact.laws as laws
    from hbexu.contact.body import segment_curve

    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(tmp_path))
    curve = laws.in_series([segment_curve("thorax"), laws.linear_curve("a structure", 3.0e5)])
    computed = fresh_fit(curve)
    assert computed == laws.fit_layers(curve) and len(entries(tmp_path, laws.FIT_CACHE_KIND)) == 1

    def refuse(*arguments):
        raise AssertionError("fitted again: the stored fit was not used")

    monkeypatch.setattr(laws, "fit_layers", refuse)
    assert fresh_fit(curve) == computed  # layers and error equal to the last bit
    laws._fit_of_values.cache_clear()


@pytest.mark.parametrize("damage", ["garbage", "negative stiffness", "shapes", "error missing"])
def test_a_damaged_fit_entry_is_warned_about_and_fitted_again(tmp_path, monkeypatch, damage):
    import hbexu.contact.laws as laws
    from hbexu.contact.body import segment_curve

    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(tmp_path))
    curve = laws.in_series([segment_curve("head"), laws.linear_curve("a structure", 1.0e6)])
    computed = fresh_fit(curve)
    (entry,) = entries(tmp_path, laws.FIT_CACHE_KIND)
    stored = dict(np.load(entry))
    if damage == "garbage":
        entry.write_bytes(b"PK\x03\x04 not a zip")
    else:
        if damage == "negative stiffness":
            stored["layers"][0, 1] = -1.0
        elif damage == "shapes":
            stored["layers"] = stored["layers"][:, :2]
        else:
            del stored["fit_error"]
        np.savez(entry, **stored)
    with pytest.warns(CacheWarning, match="ignored"):
        assert fresh_fit(curve) == computed
    laws._fit_of_values.cache_clear()


def test_a_process_with_its_fits_and_stance_stored_does_not_import_scipy(tmp_path):
    """The point of the stored fits and stance: a later run imports neither scipy.optimize (the fits' nnls)
    nor any other scipy package, not even scipy itself (the filter and the rotations are numpy's; the cache key
    and results.json read scipy's version from its version file)."""
    script = ("import sys\n"
              "from hbexu.cli import main\n"
              "assert main(['simulate', 'pedestrian-van', '--end-time', '0.05', '--quiet', '--out', sys.argv[1]]) == 0\n"
              "print('scipy modules:', *sorted(m for m in sys.modules if m == 'scipy' or m.startswith('scipy.') and m.count('.') == 1))\n")
    environment = {**os.environ, CACHE_DIR_VARIABLE: str(tmp_path / "cache")}
    runs = [subprocess.run([sys.executable, "-c", script, str(tmp_path / f"run{i}")], capture_output=True, text=True,
                           env=environment) for i in range(2)]
    assert all(run.returncode == 0 for run in runs), [run.stderr for run in runs]
    first, second = (set(run.stdout.splitlines()[-1].split()[2:]) for run in runs)
    assert "scipy.optimize" in first  # computed: the fits need nnls
    assert not second, second
    versions = json.loads((tmp_path / "run1" / "results.json").read_text())["versions"]
    assert versions["scipy"] == scipy.__version__  # the version file's version is the package's


def test_a_read_only_cache_filled_before_is_read(tmp_path, monkeypatch, runs, settled):
    """A cluster's jobs can share a cache that one job filled and that is mounted read-only for the others."""
    import warnings

    with tmpfs(tmp_path / "shared", "1m") as folder:
        monkeypatch.setenv(CACHE_DIR_VARIABLE, str(folder / "cache"))
        settling.settle(*ARGUMENTS)
        subprocess.run(["mount", "-o", "remount,ro", str(folder)], check=True)
        settling.settle.cache_clear()
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # no warning at all
            stance = settling.settle(*ARGUMENTS)
        assert same_stance(stance, settled) and len(runs) == 1


def test_the_cache_keeps_the_most_recently_used_entries_of_a_kind(tmp_path, monkeypatch):
    """An uncertainty study stores a stance and about 100 fits a case that no later case uses: each kind keeps
    only its MAX_ENTRIES_PER_KIND most recently used entries (a read counts as a use)."""
    import time

    import hbexu.cache as cache

    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(tmp_path))
    monkeypatch.setattr(cache, "MAX_ENTRIES_PER_KIND", 3)
    monkeypatch.setattr(cache, "PRUNE_EVERY", 1)
    keys = [cache.cache_key("test-kind", f"entry {i}") for i in range(5)]
    for i, key in enumerate(keys[:3]):
        cache.store_arrays(key, {"value": np.array(float(i))})
        time.sleep(0.01)  # distinct modification times
    assert cache.load_arrays(keys[0]) is not None  # entry 0 used again: now the most recently used
    time.sleep(0.01)
    for key in keys[3:]:
        cache.store_arrays(key, {"value": np.array(1.0)})
        time.sleep(0.01)
    assert len(list((tmp_path / "test-kind").glob("*.npz"))) == 3
    assert [i for i, key in enumerate(keys) if cache.load_arrays(key) is not None] == [0, 3, 4]


def test_pruning_deletes_the_temporary_files_of_killed_writers(tmp_path):
    """A store killed between writing its temporary file and renaming it leaves ``.<entry>.<random>.tmp``, one
    killed while computing its entry ``<entry>.lock``: pruning deletes those older than ORPHAN_AGE_S, not a
    younger one (a store may be writing it now), and no entry."""
    import time

    import hbexu.cache as cache

    folder = tmp_path / "test-kind"
    folder.mkdir()
    entry, old, young = folder / "a.npz", folder / ".b.npz.x1.tmp", folder / ".c.npz.x2.tmp"
    old_lock, young_lock = folder / "d.lock", folder / "e.lock"
    for path in (entry, old, young, old_lock, young_lock):
        path.write_bytes(b"x")
    past = time.time() - cache.ORPHAN_AGE_S - 10
    for path in (old, entry, old_lock):
        os.utime(path, (past, past))
    assert cache.prune(folder, keep=5) == 2
    assert sorted(p.name for p in folder.iterdir()) == [".c.npz.x2.tmp", "a.npz", "e.lock"]


#: a process asking for one entry (its computation logs itself and takes a second) once the file "go" exists
LOCK_CHILD = """
import sys, time
from pathlib import Path
import numpy as np
from hbexu import cache
folder = Path(sys.argv[1])
def compute():
    with open(folder / "log", "a") as log:
        log.write("computed\\n")
    time.sleep(1.0)
    return np.arange(3.0)
while not (folder / "go").exists():
    time.sleep(0.001)
print(cache.cached("lock-test", "one", compute, lambda v: {"v": v}, lambda a: a["v"], wait_for_others=True).tolist())
"""


def test_two_processes_asking_for_the_same_entry_compute_it_once(tmp_path):
    """Both ask at the same moment: one computes, the other waits for it and reads its entry (a study's workers
    all settle the same subject when they start); no lock file is left."""
    env = {**os.environ, CACHE_DIR_VARIABLE: str(tmp_path / "cache")}
    children = [subprocess.Popen([sys.executable, "-c", LOCK_CHILD, str(tmp_path)], env=env, stdout=subprocess.PIPE,
                                 text=True) for _ in range(2)]
    time.sleep(1.0)  # both started, importing or polling
    (tmp_path / "go").touch()
    outputs = [child.communicate(timeout=120)[0] for child in children]
    assert [child.returncode for child in children] == [0, 0]
    assert [out.strip() for out in outputs] == ["[0.0, 1.0, 2.0]"] * 2
    assert (tmp_path / "log").read_text() == "computed\n"
    assert not list((tmp_path / "cache").rglob("*.lock"))


def entry_lock_path(folder: Path, kind: str, inputs: str) -> Path:
    import hbexu.cache as cache

    return cache._entry_path(folder, cache_key(kind, inputs)).with_suffix(".lock")


def test_a_lock_left_by_a_killed_process_does_not_hold_up_the_next(tmp_path, monkeypatch):
    import hbexu.cache as cache

    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(tmp_path))
    lock = entry_lock_path(tmp_path, "lock-test", "left")
    lock.parent.mkdir(parents=True)
    lock.write_text("")  # nobody holds it: the kernel released the killed holder's lock
    started = time.monotonic()
    value = cache.cached("lock-test", "left", lambda: np.ones(2), lambda v: {"v": v}, lambda a: a["v"],
                         wait_for_others=True)
    assert np.array_equal(value, np.ones(2)) and time.monotonic() - started < 0.5 and not lock.exists()


#: a process that takes the lock of an entry and then computes for a minute (killed before it stores)
HOLDING_CHILD = """
import sys, time
from pathlib import Path
import numpy as np
from hbexu import cache
def compute():
    Path(sys.argv[1]).touch()
    time.sleep(60.0)
    return np.zeros(1)
cache.cached("lock-test", "killed", compute, lambda v: {"v": v}, lambda a: a["v"], wait_for_others=True)
"""


def test_a_process_killed_while_it_computes_holds_nobody_up(tmp_path, monkeypatch):
    """SIGKILL while the entry is computed: the kernel releases the lock, the next process computes at once."""
    import hbexu.cache as cache

    cache_dir, computing = tmp_path / "cache", tmp_path / "computing"
    child = subprocess.Popen([sys.executable, "-c", HOLDING_CHILD, str(computing)],
                             env={**os.environ, CACHE_DIR_VARIABLE: str(cache_dir)})
    try:
        deadline = time.monotonic() + 60
        while not computing.exists():
            assert child.poll() is None and time.monotonic() < deadline
            time.sleep(0.01)
        assert entry_lock_path(cache_dir, "lock-test", "killed").exists()  # held now
    finally:
        child.kill()
        child.wait()
    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(cache_dir))
    started = time.monotonic()
    value = cache.cached("lock-test", "killed", lambda: np.ones(1), lambda v: {"v": v}, lambda a: a["v"],
                         wait_for_others=True)
    assert np.array_equal(value, np.ones(1)) and time.monotonic() - started < 1.0


def test_a_computation_held_up_beyond_the_wait_is_done_again(tmp_path, monkeypatch):
    """A holder that takes longer than LOCK_WAIT_S (stopped, not killed): the next one computes the value itself
    and leaves the holder's lock file alone."""
    import fcntl

    import hbexu.cache as cache

    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(tmp_path))
    monkeypatch.setattr(cache, "LOCK_WAIT_S", 0.1)
    lock = entry_lock_path(tmp_path, "lock-test", "held")
    lock.parent.mkdir(parents=True)
    with open(lock, "a") as holder:
        fcntl.flock(holder, fcntl.LOCK_EX)
        started = time.monotonic()
        value = cache.cached("lock-test", "held", lambda: np.zeros(2), lambda v: {"v": v}, lambda a: a["v"],
                             wait_for_others=True)
        assert np.array_equal(value, np.zeros(2)) and 0.1 <= time.monotonic() - started < 1.0
        assert lock.exists()
    assert np.array_equal(cache.load_arrays(cache_key("lock-test", "held"))["v"], np.zeros(2))


def test_every_kind_of_stored_array_is_read_back_as_numpy_writes_and_reads_it(tmp_path, monkeypatch):
    """Plain arrays are read straight from the entry's archive (not through np.load, 4 x slower): the same dtype,
    shape, memory order and values as np.load gives, as writable copies; any other layout (a structured array)
    goes through np.load."""
    import hbexu.cache as cache

    monkeypatch.setenv(CACHE_DIR_VARIABLE, str(tmp_path))
    rng = np.random.default_rng(7)
    plain = {"scalar": np.array(0.1 + 0.2), "layers": rng.normal(size=(2, 3)), "rotations": rng.normal(size=(15, 3, 3)),
             "sizes": np.arange(-3, 4, dtype=np.int64), "names": np.array(["head", "left_lower_leg", ""]),
             "flags": np.array([True, False, True]), "fortran": np.asfortranarray(rng.normal(size=(4, 5))),
             "empty": np.zeros((0, 3)), "tiny": np.array([5e-324, -0.0, np.inf, np.nan])}
    other = {"structured": np.array([(1.0, 2)], dtype=[("a", "<f8"), ("b", "<i8")])}
    expected, keys = {}, {}
    for name, arrays in (("plain", plain), ("other", other)):
        keys[name] = cache_key("read-test", name)
        with np.load(cache.store_arrays(keys[name], arrays), allow_pickle=False) as stored:
            expected[name] = {array: stored[array] for array in stored.files if array != cache.KEY_ENTRY}
    numpy_load = np.load

    def plain_not_through_numpy(path, *arguments, **options):
        loaded = numpy_load(path, *arguments, **options)
        assert "structured" in loaded.files, "a plain entry went through np.load"
        return loaded

    monkeypatch.setattr(cache.np, "load", plain_not_through_numpy)
    for name in ("plain", "other"):
        read = cache.load_arrays(keys[name])
        assert set(read) == set(expected[name])
        for array, value in expected[name].items():
            got = read[array]
            assert got.dtype == value.dtype and got.shape == value.shape, array
            assert got.flags.f_contiguous == value.flags.f_contiguous and got.flags.writeable, array
            assert got.tobytes(order="A") == value.tobytes(order="A"), array  # to the last bit, NaN and -0.0 too


def test_scipys_version_is_read_from_its_version_file_and_else_from_scipy(monkeypatch, tmp_path):
    import importlib.util

    from hbexu.versions import scipy_version

    assert scipy_version() == scipy.__version__
    elsewhere = importlib.util.spec_from_file_location("scipy", tmp_path / "__init__.py",
                                                       submodule_search_locations=[str(tmp_path)])
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: elsewhere)  # a scipy without version.py
    assert scipy_version() == scipy.__version__
    (tmp_path / "version.py").write_text('"""x"""\nversion = "9.8.7"\nfull_version = version\n')
    assert scipy_version() == "9.8.7"
