#!/usr/bin/env bash
# Set up what hbexu needs on this machine, idempotently: Debian libraries (when missing and root),
# a virtual environment in .venv at the repository root, and the package (editable) with its
# dependencies. Sourced by scripts/main.sh and scripts/test.sh.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# libgl1, libx11-6: import exudyn; xvfb, xauth: off-screen OpenGL rendering (hbexu render);
# libpango-1.0-0, libpangoft2-1.0-0, libharfbuzz-subset0, fonts-dejavu-core: WeasyPrint (the report's PDF);
# gcc, libc6-dev: the pair gaps' compiled extension (hbexu/contact/_gapkernel.c; without them the gaps run in numpy)
DEBIAN_PACKAGES=(libgl1 libx11-6 xvfb xauth libpango-1.0-0 libpangoft2-1.0-0 libharfbuzz-subset0 fonts-dejavu-core
                 gcc libc6-dev)
# what the caller adds (scripts/test.sh: poppler-utils, whose pdftotext reads the report's PDF back)
DEBIAN_PACKAGES+=(${EXTRA_DEBIAN_PACKAGES[@]+"${EXTRA_DEBIAN_PACKAGES[@]}"})

missing=()
if command -v dpkg >/dev/null 2>&1; then
  for package in "${DEBIAN_PACKAGES[@]}"; do
    dpkg -s "$package" >/dev/null 2>&1 || missing+=("$package")
  done
fi
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "setup: installing Debian packages ${missing[*]}" >&2
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  else
    echo "setup: please install the Debian packages ${missing[*]} (needs root)" >&2
  fi
fi

PYTHON="${PYTHON:-python3}"
if [ ! -x "$ROOT/.venv/bin/python" ]; then
  echo "setup: creating $ROOT/.venv" >&2
  if ! "$PYTHON" -m venv "$ROOT/.venv" 2>/dev/null; then
    # Debian's system Python ships venv separately
    rm -rf "$ROOT/.venv"
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
      apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv >/dev/null
    fi
    "$PYTHON" -m venv "$ROOT/.venv"
  fi
fi
# reinstall only when the project metadata or the compiled extension's source changed
stamp="$ROOT/.venv/.hbexu-installed"
want="$(cat "$ROOT/pyproject.toml" "$ROOT/setup.py" "$ROOT/hbexu/contact/_gapkernel.c" | sha256sum | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "setup: installing hbexu and its dependencies into .venv" >&2
  log="$ROOT/.venv/pip-install.log"
  if ! { "$ROOT/.venv/bin/python" -m pip install --upgrade pip &&
         "$ROOT/.venv/bin/python" -m pip install -e "$ROOT[test]"; } >"$log" 2>&1; then
    tail -n 40 "$log" >&2
    echo "setup: pip install failed; full log in $log" >&2
    exit 1
  fi
  echo "$want" > "$stamp"
fi
# byte-compile hbexu: pip does not for an editable install, and where PYTHONDONTWRITEBYTECODE is set (as on this
# project's machines) every process would compile its modules again, 0.1-0.15 s of each hbexu process, CLI run or
# study worker; a changed file is compiled again on the next set-up (0.06 s when nothing changed)
"$ROOT/.venv/bin/python" -m compileall -q "$ROOT/hbexu" >/dev/null || true
