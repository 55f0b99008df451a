"""Taylor bar impact (paper §5.2): copper-like bar onto a rigid frictionless wall."""
import numpy as np

from .geometry import cylinder, write_gsph_data, write_smd_data

# problem data (SI)
L0, R0, V0 = 32.4e-3, 3.2e-3, 227.0
E, NU, SY, H, RHO = 117e9, 0.35, 0.4e9, 0.1e9, 8930.0
T_END = 80e-6
REFERENCE = {"final_length_mm": (21.42, 21.22, 21.64), "foot_radius_mm": (7.22, 7.0, 7.3),
             "max_plastic_strain": (3.0, 2.5, 3.5)}
RESOLUTIONS = {"coarse": 4, "medium": 6, "fine": 8, "xfine": 10}
STABILIZE = 0.03
VISCOSITY = (0.06, 0.0)    # linear, quadratic bulk viscosity (MACHDYN's Taylor-bar setting)
VARIANTS = ("updated", "adaptive", "total", "nodal", "updated-unstab", "updated-noav", "tlsph")


def particles(resolution):
    n = RESOLUTIONS[resolution] if resolution in RESOLUTIONS else int(resolution)
    pts, dxy, dz = cylinder(R0, L0, n)
    return pts, dxy, dz


def write(workdir, resolution="coarse", variant="updated", support=2.0, cfl=0.3, every=100):
    pts, dxy, dz = particles(resolution)
    vol = dxy * dxy * dz
    dmax = max(dxy, dz)
    R = support * dmax
    box = [(-3.2 * R0, 3.2 * R0), (-3.2 * R0, 3.2 * R0), (-0.2 * L0, 1.1 * L0)]
    zw = 0.0    # the impact face; fix gsph/wall keeps particle centres half a cell off it
    common = f"""
variable t equal time
variable zmax equal bound(all,zmax)
variable r atom sqrt(x*x+y*y)*(z<{zw + 0.75 * dz:.9g})
compute rfoot all reduce max v_r
variable Lf equal (v_zmax+{0.5 * dz:.9g})*1000
variable rf equal (c_rfoot+{0.5 * dxy:.9g})*1000
variable ke equal ke
variable pe equal pe
"""
    if variant == "tlsph":
        write_smd_data(workdir / "bar.data", pts, vol, RHO * vol, R, 0.5 * dmax, box)
        script = f"""# Taylor bar with MACHDYN smd/tlsph (peer comparison; settings of anchors.md)
units si
dimension 3
boundary f f f
atom_style smd
atom_modify map array
comm_modify vel yes
newton off
neighbor {0.5 * R:.9g} bin
neigh_modify every 5 delay 0 check yes
read_data bar.data
velocity all set 0 0 {-V0} units box
pair_style smd/tlsph
pair_coeff 1 1 *COMMON {RHO} {E} {NU} 0.06 0.0 10.0 1.0 &
  *STRENGTH_LINEAR_PLASTIC {SY} {H} *EOS_LINEAR *END
fix dtfix all smd/adjust_dt {cfl / 3:.3g}
fix integ all smd/integrate_tlsph
region face block INF INF INF INF INF {zw + 0.5 * dz:.9g} units box
group face region face
fix wall face setforce NULL NULL 0.0
velocity face set NULL NULL 0.0 units box
compute p all smd/plastic/strain
compute epmax all reduce max c_p
compute h all gsph/health {0.5 * min(dxy, dz):.9g}
{common}
variable epmax equal c_epmax
fix out all print 20 "$t ${{Lf}} ${{rf}} ${{epmax}} ${{ke}} ${{pe}} 0.0 $(c_h[1]) $(c_h[2])" file table.txt screen no title "# t Lf_mm rf_mm epmax ke pe fwall nnmin Jmin"
fix halt all halt 20 v_t > {T_END} error continue
thermo 200
thermo_style custom step time dt ke v_Lf v_rf c_epmax
run 1000000
write_dump all custom final.dump id x y z c_p modify sort id
"""
    else:
        write_gsph_data(workdir / "bar.data", pts, vol, RHO * vol, R, box)
        kernel = {"total": "total", "eulerian": "eulerian"}.get(variant.split("-")[0], "updated")
        # "-unstab": the paper's method alone; otherwise the MLS null-space stabilization
        unstab = variant.endswith("-unstab")
        stab = ("" if unstab else f" stabilize {STABILIZE}") + (
            "" if variant.endswith("-noav") else f" viscosity {VISCOSITY[0]} {VISCOSITY[1]}")
        shape = "" if unstab else " shape yes"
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
neigh_modify every 1 delay 0 check yes
read_data bar.data
velocity all set 0 0 {-V0} units box
pair_style gsph cutfactor 3.0{stab}
pair_coeff * *
fix ref all gsph/reference kernel {kernel} integration {integ} {reset} search 3.0{shape}
fix mat all gsph/material j2 E {E} nu {NU} sigma0 {SY} H {H} rho {RHO}
fix int all gsph/integrate cfl {cfl}
fix wall all gsph/wall z lo {zw:.9g} slip
compute pa all property/atom epsp
compute epmax all reduce max c_pa
compute h all gsph/health {0.5 * min(dxy, dz):.9g}
{common}
variable epmax equal c_epmax
fix out all print 20 "$t ${{Lf}} ${{rf}} ${{epmax}} ${{ke}} ${{pe}} $(f_wall[3]) $(c_h[1]) $(c_h[2])" file table.txt screen no title "# t Lf_mm rf_mm epmax ke pe fwall nnmin Jmin"
fix halt all halt 20 v_t > {T_END} error continue
thermo 200
thermo_style custom step time dt ke pe v_Lf v_rf c_epmax f_ref[1]
run 1000000
write_dump all custom final.dump id x y z c_pa modify sort id
"""
    (workdir / "in.taylor").write_text(script)
    return {"particles": int(pts.shape[0]), "spacing_mm": [dxy * 1e3, dz * 1e3],
            "support_radius_mm": R * 1e3}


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
