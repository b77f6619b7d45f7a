"""Whether a pedestrian-van run is the paper's validation case, so that its references apply.

The experiment (Kovanda et al. 2005) and the paper's ADAMS model describe one physical test: the standing
Robbins average male struck by the van at 28 km/h braking at 0.8 m/s^2. Their peaks are references for a
run of that test only. Model parameters (contact stiffnesses, the calibrated initial gap, friction, the
solver and its time step) may differ — comparing them against the experiment is what calibration and the
convergence check do. The struck side may differ too: the right-side strike is the mirror image of the
left one, with the same resultant head acceleration.
"""

from __future__ import annotations

from typing import Any, Mapping

#: the configuration entries (section, key) that define the physical test
PHYSICAL_TEST_KEYS: tuple[tuple[str, str], ...] = (
    ("vehicle", "name"), ("vehicle", "speed_kmh"), ("vehicle", "deceleration_m_s2"), ("vehicle", "lateral_offset_m"),
    ("pedestrian", "stance"), ("pedestrian", "stature_m"), ("pedestrian", "mass_kg"),
)


def validation_configuration() -> dict[str, Any]:
    """The configuration of the validation case (``ImpactConfig()`` as plain values)."""
    from hbexu.scenarios.pedestrian_van import ImpactConfig

    return ImpactConfig().as_dict()


def differences_from_validation_case(configuration: Mapping[str, Any]) -> dict[str, tuple[Any, Any]]:
    """The physical-test entries of ``configuration`` (a ``results.json`` "configuration") that differ
    from the validation case: ``{"vehicle.speed_kmh": (40.0, 28.0)}`` (this run's value, the case's value)."""
    case = validation_configuration()
    differences = {}
    for section, key in PHYSICAL_TEST_KEYS:
        value = configuration.get(section, {}).get(key)
        expected = case[section][key]
        if value != expected:
            differences[f"{section}.{key}"] = (value, expected)
    return differences


def references_apply(configuration: Mapping[str, Any]) -> bool:
    """Whether the experiment's and the paper's peaks are references for a run of ``configuration``."""
    return not differences_from_validation_case(configuration)


def differences_text(differences: Mapping[str, tuple[Any, Any]]) -> str:
    """``"vehicle.speed_kmh = 40 (validation case 28)"``, comma-separated."""
    return ", ".join(f"{name} = {value:g} (validation case {expected:g})" if isinstance(value, (int, float))
                     and isinstance(expected, (int, float)) else f"{name} = {value} (validation case {expected})"
                     for name, (value, expected) in differences.items())
