"""Serial and 2-rank runs give the same particle state, also after atoms migrate between ranks;
a restart mid-run continues like the uninterrupted run."""
import numpy as np
import pytest

from conftest import run_lmp
from gsph import billet  # conftest puts python/ on the path
from gsph.plots import read_table

SCENE = """
units si
dimension 3
boundary f f f
atom_style gsph
atom_modify map array
comm_modify vel yes
processors {procs}
lattice sc 0.1
region box block -1 40 -1 7 -1 7
create_box 1 box
region blk block 0 12 0 6 0 6
create_atoms 1 region blk
set group all volume 0.001
set group all diameter 0.4
pair_style {pair}
pair_coeff * *
fix ref all gsph/reference kernel updated every 20{refopt}
fix mat all gsph/material {material}
fix int all gsph/integrate
timestep 2e-7
# translate across the rank boundary while stretching and shearing
velocity all set 5000.0 0 0 units box
velocity all ramp vx 0 100.0 x 0 1.2 sum yes units box
velocity all ramp vy -50.0 50.0 z 0 0.6 sum yes units box
compute p all property/atom Fxx Fyy Fzz sxx syy sxy epsp
"""
MATERIAL = "j2 E 70e9 nu 0.3 sigma0 2e8 H 5e8 rho 2700"
COLS = "id x y z vx vy vz c_p[*]"


def read_dump(path):
    lines = path.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
    data = np.array([[float(v) for v in line.split()] for line in lines[start:]])
    return data[np.argsort(data[:, 0])]


def scene(procs, pair="gsph", refopt=""):
    return SCENE.format(procs=procs, material=MATERIAL, pair=pair, refopt=refopt)


# the default, and the quadratic stabilizer (its partners reach 1.5 supports: ghosts too),
# also with blended resets (their force jumps migrate with the atoms)
@pytest.mark.parametrize("np_,pair,refopt",
                         [(2, "gsph", ""),
                          (2, "gsph stabilize 1 stabilize/length smallest", " shape quadratic"),
                          (2, "gsph stabilize 1 stabilize/length smallest",
                           " shape quadratic blend 15")])
def test_two_ranks_match_serial_after_migration(tmp_path, np_, pair, refopt):
    for tag, procs, nranks in (("serial", "1 1 1", 1), ("mpi", f"{np_} 1 1", np_)):
        work = tmp_path / tag
        work.mkdir()
        (work / "in.run").write_text(scene(procs, pair, refopt) + f"""
run 1000
write_dump all custom final.dump {COLS} modify sort id format float %.17g
""")
        proc = run_lmp(work / "in.run", work, np=nranks)
        if nranks > 1:
            assert f"{np_} by 1 by 1 MPI processor grid" in proc.stdout
    a = read_dump(tmp_path / "serial" / "final.dump")
    b = read_dump(tmp_path / "mpi" / "final.dump")
    assert a.shape == b.shape == (637, 14)
    # the block moved across the rank boundary at x ~ 1.95 and deformed plastically
    assert a[:, 1].min() > 0.9 and a[:, 1].max() > 2.0
    assert a[:, -1].max() > 0.0
    scale = np.abs(a[:, 1:4]).max()
    assert np.abs(a[:, 1:4] - b[:, 1:4]).max() <= 1e-9 * scale
    for k in range(4, a.shape[1]):
        s = max(np.abs(a[:, k]).max(), 1e-30)
        assert np.abs(a[:, k] - b[:, k]).max() <= 1e-8 * s, f"column {k}"


# non-default pair settings: the restart must bring them back without a new pair_style.
# Viscous forces depend on velocity: the continuous run evaluates them with the half-step
# velocity of velocity Verlet, the restarted run's setup with the full-step one, so the two runs
# part at round-off times the viscous share of the force (measured: positions 5e-10, stresses
# 2e-6 relative, as stress = modulus x strain amplifies position differences by E h / sigma).
# With blend 15 the restart at step 130 falls within the fade of the reset at 120.
@pytest.mark.parametrize("pair,tol,tol_fields,shape",
                         [("gsph stabilize 0.1 weight volume", 1e-12, 1e-10, "yes"),
                          ("gsph stabilize 0.1 viscosity 0.2 0.5", 1e-8, 1e-5, "yes"),
                          ("gsph stabilize 1 stabilize/length smallest weight volume", 1e-12,
                           1e-10, "quadratic"),
                          ("gsph stabilize 1 stabilize/length smallest", 1e-12, 1e-10,
                           "quadratic blend 15")])
def test_restart_continues_exactly(tmp_path, pair, tol, tol_fields, shape):
    full = tmp_path / "full"
    split = tmp_path / "split"
    full.mkdir()
    split.mkdir()
    (full / "in.run").write_text(scene("1 1 1", pair, f" shape {shape}") + f"""
run 300
write_dump all custom final.dump {COLS} modify sort id format float %.17g
""")
    run_lmp(full / "in.run", full)
    (split / "in.first").write_text(scene("1 1 1", pair, f" shape {shape}") + """
run 130
print "MAXPARTNERS $(f_ref[3])"
write_restart mid.restart
""")
    first = run_lmp(split / "in.first", split)
    (split / "in.second").write_text(f"""
read_restart mid.restart
fix ref all gsph/reference kernel updated every 20 shape {shape}
fix mat all gsph/material {MATERIAL}
fix int all gsph/integrate
compute p all property/atom Fxx Fyy Fzz sxx syy sxy epsp
run 0 post no
print "MAXPARTNERS $(f_ref[3])"
run 170
write_dump all custom final.dump {COLS} modify sort id format float %.17g
""")
    second = run_lmp(split / "in.second", split)
    # f_ID[3] after the restart: the most partners of the restored rows (not 0), at most the
    # most of any build before it
    maxp = [float(ln.split()[1]) for p_ in (first, second) for ln in p_.stdout.splitlines()
            if ln.startswith("MAXPARTNERS")]
    assert len(maxp) == 2 and 0 < maxp[1] <= maxp[0], maxp
    a = read_dump(full / "final.dump")
    b = read_dump(split / "final.dump")
    assert a.shape == b.shape
    assert a[:, -1].max() > 0.0    # plastic flow happened, so history had to be restored
    # bitwise equality is not expected: LAMMPS reorders atoms on restart, which changes the
    # order of the force sums; the trajectories must agree to round-off
    np.testing.assert_array_equal(a[:, 0], b[:, 0])
    scale = np.abs(a[:, 1:4]).max()
    assert np.abs(a[:, 1:4] - b[:, 1:4]).max() <= tol * scale
    for k in range(4, a.shape[1]):
        s = max(np.abs(a[:, k]).max(), 1e-30)
        assert np.abs(a[:, k] - b[:, k]).max() <= tol_fields * s, f"column {k}"


# remap: the best settings of the sticking billet, whose every reset moves the free particles
REMAP = {"blend": 50, "hold": "centre", "weight": "volume", "remap": "field"}


@pytest.mark.parametrize("spacing,steps,kw",
                         [(0.0, 1000, {}), (1.0, 3700, {}), (None, 1000, REMAP),
                          (None, 1000, {**REMAP, "kernels": "metric", "cells": "pullback"})])
def test_billet_two_ranks_match_serial(tmp_path, spacing, steps, kw):
    """The sticking billet (coarse, as `python -m gsph run billet` writes it): positions after
    1000 steps (strain 0.18, ten reference resets, rows arriving on the walls) on 2 ranks
    within 1e-9 of serial, relative to the billet's size. With fix gsph/reference spacing 1,
    to 3700 steps (strain 0.61), where it rebuilds distorted cells in a widened bound, the
    squeezed centre's a second time (they then keep the cells above 0.94 of the particle
    volumes; 0.82 without the second try), with the quadratic stabilizer's wider partners.
    REMAP: blended resets, platens through the end rows' centres, volume weights and remap
    field, whose resets move the free particles (ten of them in the 1000 steps); also with
    kernels that follow F and cells built pulled back (search and ghost cutoff 16 supports)."""
    dumps = {}
    for np_ in (1, 2):
        d = tmp_path / f"np{np_}"
        d.mkdir()
        billet.write(d, resolution="coarse", spacing=spacing, **kw)
        script = (d / "in.billet").read_text().replace("run 10000000", f"run {steps}")
        script += "write_dump all custom final.dump id x y z modify sort id format float %.17g\n"
        (d / "in.run").write_text(script)
        run_lmp(d / "in.run", d, np=np_)
        dumps[np_] = read_dump(d / "final.dump")
    a, b = dumps[1], dumps[2]
    assert a.shape == b.shape == (420, 4)
    np.testing.assert_array_equal(a[:, 0], b[:, 0])
    assert np.abs(a[:, 1:3] - b[:, 1:3]).max() <= 1e-9 * billet.L
    # it did move: the platens travelled 0.18 L and the sides bulged
    assert a[:, 1].min() < -0.05
    if spacing:
        assert read_table(tmp_path / "np2" / "table.txt")["cells"][-1] > 0.94


def billet_restart_scripts(script, stop, total, tail):
    """The billet script (as billet.write writes it) split at step `stop` of `total`: the
    first part ends with write_restart mid.r, the second reads it (without the commands a
    restart keeps) and runs on; both end with `tail` after their run"""
    first = script.replace("run 10000000", f"run {stop}\nwrite_restart mid.r")
    keep = [("read_restart mid.r" if ln.startswith("read_data") else ln)
            for ln in script.splitlines()
            if ln.split()[:1] not in (["units"], ["dimension"], ["boundary"], ["atom_style"],
                                      ["atom_modify"])]
    second = "\n".join(keep).replace("run 10000000", f"run {total - stop}") + "\n" + tail
    return first, second


def restarted_against_full(script, full, split, stop, total, tail, after_read="", np_second=1):
    """The billet script run to step `total` in `full`, and in `split` to `stop`, written to a
    restart file and continued from it (`after_read`: commands right after read_restart) on
    `np_second` ranks; their final.dump arrays (`tail` writes them)"""
    (full / "in.run").write_text(script.replace("run 10000000", f"run {total}") + tail)
    run_lmp(full / "in.run", full)
    first, second = billet_restart_scripts(script, stop, total, tail)
    if after_read:
        second = second.replace("read_restart mid.r", "read_restart mid.r\n" + after_read)
    (split / "in.first").write_text(first)
    (split / "in.second").write_text(second)
    run_lmp(split / "in.first", split)
    run_lmp(split / "in.second", split, np=np_second)
    return read_dump(full / "final.dump"), read_dump(split / "final.dump")


@pytest.mark.parametrize("kw", [{}, REMAP])
def test_billet_restart_continues(tmp_path, kw):
    """The sticking billet (coarse) restarted at step 1550 of 3000 (strain 0.51) continues
    like the uninterrupted run: within 1e-11 L (measured 8e-13 / 6e-13; 0 after a run 0, 1e-15
    after 10 steps, from LAMMPS's atom sort at the restarted run's setup; the rest round-off
    grown over 1450 steps). The held rows are placed before
    the force evaluation: when the walls moved them after it (hold face, by an offset from this
    step's F), the restart's setup forces belonged to other positions and the run continued
    1.3e-5 away."""
    tail = "write_dump all custom final.dump id x y z vx vy modify sort id format float %.17g\n"
    full, split = tmp_path / "full", tmp_path / "split"
    for d in (full, split):
        d.mkdir()
        billet.write(d, resolution="coarse", **kw)
    script = (full / "in.billet").read_text()
    a, b = restarted_against_full(script, full, split, 1550, 3000, tail)
    assert a.shape == b.shape == (420, 6)
    assert np.abs(a[:, 1:3] - b[:, 1:3]).max() <= 1e-11 * billet.L
    assert a[:, 1].min() < -0.5    # the sides bulged


def test_billet_restart_written_serial_continues_on_two_ranks(tmp_path):
    """A restart file carries the partner rows by atom ID: read on 2 ranks (atoms spread over
    a new decomposition, partners now ghosts) the run goes on like the uninterrupted serial
    one (measured 5.4e-15 L after 1450 steps)"""
    tail = "write_dump all custom final.dump id x y z vx vy modify sort id format float %.17g\n"
    full, split = tmp_path / "full", tmp_path / "split"
    for d in (full, split):
        d.mkdir()
        billet.write(d, resolution="coarse")
    script = (full / "in.billet").read_text()
    a, b = restarted_against_full(script, full, split, 1550, 3000, tail, np_second=2)
    assert a.shape == b.shape == (420, 6)
    assert np.abs(a[:, 1:3] - b[:, 1:3]).max() <= 1e-11 * billet.L
    assert a[:, 1].min() < -0.5    # the sides bulged
    assert "2 MPI tasks" in (split / "log.lammps").read_text()


def test_billet_restart_is_bitwise_between_resets_without_atom_sorting(tmp_path):
    """With LAMMPS's atom sorting off (it re-sorts at every run's setup, so a restarted run sums
    in another order: 1 ulp in the first forces), the sticking billet with the most state
    (blended resets within their fade, remap, arrivals held on the field) restarted at step
    1520 matches the uninterrupted run bit for bit 10 steps later: the restart carries every
    state an ordinary step reads. (Across a reset it does not: the new reference sums its
    candidates in the order of neighbour lists built at other steps, 4e-16 L.)"""
    tail = "write_dump all custom final.dump id x y z vx vy modify sort id format float %.17g\n"
    full, split = tmp_path / "full", tmp_path / "split"
    for d in (full, split):
        d.mkdir()
        billet.write(d, resolution="coarse", **REMAP, arrive="field")
    nosort = "atom_modify map array sort 0 0.0"
    script = (full / "in.billet").read_text().replace("atom_modify map array", nosort)
    assert nosort in script
    a, b = restarted_against_full(script, full, split, 1520, 1530, tail,
                                  after_read="atom_modify sort 0 0.0")
    assert a.shape == b.shape == (420, 6)
    assert np.array_equal(a, b)


# fix balance moves the subdomain boundaries during the run and migrates atoms with LAMMPS's
# Irregular (rcb: to any rank, comm_style tiled) instead of the neighbour exchange
BALANCE = {"shift": ("processors 2 1 1\n", "fix bal all balance 25 1.0 shift x 10 1.0\n"),
           "rcb": ("comm_style tiled\n", "fix bal all balance 25 1.0 rcb\n")}


def balance_imbalances(log_text):
    """(imbalance before the setup's rebalance, largest imbalance after a rebalance) from the
    thermo columns step f_bal f_bal[1] f_bal[3] of a log"""
    rows = []
    lines = log_text.splitlines()
    for k, line in enumerate(lines):
        if line.split()[:2] == ["Step", "f_bal"]:
            for row in lines[k + 1:]:
                vals = row.split()
                if len(vals) != 4 or not vals[0].isdigit():
                    break
                rows.append([float(v) for v in vals])
    return rows[0][3], max(r[1] for r in rows)


@pytest.mark.parametrize("style", ["shift", "rcb"])
def test_dynamic_load_balance_matches_serial(tmp_path, style):
    """The translating J2 block with the total-Lagrangian kernel, whose partner rows are built
    once and must then follow every atom that fix balance moves to another rank: on 2 ranks,
    rebalanced every 25 steps (all atoms start on one rank), it stays within round-off of the
    serial run after 300 steps (measured 9e-16 / 4e-16 in positions, at most 6e-12 of a
    column's largest value in the fields). With the updated kernel the two runs part faster
    on this block, whatever the decomposition (a static split gives the same): a serial run
    with one atom moved by 1e-15 parts by 2e-12 after 1000 steps, 2e-16 with the total kernel"""
    grid, fix = BALANCE[style]
    dumps = {}
    for tag, nranks in (("serial", 1), ("mpi", 2)):
        work = tmp_path / tag
        work.mkdir()
        text = scene("1 1 1", refopt="").replace("kernel updated every 20", "kernel total")
        if nranks == 2:
            text = text.replace("processors 1 1 1\n", grid) + fix
            text += "thermo 25\nthermo_style custom step f_bal f_bal[1] f_bal[3]\n"
        (work / "in.run").write_text(text + f"""
run 300
write_dump all custom final.dump {COLS} modify sort id format float %.17g
""")
        run_lmp(work / "in.run", work, np=nranks)
        dumps[tag] = read_dump(work / "final.dump")
    before, after = balance_imbalances((tmp_path / "mpi" / "log.lammps").read_text())
    assert before == pytest.approx(2.0)    # the block starts on one rank ...
    assert after < 1.1                     # ... and fix balance kept the ranks even
    a, b = dumps["serial"], dumps["mpi"]
    assert a.shape == b.shape == (637, 14)
    assert a[:, 1].max() > 1.45 and a[:, -1].max() > 0.0    # it moved (from 1.2) and flowed
    assert np.abs(a[:, 1:4] - b[:, 1:4]).max() <= 1e-12 * np.abs(a[:, 1:4]).max()
    for k in range(4, a.shape[1]):
        s = max(np.abs(a[:, k]).max(), 1e-30)
        assert np.abs(a[:, k] - b[:, k]).max() <= 1e-10 * s, f"column {k}"


def test_billet_dynamic_load_balance_matches_serial(tmp_path):
    """The sticking billet (coarse, updated kernel, ten resets in 1000 steps) on 2 ranks with
    comm_style tiled and fix balance rcb every 50 steps: within 1e-9 L of serial (measured
    2.6e-15 L)"""
    dumps = {}
    for np_ in (1, 2):
        d = tmp_path / f"np{np_}"
        d.mkdir()
        billet.write(d, resolution="coarse")
        script = (d / "in.billet").read_text()
        if np_ == 2:
            script = script.replace("atom_modify map array",
                                    "atom_modify map array\ncomm_style tiled")
            script = script.replace("run 10000000", "fix bal all balance 50 1.0 rcb\nrun 10000000")
        script = script.replace("run 10000000", "run 1000")
        script += "write_dump all custom final.dump id x y z modify sort id format float %.17g\n"
        (d / "in.run").write_text(script)
        run_lmp(d / "in.run", d, np=np_)
        dumps[np_] = read_dump(d / "final.dump")
    assert "comm_style tiled" in (tmp_path / "np2" / "log.lammps").read_text()
    a, b = dumps[1], dumps[2]
    assert a.shape == b.shape == (420, 4)
    np.testing.assert_array_equal(a[:, 0], b[:, 0])
    assert np.abs(a[:, 1:3] - b[:, 1:3]).max() <= 1e-9 * billet.L
    assert a[:, 1].min() < -0.05


def test_split_from_the_start_matches_serial_off_lattice(tmp_path):
    """The translating J2 block with its lattice jittered by 3 % of the spacing and split over
    2 ranks from the first step (balance x 0.3): after 1000 steps and 50 resets within
    round-off of serial (measured 3.6e-15 of the block's size). On the perfect lattice the two
    part by 0.5-5e-9 (see README): its near-degenerate Voronoi vertices split into tiny faces
    whose shape the round-off decides; with the jitter a serial atom moved by 1e-15 m is
    8e-15 m away after 1000 steps, 1.9e-11 m on the lattice (St. Venant-Kirchhoff)."""
    dumps = {}
    for tag, procs, nranks, extra in (("serial", "1 1 1", 1, ""),
                                      ("mpi", "2 1 1", 2, "balance 1.0 x 0.3\n")):
        work = tmp_path / tag
        work.mkdir()
        text = scene(procs).replace(
            "pair_style gsph",
            "displace_atoms all random 0.003 0.003 0.003 4711 units box\npair_style gsph")
        (work / "in.run").write_text(text + extra + f"""
run 1000
write_dump all custom final.dump {COLS} modify sort id format float %.17g
""")
        out = run_lmp(work / "in.run", work, np=nranks)
        if nranks == 2:
            assert "2 by 1 by 1 MPI processor grid" in out.stdout
        dumps[tag] = read_dump(work / "final.dump")
    a, b = dumps["serial"], dumps["mpi"]
    assert a.shape == b.shape == (637, 14)
    assert a[:, -1].max() > 0.0
    assert np.abs(a[:, 1:4] - b[:, 1:4]).max() <= 1e-12 * np.abs(a[:, 1:4]).max()
