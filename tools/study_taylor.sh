#!/usr/bin/env bash
# Taylor bar study: GSPH at four resolutions, variants and MACHDYN at the coarse one.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/.venv/gsph-env.sh"
PY="$ROOT/.venv/bin/python"
OUT="${1:-$ROOT/results/taylor}"
for res in coarse medium fine xfine; do
  "$PY" -m gsph run taylor-bar --resolution "$res" --out "$OUT/updated-$res"
done
for v in adaptive total nodal updated-unstab updated-noav tlsph; do
  "$PY" -m gsph run taylor-bar --resolution coarse --variant "$v" --out "$OUT/$v-coarse" || true
done
