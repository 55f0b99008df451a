"""A simulation split into many short runs must continue like one long run."""
import numpy as np
import pytest

from conftest import block_3d

# an 8^3 block translating at 30 m/s through LAMMPS's sort bins while it vibrates, resets
# every 20 steps
SCENE = block_3d("-4 12 -4 12 -4 12", "0 8 0 8 0 8", spacing=0.001, volume=1e-9,
                 diameter=0.004) + """
velocity all ramp vx -5.0 5.0 x 0 0.008 sum no units box
velocity all ramp vz -5.0 5.0 x 0 0.008 sum yes units box
velocity all set 30 NULL NULL sum yes units box
pair_style gsph cutfactor 2.0
pair_coeff * *
fix ref all gsph/reference kernel updated every 20
fix mat all gsph/material linear E 1.0e9 nu 0.3 rho 1000.0
fix int all gsph/integrate
timestep 1e-7
"""


def final_state(inst, runs):
    inst.commands_string(SCENE + "".join(f"run {n} post no\n" for n in runs))
    n = inst.get_natoms()
    ids = np.asarray(inst.numpy.extract_atom("id")[:n])
    order = np.argsort(ids)
    x = np.asarray(inst.numpy.extract_atom("x")[:n])[order]
    v = np.asarray(inst.numpy.extract_atom("v")[:n])[order]
    return x, v, inst.extract_fix("ref", 0, 1, 0)


def test_many_short_runs_continue_like_one(lmp):
    """Every run's setup sorts the atoms and restarts LAMMPS's count of neighbour builds, which
    stamped fix gsph/reference's compact candidate list: a stamp from an earlier run matched
    again with other atom indices, and a later reset built cells from the wrong candidates
    (this case stopped at a later reset with a cell reaching beyond its search radius).
    Measured now: positions within 9e-17 m, velocities 7e-13 of the single run after 400
    steps."""
    from conftest import new_lmp
    x1, v1, builds1 = final_state(lmp, [400])
    with new_lmp() as other:
        x2, v2, builds2 = final_state(other, [5] * 80)
    assert builds1 == builds2 == 21    # the first build and 20 resets
    assert np.abs(x1 - x2).max() < 1e-13    # spacing 1e-3 m
    assert np.abs(v1 - v2).max() < 1e-8 * np.abs(v1).max()


# a 6^3 plastic block squeezed along x by its initial velocities, with bulk viscosity
VISCOUS = block_3d("-4 10 -4 10 -4 10", "0 5 0 5 0 5", spacing=0.001, volume=1e-9,
                   diameter=0.004) + """
atom_modify sort 0 0.0
comm_modify vel yes
velocity all ramp vx 100.0 -100.0 x 0 0.005 sum no units box
pair_style gsph viscosity 0.5 1.0
pair_coeff * *
fix ref all gsph/reference kernel updated every 20
fix mat all gsph/material j2 E 117e9 nu 0.35 sigma0 0.4e9 H 0.1e9 rho 8930
fix int all gsph/integrate cfl 0.3
"""


def viscous_state(inst, script):
    inst.commands_string(script)
    n = inst.get_natoms()
    order = np.argsort(np.asarray(inst.numpy.extract_atom("id")[:n]))
    return (np.asarray(inst.numpy.extract_atom("x")[:n])[order],
            np.asarray(inst.numpy.extract_atom("v")[:n])[order])


def test_viscous_run_split_or_restarted_continues_like_one(lmp, tmp_path):
    """The viscous forces of a step see velocity Verlet's half-step velocities; a run's setup
    sees the full-step ones unless it takes off the last half kick. Without that, a run split
    at step 40 went on 0.023 m/s away (of 227) on the coarse Taylor bar, and this block 3e-9 m
    and 5e-3 m/s (of 11.5). Measured now, split and restarted (a new instance, the kicks read
    from the file) alike: 1.1e-17 m and 1.4e-11 m/s."""
    from conftest import new_lmp
    x1, v1 = viscous_state(lmp, VISCOUS + "run 80\n")
    assert np.abs(v1).max() > 1.0    # still moving
    with new_lmp() as b:
        x2, v2 = viscous_state(b, VISCOUS + "run 40\nrun 40\n")
    with new_lmp() as c:
        c.commands_string(VISCOUS + f"run 40\nwrite_restart {tmp_path}/v.restart\n")
    with new_lmp() as d:
        x3, v3 = viscous_state(d, f"read_restart {tmp_path}/v.restart\n" +
                               "\n".join(ln for ln in VISCOUS.splitlines() if ln.startswith("fix"))
                               + "\nrun 40\n")
    for x, v in ((x2, v2), (x3, v3)):
        assert np.abs(x - x1).max() < 1e-14    # spacing 1e-3 m
        assert np.abs(v - v1).max() < 1e-9 * np.abs(v1).max()


JC = ("fix mat all gsph/material johnson_cook E 70e9 nu 0.3 A 59e6 B 511e6 n 0.285 C 0.008 "
      "m 0.859 eps0 1 Tr 293 Tm 893 Cp 910 chi 0.9 rho 2700")


def test_rate_dependent_run_split_continues_like_one(lmp):
    """A run's setup evaluates the positions the last step left. Re-running Johnson-Cook there
    advanced it by a step of no duration: the yield stress saw no strain rate, the particles
    flowed, and the split run went on 2e-8 m and 0.016 m/s (of 24) away. The setup now takes
    the stored stress: 7e-18 m."""
    from conftest import new_lmp
    script = VISCOUS.replace("pair_style gsph viscosity 0.5 1.0", "pair_style gsph")
    script = script.replace(next(ln for ln in script.splitlines() if ln.startswith("fix mat")), JC)
    assert "johnson_cook" in script and "viscosity" not in script
    x1, v1 = viscous_state(lmp, script + "run 80\n")
    with new_lmp() as b:
        x2, v2 = viscous_state(b, script + "run 40\nrun 40\n")
    assert np.abs(v1).max() > 1.0
    assert np.abs(x2 - x1).max() < 1e-14
    assert np.abs(v2 - v1).max() < 1e-9 * np.abs(v1).max()


def test_viscous_run_split_on_two_ranks_matches_serial(tmp_path):
    """the kicks of ghost atoms come from their owners (forward communication): split on 2
    ranks, the viscous block ends where one serial run does (measured 3e-17 m)"""
    from conftest import run_lmp
    tail = "write_dump all custom final.dump id x y z vx vy vz modify sort id format float %.17g\n"
    out = []
    for np_, runs in ((1, "run 80\n"), (2, "run 40\nrun 40\n")):
        wd = tmp_path / f"np{np_}"
        wd.mkdir()
        (wd / "in.v").write_text(VISCOUS + runs + tail)
        assert "MPI processor grid" in run_lmp(wd / "in.v", wd, np=np_).stdout
        out.append(np.loadtxt(wd / "final.dump", skiprows=9))
    assert np.abs(out[0][:, 1:4] - out[1][:, 1:4]).max() < 1e-14
    assert np.abs(out[0][:, 4:] - out[1][:, 4:]).max() < 1e-9 * np.abs(out[0][:, 4:]).max()


def test_reference_fix_redefined_at_a_reset_continues_like_one(lmp):
    """unfix and fix gsph/reference again between runs (to change a setting, say): the new fix
    takes the atoms' F and current volume as its accumulated deformation and reference volume,
    a reset at the current configuration. Redefined at step 100, where the single run resets
    too, and with fixed supports, the run continues like the single one (measured 7e-17 m after
    300 more steps). Before, the new fix took the deformed block for an undeformed one: the
    strain energy fell from 1.7e-3 J to 1e-27 J (a squeezed neo-Hookean block: 3.9 J to
    1e-22 J)."""
    from conftest import new_lmp
    fixed = SCENE.replace("kernel updated every 20", "kernel updated every 20 support fixed")
    redefine = ("unfix ref\nfix ref all gsph/reference kernel updated every 20 support fixed\n")
    lmp.commands_string(fixed + "run 400\n")
    ref = viscous_state(lmp, "")
    with new_lmp() as b:
        b.commands_string(fixed + "run 100\n")
        pe_before = b.get_thermo("pe")
        b.commands_string(redefine + "run 0 post no\n")
        pe_after = b.get_thermo("pe")
        got = viscous_state(b, "run 300\n")
    assert pe_before > 1e-3
    assert pe_after == pytest.approx(pe_before, rel=1e-10)
    assert np.abs(got[0] - ref[0]).max() < 1e-14    # spacing 1e-3 m
    assert np.abs(got[1] - ref[1]).max() < 1e-9 * np.abs(ref[1]).max()


def test_reference_fix_redefined_keeps_the_strain_energy(lmp):
    """the same with growing supports (the default): the initial support radius is not kept
    by the atoms and is estimated as R / max(1, sigma_max(F)), so the later resets fit other
    supports than the single run (measured 1e-7 m apart after 300 steps, 1e-4 of the
    spacing); the deformation and stress carry on"""
    lmp.commands_string(SCENE + "run 100\n")
    pe_before = lmp.get_thermo("pe")
    lmp.commands_string("unfix ref\nfix ref all gsph/reference kernel updated every 20\n"
                        "run 0 post no\n")
    assert pe_before > 1e-3
    assert lmp.get_thermo("pe") == pytest.approx(pe_before, rel=1e-10)


@pytest.mark.parametrize("material", ["j2", "johnson_cook"])
def test_material_fix_redefined_takes_its_history_from_the_stress(lmp, material):
    """unfix and fix gsph/material again (the same model and parameters here, to compare) over
    the squeezed plastic block: the new fix finds the history at its initial state (no stress)
    and takes the elastic state from the stress the atoms carry, so the run continues like the
    single one (measured 1.6e-17 m / 1.3e-11 m/s for j2, 1.2e-17 m / 1.8e-11 m/s for
    johnson_cook). Before, the stress restarted from be = I: 40 steps later the block was
    1.1e-5 m and 5.0 m/s (of 11.5) away, 1.4e-5 m and 14 m/s with johnson_cook."""
    from conftest import new_lmp
    script = VISCOUS
    if material == "johnson_cook":
        script = script.replace(next(ln for ln in script.splitlines()
                                     if ln.startswith("fix mat")), JC)
    mat_line = next(ln for ln in script.splitlines() if ln.startswith("fix mat"))
    assert material in mat_line
    x1, v1 = viscous_state(lmp, script + "run 80\n")
    with new_lmp() as b:
        x2, v2 = viscous_state(b, script + f"run 40\nunfix mat\n{mat_line}\nrun 40\n")
    assert np.abs(v1).max() > 1.0
    assert np.abs(x2 - x1).max() < 1e-14    # spacing 1e-3 m
    assert np.abs(v2 - v1).max() < 1e-9 * np.abs(v1).max()


def test_rate_dependent_energy_carries_over_a_run_boundary(lmp, tmp_path):
    """The strain energy a run's setup reports is the one the last step left: Johnson-Cook
    on copies relaxed the rate's overstress there, so the squeezed block's pe fell from
    one run's end to the next run's start (by 0.66 %). Models with history now keep their last
    energy density with it (one more value in their restart rows; files with the shorter
    rows still read: the energy is then taken from the model). Also across a restart."""
    script = VISCOUS.replace("pair_style gsph viscosity 0.5 1.0", "pair_style gsph")
    script = script.replace(next(ln for ln in script.splitlines() if ln.startswith("fix mat")), JC)
    lmp.commands_string(script + "thermo_style custom step pe\nrun 40\n")
    pe_end = lmp.get_thermo("pe")
    lmp.commands_string(f"write_restart {tmp_path}/jc.restart\nrun 0 post no\n")
    assert pe_end > 0.0
    assert lmp.get_thermo("pe") == pytest.approx(pe_end, rel=1e-13)
    from conftest import new_lmp
    with new_lmp() as b:
        b.commands_string(f"read_restart {tmp_path}/jc.restart\n" + "\n".join(
            ln for ln in script.splitlines() if ln.startswith("fix")) + "\nrun 0 post no\n")
        assert b.get_thermo("pe") == pytest.approx(pe_end, rel=1e-12)


def test_walls_defined_again_take_over_their_holds(tmp_path):
    """The coarse sticking billet with both walls defined again at their current planes
    (f_ID[4]) at step 500: the new walls' first setup holds the particles the old ones held,
    which were placed with the offset of an earlier F and may sit a little beyond the current
    one. Measured 2.8e-15 L from the single run 500 steps later; 6e-5 L when the first setup
    caught only those within the current offset."""
    from conftest import run_lmp
    from gsph import billet
    tail = "write_dump all custom {}.dump id x y z modify sort id format float %.17g\n"
    billet.write(tmp_path, resolution="coarse")
    script = (tmp_path / "in.billet").read_text()
    walls = [ln for ln in script.splitlines() if ln.startswith("fix") and "gsph/wall" in ln]
    assert [w.split()[1] for w in walls] == ["bot", "top"] and all("stick" in w for w in walls)
    again = "\n".join(f"variable p{w.split()[1]} equal $(f_{w.split()[1]}[4]:%.17g)"
                      for w in walls) + "\nunfix bot\nunfix top\n"
    for w in walls:
        words = w.split()
        words[6] = f"${{p{words[1]}}}"    # fix ID group gsph/wall y lo|hi POSITION ...
        again += " ".join(words) + "\n"
    (tmp_path / "in.full").write_text(script.replace("run 10000000", "run 1000")
                                      + tail.format("full"))
    (tmp_path / "in.again").write_text(script.replace("run 10000000",
                                                      "run 500\n" + again + "run 500")
                                       + tail.format("again"))
    run_lmp(tmp_path / "in.full", tmp_path)
    run_lmp(tmp_path / "in.again", tmp_path)
    a = np.loadtxt(tmp_path / "full.dump", skiprows=9)
    b = np.loadtxt(tmp_path / "again.dump", skiprows=9)
    assert a.shape == b.shape == (420, 4)
    assert np.abs(a[:, 1:3] - b[:, 1:3]).max() <= 1e-12 * billet.L
    assert a[:, 1].min() < -0.05    # the sides bulged
