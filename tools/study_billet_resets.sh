#!/usr/bin/env bash
# Sticking billet: strain at which the indicator trips against the step factor (--cfl), the
# reference reset interval (--reset-every) and the loading rate (--platen-speed, with the reset
# interval scaled so that the rebuilds per unit strain stay the default's), medium resolution
# unless the name says otherwise (c- coarse, f- fine, u unstructured). Two runs at a time,
# about 15 min on 2 cores.
# Usage: tools/study_billet_resets.sh [OUTDIR]   (default results/billet-resets)
source "$(dirname "${BASH_SOURCE[0]}")/study_common.sh"
study_init "${1:-}" results/billet-resets
run m-default --resolution medium & run m-cfl0.15 --resolution medium --cfl 0.15; wait
run m-cfl0.1 --resolution medium --cfl 0.1 &
run m-cfl0.1-e300 --resolution medium --cfl 0.1 --reset-every 300; wait
run m-e300 --resolution medium --reset-every 300 &
run m-e1000 --resolution medium --reset-every 1000; wait
run m-e3000 --resolution medium --reset-every 3000 &
run c-e1000 --resolution coarse --reset-every 1000; wait
run mu-e1000 --resolution medium --arrangement unstructured --reset-every 1000 &
run f-e1000 --resolution fine --reset-every 1000; wait
run fu-e1000 --resolution fine --arrangement unstructured --reset-every 1000 &
run m-v0.5-e200 --resolution medium --platen-speed 0.025 --reset-every 200; wait
run c-default --resolution coarse &
run c-v0.5-e200 --resolution coarse --platen-speed 0.025 --reset-every 200; wait
run c-v0.25-e400 --resolution coarse --platen-speed 0.0125 --reset-every 400
{
  echo "| run | resolution | arrangement | cfl | reset every | platen speed | trip | steps |"
  echo "|---|---|---|---|---|---|---|---|"
  for s in "$OUT"/*/summary.json; do
    "$PY" - "$s" <<'PYEOF'
import json, sys
from pathlib import Path
s = json.loads(Path(sys.argv[1]).read_text())
trip = f"{s['unstable_at']:.3f}" if s["unstable_at"] is not None else "none"
print(f"| {Path(sys.argv[1]).parent.name} | {s['resolution']} | {s['arrangement']} | {s['cfl']} "
      f"| {s['reset_every']} | {s['platen_speed']} | {trip} | {s['steps']} |")
PYEOF
  done
} > "$OUT/table.md"
cat "$OUT/table.md"
