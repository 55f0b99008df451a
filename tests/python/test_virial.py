"""compute stress/atom with pair gsph: the per-atom virials (-w J_r S of each particle's stress,
k dn (x) d of its stabilization, half of each contact pair) sum to the global virial that
pair gsph computes as f dot r, component for component."""
import numpy as np
import pytest

from conftest import new_lmp
from gsph import billet
from test_atom_style import BLOCK, SOLVER

PROBE = """
compute sa all stress/atom NULL virial
compute ssum all reduce sum c_sa[1] c_sa[2] c_sa[3] c_sa[4] c_sa[5] c_sa[6]
compute pv all pressure NULL virial
variable vol equal vol
thermo_style custom step c_ssum[1] c_pv[1]
run 30
"""

SQUEEZED = BLOCK.replace("velocity all set 1.0 -2.0 0.5",
                         "velocity all ramp vx 20.0 -20.0 x 0 0.5 sum no units box")
EFFECTS = ("comm_modify vel yes\n" + SOLVER.replace(
    "pair_style gsph", "pair_style gsph stabilize 0.5 viscosity 0.5 1.0 contact 0.1").replace(
    "kernel updated every 5", "kernel updated every 5 shape yes"))


def summed_and_global(inst, script):
    inst.commands_string(script + PROBE)
    s = np.array([inst.numpy.extract_compute("ssum", 0, 1)[k] for k in range(6)])
    p = np.array([inst.numpy.extract_compute("pv", 0, 1)[k] for k in range(6)])
    return s, -p * inst.extract_variable("vol")    # stress/atom is -virial, pressure +virial/V


@pytest.mark.parametrize("scene", ["plain", "effects", "billet"])
def test_per_atom_virials_sum_to_the_global_virial(lmp, tmp_path, monkeypatch, scene):
    """two bodies squeezed together (3D J2; with stabilization, bulk viscosity and contact)
    and the coarse sticking billet (2D): measured 1e-15 relative"""
    if scene == "billet":
        billet.write(tmp_path, resolution="coarse")
        monkeypatch.chdir(tmp_path)
        script = (tmp_path / "in.billet").read_text().replace("run 10000000", "")
    else:
        script = SQUEEZED + (SOLVER if scene == "plain" else EFFECTS)
    summed, glob = summed_and_global(lmp, script)
    assert np.abs(glob).max() > 0.0
    assert np.abs(summed - glob).max() <= 1e-12 * np.abs(glob).max()
    if scene == "billet":
        assert np.all(summed[[2, 4, 5]] == 0.0)    # plane strain: no z forces, no z virial


def test_contact_pairs_carry_virial(lmp):
    """with contact on, the two bodies pressed together add their pairs' virial: the sums
    differ from the run without contact, and each still matches its global virial"""
    with_contact = SQUEEZED + EFFECTS
    without = with_contact.replace(" contact 0.1", "")
    s1, g1 = summed_and_global(lmp, with_contact)
    with new_lmp() as other:
        s2, g2 = summed_and_global(other, without)
    assert np.abs(s1 - g1).max() <= 1e-12 * np.abs(g1).max()
    assert np.abs(s2 - g2).max() <= 1e-12 * np.abs(g2).max()
    assert np.abs(s1 - s2).max() > 1e-6 * np.abs(g1).max()


def test_per_atom_energies_sum_to_the_pair_energy(lmp):
    """compute pe/atom: the strain energy, the stabilization's (left out before: the sum fell
    1.1 J short of 315.6 J on this block without contact) and half of each contact pair's,
    summed, give the pair's energy"""
    lmp.commands_string(SQUEEZED + EFFECTS + """
compute ea all pe/atom pair
compute esum all reduce sum c_ea
thermo_style custom step evdwl c_esum
run 30
""")
    total = lmp.get_thermo("evdwl")
    assert total > 0.0
    assert lmp.numpy.extract_compute("esum", 0, 0) == pytest.approx(total, rel=1e-12)
