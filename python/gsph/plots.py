"""Figures of the validation scenes from run directories written by `python -m gsph run`.

    python -m gsph.plots billet DIR1 DIR2 ... --out force.png     reaction force vs strain (Fig. 3)
    python -m gsph.plots billet-config DIR1 [DIR2 ...] --out cfg.png   shapes at 0.25/0.5/0.9 (Fig. 2)
    python -m gsph.plots billet-edge DIR1 [DIR2 ...] --out edge.png   frictionless billet: free-edge
                                                                   deviation vs strain, last shapes
    python -m gsph.plots taylor DIR1 [DIR2 ...] --out taylor.png  section y~0 coloured by eps_p,
                                                                   length and foot radius vs time

A run directory holds summary.json, table.txt (the `fix print` table), the data file and dumps:
billet config.dump (frames at average strains 0.25, 0.5, 0.9) and last.<step>.dump (where the run
stopped); Taylor bar config.dump (t = 12 us) and final.dump. MACHDYN runs (table column `step`)
have a wrong TIME in their dumps (MACHDYN's fix smd/adjust_dt changes dt without updating the
time origin), so their frames are placed through the table's step -> time map.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

from . import billet as _billet
from . import taylor as _taylor


# ---------------------------------------------------------------------------------------------
# reading

def read_table(path):
    from .runner import read_table as _rt
    names, table = _rt(Path(path))
    return {n: table[:, k] for k, n in enumerate(names)}


def read_dump(path):
    """Frames of a LAMMPS text dump: list of dicts with step, time (or None), and per-atom
    columns (sorted by id). Not MDAnalysis here: its LAMMPSDUMP parser (2.7) fails on the
    ITEM: TIME header that `dump_modify time yes` writes ("No id column found"), which runs
    with a CFL step need, and it keeps positions in float32."""
    frames = []
    with open(path) as f:
        lines = f.read().splitlines()
    i = 0
    while i < len(lines):
        if not lines[i].startswith("ITEM: TIMESTEP") and not lines[i].startswith("ITEM: TIME"):
            i += 1
            continue
        fr = {"time": None}
        if lines[i].startswith("ITEM: TIME") and not lines[i].startswith("ITEM: TIMESTEP"):
            fr["time"] = float(lines[i + 1])
            i += 2
        fr["step"] = int(lines[i + 1])
        n = int(lines[i + 3])
        i += 5 + 3        # NUMBER OF ATOMS, value, BOX BOUNDS + 3 lines
        cols = lines[i].split()[2:]
        data = np.array([ln.split() for ln in lines[i + 1:i + 1 + n]], float).reshape(n, len(cols))
        data = data[np.argsort(data[:, cols.index("id")])]
        fr.update({c: data[:, k] for k, c in enumerate(cols)})
        frames.append(fr)
        i += 1 + n
    return frames


def read_data_positions(path):
    """id -> initial x y z from a data file written by geometry.write_*_data (last 3 columns)."""
    out = {}
    with open(path) as f:
        lines = f.read().splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("Atoms"))
    for ln in lines[k + 2:]:
        if not ln.strip():
            break
        p = ln.split()
        out[int(p[0])] = [float(v) for v in p[-3:]]
    ids = np.array(sorted(out))
    return ids, np.array([out[i] for i in ids])


class Run:
    def __init__(self, d):
        self.dir = Path(d)
        sj = self.dir / "summary.json"
        self.summary = json.loads(sj.read_text()) if sj.exists() else {}
        self.table = read_table(self.dir / "table.txt")
        self.variant = self.summary.get("variant", self.dir.name)
        self.machdyn = self.variant in ("tlsph", "ulsph")

    @property
    def label(self):
        s = self.summary
        lab = {"tlsph": "MACHDYN smd/tlsph", "ulsph": "MACHDYN smd/ulsph"}.get(
            self.variant, f"GSPH {self.variant}")
        if s.get("arrangement") == "unstructured":
            lab += " (unstructured)"
        if s.get("resolution") not in (None, "coarse"):
            lab += f", {s['resolution']}"
        return lab

    def frame_time(self, fr):
        """Simulation time of a dump frame (the table's step column for MACHDYN runs)."""
        t = self.table
        if "step" in t and t["step"].size:
            return float(np.interp(fr["step"], t["step"], t["t"]))
        return fr["time"]


# ---------------------------------------------------------------------------------------------
# billet

def billet_reference(strain, kind="neohookean"):
    """Frictionless plane-strain closed forms, force per unit thickness on a platen:
    neo-Hookean: the exact homogeneous solution of the package's compressible model
    (billet.homogeneous_force); hypoelastic linear (MACHDYN's model, anchors.md):
    E/(1-nu^2) |ln(1-e)| L0 (1-e)^(-nu/(1-nu))."""
    E, nu, L = _billet.E, _billet.NU, _billet.L
    lam = 1.0 - np.asarray(strain)
    if kind == "neohookean":
        return _billet.homogeneous_force(strain)
    return E / (1 - nu ** 2) * np.abs(np.log(lam)) * L * lam ** (-nu / (1 - nu))


def _fe_reference():
    path = Path(__file__).resolve().parents[2] / "examples" / "billet" / "fe_reference.json"
    return json.loads(path.read_text()) if path.exists() else None


def _stop_text(run):
    s = run.summary
    if s.get("stable"):
        return "reached 0.9"
    at = s.get("unstable_at")
    if at is None and run.table.get("strain") is not None and run.table["strain"].size:
        at = float(run.table["strain"][-1])
    why = s.get("unstable_reason") or s.get("error") or "stopped"
    return f"stopped at {at:.2f}: {why}" if at is not None else why


def plot_billet_force(dirs, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    runs = [Run(d) for d in dirs]
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2))
    e = np.linspace(0, 0.92, 300)
    for ax, logy in zip(axes, (False, True)):
        ax.plot(e, billet_reference(e), color="0.2", lw=2.2, ls="-",
                label="frictionless reference, neo-Hookean (exact, homogeneous)")
        ax.plot(e, billet_reference(e, "hypo"), color="0.5", lw=1.6, ls="--",
                label="frictionless reference, hypoelastic linear (MACHDYN's law)")
        fe = _fe_reference()
        if fe is not None:
            fs, fold = np.array(fe["force_strain"]), fe["fold_onto_platen_at"]
            ok = fs[:, 0] <= fold
            ax.plot(fs[ok, 0], fs[ok, 1], color="goldenrod", lw=4.0, ls="-", alpha=0.8, zorder=0,
                    label="sticking reference: finite elements (tools/fe_billet.py)")
            if "contact" in fe:
                fc = np.array(fe["contact"]["force_strain"])
                fc = fc[fc[:, 0] >= fold]
                ax.plot(fc[:, 0], fc[:, 1], color="goldenrod", lw=2.0, ls="--", zorder=0,
                        label=f"same beyond {fold:.2f}: the folded side surface sticks to the "
                              f"platen (to {fe['contact']['last_converged_strain']:.2f})")
            else:
                ax.plot(fs[~ok, 0], fs[~ok, 1], color="goldenrod", lw=2.0, ls=":", zorder=0,
                        label=f"same beyond {fold:.2f}: no contact, side surface through the "
                              f"platen")
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fmax = 0.0
    for k, r in enumerate(runs):
        t = r.table
        if "strain" not in t or not t["strain"].size:
            continue
        s, F = t["strain"], np.abs(t["force"])
        at = r.summary.get("unstable_at")
        c = colors[k % len(colors)]
        ls = ":" if r.machdyn else "-"
        for ax in axes:
            ax.plot(s, F, color=c, lw=1.3, ls=ls, label=f"{r.label} - {_stop_text(r)}")
            if at is not None:
                j = int(np.argmin(np.abs(s - at)))
                ax.plot(s[j], F[j], "x", color=c, ms=9, mew=2)
        m = s <= 0.8
        if m.any():
            fmax = max(fmax, float(F[m].max()))
    axes[0].set_xlim(0, 0.8)
    axes[0].set_ylim(0, min(1.15 * fmax, 3.0 * billet_reference(0.8)))
    axes[0].set_title("platen force (x: indicator tripped)")
    axes[1].set_yscale("log")
    axes[1].set_xlim(0, 0.95)
    axes[1].set_ylim(1e-2, 2e3)
    axes[1].set_title("same, full range, log scale")
    for ax in axes:
        ax.set_xlabel("average strain (platen travel / initial height)")
        ax.set_ylabel("force per unit thickness")
        ax.grid(alpha=0.3)
    h, lab = axes[0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle(f"Rubber billet, sticking platens, E = {_billet.E}, nu = {_billet.NU}, "
                 f"L = {_billet.L} (coarse: 20 across, end rows on the platens)")
    fig.tight_layout(rect=(0, 0.05 + 0.028 * ((len(runs) + 3) // 2), 1, 0.96))
    fig.savefig(out, dpi=130)
    plt.close(fig)


def billet_frames(run):
    """{target strain: (frame, strain)} for DUMP_STRAINS, plus the last frame ('last')."""
    frames = {}
    speed = run.summary.get("platen_speed", _billet.SPEED)
    cfg = run.dir / "config.dump"
    got = read_dump(cfg) if cfg.exists() else []
    for fr in got:
        e = speed * run.frame_time(fr) / _billet.L
        tgt = min(_billet.DUMP_STRAINS, key=lambda x: abs(x - e))
        if abs(tgt - e) <= 0.01 and tgt not in frames:
            frames[tgt] = (fr, e)
    lasts = sorted(run.dir.glob("last.*.dump"), key=lambda p: int(p.name.split(".")[1]))
    if lasts:
        fr = read_dump(lasts[-1])[-1]
        frames["last"] = (fr, speed * run.frame_time(fr) / _billet.L)
    return frames


def plot_billet_config(dirs, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    runs = [Run(d) for d in dirs]
    targets = list(_billet.DUMP_STRAINS)
    L = _billet.L
    fig, axes = plt.subplots(len(runs), len(targets), figsize=(4.6 * len(targets), 1.9 * len(runs) + 0.9),
                             squeeze=False, gridspec_kw={"width_ratios": [1.0, 1.25, 2.0], "hspace": 0.55})
    norm = matplotlib.colors.Normalize(0.7, 1.3)
    sc = None
    for i, r in enumerate(runs):
        frames = billet_frames(r)
        ms = max(1.5, 1600.0 / max(1, r.summary.get("particles", 400)))
        for j, tgt in enumerate(targets):
            ax = axes[i, j]
            ax.set_xticks([])
            ax.set_yticks([])
            gap = L * (1 - tgt)
            if tgt in frames:
                fr, e = frames[tgt]
                title = f"strain {e:.3f}"
                col = "k"
            elif "last" in frames and frames["last"][1] < tgt:
                fr, e = frames["last"]
                title = f"{tgt} not reached; stopped at {e:.3f}"
                col = "tab:red"
                gap = L * (1 - e)
            else:
                ax.text(0.5, 0.5, "no frame", transform=ax.transAxes, ha="center")
                continue
            # platens (rigid planes, wider than the billet), centred on the billet
            ymid = 0.5 * L
            xs = fr["x"]
            xlo, xhi = float(xs.min()), float(xs.max())
            pad = 0.06 * max(xhi - xlo, L)
            for yy in (ymid - 0.5 * gap, ymid + 0.5 * gap):
                ax.plot([xlo - pad, xhi + pad], [yy, yy], color="0.35", lw=1.5)
            sc = ax.scatter(xs, fr["y"], c=fr.get("J", np.ones_like(xs)), s=ms,
                            cmap="coolwarm", norm=norm, linewidths=0)
            ax.set_xlim(xlo - pad, xhi + pad)
            ax.set_ylim(ymid - 0.5 * gap - 0.1 * L, ymid + 0.5 * gap + 0.1 * L)
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_title(title, fontsize=8, color=col)
            if j == 0:
                ax.set_ylabel(r.label, fontsize=8)
        axes[i, 0].text(0.0, -0.06, _stop_text(r).replace("nearest neighbour", "nn"),
                        transform=axes[i, 0].transAxes, fontsize=7, va="top", color="0.25")
    if sc is not None:
        cb = fig.colorbar(sc, ax=axes, shrink=0.5, pad=0.02)
        cb.set_label("J (MACHDYN: tlsph from its F, ulsph volume ratio)", fontsize=8)
    fig.suptitle("Billet deformed configurations at average strain 0.25 / 0.5 / 0.9 "
                 "(grey lines: platens; red title: the run stopped before)")
    fig.savefig(out, dpi=90, bbox_inches="tight")
    plt.close(fig)


def _short_stop(run):
    """_stop_text without the LAMMPS error text (an inverted particle)."""
    txt = _stop_text(run)
    if "inverted" in txt:
        txt = txt.split(":")[0] + ": a particle inverted"
    return txt.replace("nearest neighbour", "nn").replace(" of the affine spacing", "")


def plot_billet_edge(dirs, out):
    """Frictionless billet: free-edge deviation from straight against strain, with the surface
    bifurcation strain of the material (gsph.billet.surface_instability_strain), and each
    run's last configuration."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    runs = [Run(d) for d in dirs]
    ec = _billet.surface_instability_strain()
    ncol = 3
    nrow = (len(runs) + ncol - 1) // ncol
    fig = plt.figure(figsize=(13, 5.0 + 2.2 * nrow))
    gs = fig.add_gridspec(1 + nrow, ncol, height_ratios=[2.6] + [1.0] * nrow)
    ax = fig.add_subplot(gs[0, :])
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, r in enumerate(runs):
        t = r.table
        if "edge" not in t or not t["edge"].size:
            continue
        ax.semilogy(t["strain"], np.maximum(t["edge"], 1e-4), color=colors[k % len(colors)],
                    lw=1.3, label=f"{r.label} - {_short_stop(r)}")
    ax.axvline(ec, color="k", ls="--", lw=1.2)
    ax.text(ec + 0.005, 12.0, f"surface bifurcation of the\nhomogeneous state: {ec:.3f}",
            fontsize=8)
    ax.set_xlim(0, 0.85)
    ax.set_ylim(1e-3, 30)
    ax.set_xlabel("average strain")
    ax.set_ylabel("free edge: std of x / initial spacing")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("Frictionless billet (symmetric model): deviation of the free edge from the "
                 "straight edge of the homogeneous solution")
    norm = matplotlib.colors.Normalize(0.5, 1.1)
    for k, r in enumerate(runs):
        frames = billet_frames(r)
        if "last" not in frames:
            continue
        fr, e = frames["last"]
        a2 = fig.add_subplot(gs[1 + k // ncol, k % ncol])
        ms = max(0.6, 600.0 / max(1, r.summary.get("particles_per_billet", 400)))
        a2.scatter(fr["x"], fr["y"], c=fr.get("J", np.ones_like(fr["x"])), s=ms,
                   cmap="viridis", norm=norm, linewidths=0)
        a2.set_aspect("equal")
        a2.set_xticks([])
        a2.set_yticks([])
        a2.set_title(f"{r.label}: strain {e:.2f} (last frame; colour J 0.5-1.1)", fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# Taylor bar

def taylor_section(run, frame):
    """Particles of the central y~0 section (chosen by their initial position: the two rows
    nearest y0 = 0) of a dump frame: x, z (mm), eps_p."""
    data = next(run.dir.glob("*.data"))
    ids, x0 = read_data_positions(data)
    ay = np.abs(x0[:, 1])
    sel_ids = set(ids[ay <= ay.min() * 1.01 + 1e-12].tolist())
    m = np.array([int(i) in sel_ids for i in frame["id"]])
    return frame["x"][m] * 1e3, frame["z"][m] * 1e3, frame["epsp"][m]


def plot_taylor(dirs, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    runs = [Run(d) for d in dirs]
    fig = plt.figure(figsize=(4.2 * len(runs) + 5.5, 6.2))
    gs = fig.add_gridspec(2, len(runs) + 1, width_ratios=[1.0] * len(runs) + [1.5])
    vmax = 0.0
    sections = []
    for r in runs:
        shots = []
        cfg = r.dir / "config.dump"
        for fr in (read_dump(cfg) if cfg.exists() else [])[:1]:
            shots.append((fr, r.frame_time(fr)))
        fin = r.dir / "final.dump"
        if fin.exists():
            fr = read_dump(fin)[-1]
            shots.append((fr, float(r.table["t"][-1]) if "t" in r.table else None))
        secs = [(taylor_section(r, fr), t) for fr, t in shots]
        vmax = max([vmax] + [float(s[2].max()) for s, _ in secs])
        sections.append(secs)
    norm = matplotlib.colors.Normalize(0.0, max(vmax, 0.1))
    sc = None
    for k, (r, secs) in enumerate(zip(runs, sections)):
        ax = fig.add_subplot(gs[:, k])
        off = 0.0
        for (x, z, ep), t in secs:
            sc = ax.scatter(x + off, z, c=ep, s=9, cmap="viridis", norm=norm, linewidths=0)
            lab = f"t = {t * 1e6:.0f} us" if t is not None else ""
            ax.text(off, -2.0, lab, ha="center", fontsize=8)
            off += 20.0
        ax.axhline(0.0, color="0.3", lw=2)
        ax.set_aspect("equal")
        ax.set_xlim(-10, off - 10)
        ax.set_ylim(-3.5, 34)
        ax.set_xlabel("x (mm), section y~0")
        ax.set_ylabel("z (mm)")
        s = r.summary
        ax.set_title(f"{r.label}\nL_f {s.get('final_length_mm', float('nan')):.2f} mm, "
                     f"r_f {s.get('foot_radius_mm', float('nan')):.2f} mm, "
                     f"max eps_p {s.get('max_plastic_strain', float('nan')):.2f}", fontsize=8)
    if sc is not None:
        cb = fig.colorbar(sc, ax=fig.axes, shrink=0.5, location="bottom", pad=0.12)
        cb.set_label("equivalent plastic strain")
    axL = fig.add_subplot(gs[0, -1])
    axR = fig.add_subplot(gs[1, -1], sharex=axL)
    for r in runs:
        t = r.table
        if "t" not in t:
            continue
        axL.plot(t["t"] * 1e6, t["Lf_mm"], label=r.label)
        axR.plot(t["t"] * 1e6, t["rf_mm"], label=r.label)
    lo, val, hi = 21.22, 21.42, 21.64
    axL.axhspan(lo, hi, color="0.85", label="converged FE, L_f 21.42 mm")
    axR.axhspan(7.0, 7.3, color="0.85", label="converged FE, r_f 7.1-7.2 mm")
    axR.plot([12.0], [5.45], "k*", ms=10, label="12 us: r ~ 5.45 mm")
    axL.set_ylabel("length (mm)")
    axR.set_ylabel("foot radius (mm)")
    axR.set_xlabel("time (us)")
    for ax in (axL, axR):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Taylor bar, copper-like, 227 m/s onto a rigid frictionless wall")
    fig.savefig(out, dpi=130, bbox_inches="tight")
    plt.close(fig)


# ---------------------------------------------------------------------------------------------

def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m gsph.plots", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("kind", choices=["billet", "billet-config", "billet-edge", "taylor"])
    p.add_argument("dirs", nargs="+", help="run directories (python -m gsph run ... --out DIR)")
    p.add_argument("--out", required=True, help="image file (png, pdf, svg)")
    a = p.parse_args(argv)
    {"billet": plot_billet_force, "billet-config": plot_billet_config,
     "billet-edge": plot_billet_edge, "taylor": plot_taylor}[a.kind](a.dirs, a.out)
    print(a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
