"""A free 16^3 block set vibrating, reference resets every 10 steps: the case on which voro++
once reported a surface cell's bounding plane cut without cutting it (a cell half again too
large, a force 3000x the median at the reset of step 80, then a crash). Total energy must hold
through all twenty resets; elastic, no viscosity, so it is the sharpest check of every cell."""
import numpy as np

SCENE = """
units si
dimension 3
boundary f f f
atom_style gsph
atom_modify map array
lattice sc 0.001 origin 0.5 0.5 0.5
region box block -4 20 -4 20 -4 20
create_box 1 box
region blk block 0 16 0 16 0 16
create_atoms 1 region blk
set group all volume 1e-09
set group all diameter 0.004
neighbor 0.0006 bin
neigh_modify every 1 delay 0 check yes
velocity all ramp vx -5.0 5.0 x 0 0.016 sum no units box
velocity all ramp vz -5.0 5.0 x 0 0.016 sum yes units box
pair_style gsph cutfactor 2.0
pair_coeff * *
fix ref all gsph/reference kernel updated every 10 search 1.6 prune 0.0
fix mat all gsph/material linear E 1.0e9 nu 0.3 rho 1000.0
fix int all gsph/integrate
timestep 1.73067373e-07
thermo_style custom step ke pe
thermo_modify norm no
"""


def test_energy_holds_through_frequent_resets(lmp):
    lmp.commands_string(SCENE)
    lmp.command("run 0")
    e0 = lmp.get_thermo("ke") + lmp.get_thermo("pe")
    energies = []
    for _ in range(10):
        lmp.command("run 20 pre no post no")
        energies.append(lmp.get_thermo("ke") + lmp.get_thermo("pe"))
    assert lmp.extract_fix("ref", 0, 1, 0) >= 20    # resets (f_ref[1]) did happen
    drift = np.abs(np.array(energies) / e0 - 1.0)
    assert drift.max() < 5e-3, drift
    v = np.array(lmp.numpy.extract_atom("v")[: lmp.get_natoms()])
    assert np.abs(v).max() < 10.0    # the ramp's 5 m/s, not a particle flying off
