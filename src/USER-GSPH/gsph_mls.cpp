/* ----------------------------------------------------------------------
   GSPH: Galerkin SPH numerical core (no LAMMPS dependencies).
   Moving-least-squares shape functions and their exact gradients.

   With the basis q_J = p((x_J - x) / hs) = [1, (x_J - x) / hs] centred at the evaluation
   point, p(x) = e1 and eq. 22 reads
       N_J = phi_J b . q_J,   phi_J = V_J w(|x - x_J| / R_J),   M b = e1,
       M = sum_J phi_J q_J q_J^T.
   Since the span of the shifted basis does not depend on the shift, the gradient can be taken
   with the shift frozen at x (q(x) varies as e_{k+1}/hs, q_J fixed), which gives
       d_k N_J = phi_J c_k . q_J + d_k phi_J b . q_J,
       c_k = M^{-1} (e_{k+1} / hs - d_k M b),   d_k M = sum_J d_k phi_J q_J q_J^T.
------------------------------------------------------------------------- */

#include "gsph_mls.h"

#include "gsph_kernel.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cmath>

namespace GSPH {

namespace {

  void zero_output(int n, double *N, double (*dN)[3])
  {
    for (int j = 0; j < n; ++j) N[j] = 0.0;
    if (dN)
      for (int j = 0; j < n; ++j) dN[j][0] = dN[j][1] = dN[j][2] = 0.0;
  }

  template <int D>
  int mls_shape_impl(const double p[3], const MLSNodes &nodes, double hs, double *N,
                     double (*dN)[3], double *rcond, double rcond_min)
  {
    static constexpr int NB = D + 1;    // size of the linear basis
    using Mat = Eigen::Matrix<double, NB, NB>;
    using Vec = Eigen::Matrix<double, NB, 1>;

    const int n = nodes.n;
    const double ihs = 1.0 / hs;
    const bool grad = dN != nullptr;

    Mat M = Mat::Zero();
    Mat dM[D];
    for (int k = 0; k < D; ++k) dM[k].setZero();

    // pass 1: weights (stored in N), weight gradients (stored in dN), moment matrices
    int nsup = 0;
    for (int j = 0; j < n; ++j) {
      double d[D];
      double r2 = 0.0;
      for (int k = 0; k < D; ++k) {
        d[k] = nodes.x[j][k] - p[k];
        r2 += d[k] * d[k];
      }
      const double R = nodes.R[j];
      if (!(r2 < R * R) || !(nodes.vol[j] > 0.0)) {
        N[j] = 0.0;
        if (grad) dN[j][0] = dN[j][1] = dN[j][2] = 0.0;
        continue;
      }
      const double r = std::sqrt(r2);
      const double s = r / R;
      const double phi = nodes.vol[j] * kernel_w(s);
      if (!(phi > 0.0)) {
        N[j] = 0.0;
        if (grad) dN[j][0] = dN[j][1] = dN[j][2] = 0.0;
        continue;
      }
      ++nsup;
      Vec q;
      q(0) = 1.0;
      for (int k = 0; k < D; ++k) q(k + 1) = d[k] * ihs;
      const Mat qq = q * q.transpose();
      M.noalias() += phi * qq;
      N[j] = phi;
      if (grad) {
        // d phi / d x_k with x the evaluation point: d s / d x_k = -d_k / (r R)
        const double f = r > 0.0 ? -nodes.vol[j] * kernel_dwds(s) / (r * R) : 0.0;
        for (int k = 0; k < D; ++k) {
          dN[j][k] = f * d[k];
          dM[k].noalias() += dN[j][k] * qq;
        }
        if (D == 2) dN[j][2] = 0.0;
      }
    }

    if (nsup < NB) {
      if (rcond) *rcond = 0.0;
      zero_output(n, N, dN);
      return MLS_TOO_FEW;
    }

    const Eigen::LLT<Mat> llt(M);
    const double rc = llt.info() == Eigen::Success ? llt.rcond() : 0.0;
    if (rcond) *rcond = rc;
    if (!(rc >= rcond_min)) {
      zero_output(n, N, dN);
      return MLS_ILL_CONDITIONED;
    }

    const Vec b = llt.solve(Vec::Unit(0));
    Vec c[D];
    if (grad)
      for (int k = 0; k < D; ++k) c[k] = llt.solve(Vec::Unit(k + 1) * ihs - dM[k] * b);

    // pass 2: shape functions and gradients of the covering nodes
    for (int j = 0; j < n; ++j) {
      const double phi = N[j];
      if (phi == 0.0) continue;
      Vec q;
      q(0) = 1.0;
      for (int k = 0; k < D; ++k) q(k + 1) = (nodes.x[j][k] - p[k]) * ihs;
      const double bq = b.dot(q);
      N[j] = phi * bq;
      if (grad)
        for (int k = 0; k < D; ++k) dN[j][k] = phi * c[k].dot(q) + dN[j][k] * bq;
    }
    return MLS_OK;
  }

}    // namespace

int mls_shape(int dim, const double p[3], const MLSNodes &nodes, double hs, double *N,
              double (*dN)[3], double *rcond, double rcond_min)
{
  if (dim == 2) return mls_shape_impl<2>(p, nodes, hs, N, dN, rcond, rcond_min);
  return mls_shape_impl<3>(p, nodes, hs, N, dN, rcond, rcond_min);
}

}    // namespace GSPH
