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


def test_fe_positions_map_material_points_through_the_mirrored_quarter():
    """gsph.billet.fe_positions rebuilds the quarter model's P2 space from n alone: with the
    exact homogeneous field u = ((a - 1) x, (l - 1) y) on the dofs of tools/fe_billet.py's
    _model, every material point of the whole billet lands at c + (a, l) (X - c), in all four
    quarters (x and y interleaved as the model's dofs, mirrored about the centre c)."""
    import numpy as np
    from gsph.billet import L, fe_positions
    n, a, l_ = 4, 1.3, 0.6
    basis = fe_billet._model(n)["basis"]
    u = np.zeros(basis.N)
    u[0::2] = (a - 1.0) * basis.doflocs[0, 0::2]
    u[1::2] = (l_ - 1.0) * basis.doflocs[1, 1::2]
    rng = np.random.default_rng(7)
    X = rng.uniform(0.0, L, size=(50, 2))
    X[:4] = [[0.0, 0.0], [L, L], [0.5 * L, L], [0.0, 0.5 * L]]    # corners and edges
    got = fe_positions({"n": n, "half": 0.5 * L, "u": [u]}, X, 0)
    want = 0.5 * L + (X - 0.5 * L) * [a, l_]
    assert np.abs(got - want).max() < 1e-12


def test_fe_fields_file_holds_the_contact_solution_at_the_field_strains():
    """examples/billet/fe_fields.npz (tools/fe_billet.py --fields-only): the sticking billet
    with contact at gsph.billet.FIELD_STRAINS, every strain reached, the platen row where the
    platen put it (y = L/2 + (1 - strain) L/2, x unchanged on the sticking platen) and the
    centre where symmetry holds it."""
    import numpy as np
    from gsph.billet import FE_FIELDS, FIELD_STRAINS, L, fe_positions
    f = np.load(FE_FIELDS)
    assert list(f["strains"]) == pytest.approx(list(FIELD_STRAINS))
    assert f["u"].shape[1] == 2 * (2 * int(f["n"]) + 1) ** 2
    xs = np.linspace(0.0, L, 9)
    top = np.stack([xs, np.full_like(xs, L)], axis=1)
    for k, s in enumerate(f["strains"]):
        p = fe_positions(f, top, k)
        assert np.abs(p[:, 1] - (0.5 * L + (1.0 - s) * 0.5 * L)).max() < 1e-12
        assert np.abs(p[:, 0] - xs).max() < 1e-12
        c = fe_positions(f, np.array([[0.5 * L, 0.5 * L]]), k)
        assert np.abs(c - 0.5 * L).max() < 1e-12


@pytest.mark.parametrize("resolution", ["coarse", "medium"])
def test_fe_solution_does_not_trip_the_clumping_indicator(resolution):
    """The particles' material points moved as the finite elements with contact move them, each
    with the finite elements' own F: the clumping indicator stays above its threshold at every
    field strain up to 0.85 (least 0.62 coarse, 0.73 medium, at the midplane near the free
    sides), so a run that trips it before 0.85 has left the converged solution."""
    from gsph.billet import FIELD_STRAINS, NN_TRIP, fe_clumping
    rows = fe_clumping(resolution)
    assert [r[0] for r in rows] == pytest.approx(list(FIELD_STRAINS))
    assert min(r[1] for r in rows) > NN_TRIP
    assert rows[0][1] > 0.9    # nearly the lattice's own spacing at 0.1


def test_fe_clumping_is_one_for_a_homogeneous_field(tmp_path):
    """gsph.billet.fe_clumping on the exact homogeneous field u = ((a - 1) x, (l - 1) y) (the
    quarter model's dofs, as above): every material point moves by F = diag(a, l), so the
    nearest neighbour of the lattice is sigma_min(F) x the spacing apart and the least ratio
    is 1 at every strain, for any a and l (here one stretch and one compression)."""
    import numpy as np
    from gsph.billet import L, fe_clumping
    n = 4
    basis = fe_billet._model(n)["basis"]
    us = []
    for a, l_ in ((1.3, 0.6), (0.9, 1.2)):
        u = np.zeros(basis.N)
        u[0::2] = (a - 1.0) * basis.doflocs[0, 0::2]
        u[1::2] = (l_ - 1.0) * basis.doflocs[1, 1::2]
        us.append(u)
    path = tmp_path / "fields.npz"
    np.savez(path, n=n, half=0.5 * L, strains=np.array([0.4, 0.5]), u=np.array(us))
    rows = fe_clumping("coarse", fields_path=path)
    assert [r[0] for r in rows] == [0.4, 0.5]
    for r in rows:
        assert r[1] == pytest.approx(1.0, abs=1e-6)


def test_fe_free_side_of_a_homogeneous_field_and_of_the_contact_solution():
    """gsph.billet.fe_free_side: under the homogeneous compression u = ((a - 1) x, (l - 1) y),
    l = 1 - strain, the whole side stays free (its ends on the platens) and is stretched by l
    along itself. The finite elements with contact (examples/billet/fe_fields.npz) roll it onto
    the platens: what is free shrinks at every field strain, to under 5 % of the side at 0.85,
    and is stretched more than 5x along the front there (tools/fe_billet_front.py)."""
    import numpy as np
    from gsph.billet import FE_FIELDS, L, fe_free_side
    n, t = 4, 0.3
    a, l_ = 1.0 / (1.0 - t), 1.0 - t
    basis = fe_billet._model(n)["basis"]
    u = np.zeros(basis.N)
    u[0::2] = (a - 1.0) * basis.doflocs[0, 0::2]
    u[1::2] = (l_ - 1.0) * basis.doflocs[1, 1::2]
    length0, stretch = fe_free_side({"n": n, "half": 0.5 * L, "u": [u], "strains": [t]}, 0)
    assert length0 > 0.99 * L
    assert stretch == pytest.approx(l_, rel=1e-9)
    f = np.load(FE_FIELDS)
    free = [fe_free_side(f, k) for k in range(len(f["strains"]))]
    assert all(b[0] < a_[0] for a_, b in zip(free, free[1:]))
    assert free[-1][0] < 0.05 * L and free[-1][1] > 5.0
