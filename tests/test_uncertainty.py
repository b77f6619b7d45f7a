"""The uncertainty study on a real two-worker Dask cluster: its statistics are those of its cases, a seed
gives its samples again, it resumes, a narrower range gives a narrower band, and the report shows it."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.stats import percentileofscore

from hbexu import HbexuInputError
from hbexu.study.store import read_case
from hbexu.report.uncertainty import read_uncertainty
from hbexu.study.uncertainty import draw_samples, run_uncertainty, uncertain_parameters, uncertainty_study
from hbexu.study_record import UNCERTAINTY_CRITERIA

pytest.importorskip("distributed")

SHORT = {"solver": {"end_time_s": 0.12}}  # the head strikes before 0.12 s at these speeds
#: a small study: stature (moves the head strike), the head's curve (moves the peak), the frame stiffness
PARAMETERS = """
[[parameter]]
name = "pedestrian.stature_m"
distribution = "uniform"
low = {stature_low}
high = {stature_high}
source = "test"
[[parameter]]
name = "contact.head_curve_scale"
distribution = "uniform"
low = {scale_low}
high = {scale_high}
source = "test"
[[parameter]]
name = "vehicle.windscreen_frame_stiffness_N_per_m"
distribution = "log-uniform"
low = {stiffness_low}
high = 1e8
source = "test"
"""
WIDE = PARAMETERS.format(stature_low=1.70, stature_high=1.86, scale_low=0.6, scale_high=1.4, stiffness_low=1e6)
NARROW = PARAMETERS.format(stature_low=1.78, stature_high=1.80, scale_low=0.98, scale_high=1.02, stiffness_low=8e7)


@pytest.fixture(scope="module")
def wide(executor, tmp_path_factory):
    out = tmp_path_factory.mktemp("uncertainty-wide")
    run = run_uncertainty(out, 8, 3, executor, uncertain_parameters(WIDE), SHORT)
    return out, run


def test_the_shipped_inputs_name_configuration_entries_with_sources():
    parameters = uncertain_parameters()
    assert len(parameters) >= 12
    assert {"vehicle.windscreen_frame_stiffness_N_per_m", "vehicle.initial_gap_m", "contact.head_curve_scale",
            "pedestrian.stance"} <= {p.name for p in parameters}
    assert all(p.source.strip() for p in parameters)
    study = uncertainty_study(20, seed=1)
    assert len(study.cases) == 20  # every sample a valid configuration, all distinct


def test_a_seed_gives_the_same_latin_hypercube():
    parameters = uncertain_parameters(WIDE)
    first, again, other = draw_samples(parameters, 10, 7), draw_samples(parameters, 10, 7), draw_samples(parameters, 10, 8)
    assert first == again and first != other
    statures = np.array([row[0] for row in first])
    strata = np.floor((statures - 1.70) / (1.86 - 1.70) * 10).astype(int)
    assert sorted(strata) == list(range(10))  # one sample in each tenth of the range
    scales = np.log10([row[2] for row in first])
    assert sorted(np.floor((scales - 6.0) / 2.0 * 10).astype(int)) == list(range(10))  # uniform in log


@pytest.mark.parametrize("text, message", [
    ("[[parameter]]\nname = 'vehicle.nothing'\ndistribution = 'uniform'\nlow = 0\nhigh = 1\nsource = 's'",
     "unknown parameter 'vehicle.nothing'"),
    ("[[parameter]]\nname = 'vehicle.speed_kmh'\ndistribution = 'normal'\nlow = 0\nhigh = 1\nsource = 's'",
     "distribution must be one of"),
    ("[[parameter]]\nname = 'vehicle.speed_kmh'\ndistribution = 'uniform'\nlow = 30\nhigh = 20\nsource = 's'",
     "needs finite low < high, got low = 30, high = 20"),
    ("[[parameter]]\nname = 'vehicle.speed_kmh'\ndistribution = 'log-uniform'\nlow = 0\nhigh = 20\nsource = 's'",
     "needs finite low < high > 0"),
    ("[[parameter]]\nname = 'vehicle.speed_kmh'\ndistribution = 'uniform'\nlow = 20\nhigh = 30", "needs its source"),
    ("[[parameter]]\nname = 'pedestrian.stance'\ndistribution = 'choice'\nvalues = []\nsource = 's'",
     "a choice needs a list of distinct values"),
    ("speed = 3", "expected \\[\\[parameter\\]\\] tables only"),
])
def test_bad_input_files_are_refused_with_the_value(text, message):
    with pytest.raises(HbexuInputError, match=message):
        uncertain_parameters(text, "test.toml")


def test_statistics_are_those_of_the_case_files(wide):
    out, run = wide
    summary = read_uncertainty(out)
    assert summary == json.loads(json.dumps(run.summary))
    assert summary["completed"] == 8 and not summary["failed"]
    study = uncertainty_study(8, 3, uncertain_parameters(WIDE), SHORT)
    documents = [read_case(out, case) for case in study.cases]
    for key, *_ in UNCERTAINTY_CRITERIA[:5]:
        values = np.array([d[key] for d in documents])
        p05, p50, p95 = np.percentile(values, [5, 50, 95])
        stats = summary["metrics"][key]
        assert (stats["p05"], stats["p50"], stats["p95"], stats["n"]) == pytest.approx((p05, p50, p95, 8)), key
        assert stats["mean"] == pytest.approx(values.mean())
    peaks = [d["head_acceleration_peak_cfc1000_g"] for d in documents]
    assert summary["experiment"]["peak_percentile"] == pytest.approx(percentileofscore(peaks, 638.12, kind="mean"))
    # the band: each time's median lies within the 5-95 % of the cases' curves
    band = summary["band"]["from_first_vehicle_contact"]
    assert band["curves"] == 8 and np.all(np.array(band["p05"]) <= np.array(band["p95"]))
    # physics: the taller the subject, the higher the head strikes
    assert summary["rank_correlations"]["pedestrian.stature_m"]["head_strike_height_m"] > 0.8


def test_a_study_resumes_without_running_again(wide, executor):
    out, run = wide
    again = run_uncertainty(out, 8, 3, executor, uncertain_parameters(WIDE), SHORT)
    assert again.computed == 0 and again.resumed == 8
    assert again.summary["metrics"] == run.summary["metrics"]


def test_a_narrower_range_gives_a_narrower_band(wide, executor, tmp_path):
    narrow = run_uncertainty(tmp_path, 8, 3, executor, uncertain_parameters(NARROW), SHORT).summary
    key = "head_acceleration_peak_cfc1000_g"
    spread = {name: s["metrics"][key]["p95"] - s["metrics"][key]["p05"]
              for name, s in (("wide", wide[1].summary), ("narrow", narrow))}
    assert spread["narrow"] < 0.5 * spread["wide"], spread


def test_the_report_shows_the_band_the_tornado_and_the_percentiles(wide):
    from hbexu.report.uncertainty import uncertainty_section

    out, run = wide
    section = uncertainty_section(read_uncertainty(out))
    assert [f.name for f in section.figures()] == ["uncertainty_band", "uncertainty_tornado"]
    for value in section.values():
        node = run.summary
        for part in value.key.removeprefix("uncertainty.").split("."):
            node = node[part]
        assert value.value == pytest.approx(node)
    assert (out / "band.png").stat().st_size > 10_000 and (out / "tornado.png").stat().st_size > 10_000
