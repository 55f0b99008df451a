#!/usr/bin/env bash
# Sticking billet with and without fix gsph/reference blend (the force jump of each reset
# faded out over N steps): the strain at which the indicator trips, where (the particle of
# the least ratio, initial position in units of L), and the mean distance from the finite
# elements at 0.5 / 0.6 / 0.7 (initial spacings), at the three resolutions and both
# arrangements, also with the platens through the end rows' centres (--wall-hold centre), and
# with those and the particles' volumes as quadrature weights (--weight volume), then with resets
# that keep the material points (--remap field, names ...-remap) and with kernels that follow F
# and pulled-back cells as well (--kernels metric --cells pullback, ...-remap-metric), each
# also with the arrivals held on the field (--arrive field, ...-arrive); on the medium
# structured billet also blend over 25 / 100 steps and with resets every 50 / 200 steps. Two
# runs at a time, about 90 min on 2 cores (the fine metric runs take 4-11 min).
# Usage: tools/study_billet_blend.sh [OUTDIR]   (default results/billet-blend)
source "$(dirname "${BASH_SOURCE[0]}")/study_common.sh"
study_init "${1:-}" results/billet-blend
for res in coarse medium fine; do
  for arr in structured unstructured; do
    run "$arr-$res-off" --resolution $res --arrangement $arr &
    run "$arr-$res" --resolution $res --arrangement $arr --blend 50
    wait
  done
done
# with the platens through the end rows' centres, clipping the cells (--wall-hold centre), with
# the cells (names ...-centre) and the particles' own volumes (...-centre-volume) as weights
for w in cell volume; do
  sfx=""
  [[ $w == volume ]] && sfx="-volume"
  for res in coarse medium fine; do
    run "structured-$res-centre$sfx" --resolution $res --blend 50 --wall-hold centre \
      --weight $w &
    run "unstructured-$res-centre$sfx" --resolution $res --arrangement unstructured \
      --blend 50 --wall-hold centre --weight $w
    wait
  done
done
# the best so far: volume weights with resets that keep the material points, and with kernels
# and cells that follow F as well
for opts in remap remap-metric remap-arrive remap-metric-arrive; do
  extra=(--remap field)
  [[ $opts == *metric* ]] && extra+=(--kernels metric --cells pullback)
  [[ $opts == *arrive ]] && extra+=(--arrive field)
  for res in coarse medium fine; do
    run "structured-$res-centre-volume-$opts" --resolution $res --blend 50 --wall-hold centre \
      --weight volume "${extra[@]}" &
    run "unstructured-$res-centre-volume-$opts" --resolution $res --arrangement unstructured \
      --blend 50 --wall-hold centre --weight volume "${extra[@]}"
    wait
  done
done
run m-blend25 --resolution medium --blend 25 &
run m-blend100 --resolution medium --blend 100; wait
run m-e50-blend50 --resolution medium --reset-every 50 --blend 50 &
run m-e200-blend100 --resolution medium --reset-every 200 --blend 100; wait
run m-e50-off --resolution medium --reset-every 50 &
run m-e200-off --resolution medium --reset-every 200; wait
{
  echo "| run | resolution | arrangement | reset every | blend | wall hold | weight | remap | kernels | cells | arrive | trip | least ratio at (X, Y) / L | distance from FE at 0.5 / 0.6 / 0.7 | steps | loop s |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  for s in "$OUT"/*/summary.json; do
    "$PY" - "$s" <<'PYEOF'
import json, sys
from pathlib import Path
s = json.loads(Path(sys.argv[1]).read_text())
L = 2.54
trip = f"{s['unstable_at']:.3f}" if s["unstable_at"] is not None else "none"
lr = s.get("least_ratio") or {}
where = f"({lr['X'] / L:.2f}, {lr['Y'] / L:.2f})" if lr else "-"
fe = {round(r[0], 2): r[1] for r in s.get("fe_position_error", [])}
dist = " / ".join(f"{fe[e]:.2f}" if e in fe else "-" for e in (0.5, 0.6, 0.7))
print(f"| {Path(sys.argv[1]).parent.name} | {s['resolution']} | {s['arrangement']} "
      f"| {s['reset_every']} | {s.get('blend') or 0} | {s.get('wall_hold') or 'face'} "
      f"| {s.get('weight') or 'cell'} | {s.get('remap') or 'none'} "
      f"| {s.get('kernels') or 'grow'} | {s.get('cells') or 'current'} "
      f"| {s.get('arrive') or 'centre'} | {trip} "
      f"| {where} | {dist} "
      f"| {s['steps']} | {s['loop_s']:.1f} |")
PYEOF
  done
} > "$OUT/table.md"
cat "$OUT/table.md"
