"""ISO-MME export of a simulation and the rating of a simulation against test curves."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hbexu import HbexuInputError
from hbexu.analysis import read_isomme
from hbexu.exchange import compare_with_test, export_isomme
from hbexu.results import read_results, write_results
from hbexu.scenarios.impact import output_channels, result_document, simulate_pedestrian_van
from hbexu.scenarios.pedestrian_van import ImpactConfig
from hbexu.units import STANDARD_GRAVITY_M_S2


@pytest.fixture(scope="module")
def result_dir(tmp_path_factory):
    result = simulate_pedestrian_van(ImpactConfig().replace(solver={"end_time_s": 0.12}))
    out = tmp_path_factory.mktemp("exchange") / "run"
    return write_results(out, result_document(result), output_channels(result), result.poses)


def test_export_writes_human_model_channel_codes_and_values(result_dir, tmp_path):
    path = export_isomme(result_dir, tmp_path / "mme")
    test = read_isomme(path)
    assert "D0HEAD0000VHACRA" in test.codes and "D0HEAD0000VHACX0" in test.codes
    assert "10VEHC000000VEX0" in test.codes
    for code in ("D0NECKUP00VHFOZA", "D0NECKUP00VHMOYB", "D0NECKLO00VHFOXA", "D0HEAD0000VHAVXA", "D0CHST0000VHACXC",
                 "D0PELV0000VHACRA", "D0KNEELE00VHMOXB", "D0KNEERI00VHFOYB", "D0LUSP0000VHMOYB"):
        assert code in test.codes, code
    results, channels = read_results(result_dir)
    # the exported resultant is the resultant of the J211 components filtered at CFC 1000, as a test lab forms it;
    # the validation resultant filters the global components: the head turns little within the filter's memory
    np.testing.assert_allclose(test.channel("D0HEAD0000VHACRA").values,
                               np.linalg.norm(channels["head_acceleration_j211_cfc1000_g"].values, axis=1), rtol=1e-12)
    np.testing.assert_allclose(test.channel("D0HEAD0000VHACRA").values,
                               channels["head_acceleration_cfc1000_resultant_g"].values, rtol=0, atol=0.05)
    np.testing.assert_allclose(test.channel("D0HEAD0000VHACX0").values,
                               channels["head_acceleration_j211"].values[:, 0] / STANDARD_GRAVITY_M_S2, rtol=1e-12)
    assert all(len(code) == 16 for code in test.codes)
    zero = results["time_zero"]
    for entry in test.channels:
        assert entry.channel.time_s[0] == pytest.approx(-zero["simulation_time_s"], abs=1e-12), entry.code
        assert dict(entry.header)["Comments"].endswith("time from T0 (first vehicle contact)")


def test_every_exported_channel_round_trips_and_the_comment_is_valid(result_dir, tmp_path):
    """Every channel written reads back with its code, unit, filter class, first-sample time and values; the test
    comment is one complete line that points to the configuration file, which is valid JSON."""
    from hbexu.exchange import CONFIGURATION_FILE, simulation_isomme_channels

    _, channels = read_results(result_dir)
    written = simulation_isomme_channels(channels)
    test = read_isomme(export_isomme(result_dir, tmp_path / "mme.zip"))
    assert len(test.channels) == len(written) > 50
    for original, read in zip(written, test.channels):
        assert read.code == original.code
        assert read.channel.unit == original.channel.unit
        assert read.cfc == original.cfc and dict(read.header)["Channel frequency class"] == (
            None if original.cfc is None else str(original.cfc))
        np.testing.assert_array_equal(read.channel.values, original.channel.values)
        np.testing.assert_allclose(read.channel.time_s, original.channel.time_s, rtol=0, atol=1e-12)
    comment = test.info("Comments")
    assert CONFIGURATION_FILE in comment and "first vehicle contact" in comment
    assert test.info(".Time zero").startswith("first vehicle contact")
    folder = export_isomme(result_dir, tmp_path / "folder")
    stored = json.loads((folder / CONFIGURATION_FILE).read_text())
    assert stored["configuration"] == read_results(result_dir)[0]["configuration"]
    assert stored["time_zero"]["simulation_time_s"] == float(test.info(".Time zero simulation time"))


def test_compare_takes_a_real_tests_j211_head_channels_like_with_like(result_dir, tmp_path):
    """A laboratory's test (its own codes and units: Hybrid III, m/s^2) holding the J211 head acceleration
    components and their resultant at CFC 1000: each is rated against the same component of the simulation, in the
    head's frame and filtered alike; the same curves with x and y exchanged rate lower on x and y only."""
    from hbexu.analysis import Channel, IsoMmeChannel, write_isomme

    test = read_isomme(export_isomme(result_dir, tmp_path / "own"))

    def lab_test(path, swap):
        entries = []
        for direction in "XYZR":
            source = {"X": "Y", "Y": "X"}.get(direction, direction) if swap else direction
            channel = test.channel(f"D0HEAD0000VHAC{source}A")
            entries.append(IsoMmeChannel(f"11HEAD0000H3AC{direction}A", Channel(
                f"HEAD ACCELERATION {direction}", "m/s**2", channel.time_s, channel.values * STANDARD_GRAVITY_M_S2)))
        return write_isomme(path, "LAB1", entries)

    same = compare_with_test(result_dir, lab_test(tmp_path / "lab", swap=False))
    assert same["test_code"] == "11HEAD0000H3ACRA" and same["overall"] == pytest.approx(1.0)
    assert sorted(same["components"]) == ["11HEAD0000H3ACXA", "11HEAD0000H3ACYA", "11HEAD0000H3ACZA"]
    assert all(c["overall"] == pytest.approx(1.0) for c in same["components"].values())
    assert "head_acceleration_j211 X, head SAE J211 frame, CFC 1000" == same["components"]["11HEAD0000H3ACXA"][
        "simulation_channel"]
    swapped = compare_with_test(result_dir, lab_test(tmp_path / "swapped", swap=True))
    assert swapped["components"]["11HEAD0000H3ACXA"]["overall"] < 0.9
    assert swapped["components"]["11HEAD0000H3ACZA"]["overall"] == pytest.approx(1.0)
    neck = compare_with_test(result_dir, tmp_path / "own", code="D0NECKUP00VHFOZA")
    assert neck["overall"] == pytest.approx(1.0) and neck["components"] == {}
    with pytest.raises(HbexuInputError, match="simulates no channel"):
        compare_with_test(result_dir, _foreign(tmp_path), code="11FEMRLE00H3FOZB")


def _foreign(tmp_path):
    from hbexu.analysis import Channel, IsoMmeChannel, write_isomme

    return write_isomme(tmp_path / "femur", "F1", [IsoMmeChannel("11FEMRLE00H3FOZB", Channel(
        "FEMUR", "N", np.arange(10) * 1e-4, np.zeros(10)))])


def test_rating_against_itself_is_one_and_falls_for_a_scaled_or_shifted_test(result_dir, tmp_path):
    _, channels = read_results(result_dir)
    simulated = channels["head_acceleration_cfc1000_resultant_g"]
    same = compare_with_test(result_dir, export_isomme(result_dir, tmp_path / "self"))
    assert same["overall"] == pytest.approx(1.0) and same["grade"] == "excellent"
    assert json.loads((result_dir / "comparison.json").read_text())["overall"] == same["overall"]
    scaled = tmp_path / "scaled.csv"
    np.savetxt(scaled, np.column_stack([simulated.time_s, 0.5 * simulated.values]), delimiter=",",
               header="time_s,head_g")
    scaled_rating = compare_with_test(result_dir, scaled)
    assert scaled_rating["magnitude"] < 0.5 and scaled_rating["overall"] < same["overall"]
    shifted = tmp_path / "shifted.csv"
    np.savetxt(shifted, np.column_stack([simulated.time_s + 0.01, simulated.values]), delimiter=",")
    assert compare_with_test(result_dir, shifted)["phase"] < 1.0


def test_bad_test_file_is_a_clear_error(result_dir, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,a,b\n0,1,2\n1,2,3\n")
    with pytest.raises(HbexuInputError, match="expected two columns"):
        compare_with_test(result_dir, bad)
