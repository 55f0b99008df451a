/* -*- c++ -*- ----------------------------------------------------------
   GSPH: Galerkin SPH numerical core (no LAMMPS dependencies).
   Kernel (window) function of the MLS approximation.
------------------------------------------------------------------------- */

#ifndef GSPH_KERNEL_H
#define GSPH_KERNEL_H

namespace GSPH {

// Quartic spline, eq. 11 of the paper: w(s) = 1 - 6 s^2 + 8 s^3 - 3 s^4 for s <= 1, else 0,
// with s = r / R and R = 2h the support radius. w is C2 at s = 1 (w = w' = w'' = 0), so the
// MLS shape functions built on it are C2 as well. No normalisation: MLS normalises itself.
// Negative s is treated as |s| (the kernel is radial).
// The polynomial of w for 0 <= s < 1 in any number type T, c(x) making the constant x of it:
// packed lanes (gsph_mls.cpp) evaluate the very arithmetic of kernel_w. s by reference: GCC
// notes an ABI change for 32-byte (AVX) arguments passed by value.
template <class T, class C> inline T kernel_w_poly(const T &s, C c)
{
  const T s2 = s * s;
  return c(1.0) + s2 * (c(-6.0) + s * (c(8.0) - c(3.0) * s));
}

inline double kernel_w(double s)
{
  if (s < 0.0) s = -s;
  if (s >= 1.0) return 0.0;
  return kernel_w_poly(s, [](double x) {
    return x;
  });
}

// dw/ds = -12 s (1 - s)^2 (odd extension for s < 0).
inline double kernel_dwds(double s)
{
  const double a = s < 0.0 ? -s : s;
  if (a >= 1.0) return 0.0;
  const double t = 1.0 - a;
  return -12.0 * s * t * t;
}

}    // namespace GSPH

#endif
