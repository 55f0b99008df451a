/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH numerical core (no LAMMPS dependencies).
   Voronoi smoothing cells (voro++) and SCNI / nodal gradients.
------------------------------------------------------------------------- */

#include "gsph_smoothing.h"
#include "gsph_tensor.h"

// voro++'s headers are not warning-clean; keep the project's warning flags useful
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wshadow"
#endif
#include <voro++.hh>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include <algorithm>
#include <cmath>
#include <limits>

namespace GSPH {

namespace {
  // A candidate cut plane: squared distance of candidate j in the scaled frame of the cell
  // (generator at 0, box [-1,1]^3). Kept small, as the cuts are partitioned and sorted.
  struct Cut {
    double d2;
    int j;
    bool operator<(const Cut &o) const { return d2 < o.d2 || (d2 == o.d2 && j < o.j); }
  };

  // Distinct nodes closer than this (relative to bound) would give a degenerate bisector.
  static constexpr double COINCIDENT_TOL = 1e-9;
  // voro++ ids of the initial box walls z = -1 / z = +1 (dropped in 2D).
  static constexpr int WALL_ZMIN = -5, WALL_ZMAX = -6;
}    // namespace

struct SmoothingWork::VoroScratch {
  voro::voronoicell_neighbor vc;
  std::vector<Cut> cuts;
  std::vector<double> verts;
  std::vector<int> fverts, nbrs;
};

SmoothingWork::SmoothingWork() = default;
SmoothingWork::~SmoothingWork() = default;
SmoothingWork::SmoothingWork(SmoothingWork &&) noexcept = default;
SmoothingWork &SmoothingWork::operator=(SmoothingWork &&) noexcept = default;

/* ---------------------------------------------------------------------- */

int voronoi_cell(int dim, const double xi[3], int n, const double (*xj)[3], double bound,
                 VoronoiCell &cell, SmoothingWork &work, const double *G)
{
  cell.faces.clear();
  cell.volume = cell.rmax = 0.0;
  for (int k = 0; k < 3; ++k) cell.x0[k] = xi[k];
  if ((dim != 2 && dim != 3) || !(bound > 0.0) || !std::isfinite(bound)) return VORO_BAD_INPUT;
  if (!work.voro) work.voro.reset(new SmoothingWork::VoroScratch);
  SmoothingWork::VoroScratch &vs = *work.voro;

  // Work in units of `bound` about xi: voro++ uses an absolute tolerance (1e-11), which is
  // then relative to the cell size, independent of the user's length unit.
  const double ib = 1.0 / bound;
  // A plane at distance d/2 can only cut the box if d/2 < half-diagonal (xy only in 2D).
  const double rmax2_box = dim;

  // scaled offset of candidate j (the same arithmetic wherever it is needed)
  auto offset = [&](int j, double d[3]) {
    d[0] = (xj[j][0] - xi[0]) * ib;
    d[1] = (xj[j][1] - xi[1]) * ib;
    d[2] = dim == 3 ? (xj[j][2] - xi[2]) * ib : 0.0;
  };
  vs.cuts.clear();
  bool self_seen = false;
  double d2min = std::numeric_limits<double>::infinity();
  for (int j = 0; j < n; ++j) {
    double d[3];
    offset(j, d);
    Cut c;
    c.d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    c.j = j;
    if (c.d2 == 0.0) {
      if (self_seen) return VORO_COINCIDENT;
      self_seen = true;
      continue;
    }
    if (c.d2 < COINCIDENT_TOL * COINCIDENT_TOL) return VORO_COINCIDENT;
    if (c.d2 >= 4.0 * rmax2_box) continue;
    d2min = std::min(d2min, c.d2);
    vs.cuts.push_back(c);
  }

  // Start from the box (voro++ wall ids -1..-6) and cut by the bisectors. A bisector that
  // coincides with a box face (lattice with bound = dx/2) takes the face over, so such faces
  // are labelled with the neighbour, not the box.
  voro::voronoicell_neighbor &vc = vs.vc;
  vc.init(-1.0, 1.0, -1.0, 1.0, -1.0, 1.0);
  // optional parallelepiped {x : |G (x - xi)|_inf <= 1}: the deformed initial cell, a bound
  // that follows the material at free surfaces (walls ids -7..-12)
  if (G) {
    for (int k = 0; k < dim; ++k) {
      const double g[3] = {G[3 * k] * bound, G[3 * k + 1] * bound,
                           dim == 3 ? G[3 * k + 2] * bound : 0.0};
      if (!vc.nplane(g[0], g[1], g[2], 2.0, -7 - 2 * k)) return VORO_DEGENERATE;
      if (!vc.nplane(-g[0], -g[1], -g[2], 2.0, -8 - 2 * k)) return VORO_DEGENERATE;
    }
  }
  double rmax2 = G ? std::min(rmax2_box, 0.25 * vc.max_radius_squared() - (dim == 2 ? 1.0 : 0.0))
                   : rmax2_box;
  // Nearest first: the cell shrinks fastest, and the cuts stop at the first plane beyond the
  // current cell (d >= 2 rmax). Only the nearest few of the candidates are reached, so they
  // are sorted in stages instead of all at once: first the planes within a radius that holds
  // a compact cell's cutters (about 2.1 x the nearest distance; a lattice cell needs sqrt(3)),
  // then, if the cell still reaches further, the remaining ones that can cut it. The order
  // (d2, j) is total, so the planes are applied in exactly the sequence of a full sort.
  auto first = vs.cuts.begin();
  const auto last = vs.cuts.end();
  double T = std::min(4.0 * rmax2, 4.5 * d2min);
  for (bool more = true; more;) {
    const auto mid = std::partition(first, last, [T](const Cut &c) {
      return c.d2 < T;
    });
    std::sort(first, mid);
    for (; first != mid; ++first) {
      if (first->d2 >= 4.0 * rmax2) {
        more = false;
        break;
      }
      double d[3];
      offset(first->j, d);
      if (!vc.nplane(d[0], d[1], d[2], first->d2, first->j)) return VORO_DEGENERATE;
      // max_radius_squared() returns 4 |v|^2 (voro++ stores doubled vertex coordinates);
      // in 2D every vertex has z = +-1
      rmax2 = std::min(rmax2, 0.25 * vc.max_radius_squared() - (dim == 2 ? 1.0 : 0.0));
    }
    // all planes below T are in: the rest (all >= T) can only cut if 2 rmax > sqrt(T)
    if (more && (first == last || T >= 4.0 * rmax2)) more = false;
    T = 4.0 * rmax2;
  }

  vc.vertices(vs.verts);    // relative to the generator, scaled
  vc.face_vertices(vs.fverts);
  vc.neighbors(vs.nbrs);
  const double *v = vs.verts.data();

  double r2max = 0.0;
  const int nv = (int) vs.verts.size() / 3;
  for (int i = 0; i < nv; ++i) {
    const double *w = v + 3 * i;
    const double r2 = w[0] * w[0] + w[1] * w[1] + (dim == 3 ? w[2] * w[2] : 0.0);
    r2max = std::max(r2max, r2);
  }
  cell.rmax = std::sqrt(r2max) * bound;

  // 2D: a side face of the prism of height 2 (scaled) becomes an edge of unit thickness
  const double na_scale = dim == 3 ? bound * bound : 0.5 * bound;
  double vol = 0.0;
  const int nf = (int) vs.nbrs.size();
  cell.faces.reserve(nf);
  for (int f = 0, pos = 0; f < nf; ++f) {
    const int cnt = vs.fverts[pos];
    const int *idx = &vs.fverts[pos + 1];
    pos += cnt + 1;
    const int id = vs.nbrs[f];
    if (dim == 2 && (id == WALL_ZMIN || id == WALL_ZMAX)) continue;
    if (cnt < 3) continue;

    // Exact area vector and centroid of the planar polygon by a fan about its first vertex:
    // pass 1 sums the triangle area vectors, pass 2 weights the triangle centroids by their
    // signed areas along A (orientation independent, correct for non-convex fans too).
    const double *v0 = v + 3 * idx[0];
    double A[3] = {0.0, 0.0, 0.0};
    const int ntri = cnt - 2;
    auto tri_area = [&](int t, double e1[3], double e2[3], double a[3]) {
      const double *va = v + 3 * idx[t + 1], *vb = v + 3 * idx[t + 2];
      for (int k = 0; k < 3; ++k) {
        e1[k] = va[k] - v0[k];
        e2[k] = vb[k] - v0[k];
      }
      a[0] = 0.5 * (e1[1] * e2[2] - e1[2] * e2[1]);
      a[1] = 0.5 * (e1[2] * e2[0] - e1[0] * e2[2]);
      a[2] = 0.5 * (e1[0] * e2[1] - e1[1] * e2[0]);
    };
    double e1[3], e2[3], a[3];
    for (int t = 0; t < ntri; ++t) {
      tri_area(t, e1, e2, a);
      for (int k = 0; k < 3; ++k) A[k] += a[k];
    }
    if (!(A[0] * A[0] + A[1] * A[1] + A[2] * A[2] > 0.0)) continue;
    double S[3] = {0.0, 0.0, 0.0}, wsum = 0.0;
    for (int t = 0; t < ntri; ++t) {
      tri_area(t, e1, e2, a);
      const double wt = a[0] * A[0] + a[1] * A[1] + a[2] * A[2];
      wsum += wt;
      for (int k = 0; k < 3; ++k) S[k] += wt * (e1[k] + e2[k]);
    }
    double C[3];
    for (int k = 0; k < 3; ++k) C[k] = v0[k] + S[k] / (3.0 * wsum);
    if (dim == 2) C[2] = A[2] = 0.0;    // side faces: centroid at mid-height, normal in-plane
    // the generator (origin) is strictly inside, so the outward normal has c.na > 0
    const double sgn = (C[0] * A[0] + C[1] * A[1] + C[2] * A[2]) < 0.0 ? -1.0 : 1.0;

    CellFace face;
    for (int k = 0; k < 3; ++k) {
      face.c[k] = xi[k] + C[k] * bound;
      face.na[k] = sgn * A[k] * na_scale;
    }
    if (dim == 2) face.c[2] = xi[2];
    face.nb = id >= 0 ? id : -1;
    vol += (C[0] * face.na[0] + C[1] * face.na[1] + C[2] * face.na[2]) * bound;
    cell.faces.push_back(face);
  }
  // divergence theorem, consistent with the face data: V = (1/dim) sum_f (c_f - xi) . na_f
  cell.volume = vol / dim;
  if (!(cell.volume > 0.0)) return VORO_DEGENERATE;
  return VORO_OK;
}

int voronoi_cell(int dim, const double xi[3], int n, const double (*xj)[3], double bound,
                 VoronoiCell &cell)
{
  static thread_local SmoothingWork work;
  return voronoi_cell(dim, xi, n, xj, bound, cell, work, nullptr);
}

int voronoi_cell_deformed(int dim, const double xi[3], int n, const double (*xj)[3],
                          const double Finv[9], double half, VoronoiCell &cell, SmoothingWork &work,
                          bool *surface)
{
  // parallelepiped x = F y, |y|_inf <= h  <=>  |(1/h) F^-1 x|_inf <= 1; the box only has to
  // contain the loose parallelepiped (twice as large)
  double Gl[9], Gt[9];
  for (int k = 0; k < 9; ++k) {
    Gt[k] = Finv[k] / half;
    Gl[k] = 0.5 * Gt[k];
  }
  // |x_a| <= 2h * sum_b |F_ab|: compute F from F^-1 is not needed, bound by the vertices
  if (!(std::fabs(det3(Finv)) > 0.0)) return VORO_BAD_INPUT;
  double F[9];
  inv3(Finv, F);
  double box = 0.0;
  for (int a = 0; a < dim; ++a) {
    double r = 0.0;
    for (int b = 0; b < dim; ++b) r += std::fabs(F[3 * a + b]);
    box = std::max(box, r);
  }
  box *= 2.0 * half * 1.01;
  if (surface) *surface = false;
  int st = voronoi_cell(dim, xi, n, xj, box, cell, work, Gl);
  if (st != VORO_OK) return st;
  bool open = false;
  for (const CellFace &f : cell.faces) open |= f.nb < 0;
  if (!open) return VORO_OK;
  if (surface) *surface = true;
  return voronoi_cell(dim, xi, n, xj, box, cell, work, Gt);
}

int voronoi_cell_adaptive(int dim, const double xi[3], int n, const double (*xj)[3],
                          double bound_interior, double bound_surface, VoronoiCell &cell,
                          SmoothingWork &work, bool *surface)
{
  if (surface) *surface = false;
  const int st = voronoi_cell(dim, xi, n, xj, bound_interior, cell, work);
  if (st != VORO_OK) return st;
  bool open = false;
  for (const CellFace &f : cell.faces) open |= f.nb < 0;
  if (!open) return VORO_OK;
  if (surface) *surface = true;
  return voronoi_cell(dim, xi, n, xj, bound_surface, cell, work);
}

/* ---------------------------------------------------------------------- */

int scni_gradients(int dim, const VoronoiCell &cell, const MLSNodes &nodes, double hs,
                   double (*B)[3], SmoothingWork &work, double *bad_face_dist)
{
  const int n = nodes.n;
  for (int j = 0; j < n; ++j) B[j][0] = B[j][1] = B[j][2] = 0.0;
  work.rcond_worst = std::numeric_limits<double>::infinity();
  work.bad_face_dist = 0.0;
  if (bad_face_dist) *bad_face_dist = 0.0;
  if (!(cell.volume > 0.0) || cell.faces.empty()) return VORO_DEGENERATE;
  if ((int) work.N.size() < n) work.N.resize(n);
  if ((int) work.support.size() < n) work.support.resize(n);
  double *N = work.N.data();
  int *sup = work.support.data();
  // one screening copy of the cloud serves all faces
  MLSNodes cloud = nodes;
  if (!nodes.G && !nodes.xs) {
    if ((int) work.screen.size() < 4 * n) work.screen.resize(4 * n);
    mls_screen_copy(cloud, work.screen.data(), work.screen.data() + 3 * n);
  }

  int worst = MLS_OK;
  double bad = 0.0;
  for (const CellFace &f : cell.faces) {
    double rc = 0.0;
    int nsup = 0;
    const int st =
        mls_shape_support(dim, f.c, cloud, hs, N, nullptr, sup, &nsup, &rc, work.rcond_min);
    work.rcond_worst = std::min(work.rcond_worst, rc);
    if (st != MLS_OK) {
      worst = std::max(worst, st);
      double r2 = 0.0;
      for (int k = 0; k < dim; ++k) r2 += (f.c[k] - cell.x0[k]) * (f.c[k] - cell.x0[k]);
      bad = std::max(bad, std::sqrt(r2));
      continue;
    }
    if (worst != MLS_OK) continue;
    for (int i = 0; i < nsup; ++i) {
      const int j = sup[i];
      const double Nj = N[j];
      B[j][0] += Nj * f.na[0];
      B[j][1] += Nj * f.na[1];
      B[j][2] += Nj * f.na[2];
    }
  }
  if (worst != MLS_OK) {
    for (int j = 0; j < n; ++j) B[j][0] = B[j][1] = B[j][2] = 0.0;
    work.bad_face_dist = bad;
    if (bad_face_dist) *bad_face_dist = bad;
    return worst;
  }
  const double iv = 1.0 / cell.volume;
  for (int j = 0; j < n; ++j) {
    B[j][0] *= iv;
    B[j][1] *= iv;
    B[j][2] *= iv;
  }
  return MLS_OK;
}

int nodal_gradients(int dim, const double xi[3], const MLSNodes &nodes, double hs, double (*B)[3],
                    SmoothingWork &work)
{
  if ((int) work.N.size() < nodes.n) work.N.resize(nodes.n);
  double rc = 0.0;
  const int st = mls_shape(dim, xi, nodes, hs, work.N.data(), B, &rc, work.rcond_min);
  work.rcond_worst = rc;
  return st;
}

}    // namespace GSPH
