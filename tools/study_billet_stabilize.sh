#!/usr/bin/env bash
# Sticking billet: stabilization strength (pair_style gsph stabilize alpha) against how far the
# run gets before the indicator trips and against the platen force's error, with the
# finite-element reference (mean of fvir / FE over strains 0.05-0.145). About 8 min on 2 cores.
# Usage: tools/study_billet_stabilize.sh [OUTDIR]   (default results/billet-stabilize)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/.venv/gsph-env.sh"
PY="$ROOT/.venv/bin/python"
OUT="${1:-$ROOT/results/billet-stabilize}"
mkdir -p "$OUT"
for res in coarse medium fine; do
  for a in 0.3 1.0 2.0 4.0; do
    [[ $res == fine && $a == 4.0 ]] && continue
    for arr in structured unstructured; do
      (cd "$ROOT" && "$PY" -m gsph run billet --resolution "$res" --arrangement "$arr" \
        --stabilize "$a" --out "$OUT/$res-$a-$arr" > /dev/null) &
    done
    wait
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
print("| alpha | resolution | tripped at (structured / unstructured) | stresses vs FE, 0.05-0.145 |")
print("|---|---|---|---|")
for a in ("0.3", "1.0", "2.0", "4.0"):
    for res in ("coarse", "medium", "fine"):
        trip, err = [], []
        for arr in ("structured", "unstructured"):
            d = out / f"{res}-{a}-{arr}"
            if not (d / "summary.json").exists():
                continue
            s = json.loads((d / "summary.json").read_text())
            trip.append("%.2f" % s["unstable_at"] if s["unstable_at"] else "none")
            col = read_table(d / "table.txt")
            st, fv = col["strain"], col["fvir"]
            m = (st >= 0.05) & (st <= 0.145)
            err.append("%+.1f" % (100 * (np.mean(fv[m] / np.interp(st[m], ref[:, 0], ref[:, 1])) - 1)))
        if trip:
            print(f"| {a} | {res} | {' / '.join(trip)} | {' / '.join(err)} % |")
EOF
