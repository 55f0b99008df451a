"""Particle arrangements and LAMMPS data files for the validation scenes."""
import numpy as np


def lattice_2d(nx, ny, dx, dy, perturb=0.0, seed=1):
    """Cell-centred nx*ny lattice of a dx*dy rectangle grid; `perturb` moves each particle by
    up to perturb*spacing (uniform), giving an unstructured arrangement."""
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    x = (i.ravel() + 0.5) * dx
    y = (j.ravel() + 0.5) * dy
    if perturb > 0:
        # boundary rows move only along the boundary, so the body keeps its straight faces
        rng = np.random.default_rng(seed)
        ii, jj = i.ravel(), j.ravel()
        px = rng.uniform(-1, 1, x.size) * ((ii > 0) & (ii < nx - 1))
        py = rng.uniform(-1, 1, y.size) * ((jj > 0) & (jj < ny - 1))
        x = x + perturb * dx * px
        y = y + perturb * dy * py
    return np.column_stack([x, y, np.zeros_like(x)])


def cylinder(radius, length, n_radius):
    """Particles filling a cylinder along z on a square grid in the cross-section, scaled so
    that every particle has the same volume and the cross-section area is exact."""
    dx = radius / n_radius
    m = int(np.ceil(radius / dx)) + 1
    g = (np.arange(-m, m) + 0.5) * dx
    gx, gy = np.meshgrid(g, g, indexing="ij")
    keep = gx ** 2 + gy ** 2 <= radius ** 2
    xy = np.column_stack([gx[keep], gy[keep]])
    # scale in-plane so that n * dxy^2 = pi R^2 (same area, same particle volume)
    scale = np.sqrt(np.pi * radius ** 2 / (xy.shape[0] * dx * dx))
    xy *= scale
    nz = int(round(length / dx))
    dz = length / nz
    z = (np.arange(nz) + 0.5) * dz
    pts = np.column_stack([np.repeat(xy[None, :, 0], nz, 0).ravel(),
                           np.repeat(xy[None, :, 1], nz, 0).ravel(),
                           np.repeat(z[:, None], xy.shape[0], 1).ravel()])
    return pts, dx * scale, dz


def with_mirror_image(pts, axis):
    """The particles followed by their mirror image in the plane x[axis] = 0, and the types
    1 (body) and 2 (image): the symmetric model of a frictionless rigid plane."""
    flip = np.ones(3)
    flip[axis] = -1.0
    return np.vstack([pts, pts * flip]), np.repeat([1, 2], pts.shape[0])


def _data_header(f, title, n, types, box, style):
    """LAMMPS data file header up to the Atoms section of the given atom style."""
    f.write(f"{title}\n\n{n} atoms\n{int(types.max())} atom types\n\n")
    for k, ax in enumerate("xyz"):
        f.write(f"{box[k][0]:.17g} {box[k][1]:.17g} {ax}lo {ax}hi\n")
    f.write(f"\nAtoms # {style}\n\n")


def write_gsph_data(path, pts, volume, mass, support, box, types=None, body=None, vel=None,
                    title="GSPH particles"):
    n = pts.shape[0]
    types = np.ones(n, int) if types is None else types
    body = np.ones(n, int) if body is None else body
    vol = np.broadcast_to(volume, (n,))
    m = np.broadcast_to(mass, (n,))
    h = np.broadcast_to(support, (n,))
    with open(path, "w") as f:
        _data_header(f, title, n, types, box, "gsph")
        for i in range(n):
            f.write(f"{i + 1} {types[i]} {body[i]} {vol[i]:.17g} {m[i]:.17g} {h[i]:.17g} "
                    f"{pts[i, 0]:.17g} {pts[i, 1]:.17g} {pts[i, 2]:.17g}\n")
        if vel is not None:
            f.write("\nVelocities\n\n")
            for i in range(n):
                f.write(f"{i + 1} {vel[i, 0]:.17g} {vel[i, 1]:.17g} {vel[i, 2]:.17g}\n")


def write_smd_data(path, pts, volume, mass, kradius, cradius, box, types=None):
    """MACHDYN atom_style smd: id type molecule volume mass kradius cradius x0 y0 z0 x y z."""
    n = pts.shape[0]
    types = np.ones(n, int) if types is None else types
    with open(path, "w") as f:
        _data_header(f, "MACHDYN particles", n, types, box, "smd")
        for i in range(n):
            p = pts[i]
            f.write(f"{i + 1} {types[i]} 1 {volume:.17g} {mass:.17g} {kradius:.17g} "
                    f"{cradius:.17g} {p[0]:.17g} {p[1]:.17g} {p[2]:.17g} "
                    f"{p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n")


def shot_commands(times, tnow):
    """Variable noshot = 0 exactly on the first step at or past each of `times`: fix tshot
    evaluates the test at the end of a step while fix tprev, defined after it, still holds the
    time of the previous step; the dump (output comes after all fixes) reads f_tshot."""
    hits = "||".join(f"(v_tnow>={t:.9g}&&f_tprev<{t:.9g})" for t in times)
    return f"""variable tnow equal {tnow}
variable shot equal {hits}
fix tshot all ave/time 1 1 1 v_shot
fix tprev all ave/time 1 1 1 v_tnow
variable noshot equal f_tshot<0.5"""
