/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH numerical core (no LAMMPS dependencies).
   Voronoi smoothing cells and stabilized conforming nodal integration (SCNI,
   Chen et al. 2001; paper eq. 37 applied to the gradient of the shape functions).
------------------------------------------------------------------------- */

#ifndef GSPH_SMOOTHING_H
#define GSPH_SMOOTHING_H

#include "gsph_mls.h"

#include <limits>
#include <memory>
#include <vector>

namespace GSPH {

// Error codes of voronoi_cell (distinct from MLSStatus so callers can tell them apart).
enum VoronoiStatus {
  VORO_OK = 0,
  VORO_BAD_INPUT = 10,     // dim not 2/3, bound <= 0 or not finite
  VORO_COINCIDENT = 11,    // a distinct candidate node (nearly) coincides with the generator
  VORO_DEGENERATE = 12     // voro++ deleted the cell or produced a cell with no volume
};

struct CellFace {
  double c[3];     // face centroid (same frame as the generator passed to voronoi_cell)
  double na[3];    // outward normal * area (2D: outward normal * edge length, na[2] = 0)
  int nb;          // index of the candidate node whose bisector made this face, -1 = box face,
                   // -2 = clip plane (SmoothingWork::clip)
};

struct VoronoiCell {
  double volume = 0;           // volume (2D: area), computed from the faces (divergence theorem)
  double rmax = 0;             // max distance of a vertex from the generator (2D: in the xy plane)
  double x0[3] = {0, 0, 0};    // generator position
  std::vector<CellFace> faces;
};

// Reusable scratch for the functions below. Keep one per thread and reuse it across particles:
// buffers only grow, so steady-state calls do not allocate.
struct SmoothingWork {
  std::vector<double> N;         // shape function values at one quadrature point
  std::vector<int> support;      // nodes covering that point
  std::vector<double> screen;    // screening copy of the cloud (mls_screen_copy)
  VoronoiCell retry_cell;        // voronoi_cell_deformed's second widened try
  std::vector<double> qp;        // face centroids and area vectors (batched MLS)
  std::vector<int> qstatus;      // MLS status and rcond per face
  std::vector<double> qrcond;
  MLSBatchWork batch;          // scratch of mls_shape_accumulate
  double rcond_min = 1e-10;    // MLS conditioning threshold used by scni/nodal_gradients
  double rcond_worst = 0;      // out: smallest MLS rcond seen by the last gradient call
  double bad_face_dist = 0;    // out: distance of the worst failing face centroid
  // in: half-spaces n . x <= c (4 doubles each: unit normal n, c; the generator's frame) that
  // clip every cell after its construction, e.g. a wall through held particles' centres;
  // their faces get nb = -2 (a boundary of the body, not of the cell's bound)
  std::vector<double> clip;
  std::vector<double> pulled;    // voronoi_cell_pulled_back: the points pulled back by F^-1
  long tight_early = 0;          // out: surface cells built within their tight bound early,
  long tight_start = 0;          // ... of them known before any cut
  long hex_start = 0;            // out: interior cells started as a hexahedron
  struct VoroScratch;            // voro++ cell and face buffers (opaque, see .cpp)
  std::unique_ptr<VoroScratch> voro;

  SmoothingWork();
  ~SmoothingWork();
  SmoothingWork(SmoothingWork &&) noexcept;
  SmoothingWork &operator=(SmoothingWork &&) noexcept;
};

// Voronoi cell of generator xi cut by the bisector planes with the candidate nodes xj
// (same frame as xi; passing xi = 0 and relative xj gives the best round-off) and bounded by
// the axis-aligned box of half-width `bound` about xi. Candidates at exactly zero distance are
// taken to be xi itself and skipped (at most one); a second such node, or a distinct node
// closer than 1e-9*bound, returns VORO_COINCIDENT.
// The box is only a clip for free-surface particles: an interior cell is exact as long as it
// lies inside the box. On a lattice of spacing dx, bound = dx/2 makes every cell exact (the
// box faces coincide with the bisectors, which then own the faces: nb >= 0), so the cells tile
// the body [min - dx/2, max + dx/2]. On an irregular cloud, interior cells need a larger
// bound (about the cell's circumradius) to be exact; with a smaller one they are clipped and
// neighbouring cells no longer share faces.
// dim == 2: plane strain; the cell is a prism of unit thickness in z: volume = area, faces
// with z normals are dropped, all face centroids have z = xi[2], xj[.][2] is ignored.
// Face centroids and normals are exact for the planar polygons, so the divergence theorem
// holds to round-off: sum_f na_f = 0, sum_f c_f (x) na_f = volume * I.
int voronoi_cell(int dim, const double xi[3], int n, const double (*xj)[3], double bound,
                 VoronoiCell &cell, SmoothingWork &work, const double *G = nullptr);
// Same, with a thread-local scratch.
int voronoi_cell(int dim, const double xi[3], int n, const double (*xj)[3], double bound,
                 VoronoiCell &cell);

// Two-box variant for irregular clouds: the cell is first built with bound_interior (large
// enough to contain the exact Voronoi cell of an interior particle, e.g. 1.0 V^(1/dim); with
// 0.5 V^(1/dim) every interior cell of a 10%-perturbed lattice gets clipped and the cells no
// longer tile). If that cell still has a box face the particle is on a free surface, and the
// cell is rebuilt with bound_surface (e.g. 0.5 V^(1/dim)) so it does not bulge outwards.
// Returns as voronoi_cell; *surface (if non-null) = whether the second box was used.
// Cell bounded by the deformed initial cell: the parallelepiped x = F y, |y|_inf <= half
// (Finv = F^-1, row-major). Cells are first built in a parallelepiped twice as large (the
// starting polyhedron itself, no box); if that still clips them (free surface) they are cut
// down to the tight one, so surface cells follow the material's deformation instead of an
// axis-aligned box. Same cells as voronoi_cell with G = the loose and then the tight
// parallelepiped, to round-off. spacing_factor > 0: a cell that reaches the loose bound is
// built again in one widened to spacing_factor x local_spacing where F is clearly thinner
// (singular values of F raised), so an interior cell whose F says it is thinner than the
// particles around it are apart is not taken for a surface cell. One that still reaches it
// is tried once more at twice that spacing, and counts as interior if it then closes, fills at
// most half (2D) or a quarter (3D) of that try's bound and stays within max_extent of the
// generator. A cell known to reach the loose bound before all planes are cut (a point inside
// one of its faces nearer to the generator than to every candidate: a face centre of the
// loose bound before any cut, else a point of a remaining face after the 2 dim nearest planes
// and after all near ones) is built within the tight one from there (work.tight_early counts
// them): the same set, with the cuts in another order. An interior cell whose 2 dim nearest
// bisectors pair up as opposite planes starts as the hexahedron (2D: prism) they bound
// (work.hex_start counts them): the same set, without those cuts.
int voronoi_cell_deformed(int dim, const double xi[3], int n, const double (*xj)[3],
                          const double Finv[9], double half, VoronoiCell &cell, SmoothingWork &work,
                          bool *surface = nullptr, double spacing_factor = 0.0,
                          double max_extent = std::numeric_limits<double>::infinity());

// Pulled-back cell (fix gsph/reference cells pullback) of the generator at the origin among
// the n points xj: voronoi_cell_deformed among the points pulled back by F^-1 (y = F^-1 x),
// within the cube |y|_inf <= half, mapped forward (face centroids F c, area vectors J F^-T na
// by Nanson's rule, volume J V, rmax times sigma_max(F)). The cell stays closed (linearly
// consistent SCNI gradients); after a homogeneous deformation F of a lattice it is the image
// of the lattice's cell. work.clip holds half-spaces of the current frame; they are pulled
// back in place. max_extent bounds the current frame's extent as in voronoi_cell_deformed.
int voronoi_cell_pulled_back(int dim, int n, const double (*xj)[3], const double F[9], double half,
                             VoronoiCell &cell, SmoothingWork &work, double spacing_factor = 0.0,
                             double max_extent = std::numeric_limits<double>::infinity());

// Mean distance from xi of the 2 dim nearest of the n points xj (points at xi skipped; fewer if
// there are fewer): the particles' spacing around a cell (voronoi_cell_deformed).
double local_spacing(int dim, const double xi[3], int n, const double (*xj)[3]);

int voronoi_cell_adaptive(int dim, const double xi[3], int n, const double (*xj)[3],
                          double bound_interior, double bound_surface, VoronoiCell &cell,
                          SmoothingWork &work, bool *surface = nullptr);

// SCNI smoothed gradients: B[j] = (1/V) sum_faces N_j(c_f) na_f, one quadrature point per face
// (its centroid), which integrates the linear part of the shape functions exactly, so
// sum_j B_j = 0 and sum_j x_j (x) B_j = I to round-off for any closed cell (linear
// consistency). When the cells tile the body (exact Voronoi cells, shared faces), the
// integration constraint sum_I V_I B_IJ = boundary integral of N_J n follows as well.
// `nodes` (same frame as the cell) must contain every node whose support covers a
// face centroid, i.e. all nodes within cell.rmax + R_j of the generator. B is sized nodes.n.
// hs = MLS basis scale (see mls_shape). Returns MLS_OK, or the worst MLS status over the faces;
// then B is zeroed and *bad_face_dist (and work.bad_face_dist) receive the largest distance
// from the generator of a failing face centroid. work.rcond_worst = smallest MLS rcond seen.
int scni_gradients(int dim, const VoronoiCell &cell, const MLSNodes &nodes, double hs,
                   double (*B)[3], SmoothingWork &work, double *bad_face_dist = nullptr);

// Plain nodal integration gradient (comparison option): B[j] = dN_j(xi). Linearly consistent
// but not integration-constraint conforming, and unstable without stabilisation.
int nodal_gradients(int dim, const double xi[3], const MLSNodes &nodes, double hs, double (*B)[3],
                    SmoothingWork &work);

}    // namespace GSPH

#endif
