#!/usr/bin/env bash
# Sticking billet: stabilization strength (pair_style gsph stabilize alpha) against how far the
# run gets before the indicator trips and against the platen force's error, with the
# finite-element reference (mean of fvir / FE over strains 0.05-0.145). About 15 min on 2 cores.
# Usage: tools/study_billet_stabilize.sh [OUTDIR]   (default results/billet-stabilize)
source "$(dirname "${BASH_SOURCE[0]}")/study_common.sh"
study_init "${1:-}" results/billet-stabilize
for st in quadratic linear; do
  for res in coarse medium fine; do
    for a in 0.3 1.0 2.0 4.0; do
      [[ $res == fine && $a == 4.0 ]] && continue
      for arr in structured unstructured; do
        (cd "$ROOT" && "$PY" -m gsph run billet --resolution "$res" --arrangement "$arr" \
          --stabilizer "$st" --stabilize "$a" --out "$OUT/$st-$res-$a-$arr" > /dev/null) &
      done
      wait
    done
  done
done
"$PY" - "$OUT" "$ROOT" <<'EOF'
import json, sys
from pathlib import Path
import numpy as np
root = Path(sys.argv[2])
sys.path.insert(0, str(root / "python"))
from gsph.plots import read_table
out = Path(sys.argv[1])
fe = json.loads((root / "examples/billet/fe_reference.json").read_text())
ref = np.array(fe["force_strain"])
con = np.array(fe["contact"]["force_strain"])


def err(e, f, r, lo, hi):
    m = (e >= lo) & (e <= min(hi, r[-1, 0]))
    return "%+.1f" % (100 * (np.mean(f[m] / np.interp(e[m], r[:, 0], r[:, 1])) - 1)) if m.sum() > 5 else "-"


print("| stabilizer | alpha | resolution | tripped at (structured / unstructured) "
      "| stresses vs FE, 0.05-0.145 | wall reaction vs FE with contact, 0.3-0.45 / 0.45-0.6 |")
print("|---|---|---|---|---|---|")
for sname in ("quadratic", "linear"):
    for a in ("0.3", "1.0", "2.0", "4.0"):
        for res in ("coarse", "medium", "fine"):
            trip, small, large = [], [], []
            for arr in ("structured", "unstructured"):
                d = out / f"{sname}-{res}-{a}-{arr}"
                if not (d / "summary.json").exists():
                    continue
                s = json.loads((d / "summary.json").read_text())
                trip.append("%.2f" % s["unstable_at"] if s["unstable_at"] else "none")
                col = read_table(d / "table.txt")
                e = col["strain"]
                small.append(err(e, col["fvir"], ref, 0.05, 0.145))
                large.append(err(e, col["force"], con, 0.3, 0.45) + " / " + err(e, col["force"], con, 0.45, 0.6))
            if trip:
                print(f"| {sname} | {a} | {res} | {' / '.join(trip)} | {' / '.join(small)} % | "
                      f"{'; '.join(large)} % |")
EOF
