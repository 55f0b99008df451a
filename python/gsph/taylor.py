"""Taylor bar impact (paper §5.2): copper-like bar onto a rigid frictionless wall.

GSPH variants model the frictionless rigid wall by symmetry: the bar and its mirror image
collide at z = 0 with +-v0 (while the contact is compressive the plane z = 0 then moves exactly
like a frictionless wall: no normal velocity, no shear traction). The `wall*` variants use
fix gsph/wall instead (particle centres held half a cell off the plane).
"""
import numpy as np

from .geometry import (shot_commands, cylinder, with_mirror_image, write_gsph_data,
                       write_smd_data)

# problem data (SI)
L0, R0, V0 = 32.4e-3, 3.2e-3, 227.0
E, NU, SY, H, RHO = 117e9, 0.35, 0.4e9, 0.1e9, 8930.0
T_END = 80e-6
REFERENCE = {"final_length_mm": (21.42, 21.22, 21.64), "foot_radius_mm": (7.22, 7.0, 7.3),
             "max_plastic_strain": (3.0, 2.5, 3.5)}
RESOLUTIONS = {"coarse": 4, "medium": 6, "fine": 8, "xfine": 10}
STABILIZE = 0.01        # chosen from the alpha study in examples/taylor_bar/README.md
VISCOSITY = (0.06, 0.0)    # linear, quadratic bulk viscosity (MACHDYN's Taylor-bar setting)
# drop partners with |B_IJ| < 1e-2 max|B_I.| (linear consistency restored exactly): 1.2-1.4x
# faster, final length / radius / eps_p unchanged to 4 digits at coarse and medium resolution
PRUNE = 1e-2
# supports grow with the stretch up to CAP x the initial radius (a lower cap inverts particles
# of the medium bar); the search radius needs the largest support plus the cell's reach
# (at most 2.3 x R0 measured over the medium bar's resets)
CAP, SEARCH = 1.5, 2.5
# updated*/adaptive/total/nodal: symmetric pair of bars, pair_style gsph weight volume
# (updated-cell: weight cell); wall: fix gsph/wall with weight cell (the previous default),
# wall-volume: fix gsph/wall with weight volume
VARIANTS = ("updated", "adaptive", "total", "nodal", "updated-unstab", "updated-noav",
            "updated-cell", "wall", "wall-volume", "tlsph")


def particles(resolution):
    n = RESOLUTIONS[resolution] if resolution in RESOLUTIONS else int(resolution)
    pts, dxy, dz = cylinder(R0, L0, n)
    return pts, dxy, dz


def write(workdir, resolution="coarse", variant="updated", support=2.0, cfl=0.3, every=100,
          t_end=T_END, stabilize=STABILIZE, spacing=None):
    pts, dxy, dz = particles(resolution)
    vol = dxy * dxy * dz
    dmax = max(dxy, dz)
    R = support * dmax
    box = [(-3.2 * R0, 3.2 * R0), (-3.2 * R0, 3.2 * R0), (-0.2 * L0, 1.1 * L0)]
    zw = 0.0    # the impact face (wall plane or symmetry plane)
    wall = variant.startswith("wall")
    mirror = variant != "tlsph" and not wall
    # the bar is type 1; in the symmetric model its mirror image is type 2
    common = f"""
group bar type 1
variable t equal time
variable zmax equal bound(bar,zmax)
variable r atom sqrt(x*x+y*y)*(z>{zw:.9g})*(z<{zw + 0.75 * dz:.9g})
compute rfoot bar reduce max v_r
variable Lf equal (v_zmax+{0.5 * dz:.9g})*1000
variable rf equal (c_rfoot+{0.5 * dxy:.9g})*1000
"""
    if variant == "tlsph":
        script = _tlsph_script(workdir, pts, dxy, dz, vol, box, zw, common + ENERGY_ALL)
    else:
        if mirror:
            allp, types = with_mirror_image(pts, 2)
            vel = np.zeros_like(allp)
            vel[:, 2] = np.where(types == 1, -V0, V0)
            box[2] = (-1.1 * L0, 1.1 * L0)
            write_gsph_data(workdir / "bar.data", allp, vol, RHO * vol, R, box, types=types,
                            vel=vel)
            # per bar: kinetic energy of the bar, half the (symmetric) strain energy; force on
            # the plane = minus the axial force the image exerts on the bar
            start = """variable ke equal c_kebar
variable pe equal pe/2
compute kebar bar ke
compute fzbar bar reduce sum fz
variable fwall equal -c_fzbar
"""
            wallfix = "# frictionless rigid wall = symmetry plane z = 0 between the bar and its image"
        else:
            write_gsph_data(workdir / "bar.data", pts, vol, RHO * vol, R, box)
            start = f"""velocity all set 0 0 {-V0} units box
{ENERGY_ALL}variable fwall equal f_wall[3]
"""
            wallfix = f"fix wall all gsph/wall z lo {zw:.9g} slip"
        kernel = {"total": "total", "eulerian": "eulerian"}.get(variant.split("-")[0], "updated")
        # "-unstab": the paper's method alone; otherwise the MLS null-space stabilization
        unstab = variant.endswith("-unstab")
        weight = "cell" if variant in ("updated-cell", "wall") else "volume"
        stab = ("" if unstab or not stabilize else f" stabilize {stabilize}") + (
            "" if variant.endswith("-noav") else f" viscosity {VISCOSITY[0]} {VISCOSITY[1]}")
        shape = "" if unstab or not stabilize else " shape yes"
        integ = "nodal" if variant.startswith("nodal") else "scni"
        reset = f"every {every}" if not variant.startswith("adaptive") else "every 0 adaptive 0.1"
        script = f"""# Taylor bar with GSPH (variant {variant})
units si
dimension 3
boundary f f f
atom_style gsph
atom_modify map array
comm_modify vel yes
neighbor {0.3 * R:.9g} bin
neigh_modify every 1 delay 0 check yes one 20000 page 400000
read_data bar.data
{common}{start}pair_style gsph cutfactor 3.0{stab} weight {weight}
pair_coeff * *
fix ref all gsph/reference kernel {kernel} integration {integ} {reset} search {SEARCH} cap {CAP}{shape} prune {PRUNE}{"" if spacing is None else f" spacing {spacing}"}
fix mat all gsph/material j2 E {E} nu {NU} sigma0 {SY} H {H} rho {RHO}
fix int all gsph/integrate cfl {cfl}
{wallfix}
compute pa all property/atom epsp
compute epmax bar reduce max c_pa
compute h all gsph/health {0.5 * min(dxy, dz):.9g}
variable epmax equal c_epmax
fix out all print 50 "$t ${{Lf}} ${{rf}} ${{epmax}} ${{ke}} ${{pe}} ${{fwall}} $(c_h[1]) $(c_h[2]) $(f_ref[6])" file table.txt screen no title "# t Lf_mm rf_mm epmax ke pe fwall nnmin Jmin cellratio"
fix halt all halt 50 v_t > {t_end} error continue
{dump_commands("c_pa")}
thermo 200
thermo_style custom step time dt ke pe v_Lf v_rf c_epmax f_ref[1]
run 1000000
write_dump bar custom final.dump id x y z c_pa modify sort id colname 5 epsp
"""
    (workdir / "in.taylor").write_text(script)
    return {"particles": int(pts.shape[0]) * (2 if mirror else 1),
            "particles_per_bar": int(pts.shape[0]), "wall": "symmetry" if mirror else "wall",
            "spacing_mm": [dxy * 1e3, dz * 1e3], "support_radius_mm": R * 1e3}


ENERGY_ALL = """variable ke equal ke
variable pe equal pe
"""


# ---------------------------------------------------------------------------------------------
# deformed-configuration output (all variants)

DUMP_TIMES = (12e-6,)     # intermediate check (anchors.md: foot radius ~5.45 mm); final: final.dump



def dump_commands(pcol, tnow="time"):
    """config.dump: one frame (id x y z epsp) on the first step at or past each of DUMP_TIMES
    (see _shot_commands)."""
    return f"""{shot_commands(DUMP_TIMES, tnow)}
dump cfg bar custom 1 config.dump id x y z {pcol}
dump_modify cfg skip v_noshot sort id colname 5 epsp time yes format float %.7g
"""


# ---------------------------------------------------------------------------------------------
# MACHDYN peer: smd/tlsph with the settings of anchors.md (linear plasticity, linear EOS,
# Q1 0.06, hourglass 10, kernel support 2.01 dx, rigid frictionless wall: any particle at or
# below the plane through the face layer's centres has its axial velocity zeroed)

SMD_SUPPORT = 2.01


def _tlsph_script(workdir, pts, dxy, dz, vol, box, zw, common):
    dmax = max(dxy, dz)
    h = SMD_SUPPORT * dmax                 # kernel support h = r_i + r_j
    write_smd_data(workdir / "bar.data", pts, vol, RHO * vol, 0.5 * h, 0.5 * dmax, box)
    zface = pts[:, 2].min()
    return f"""# Taylor bar with MACHDYN smd/tlsph (peer comparison; settings of anchors.md)
units si
dimension 3
boundary f f f
atom_style smd
atom_modify map array
comm_modify vel yes
newton off
neighbor {0.5 * h:.9g} bin
neigh_modify every 5 delay 0 check yes
read_data bar.data
velocity all set 0 0 {-V0} units box
group tlsph type 1
pair_style smd/tlsph
pair_coeff 1 1 *COMMON {RHO} {E} {NU} 0.06 0.0 10.0 1.0 &
  *STRENGTH_LINEAR_PLASTIC {SY} {H} *EOS_LINEAR *END
fix dtfix all smd/adjust_dt 0.1
fix integ all smd/integrate_tlsph
region face block INF INF INF INF INF {zface + 0.01 * dz:.9g} units box
fix wall all smd/setvel NULL NULL 0.0 region face
compute p all smd/plastic/strain
compute epmax all reduce max c_p
compute eint all smd/internal/energy
compute eisum all reduce sum c_eint
compute h all gsph/health {0.5 * min(dxy, dz):.9g}
# J from the Green-Lagrange strain (C = I + 2E); F is set on the first force call, J := 1 at step 0
compute E all smd/tlsph/strain
variable cxx atom 1+2*c_E[1]
variable cyy atom 1+2*c_E[2]
variable czz atom 1+2*c_E[3]
variable cxy atom 2*c_E[4]
variable cxz atom 2*c_E[5]
variable cyz atom 2*c_E[6]
variable J atom (step>0)*sqrt(abs(v_cxx*(v_cyy*v_czz-v_cyz*v_cyz)-v_cxy*(v_cxy*v_czz-v_cyz*v_cxz)+v_cxz*(v_cxy*v_cyz-v_cyy*v_cxz)))+(step<1)
compute Jr all reduce min v_J
{common}
# MACHDYN changes dt without update->update_time(): thermo 'time' is wrong, f_dtfix is the time
variable t equal f_dtfix
variable pe equal c_eisum
variable epmax equal c_epmax
variable ndel atom mol<0
compute nd all reduce sum v_ndel
fix out all print 50 "${{t}} ${{Lf}} ${{rf}} ${{epmax}} ${{ke}} ${{pe}} $(f_wall[3]) $(c_h[1]) $(c_Jr) $(c_nd) $(step)" file table.txt screen no title "# t Lf_mm rf_mm epmax ke pe fwall nnmin Jmin ndel step"
fix halt all halt 50 v_t > {T_END} error continue
{dump_commands("c_p", tnow="f_dtfix")}
thermo 200
thermo_style custom step f_dtfix dt ke v_Lf v_rf c_epmax
run 1000000
write_dump all custom final.dump id x y z c_p modify sort id colname 5 epsp
"""


def summarize(names, table):
    if table.shape[0] == 0:
        return {}
    col = {n: table[:, k] for k, n in enumerate(names)}
    last = table[-1]
    out = {"final_time_us": float(col["t"][-1] * 1e6),
           "final_length_mm": float(col["Lf_mm"][-1]),
           "foot_radius_mm": float(col["rf_mm"][-1]),
           "max_plastic_strain": float(col["epmax"][-1]),
           "final_kinetic_energy_J": float(col["ke"][-1]),
           "initial_kinetic_energy_J": float(col["ke"][0]),
           "length_history": [[float(t * 1e6), float(L)] for t, L in
                              zip(col["t"][::5], col["Lf_mm"][::5])]}
    out["stable"] = bool(np.all(np.isfinite(last)) and col["Jmin"].min() > 0)
    return out
