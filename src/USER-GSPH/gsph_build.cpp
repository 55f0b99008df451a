/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH numerical core (no LAMMPS dependencies).
   Support metric and partner pruning of the reference build (see gsph_build.h).
------------------------------------------------------------------------- */

#include "gsph_build.h"

#include <Eigen/Dense>

namespace GSPH {

namespace {

  // a > b ? a : b, as LAMMPS' MAX (also for NaN): the fix computed these with it
  inline double max_of(double a, double b)
  {
    return a > b ? a : b;
  }

  // least-norm correction B_c += L p_c with L = (I_dim - sum_c B_c p_c^T) M^-1,
  // M = sum_c p_c p_c^T over the kept candidates, p_c = (1, x_c)
  void restore_linear_consistency(int dim, int n, const double *x, double *B, const char *keep)
  {
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    Eigen::Matrix<double, 3, 4> Rm = Eigen::Matrix<double, 3, 4>::Zero();
    for (int a = 0; a < dim; a++) Rm(a, a + 1) = 1.0;
    for (int c = 0; c < n; c++) {
      if (!keep[c]) continue;
      const Eigen::Vector4d pc(1.0, x[3 * c], x[3 * c + 1], dim == 3 ? x[3 * c + 2] : 0.0);
      M += pc * pc.transpose();
      const Eigen::Vector3d bc(B[3 * c], B[3 * c + 1], B[3 * c + 2]);
      Rm -= bc * pc.transpose();
    }
    if (dim == 2) {
      M(3, 3) = 1.0;    // z row/column unused in 2d
      Rm(2, 3) = 0.0;
    }
    const Eigen::Matrix<double, 3, 4> Lm = Rm * M.inverse();
    for (int c = 0; c < n; c++) {
      if (!keep[c]) continue;
      const Eigen::Vector4d pc(1.0, x[3 * c], x[3 * c + 1], dim == 3 ? x[3 * c + 2] : 0.0);
      const Eigen::Vector3d d = Lm * pc;
      for (int a = 0; a < dim; a++) B[3 * c + a] += d(a);
    }
  }

}    // namespace

double largest_stretch(const double F[9])
{
  Eigen::Matrix3d M;
  M << F[0], F[1], F[2], F[3], F[4], F[5], F[6], F[7], F[8];
  return Eigen::JacobiSVD<Eigen::Matrix3d>(M).singularValues()(0);
}

double support_metric(const double F[9], double G[9], double cap)
{
  Eigen::Matrix3d M;
  M << F[0], F[1], F[2], F[3], F[4], F[5], F[6], F[7], F[8];
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d sv = svd.singularValues();
  if (!(sv(2) > 0.0) || !M.allFinite()) {
    for (int c = 0; c < 9; c++) G[c] = (c % 4 == 0) ? 1.0 : 0.0;
    return 1.0;
  }
  // the stretch of each axis, at least 1 and at most the cap
  auto axis = [cap](double s) {
    const double a = max_of(s, 1.0);
    return cap >= 1.0 && a > cap ? cap : a;
  };
  Eigen::Vector3d inv;
  for (int k = 0; k < 3; k++) inv(k) = 1.0 / axis(sv(k));
  const Eigen::Matrix3d Gm = svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) G[3 * a + b] = Gm(a, b);
  return axis(sv(0));
}

/* ---------------------------------------------------------------------- */

int prune_gradients(int dim, int n, const double *x, double *B, char *keep, double tol,
                    const double *N)
{
  for (int c = 0; c < n; c++) keep[c] = 1;
  if (!(tol > 0.0)) return 0;
  double bmax = 0.0;
  for (int c = 0; c < n; c++) {
    const double *b = &B[3 * c];
    bmax = max_of(bmax, b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  }
  const double lim = tol * tol * bmax;
  int ndrop = 0;
  for (int c = 0; c < n; c++) {
    const double *b = &B[3 * c];
    const bool small = b[0] * b[0] + b[1] * b[1] + b[2] * b[2] < lim;
    if (small && !(N && N[c] != 0.0)) {
      keep[c] = 0;
      ndrop++;
    }
  }
  if (ndrop) restore_linear_consistency(dim, n, x, B, keep);
  return ndrop;
}

}    // namespace GSPH
