"""fix gsph/reference cells pullback: the smoothing cells are built among the candidates pulled
back by F_acc^-1 and mapped forward. After a homogeneous deformation they are then the images
of the initial lattice's cells and tile the body exactly; the Voronoi cells of the stretched,
sheared arrangement itself do not (clipped by their bound at and near the surface)."""
import numpy as np
import pytest

from conftest import lattice_2d, run_lmp
from test_mpi import read_dump

# a 2D lattice whose reference is built (run 0), then deformed homogeneously, F = [[2.5, 1.2],
# [0, 0.3]], then reset (every 1): F_acc = F at the rebuild. The material is so soft that the
# steps' forces do not move the particles.
SCENE = lattice_2d(0.1, "-20 40 -20 40", "0 10 0 8", 0.01, 0.5) + """
pair_style gsph cutfactor 6
pair_coeff * *
fix ref all gsph/reference kernel updated every 1 search 6 cap 3 cells {cells}
fix mat all gsph/material linear E 1e-20 nu 0.3 rho 1000
fix int all gsph/integrate
timestep 1e-6
run 0
variable ux atom 1.5*x+1.2*y
variable uy atom -0.7*y
displace_atoms all move v_ux v_uy 0 units box
compute p all property/atom vref
run 1
write_dump all custom final.dump id c_p f_ref modify sort id format float %.17g
"""


def cell_ratios(tmp_path, cells):
    work = tmp_path / cells
    work.mkdir()
    (work / "in.run").write_text(SCENE.format(cells=cells))
    run_lmp(work / "in.run", work)
    d = read_dump(work / "final.dump")
    assert d.shape == (99, 3)
    np.testing.assert_allclose(d[:, 1], 0.75 * 0.01, rtol=1e-12)    # V = J V0
    return d[:, 2] / d[:, 1]


def test_pulled_back_cells_tile_a_homogeneously_deformed_body(tmp_path):
    pulled = cell_ratios(tmp_path, "pullback")
    assert np.abs(pulled - 1.0).max() < 1e-12
    # measured: 54 of the 99 current cells are clipped, to 0.51 at worst, 0.741 in all
    current = cell_ratios(tmp_path, "current")
    assert current.min() < 0.6 and current.mean() < 0.8


def test_cells_keyword_is_checked(tmp_path):
    work = tmp_path / "bad"
    work.mkdir()
    (work / "in.run").write_text(SCENE.format(cells="voronoi"))
    with pytest.raises(AssertionError, match="unknown cells voronoi: use current or pullback"):
        run_lmp(work / "in.run", work)


def test_billet_kernels_and_cells_reach_the_input(tmp_path):
    """--kernels metric --cells pullback: fix gsph/reference support metric and cells pullback,
    with search and cutoff 16 supports (the metric supports grow uncapped); refused for
    MACHDYN."""
    from test_billet import assert_refused, run_billet
    s = run_billet(tmp_path / "m", "--strain-end", "0.05", "--kernels", "metric", "--cells",
                   "pullback")
    assert s["kernels"] == "metric" and s["cells"] == "pullback"
    text = (tmp_path / "m" / "in.billet").read_text()
    assert " support metric cells pullback" in text and "cutfactor 16" in text
    assert "search 16" in text
    assert_refused(tmp_path, "--cells", "pullback", ("tlsph",))


def test_billet_cap_bounds_the_metric_and_its_search(tmp_path):
    """--cap 3 with --kernels metric: fix gsph/reference cap 3 (support_metric's axes at most
    3 initial radii, unit-tested in test_build) and search and cutoff 8 supports instead of 16;
    refused for MACHDYN and below 1."""
    from test_billet import assert_refused, run_billet
    s = run_billet(tmp_path / "c", "--strain-end", "0.05", "--kernels", "metric", "--cap", "3")
    assert s["cap"] == 3.0 and s["kernels"] == "metric"
    text = (tmp_path / "c" / "in.billet").read_text()
    assert " support metric cap 3" in text and "cutfactor 8" in text and "search 8" in text
    assert_refused(tmp_path, "--cap", "3", ("tlsph",))
    assert_refused(tmp_path, "--cap", "0.5", ("updated",))
