/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Small row-major 3x3 helpers shared by the styles (header-only).
------------------------------------------------------------------------- */

#ifndef GSPH_TENSOR_H
#define GSPH_TENSOR_H

#include <algorithm>
#include <cmath>

namespace GSPH {

inline double det3(const double *A)
{
  return A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
      A[2] * (A[3] * A[7] - A[4] * A[6]);
}

// C = A B
inline void mul3(const double *A, const double *B, double *C)
{
  for (int a = 0; a < 3; a++)
    for (int c = 0; c < 3; c++)
      C[3 * a + c] = A[3 * a] * B[c] + A[3 * a + 1] * B[3 + c] + A[3 * a + 2] * B[6 + c];
}

// cofactor matrix of A divided by s: with s = det A this is A^-T
inline void cof3(const double *A, double s, double *C)
{
  const double is = 1.0 / s;
  C[0] = (A[4] * A[8] - A[5] * A[7]) * is;
  C[1] = (A[5] * A[6] - A[3] * A[8]) * is;
  C[2] = (A[3] * A[7] - A[4] * A[6]) * is;
  C[3] = (A[2] * A[7] - A[1] * A[8]) * is;
  C[4] = (A[0] * A[8] - A[2] * A[6]) * is;
  C[5] = (A[1] * A[6] - A[0] * A[7]) * is;
  C[6] = (A[1] * A[5] - A[2] * A[4]) * is;
  C[7] = (A[2] * A[3] - A[0] * A[5]) * is;
  C[8] = (A[0] * A[4] - A[1] * A[3]) * is;
}

// A^-1 (A^-T transposed); det must be non-zero
inline void inv3(const double *A, double *Ai)
{
  double C[9];
  cof3(A, det3(A), C);
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) Ai[3 * a + b] = C[3 * b + a];
}

// Smallest eigenvalue of F^T F (the square of the smallest singular value of F), in the x-y
// plane only when dim == 2. Closed form (trigonometric for the 3x3 case), no iteration.
inline double smallest_stretch2(int dim, const double *F)
{
  if (dim == 2) {    // the in-plane block of F alone
    const double c00 = F[0] * F[0] + F[3] * F[3], c11 = F[1] * F[1] + F[4] * F[4];
    const double c01 = F[0] * F[1] + F[3] * F[4];
    const double h = 0.5 * (c00 + c11), g = 0.5 * (c00 - c11);
    return h - std::sqrt(g * g + c01 * c01);
  }
  double C[9];
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++)
      C[3 * a + b] = F[a] * F[b] + F[3 + a] * F[3 + b] + F[6 + a] * F[6 + b];
  const double q = (C[0] + C[4] + C[8]) / 3.0;
  const double p1 = C[1] * C[1] + C[2] * C[2] + C[5] * C[5];
  const double d0 = C[0] - q, d1 = C[4] - q, d2 = C[8] - q;
  const double p = std::sqrt((d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * p1) / 6.0);
  if (!(p > 1.0e-300)) return q;    // a multiple of the identity
  // B = (C - q I) / p; its eigenvalues are 2 cos(phi + 2 pi k / 3), phi = acos(det B / 2) / 3
  const double B[9] = {d0 / p,   C[1] / p, C[2] / p, C[3] / p, d1 / p,
                       C[5] / p, C[6] / p, C[7] / p, d2 / p};
  const double r = std::max(-1.0, std::min(1.0, 0.5 * det3(B)));
  const double phi = std::acos(r) / 3.0;
  return q + 2.0 * p * std::cos(phi + 2.0 * 3.14159265358979323846 / 3.0);
}

}    // namespace GSPH

#endif
