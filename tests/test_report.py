"""The validation report: built from a fresh short run, every figure present, numbers equal to results.json,
the PDF with its expected pages, and clear errors for results that cannot be reported."""

from __future__ import annotations

import argparse
import base64
import io
import json
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from hbexu.errors import HbexuInputError
from hbexu.report import add_report_command, build_report, load_report_data
from hbexu.report.blocks import Paragraph, Table, Value

#: every figure the report must show
FIGURES = ("key_frames", "model", "head_acceleration", "head_contact_force", "trajectories",
           "joint_angles_neck_trunk", "joint_angles_limbs", "loads")
#: animations (GIF), in the HTML report only
ANIMATIONS = ("animation",)
#: numbers the issue asks the report to show (keys of results.json)
REQUIRED_KEYS = (
    "head_acceleration_peak_cfc1000_g", "head_acceleration_peak_cfc1000_time_s", "head_acceleration_peak_g",
    "reference_experiment_peak_g", "reference_experiment_peak_time_s", "reference_seed_simulation_peak_g",
    "reference_seed_simulation_peak_time_s", "peak_cfc1000_error_vs_experiment_relative",
    "peak_cfc1000_time_error_vs_experiment_s", "peak_cfc1000_error_vs_seed_simulation_relative",
    "peak_cfc1000_time_error_vs_seed_simulation_s", "hic15", "hic36", "head_3ms_clip_g", "head_impact_time_s",
    "head_impact_speed_m_s", "head_contact_force_peak_N", "unit_plausibility_deformation_estimate_m",
    "calibrated_parameters.windscreen_frame_stiffness_N_per_m.value", "calibrated_parameters.initial_gap_m.low",
    "calibrated_parameters.initial_gap_m.high", "convergence.peak_change_relative", "convergence.peak_cfc1000_g.1",
    "wall_time_s", "real_time_factor", "configuration.vehicle.speed_kmh", "configuration.solver.time_step_s",
    "calibration.fit.peak_residual_relative", "literature_checks.rows.0.hbexu", "sensitivity.initial_gap_m.step",
)
VALUE_SPAN = re.compile(r'<span class="v" data-key="([^"]+)" data-scale="([^"]+)">([^<]*)</span>')


def run_case(out, *options):
    """``hbexu simulate pedestrian-van`` as a user runs it; returns the result directory."""
    command = [sys.executable, "-m", "hbexu", "simulate", "pedestrian-van", "--quiet", "--out", str(out), *options]
    subprocess.run(command, check=True, capture_output=True, text=True, timeout=300)
    return out


@pytest.fixture(scope="module")
def result_dir(tmp_path_factory):
    """A fresh short run (covers the head impact at about 84 ms) with the convergence check."""
    return run_case(tmp_path_factory.mktemp("report") / "run", "--end-time", "0.12", "--convergence", "--checks")


@pytest.fixture(scope="module")
def written(result_dir):
    """The report written by the ``hbexu report`` command's handler (as wired by add_report_command)."""
    parser = argparse.ArgumentParser(prog="hbexu")
    add_report_command(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["report", str(result_dir), "--figures"])
    assert args.run(args) == 0
    return result_dir


@pytest.fixture(scope="module")
def html(written):
    return (written / "report.html").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def results(written):
    return json.loads((written / "results.json").read_text())


def lookup(document, key):
    node = document
    for part in key.split("."):
        node = node[int(part)] if isinstance(node, list) else node[part]
    return node


def test_command_writes_html_pdf_and_figures(written):
    assert (written / "report.html").stat().st_size > 100_000
    assert (written / "report.pdf").read_bytes().startswith(b"%PDF-")
    for name in FIGURES:
        assert (written / f"{name}.png").stat().st_size > 10_000, name
    assert not list(written.glob(".report*.tmp")), "temporary files left behind"


def test_html_is_self_contained(html):
    assert "<style>" in html and "data:image/png;base64," in html
    assert not re.search(r'(src|href)="(?!data:|#)', html), "the HTML refers to an external file"
    for section in ("summary", "model", "impact", "validation", "injury", "run", "provenance"):
        assert re.search(f'<section id="{section}"[ >]', html), section


def test_html_embeds_the_animation_and_the_pdf_points_to_it(html, written):
    (data,) = re.findall(r'<img src="data:image/gif;base64,([A-Za-z0-9+/=]+)"', html)
    with Image.open(io.BytesIO(base64.b64decode(data))) as gif:
        assert gif.n_frames >= 20
    text = " ".join(" ".join(page) for page in pdf_page_texts(written / "report.pdf"))
    assert "is an animation: see report.html" in text


def test_every_figure_is_present_and_not_empty(html):
    found = dict(re.findall(r'<figure id="figure-([a-z_]+)"[^>]*><img src="data:image/(?:png|gif);base64,'
                            r'([A-Za-z0-9+/=]+)"', html))
    assert sorted(found) == sorted(FIGURES + ANIMATIONS)
    for name, data in found.items():
        with Image.open(io.BytesIO(base64.b64decode(data))) as image:
            pixels = np.asarray(image.convert("L"), dtype=float)
        least = 600 if name in ANIMATIONS else 1000
        assert pixels.shape[0] > 300 and pixels.shape[1] > least, f"{name}: {pixels.shape}"
        assert pixels.std() > 8.0, f"figure {name} is blank (pixel std {pixels.std():.1f})"
        assert (pixels < 128).mean() > 0.003, f"figure {name} has almost no dark pixels"


def test_numbers_equal_those_in_results_json(html, results):
    spans = VALUE_SPAN.findall(html)
    assert len(spans) > 80
    for key, scale, text in spans:
        stored = lookup(results, key)
        shown = float(text)
        if "e" in text:  # 6 significant digits in exponent form
            assert shown == pytest.approx(stored * float(scale), rel=5e-6), key
        else:
            decimals = len(text.split(".")[1]) if "." in text else 0
            assert abs(shown - stored * float(scale)) <= 0.5 * 10.0 ** -decimals * (1 + 1e-9) + 1e-12, (key, text)
    shown_keys = {key for key, _, _ in spans}
    missing = [key for key in REQUIRED_KEYS if key not in shown_keys]
    assert not missing, f"the report does not show {missing}"


def pdf_page_texts(path):
    """The text of each page of a PDF (pypdf), without the running header and footer lines."""
    from pypdf import PdfReader

    texts = []
    for page in PdfReader(path).pages:
        lines = [line for line in page.extract_text().splitlines() if line.strip()]
        texts.append([line for line in lines if not re.match(r"^(page \d+ of \d+|hbexu .* report, generated)", line)
                      and not line.startswith("Pedestrian-van impact: validation")])
    return texts


def test_pdf_has_no_empty_page_and_keeps_captions_with_figures(written):
    from pypdf import PdfReader

    texts = pdf_page_texts(written / "report.pdf")
    pages = PdfReader(written / "report.pdf").pages
    assert 8 <= len(texts) <= 24, len(texts)
    for number, (lines, page) in enumerate(zip(texts, pages), start=1):
        body = " ".join(lines)
        images = len(page.images)
        # a page carries text, or a figure with its caption
        assert len(body) > 400 or (images and re.search(r"Figure \d+\.", body)), \
            f"page {number} is (almost) empty: {images} image(s), text {body!r}"
        # a caption sits on the page of its figure: never at the top of a page that has no image
        if lines and re.match(r"^Figure \d+\.", lines[0]):
            assert images, f"page {number} starts with an orphaned caption: {lines[0]!r}"


def test_pdf_has_bookmarks_contents_and_links(written):
    from pypdf import PdfReader

    reader = PdfReader(written / "report.pdf")
    titles = [item.title for item in _flatten(reader.outline)]
    for heading in ("Summary", "1. The model", "2. The impact", "3. Validation", "4. Injury criteria", "5. Run"):
        assert heading in titles, titles
    links = [a.get_object() for page in reader.pages for a in page.get("/Annots", []) or []
             if a.get_object().get("/Subtype") == "/Link"]
    assert len(links) >= 6, "the table of contents links to every section"
    first_page = reader.pages[0].extract_text()
    assert "Contents" in first_page and re.search(r"1\. The model\s*\.*\s*\d+", first_page)
    assert reader.metadata.title.startswith("Pedestrian-van impact")


def _flatten(outline):
    for item in outline:
        if isinstance(item, list):
            yield from _flatten(item)
        else:
            yield item


def test_pdf_has_the_expected_pages(written):
    from pypdf import PdfReader

    report = build_report(written, figures=_figures_from(written))
    assert len(PdfReader(io.BytesIO(report.pdf)).pages) == len(report.pdf_pages)
    order = ["Summary", "1. The model", "2. The impact", "3. Validation", "4. Injury criteria", "5. Run",
             "Appendix: provenance of the data"]
    starts = [report.pdf_pages.index(title) for title in order]
    assert starts == sorted(starts) and starts[0] == 0
    assert report.pdf_pages.count("2. The impact") >= 2  # seven figures do not fit on one page


def _figures_from(directory):
    """The figures written next to the report, to rebuild it without rendering again."""
    from hbexu.report.blocks import Figure

    return [Figure(name, name, (directory / f"{name}.png").read_bytes()) for name in FIGURES] + \
        [Figure(name, name, (directory / f"{name}.gif").read_bytes(), media="screen") for name in ANIMATIONS]


@pytest.mark.skipif(shutil.which("pdftotext") is None, reason="poppler-utils not installed (optional check)")
def test_pdf_text_shows_the_same_numbers(written, html):
    text = subprocess.run(["pdftotext", "-layout", str(written / "report.pdf"), "-"], check=True,
                          capture_output=True, text=True).stdout
    for key in ("hic15", "head_acceleration_peak_cfc1000_g", "reference_experiment_peak_g", "head_3ms_clip_g"):
        shown = {t for k, _, t in VALUE_SPAN.findall(html) if k == key}
        assert shown and all(t in text for t in shown), key


def test_sections_trace_every_number_to_results(written, results):
    report = build_report(written, figures=_figures_from(written))
    for section in report.sections:
        for value in section.values():
            assert value.value == lookup(results, value.key)


def test_value_formatting():
    assert Value("a", 0.0842, 1000.0, 1, "ms").text == "84.2\u00a0ms"
    assert Value("a", -0.00226, 100.0, 2, "%", signed=True).number_text == "-0.23"
    assert Value("a", 7077840.0, 1.0, None).number_text == "7.07784e+06"
    with pytest.raises(HbexuInputError, match="'a': expected a finite number"):
        Value("a", float("nan"))
    with pytest.raises(HbexuInputError, match="row 0 has 1 cells, the header 2"):
        Table("t", ("x", "y"), (("1",),))
    with pytest.raises(HbexuInputError, match="paragraph kind"):
        Paragraph("x", "bold")


def test_unreportable_results_are_rejected(tmp_path, result_dir):
    with pytest.raises(HbexuInputError, match="no results.json"):
        load_report_data(tmp_path)
    failed = tmp_path / "failed"
    shutil.copytree(result_dir, failed)
    document = json.loads((failed / "results.json").read_text())
    document.update(status="failed", error="diverged at t = 0.05 s")
    (failed / "results.json").write_text(json.dumps(document))
    with pytest.raises(HbexuInputError, match="did not complete.*diverged"):
        load_report_data(failed)
