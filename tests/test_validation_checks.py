"""The checks nobody fitted read their published figures from the data file and flag what lies outside;
the sensitivity of the fit is a finite difference that a physical argument checks."""

from __future__ import annotations

import pytest

from hbexu.scenarios.pedestrian_van import KMH_TO_M_S, ImpactConfig
from hbexu.scenarios.validation_checks import CHECKS, compare, literature_entries

CONFIG = ImpactConfig()


def _check(entry_id):
    return next(check for check in CHECKS if check.entry == entry_id)


def _metrics(**values):
    return {"projection_vehicle_impact_speed_m_s": 7.76, **values}


def test_every_check_has_its_entry_with_a_citation_and_a_status():
    entries = literature_entries()
    for check in CHECKS:
        entry = entries[check.entry]
        assert entry["source"].strip() and ("verified" in entry or "derived" in entry), check.entry


@pytest.mark.parametrize("ratio, inside", [(None, True), (0.01, False), (-0.2, False)])
def test_a_value_is_compared_with_the_range_in_the_data_file(ratio, inside):
    entry = literature_entries()["flat_front_projection_speed_ratio"]
    value = 0.5 * (entry["low"] + entry["high"]) if ratio is None else (entry["high"] + ratio if ratio > 0 else
                                                                         entry["low"] + ratio)
    rows = compare(entry, _check("flat_front_projection_speed_ratio"),
                   [(28.0, _metrics(projection_speed_ratio_to_impact_speed=value), CONFIG)])
    assert len(rows) == 1
    row = rows[0]
    assert (row["low"], row["high"]) == (entry["low"], entry["high"]) and row["hbexu"] == pytest.approx(value)
    assert row["inside"] is inside and row["status"] == "derived"


def test_runs_outside_an_entrys_speeds_are_not_compared_with_it():
    entry = literature_entries()["hit_suv_40kmh"]  # published for 40 km/h only
    runs = [(speed, _metrics(head_impact_time_s=0.05), CONFIG) for speed in (20.0, 28.0, 40.0)]
    rows = compare(entry, _check("hit_suv_40kmh"), runs)
    assert [row["speed_kmh"] for row in rows] == [40.0] and rows[0]["inside"] and rows[0]["low"] is None
    assert not compare(entry, _check("hit_suv_40kmh"), [(40.0, _metrics(head_impact_time_s=0.2), CONFIG)])[0]["inside"]


def test_a_trend_holds_only_when_every_step_goes_its_way():
    entry = literature_entries()["hit_speed_trend"]
    falling = [(v, _metrics(head_impact_time_s=t), CONFIG) for v, t in ((20.0, 0.09), (30.0, 0.06), (40.0, 0.045))]
    assert compare(entry, _check("hit_speed_trend"), falling)[0]["inside"]
    bump = falling[:2] + [(40.0, _metrics(head_impact_time_s=0.07), CONFIG)]
    assert not compare(entry, _check("hit_speed_trend"), bump)[0]["inside"]


def test_the_gap_moves_the_peak_time_at_the_vans_speed():
    """d(peak time)/d(gap) = 1 / (van speed at contact): the gap only shifts the event (the sensitivity that
    results.json reports, from two runs)."""
    from hbexu.scenarios.impact import simulate_pedestrian_van
    from hbexu.scenarios.validation_checks import sensitivity

    nominal = simulate_pedestrian_van(CONFIG)
    result = sensitivity(CONFIG, nominal.metrics)
    gap = result["initial_gap_m"]
    assert gap["central"] and gap["peak_time_s_per_unit"] == pytest.approx(1 / (28 * KMH_TO_M_S), rel=0.1)
    frame = result["windscreen_frame_stiffness_N_per_m"]
    assert not frame["central"]  # at the end of its range: one-sided
    assert 0.0 <= frame["peak_elasticity"] < 0.5
