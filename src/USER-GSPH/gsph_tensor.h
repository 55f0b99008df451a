/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH for large-deformation solids, a LAMMPS package.
   Small row-major 3x3 helpers shared by the styles (header-only).
------------------------------------------------------------------------- */

#ifndef GSPH_TENSOR_H
#define GSPH_TENSOR_H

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

}    // namespace GSPH

#endif
