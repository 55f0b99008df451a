#!/usr/bin/env python3
"""Finite-element reference for the billet with sticking platens (quasi-static, plane strain).

The package's compressible neo-Hookean, W = mu/2 (tr C - 3 - 2 ln J) + lambda/2 ln^2 J (its
Kirchhoff stress is tau = mu (b - I) + lambda ln J I), on a quarter of the billet (symmetry
planes x = 0 and y = 0, sticking platen at y = L/2: u_x = 0, u_y prescribed), quadratic
triangles (scikit-fem), full Newton with the exact tangent, strain steps that halve when Newton
fails. The run ends where Newton can no longer be made to converge or an element inverts.
Without contact, from the strain where the side surface first reaches the platen plane beyond
the corner (fold-over, recorded) it passes through the platen, and the force is no longer a
reference. A second run (`contact` in the output) follows the fold: a side node that reaches
the platen plane sticks to it from then on, as fix gsph/wall stick holds any particle that
reaches it. Prints and writes the platen force per unit thickness against the average
strain (columns: strain, force, min J, how far the side surface is beyond the platen plane
as a fraction of the gap), and the strain at which the tangent of the frictionless model
turns singular along the exact homogeneous solution (the discrete surface bifurcation).

    .venv/bin/python tools/fe_billet.py [--n 16] [--critical 4 8 16]
        [--out examples/billet/fe_reference.json]     (about 8 min)
    .venv/bin/python tools/fe_billet.py --fields-only  (about 2 min)

Both write examples/billet/fe_fields.npz: the displacement field of the run with contact at
gsph.billet.FIELD_STRAINS (P2 dofs of _model(n)), against which gsph.billet.fe_position_error
measures where the particles of a run are.

It also solves the sticking billet held half a particle spacing inside its ends, for each
particle resolution (inset_force_strain): how particle runs behave whose walls hold the end rows
at their centres with the rows' faces on the platen planes (the billet's earlier setup; it now
puts the end rows' centres on the planes). That separates the error of holding the rows there
from the rest.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
from gsph.billet import E, NU, L, RESOLUTIONS  # noqa: E402


def _model(n, slip=False, inset=0.0):
    """Mesh, basis, forms and boundary dofs of the quarter model; inset: the platen holds the
    billet that far inside each end (as walls that hold whole end rows whose faces are on the
    platen planes: half a spacing in), so the deformable height is L - 2 inset."""
    from skfem import Basis, BilinearForm, ElementTriP2, ElementVector, LinearForm, MeshTri
    from skfem.helpers import ddot, grad

    mu = E / (2 * (1 + NU))
    lam = E * NU / ((1 + NU) * (1 - 2 * NU))
    h = 0.5 * L
    hy = h - inset
    mesh = MeshTri.init_tensor(np.linspace(0, h, n + 1), np.linspace(0, hy, n + 1))
    basis = Basis(mesh, ElementVector(ElementTriP2()), intorder=4)

    def kinematics(w):
        F = grad(w["u"]) + np.eye(2)[:, :, None, None]
        J = F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0]
        Fi = np.array([[F[1, 1], -F[0, 1]], [-F[1, 0], F[0, 0]]]) / J
        return F, J, Fi

    def piola(F, J, Fi):    # first Piola-Kirchhoff stress of the package's neo-Hookean
        FiT = np.swapaxes(Fi, 0, 1)
        return mu * (F - FiT) + lam * np.log(J) * FiT

    @LinearForm
    def residual(v, w):
        return ddot(piola(*kinematics(w)), grad(v))

    def mat(a, b):    # (2,2,...) @ (2,2,...)
        return np.einsum("ij...,jk...->ik...", a, b)

    @BilinearForm
    def tangent(du, v, w):
        F, J, Fi = kinematics(w)
        gv, gd = grad(v), grad(du)
        A = mat(gv, Fi)
        B = mat(gd, Fi)
        return (mu * ddot(gv, gd) + (mu - lam * np.log(J)) * np.einsum("ij...,ji...", A, B)
                + lam * np.einsum("ii...", A) * np.einsum("ii...", B))

    dofs = basis.get_dofs
    # all dofs of the boundary facets (vertices and, for P2, edge midpoints)
    left = dofs(lambda x: np.isclose(x[0], 0.0)).all("u^1")
    bottom = dofs(lambda x: np.isclose(x[1], 0.0)).all("u^2")
    top = dofs(lambda x: np.isclose(x[1], hy))
    top_x, top_y = top.all("u^1"), top.all("u^2")
    # slip: frictionless platen (u_x free), the check against the exact solution
    fixed = np.unique(np.concatenate([left, bottom, top_y] + ([] if slip else [top_x])))
    side_y = dofs(lambda x: np.isclose(x[0], h)).all("u^2")
    side_y = side_y[basis.doflocs[1, side_y] < hy - 1e-9]    # not the corner itself
    return dict(h=h, hy=hy, mesh=mesh, basis=basis, kinematics=kinematics, piola=piola,
                residual=residual,
                tangent=tangent, top_y=top_y, fixed=fixed, side_y=side_y)


def virial_force(m, u, gap):
    """Platen force of the whole billet from the stresses: in equilibrium the integral of
    sigma_yy over the current quarter equals gap x (force on its platen), since only the platen
    and what sticks to it (at y = gap) carry y-traction at y != 0. Independent of the reactions,
    so it checks that they hold everything the platen pushes (contact nodes included)."""
    from skfem import Functional, asm

    @Functional
    def syy_da(w):    # sigma da = P F^T dA
        F, J, Fi = m["kinematics"](w)
        P = m["piola"](F, J, Fi)
        return P[1, 0] * F[1, 0] + P[1, 1] * F[1, 1]

    basis = m["basis"]
    return -2.0 * float(asm(syy_da, basis, u=basis.interpolate(u))) / gap


def homogeneous_critical_strain(n, lo=0.3, hi=0.9):
    """Strain at which the tangent stiffness of the frictionless quarter model (symmetry
    planes, frictionless platen) along the exact homogeneous solution first becomes singular:
    the discrete counterpart of gsph.billet.surface_instability_strain (a finite mesh can
    only carry surface waves down to its element size, so it bifurcates later)."""
    from skfem import asm, condense
    from gsph.billet import _lateral_stretch
    m = _model(n, slip=True)
    basis = m["basis"]

    def smallest_eig(strain):
        l = 1.0 - strain
        a = _lateral_stretch(l)
        u = np.zeros(basis.N)
        u[0::2] = (a - 1.0) * basis.doflocs[0, 0::2]
        u[1::2] = (l - 1.0) * basis.doflocs[1, 1::2]
        K = asm(m["tangent"], basis, u=basis.interpolate(u))
        Kc = condense(K, D=m["fixed"], expand=False)    # the matrix alone (no right-hand side)
        return float(np.linalg.eigvalsh(Kc.toarray())[0])

    ss = np.linspace(lo, hi, 21)
    ev = [smallest_eig(s_) for s_ in ss]
    k = next(k for k in range(len(ss) - 1) if ev[k] > 0.0 >= ev[k + 1])
    a_, b_ = ss[k], ss[k + 1]
    for _ in range(40):
        mid = 0.5 * (a_ + b_)
        if smallest_eig(mid) > 0.0:
            a_ = mid
        else:
            b_ = mid
    return 0.5 * (a_ + b_)


def solve(n, strain_end=0.92, d_strain=0.01, verbose=True, slip=False, inset=0.0,
          contact=False, state=None, record=None):
    """Platen force against the average strain of the whole billet (platen travel / L).
    contact: side-surface nodes that reach the platen plane stick to it from then on (the
    step is solved again with them held on the plane where they reached it), so the fold-over
    is followed instead of passing through the platen; their reactions count in the platen
    force. record: strains at which the steps end exactly and the displacement is kept
    (state["fields"] = {strain: u}; without it the steps are as before)."""
    from skfem import asm, condense, solve as lin_solve

    m = _model(n, slip, inset)
    h, hy, basis, kinematics = m["h"], m["hy"], m["basis"], m["kinematics"]
    residual, tangent, top_y, fixed = m["residual"], m["tangent"], m["top_y"], m["fixed"]
    side_y, mesh = m["side_y"], m["mesh"]
    y0_side = basis.doflocs[1, side_y]

    u = np.zeros(basis.N)
    rows, strain, step = [], 0.0, d_strain
    fold_at = None
    side_x = side_y - 1    # interleaved dofs: x of a node just before its y
    assert np.allclose(basis.doflocs[:, side_x], basis.doflocs[:, side_y])
    held = np.zeros(len(side_y), bool)    # side nodes stuck to the platen
    x_held = np.zeros(len(side_y))         # their x displacement, frozen at contact
    pending = sorted(record or [])
    fields = {}
    while strain < strain_end - 1e-12 and step > 1e-4:
        target = min(strain + step, strain_end)
        ahead = [r for r in pending if r > strain + 1e-12]
        if ahead:
            target = min(target, ahead[0])
        gap = hy - h * target    # platen plane (of the held material) at the end of the step
        trial = u.copy()
        # start from the last converged state with the platen moved to its new position
        trial[top_y] = -target * h
        trial[side_y[held]] = gap - y0_side[held]
        trial[side_x[held]] = x_held[held]
        D = np.unique(np.concatenate([fixed, side_y[held], side_x[held]]))
        ok, Jq = False, None
        for _ in range(30):
            ut = basis.interpolate(trial)
            if not (np.array(kinematics({"u": ut})[1]) > 0).all():
                break
            K = asm(tangent, basis, u=ut)
            r = asm(residual, basis, u=ut)
            du = lin_solve(*condense(K, -r, D=D))
            trial += du
            if np.linalg.norm(du) < 1e-10 * max(1.0, np.linalg.norm(trial)):
                Jq = np.array(kinematics({"u": basis.interpolate(trial)})[1])
                ok = bool((Jq > 0).all())
                break
        if not ok:
            step *= 0.5
            continue
        ys = y0_side + trial[side_y]
        arrived = ~held & (ys >= gap)
        if contact and arrived.any():
            # these nodes reached the platen during the step: hold them where they are (on the
            # plane) and solve the step again
            held |= arrived
            x_held[arrived] = trial[side_x[arrived]]
            continue
        u, strain = trial, target
        hit = min(pending, key=lambda r_: abs(strain - r_), default=None)
        if hit is not None and abs(strain - hit) < 1e-12:
            fields[hit] = u.copy()
        r = asm(residual, basis, u=basis.interpolate(u))
        # quarter model: the platen force on half the width; x2 for the whole platen
        force = -2.0 * float(r[top_y].sum() + r[side_y[held]].sum())
        Jmin = float(Jq.min())    # of the converged state, checked above
        free = ~held
        # a free side node at or beyond the platen plane: the surface has folded onto it
        # (without contact the solution is not valid beyond)
        if fold_at is None and (ys[free] >= gap).any():
            fold_at = strain
        beyond = float((ys[free] - gap).max() / gap) if free.any() else 0.0
        rows.append([strain, force, Jmin, beyond] + ([int(held.sum())] if contact else []))
        if verbose:
            print(f"strain {strain:.4f}  force {force:.5g}  min J {Jmin:.3f}  "
                  f"side above platen {beyond:+.4f} of the gap"
                  + (f"  side nodes on the platen {int(held.sum())}" if contact else ""),
                  flush=True)
        step = min(d_strain, 2.0 * step)
    if state is not None:
        state.update(model=m, u=u, gap=hy - h * strain, fields=fields)
    return {"elements": int(mesh.t.shape[1]), "element": "P2 triangles, quarter model",
            "columns": ["strain", "force", "Jmin", "side beyond platen / gap"]
            + (["side nodes on the platen"] if contact else []),
            "n": n, "last_converged_strain": strain, "fold_onto_platen_at": fold_at,
            "force_strain": rows}


FIELDS = ROOT / "examples/billet/fe_fields.npz"


def write_fields(n, out=FIELDS):
    """The displacement field of the sticking billet with contact (quarter model, P2 dofs of
    _model(n)) at gsph.billet.FIELD_STRAINS, up to the last converged strain, for the particle
    position comparison (gsph.billet.fe_position_error)."""
    from gsph.billet import FIELD_STRAINS
    st = {}
    solve(n, strain_end=max(FIELD_STRAINS), verbose=False, contact=True, state=st,
          record=FIELD_STRAINS)
    strains = sorted(st["fields"])
    np.savez_compressed(out, n=n, half=0.5 * L, strains=np.array(strains),
                        u=np.array([st["fields"][s_] for s_ in strains]))
    print(f"displacement fields at strains {', '.join(f'{s_:g}' for s_ in strains)}: wrote {out}")
    return strains


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=16, help="elements per quarter side (x2 triangles)")
    ap.add_argument("--critical", type=int, nargs="*", default=[4, 8, 16],
                    help="meshes for the bifurcation strain of the frictionless model")
    ap.add_argument("--out", default=str(ROOT / "examples/billet/fe_reference.json"))
    ap.add_argument("--fields-only", action="store_true",
                    help=f"only write the displacement fields ({FIELDS.name}, about 2 min)")
    a = ap.parse_args()
    write_fields(a.n)
    if a.fields_only:
        return 0
    res = solve(a.n)
    # the same billet with its side surface sticking where it folds onto the platen
    rc = solve(a.n, verbose=False, contact=True)
    res["contact"] = {k: rc[k] for k in ("columns", "last_converged_strain", "force_strain")}
    print(f"with contact: last converged strain {rc['last_converged_strain']:.4f}", flush=True)
    # walls that hold whole end rows whose faces are on the platen planes hold the billet
    # half a spacing inside its ends: that billet, per particle resolution, up to its fold
    res["inset_force_strain"] = {}
    for name, rows in RESOLUTIONS.items():
        r = solve(a.n, strain_end=0.2, verbose=False, inset=0.5 * L / rows)
        res["inset_force_strain"][name] = {"inset": 0.5 * L / rows,
                                           "fold_onto_platen_at": r["fold_onto_platen_at"],
                                           "force_strain": r["force_strain"]}
        print(f"held {0.5 * L / rows:.5f} inside the ends ({name}): side surface through the "
              f"platen plane from {r['fold_onto_platen_at']:.3f}", flush=True)
    res["frictionless_critical_strain"] = {}
    for n in a.critical:
        res["frictionless_critical_strain"][str(n)] = homogeneous_critical_strain(n)
        print(f"frictionless quarter model, n = {n}: tangent singular at strain "
              f"{res['frictionless_critical_strain'][str(n)]:.4f}", flush=True)
    Path(a.out).write_text(json.dumps(res, indent=1) + "\n")
    print(f"last converged strain {res['last_converged_strain']:.4f}; "
          f"side surface through the platen plane from {res['fold_onto_platen_at']:.3f}; "
          f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
