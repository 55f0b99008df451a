#!/usr/bin/env bash
# Billet study: GSPH updated+SCNI (stabilized) at three resolutions, structured and
# unstructured, plus the comparison variants at the coarse resolution. Results: results/billet/.
source "$(dirname "${BASH_SOURCE[0]}")/study_common.sh"
study_init "${1:-}" results/billet
for res in coarse medium fine; do
  for arr in structured unstructured; do
    "$PY" -m gsph run billet --resolution "$res" --arrangement "$arr" --out "$OUT/updated-$arr-$res"
    # the earlier stabilizer (linear basis, sqrt(V) length), for comparison
    "$PY" -m gsph run billet --resolution "$res" --arrangement "$arr" --stabilizer linear \
      --out "$OUT/updated-linear-$arr-$res"
  done
done
# frictionless platens by symmetry (billet + mirror image, periodic box shrinking in y)
for res in coarse medium fine; do
  for arr in structured unstructured; do
    "$PY" -m gsph run billet --resolution "$res" --arrangement "$arr" --platen symmetric \
      --out "$OUT/symmetric-$arr-$res" || true
  done
done
for v in total eulerian nodal updated-unstab total-unstab eulerian-unstab nodal-unstab tlsph ulsph; do
  "$PY" -m gsph run billet --resolution coarse --variant "$v" --out "$OUT/$v-structured-coarse" || true
done
# frictionless billet: free-edge deviation against the surface bifurcation strain
R="$OUT"
"$PY" -m gsph.plots billet-edge "$R"/symmetric-structured-{coarse,medium,fine} \
  "$R"/symmetric-unstructured-{coarse,medium,fine} --out "$ROOT/examples/billet/billet_surface_mode.png"
# trips and particle positions against the finite elements (mean (max) distance, spacings)
"$PY" -m gsph.study_table billet "$R" | tee "$R/positions.md"
