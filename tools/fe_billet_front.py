#!/usr/bin/env python3
"""The front of the sticking billet in the finite elements with contact, and how far their
solution is converged there (16 against 32 elements per quarter side).

With sticking platens the side surface rolls onto the platens; what is still free of them forms
the billet's front. Per field strain this prints how much of the original side is still free
(gsph.billet.fe_free_side: its initial length, in medium / fine particle rows, and its mean
stretch along the front), the stretches of the side's midpoint (on the midplane, the tip of
the front), and where two meshes put the material points of the structured billets
(gsph.billet.fe_field_difference).

    .venv/bin/python tools/fe_billet_front.py [--solve 32] [--out examples/billet/fe_front.md]

--solve N first writes examples/billet/fe_fields_N.npz (tools/fe_billet.py's fields at N
elements per quarter side; N = 32 takes about 20 min) unless it exists.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "tools"))
from gsph import billet  # noqa: E402


def tip_stretches(fields, k, eps=1e-5):
    """Singular values of the finite elements' F at the side's midpoint (0, L/2), from central
    differences along the side and one-sided inwards (the point is on the surface)."""
    X = np.array([[eps, 0.5 * billet.L]])
    pos = lambda d: billet.fe_positions(fields, X + d, k)[0]    # noqa: E731
    gx = (pos([eps, 0.0]) - pos([0.0, 0.0])) / eps
    gy = (pos([0.0, eps]) - pos([0.0, -eps])) / (2.0 * eps)
    return np.linalg.svd(np.column_stack([gx, gy]), compute_uv=False)


def front_table(fields, name):
    rows = [f"### {name} ({int(fields['n'])} elements per quarter side)", "",
            "| strain | side still free | its initial length in medium / fine rows | its mean "
            "stretch | stretches at the side's midpoint |", "|---|---|---|---|---|"]
    for k, t in enumerate(np.asarray(fields["strains"])):
        length0, stretch = billet.fe_free_side(fields, k)
        s = tip_stretches(fields, k)
        rows.append(f"| {t:g} | {100 * length0 / billet.L:.1f} % | "
                    f"{length0 / (billet.L / 40):.1f} / {length0 / (billet.L / 80):.1f} | "
                    f"{stretch:.2f} | {s[0]:.2f} / {s[1]:.2f} |")
    return rows


def difference_table(fa, fb):
    sa, sb = np.asarray(fa["strains"]), np.asarray(fb["strains"])
    rows = [f"### Where {int(fa['n'])} and {int(fb['n'])} elements put the billets' material "
            "points", "", "Mean / largest distance in each billet's own spacings (structured, "
            "n across; the largest with its material point X in spacings):", "",
            "| strain | coarse (20) | medium (40) | fine (80) |", "|---|---|---|---|"]
    for ka, t in enumerate(sa):
        kb = np.where(np.isclose(sb, t))[0]
        if not len(kb):
            continue
        cells = []
        for n in (20, 40, 80):
            m, mx, X = billet.fe_field_difference(fa, fb, n, ka, int(kb[0]))
            dx = billet.L / n
            cells.append(f"{m:.3f} / {mx:.2f} at ({X[0] / dx:.1f}, {X[1] / dx:.1f})")
        rows.append(f"| {t:g} | " + " | ".join(cells) + " |")
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--solve", type=int, default=32,
                    help="elements per quarter side of the second solution (default 32)")
    ap.add_argument("--out", default=str(ROOT / "examples" / "billet" / "fe_front.md"))
    a = ap.parse_args()
    second = ROOT / "examples" / "billet" / f"fe_fields_{a.solve}.npz"
    if not second.exists():
        import fe_billet
        print(f"solving with {a.solve} elements per quarter side (minutes) ...", flush=True)
        fe_billet.write_fields(a.solve, out=second)
    f16, f2 = np.load(billet.FE_FIELDS), np.load(second)
    lines = ["# The sticking billet's front in the finite elements with contact", "",
             f"Written by `tools/fe_billet_front.py` from `{billet.FE_FIELDS.name}` and "
             f"`{second.name}`.", ""]
    lines += front_table(f16, billet.FE_FIELDS.name) + [""]
    lines += front_table(f2, second.name) + [""]
    lines += difference_table(f16, f2) + [""]
    text = "\n".join(lines)
    print(text)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(text)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
