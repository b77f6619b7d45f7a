"""Study files: parameter names, sampling methods, validation and case ids (no simulation, no cluster)."""

from __future__ import annotations

import pytest

from hbexu import HbexuInputError
from hbexu.study import case_id, load_study, study_from_mapping
from hbexu.study.cases import run_pedestrian_van_case
from hbexu.study.definition import resolve_parameter
from hbexu.study_record import StudyTable, read_table_csv, table_csv


def study(vary, sampling=None, base=None):
    data = {"scenario": {"name": "pedestrian-van"}, "vary": vary}
    if sampling is not None:
        data["sampling"] = sampling
    if base is not None:
        data["base"] = base
    return study_from_mapping(data)


def test_the_smallest_study_file_of_the_issue(tmp_path):
    path = tmp_path / "speed.toml"
    path.write_text('[scenario]\nname = "pedestrian-van"\n[vary]\nspeed_kmh = [20, 28, 36]\n')
    loaded = load_study(path)
    assert loaded.method == "grid"
    assert [p.path for p in loaded.parameters] == ["vehicle.speed_kmh"]
    assert [dict(c.values)["speed_kmh"] for c in loaded.cases] == [20.0, 28.0, 36.0]
    assert [c.config.vehicle.speed_kmh for c in loaded.cases] == [20.0, 28.0, 36.0]


def test_dotted_names_written_either_way_in_toml(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text('[scenario]\nname = "pedestrian-van"\n[vary]\nvehicle.speed_kmh = [20, 30]\n'
                    '"pedestrian.struck_side" = ["left", "right"]\n')
    loaded = load_study(path)
    assert [p.name for p in loaded.parameters] == ["vehicle.speed_kmh", "pedestrian.struck_side"]
    assert {(c.config.vehicle.speed_kmh, c.config.pedestrian.struck_side) for c in loaded.cases} == {
        (20.0, "left"), (20.0, "right"), (30.0, "left"), (30.0, "right")}


def test_grid_is_the_product_and_list_zips():
    grid = study({"speed_kmh": [20, 30, 40], "struck_side": ["left", "right"]})
    assert len(grid.cases) == 6
    paired = study({"speed_kmh": [20, 30], "struck_side": ["left", "right"]}, {"method": "list"})
    assert [dict(c.values) for c in paired.cases] == [{"speed_kmh": 20.0, "struck_side": "left"},
                                                      {"speed_kmh": 30.0, "struck_side": "right"}]
    with pytest.raises(HbexuInputError, match="equal length"):
        study({"speed_kmh": [20, 30], "struck_side": ["left"]}, {"method": "list"})


def test_random_sampling_is_seeded_and_within_the_ranges():
    vary = {"speed_kmh": {"low": 20, "high": 40}, "stance": ["standing", "walking_mid_stance"]}
    first = study(vary, {"method": "random", "samples": 12, "seed": 7})
    again = study(vary, {"method": "random", "samples": 12, "seed": 7})
    other = study(vary, {"method": "random", "samples": 12, "seed": 8})
    assert [c.case_id for c in first.cases] == [c.case_id for c in again.cases]
    assert [c.case_id for c in first.cases] != [c.case_id for c in other.cases]
    speeds = [c.config.vehicle.speed_kmh for c in first.cases]
    assert len(first.cases) == 12 and all(20 <= v <= 40 for v in speeds)
    assert {c.config.pedestrian.stance for c in first.cases} == {"standing", "walking_mid_stance"}


def test_base_applies_to_every_case_and_identical_cases_are_one():
    varied = study({"speed_kmh": [20, 30]}, base={"solver": {"end_time_s": 0.1}, "pedestrian": {"stance": "walking_mid_stance"}})
    assert all(c.config.solver.end_time_s == 0.1 and c.config.pedestrian.stance == "walking_mid_stance"
               for c in varied.cases)
    duplicated = study({"speed_kmh": [28, 28]}, {"method": "list"})
    assert len(duplicated.cases) == 1


def test_case_ids_are_hashes_of_the_configuration():
    first, second = study({"speed_kmh": [20, 30]}).cases
    assert len(first.case_id) == 16 and first.case_id != second.case_id
    assert first.case_id == case_id("pedestrian-van", first.config.as_dict())
    assert first.case_id == study({"vehicle.speed_kmh": [20]}).cases[0].case_id  # the name does not matter
    assert first.case_id != study({"speed_kmh": [20]}, base={"solver": {"end_time_s": 0.2}}).cases[0].case_id


@pytest.mark.parametrize("vary, sampling, message", [
    ({"speed": [20]}, None, r"unknown parameter 'speed'; allowed: \[.*'speed_kmh'.*dotted.*'vehicle.speed_kmh'"),
    ({"vehicle.stance": ["standing"]}, None, "unknown parameter 'vehicle.stance'"),
    ({"speed_kmh": [20, 200]}, None, r"speed_kmh = 200.*speed_kmh must be in \[1, 80\] km/h, got 200"),
    ({"struck_side": ["left", "front"]}, None, r"struck_side must be one of \['left', 'right'\], got 'front'"),
    ({"speed_kmh": [20, 20]}, None, "values repeat"),
    ({"speed_kmh": []}, None, "non-empty list"),
    ({"speed_kmh": {"low": 20, "high": 40}}, None, "needs \\[sampling\\] method = \"random\""),
    ({"speed_kmh": {"low": 40, "high": 20}}, {"method": "random", "samples": 2}, "low < high"),
    ({"speed_kmh": [20]}, {"method": "random"}, "samples must be an integer >= 1"),
    ({"speed_kmh": [20]}, {"method": "latin"}, "method must be one of"),
    ({"speed_kmh": [20]}, {"seed": 3}, "random\" only"),
    ({}, None, "names no parameter"),
    ({"speed_kmh": [20], "vehicle.speed_kmh": [30]}, None, "more than once"),
])
def test_bad_studies_are_rejected_naming_the_value(vary, sampling, message):
    with pytest.raises(HbexuInputError, match=message):
        study(vary, sampling)


def test_unknown_tables_and_scenarios_are_rejected(tmp_path):
    with pytest.raises(HbexuInputError, match=r"unknown table\(s\) \['varry'\]"):
        study_from_mapping({"scenario": {"name": "pedestrian-van"}, "varry": {}})
    with pytest.raises(HbexuInputError, match=r"name must be one of \['pedestrian-van', 'pedestrian-vehicle'\], got 'car'"):
        study_from_mapping({"scenario": {"name": "car"}, "vary": {"speed_kmh": [20]}})
    with pytest.raises(HbexuInputError, match="does not exist"):
        load_study(tmp_path / "missing.toml")


def test_an_ambiguous_bare_name_lists_the_dotted_ones():
    class TwoSections:  # a configuration whose sections share a key
        def as_dict(self):
            return {"vehicle": {"mass_kg": 1.0}, "pedestrian": {"mass_kg": 77.0}}

    with pytest.raises(HbexuInputError, match=r"ambiguous.*\['vehicle.mass_kg', 'pedestrian.mass_kg'\]"):
        resolve_parameter("mass_kg", TwoSections())


def test_the_case_function_records_an_exception_with_its_type():
    document = run_pedestrian_van_case({"vehicle": {"speed_kmh": 500.0}})
    assert document["status"] == "failed" and document["failure_kind"] == "exception"
    assert document["error_type"] == "HbexuInputError" and "got 500.0" in document["error"]
    assert document["configuration"] == {"vehicle": {"speed_kmh": 500.0}}


def test_table_csv_round_trip_keeps_ids_as_text(tmp_path):
    table = StudyTable(("case_id", "status", "speed_kmh", "hic15", "error"),
                       (("1234e567", "completed", 20.0, 1896.6409930908994, None),
                        ("00ab", "failed", 28.0, None, "diverged, at t = 0.005 s")))
    path = tmp_path / "results.csv"
    path.write_text(table_csv(table))
    assert read_table_csv(path) == table
