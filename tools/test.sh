#!/usr/bin/env bash
# Set up (idempotent) and run every test: C++ unit tests (ctest) and the LAMMPS-driven
# pytest suite, serial and 2-rank. Extra arguments go to pytest.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/tools/setup.sh"
BUILD="${GSPH_BUILD_DIR:-$ROOT/build}"
VENV="${GSPH_VENV:-$ROOT/.venv}"
# shellcheck disable=SC1091
source "$VENV/gsph-env.sh"
echo "== C++ unit tests"
ctest --test-dir "$BUILD" --output-on-failure -j "$(nproc)"
echo "== LAMMPS tests (pytest)"
cd "$ROOT"
"$VENV/bin/python" -m pytest -q -p no:cacheprovider tests/python "$@"
