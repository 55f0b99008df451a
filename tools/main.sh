#!/usr/bin/env bash
# Set up (idempotent) and run the main job: the Taylor bar impact at medium resolution (13664
# particles, about a minute), printed against the reference; the coarse bar (4160) falls just
# short of two targets. Extra arguments go to `python -m gsph run taylor-bar` (a later
# --resolution wins, e.g. `bash tools/main.sh --resolution coarse --out results/tb-coarse`).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/tools/setup.sh"
VENV="${GSPH_VENV:-$ROOT/.venv}"
# shellcheck disable=SC1091
source "$VENV/gsph-env.sh"
cd "$ROOT"
exec "$VENV/bin/python" -m gsph run taylor-bar --resolution medium --out results/taylor-bar-medium "$@"
