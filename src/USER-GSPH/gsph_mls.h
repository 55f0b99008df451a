/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH numerical core (no LAMMPS dependencies).
   Moving-least-squares shape functions with a linear, locally scaled basis
   (paper eqs. 10-23).
------------------------------------------------------------------------- */

#ifndef GSPH_MLS_H
#define GSPH_MLS_H

#include <vector>

namespace GSPH {

enum MLSStatus { MLS_OK = 0, MLS_TOO_FEW = 1, MLS_ILL_CONDITIONED = 2 };

// A cloud of candidate nodes in structure-of-arrays form. Positions may be relative to any
// origin (the caller picks it; the evaluation point must be in the same frame). The kernel is
// centred at node J with its own support radius: N_J uses w(|x - x_J| / R_J).
struct MLSNodes {
  int n;                   // number of nodes
  const double (*x)[3];    // positions
  const double *vol;       // nodal volumes V_J (MLS weights are V_J w_J)
  const double *R;         // support radii R_J
  // optional kernel metric per node (row-major 3x3, nullptr = isotropic): node J's kernel is
  // w(|G_J (x_J - p)| / R_J), e.g. G_J = F_J^-1 keeps the support the image of the initial
  // sphere under the deformation (an ellipsoid that follows the particle arrangement)
  const double (*G)[9] = nullptr;
  // optional screening copy (isotropic kernels only, see mls_screen_copy): coordinates as
  // three arrays xs[0..n), xs[n..2n), xs[2n..3n), the squared radius rr[0..n) (-inf for nodes
  // of zero volume) and 1/R in rr[n..2n). Callers that evaluate many points on one cloud build
  // it once.
  const double *xs = nullptr;
  const double *rr = nullptr;
};

// Fills xs (3 * n doubles) and rr (2 * n doubles) for nodes (G == nullptr) and points nodes at
// them.
void mls_screen_copy(MLSNodes &nodes, double *xs, double *rr);

// MLS shape functions at point p, eq. 22 with the linear scaled basis of eq. 23,
// p((y - x) / hs), where hs is a basis scale chosen by the caller (e.g. the local support
// radius; N is mathematically independent of hs, hs only conditions the moment matrix M).
//   dim = 2 (uses x,y only; z ignored) or 3 (any other value is treated as 3).
//   N[j] is written for every node j (exactly 0 outside its support).
//   If dN != nullptr, dN[j][0..2] is the exact gradient of N_j at p, including the derivative
//   of M (dN[j][2] = 0 in 2D).
// Returns an MLSStatus. On failure N (and dN) are zeroed. *rcond (if non-null) receives the
// reciprocal 1-norm condition number 1/(|M|_1 |M^-1|_1) of M in the scaled basis (0 when
// fewer than dim+1 nodes cover p or M is not positive definite). MLS_ILL_CONDITIONED when
// rcond < rcond_min (or M is not positive definite, e.g. collinear nodes in 2D, coplanar
// nodes in 3D).
// No heap allocation.
int mls_shape(int dim, const double p[3], const MLSNodes &nodes, double hs, double *N,
              double (*dN)[3], double *rcond = nullptr, double rcond_min = 1e-10);

// Shape values only, with the complete quadratic basis (1, x, x x^T; 6 terms in 2D, 10 in 3D),
// same kernel, weights, frame and status codes as mls_shape: reproduces every quadratic field
// exactly. Needs at least 6 (10) covering nodes not on a conic (quadric), so it fails at
// corners and edges of a lattice with R = 2 spacings where the linear basis still works.
int mls_shape_quadratic(int dim, const double p[3], const MLSNodes &nodes, double hs, double *N,
                        double *rcond = nullptr, double rcond_min = 1e-10);

// Same as mls_shape, and also lists the nodes with N[j] possibly nonzero in
// support[0..*nsupport) (support must hold nodes.n ints; *nsupport = 0 on failure), so callers
// can skip the zeros. rcond is the exact 1-norm reciprocal condition number in both.
int mls_shape_support(int dim, const double p[3], const MLSNodes &nodes, double hs, double *N,
                      double (*dN)[3], int *support, int *nsupport, double *rcond = nullptr,
                      double rcond_min = 1e-10);

// Reusable scratch of mls_shape_accumulate (buffers only grow).
struct MLSBatchWork {
  std::vector<double> d2, d2b, dmn, phi, phib;    // screen and weights of a pair of points
  std::vector<int> cand, pairs;
  std::vector<char> used;
  std::vector<int> sj, nsup;     // covering nodes of every point (point f at sj[f * stride])
  std::vector<double> sphi;      // their weights V_J w_J
  std::vector<double> mom, b;    // upper triangles of M and M^-1 e1, point index fastest
  std::vector<double> grp;       // AVX2 path: weights and basis values of four points
  std::vector<int> nlist;        // AVX2 path: list lengths, then the order of the points
};

// Quadrature with the MLS shape functions: B[j] += sum_f N_j(p[f]) wt[f] for the np points
// p[f] with weight vectors wt[f] (e.g. face centroids and area normals), N as from mls_shape
// at each point, to the last bit (same sums in the same order). All fits are done before
// anything is added: if one fails, B is left untouched. status[f], rcond[f] as mls_shape's
// return value and *rcond. The nodes must carry the screening copy (mls_screen_copy, no
// metric). Returns the worst status (MLS_OK = 0 when all fits are good).
int mls_shape_accumulate(int dim, int np, const double (*p)[3], const double (*wt)[3],
                         const MLSNodes &nodes, double hs, double (*B)[3], int *status,
                         double *rcond, double rcond_min, MLSBatchWork &work);

// mls_shape_accumulate runs four points per AVX2 register when the CPU has AVX2 and this is
// enabled (the default), else two per SSE2 register; both give the same bits. For tests that
// compare the two. Returns the previous setting.
bool mls_accumulate_simd(bool enable);

}    // namespace GSPH

#endif
