"""The calibration is kept apart from the validation: the shipped file records what it was fitted to and
what the model gives with it, and both stay true as the model changes."""

from __future__ import annotations

import pytest

from hbexu.scenarios.calibration import calibrate, calibration_toml
from hbexu.scenarios.impact import reference_values, simulate_pedestrian_van
from hbexu.scenarios.pedestrian_van import ImpactConfig, calibration_fit, calibration_table

REGENERATE = "regenerate it: hbexu calibrate pedestrian-van --out hbexu/data/pedestrian_van_calibration.toml"


def test_the_shipped_fit_is_what_the_model_gives_now():
    """The [fit] table states the peak the fitted model gives; a model change that moves it fails here."""
    fit = calibration_fit()
    metrics = simulate_pedestrian_van(ImpactConfig()).metrics
    assert metrics["head_acceleration_peak_cfc1000_g"] == pytest.approx(fit["peak_g"], rel=1e-6), REGENERATE
    # the fit's time is on the experiment's clock, whose origin the fitted gap puts at the start of the simulation
    assert metrics["head_acceleration_peak_cfc1000_time_on_experiment_clock_s"] == pytest.approx(
        fit["peak_time_s"], abs=1e-9), REGENERATE
    experiment = reference_values()["experiment"]
    assert fit["target_peak_g"] == experiment["peak_value"] and fit["target_peak_time_s"] == experiment["peak_time_s"]
    assert fit["peak_residual_relative"] == pytest.approx(fit["peak_g"] / fit["target_peak_g"] - 1.0)


def test_a_fresh_calibration_lands_on_the_shipped_values():
    result = calibrate(ImpactConfig())
    for name, entry in calibration_table().items():
        assert result.values[name] == pytest.approx(entry["value"], rel=1e-5), REGENERATE
    assert result.at_bound == calibration_fit()["at_bound"]
    assert "[fit]" in calibration_toml(result)
