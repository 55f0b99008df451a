"""The finite-element billet (tools/fe_billet.py, scikit-fem, P2 quarter model) checked against
exact answers before it serves as the sticking-platen reference of the particle runs."""
import sys

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "tools"))
import fe_billet  # noqa: E402
from gsph.billet import homogeneous_force, surface_instability_strain  # noqa: E402


def test_fe_frictionless_reproduces_the_exact_homogeneous_solution():
    """Frictionless platen: the homogeneous solution lies in the P2 space, so even a 2 x 2 mesh
    must give the exact platen force (Newton converged to 1e-10)."""
    r = fe_billet.solve(2, strain_end=0.4, d_strain=0.1, verbose=False, slip=True)
    assert r["last_converged_strain"] == pytest.approx(0.4)
    for s, f, *_ in r["force_strain"]:
        assert f == pytest.approx(homogeneous_force(s), rel=1e-9)


def test_fe_bifurcation_converges_to_the_surface_instability():
    """The tangent of the finite model along the homogeneous solution turns singular later on
    coarser meshes (they carry no surface waves shorter than their elements) and converges to
    the half-space surface bifurcation from above."""
    ec = surface_instability_strain()
    e4 = fe_billet.homogeneous_critical_strain(4)
    e8 = fe_billet.homogeneous_critical_strain(8)
    assert ec < e8 < e4
    assert e8 - ec < 0.015


def test_fe_contact_follows_the_fold_and_its_reactions_hold_the_platen_force():
    """With contact the side nodes that reach the platen stick to it: the solution agrees with
    the contact-free one until the first node arrives, no free node is ever beyond the platen,
    the fold goes on (more nodes arrive), and the platen force from the reactions (platen and
    stuck nodes) equals the one from the stresses, -2 int sigma_yy da / gap, which does not see
    the reactions (measured 1e-15)."""
    free = fe_billet.solve(4, strain_end=0.45, verbose=False)
    state = {}
    r = fe_billet.solve(4, strain_end=0.45, verbose=False, contact=True, state=state)
    assert r["last_converged_strain"] == pytest.approx(0.45)
    rows = r["force_strain"]
    first = next(k for k, row in enumerate(rows) if row[4] > 0)
    for a, b in zip(free["force_strain"][:first], rows[:first]):
        assert b[:4] == pytest.approx(a, rel=1e-12)
    assert all(row[3] <= 0.0 for row in rows)
    assert rows[-1][4] >= 2
    assert free["force_strain"][-1][3] > 0.0    # without contact the side has gone through
    f = rows[-1][1]
    assert fe_billet.virial_force(state["model"], state["u"], state["gap"]) == pytest.approx(
        f, rel=1e-9)
    assert all(b[1] > a[1] for a, b in zip(rows, rows[1:]))
