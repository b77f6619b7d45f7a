"""The scenario registry: a scenario of one's own, registered in a test, runs through ``hbexu simulate``,
``hbexu sweep`` and ``hbexu report`` (the registry is what they read); the pedestrian scenarios'
configurations."""

from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field, replace
from typing import Any, Mapping

import numpy as np
import pytest

from hbexu.analysis import Channel
from hbexu.cli import main
from hbexu.config import section_from_mapping
from hbexu.errors import HbexuInputError
from hbexu.scenarios.pedestrian_van import ImpactConfig, scenario_config
from hbexu.scenarios.registry import Scenario, get_scenario, register, scenario_names, unregister
from hbexu.simulation import SolverSettings
from hbexu.study import run_study, study_from_mapping
from hbexu.units import STANDARD_GRAVITY_M_S2

G = STANDARD_GRAVITY_M_S2


@dataclass(frozen=True)
class Drop:
    height_m: float = 2.0


@dataclass(frozen=True)
class DropConfig:
    """A point mass dropped from rest: a toy scenario of one section and the solver."""

    drop: Drop = field(default_factory=Drop)
    solver: SolverSettings = field(default_factory=lambda: SolverSettings(end_time_s=0.5, time_step_s=1e-3,
                                                                          solver="rk44", sample_rate_hz=1000.0))

    def as_dict(self) -> dict[str, dict[str, Any]]:
        return {"drop": asdict(self.drop), "solver": self.solver.as_dict()}

    def replace(self, **sections: Mapping[str, Any]) -> "DropConfig":
        data = self.as_dict()
        for name, changes in sections.items():
            data[name].update(changes)
        return configure_drop(data)


def configure_drop(mapping: Mapping[str, Any]) -> DropConfig:
    unknown = sorted(set(mapping) - {"drop", "solver"})
    if unknown:
        raise HbexuInputError(f"unknown section(s) {unknown}")
    solver = {**DropConfig().solver.as_dict(), **mapping.get("solver", {})}
    return DropConfig(section_from_mapping(Drop, mapping.get("drop"), "drop"),
                      section_from_mapping(SolverSettings, solver, "solver"))


@dataclass(frozen=True)
class DropResult:
    config: DropConfig
    channels: Mapping[str, Channel]
    poses: Any
    metrics: dict[str, Any]
    error: str | None = None


def simulate_drop(config: DropConfig, progress: Any = None) -> DropResult:
    """Exudyn's explicit solver on one mass point under gravity."""
    import exudyn as exu
    from exudyn.itemInterface import LoadMassProportional, MarkerBodyMass, MassPoint, NodePoint, SensorBody

    mbs = exu.SystemContainer().AddSystem()
    node = mbs.AddNode(NodePoint(referenceCoordinates=[0, 0, config.drop.height_m]))
    body = mbs.AddObject(MassPoint(nodeNumber=node, physicsMass=1.0))
    mbs.AddLoad(LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=body)),
                                     loadVector=[0, 0, -G]))
    sensor = mbs.AddSensor(SensorBody(bodyNumber=body, storeInternal=True,
                                      outputVariableType=exu.OutputVariableType.Position))
    from hbexu.simulation import run

    run(mbs, config.solver)
    data = mbs.GetSensorStoredData(sensor)
    height = Channel("height", "m", data[:, 0], data[:, 3])
    return DropResult(config, {"height": height}, None, {"height_end_m": float(data[-1, 3])})


def drop_document(result: DropResult, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    return {"scenario": "drop", "status": "failed" if result.error else "completed", **result.metrics,
            **(extra or {}), "configuration": result.config.as_dict()}


@pytest.fixture
def drop():
    scenario = register(Scenario("drop", "a point mass dropped from rest", configure_drop, simulate_drop,
                                 drop_document, lambda result: result.channels))
    yield scenario
    unregister("drop")


def test_a_registered_scenario_runs_through_simulate_with_its_closed_form(drop, tmp_path, capsys):
    assert "drop" in scenario_names() and get_scenario("drop") is drop
    config = tmp_path / "drop.toml"
    config.write_text("[drop]\nheight_m = 3.0\n")
    assert main(["simulate", "drop", "--config", str(config), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    document = json.loads((tmp_path / "out" / "results.json").read_text())
    assert document["scenario"] == "drop" and document["status"] == "completed"
    # RK4 on a constant force is exact: z = z0 - g t^2 / 2
    assert document["height_end_m"] == pytest.approx(3.0 - 0.5 * G * 0.5**2, rel=1e-9)
    assert "drop: completed" in capsys.readouterr().out


def test_a_registered_scenario_runs_through_a_sweep(drop, tmp_path):
    study = study_from_mapping({"scenario": {"name": "drop"}, "vary": {"height_m": [1.0, 2.0, 4.0]}})
    with ThreadPoolExecutor(2) as executor:  # in-process: a worker process would not know the test's scenario
        summary = run_study(study, tmp_path / "study", executor)
    assert len(summary.computed) == 3 and not summary.failed
    ends = sorted(json.loads(p.read_text())["height_end_m"] for p in (tmp_path / "study" / "cases").glob("*/results.json"))
    assert ends == pytest.approx([h - 0.5 * G * 0.25 for h in (1.0, 2.0, 4.0)], rel=1e-9)


def test_a_registered_scenario_runs_through_report(drop, tmp_path, capsys):
    """A scenario without a report of its own gets the generic one: its numbers, a plot of every channel, the
    run; the pedestrian report's data loader names the scenarios it covers."""
    from pypdf import PdfReader

    from hbexu.report.data import load_report_data

    assert main(["simulate", "drop", "--out", str(tmp_path / "out"), "--quiet"]) == 0
    assert main(["report", str(tmp_path / "out")]) == 0
    html = (tmp_path / "out" / "report.html").read_text()
    end = json.loads((tmp_path / "out" / "results.json").read_text())["height_end_m"]
    assert "Scenario drop" in html and f"{end:.6g}" in html and "Channel height (m) against time." in html
    text = "".join(page.extract_text() for page in PdfReader(tmp_path / "out" / "report.pdf").pages)
    assert "height_end_m" in text
    assert main(["report", str(tmp_path / "out"), "--uncertainty", str(tmp_path)]) == 2
    assert "--study and --uncertainty belong to the pedestrian scenarios' report, not to 'drop'" in \
        capsys.readouterr().err
    with pytest.raises(HbexuInputError, match=r"the report covers the scenarios \['pedestrian-van', "
                                              r"'pedestrian-vehicle'\], this result is 'drop'"):
        load_report_data(tmp_path / "out")


def test_a_name_is_registered_once_and_an_unknown_one_lists_the_registered(drop):
    with pytest.raises(HbexuInputError, match="registered already"):
        register(drop)
    with pytest.raises(HbexuInputError, match=r"unknown scenario 'tram'; registered: \['pedestrian-van', "):
        get_scenario("tram")


def test_the_seed_case_is_the_pedestrian_van_configuration_and_refuses_another_vehicle():
    assert scenario_config("pedestrian-van", {}) == ImpactConfig()
    with pytest.raises(HbexuInputError, match="pedestrian-van is the seed case with the flat_front_van vehicle, got "
                                              "vehicle 'suv'"):
        scenario_config("pedestrian-van", {"vehicle": {"name": "suv"}})


def test_the_generic_scenario_needs_a_vehicle_and_brakes_hard_unless_told():
    with pytest.raises(HbexuInputError, match=r"pedestrian-vehicle needs a vehicle: --vehicle NAME \(shipped: "
                                              r"\['flat_front_van', 'family_car'"):
        scenario_config("pedestrian-vehicle", {})
    car = scenario_config("pedestrian-vehicle", {"vehicle": {"name": "family_car"}})
    assert car.vehicle.deceleration_m_s2 == 7.0 and car.vehicle.friction_pedestrian_vehicle == 0.3
    assert car.vehicle.windscreen_frame_stiffness_N_per_m is None  # the file's curve, not the seed's calibration
    slow = scenario_config("pedestrian-vehicle", {"vehicle": {"name": "family_car", "deceleration_m_s2": 2.0}})
    assert slow.vehicle.deceleration_m_s2 == 2.0
    with pytest.raises(HbexuInputError, match="unknown vehicle 'tram'"):
        scenario_config("pedestrian-vehicle", {"vehicle": {"name": "tram"}})
    with pytest.raises(HbexuInputError, match=r"solver must be a table \(write \[solver\]"):
        scenario_config("pedestrian-vehicle", {"vehicle": {"name": "suv"}, "solver": 5})
    rest = scenario_config("pedestrian-vehicle", {"vehicle": {"name": "suv"}, "event": {"to_rest": True}})
    assert rest.solver.end_time_s == 5.0  # event_to_rest.toml's longest run, for every caller


def test_another_vehicle_takes_its_own_values_unless_given():
    seed = ImpactConfig()
    assert seed.vehicle.windscreen_frame_stiffness_N_per_m == 1e8 and seed.vehicle.friction_pedestrian_vehicle == 0.25
    suv = seed.replace(vehicle={"name": "suv"})
    assert suv.vehicle.friction_pedestrian_vehicle == 0.3 and suv.vehicle.windscreen_frame_stiffness_N_per_m is None
    assert seed.replace(vehicle={"name": "suv", "friction_pedestrian_vehicle": 0.5}).vehicle.friction_pedestrian_vehicle == 0.5
    assert replace(seed.vehicle).geometry().zones["windscreen_frame"].secant_stiffness_N_per_m == pytest.approx(1e8)
