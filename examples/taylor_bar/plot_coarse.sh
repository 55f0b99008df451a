#!/usr/bin/env bash
# Coarse Taylor bar runs (GSPH updated, MACHDYN smd/tlsph) and the figure taylor_bar.png:
# y~0 sections at 12 us and at the end coloured by plastic strain, length and foot radius vs time.
# Usage: examples/taylor_bar/plot_coarse.sh [RUNDIR]   (default /tmp/peers; --plot-only: no runs)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
source "$ROOT/.venv/gsph-env.sh"
PY="$ROOT/.venv/bin/python"
RUNS=0; [[ "${1:-}" == "--plot-only" ]] && { RUNS=1; shift; }
OUT="${1:-/tmp/peers}"
if [[ $RUNS == 0 ]]; then
  for v in updated tlsph; do
    (cd "$ROOT" && "$PY" -m gsph run taylor-bar --resolution coarse --variant "$v" --out "$OUT/taylor-$v") || true
  done
fi
cd "$ROOT"
"$PY" -m gsph.plots taylor "$OUT/taylor-updated" "$OUT/taylor-tlsph" --out "$HERE/taylor_bar.png"
