"""Exudyn's two compiled modules (hbexu.exudyn_module): which one a process gets, what it says about it, and that
both give the same physics. Each case runs in a new process, since a process can load only one of them."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from hbexu.exudyn_module import EXUDYN_MODULE_VARIABLE, EXUDYN_MODULES

with open("/proc/cpuinfo") if Path("/proc/cpuinfo").is_file() else open(os.devnull) as _info:
    HAS_AVX2 = any(line.startswith("flags") and "avx2" in line.split() for line in _info)
fast_cpu = pytest.mark.skipif(not HAS_AVX2, reason="exudynCPPfast needs a processor with AVX2")

# what a new process reports: the module it loaded, the cache's code fingerprint and the result files' versions
REPORT = """
import json, sys
{before}
import hbexu
from hbexu.cache import code_fingerprint
from hbexu.exudyn_module import loaded_exudyn_module
from hbexu.results import library_versions
print(json.dumps({{"loaded": loaded_exudyn_module(), "fingerprint": code_fingerprint(),
                   "versions": library_versions()}}))
"""


def _python(code: str, module: str | None) -> subprocess.CompletedProcess:
    environment = {key: value for key, value in os.environ.items() if key != EXUDYN_MODULE_VARIABLE}
    if module is not None:
        environment[EXUDYN_MODULE_VARIABLE] = module
    return subprocess.run([sys.executable, "-W", "error::UserWarning", "-c", code], capture_output=True, text=True,
                          env=environment, timeout=600)


def _report(module: str | None, before: str = "") -> dict:
    completed = _python(REPORT.format(before=before), module)
    assert completed.returncode == 0, completed.stderr
    if not before:  # nothing but the report: hbexu keeps Exudyn's own line off stdout
        assert len(completed.stdout.splitlines()) == 1, completed.stdout
    return json.loads(completed.stdout.splitlines()[-1])


@fast_cpu
def test_hbexu_computes_on_the_fast_module_unless_asked_for_the_checked_one():
    default, fast, checked = _report(None), _report("fast"), _report(" Checked ")
    assert default["loaded"] == fast["loaded"] == default["versions"]["exudyn_module"] == "exudynCPPfast"
    assert checked["loaded"] == checked["versions"]["exudyn_module"] == "exudynCPP"
    # a stance settled on one module is not read back on the other (they round differently)
    assert default["fingerprint"] == fast["fingerprint"] != checked["fingerprint"]


def test_a_program_that_imported_exudyn_first_keeps_its_module():
    report = _report("fast", before="import exudyn")
    assert report["loaded"] == report["versions"]["exudyn_module"] == "exudynCPP"
    report = _report("checked", before="sys.exudynFast = True; import exudyn")
    assert report["loaded"] == ("exudynCPPfast" if HAS_AVX2 else "exudynCPP")


def test_an_unknown_module_is_refused_with_what_is_allowed():
    completed = _python("import hbexu", "fsat")
    assert completed.returncode != 0
    assert completed.stderr.strip().splitlines()[-1] == (
        "hbexu.errors.HbexuInputError: HBEXU_EXUDYN_MODULE='fsat' is not an Exudyn module hbexu knows: use fast or "
        "checked (or leave it unset for fast)")
    assert set(EXUDYN_MODULES) == {"fast", "checked"}


# a processor without AVX2, as Exudyn's import sees it (it reads the flags from /proc/cpuinfo on Linux)
NO_AVX2 = """
import builtins, io
_open = builtins.open
builtins.open = lambda path, *a, **k: io.StringIO("flags : fpu sse2\\n") if path == "/proc/cpuinfo" else _open(path, *a, **k)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Exudyn reads the processor's flags from /proc/cpuinfo")
def test_without_avx2_the_fast_module_falls_back_with_a_warning_when_asked_for():
    completed = _python(NO_AVX2 + "import hbexu", "fast")  # -W error: the warning stops the process
    assert completed.returncode != 0
    assert "HbexuWarning: Exudyn's exudynCPPfast was asked for (HBEXU_EXUDYN_MODULE=fast) but exudynCPP was " \
           "loaded: the same results, slower. Exudyn said: NOTE: exudyn fast version was requested but not loaded" \
           in completed.stderr and "does not report AVX2" in completed.stderr
    report = _report(None, before=NO_AVX2)  # the default: the hardware decides, without a warning
    assert report["loaded"] == report["versions"]["exudyn_module"] == "exudynCPP"


# the validation impact and the van's run to rest, the figures a user reads
PHYSICS = """
import json
from hbexu.scenarios.impact import simulate_pedestrian_van
from hbexu.scenarios.pedestrian_van import ImpactConfig, scenario_config
validation = simulate_pedestrian_van(ImpactConfig())
event = simulate_pedestrian_van(scenario_config("pedestrian-vehicle", {
    "vehicle": {"name": "flat_front_van", "speed_kmh": 28.0}, "event": {"to_rest": True}}))
keys = ("head_acceleration_peak_cfc1000_g", "head_acceleration_peak_time_s", "hic15", "upper_neck_tension_peak_N",
        "left_knee_bending_moment_peak_Nm", "throw_distance_m", "rest_time_s", "ground_impact_hic15")
print(json.dumps({name: {key: run.metrics[key] for key in keys if key in run.metrics} | {"steps": run.info.steps}
                  for name, run in (("validation", validation), ("event", event))}))
"""


@fast_cpu
def test_both_modules_give_the_same_physics():
    runs = {}
    for module in EXUDYN_MODULES:
        completed = _python(PHYSICS, module)
        assert completed.returncode == 0, completed.stderr
        runs[module] = json.loads(completed.stdout.strip().splitlines()[-1])
    fast, checked = runs["fast"], runs["checked"]
    assert fast["validation"].keys() == checked["validation"].keys() and len(fast["validation"]) >= 5
    # the validation impact: the same steps, every figure to rounding (measured: 5e-13 of the head peak)
    for key, value in checked["validation"].items():
        assert fast["validation"][key] == pytest.approx(value, rel=1e-9, abs=1e-12), key
    # the run to rest is chaotic over 2.6 s: the same steps taken and rest time, the throw distance to 0.1 mm
    # (measured: 11 um of 7.89 m), the ground impact to 1e-6 (measured: 5e-8)
    assert fast["event"]["rest_time_s"] == checked["event"]["rest_time_s"]
    assert fast["event"]["throw_distance_m"] == pytest.approx(checked["event"]["throw_distance_m"], abs=1e-4)
    assert fast["event"]["ground_impact_hic15"] == pytest.approx(checked["event"]["ground_impact_hic15"], rel=1e-6)
    assert fast["event"]["head_acceleration_peak_cfc1000_g"] == pytest.approx(
        checked["event"]["head_acceleration_peak_cfc1000_g"], rel=1e-9)
