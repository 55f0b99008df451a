#!/usr/bin/env bash
# Sticking billet at 10 ... 40 particles across, the defaults and the most accurate option set
# (--blend 50 --wall-hold centre --weight volume --remap field --kernels metric --cells
# pullback --arrive field): the strain at which the indicator trips (none: it reached the end,
# 0.92) and the mean distance from the finite elements with contact at 0.6 / 0.7 / 0.8 (% of
# L); smd/tlsph and smd/ulsph at 10 ... 16 across; examples/billet/billet_configurations_best.png.
# Two runs at a time, about 8 min on 2 cores.
# Usage: tools/study_billet_across.sh [OUTDIR]   (default results/billet-across)
source "$(dirname "${BASH_SOURCE[0]}")/study_common.sh"
study_init "${1:-}" results/billet-across
BEST=(--blend 50 --wall-hold centre --weight volume --remap field --kernels metric --cells pullback
  --arrive field)
ACROSS=(10 12 14 16 18 20 24 28 32 40)
for n in "${ACROSS[@]}"; do
  for arr in structured unstructured; do
    run "default-$arr-$n" --resolution "$n" --arrangement $arr &
    run "best-$arr-$n" --resolution "$n" --arrangement $arr "${BEST[@]}"
    wait
  done
done
# MACHDYN on the billets that GSPH carries to the end
PEERS=(10 12 14 16)
for n in "${PEERS[@]}"; do
  for arr in structured unstructured; do
    run "tlsph-$arr-$n" --resolution "$n" --arrangement $arr --variant tlsph &
    run "ulsph-$arr-$n" --resolution "$n" --arrangement $arr --variant ulsph
    wait
  done
done
"$PY" - "$OUT" "${ACROSS[@]}" <<'PYEOF' | tee "$OUT/table.md"
import json, sys
from pathlib import Path
out, across = Path(sys.argv[1]), sys.argv[2:]
L = 2.54


def cell(name):
    s = json.loads((out / name / "summary.json").read_text())
    trip = s["unstable_at"]
    t = "none" if trip is None else f"{trip:.3f}"
    why = s.get("unstable_reason") or ""
    t += " (inv.)" if "inverted" in why else " (lost atoms)" if "Lost atoms" in why else ""
    fe = {round(r[0], 2): r[1] * s["spacing"] / L * 100 for r in s.get("fe_position_error") or []}
    return t, " / ".join(f"{fe[e]:.2f}" if e in fe else "-" for e in (0.6, 0.7, 0.8))


print("| across | default: trip s / u | best set: trip s / u | best set: distance from FE at "
      "0.6 / 0.7 / 0.8, % of L (s) |")
print("|---|---|---|---|")
for n in across:
    ds, du = cell(f"default-structured-{n}"), cell(f"default-unstructured-{n}")
    bs, bu = cell(f"best-structured-{n}"), cell(f"best-unstructured-{n}")
    print(f"| {n} | {ds[0]} / {du[0]} | {bs[0]} / {bu[0]} | {bs[1]} |")
print()
print("| across | smd/tlsph: trip s / u | smd/ulsph: trip s / u |")
print("|---|---|---|")
for n in across:
    if not (out / f"tlsph-structured-{n}" / "summary.json").exists():
        continue
    t = [cell(f"{v}-{a}-{n}")[0] for v in ("tlsph", "ulsph") for a in ("structured", "unstructured")]
    print(f"| {n} | {t[0]} / {t[1]} | {t[2]} / {t[3]} |")
PYEOF
# deformed configurations at 0.25 / 0.5 / 0.9: 16 across (passes) and 40 across (trips)
"$PY" -m gsph.plots billet-config "$OUT"/best-structured-16 "$OUT"/best-unstructured-16 \
  "$OUT"/best-structured-40 "$OUT"/best-unstructured-40 \
  --out "$ROOT/examples/billet/billet_configurations_best.png" 2> /dev/null
