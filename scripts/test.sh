#!/usr/bin/env bash
# The whole test suite: set up, then run pytest on every core (pytest-xdist; one file per worker at a time,
# so that a file's module fixtures are built once). HBEXU_TEST_WORKERS=0 runs it in one process.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
EXTRA_DEBIAN_PACKAGES=(poppler-utils)  # pdftotext: the report's PDF read back as text (tests/test_report.py)
source "$ROOT/scripts/setup.sh"
cd "$ROOT"
exec "$ROOT/.venv/bin/python" -m pytest -n "${HBEXU_TEST_WORKERS:-auto}" --dist loadfile "$@"
