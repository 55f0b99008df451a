"""Elastic dynamics with an analytic answer: first longitudinal mode of a bar that is free at
its ends and laterally periodic (uniaxial strain), f1 = c / (2 L), c = sqrt((K + 4G/3) / rho).
Also checks that periodic boundaries work with the reference partners."""
import numpy as np

WAVE = """
units si
dimension 3
boundary f p p
atom_style gsph
atom_modify map array
lattice sc 0.01 origin 0.5 0.5 0.5
region box block -3 43 0 8 0 8
create_box 1 box
region blk block 0 40 0 8 0 8
create_atoms 1 region blk
set group all volume 1e-6
set group all diameter 0.04
pair_style gsph cutfactor 2.0
pair_coeff * *
fix ref all gsph/reference kernel updated every 100
fix mat all gsph/material linear E 1e9 nu 0.3 rho 1000
fix int all gsph/integrate
variable L equal 0.4
variable vx atom 0.01*cos(PI*x/v_L)
velocity all set v_vx 0 0 units box
timestep 1e-6
"""


def test_first_longitudinal_mode_frequency(lmp):
    lmp.commands_string(WAVE)
    t, k = [], []
    for _ in range(130):
        lmp.command("run 10 post no")
        t.append(lmp.get_thermo("time"))
        k.append(lmp.get_thermo("ke"))
    t, k = np.array(t), np.array(k)
    dt = t[1] - t[0]
    minima = []
    for i in range(1, len(k) - 1):
        if k[i] < k[i - 1] and k[i] <= k[i + 1]:
            y0, y1, y2 = k[i - 1], k[i], k[i + 1]
            minima.append(t[i] + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2) * dt)
    assert len(minima) >= 3
    f = 1.0 / (2.0 * np.diff(minima).mean())    # kinetic energy oscillates at 2 f
    E, nu, rho, L = 1e9, 0.3, 1000.0, 0.4
    K, G = E / (3 * (1 - 2 * nu)), E / (2 * (1 + nu))
    f1 = np.sqrt((K + 4 * G / 3) / rho) / (2 * L)
    assert abs(f / f1 - 1.0) < 0.02, (f, f1)
