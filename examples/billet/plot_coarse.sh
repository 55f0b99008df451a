#!/usr/bin/env bash
# Coarse billet runs (GSPH variants and the MACHDYN peers, one after the other) and the figures
# billet_force_strain.png (cf. paper Fig. 3) and billet_configurations.png (cf. Fig. 2).
# Usage: examples/billet/plot_coarse.sh [RUNDIR]   (default /tmp/peers; --plot-only: no runs)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
source "$ROOT/.venv/gsph-env.sh"
PY="$ROOT/.venv/bin/python"
RUNS=0; [[ "${1:-}" == "--plot-only" ]] && { RUNS=1; shift; }
OUT="${1:-/tmp/peers}"
names=(billet-updated billet-updated-unstructured billet-total billet-eulerian billet-nodal
  billet-updated-unstab billet-total-unstab billet-eulerian-unstab billet-nodal-unstab billet-tlsph billet-ulsph)
if [[ $RUNS == 0 ]]; then
  for v in updated total eulerian nodal updated-unstab total-unstab eulerian-unstab nodal-unstab tlsph ulsph; do
    (cd "$ROOT" && "$PY" -m gsph run billet --resolution coarse --variant "$v" --out "$OUT/billet-$v") || true
  done
  (cd "$ROOT" && "$PY" -m gsph run billet --resolution coarse --variant updated \
     --arrangement unstructured --out "$OUT/billet-updated-unstructured") || true
fi
dirs=(); for n in "${names[@]}"; do dirs+=("$OUT/$n"); done
cd "$ROOT"
"$PY" -m gsph.plots billet "${dirs[@]}" --out "$HERE/billet_force_strain.png"
"$PY" -m gsph.plots billet-config "${dirs[@]}" --out "$HERE/billet_configurations.png"
