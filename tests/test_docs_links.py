"""The README's and docs' links lead somewhere: every ``(#anchor)`` names a heading of its file (GitHub's
anchors), every relative file link an existing file (with its anchor a heading there)."""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\]\(([^)\s]+)\)")


@lru_cache(maxsize=None)  # a file's headings, read once however many links lead into it
def anchors(path: Path) -> frozenset[str]:
    """GitHub's anchors of a Markdown file's headings (outside code blocks): lower case, punctuation dropped,
    spaces as hyphens, a repeated heading numbered."""
    found: set[str] = set()
    fenced = False
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and re.match(r"#{1,6} ", line):
            slug = re.sub(r"[^\w\- ]", "", line.lstrip("#").strip().lower()).replace(" ", "-")
            anchor, count = slug, 0
            while anchor in found:
                count += 1
                anchor = f"{slug}-{count}"
            found.add(anchor)
    return frozenset(found)


def test_the_anchor_rule_is_githubs():
    page = ROOT / "README.md"
    assert "any-vehicle-and-the-whole-event-to-rest-pedestrian-vehicle" in anchors(page)
    assert "set-up-and-the-two-commands" in anchors(page)


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda path: path.name)
def test_every_link_leads_somewhere(document):
    broken = []
    for target in LINK.findall(document.read_text(encoding="utf-8")):
        if re.match(r"[a-z]+:", target):  # https:, mailto:
            continue
        name, _, anchor = target.partition("#")
        path = (document.parent / name).resolve() if name else document
        if not path.exists():
            broken.append(f"{target}: no file {path}")
        elif anchor and path.suffix == ".md" and anchor not in anchors(path):
            broken.append(f"{target}: no heading with that anchor in {path.name}")
    assert not broken, f"{document.name}: " + "; ".join(broken)
