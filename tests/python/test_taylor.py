"""Taylor bar (coarse, first 30 us): energy balance of the plastic impact.

Without artificial viscosity the kinetic energy lost by the bar must reappear as stored elastic
energy (pe, which includes the stabilization energy) plus plastic work
W_p = sum_I V0_I (sigma_y eps_p + H eps_p^2 / 2). With cell weights after reference resets
(pair_style gsph weight cell) the plastic work overshoots what is available (+21 % at 30 us,
+39 % at 80 us): particles with shrunken cells deform at a discount (see pair_gsph.rst). The symmetric model (the bar and
its mirror image) is the frictionless wall."""
import sys

import numpy as np
import pytest

from conftest import ROOT, run_lmp

sys.path.insert(0, str(ROOT / "python"))
from gsph import taylor  # noqa: E402
from gsph.plots import read_dump  # noqa: E402
from gsph.runner import read_table  # noqa: E402


def plastic_work(final_dump, resolution):
    eps = read_dump(final_dump)[-1]["epsp"]
    _, dxy, dz = taylor.particles(resolution)
    v0 = dxy * dxy * dz
    return float(np.sum(v0 * (taylor.SY * eps + 0.5 * taylor.H * eps ** 2))), eps.max()


def test_taylor_energy_balance(tmp_path):
    # updated-noav: symmetric model, weight volume, stabilization on, no viscosity (whose
    # dissipation is not tracked). fix gsph/wall is not energy-tight by design: each particle
    # arriving on it stops perfectly inelastically (measured: 9.6 % of the energy at 30 us).
    info = taylor.write(tmp_path, resolution="coarse", variant="updated-noav", t_end=30e-6)
    run_lmp(tmp_path / "in.taylor", tmp_path)
    names, table = read_table(tmp_path / "table.txt")
    col = {n: table[:, k] for k, n in enumerate(names)}
    ke0, ke, pe = col["ke"][0], col["ke"][-1], col["pe"][-1]
    wp, epmax = plastic_work(tmp_path / "final.dump", "coarse")
    assert col["t"][-1] >= 30e-6 and col["Jmin"].min() > 0.0
    assert epmax > 1.0              # the foot really flowed
    assert ke < 0.5 * ke0           # and most of the kinetic energy went
    available = ke0 - ke - pe
    # measured: 0.08 % with weight volume, +21 % with weight cell
    assert abs(wp - available) < 0.02 * available, (wp, available, info["particles"])


def test_taylor_medium_first_resets(tmp_path):
    """The medium bar (13664 particles, with its image) through its first four reference
    resets: the distorted cells of a real impact must build. Constructions that failed here
    passed every unit test: VORO_DEGENERATE at step 100, and a voro++ bisector cut missed after
    step 200 (a check that then refused the cell instead of cutting it again)."""
    taylor.write(tmp_path, resolution="medium", t_end=1.5e-5)
    run_lmp(tmp_path / "in.taylor", tmp_path)
    names, table = read_table(tmp_path / "table.txt")
    col = {n: table[:, k] for k, n in enumerate(names)}
    assert col["t"][-1] >= 1.5e-5 and col["Jmin"].min() > 0.0
    log = (tmp_path / "log.lammps").read_text()
    assert "Loop time" in log
