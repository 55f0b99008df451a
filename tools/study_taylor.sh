#!/usr/bin/env bash
# Taylor bar study: GSPH at three resolutions with the scene's stabilization (alpha 0.01), the
# same with alpha 0 (the paper's method alone) and 0.03, variants and MACHDYN at the coarse one.
# About 35 minutes on 2 cores; results in OUT (default results/taylor), one folder per run.
source "$(dirname "${BASH_SOURCE[0]}")/study_common.sh"
study_init "${1:-}" results/taylor
for res in coarse medium fine; do
  "$PY" -m gsph run taylor-bar --resolution "$res" --out "$OUT/updated-$res"
  "$PY" -m gsph run taylor-bar --resolution "$res" --stabilize 0 --out "$OUT/alpha0-$res" || true
  "$PY" -m gsph run taylor-bar --resolution "$res" --stabilize 0.03 --out "$OUT/alpha0.03-$res" || true
done
for v in adaptive total nodal updated-noav updated-cell wall wall-volume tlsph; do
  "$PY" -m gsph run taylor-bar --resolution coarse --variant "$v" --out "$OUT/$v-coarse" || true
done
"$PY" -m gsph.study_table taylor "$OUT" > "$OUT/table.md"
cat "$OUT/table.md"
