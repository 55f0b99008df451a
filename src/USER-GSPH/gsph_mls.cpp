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

#include <algorithm>
#include <cmath>

namespace GSPH {

namespace {

  void zero_output(int n, double *N, double (*dN)[3])
  {
    for (int j = 0; j < n; ++j) N[j] = 0.0;
    if (dN)
      for (int j = 0; j < n; ++j) dN[j][0] = dN[j][1] = dN[j][2] = 0.0;
  }

  // sup[0..cap) receives the covering nodes; if they do not fit, pass 2 scans all nodes.
  template <int D>
  int mls_shape_impl(const double p[3], const MLSNodes &nodes, double hs, double *N,
                     double (*dN)[3], double *rcond, double rcond_min, int *sup, int cap, int &nsup)
  {
    static constexpr int NB = D + 1;    // size of the linear basis

    const int n = nodes.n;
    const double ihs = 1.0 / hs;
    const bool grad = dN != nullptr;

    // upper triangles of M and dM/dx_k, accumulated as plain scalars (no aliasing, unrolled)
    double m[NB][NB] = {};
    double dm[D][NB][NB] = {};

    // pass 1: weights (stored in N), weight gradients (stored in dN), moment matrices
    nsup = 0;
    for (int j = 0; j < n; ++j) {
      double q[NB];
      double r2 = 0.0;
      for (int k = 0; k < D; ++k) q[k + 1] = nodes.x[j][k] - p[k];
      double gd[D];    // G^T G d for the metric kernel's gradient
      if (nodes.G) {
        const double *g = nodes.G[j];
        double e[D];
        for (int a = 0; a < D; ++a) {
          e[a] = 0.0;
          for (int b = 0; b < D; ++b) e[a] += g[3 * a + b] * q[b + 1];
          r2 += e[a] * e[a];
        }
        for (int b = 0; b < D; ++b) {
          gd[b] = 0.0;
          for (int a = 0; a < D; ++a) gd[b] += g[3 * a + b] * e[a];
        }
      } else {
        for (int k = 0; k < D; ++k) {
          r2 += q[k + 1] * q[k + 1];
          gd[k] = q[k + 1];
        }
      }
      const double R = nodes.R[j];
      N[j] = 0.0;
      if (grad) dN[j][0] = dN[j][1] = dN[j][2] = 0.0;
      if (!(r2 < R * R) || !(nodes.vol[j] > 0.0)) continue;
      const double r = std::sqrt(r2);
      const double s = r / R;
      const double phi = nodes.vol[j] * kernel_w(s);
      if (!(phi > 0.0)) continue;
      if (nsup < cap) sup[nsup] = j;
      ++nsup;
      q[0] = 1.0;
      for (int k = 0; k < D; ++k) q[k + 1] *= ihs;
      N[j] = phi;
      for (int a = 0; a < NB; ++a) {
        const double pa = phi * q[a];
        for (int b = a; b < NB; ++b) m[a][b] += pa * q[b];
      }
      if (grad) {
        // d phi / d x_k with x the evaluation point: d s / d x_k = -(x_J - x)_k / (r R)
        const double f = r > 0.0 ? -nodes.vol[j] * kernel_dwds(s) * hs / (r * R) : 0.0;
        for (int k = 0; k < D; ++k) {
          const double dphi = f * gd[k] * ihs;
          dN[j][k] = dphi;
          for (int a = 0; a < NB; ++a) {
            const double pa = dphi * q[a];
            for (int b = a; b < NB; ++b) dm[k][a][b] += pa * q[b];
          }
        }
      }
    }

    if (nsup < NB) {
      if (rcond) *rcond = 0.0;
      zero_output(n, N, dN);
      nsup = 0;
      return MLS_TOO_FEW;
    }

    // Cholesky M = L L^T and the explicit inverse M^-1 = L^-T L^-1, hand-unrolled for the tiny
    // fixed size (Eigen's matrix-RHS solve takes a generic blocked path that dominated the
    // cost). The inverse gives the exact 1-norm condition number, and b = M^-1 e1, c_k are
    // then matrix-vector products.
    for (int a = 0; a < NB; ++a)
      for (int e = 0; e < a; ++e) m[a][e] = m[e][a];
    double rc = 0.0;
    double Minv[NB][NB];
    {
      double L[NB][NB] = {}, Li[NB][NB] = {};
      bool spd = true;
      for (int j = 0; j < NB && spd; ++j) {
        double d = m[j][j];
        for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
        if (!(d > 0.0)) {
          spd = false;
          break;
        }
        L[j][j] = std::sqrt(d);
        const double il = 1.0 / L[j][j];
        for (int i = j + 1; i < NB; ++i) {
          double v = m[i][j];
          for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k];
          L[i][j] = v * il;
        }
      }
      if (spd) {
        for (int j = 0; j < NB; ++j) {
          Li[j][j] = 1.0 / L[j][j];
          for (int i = j + 1; i < NB; ++i) {
            double v = 0.0;
            for (int k = j; k < i; ++k) v -= L[i][k] * Li[k][j];
            Li[i][j] = v / L[i][i];
          }
        }
        for (int a = 0; a < NB; ++a)
          for (int e = a; e < NB; ++e) {
            double v = 0.0;
            for (int k = e; k < NB; ++k) v += Li[k][a] * Li[k][e];
            Minv[a][e] = Minv[e][a] = v;
          }
        double nm = 0.0, ni = 0.0;
        for (int e = 0; e < NB; ++e) {
          double sm = 0.0, si = 0.0;
          for (int a = 0; a < NB; ++a) {
            sm += std::fabs(m[a][e]);
            si += std::fabs(Minv[a][e]);
          }
          nm = std::max(nm, sm);
          ni = std::max(ni, si);
        }
        rc = (nm > 0.0 && ni > 0.0 && std::isfinite(ni)) ? 1.0 / (nm * ni) : 0.0;
      }
    }
    if (rcond) *rcond = rc;
    if (!(rc >= rcond_min)) {
      zero_output(n, N, dN);
      nsup = 0;
      return MLS_ILL_CONDITIONED;
    }

    double b[NB];
    for (int a = 0; a < NB; ++a) b[a] = Minv[a][0];
    double c[D][NB];
    if (grad)
      for (int k = 0; k < D; ++k) {
        // rhs = e_{k+1} / hs - dM_k b  (dM_k symmetric, upper triangle stored)
        double rhs[NB];
        for (int a = 0; a < NB; ++a) {
          double v = a == k + 1 ? ihs : 0.0;
          for (int e = 0; e < NB; ++e) v -= (a <= e ? dm[k][a][e] : dm[k][e][a]) * b[e];
          rhs[a] = v;
        }
        for (int a = 0; a < NB; ++a) {
          double v = 0.0;
          for (int e = 0; e < NB; ++e) v += Minv[a][e] * rhs[e];
          c[k][a] = v;
        }
      }

    // pass 2: shape functions and gradients of the covering nodes
    const bool listed = nsup <= cap;
    const int nloop = listed ? nsup : n;
    for (int i = 0; i < nloop; ++i) {
      const int j = listed ? sup[i] : i;
      const double phi = N[j];
      if (phi == 0.0) continue;
      double q[NB];
      q[0] = 1.0;
      for (int k = 0; k < D; ++k) q[k + 1] = (nodes.x[j][k] - p[k]) * ihs;
      double bq = 0.0;
      for (int a = 0; a < NB; ++a) bq += b[a] * q[a];
      N[j] = phi * bq;
      if (grad)
        for (int k = 0; k < D; ++k) {
          double cq = 0.0;
          for (int a = 0; a < NB; ++a) cq += c[k][a] * q[a];
          dN[j][k] = phi * cq + dN[j][k] * bq;
        }
    }
    return MLS_OK;
  }

  static constexpr int LOCAL_SUPPORT = 256;    // stack buffer of mls_shape

  int dispatch(int dim, const double p[3], const MLSNodes &nodes, double hs, double *N,
               double (*dN)[3], double *rcond, double rcond_min, int *sup, int cap, int &nsup)
  {
    if (dim == 2) return mls_shape_impl<2>(p, nodes, hs, N, dN, rcond, rcond_min, sup, cap, nsup);
    return mls_shape_impl<3>(p, nodes, hs, N, dN, rcond, rcond_min, sup, cap, nsup);
  }

}    // namespace

int mls_shape(int dim, const double p[3], const MLSNodes &nodes, double hs, double *N,
              double (*dN)[3], double *rcond, double rcond_min)
{
  int sup[LOCAL_SUPPORT];
  int nsup = 0;
  return dispatch(dim, p, nodes, hs, N, dN, rcond, rcond_min, sup, LOCAL_SUPPORT, nsup);
}

int mls_shape_support(int dim, const double p[3], const MLSNodes &nodes, double hs, double *N,
                      double (*dN)[3], int *support, int *nsupport, double *rcond, double rcond_min)
{
  int nsup = 0;
  const int st = dispatch(dim, p, nodes, hs, N, dN, rcond, rcond_min, support, nodes.n, nsup);
  *nsupport = nsup;
  return st;
}

}    // namespace GSPH
