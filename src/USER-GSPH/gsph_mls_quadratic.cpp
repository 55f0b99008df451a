/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH numerical core (no LAMMPS dependencies).
   MLS shape values with the complete quadratic basis, for the stabilization only: its
   deviation d_I = x_I - sum_J N_J(X_I) x_J then vanishes for every quadratic displacement
   field, so the penalty leaves smooth bending and barrelling alone to O(h^3) instead of
   O(h^2) with the linear basis, and acts on the rough patterns.
------------------------------------------------------------------------- */

#include "gsph_kernel.h"
#include "gsph_mls.h"

#include <Eigen/Dense>

#include <cmath>

namespace GSPH {

namespace {
  template <int D>
  int quadratic_impl(const double p[3], const MLSNodes &nodes, double hs, double *N, double *rcond,
                     double rcond_min)
  {
    static constexpr int NB = (D + 1) * (D + 2) / 2;
    using Vec = Eigen::Matrix<double, NB, 1>;
    using Mat = Eigen::Matrix<double, NB, NB>;
    const double ihs = 1.0 / hs;
    auto basis = [&](int j, Vec &q) {
      double d[D];
      for (int k = 0; k < D; ++k) d[k] = (nodes.x[j][k] - p[k]) * ihs;
      q[0] = 1.0;
      int c = 1;
      for (int k = 0; k < D; ++k) q[c++] = d[k];
      for (int a = 0; a < D; ++a)
        for (int b = a; b < D; ++b) q[c++] = d[a] * d[b];
    };
    Mat M = Mat::Zero();
    int ncover = 0;
    Vec q;
    for (int j = 0; j < nodes.n; ++j) {
      N[j] = 0.0;
      double r2 = 0.0;
      for (int a = 0; a < D; ++a) {
        double e = nodes.x[j][a] - p[a];
        if (nodes.G) {
          e = 0.0;
          for (int b = 0; b < D; ++b) e += nodes.G[j][3 * a + b] * (nodes.x[j][b] - p[b]);
        }
        r2 += e * e;
      }
      const double R = nodes.R[j];
      if (!(r2 < R * R) || !(nodes.vol[j] > 0.0)) continue;
      const double phi = nodes.vol[j] * kernel_w(std::sqrt(r2) / R);
      if (!(phi > 0.0)) continue;
      N[j] = phi;
      basis(j, q);
      M.noalias() += phi * q * q.transpose();
      ++ncover;
    }
    auto fail = [&](int st) {
      for (int j = 0; j < nodes.n; ++j) N[j] = 0.0;
      return st;
    };
    if (rcond) *rcond = 0.0;
    if (ncover < NB) return fail(MLS_TOO_FEW);
    Eigen::LLT<Mat> llt(M);
    if (llt.info() != Eigen::Success) return fail(MLS_ILL_CONDITIONED);
    // the exact 1-norm condition number (as the linear fits report), from the inverse
    const Mat Minv = llt.solve(Mat::Identity());
    const double rc = 1.0 /
        (M.cwiseAbs().colwise().sum().maxCoeff() * Minv.cwiseAbs().colwise().sum().maxCoeff());
    if (rcond) *rcond = rc;
    if (!(rc >= rcond_min)) return fail(MLS_ILL_CONDITIONED);
    const Vec b = Minv.col(0);    // M b = e1 (p(0) = e1 in the shifted basis)
    for (int j = 0; j < nodes.n; ++j) {
      if (N[j] == 0.0) continue;
      basis(j, q);
      N[j] *= b.dot(q);
    }
    return MLS_OK;
  }
}    // namespace

int mls_shape_quadratic(int dim, const double p[3], const MLSNodes &nodes, double hs, double *N,
                        double *rcond, double rcond_min)
{
  if (dim == 2) return quadratic_impl<2>(p, nodes, hs, N, rcond, rcond_min);
  return quadratic_impl<3>(p, nodes, hs, N, rcond, rcond_min);
}

}    // namespace GSPH
