#!/usr/bin/env bash
# Set up (idempotent) and run the main job: the Taylor bar impact at a coarse resolution,
# printed against the reference. Extra arguments go to `python -m gsph run taylor-bar`.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/tools/setup.sh"
VENV="${GSPH_VENV:-$ROOT/.venv}"
# shellcheck disable=SC1091
source "$VENV/gsph-env.sh"
cd "$ROOT"
exec "$VENV/bin/python" -m gsph run taylor-bar --resolution coarse --out results/taylor-bar-coarse "$@"
