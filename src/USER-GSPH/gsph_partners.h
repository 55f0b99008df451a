/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Loops over a particle's reference partners on flat (3 per atom) arrays, shared by the
   pair style (every step) and fix gsph/reference (at resets). Header-only.
------------------------------------------------------------------------- */

#ifndef GSPH_PARTNERS_H
#define GSPH_PARTNERS_H

namespace GSPH {

// One pass over a particle's partners gathers F_rel = sum (x_J - x_I) (x) B, and only when
// switched on the velocity-gradient rate dF/dt (viscosity) and the approximant's deviation
// sum N_J (x_J - x_I) (stabilization): effects that are off are compiled out of the loop.
template <int DIM, bool VISC, bool STAB>
void gather(int i, int np, const int *jp, const double *b, const double *nsh, const double *xx,
            const double *vv, double *F, double *Fd, double *dn)
{
  const double *xi = xx + 3 * i;
  const double *vi = vv ? vv + 3 * i : nullptr;
  double f[9] = {0.0}, g[9] = {0.0}, e[3] = {0.0};
  for (int k = 0; k < np; k++, b += 3) {
    const int j3 = 3 * jp[k];
    double d[DIM];
    for (int a = 0; a < DIM; a++) d[a] = xx[j3 + a] - xi[a];
    for (int a = 0; a < DIM; a++)
      for (int c = 0; c < DIM; c++) f[3 * a + c] += d[a] * b[c];
    if (VISC)
      for (int a = 0; a < DIM; a++) {
        const double dv = vv[j3 + a] - vi[a];
        for (int c = 0; c < DIM; c++) g[3 * a + c] += dv * b[c];
      }
    if (STAB)
      for (int a = 0; a < DIM; a++) e[a] += nsh[k] * d[a];
  }
  if (DIM == 2) f[8] = 1.0;
  for (int k = 0; k < 9; k++) F[k] = f[k];
  if (VISC)
    for (int k = 0; k < 9; k++) Fd[k] = g[k];
  if (STAB)
    for (int a = 0; a < 3; a++) dn[a] = e[a];
}

// f_J -= P B_IJ, and with the stabilization f_J += k N_J d (f_I -= k d is done by the caller)
template <int DIM, bool STAB>
void scatter(int np, const int *jp, const double *b, const double *nsh, double *ff, const double *P,
             double kk, const double *d)
{
  for (int k = 0; k < np; k++, b += 3) {
    double *fj = ff + 3 * jp[k];
    for (int a = 0; a < DIM; a++) {
      double t = 0.0;
      for (int c = 0; c < DIM; c++) t += P[3 * a + c] * b[c];
      fj[a] -= t;
    }
    if (STAB) {
      const double c = kk * nsh[k];
      for (int a = 0; a < DIM; a++) fj[a] += c * d[a];
    }
  }
}

template <int DIM>
void gather_dim(bool visc, bool stab, int i, int np, const int *jp, const double *b,
                const double *nsh, const double *xx, const double *vv, double *F, double *Fd,
                double *dn)
{
  if (visc)
    stab ? gather<DIM, true, true>(i, np, jp, b, nsh, xx, vv, F, Fd, dn)
         : gather<DIM, true, false>(i, np, jp, b, nsh, xx, vv, F, Fd, dn);
  else
    stab ? gather<DIM, false, true>(i, np, jp, b, nsh, xx, vv, F, Fd, dn)
         : gather<DIM, false, false>(i, np, jp, b, nsh, xx, vv, F, Fd, dn);
}

// the loop compiled for this dimension and these effects
inline void gather_any(int dim, bool visc, bool stab, int i, int np, const int *jp, const double *b,
                       const double *nsh, const double *xx, const double *vv, double *F, double *Fd,
                       double *dn)
{
  if (dim == 3)
    gather_dim<3>(visc, stab, i, np, jp, b, nsh, xx, vv, F, Fd, dn);
  else
    gather_dim<2>(visc, stab, i, np, jp, b, nsh, xx, vv, F, Fd, dn);
}

inline void scatter_any(int dim, bool stab, int np, const int *jp, const double *b,
                        const double *nsh, double *ff, const double *P, double kk, const double *d)
{
  if (dim == 3)
    stab ? scatter<3, true>(np, jp, b, nsh, ff, P, kk, d)
         : scatter<3, false>(np, jp, b, nsh, ff, P, kk, d);
  else
    stab ? scatter<2, true>(np, jp, b, nsh, ff, P, kk, d)
         : scatter<2, false>(np, jp, b, nsh, ff, P, kk, d);
}

}    // namespace GSPH

#endif
