/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH numerical core (no LAMMPS dependencies).
   Voronoi smoothing cells (voro++) and SCNI / nodal gradients.
------------------------------------------------------------------------- */

#include "gsph_smoothing.h"

#include "gsph_build.h"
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

// GCC 12 sees JacobiSVD<Matrix2d>'s singular values as maybe uninitialized (a false positive
// inside Eigen)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <Eigen/Dense>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace GSPH {

namespace {
  // A candidate cut plane is sorted as one integer: the bits of its squared distance (a
  // positive double, so they order like the value) with the lowest mantissa bits replaced by
  // the candidate index. Ties within ~1e-13 relative go by index; one-word keys sort faster
  // than (d2, j) pairs. jmask = 2^jbits - 1 selects the index bits (a mask, not two shifts by a
  // variable count: those are several uops each on x86).
  using CutKey = std::uint64_t;
  inline CutKey cut_key(double d2, int j, CutKey jmask)
  {
    std::uint64_t b;
    std::memcpy(&b, &d2, sizeof b);
    return (b & ~jmask) | static_cast<std::uint64_t>(j);
  }
  // the key's distance, at most the exact one (used to stop the cuts: safe)
  inline double key_d2(CutKey k, CutKey jmask)
  {
    const std::uint64_t b = k & ~jmask;
    double d2;
    std::memcpy(&d2, &b, sizeof d2);
    return d2;
  }

  // Distinct nodes closer than this (relative to bound) would give a degenerate bisector.
  static constexpr double COINCIDENT_TOL = 1e-9;
  // voro++ ids of the initial box walls z = -1 / z = +1 (dropped in 2D).
  static constexpr int WALL_ZMIN = -5, WALL_ZMAX = -6;
  static constexpr int CLIP_ID = -100;    // voro++ id of clip plane k: CLIP_ID - k
}    // namespace

struct SmoothingWork::VoroScratch {
  voro::voronoicell_neighbor vc;
  std::vector<double> d2;           // squared distances of the candidates (scaled)
  std::vector<CutKey> near, far;    // cut planes of the first and the second stage
  std::vector<int> fidx;            // vertex indices of one face
  std::vector<double> tri;          // area vector and e1 + e2 per fan triangle of one face
};

SmoothingWork::SmoothingWork() = default;
SmoothingWork::~SmoothingWork() = default;
SmoothingWork::SmoothingWork(SmoothingWork &&) noexcept = default;
SmoothingWork &SmoothingWork::operator=(SmoothingWork &&) noexcept = default;

namespace {

  // squared cell radius in the scaled frame from voro++'s 4 |v|^2 (it stores doubled vertex
  // coordinates); in 2D every vertex has z = +-1
  inline double radius2_of(int dim, double s4)    // s4 = voro++'s 4 |v|^2
  {
    return 0.25 * s4 - (dim == 2 ? 1.0 : 0.0);
  }
  inline double cell_radius2(int dim, voro::voronoicell_neighbor &vc)
  {
    return radius2_of(dim, vc.max_radius_squared());
  }

  // whether the cuts go on at squared key distance kd: some vertex has kd < 4 r2 with r2 its
  // radius2_of (monotone in |v|^2, so this is kd < 4 cell_radius2 without the maximum)
  inline bool cut_continues(int dim, const voro::voronoicell_neighbor &vc, double kd)
  {
    const double *w = vc.pts;
    for (int i = 0; i < vc.p; ++i, w += 3)
      if (kd < 4.0 * radius2_of(dim, w[0] * w[0] + w[1] * w[1] + w[2] * w[2])) return true;
    return false;
  }

  // Height of the highest vertex of the cell above the plane x . d = d2 / 2 (times |d|), and
  // which vertex it is.
  inline double highest_vertex(const voro::voronoicell_neighbor &vc, const double d[3], double d2,
                               int &top)
  {
    double hmax = -std::numeric_limits<double>::infinity();
    top = 0;
    for (int i = 0; i < vc.p; ++i) {
      const double *w = vc.pts + 3 * i;    // doubled coordinates
      const double h = 0.5 * (w[0] * d[0] + w[1] * d[1] + w[2] * d[2] - d2);
      if (h > hmax) hmax = h, top = i;
    }
    return hmax;
  }

  // voro++'s nplane, made sure. nplane finds what the plane x . d = d2 / 2 cuts off by walking
  // up from a vertex; among the near-coincident vertices of a distorted lattice that walk can
  // stop short and report no cut (seen: half a cell left beyond a bounding plane, slivers of up
  // to 1e-3 beyond bisectors). A missed cut leaves the vertex count as it was, so only such
  // planes are checked: if a vertex is still above, the search is started there and the plane
  // cut again. False if voro++ fails or the plane still does not cut. eps: how far (times |d|)
  // a vertex may stay above the plane.
  bool cut_plane(voro::voronoicell_neighbor &vc, const double d[3], double d2, int id, double eps)
  {
    const int p0 = vc.p;
    int top;
    // a plane clearly beyond every vertex cuts nothing: no walk through voro++'s tables (on a
    // lattice, most of the near planes only touch the cell's edges and corners)
    if (highest_vertex(vc, d, d2, top) < -eps) return true;
    if (!vc.nplane(d[0], d[1], d[2], d2, id)) return false;
    if (vc.p != p0) return true;
    if (highest_vertex(vc, d, d2, top) <= eps) return true;
    vc.up = top;
    if (!vc.nplane(d[0], d[1], d[2], d2, id)) return false;
    return highest_vertex(vc, d, d2, top) <= eps;
  }

  // a bisector, d = the neighbour's offset and d2 = |d|^2, or a plane of that form: 1e-9 of
  // the scaled frame (times |d|)
  bool cut_plane(voro::voronoicell_neighbor &vc, const double d[3], double d2, int id)
  {
    return cut_plane(vc, d, d2, id, 1.0e-9 * std::sqrt(d2));
  }

  int cut_parallelepiped(int dim, const double *G, double bound, voro::voronoicell_neighbor &vc);
  bool wall_point(int dim, const voro::voronoicell_neighbor &vc, double q[3]);

  // A = sc x the inverse of Finv (2D: of its xy block, z kept), the map of voro++'s cube onto
  // the parallelepiped |Finv x|_inf <= sc (scaled frame); a column sign flip keeps det A > 0
  // (voro++'s orientation; it maps the cube onto the same set). False if Finv is singular.
  bool cube_map(int dim, const double Finv[9], double sc, double A[9])
  {
    const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    std::copy(I, I + 9, A);
    if (dim == 3) {
      double F[9];
      inv3(Finv, F);
      for (int k = 0; k < 9; ++k) A[k] = sc * F[k];
    } else {
      const double d2 = Finv[0] * Finv[4] - Finv[1] * Finv[3];
      if (!(std::fabs(d2) > 0.0)) return false;
      A[0] = sc * Finv[4] / d2;
      A[1] = -sc * Finv[1] / d2;
      A[3] = -sc * Finv[3] / d2;
      A[4] = sc * Finv[0] / d2;
    }
    if (det3(A) < 0.0)
      for (int a = 0; a < 3; ++a) A[3 * a] = -A[3 * a];
    return std::isfinite(det3(A));
  }

  // voro++'s cube [-1, 1]^3 with its vertices mapped by A (row-major), ids and edges kept
  void init_mapped_cube(voro::voronoicell_neighbor &vc, const double A[9])
  {
    vc.init(-1.0, 1.0, -1.0, 1.0, -1.0, 1.0);
    for (int i = 0; i < vc.p; ++i) {
      double *w = vc.pts + 3 * i;
      const double u[3] = {w[0], w[1], w[2]};
      for (int a = 0; a < 3; ++a)
        w[a] = A[3 * a] * u[0] + A[3 * a + 1] * u[1] + A[3 * a + 2] * u[2];
    }
  }

  inline double dot3(const double *a, const double *b)
  {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  }

  // The cell that the 2 dim nearest bisectors cut from the loose parallelepiped, set up
  // directly: where they pair up as opposite planes (a lattice-like interior cell), they bound a
  // hexahedron (2D: a prism between the z walls) with the cube's edge tables; it is voro++'s cube
  // with its 8 vertices moved to the planes' triple intersections, if each vertex lies clearly
  // inside the three planes not through it (so the hexahedron is their intersection) and inside
  // the loose cell (AlInv: the inverse of its cube map; so the loose faces are all cut away).
  // That spares the 2 dim cuts of a cube, the costliest of an interior cell's (3D lattice: 6 of
  // its 8 cuts that change the cell). dn, rhs, ids: the planes dn . x <= rhs and their ids,
  // nearest first. False (vc untouched) otherwise.
  bool init_hexahedron(int dim, voro::voronoicell_neighbor &vc, const double (*dn)[3],
                       const double *rhs, const int *ids, const double AlInv[9])
  {
    // planes per axis a and side s (0: the cube's min face, 1: max); 2D: z walls at -+1
    double N[3][2][3] = {}, c[3][2] = {};    // every slot is set below (2d: a = 2 apart)
    int id[3][2];
    bool used[6] = {false, false, false, false, false, false};
    constexpr double OPPOSITE = -0.8;    // cosine of a pair's normals (lattice: -1)
    for (int a = 0; a < dim; ++a) {
      int k = 0;
      while (used[k]) ++k;
      used[k] = true;
      int best = -1;
      double cmin = OPPOSITE;
      const double nk = std::sqrt(dot3(dn[k], dn[k]));
      for (int l = 0; l < 2 * dim; ++l) {
        if (used[l]) continue;
        const double cs = dot3(dn[k], dn[l]) / (nk * std::sqrt(dot3(dn[l], dn[l])));
        if (cs < cmin) cmin = cs, best = l;
      }
      if (best < 0) return false;
      used[best] = true;
      const int pl[2] = {best, k};
      for (int sd = 0; sd < 2; ++sd) {
        for (int b = 0; b < 3; ++b) N[a][sd][b] = dn[pl[sd]][b];
        c[a][sd] = rhs[pl[sd]];
        id[a][sd] = ids[pl[sd]];
      }
    }
    if (dim == 2)
      for (int sd = 0; sd < 2; ++sd) {
        N[2][sd][0] = N[2][sd][1] = 0.0;
        N[2][sd][2] = sd ? 1.0 : -1.0;
        c[2][sd] = 1.0;
        id[2][sd] = sd ? WALL_ZMAX : WALL_ZMIN;
      }
    // voro++'s orientation: the max faces' normals right-handed, as the cube's
    double P[9];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) P[3 * a + b] = N[a][1][b];
    if (det3(P) < 0.0) {
      for (int b = 0; b < 3; ++b) std::swap(N[0][0][b], N[0][1][b]);
      std::swap(c[0][0], c[0][1]);
      std::swap(id[0][0], id[0][1]);
    }
    constexpr double TOL = 1.0e-6;    // (scaled frame) well above voro++'s 1e-11
    double V[8][3];
    for (int v = 0; v < 8; ++v) {
      double M[9], Mi[9], r[3];
      for (int a = 0; a < 3; ++a) {
        const int sd = (v >> a) & 1;
        for (int b = 0; b < 3; ++b) M[3 * a + b] = N[a][sd][b];
        r[a] = c[a][sd];
      }
      const double det = det3(M);
      if (!(std::fabs(det) >
            1.0e-3 * std::sqrt(dot3(M, M) * dot3(M + 3, M + 3) * dot3(M + 6, M + 6))))
        return false;
      inv3(M, Mi);
      for (int a = 0; a < 3; ++a) V[v][a] = dot3(Mi + 3 * a, r);
      for (int a = 0; a < 3; ++a) {
        const double *n = N[a][1 - ((v >> a) & 1)];
        if (!(dot3(n, V[v]) - c[a][1 - ((v >> a) & 1)] < -TOL * std::sqrt(dot3(n, n))))
          return false;
      }
      for (int a = 0; a < dim; ++a)
        if (!(std::fabs(dot3(AlInv + 3 * a, V[v])) < 1.0 - TOL)) return false;
    }
    vc.init(-1.0, 1.0, -1.0, 1.0, -1.0, 1.0);
    for (int i = 0; i < vc.p; ++i) {
      double *w = vc.pts + 3 * i;    // doubled coordinates: -+2
      const int v = (w[0] > 0.0) | ((w[1] > 0.0) << 1) | ((w[2] > 0.0) << 2);
      for (int a = 0; a < 3; ++a) w[a] = 2.0 * V[v][a];
      // voro++'s wall ids -1..-6: x min, x max, y min, ..., the face's axis and side
      for (int k = 0; k < vc.nu[i]; ++k) {
        const int f = -1 - vc.ne[i][k];
        vc.ne[i][k] = id[f / 2][f % 2];
      }
    }
    return true;
  }

  // Cuts the cell in vs.vc (scaled frame: generator at 0, lengths in units of 1/ib) by the
  // bisectors with the candidates, nearest first, until no plane can reach the cell.
  // rmax2 = squared radius of the initial cell (scaled). Optionally the initial cell is the
  // loose parallelepiped, the cube mapped by Al, inside which lies the tight one, |Gt x|_inf <= 1
  // (unscaled) or the cube mapped by At: a cell found to be a surface cell (it keeps a face of
  // the loose one) is then built within the tight one from there on; *tight_done = 1 if that
  // was known before any cut, 2 if later.
  int cut_bisectors(int dim, const double xi[3], int n, const double (*xj)[3], double ib,
                    double rmax2, SmoothingWork::VoroScratch &vs, const double *Gt = nullptr,
                    int *tight_done = nullptr, const double *Al = nullptr,
                    const double *At = nullptr, long *hex_count = nullptr)
  {
    // scaled offset of candidate j (the same arithmetic wherever it is needed)
    auto offset = [&](int j, double d[3]) {
      d[0] = (xj[j][0] - xi[0]) * ib;
      d[1] = (xj[j][1] - xi[1]) * ib;
      d[2] = dim == 3 ? (xj[j][2] - xi[2]) * ib : 0.0;
    };
    // Squared distances first (a plain loop), then the checks: at most one candidate at zero
    // distance (i itself), none (nearly) coinciding with it.
    if ((int) vs.d2.size() < n) {
      vs.d2.resize(n);
      vs.near.resize(n);
      vs.far.resize(n);
    }
    double *d2 = vs.d2.data();
    int nzero = 0;
    double d2min = std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      double d[3];
      offset(j, d);
      const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      d2[j] = r2;
      nzero += static_cast<int>(r2 == 0.0);
      d2min = std::min(d2min, r2 == 0.0 ? std::numeric_limits<double>::infinity() : r2);
    }
    if (nzero > 1 || d2min < COINCIDENT_TOL * COINCIDENT_TOL) return VORO_COINCIDENT;

    // Nearest first: the cell shrinks fastest, and the cuts stop at the first plane beyond the
    // current cell (d >= 2 rmax). Only the nearest few of the candidates are reached, so they
    // are sorted in two stages instead of all at once: first the planes within a radius that
    // holds a compact cell's cutters (about 2.1 x the nearest distance; a lattice cell needs
    // sqrt(3)), then, if the cell still reaches further, the remaining ones that can cut it.
    // Both lists are filled without branches (which candidates fall in is random).
    int jbits = 1;
    while ((1 << jbits) < n) ++jbits;
    const CutKey jmask = (CutKey(1) << jbits) - 1;
    // a plane at distance d/2 can only cut the initial cell if d/2 < its radius
    const double d2cut = 4.0 * rmax2;
    const double T = std::min(d2cut, 4.5 * d2min);
    CutKey *nearp = vs.near.data(), *farp = vs.far.data();
    int nn = 0, nf = 0;
    for (int j = 0; j < n; ++j) {
      const CutKey k = cut_key(d2[j], j, jmask);
      const bool pos = d2[j] > 0.0, in = d2[j] < T;
      nearp[nn] = k;
      farp[nf] = k;
      nn += static_cast<int>(pos & in);
      nf += static_cast<int>(!in & (d2[j] < d2cut));
    }

    voro::voronoicell_neighbor &vc = vs.vc;
    // Applies the sorted keys until one is beyond the cell; false if that happened. The cuts
    // stop at the first key kd >= 4 r2, r2 = the least cell radius so far; cuts only shrink
    // the cell, so that is the current cell's radius. Instead of its full maximum after every
    // plane, rmax2 (>= it) stops the cuts where it can, and otherwise a scan of the vertices
    // that ends at the first one beyond kd (cut_continues) decides: the same stop.
    auto apply = [&](CutKey *k0, int t0, int nk, int &st) {
      bool fresh = true;    // rmax2 is the current cell's (no plane applied yet)
      for (int t = t0; t < nk; ++t) {
        const double kd = key_d2(k0[t], jmask);
        if (kd >= 4.0 * rmax2) return false;
        if (!fresh && !cut_continues(dim, vc, kd)) return false;
        const int j = static_cast<int>(k0[t] & jmask);
        double d[3];
        offset(j, d);
        if (!cut_plane(vc, d, d2[j], j)) {
          st = VORO_DEGENERATE;
          return false;
        }
        fresh = false;
      }
      if (!fresh) rmax2 = std::min(rmax2, cell_radius2(dim, vc));
      return true;
    };
    // whether point q is nearer to the generator than to every candidate (by a margin), the
    // nearest candidates first (those most likely to be nearer to it)
    auto free_point = [&](const double q[3], int t0) {
      auto in = [&](CutKey k) {
        const int j = static_cast<int>(k & jmask);
        double d[3];
        offset(j, d);
        return 2.0 * (q[0] * d[0] + q[1] * d[1] + q[2] * d[2]) < (1.0 - 1.0e-9) * d2[j];
      };
      for (int t = t0; t < nn; ++t)
        if (!in(nearp[t])) return false;
      for (int t = 0; t < nf; ++t)
        if (!in(farp[t])) return false;
      return true;
    };
    // A surface cell found early: if a point q inside a wall face of the cell is nearer to the
    // generator than to every candidate still to come (by a margin), the finished cell keeps a
    // piece of that face around q, so it is a surface cell, and its result, the Voronoi cell
    // within the tight bound, is the same set whether that bound is cut last or now. Cut now,
    // the remaining planes see the small cell (the loose bound's far side has no neighbours to
    // close it, so it reaches far and is cut by many). Only the order of the cuts changes
    // (round-off).
    auto try_tight = [&](int t0, int &st) {
      double q[3];
      // (no wall face: wall_point finds none)
      if (!Gt || *tight_done || !wall_point(dim, vc, q)) return true;
      if (!free_point(q, t0)) return true;
      if (cut_parallelepiped(dim, Gt, 1.0 / ib, vc) != VORO_OK) {
        st = VORO_DEGENERATE;
        return false;
      }
      *tight_done = 2;
      rmax2 = std::min(rmax2, cell_radius2(dim, vc));
      return true;
    };
    int st = VORO_OK;
    std::sort(nearp, nearp + nn);
    // A surface cell known before any cut: if the centre of a face of the loose bound (Al, the
    // cube's map, so +-its columns) is free, the finished loose cell keeps a piece of that face,
    // and the result is the Voronoi cell within the tight bound: built from the tight
    // parallelepiped itself (At), with no cut of the loose one or by the tight planes (16^3
    // block: 14 cuts per surface cell instead of 43 bisectors + 6 tight planes; interior 22).
    if (Al && At)
      for (int k = 0; k < dim && !*tight_done; ++k)
        for (double sg : {1.0, -1.0}) {
          const double q[3] = {sg * Al[k], sg * Al[3 + k], sg * Al[6 + k]};
          if (!free_point(q, 0)) continue;
          init_mapped_cube(vc, At);
          rmax2 = cell_radius2(dim, vc);
          *tight_done = 1;
          break;
        }
    // the first check after the 2 dim nearest planes (a face-surface lattice cell has its one
    // wall face left then), the second after all near ones
    const int m0 = std::min(nn, 2 * dim);
    bool hex = false;
    if (Al && tight_done && !*tight_done && m0 == 2 * dim) {
      double dn[6][3], rhs[6], AlInv[9];
      int ids[6];
      for (int t = 0; t < m0; ++t) {
        ids[t] = static_cast<int>(nearp[t] & jmask);
        offset(ids[t], dn[t]);
        rhs[t] = 0.5 * d2[ids[t]];
      }
      inv3(Al, AlInv);
      hex = init_hexahedron(dim, vc, dn, rhs, ids, AlInv);
      if (hex) {
        rmax2 = std::min(rmax2, cell_radius2(dim, vc));
        if (hex_count) ++*hex_count;
      }
    }
    if (!hex && !apply(nearp, 0, m0, st)) return st;
    if (!try_tight(m0, st)) return st;
    if (!apply(nearp, m0, nn, st) || nf == 0) return st;
    if (m0 < nn && !try_tight(nn, st)) return st;
    // all planes below T are in: the rest (all >= T) can only cut if 2 rmax > sqrt(T)
    const double T2 = 4.0 * rmax2;
    if (T >= T2) return VORO_OK;
    int m = 0;
    for (int t = 0; t < nf; ++t) {
      nearp[m] = farp[t];
      m += static_cast<int>(key_d2(farp[t], jmask) < T2);
    }
    std::sort(nearp, nearp + m);
    apply(nearp, 0, m, st);
    return st;
  }

  // Cuts by the parallelepiped {x : |G x|_inf <= 1} (G row-major, scaled frame), wall ids
  // -7..-12.
  int cut_parallelepiped(int dim, const double *G, double bound, voro::voronoicell_neighbor &vc)
  {
    double g[3][3], h[3][3];    // the planes g_k . x = 1 and h_k = -g_k
    for (int k = 0; k < dim; ++k)
      for (int c = 0; c < 3; ++c) {
        g[k][c] = (c < 2 || dim == 3) ? G[3 * k + c] * bound : 0.0;
        h[k][c] = -g[k][c];
      }
    for (int k = 0; k < dim; ++k)
      if (!cut_plane(vc, g[k], 2.0, -7 - 2 * k) || !cut_plane(vc, h[k], 2.0, -8 - 2 * k))
        return VORO_DEGENERATE;
    // the last word on the bounding cuts: every vertex inside all of them (to 1e-9), also
    // where voro++ reported a cut (cut_plane only checks the planes reported as no cut)
    int top;
    for (int k = 0; k < dim; ++k)
      if (highest_vertex(vc, g[k], 2.0, top) > 1.0e-9 ||
          highest_vertex(vc, h[k], 2.0, top) > 1.0e-9)
        return VORO_DEGENERATE;
    return VORO_OK;
  }

  // whether a face of the cell still belongs to its initial bound (a wall, id < 0; in 2D the
  // z walls of the prism do not count): ne[i][j] is the face clockwise from edge j of vertex i,
  // so every face shows up there
  bool has_wall_face(int dim, const voro::voronoicell_neighbor &vc)
  {
    for (int i = 0; i < vc.p; ++i)
      for (int j = 0; j < vc.nu[i]; ++j) {
        const int id = vc.ne[i][j];
        if (id < 0 && (dim == 3 || (id != WALL_ZMIN && id != WALL_ZMAX))) return true;
      }
    return false;
  }

  // A point inside a wall face (a face of the initial bound; not the z walls in 2D): the mean of
  // the vertices of the first one found, walked as in cell_geometry. False if there is none.
  bool wall_point(int dim, const voro::voronoicell_neighbor &vc, double q[3])
  {
    int **ed = vc.ed;
    const int *nu = vc.nu;
    auto cycle_up = [nu](int a, int v) {
      return a == nu[v] - 1 ? 0 : a + 1;
    };
    for (int i = 0; i < vc.p; ++i)
      for (int j = 0; j < nu[i]; ++j) {
        const int id = vc.ne[i][j];
        if (id >= 0 || (dim == 2 && (id == WALL_ZMIN || id == WALL_ZMAX))) continue;
        double sum[3] = {0.0, 0.0, 0.0};
        int cnt = 0, k = i, l = j;
        do {
          for (int c = 0; c < 3; ++c) sum[c] += vc.pts[3 * k + c];
          const int m = ed[k][l];
          l = cycle_up(ed[k][nu[k] + l], m);
          k = m;
        } while (k != i && ++cnt < vc.p);
        if (k != i || cnt < 2) return false;
        for (int c = 0; c < 3; ++c) q[c] = 0.5 * sum[c] / (cnt + 1);    // pts are doubled
        if (dim == 2) q[2] = 0.0;
        return true;
      }
    return false;
  }

  // Face centroids, area vectors, volume and radius of the cut cell in vs.vc, read from voro++'s
  // edge tables directly (the same face walk and order as face_vertices()/neighbors(), without
  // copying vertices, face lists and ids into vectors first). pts holds doubled coordinates;
  // the factors 1/2 and 1/4 are exact, so this is the arithmetic of halved coordinates.
  int cell_geometry(int dim, const double xi[3], double bound, SmoothingWork &work,
                    VoronoiCell &cell)
  {
    SmoothingWork::VoroScratch &vs = *work.voro;
    voro::voronoicell_neighbor &vc = vs.vc;
    // clip planes (scaled frame: n . y <= s, s >= 0 so the generator stays in its cell; a
    // generator on the plane gets the half of its cell on the body's side)
    const int nclip = static_cast<int>(work.clip.size() / 4);
    for (int k = 0; k < nclip; ++k) {
      const double *pl = &work.clip[4 * k];
      const double sk =
          std::max(0.0, (pl[3] - (pl[0] * xi[0] + pl[1] * xi[1] + pl[2] * xi[2])) / bound);
      // (a unit normal: the same 1e-9 of the frame, also for a plane through the generator)
      if (!cut_plane(vc, pl, 2.0 * sk, CLIP_ID - k, 1.0e-9)) return VORO_DEGENERATE;
    }
    const double *v = vc.pts;
    double r2max = 0.0;
    for (int i = 0; i < vc.p; ++i) {
      const double *w = v + 3 * i;
      const double r2 = w[0] * w[0] + w[1] * w[1] + (dim == 3 ? w[2] * w[2] : 0.0);
      r2max = std::max(r2max, r2);
    }
    cell.rmax = std::sqrt(0.25 * r2max) * bound;

    // 2D: a side face of the prism of height 2 (scaled) becomes an edge of unit thickness
    const double na_scale = dim == 3 ? bound * bound : 0.5 * bound;
    double vol = 0.0;
    // a face visits each vertex at most once: p slots, written without push_back's checks
    if ((int) vs.fidx.size() < vc.p) vs.fidx.resize(vc.p);
    int *idx = vs.fidx.data();
    std::vector<double> &tri = vs.tri;
    int **ed = vc.ed;
    const int *nu = vc.nu;
    auto cycle_up = [nu](int a, int q) {
      return a == nu[q] - 1 ? 0 : a + 1;
    };
    for (int i = 1; i < vc.p; ++i)
      for (int j = 0; j < nu[i]; ++j) {
        int k = ed[i][j];
        if (k < 0) continue;
        // walk the face: edges are marked visited by -1-k and restored below
        const int id = vc.ne[i][j];
        int cnt = 0;
        idx[cnt++] = i;
        ed[i][j] = -1 - k;
        int l = cycle_up(ed[i][nu[i] + j], k);
        do {
          idx[cnt++] = k;
          const int m = ed[k][l];
          ed[k][l] = -1 - m;
          l = cycle_up(ed[k][nu[k] + l], m);
          k = m;
        } while (k != i);
        if (dim == 2 && (id == WALL_ZMIN || id == WALL_ZMAX)) continue;
        if (cnt < 3) continue;

        // Exact area vector and centroid of the planar polygon by a fan about its first
        // vertex: pass 1 sums the triangle area vectors, pass 2 weights the triangle centroids
        // by their signed areas along A (orientation independent, correct for non-convex fans).
        const double *v0 = v + 3 * idx[0];
        double A[3] = {0.0, 0.0, 0.0};
        const int ntri = cnt - 2;
        auto tri_area = [&](int t, double e1[3], double e2[3], double a[3]) {
          const double *va = v + 3 * idx[t + 1], *vb = v + 3 * idx[t + 2];
          for (int c = 0; c < 3; ++c) {
            e1[c] = 0.5 * (va[c] - v0[c]);
            e2[c] = 0.5 * (vb[c] - v0[c]);
          }
          a[0] = 0.5 * (e1[1] * e2[2] - e1[2] * e2[1]);
          a[1] = 0.5 * (e1[2] * e2[0] - e1[0] * e2[2]);
          a[2] = 0.5 * (e1[0] * e2[1] - e1[1] * e2[0]);
        };
        // pass 1 keeps each triangle's area vector and e1 + e2 for pass 2 (same values)
        if ((int) tri.size() < 6 * ntri) tri.resize(6 * ntri);
        double *tp = tri.data();
        double e1[3], e2[3];
        for (int t = 0; t < ntri; ++t) {
          double *a = tp + 6 * t;
          tri_area(t, e1, e2, a);
          for (int c = 0; c < 3; ++c) {
            A[c] += a[c];
            a[3 + c] = e1[c] + e2[c];
          }
        }
        if (!(A[0] * A[0] + A[1] * A[1] + A[2] * A[2] > 0.0)) continue;
        double S[3] = {0.0, 0.0, 0.0}, wsum = 0.0;
        for (int t = 0; t < ntri; ++t) {
          const double *a = tp + 6 * t;
          const double wt = a[0] * A[0] + a[1] * A[1] + a[2] * A[2];
          wsum += wt;
          for (int c = 0; c < 3; ++c) S[c] += wt * a[3 + c];
        }
        double C[3];
        for (int c = 0; c < 3; ++c) C[c] = 0.5 * v0[c] + S[c] / (3.0 * wsum);
        if (dim == 2) C[2] = A[2] = 0.0;    // side faces: centroid at mid-height, normal in-plane
        // the generator (origin) is strictly inside, so the outward normal has c.na > 0; a clip
        // plane may pass through it, and its own normal is the outward one
        const bool clipf = id <= CLIP_ID && id > CLIP_ID - nclip;
        const double *cn = clipf ? &work.clip[4 * (CLIP_ID - id)] : C;
        const double sgn = (cn[0] * A[0] + cn[1] * A[1] + cn[2] * A[2]) < 0.0 ? -1.0 : 1.0;

        CellFace face;
        for (int c = 0; c < 3; ++c) {
          face.c[c] = xi[c] + C[c] * bound;
          face.na[c] = sgn * A[c] * na_scale;
        }
        if (dim == 2) face.c[2] = xi[2];
        face.nb = id >= 0 ? id : (clipf ? -2 : -1);
        vol += (C[0] * face.na[0] + C[1] * face.na[1] + C[2] * face.na[2]) * bound;
        cell.faces.push_back(face);
      }
    for (int i = 0; i < vc.p; ++i)
      for (int j = 0; j < nu[i]; ++j) ed[i][j] = -1 - ed[i][j];
    // divergence theorem, consistent with the face data: V = (1/dim) sum_f (c_f - xi) . na_f
    cell.volume = vol / dim;
    if (!(cell.volume > 0.0)) return VORO_DEGENERATE;
    return VORO_OK;
  }

  // resets cell and checks the common arguments
  int start_cell(int dim, const double xi[3], double bound, VoronoiCell &cell, SmoothingWork &work)
  {
    cell.faces.clear();
    cell.volume = cell.rmax = 0.0;
    for (int k = 0; k < 3; ++k) cell.x0[k] = xi[k];
    if ((dim != 2 && dim != 3) || !(bound > 0.0) || !std::isfinite(bound)) return VORO_BAD_INPUT;
    if (!work.voro) work.voro.reset(new SmoothingWork::VoroScratch);
    return VORO_OK;
  }

}    // namespace

/* ---------------------------------------------------------------------- */

int voronoi_cell(int dim, const double xi[3], int n, const double (*xj)[3], double bound,
                 VoronoiCell &cell, SmoothingWork &work, const double *G)
{
  int st = start_cell(dim, xi, bound, cell, work);
  if (st != VORO_OK) return st;
  SmoothingWork::VoroScratch &vs = *work.voro;

  // Work in units of `bound` about xi: voro++ uses an absolute tolerance (1e-11), which is
  // then relative to the cell size, independent of the user's length unit.
  // Start from the box (voro++ wall ids -1..-6) and cut by the bisectors. A bisector that
  // coincides with a box face (lattice with bound = dx/2) takes the face over, so such faces
  // are labelled with the neighbour, not the box.
  voro::voronoicell_neighbor &vc = vs.vc;
  vc.init(-1.0, 1.0, -1.0, 1.0, -1.0, 1.0);
  // optional parallelepiped {x : |G (x - xi)|_inf <= 1}: the deformed initial cell, a bound
  // that follows the material at free surfaces
  double rmax2 = dim;    // half-diagonal of the box (xy only in 2D)
  if (G) {
    if (cut_parallelepiped(dim, G, bound, vc) != VORO_OK) return VORO_DEGENERATE;
    rmax2 = std::min(rmax2, cell_radius2(dim, vc));
  }
  st = cut_bisectors(dim, xi, n, xj, 1.0 / bound, rmax2, vs);
  if (st != VORO_OK) return st;
  return cell_geometry(dim, xi, bound, work, cell);
}

int voronoi_cell(int dim, const double xi[3], int n, const double (*xj)[3], double bound,
                 VoronoiCell &cell)
{
  static thread_local SmoothingWork work;
  return voronoi_cell(dim, xi, n, xj, bound, cell, work, nullptr);
}

namespace {
  // whether a built cell has a face of its bound (nb < 0), i.e. is a free-surface cell
  bool touches_bound(const VoronoiCell &cell)
  {
    for (const CellFace &f : cell.faces)
      if (f.nb == -1) return true;
    return false;
  }

  // The cell in a first bound (box, metric G1); if it touches it (free surface), the whole
  // cell again in the second one
  int two_pass(int dim, const double xi[3], int n, const double (*xj)[3], double b1,
               const double *G1, double b2, const double *G2, VoronoiCell &cell,
               SmoothingWork &work, bool *surface)
  {
    if (surface) *surface = false;
    const int st = voronoi_cell(dim, xi, n, xj, b1, cell, work, G1);
    if (st != VORO_OK || !touches_bound(cell)) return st;
    if (surface) *surface = true;
    return voronoi_cell(dim, xi, n, xj, b2, cell, work, G2);
  }

  // Raising the singular values of the leading N x N block of F (row-major 3 x 3) to at least
  // floor, unless none is below margin x floor: F = U S V^T -> U max(S, floor) V^T.
  template <int N> bool raise_singular_values(double F[9], double floor, double margin)
  {
    using Mat = Eigen::Matrix<double, N, N>;
    Mat M;
    for (int a = 0; a < N; ++a)
      for (int b = 0; b < N; ++b) M(a, b) = F[3 * a + b];
    Eigen::JacobiSVD<Mat> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix<double, N, 1> sv = svd.singularValues();
    if (!(sv.minCoeff() < margin * floor)) return false;
    sv = sv.cwiseMax(floor);
    const Mat W = svd.matrixU() * sv.asDiagonal() * svd.matrixV().transpose();
    for (int a = 0; a < N; ++a)
      for (int b = 0; b < N; ++b) F[3 * a + b] = W(a, b);
    return true;
  }

  // The loose parallelepiped x = F y, |y|_inf <= 2h, with every singular value of F raised to
  // at least spacing / 2h (in-plane in 2D); false (F unchanged) unless one is clearly below (by
  // WIDEN_MARGIN: lattice-like cells, as thin as their spacing, keep their bound and their
  // bits). It still contains the tight one: x = F y, |y|_inf <= h, is F' y' with
  // y' = V S'^-1 S V^T y (S' the raised values), |y'|_inf <= |y|_2 <= sqrt(d) h < 2h.
  constexpr double WIDEN_MARGIN = 0.8;
  constexpr double WIDEN_RETRY = 2.0;           // the second try's spacing factor (see below)
  constexpr double WIDEN_RETRY_VOLUME = 2.0;    // and the largest cell it may give (below)
  bool widen_loose(int dim, double F[9], double half, double spacing)
  {
    const double floor = spacing / (2.0 * half);
    // sigma_min^2 in closed form first: where it clears the margin (lattice-like F), no SVD
    const double need = WIDEN_MARGIN * floor;
    if (smallest_stretch2(dim, F) >= need * need) return false;
    return dim == 3 ? raise_singular_values<3>(F, floor, WIDEN_MARGIN)
                    : raise_singular_values<2>(F, floor, WIDEN_MARGIN);
  }

  // The plain two-pass construction: the box cut by the loose parallelepiped (FinvL = its F^-1
  // at half-width h, so Gl = FinvL / 2h), then (free surface) the whole cell again with the tight
  // one. Robust; voronoi_cell_deformed falls back to it.
  int deformed_two_pass(int dim, const double xi[3], int n, const double (*xj)[3],
                        const double Finv[9], const double FinvL[9], double half, double box,
                        VoronoiCell &cell, SmoothingWork &work, bool *surface)
  {
    double Gl[9], Gt[9];
    for (int k = 0; k < 9; ++k) {
      Gt[k] = Finv[k] / half;
      Gl[k] = 0.5 * (FinvL[k] / half);
    }
    return two_pass(dim, xi, n, xj, box, Gl, box, Gt, cell, work, surface);
  }

  // FinvL: F^-1 of the loose parallelepiped (Finv itself unless widened)
  int deformed_fast(int dim, const double xi[3], int n, const double (*xj)[3], const double Finv[9],
                    const double FinvL[9], double half, VoronoiCell &cell, SmoothingWork &work,
                    bool *surface, double *box_out)
  {
    if (surface) *surface = false;
    // parallelepiped x = F y, |y|_inf <= h  <=>  |(1/h) F^-1 x|_inf <= 1
    if (!(std::fabs(det3(Finv)) > 0.0) || !(std::fabs(det3(FinvL)) > 0.0)) return VORO_BAD_INPUT;
    double F[9];
    inv3(FinvL, F);
    // |x_a| <= 2h sum_b |F_ab| on the loose parallelepiped: the scale of the frame
    double box = 0.0;
    for (int a = 0; a < dim; ++a) {
      double r = 0.0;
      for (int b = 0; b < dim; ++b) r += std::fabs(F[3 * a + b]);
      box = std::max(box, r);
    }
    box *= 2.0 * half * 1.01;
    *box_out = box;
    int st = start_cell(dim, xi, box, cell, work);
    if (st != VORO_OK) return st;
    SmoothingWork::VoroScratch &vs = *work.voro;
    voro::voronoicell_neighbor &vc = vs.vc;

    // The loose parallelepiped (2h) and the tight one (h) as voro++'s cube mapped by Am, At
    // (cube_map): set up with its 8 vertices moved, which keeps the cube's edge tables and wall
    // ids -1..-6 and spares the box + 6 plane cuts.
    double Am[9], At[9];
    if (!cube_map(dim, FinvL, 2.0 * half / box, Am) || !cube_map(dim, Finv, half / box, At))
      return VORO_BAD_INPUT;
    init_mapped_cube(vc, Am);
    double Gt[9];
    for (int k = 0; k < 9; ++k) Gt[k] = Finv[k] / half;
    int tight_done = 0;
    st = cut_bisectors(dim, xi, n, xj, 1.0 / box, cell_radius2(dim, vc), vs, Gt, &tight_done, Am,
                       At, &work.hex_start);
    if (st != VORO_OK) return st;
    if (tight_done) {
      ++work.tight_early;
      work.tight_start += tight_done == 1;
      if (surface) *surface = true;
      return cell_geometry(dim, xi, box, work, cell);
    }
    // Interior cells lie inside the loose parallelepiped; a cell that still touches it is on a
    // free surface and gets the tight one (h): the Voronoi cell within it is the loose cell cut
    // by its 6 planes (the tight parallelepiped lies inside the loose one), so the bisectors
    // need not be cut again.
    if (has_wall_face(dim, vc)) {
      if (surface) *surface = true;
      if (cut_parallelepiped(dim, Gt, box, vc) != VORO_OK) return VORO_DEGENERATE;
    }
    return cell_geometry(dim, xi, box, work, cell);
  }
}    // namespace

int voronoi_cell_deformed(int dim, const double xi[3], int n, const double (*xj)[3],
                          const double Finv[9], double half, VoronoiCell &cell, SmoothingWork &work,
                          bool *surface, double spacing_factor, double max_extent)
{
  double box = 0.0;
  bool surf = false;
  int st = deformed_fast(dim, xi, n, xj, Finv, Finv, half, cell, work, &surf, &box);
  // A cell that reaches the loose bound is taken for a surface cell. Where F is clearly thinner
  // than the particles around are apart, the bound is widened to their spacing and the cell
  // built again: an interior cell then closes inside it (interior cells never get here). One
  // that still reaches it gets one more try at twice that: the cells of a column squeezed to a
  // third of its spacing, whose neighbours alternate sideways, are long slanted strips (seen in
  // the sticking billet's centre from strain 0.5 on: 0.26 of their volume when clipped)
  // (a free-surface cell of a convex body would close far outside it instead, so that try
  // counts only if the cell stays within max_extent and fills at most WIDEN_RETRY_VOLUME / 2^d
  // of the try's bound: half of it in 2D, a quarter in 3D)
  double FinvW[9];
  const double *FinvL = Finv;
  if (spacing_factor > 0.0 && st == VORO_OK && surf) {
    const double ls = spacing_factor * local_spacing(dim, xi, n, xj);
    double F0[9], F[9];
    inv3(Finv, F0);
    std::copy(F0, F0 + 9, F);
    if (widen_loose(dim, F, half, ls)) {
      inv3(F, FinvW);
      FinvL = FinvW;
      st = deformed_fast(dim, xi, n, xj, Finv, FinvL, half, cell, work, &surf, &box);
      std::copy(F0, F0 + 9, F);
      if (st == VORO_OK && surf && widen_loose(dim, F, half, WIDEN_RETRY * ls)) {
        // the try's bound at half its size (F is the widened one here)
        const double vhalf =
            std::fabs(dim == 3 ? det3(F) : F[0] * F[4] - F[1] * F[3]) * std::pow(2.0 * half, dim);
        double FinvR[9], boxr = 0.0;
        bool surfr = false;
        inv3(F, FinvR);
        VoronoiCell &retry = work.retry_cell;
        const int str =
            deformed_fast(dim, xi, n, xj, Finv, FinvR, half, retry, work, &surfr, &boxr);
        if (str == VORO_OK && !surfr && retry.volume <= WIDEN_RETRY_VOLUME * vhalf &&
            retry.rmax <= max_extent) {
          std::swap(cell, retry);
          surf = false;
        }
      }
    }
  }
  if (surface) *surface = surf;
  // the fast path can lose a thin surface cell to round-off in the tight cut (seen on the
  // medium Taylor bar at its first reset), or voro++ can miss a tight plane altogether (a
  // surface cell of a vibrating 16^3 block, half again too large): redo such a cell the plain way
  if (st == VORO_DEGENERATE && box > 0.0)
    return deformed_two_pass(dim, xi, n, xj, Finv, FinvL, half, box, cell, work, surface);
  return st;
}

int voronoi_cell_pulled_back(int dim, int n, const double (*xj)[3], const double F[9], double half,
                             VoronoiCell &cell, SmoothingWork &work, double spacing_factor,
                             double max_extent)
{
  const double J = det3(F);
  double Fi[9];
  inv3(F, Fi);
  const double smax = largest_stretch(F);
  std::vector<double> &y = work.pulled;
  y.resize(3 * static_cast<size_t>(n));
  for (int c = 0; c < n; c++)
    for (int a = 0; a < 3; a++)
      y[3 * c + a] = Fi[3 * a] * xj[c][0] + Fi[3 * a + 1] * xj[c][1] + Fi[3 * a + 2] * xj[c][2];
  // half-spaces n . x <= c with x = F y: (F^T n) . y <= c
  for (size_t q = 0; q + 3 < work.clip.size(); q += 4) {
    double *pl = &work.clip[q];
    double ny[3];
    for (int a = 0; a < 3; a++) ny[a] = F[a] * pl[0] + F[3 + a] * pl[1] + F[6 + a] * pl[2];
    const double len = std::sqrt(ny[0] * ny[0] + ny[1] * ny[1] + ny[2] * ny[2]);
    for (int a = 0; a < 3; a++) pl[a] = ny[a] / len;
    pl[3] /= len;
  }
  static constexpr double O[3] = {0.0, 0.0, 0.0}, IDENT[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  // a distance d among the pulled-back points is at most sigma_max(F) d among the current ones
  const int st =
      voronoi_cell_deformed(dim, O, n, reinterpret_cast<const double(*)[3]>(y.data()), IDENT, half,
                            cell, work, nullptr, spacing_factor, max_extent / smax);
  if (st != VORO_OK) return st;
  for (auto &f : cell.faces) {
    double c[3], na[3];
    for (int a = 0; a < 3; a++) {
      c[a] = F[3 * a] * f.c[0] + F[3 * a + 1] * f.c[1] + F[3 * a + 2] * f.c[2];
      na[a] = J * (Fi[a] * f.na[0] + Fi[3 + a] * f.na[1] + Fi[6 + a] * f.na[2]);    // J F^-T
    }
    std::memcpy(f.c, c, sizeof c);
    std::memcpy(f.na, na, sizeof na);
  }
  cell.volume *= J;
  cell.rmax *= smax;
  return VORO_OK;
}

double local_spacing(int dim, const double xi[3], int n, const double (*xj)[3])
{
  const int k = 2 * dim;
  double best[6];    // the k smallest squared distances, ascending
  int nb = 0;
  for (int j = 0; j < n; ++j) {
    const double dx = xj[j][0] - xi[0], dy = xj[j][1] - xi[1];
    const double dz = dim == 3 ? xj[j][2] - xi[2] : 0.0;
    const double r2 = dx * dx + dy * dy + dz * dz;
    if (r2 == 0.0 || (nb == k && r2 >= best[k - 1])) continue;
    int q = nb < k ? nb++ : k - 1;
    for (; q > 0 && best[q - 1] > r2; --q) best[q] = best[q - 1];
    best[q] = r2;
  }
  double sum = 0.0;
  for (int q = 0; q < nb; ++q) sum += std::sqrt(best[q]);
  return nb > 0 ? sum / nb : 0.0;
}

int voronoi_cell_adaptive(int dim, const double xi[3], int n, const double (*xj)[3],
                          double bound_interior, double bound_surface, VoronoiCell &cell,
                          SmoothingWork &work, bool *surface)
{
  return two_pass(dim, xi, n, xj, bound_interior, nullptr, bound_surface, nullptr, cell, work,
                  surface);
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
    if ((int) work.screen.size() < 5 * n) work.screen.resize(5 * n);
    mls_screen_copy(cloud, work.screen.data(), work.screen.data() + 3 * n);
  }

  int worst = MLS_OK;
  double bad = 0.0;    // distance of the farthest failing face centroid
  auto note_bad = [&](const double c[3]) {
    double r2 = 0.0;
    for (int k = 0; k < dim; ++k) r2 += (c[k] - cell.x0[k]) * (c[k] - cell.x0[k]);
    bad = std::max(bad, std::sqrt(r2));
  };
  if (!nodes.G) {
    // isotropic kernels: all faces in one batched call (same bits as one mls_shape per face)
    const int nf = (int) cell.faces.size();
    if ((int) work.qp.size() < 6 * nf) work.qp.resize(6 * nf);
    if ((int) work.qstatus.size() < nf) {
      work.qstatus.resize(nf);
      work.qrcond.resize(nf);
    }
    double(*pc)[3] = reinterpret_cast<double(*)[3]>(work.qp.data());
    double(*pa)[3] = pc + nf;
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        pc[f][k] = cell.faces[f].c[k];
        pa[f][k] = cell.faces[f].na[k];
      }
    worst = mls_shape_accumulate(dim, nf, pc, pa, cloud, hs, B, work.qstatus.data(),
                                 work.qrcond.data(), work.rcond_min, work.batch);
    for (int f = 0; f < nf; ++f) {
      work.rcond_worst = std::min(work.rcond_worst, work.qrcond[f]);
      if (work.qstatus[f] != MLS_OK) note_bad(pc[f]);
    }
  } else
    for (const CellFace &f : cell.faces) {
      double rc = 0.0;
      int nsup = 0;
      const int st =
          mls_shape_support(dim, f.c, cloud, hs, N, nullptr, sup, &nsup, &rc, work.rcond_min);
      work.rcond_worst = std::min(work.rcond_worst, rc);
      if (st != MLS_OK) {
        worst = std::max(worst, st);
        note_bad(f.c);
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
