/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH numerical core (no LAMMPS dependencies).
   Per-particle pieces of building the reference shape data (fix gsph/reference): the
   kernel support metric of a deformed particle and the pruning of its partners with the
   least-norm correction that restores linear consistency.
------------------------------------------------------------------------- */

#ifndef GSPH_BUILD_H
#define GSPH_BUILD_H

namespace GSPH {

// Kernel metric of a particle whose support is its initial sphere deformed by F (row-major
// 3x3), but never narrower than that sphere: G = V diag(1 / max(sigma_k, 1)) U^T for the SVD
// F = U diag(sigma) V^T, so the support has semi-axes R max(sigma_k, 1). Writes G (row-major)
// and returns max(sigma_max, 1), the factor of the largest extent of the support. When F is
// singular or not finite, G = I and the result is 1. cap >= 1 also bounds the stretch:
// semi-axes R min(max(sigma_k, 1), cap) (cap <= 0: unbounded).
double support_metric(const double F[9], double G[9], double cap = 0.0);

// Largest singular value of F (row-major 3x3): the largest stretch of a deformation.
double largest_stretch(const double F[9]);

// Drops the partners with negligible gradients and corrects the kept ones to exact linear
// consistency. x[3 * c] are the candidates' positions relative to the particle, B[3 * c] their
// gradients (B[3 * c + 2] = 0 and x[3 * c + 2] unused when dim == 2). Every keep[c] is set:
// with tol > 0, a candidate with |B_c| < tol max_c |B_c| is dropped (keep[c] = 0) unless it
// has a nonzero shape value N[c] (N may be nullptr: no such exemption). If any is dropped, the
// kept B_c receive the least-norm correction B_c += L p_c, p_c = (1, x_c), that gives
// sum_c B_c = 0 and sum_c x_c (x) B_c = I over the kept candidates (the dropped B_c are left
// as they are). Returns the number dropped.
int prune_gradients(int dim, int n, const double *x, double *B, char *keep, double tol,
                    const double *N = nullptr);

}    // namespace GSPH

#endif
