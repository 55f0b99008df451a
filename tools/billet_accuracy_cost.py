#!/usr/bin/env python3
"""Accuracy against cost on the sticking billet. Every method runs at every resolution to
strain 0.5 (`python -m gsph run billet --strain-end 0.5`, one after the other), and the table
puts its loop time and particle-steps/s next to its errors against the finite elements with
contact (examples/billet/fe_reference.json, fe_fields.npz):

  positions: mean distance of the particles from where the finite elements put the same
             material points at strains 0.3 and 0.5, in % of the billet side L
             (summary key fe_position_error);
  force:     mean wall reaction over strains 0.3-0.5 against the finite elements' platen force.

    .venv/bin/python tools/billet_accuracy_cost.py [--out results/billet-cost] [--quick]
                                                   [--reuse]      (about 12 min; quick:
                                                                   coarse and medium, 1.5 min)

Writes OUT/table.md and prints it; --reuse re-reports the runs already in OUT. Timings come
from one run each on a shared machine: expect +-10-20 %.
"""
import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
from gsph.billet import L, force_ratio  # noqa: E402

# the best sticking options so far: blended resets, platens through the end rows' centres,
# volume weights, resets that keep the material points
BEST = ["--blend", "50", "--wall-hold", "centre", "--weight", "volume", "--remap", "field"]
METHODS = [  # (label, run folder prefix, CLI arguments)
    ("GSPH updated+SCNI (default)", "updated", ["--variant", "updated"]),
    ("GSPH updated+SCNI, linear stabilizer", "updated-linear",
     ["--variant", "updated", "--stabilizer", "linear"]),
    ("GSPH updated+SCNI, best options", "best", ["--variant", "updated", *BEST]),
    ("GSPH best options, metric kernels, pulled-back cells, arrivals on the field", "best-mpa",
     ["--variant", "updated", *BEST, "--kernels", "metric", "--cells", "pullback",
      "--arrive", "field"]),
    ("GSPH total Lagrangian", "total", ["--variant", "total"]),
    ("MACHDYN smd/tlsph", "tlsph", ["--variant", "tlsph"]),
    ("MACHDYN smd/ulsph", "ulsph", ["--variant", "ulsph"]),
]
RESOLUTIONS = ("coarse", "medium", "fine")
STRAIN_END = 0.5
FORCE_BAND = (0.3, 0.5)


def run(out, args, resolution):
    cmd = [sys.executable, "-m", "gsph", "run", "billet", "--resolution", resolution,
           "--strain-end", str(STRAIN_END), *args, "--out", str(out)]
    subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True, timeout=3600)


def row(label, resolution, d, fe):
    s = json.loads((d / "summary.json").read_text())
    pe = {round(e, 2): m for e, m, _ in s.get("fe_position_error") or []}
    dx = s["spacing"]

    def pos(e):
        return f"{100.0 * pe[e] * dx / L:.2f}" if e in pe else "–"

    ratio, rows = force_ratio(s["force_strain"], fe, *FORCE_BAND)
    force = f"{100.0 * (ratio - 1.0):+.1f}" if rows >= 5 else "–"
    reached = s["max_stable_strain"] >= STRAIN_END - 0.01
    return (f"| {label} | {resolution} | {s['particles']} | {s['steps']} | {s['loop_s']:.1f} | "
            f"{s['particle_steps_per_s']:.3g} | {pos(0.3)} | {pos(0.5)} | {force} | "
            f"{'yes' if reached else 'no: %.2f' % s['max_stable_strain']} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "results" / "billet-cost"))
    ap.add_argument("--quick", action="store_true", help="coarse and medium only")
    ap.add_argument("--reuse", action="store_true", help="report the runs already in --out")
    a = ap.parse_args()
    out = Path(a.out)
    fe = np.array(json.loads((ROOT / "examples/billet/fe_reference.json").read_text())
                  ["contact"]["force_strain"])
    lines = [f"Sticking billet to strain {STRAIN_END}: cost and error against the finite "
             "elements with contact.", "",
             "| method | resolution | particles | steps | loop s | particle-steps/s | "
             "positions at 0.3, % of L | at 0.5 | wall reaction 0.3-0.5, % | reached 0.5 |",
             "|" + "---|" * 10]
    for res in RESOLUTIONS[:2] if a.quick else RESOLUTIONS:
        for label, name, args in METHODS:
            d = out / f"{name}-{res}"
            if not a.reuse:
                run(d, args, res)
            if (d / "summary.json").exists():
                lines.append(row(label, res, d, fe))
                print(lines[-1], flush=True)
    (out / "table.md").parent.mkdir(parents=True, exist_ok=True)
    (out / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
