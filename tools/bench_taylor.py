#!/usr/bin/env python3
"""Taylor-bar benchmark: GSPH vs MACHDYN smd/tlsph at equal particle counts (same run), and
the cost of each optional effect switched on vs off (fixed step count and time step).

  .venv/bin/python tools/bench_taylor.py [--resolutions coarse medium] [--steps 400]

Prints tables; writes results/bench/bench_taylor.json and examples/benchmarks/bench_taylor.md.
Timing is wall clock of LAMMPS's loop on a shared 2-core machine: single runs, noisy."""
import argparse
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
from gsph import taylor  # noqa: E402
from gsph.runner import fmt_load, git_state, lmp_binary, loop_time, mpi_env  # noqa: E402

JC = ("johnson_cook E 117e9 nu 0.35 A 0.4e9 B 0.1e9 n 1.0 C 0.01 m 1.0 eps0 1 Tr 293 Tm 1356 "
      "Cp 385 chi 0.9 rho 8930 rate {r} soften {s} heat {h}")
EFFECTS = [
    ("j2, no effects", {}),
    ("j2, effects named but zero (viscosity 0 0)", {"visc0": True}),
    ("j2 + viscosity", {"visc": True}),
    ("j2 + stabilization", {"stab": True}),
    ("johnson_cook, rate/soften/heat off", {"mat": JC.format(r=0, s=0, h=0)}),
    ("johnson_cook, rate on", {"mat": JC.format(r=1, s=0, h=0)}),
    ("johnson_cook, rate+soften+heat on", {"mat": JC.format(r=1, s=1, h=1)}),
]


def run_lmp(workdir, script):
    (workdir / "in.bench").write_text(script)
    t0 = time.perf_counter()
    subprocess.run([lmp_binary(), "-in", "in.bench", "-log", "log.lammps", "-nocite"], cwd=workdir,
                   env=mpi_env(), check=True, capture_output=True, text=True)
    return loop_time((workdir / "log.lammps").read_text()), time.perf_counter() - t0


def effect_script(base, steps, dt, opts):
    s = base
    # strip the scene's own effects, then add the ones asked for
    s = re.sub(r" stabilize \S+", "", s)
    s = re.sub(r" viscosity \S+ \S+", "", s)
    s = s.replace(" shape yes", "")
    if opts.get("stab"):
        s = s.replace("pair_style gsph cutfactor", "pair_style gsph stabilize 0.03 cutfactor")
        s = re.sub(r"(fix ref all gsph/reference [^\n]*)", r"\1 shape yes", s)
    if opts.get("visc0"):
        s = s.replace("pair_style gsph cutfactor", "pair_style gsph viscosity 0.0 0.0 cutfactor")
    if opts.get("visc"):
        s = s.replace("pair_style gsph cutfactor", "pair_style gsph viscosity 0.06 0.0 cutfactor")
    if opts.get("mat"):
        s = re.sub(r"fix mat all gsph/material j2 [^\n]*", "fix mat all gsph/material " + opts["mat"], s)
    s = s.replace("fix int all gsph/integrate cfl 0.3", "fix int all gsph/integrate")
    s = re.sub(r"fix halt all halt[^\n]*\n", "", s)
    s = re.sub(r"fix out all print[^\n]*\n", "", s)
    s = re.sub(r"run 1000000\n", f"timestep {dt}\nrun {steps}\n", s)
    s = re.sub(r"write_dump[^\n]*\n", "", s)
    s = re.sub(r"dump [^\n]*\n", "", s)
    s = re.sub(r"dump_modify[^\n]*\n", "", s)
    return s


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--resolutions", nargs="+", default=["coarse", "medium"])
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--out", default=str(ROOT / "results" / "bench" / "taylor"))
    ap.add_argument("--summary", default=str(ROOT / "examples" / "benchmarks" / "bench_taylor.md"))
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    started, load0 = time.strftime("%Y-%m-%dT%H:%M:%S"), os.getloadavg()
    rows = []
    # 1. whole Taylor bar, each code with its own settings and step, to t = 80 us
    for res in a.resolutions:
        # updated: the bar and its mirror image (2N particles, symmetry plane = wall);
        # wall-volume: the same method with fix gsph/wall (N particles, as tlsph)
        for variant in ("updated", "wall-volume", "tlsph"):
            d = out / f"{variant}-{res}"
            subprocess.run([sys.executable, "-m", "gsph", "run", "taylor-bar", "--resolution", res,
                            "--variant", variant, "--out", str(d)], check=True, cwd=ROOT,
                           env=mpi_env(), capture_output=True, text=True)
            s = json.loads((d / "summary.json").read_text())
            rows.append({k: s.get(k) for k in ("variant", "resolution", "particles", "steps",
                                               "loop_s", "particle_steps_per_s",
                                               "final_length_mm", "foot_radius_mm",
                                               "max_plastic_strain")})
    # 2. cost of each effect: same particles, same fixed dt, same number of steps
    eff = []
    d0 = out / "effects"
    d0.mkdir(exist_ok=True)
    taylor.write(d0, resolution="coarse")
    base = (d0 / "in.taylor").read_text()
    dt = 4e-8
    for name, opts in EFFECTS:
        d = d0 / re.sub(r"\W+", "_", name)
        d.mkdir(exist_ok=True)
        (d / "bar.data").write_text((d0 / "bar.data").read_text())
        best = None
        for _ in range(2):    # best of two: the machine is shared
            lt, _ = run_lmp(d, effect_script(base, a.steps, dt, opts))
            best = lt if best is None or lt[0] < best[0] else best
        eff.append({"case": name, "loop_s": best[0], "steps": best[1],
                    "particle_steps_per_s": best[2] * best[1] / best[0]})
    t0 = eff[0]["loop_s"]
    for e in eff:
        e["vs_j2_no_effects"] = e["loop_s"] / t0
    (out / "bench_taylor.json").write_text(json.dumps({"runs": rows, "effects": eff}, indent=1))
    lines = ["| code | resolution | particles | steps | loop s | particle-steps/s | L_f mm | r_f mm | max eps_p |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['variant']} | {r['resolution']} | {r['particles']} | {r['steps']} | "
                     f"{r['loop_s']:.1f} | {r['particle_steps_per_s']:.3g} | {r['final_length_mm']:.2f} | "
                     f"{r['foot_radius_mm']:.2f} | {r['max_plastic_strain']:.2f} |")
    ratio = ["", "| resolution | gsph variant | gsph/tlsph particle-steps/s | "
             "tlsph loop / gsph loop (time to solution) |", "|---|---|---|---|"]
    for res in a.resolutions:
        t = next(r for r in rows if r["variant"] == "tlsph" and r["resolution"] == res)
        for v in ("updated", "wall-volume"):
            g = next(r for r in rows if r["variant"] == v and r["resolution"] == res)
            ratio.append(f"| {res} | {v} | "
                         f"{g['particle_steps_per_s'] / t['particle_steps_per_s']:.2f} | "
                         f"{t['loop_s'] / g['loop_s']:.2f} |")
    effl = ["", f"Effects, coarse bar, {a.steps} steps of dt = {dt} s (no CFL, no halting):", "",
            "| case | loop s | particle-steps/s | time vs j2 without effects |", "|---|---|---|---|"]
    for e in eff:
        effl.append(f"| {e['case']} | {e['loop_s']:.2f} | {e['particle_steps_per_s']:.3g} | "
                    f"{e['vs_j2_no_effects']:.3f} |")
    effl += ["", "The johnson_cook rows use A = sigma0, B = H, n = 1: the hardening curve of j2. With "
             "every effect off the difference to j2 is Johnson-Cook's general hardening law (a "
             "bracketed Newton return with a pow per iteration, j2's linear law returns in closed "
             "form), not an effect: rate, softening and heating are template flags of the law, "
             "compiled out when off. The row of effects named but zero runs the same code as "
             "the first (viscosity 0 0 switches it off): its difference is the machine's noise."]
    text = "\n".join(lines + ratio + effl)
    print(text)
    summ = Path(a.summary)
    head = ("# Benchmark: Taylor bar, GSPH vs MACHDYN smd/tlsph, and the cost of optional effects\n\n"
            "`.venv/bin/python tools/bench_taylor.py` (shared 2-core machine, single runs).\n"
            "Each code runs the whole impact to 80 us with its own settings and CFL step "
            f"(GSPH: SCNI, stabilize {taylor.STABILIZE}, viscosity 0.06, weight volume, prune "
            f"{taylor.PRUNE}, search {taylor.SEARCH}, cap {taylor.CAP}; `updated` = the bar and "
            "its mirror image (2N particles), `wall-volume` = fix gsph/wall (N particles); "
            "tlsph: anchors.md settings).\n\n"
            f"Run of {started}, git {git_state()}; load average {fmt_load(load0)} at the start, "
            f"{fmt_load(os.getloadavg())} at the end (1/5/15 min). Single runs of a shared "
            "machine: compare the ratios, taken in the same run, rather than loop times across "
            "runs.\n\n")
    summ.write_text(head + text + "\n")


if __name__ == "__main__":
    main()
