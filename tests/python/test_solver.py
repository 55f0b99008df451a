"""Solver checks through LAMMPS: patch test (affine motion -> exact F, zero interior force),
energy conservation of an elastic vibration, correct forces on step 0."""
import numpy as np
import pytest

BLOCK = """
units si
dimension 3
boundary f f f
atom_style gsph
atom_modify map array
lattice sc 0.1
region box block -4 14 -4 12 -4 12
create_box 1 box
region blk block 0 {nx} 0 {ny} 0 {ny}
create_atoms 1 region blk
set group all volume 0.001
set group all diameter 0.4
{perturb}
pair_style gsph cutfactor 3.0
pair_coeff * *
fix ref all gsph/reference kernel {kernel} search 3.0
fix mat all gsph/material linear E 1e6 nu 0.25 rho 1000
fix int all gsph/integrate
timestep 1e-5
"""


def get(inst, name, cols):
    n = inst.get_natoms()
    ptr = inst.extract_atom(name)
    ids = np.array(inst.numpy.extract_atom("id")[:n])
    arr = np.ctypeslib.as_array(ptr[0], shape=(n, cols)).copy()
    return arr[np.argsort(ids)]


@pytest.mark.parametrize("stab,weight,perturb", [
    (False, "cell", ""), (True, "cell", ""), (False, "volume", ""),
    (False, "cell", "displace_atoms all random 0.02 0.02 0.02 4711 units box"),
    (True, "cell", "displace_atoms all random 0.02 0.02 0.02 4711 units box")])
def test_affine_patch(lmp, perturb, stab, weight):
    # weight volume is exact where cells and particle volumes agree (a lattice), not on the
    # perturbed cloud (documented in pair_gsph.rst)
    script = BLOCK.format(perturb=perturb, kernel="total", nx=10, ny=8).replace(
        "cutfactor 3.0", f"cutfactor 3.0 weight {weight}")
    if stab:    # the stabilization must not disturb affine motion (linear consistency)
        script = script.replace("cutfactor 3.0", "cutfactor 3.0 stabilize 0.3")
        script = script.replace("search 3.0", "search 3.0 shape yes")
    lmp.commands_string(script)
    lmp.command("run 0")    # builds the reference
    n = lmp.get_natoms()
    A = np.array([[1.05, 0.02, -0.01], [0.03, 0.97, 0.015], [-0.02, 0.01, 1.02]])
    b = np.array([0.3, -0.1, 0.2])
    x = lmp.numpy.extract_atom("x")[:n]
    x0 = lmp.numpy.extract_atom("x0")[:n]
    x[:] = x0 @ A.T + b
    lmp.command("run 0")
    F = get(lmp, "smd_data_9", 9).reshape(-1, 3, 3)
    assert np.abs(F - A).max() < 1e-11
    s = get(lmp, "smd_stress", 6)
    assert np.abs(s - s[0]).max() < 1e-9 * np.abs(s).max()    # uniform stress
    f = get(lmp, "f", 3)
    x0s = get(lmp, "x0", 3)
    # zero force on interior particles, non-zero on the surface, zero in total
    interior = np.all((x0s > x0s.min(0) + 0.27) & (x0s < x0s.max(0) - 0.27), axis=1)
    assert interior.sum() > 10
    fs = np.abs(f[~interior]).max()
    assert fs > 0.0
    assert np.abs(f[interior]).max() < 1e-9 * fs
    assert np.abs(f.sum(0)).max() < 1e-9 * fs


@pytest.mark.parametrize("kernel,weight", [
    pytest.param("updated", "cell", marks=pytest.mark.xfail(
        strict=True, reason="with cell weights each reference reset re-weights the stresses by the "
        "new cells: measured 0.6-0.9% drift over 2000 steps with 20 resets, above the 0.5% "
        "target")),
    ("updated", "volume"), ("total", "cell")])
def test_energy_conserved_elastic_vibration(lmp, kernel, weight):
    lmp.commands_string(BLOCK.format(perturb="", kernel=kernel, nx=7, ny=5).replace(
        "cutfactor 3.0", f"cutfactor 3.0 weight {weight}"))
    lmp.command("fix int all gsph/integrate cfl 0.15")
    lmp.command("velocity all ramp vx -0.5 0.5 x 0 0.7 sum no units box")
    lmp.command("variable e equal ke+pe")
    lmp.command("thermo_style custom step ke pe v_e")
    e, pe = [], []
    lmp.command("run 0")
    e0 = lmp.extract_variable("e")
    for _ in range(20):
        lmp.command("run 100")
        e.append(lmp.extract_variable("e"))
        pe.append(lmp.get_thermo("pe"))
    e = np.array(e)
    # the energy really moved between kinetic and strain energy
    assert max(pe) > 0.2 * e0
    assert np.abs(e - e0).max() < 5e-3 * e0


def test_step0_forces_are_correct(lmp):
    """A body pre-stretched before the first run gets its forces on step 0 (MACHDYN returns 0)."""
    lmp.commands_string(BLOCK.format(perturb="", kernel="total", nx=7, ny=5))
    lmp.command("run 0")
    n = lmp.get_natoms()
    x = lmp.numpy.extract_atom("x")[:n]
    x0 = lmp.numpy.extract_atom("x0")[:n]
    x[:, 0] = 1.1 * x0[:, 0]
    lmp.command("run 0")
    f0 = get(lmp, "f", 3)
    lmp.command("run 1")
    lmp.command("run 0")
    f1 = get(lmp, "f", 3)
    assert np.abs(f0[:, 0]).max() > 0.0
    np.testing.assert_allclose(f0, f1, rtol=0.05, atol=1e-3 * np.abs(f0).max())


EIG = """
units si
dimension 2
boundary f f p
atom_style gsph
atom_modify map array sort 0 0.0
lattice sq 1.0
region box block -5 15 -5 15 -0.5 0.5
create_box 1 box
region blk block 0 {m} 0 {m} -0.5 0.5
create_atoms 1 region blk
set group all volume 1.0
set group all diameter 4.0
pair_style gsph cutfactor 3.0 {stab}
pair_coeff * *
fix ref all gsph/reference kernel total search 3.0 {shape}
fix mat all gsph/material linear E 1.0 nu 0.3 rho 1
fix int all gsph/integrate
run 0
"""


def lowest_modes(inst, count=6):
    """Lowest non-rigid eigenvalues of the (symmetrised) stiffness, by central differences."""
    n = inst.get_natoms()
    x = inst.numpy.extract_atom("x")
    x0 = x[:n].copy()
    K = np.zeros((2 * n, 2 * n))
    h = 1e-6
    for k in range(2 * n):
        i, c = divmod(k, 2)
        cols = []
        for sgn in (1, -1):
            x[:n] = x0
            x[i, c] += sgn * h
            inst.command("run 0")
            cols.append(inst.numpy.extract_atom("f")[:n, :2].copy().ravel())
        K[:, k] = -(cols[0] - cols[1]) / (2 * h)
    x[:n] = x0
    w = np.linalg.eigvalsh(0.5 * (K + K.T))
    assert np.abs(w[:3]).max() < 1e-6 * w[-1]    # exactly three rigid-body modes in 2d
    return w[3:3 + count]


def test_stabilization_removes_soft_modes_not_physical_ones(lmp):
    """Regular lattice, 12x12, support 2 dx: SCNI alone has nodal patterns softer than the first
    physical mode; the stabilization lifts them and leaves the physical mode (within 5%
    between alpha 0.1 and 1) in place."""
    from conftest import new_lmp
    lmp.commands_string(EIG.format(m=11, stab="", shape=""))
    bare = lowest_modes(lmp)
    res = {}
    for alpha in (0.1, 1.0):
        with new_lmp() as inst:
            inst.commands_string(EIG.format(m=11, stab=f"stabilize {alpha}", shape="shape yes"))
            res[alpha] = lowest_modes(inst)
    # first physical mode barely depends on alpha once the soft modes are gone
    assert abs(res[1.0][0] - res[0.1][0]) < 0.05 * res[0.1][0]
    # without stabilization the lowest mode is several times softer: a spurious one
    assert bare[0] < 0.2 * res[0.1][0]


def test_viscosity_needs_ghost_velocities(lmp):
    script = BLOCK.format(perturb="", kernel="total", nx=4, ny=4).replace(
        "cutfactor 3.0", "cutfactor 3.0 viscosity 0.06 0.0")
    with pytest.raises(Exception, match="comm_modify vel yes"):
        lmp.commands_string(script + "run 1\n")


def test_johnson_cook_heats_only_when_asked(lmp):
    """A JC block squeezed fast enough to yield: with heat 1 the temperature rises from Tr by
    chi * (plastic work) / (rho Cp); with heat 0 / soften 0 it is never touched."""
    from conftest import new_lmp
    jc = ("johnson_cook E 70e9 nu 0.3 A 59e6 B 511e6 n 0.285 C 0.008 m 0.859 eps0 1 Tr 293 "
          "Tm 893 Cp 910 chi 0.9 rho 2700 rate 1 soften {s} heat {h}")
    out = {}
    for s_, h in ((1, 1), (0, 0)):
        with new_lmp() as inst:
            script = BLOCK.format(perturb="", kernel="updated", nx=6, ny=4).replace(
                "linear E 1e6 nu 0.25 rho 1000", jc.format(s=s_, h=h))
            inst.commands_string(script)
            inst.command("timestep 1e-6")
            inst.command("velocity all ramp vx 300 -300 x 0 0.6 sum no units box")
            inst.command("run 100")
            n = inst.get_natoms()
            T = np.array(inst.numpy.extract_atom("temperature")[:n])
            ep = np.array(inst.numpy.extract_atom("eff_plastic_strain")[:n])
            out[(s_, h)] = (T, ep)
    T, ep = out[(1, 1)]
    assert ep.max() > 0.01
    assert T.min() >= 293.0 and T.max() > 293.5
    hot = ep > 0.01
    # temperature rise tracks plastic strain: dT ~ chi sigma_y eps_p / (rho Cp) with
    # sigma_y between A and A + B eps^n (loose bracket: it is integrated along the path)
    dT = T[hot] - 293.0
    lo = 0.9 * 59e6 * ep[hot] / (2700 * 910) * 0.9
    hi = 0.9 * (59e6 + 511e6 * ep[hot] ** 0.285) * 1.1 * ep[hot] / (2700 * 910) * 1.1
    assert np.all(dT >= lo) and np.all(dT <= hi)
    T0, ep0 = out[(0, 0)]
    assert ep0.max() > 0.01
    assert np.all(T0 == 0.0)    # no heating, no softening: the field is never initialised


def max_list_reach(inst, idx):
    """Largest distance between an atom and a neighbour in neighbour list idx."""
    nl = inst.numpy.get_neighlist(idx)
    x = inst.numpy.extract_atom("x")
    reach = 0.0
    for k in range(len(nl)):
        i, js = nl.get(k)
        if len(js):
            reach = max(reach, np.linalg.norm(x[js] - x[i], axis=1).max())
    return reach


def test_search_lists_keep_their_own_cutoffs(lmp):
    """LAMMPS gives the smallest custom cutoff the pair cutoff + skin instead; pair gsph's
    floor request keeps both the reset search list and the health list small."""
    lmp.commands_string(BLOCK.format(perturb="", kernel="updated every 5", nx=6, ny=5)
                        .replace("cutfactor 3.0", "cutfactor 4.0").replace("search 3.0",
                                                                           "search 2.0"))
    lmp.command("neighbor 0.01 bin")
    lmp.command("compute h all gsph/health 0.1")
    lmp.command("thermo_style custom step c_h[1]")
    lmp.command("thermo 5")
    lmp.command("run 10")
    skin, radius, spacing = 0.01, 0.2, 0.1
    ref = max_list_reach(lmp, lmp.find_fix_neighlist("ref", 0))
    health = max_list_reach(lmp, lmp.find_compute_neighlist("h", 0))
    assert 0.8 * 2.0 * radius < ref <= 2.0 * radius + skin    # pair cutoff + skin: 0.81
    assert 0.99 * spacing < health <= 2.0 * spacing           # lattice neighbours, not 0.81


@pytest.mark.parametrize("cap,expect", [("", 1.5), (" cap 1.2", 1.2)])
def test_grown_support_is_capped(lmp, cap, expect):
    """A reset after a 1.6x stretch grows the supports to min(1.6, cap) x the initial radius
    (default cap: half the search factor, 3.0 here)."""
    lmp.commands_string(BLOCK.format(perturb="", kernel="updated every 1" + cap, nx=7, ny=5))
    lmp.command("run 0")
    n = lmp.get_natoms()
    x = lmp.numpy.extract_atom("x")[:n]
    x[:, 0] *= 1.6
    lmp.command("run 1")
    np.testing.assert_allclose(lmp.numpy.extract_atom("radius")[:n], expect * 0.2, rtol=1e-12)


def test_support_cap_must_leave_room_in_the_search(lmp):
    with pytest.raises(Exception, match="cap 3 must stay below the search factor 3"):
        lmp.commands_string(BLOCK.format(perturb="", kernel="updated cap 3.0", nx=4, ny=4))
        lmp.command("run 0")


def test_health_per_atom_ratio(lmp):
    """compute gsph/health's per-atom vector: each atom's nearest-neighbour distance over
    sigma_min(F) x spacing, against a brute-force evaluation on an affinely stretched block
    (F = A, sigma_min 0.8) with two atoms pushed together; its least value is the global
    vector's 5th element."""
    from lammps import LMP_STYLE_ATOM, LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR
    lmp.commands_string(BLOCK.format(perturb="", kernel="total", nx=5, ny=4))
    lmp.command("compute h all gsph/health 0.1")
    lmp.command("run 0")
    n = lmp.get_natoms()
    A = np.diag([1.2, 0.8, 1.0])
    x = lmp.numpy.extract_atom("x")[:n]
    x0 = lmp.numpy.extract_atom("x0")[:n]
    x[:] = x0 @ A.T
    i = int(np.argmin((x0 ** 2).sum(1)))    # a corner atom and its neighbour along y, now
    x[i, 1] += 0.03                          # 0.08 apart (sigma_min 0.8), pushed to 0.05
    lmp.command("run 0")
    got = np.array(lmp.numpy.extract_compute("h", LMP_STYLE_ATOM, LMP_TYPE_VECTOR)[:n])
    ids = np.array(lmp.numpy.extract_atom("id")[:n])    # the run may have sorted the atoms
    F = get(lmp, "smd_data_9", 9).reshape(-1, 3, 3)
    smin = np.linalg.svd(F, compute_uv=False)[:, -1]
    xs = np.array(lmp.numpy.extract_atom("x")[:n])[np.argsort(ids)]
    d = np.sqrt(((xs[:, None, :] - xs[None, :, :]) ** 2).sum(-1))
    np.fill_diagonal(d, np.inf)
    want = d.min(1) / (smin * 0.1)
    np.testing.assert_allclose(got[np.argsort(ids)], want, rtol=1e-12)
    assert want.min() < 0.8 and np.median(want) == pytest.approx(1.0, abs=0.02)
    vec = lmp.numpy.extract_compute("h", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR)
    assert vec[4] == pytest.approx(want.min(), rel=1e-12)


def test_cfl_step_follows_the_requesting_fix(lmp):
    """The stable step is computed only when fix gsph/integrate cfl asks for it: the step is
    cfl * spacing / c0 under cfl, stays the user's without it, and follows a new cfl fix."""
    lmp.commands_string(BLOCK.format(perturb="", kernel="updated", nx=5, ny=4).replace(
        "fix int all gsph/integrate", "fix int all gsph/integrate cfl 0.15"))
    c0 = np.sqrt(1.2e6 / 1000.0)    # sqrt((K + 4/3 G) / rho0), E 1e6, nu 0.25
    lmp.command("run 0")
    assert lmp.extract_global("dt") == pytest.approx(0.15 * 0.1 / c0, rel=1e-12)
    lmp.commands_string("unfix int\nfix int all gsph/integrate\ntimestep 1e-5\nrun 10")
    assert lmp.extract_global("dt") == 1e-5
    lmp.commands_string("unfix int\nfix int all gsph/integrate cfl 0.3\nrun 0")
    assert lmp.extract_global("dt") == pytest.approx(0.3 * 0.1 / c0, rel=1e-12)
