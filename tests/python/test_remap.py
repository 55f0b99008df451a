"""fix gsph/reference remap field: at each reset the free particles move to the approximant's
value at their material points, x_h(X_I) = sum_J N_J(X_I) x_J (old reference), before the
current positions become the new reference. Checked against an independent MLS evaluation,
for exactness on affine motion and on the sticking billet (2 ranks against serial: test_mpi)."""
import numpy as np
import pytest

from conftest import lattice_2d, run_lmp
from test_billet import assert_refused_without_resets, run_billet
from test_mpi import read_dump

SPACING, RADIUS, VOL = 0.1, 0.25, 0.01

# a perturbed 2D lattice; the reference is built on it (run 0), then displaced by a given
# field, then one step with a reset: the material is so soft that the step's forces do not
# move the particles (E = 1e-20), so any change of position is the remap's
SCENE = lattice_2d(SPACING, "-5 20 -5 20", "0 10 0 8", VOL, 2 * RADIUS) + """
displace_atoms all random 0.015 0.015 0 4321 units box
pair_style gsph cutfactor 2
pair_coeff * *
fix ref all gsph/reference kernel updated every 1 search 2{refopt}
fix mat all gsph/material linear E 1e-20 nu 0.3 rho 1000
fix int all gsph/integrate
timestep 1e-6
run 0
write_dump all custom ref.dump id x y z modify sort id format float %.17g
variable ux atom {ux}
variable uy atom {uy}
displace_atoms all move v_ux v_uy 0 units box
write_dump all custom moved.dump id x y z modify sort id format float %.17g
run 1
write_dump all custom final.dump id x y z modify sort id format float %.17g
"""


def mls_values(X, p, vol, R):
    """Linear-basis MLS shape values at point p over nodes X (2D): quartic spline of
    |p - X_J| / R_J, weights V_J w_J (as gsph_mls.h), written out independently here."""
    d = X - p
    s = np.hypot(d[:, 0], d[:, 1]) / R
    w = np.where(s < 1.0, 1.0 - 6 * s**2 + 8 * s**3 - 3 * s**4, 0.0) * vol
    P = np.column_stack([np.ones(len(X)), d / R])
    M = (P * w[:, None]).T @ P
    return w * (P @ np.linalg.solve(M, np.array([1.0, 0.0, 0.0])))


def run_scene(tmp_path, tag, ux, uy, refopt):
    work = tmp_path / tag
    work.mkdir()
    (work / "in.run").write_text(SCENE.format(ux=ux,
                                              uy=uy, refopt=refopt))
    run_lmp(work / "in.run", work)
    return [read_dump(work / f"{name}.dump")[:, 1:3] for name in ("ref", "moved", "final")]


QUADRATIC = ("0.04*x*x-0.03*x*y", "0.05*y*y+0.02*x*x")


# support metric: the kernels' metrics come from F_acc, the identity at the first build here,
# so the same values (the path that passes them)
@pytest.mark.parametrize("support", ["", " support metric"])
def test_remap_moves_particles_to_the_field_at_their_material_points(tmp_path, support):
    X, x, remapped = run_scene(tmp_path, "remap", *QUADRATIC, support + " remap field")
    _, x2, kept = run_scene(tmp_path, "none", *QUADRATIC, support)
    np.testing.assert_array_equal(x, x2)
    # without remap the reset leaves the positions alone
    assert np.abs(kept - x).max() < 1e-12
    expect = np.array([mls_values(X, X[i], VOL, RADIUS) @ x for i in range(len(X))])
    # the quadratic field is not reproduced by the linear basis: the field's values at the
    # material points differ from the nodal parameters, by about u'' R^2
    shift = np.abs(expect - x).max()
    assert shift > 1e-4 * SPACING, shift
    assert np.abs(remapped - expect).max() < 1e-10 * SPACING


def test_remap_keeps_affine_motion(tmp_path):
    """Linear consistency: an affine displacement is its own field, nothing moves."""
    _, x, remapped = run_scene(tmp_path, "affine", "0.2*x-0.1*y+0.03", "0.15*x+0.3*y",
                               " remap field")
    assert np.abs(remapped - x).max() < 1e-12


def test_remap_refused_without_resets(tmp_path):
    work = tmp_path / "tl"
    work.mkdir()
    script = SCENE.format(ux="0", uy="0",
                          refopt=" remap field").replace("kernel updated every 1",
                                                         "kernel total")
    (work / "in.run").write_text(script)
    with pytest.raises(AssertionError, match="remap field needs kernel updated"):
        run_lmp(work / "in.run", work)


BEST = ("--blend", "50", "--wall-hold", "centre", "--weight", "volume")


def test_remap_carries_the_coarse_billet_further(tmp_path):
    """The coarse structured sticking billet with blended resets, platens through the end
    rows' centres and volume weights trips at 0.700 without the remap and at 0.787 with it
    (measured); both on the free side."""
    s = {m: run_billet(tmp_path / m, *BEST, "--remap", m) for m in ("none", "field")}
    assert s["field"]["remap"] == "field" and s["none"]["remap"] == "none"
    assert " remap field" in (tmp_path / "field" / "in.billet").read_text()
    assert " remap" not in (tmp_path / "none" / "in.billet").read_text()
    assert s["field"]["unstable_at"] > s["none"]["unstable_at"] + 0.05, s
    assert_refused_without_resets(tmp_path, "--remap", "field")
