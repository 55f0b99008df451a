"""Rubber billet compression (paper §5.1): 2D plane strain between rigid sticking platens."""
import numpy as np

from .geometry import lattice_2d, write_gsph_data, write_smd_data

L, E, NU, RHO = 2.54, 1.0, 0.49, 1.0
SPEED = 0.05          # closing speed of the platens together (each moves SPEED/2)
STRAIN_END = 0.92
NN_TRIP = 0.5         # clumping: nearest neighbour below this fraction of the spacing that the
                      # local F predicts (sigma_min(F) * initial spacing), see compute gsph/health
RESOLUTIONS = {"coarse": 20, "medium": 40, "fine": 80}
STABILIZE = 0.3
VARIANTS = ("updated", "total", "eulerian", "nodal", "updated-unstab", "total-unstab",
            "eulerian-unstab", "nodal-unstab", "tlsph", "ulsph")


def write(workdir, resolution="coarse", variant="updated", arrangement="structured",
          support=None, cfl=0.3, every=100):
    import os
    support = float(os.environ.get("GSPH_SUPPORT", "2.0")) if support is None else support
    n = RESOLUTIONS[resolution] if resolution in RESOLUTIONS else int(resolution)
    dx = L / n
    pts = lattice_2d(n, n, dx, dx, perturb=0.25 if arrangement == "unstructured" else 0.0)
    vol = dx * dx
    R = support * dx
    box = [(-1.5 * L, 2.5 * L), (-0.5 * L, 1.5 * L), (-0.5, 0.5)]
    ylo, yhi = pts[:, 1].min(), pts[:, 1].max()
    gap0 = L
    v = 0.5 * SPEED
    t_end = STRAIN_END * L / SPEED
    common = f"""
variable t equal time
variable strain equal {SPEED}*time/{gap0}
variable nn equal c_h[1]
variable bad equal (c_h[5]<{NN_TRIP})||(c_h[2]<=0)||(c_h[4]>0)
"""
    if variant in ("tlsph", "ulsph"):
        write_smd_data(workdir / "billet.data", pts, vol, RHO * vol, R, 0.5 * dx, box)
        if variant == "tlsph":
            pair = (f"pair_style smd/tlsph\npair_coeff 1 1 *COMMON {RHO} {E} {NU} 0.06 0.0 10.0 1.0 "
                    f"&\n  *STRENGTH_LINEAR *EOS_LINEAR *END\nfix integ all smd/integrate_tlsph")
        else:
            pair = (f"pair_style smd/ulsph *DENSITY_CONTINUITY *VELOCITY_GRADIENT *NO_GRADIENT_CORRECTION\n"
                    f"pair_coeff 1 1 *COMMON {RHO} {E * 1/(3*(1-2*NU))} {E/(2*(1+NU))} 0.06 0.0 1.0 "
                    f"&\n  *EOS_TAIT 7 *END\nfix integ all smd/integrate_ulsph adjust_radius 1.01 10 15")
        script = f"""# billet with MACHDYN {variant}
units si
dimension 2
boundary f f p
atom_style smd
atom_modify map array
comm_modify vel yes
newton off
neighbor {0.5 * R:.9g} bin
neigh_modify every 5 delay 0 check yes
read_data billet.data
{pair}
fix dtfix all smd/adjust_dt {cfl / 3:.3g}
region bot block INF INF INF {ylo + 0.01 * dx:.9g} INF INF units box
region top block INF INF {yhi - 0.01 * dx:.9g} INF INF INF units box
group bot region bot
group top region top
fix vbot bot smd/setvel 0 {v} 0
fix vtop top smd/setvel 0 {-v} 0
compute ftop top reduce sum fy
compute h all gsph/health {dx:.9g}
{common}
fix out all print 50 "$t ${{strain}} $(c_ftop) $(c_h[1]) $(c_h[2]) $(c_h[3]) $(c_h[4]) $(c_h[5])" file table.txt screen no title "# t strain force nnmin Jmin Jmax nbad nnaff"
fix halt all halt 50 v_bad > 0.5 error continue
fix hend all halt 50 v_strain > {STRAIN_END} error continue
thermo 500
run 10000000
"""
    else:
        write_gsph_data(workdir / "billet.data", pts, vol, RHO * vol, R, box)
        kernel = {"total": "total", "eulerian": "eulerian"}.get(variant.replace("-unstab", ""), "updated")
        # "-unstab": the paper's method alone; otherwise the MLS null-space stabilization
        unstab = variant.endswith("-unstab")
        stab = "" if unstab else f" stabilize {STABILIZE}"
        shape = "" if unstab else " shape yes"
        variant_base = variant.replace("-unstab", "")
        integ = "nodal" if variant.startswith("nodal") else "scni"
        script = f"""# billet with GSPH (variant {variant}, {arrangement})
units si
dimension 2
boundary f f p
atom_style gsph
atom_modify map array
neighbor {0.3 * R:.9g} bin
neigh_modify every 1 delay 0 check yes
read_data billet.data
pair_style gsph cutfactor 3.0{stab}
pair_coeff * *
fix ref all gsph/reference kernel {kernel} integration {integ} every {every} search 3.0{shape}
fix mat all gsph/material neohookean E {E} nu {NU} rho {RHO}
fix int all gsph/integrate cfl {cfl}
fix bot all gsph/wall y lo 0.0 vel {v} stick
fix top all gsph/wall y hi {L:.12g} vel {-v} stick
compute h all gsph/health {dx:.9g}
{common}
fix out all print 50 "$t ${{strain}} $(f_top[2]) $(c_h[1]) $(c_h[2]) $(c_h[3]) $(c_h[4]) $(c_h[5])" file table.txt screen no title "# t strain force nnmin Jmin Jmax nbad nnaff"
fix halt all halt 50 v_bad > 0.5 error continue
fix hend all halt 50 v_strain > {STRAIN_END} error continue
thermo 500
thermo_style custom step time ke pe v_strain f_top[2] c_h[1] c_h[2]
run 10000000
"""
    (workdir / "in.billet").write_text(script)
    return {"particles": int(pts.shape[0]), "arrangement": arrangement, "spacing": dx,
            "support_radius": R}


def summarize(names, table):
    out = {"stable": False, "max_stable_strain": 0.0, "unstable_at": None,
           "unstable_reason": None, "force_strain": []}
    if table.shape[0] == 0:
        return out
    c = {n: table[:, k] for k, n in enumerate(names)}
    bad = (c["nnaff"] < NN_TRIP) | (c["Jmin"] <= 0) | (c["nbad"] > 0)
    ok_rows = np.where(~bad)[0]
    last_ok = ok_rows[-1] if ok_rows.size else 0
    out["max_stable_strain"] = float(c["strain"][last_ok])
    if bad.any():
        k = int(np.argmax(bad))
        out["unstable_at"] = float(c["strain"][k])
        reason = []
        if c["nnaff"][k] < NN_TRIP:
            reason.append(f"clumping (nearest neighbour {c['nnaff'][k]:.2f} of the affine spacing)")
        if c["Jmin"][k] <= 0:
            reason.append("det F <= 0")
        if c["nbad"][k] > 0:
            reason.append("non-finite state")
        out["unstable_reason"] = ", ".join(reason)
    out["stable"] = bool(not bad.any() and c["strain"][-1] >= 0.9)
    # force per unit thickness on the top platen (positive in compression)
    out["force_strain"] = [[float(s), float(abs(f))] for s, f in zip(c["strain"], c["force"])]
    return out
