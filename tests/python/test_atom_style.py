"""atom_style gsph: registration, data/restart/dump round trips, errors for bad input."""
import numpy as np
import pytest

from conftest import new_lmp, run_lmp

BLOCK = """
units si
dimension 3
boundary f f f
atom_style gsph
atom_modify map array
lattice sc 0.1
region box block -1 7 -1 5 -1 5
create_box 2 box
region blk block 0 6 0 4 0 4
create_atoms 1 region blk
region half block 0 3 INF INF INF INF
set region half type 2
set type 2 mol 7
set group all volume 0.001
set group all diameter 0.4
set group all mass 2.7
velocity all set 1.0 -2.0 0.5
"""

SOLVER = """
pair_style gsph
pair_coeff * *
fix ref all gsph/reference kernel updated every 5
fix mat all gsph/material j2 E 70e9 nu 0.3 sigma0 1e8 H 1e8 rho 2700
fix int all gsph/integrate
timestep 1e-7
"""

FIELDS = ["rmass", "vfrac", "radius", "molecule", "type", "x", "v", "x0", "smd_data_9",
          "smd_stress", "eff_plastic_strain", "eff_plastic_strain_rate", "temperature",
          "damage", "rho"]


COLS = {"smd_data_9": 9, "smd_stress": 6}


def state(inst, names=FIELDS):
    """Per-atom arrays of the named fields, sorted by atom ID."""
    n = inst.get_natoms()
    ids = np.array(inst.numpy.extract_atom("id")[:n])
    order = np.argsort(ids)
    out = {"id": ids[order]}
    for name in names:
        if name in COLS:
            # LAMMPS's size query does not know these widths: read the contiguous block
            ptr = inst.extract_atom(name)
            assert ptr, f"extract_atom({name!r}) returned NULL"
            arr = np.ctypeslib.as_array(ptr[0], shape=(n, COLS[name]))
        else:
            arr = inst.numpy.extract_atom(name)
            assert arr is not None, f"extract_atom({name!r}) returned None"
        out[name] = np.array(arr[:n])[order]
    return out


def assert_same(a, b, names, rtol=0.0, atol=0.0):
    for name in names:
        np.testing.assert_allclose(a[name], b[name], rtol=rtol, atol=atol, err_msg=name)


def read_back(inst, path):
    """A fresh instance reads a data file written by write_data."""
    inst.commands_string(f"units si\natom_style gsph\natom_modify map array\nread_data {path}")


def test_registered(lmp):
    assert lmp.has_style("atom", "gsph")
    assert lmp.has_style("pair", "gsph")
    for fix in ("gsph/reference", "gsph/material", "gsph/integrate", "gsph/wall"):
        assert lmp.has_style("fix", fix), fix
    assert "USER-GSPH" in lmp.installed_packages
    # the peers are in the same binary
    assert lmp.has_style("pair", "smd/tlsph") and lmp.has_style("pair", "smd/ulsph")
    assert lmp.has_style("pair", "sph/taitwater")


def test_data_file_round_trip(lmp, tmp_path):
    lmp.commands_string(BLOCK)
    before = state(lmp, ["rmass", "vfrac", "radius", "molecule", "type", "x", "v"])
    lmp.command(f"write_data {tmp_path}/blk.data")
    text = (tmp_path / "blk.data").read_text()
    assert "Atoms # gsph" in text
    with new_lmp() as other:
        read_back(other, tmp_path / "blk.data")
        after = state(other, ["rmass", "vfrac", "radius", "molecule", "type", "x", "v", "x0",
                              "smd_data_9", "rho"])
        assert_same(before, after, ["rmass", "vfrac", "radius", "molecule", "type", "x", "v"])
        # a data file starts an undeformed body: x0 = x, F = I, rho = m / V
        np.testing.assert_array_equal(after["x0"], after["x"])
        np.testing.assert_array_equal(after["smd_data_9"],
                                      np.tile(np.eye(3).ravel(), (len(after["id"]), 1)))
        np.testing.assert_allclose(after["rho"], 2700.0, rtol=1e-12)


def test_restart_round_trip_after_deformation(lmp, tmp_path):
    lmp.commands_string(BLOCK + SOLVER)
    lmp.command("velocity all ramp vx 0 20.0 x 0 0.6 sum no units box")
    lmp.command("run 12")
    before = state(lmp)
    # something happened, so the comparison is not trivially of zeros
    assert np.abs(before["smd_stress"]).max() > 0.0
    assert np.abs(before["x"] - before["x0"]).max() > 0.0
    lmp.command(f"write_restart {tmp_path}/blk.restart")
    with new_lmp() as other:
        other.command(f"read_restart {tmp_path}/blk.restart")
        assert other.extract_global("atom_style") == "gsph"
        after = state(other)
        assert_same(before, after, FIELDS)


def test_dump_custom_names_every_field(lmp, tmp_path):
    mda = pytest.importorskip("MDAnalysis")
    lmp.commands_string(BLOCK + SOLVER)
    lmp.command("velocity all ramp vx 0 20.0 x 0 0.6 sum no units box")
    lmp.command("run 3")
    names = ["x0", "y0", "z0", "vref", "vol", "support", "rho", "Fxx", "Fxy", "Fxz", "Fyx",
             "Fyy", "Fyz", "Fzx", "Fzy", "Fzz", "J", "sxx", "syy", "szz", "sxy", "sxz", "syz",
             "seq", "pressure", "epsp", "epsp_rate", "temp", "damage", "body"]
    lmp.command("compute p all property/atom " + " ".join(names))
    cols = " ".join(f"c_p[{k + 1}]" for k in range(len(names)))
    lmp.command(f"dump d all custom 1 {tmp_path}/blk.dump id type x y z mass {cols}")
    lmp.command("dump_modify d sort id format float %.17g")
    lmp.command("run 0")
    lmp.command("undump d")
    st = state(lmp)
    u = mda.Universe(str(tmp_path / "blk.dump"), format="LAMMPSDUMP", additional_columns=True,
                     lammps_coordinate_convention="unscaled")
    ts = u.trajectory[-1]
    # MDAnalysis keeps float32 and puts the box origin at 0
    np.testing.assert_allclose(ts.positions - ts.positions[0], st["x"] - st["x"][0], atol=1e-6)
    F = st["smd_data_9"]
    expect = {"x0": st["x0"][:, 0], "z0": st["x0"][:, 2], "vref": st["vfrac"],
              "support": st["radius"], "rho": st["rho"], "Fxx": F[:, 0], "Fyz": F[:, 5],
              "J": np.linalg.det(F.reshape(-1, 3, 3)), "sxx": st["smd_stress"][:, 0],
              "syz": st["smd_stress"][:, 5], "epsp": st["eff_plastic_strain"],
              "body": st["molecule"], "vol": st["rmass"] / st["rho"]}
    for k, name in enumerate(names):
        col = np.asarray(ts.data[f"c_p[{k + 1}]"], dtype=float)
        if name in expect:
            np.testing.assert_allclose(col, expect[name], rtol=1e-12, atol=1e-300, err_msg=name)
    s = st["smd_stress"]
    p = -(s[:, 0] + s[:, 1] + s[:, 2]) / 3
    np.testing.assert_allclose(np.asarray(ts.data[f"c_p[{names.index('pressure') + 1}]"], float),
                               p, rtol=1e-12, atol=1e-6)


def _error_of(inst, script):
    with pytest.raises(Exception) as err:
        inst.commands_string(script)
    return str(err.value)


def test_error_unknown_keyword(lmp):
    msg = _error_of(lmp, BLOCK + """
    pair_style gsph
    pair_coeff * *
    fix ref all gsph/reference kernel updated evry 100
    """)
    assert "Unknown fix gsph/reference keyword: evry" in msg


# one bad setting each: the command and the words its error must say
BAD_SETTINGS = [
    ("fix ref all gsph/reference spacing -1", "spacing must be >= 0, not -1"),
    ("fix ref all gsph/reference shape quadratic shape/support 0.5",
     "shape/support must be >= 1, not 0.5"),
    ("pair_style gsph stabilize 1 stabilize/length tiny",
     "Pair gsph: unknown stabilize/length tiny: use volume or smallest"),
    ("pair_style gsph weight mass", "Pair gsph: unknown weight mass: use cell or volume"),
    ("fix ref all gsph/reference kernel lagrangian", "unknown kernel lagrangian"),
]


@pytest.mark.parametrize("command,words", BAD_SETTINGS)
def test_error_bad_setting(lmp, command, words):
    assert words in _error_of(lmp, BLOCK + command + "\n")


def test_error_without_atom_map(lmp):
    """partners are looked up by ID: no map is an error at the fix, not a lost partner later"""
    script = BLOCK.replace("atom_modify map array\n", "") + SOLVER
    assert "atom_modify map array" not in script
    msg = _error_of(lmp, script)
    assert "Fix gsph/reference requires an atom map, see atom_modify" in msg


# the rows name partners by ID: commands that renumber IDs between runs must not go unnoticed
# (before: delete_atoms' default compress gave det F = -0.17 at the next run, no message)
@pytest.mark.parametrize("command,words", [
    ("delete_atoms region cut", "atom IDs were renumbered (delete_atoms does so unless "
                                "'compress no')"),
    ("delete_atoms region cut compress no", "or deleted"),
    ("reset_atoms id", "Cannot use reset_atoms id with a fix gsph/reference storing atom IDs")])
def test_error_ids_renumbered_or_partners_deleted(lmp, command, words):
    script = BLOCK + SOLVER + f"""run 3
region cut block INF 0.5 INF INF INF INF
{command}
run 3
"""
    msg = _error_of(lmp, script)
    assert words in msg, msg


def test_error_particle_with_two_materials(lmp):
    """overlapping material groups: the error names the atom and both fixes"""
    msg = _error_of(lmp, BLOCK + SOLVER + "group two type 2\n"
                    "fix mat2 two gsph/material linear E 1e9 nu 0.3 rho 1000\nrun 1\n")
    assert "is in the groups of 2 fix gsph/material (mat, mat2)" in msg, msg


def test_error_run_style_respa(lmp):
    """rRESPA calls none of the fixes' hooks: the block stood still with zero strain energy"""
    msg = _error_of(lmp, BLOCK + SOLVER + "run_style respa 2 2\nrun 10\n")
    assert "Pair gsph does not support run_style respa: use run_style verlet" in msg


@pytest.mark.parametrize("dt,warned", [(1e-7, False), (1e-4, True)])
def test_fixed_step_above_stable_estimate_warns(tmp_path, dt, warned):
    """the block's stable estimate is 0.1 m / 6.0 km/s = 1.6e-5 s"""
    script = BLOCK + SOLVER.replace("timestep 1e-7", f"timestep {dt}") + "run 0\n"
    assert f"timestep {dt}" in script
    (tmp_path / "in.dt").write_text(script)
    out = run_lmp(tmp_path / "in.dt", tmp_path).stdout
    assert ("exceeds the stable estimate" in out) == warned, out[-2000:]


def test_error_support_reaching_no_quadrature_point(lmp):
    """a kernel inside its own cell gives the particle no stiffness (it drifted freely)"""
    script = BLOCK + "set atom 5 diameter 0.05\n" + SOLVER + "run 0\n"
    msg = _error_of(lmp, script)
    assert "support radius 0.025 of atom 5 reaches none of its cell's quadrature points" in msg


def test_error_support_radius_too_small_for_its_cells(lmp):
    """support 0.8 spacings: its cells need more than the search; the message names the radius"""
    script = BLOCK.replace("diameter 0.4", "diameter 0.16") + SOLVER + "run 0\n"
    msg = _error_of(lmp, script)
    assert "raise fix gsph/reference search" in msg and "or the support radius" in msg


def test_error_quadratic_shape_beyond_search(lmp):
    """the quadratic fit's supports (1.5 x) must lie inside the search radius (1.2 x here)"""
    script = BLOCK + SOLVER.replace("every 5", "every 5 search 1.2 shape quadratic") + "run 0\n"
    msg = _error_of(lmp, script)
    assert "the quadratic shape values of atom" in msg and "raise fix gsph/reference search" in msg


def test_error_missing_volume(lmp):
    script = BLOCK.replace("set group all volume 0.001", "set atom 5 volume 0.001") + SOLVER
    script = script.replace("set group all volume 0.001", "")
    msg = _error_of(lmp, script + "run 1\n")
    assert "volume" in msg and "atom" in msg.lower()


def test_error_negative_mass_in_data_file(lmp, tmp_path):
    lmp.commands_string(BLOCK)
    lmp.command(f"write_data {tmp_path}/blk.data")
    lines = (tmp_path / "blk.data").read_text().splitlines()
    start = lines.index("Atoms # gsph") + 2
    fields = lines[start].split()
    fields[4] = "-2.7"    # id type body volume mass ...
    bad_id = fields[0]
    lines[start] = " ".join(fields)
    (tmp_path / "bad.data").write_text("\n".join(lines) + "\n")
    with new_lmp() as other:
        msg = _error_of(other, f"""
        units si
        atom_style gsph
        read_data {tmp_path}/bad.data
        """)
        assert "Invalid mass -2.7" in msg and f"atom {bad_id}" in msg


def test_error_particle_without_material(lmp):
    script = BLOCK + SOLVER.replace("fix mat all", "fix mat half_g") 
    script = script.replace("fix mat half_g", "group half_g type 1\nfix mat half_g")
    msg = _error_of(lmp, script + "run 1\n")
    assert "no fix gsph/material" in msg


def test_error_material_keywords(lmp):
    msg = _error_of(lmp, BLOCK + "fix mat all gsph/material j2 E 70e9 nu 0.3 H 1e8 rho 2700\n")
    assert "sigma0" in msg
    msg = _error_of(lmp, "fix mat2 all gsph/material neohookean E 1 nu 0.3\n")
    assert "rho" in msg


def test_write_data_after_deformation_reads_back(lmp, tmp_path):
    """A data file written mid-run starts an undeformed body at the deformed positions."""
    lmp.commands_string(BLOCK + SOLVER)
    lmp.command("velocity all ramp vx 0 20.0 x 0 0.6 sum no units box")
    lmp.command("run 10")
    before = state(lmp, ["x", "vfrac", "rmass"])
    lmp.command(f"write_data {tmp_path}/mid.data")
    with new_lmp() as other:
        read_back(other, tmp_path / "mid.data")
        after = state(other, ["x", "x0", "vfrac", "rmass"])
        np.testing.assert_allclose(after["x"], before["x"], rtol=1e-12)
        np.testing.assert_array_equal(after["x0"], after["x"])
        assert_same(before, after, ["vfrac", "rmass"], rtol=1e-15)    # 17-digit text
