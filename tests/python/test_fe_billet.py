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
