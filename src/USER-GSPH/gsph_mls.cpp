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
#include <limits>

namespace GSPH {

namespace {

  void zero_output(int n, double *N, double (*dN)[3])
  {
    for (int j = 0; j < n; ++j) N[j] = 0.0;
    if (dN)
      for (int j = 0; j < n; ++j) dN[j][0] = dN[j][1] = dN[j][2] = 0.0;
  }

  static constexpr int BLOCK = 64;    // nodes screened per block in mls_shape_impl

  // squared kernel distance |x_J - p|, or |G_J (x_J - p)| with a metric
  template <int D> inline double dist2(const MLSNodes &nodes, int j, const double p[3])
  {
    double d[D], r2 = 0.0;
    for (int k = 0; k < D; ++k) d[k] = nodes.x[j][k] - p[k];
    if (nodes.G) {
      const double *g = nodes.G[j];
      for (int a = 0; a < D; ++a) {
        double e = 0.0;
        for (int b = 0; b < D; ++b) e += g[3 * a + b] * d[b];
        r2 += e * e;
      }
    } else {
      for (int k = 0; k < D; ++k) r2 += d[k] * d[k];
    }
    return r2;
  }

  // Upper triangle of the moment matrix M = sum w q q^T (q_0 = 1), held in named scalars so it
  // stays in registers through the node loop (an array went through the stack, with
  // store-forwarding stalls on the vector reloads). add() does m_ab += (w q_a) q_b.
  template <int D> struct Moments;
  template <> struct Moments<3> {
    double m00 = 0.0, m01 = 0.0, m02 = 0.0, m03 = 0.0, m11 = 0.0, m12 = 0.0, m13 = 0.0, m22 = 0.0,
           m23 = 0.0, m33 = 0.0;
    void add(double w, const double q[4])
    {
      m00 += w;
      m01 += w * q[1];
      m02 += w * q[2];
      m03 += w * q[3];
      const double a = w * q[1], b = w * q[2], c = w * q[3];
      m11 += a * q[1];
      m12 += a * q[2];
      m13 += a * q[3];
      m22 += b * q[2];
      m23 += b * q[3];
      m33 += c * q[3];
    }
    void store(double m[4][4]) const
    {
      m[0][0] = m00, m[0][1] = m01, m[0][2] = m02, m[0][3] = m03;
      m[1][1] = m11, m[1][2] = m12, m[1][3] = m13;
      m[2][2] = m22, m[2][3] = m23, m[3][3] = m33;
    }
  };
  template <> struct Moments<2> {
    double m00 = 0.0, m01 = 0.0, m02 = 0.0, m11 = 0.0, m12 = 0.0, m22 = 0.0;
    void add(double w, const double q[3])
    {
      m00 += w;
      m01 += w * q[1];
      m02 += w * q[2];
      const double a = w * q[1], b = w * q[2];
      m11 += a * q[1];
      m12 += a * q[2];
      m22 += b * q[2];
    }
    void store(double m[3][3]) const
    {
      m[0][0] = m00, m[0][1] = m01, m[0][2] = m02;
      m[1][1] = m11, m[1][2] = m12, m[2][2] = m22;
    }
  };

  // sup[0..cap) receives the covering nodes; if they do not fit, pass 2 scans all nodes.
  // GRAD = whether dN is wanted (dN != nullptr): a template parameter, so the loops without
  // gradients carry none of their code and keep their sums in registers
  template <int D, bool GRAD>
  int mls_shape_impl(const double p[3], const MLSNodes &nodes, double hs, double *N,
                     double (*dN)[3], double *rcond, double rcond_min, int *sup, int cap, int &nsup)
  {
    static constexpr int NB = D + 1;    // size of the linear basis

    const int n = nodes.n;
    const double ihs = 1.0 / hs;
    const bool grad = GRAD;

    // upper triangles of M (accumulated in mom) and dM/dx_k
    double m[NB][NB] = {};
    double dm[D][NB][NB] = {};

    // pass 1: weights (stored in N), weight gradients (stored in dN), moment matrices.
    // Nodes go in blocks: a branch-free screen lists those whose kernel covers p (typically a
    // third of the candidates; a branch per node mispredicts), then only those are weighted,
    // with the same arithmetic in the same order with or without the screening copy (bitwise
    // identical results).
    Moments<D> mom;
    const bool screen = nodes.xs && nodes.rr && !nodes.G;
    nsup = 0;
    for (int j0 = 0; j0 < n; j0 += BLOCK) {
      const int j1 = std::min(n, j0 + BLOCK);
      int cand[BLOCK];
      double cr2[BLOCK], cphi[BLOCK];
      int nc = 0;
      for (int j = j0; j < j1; ++j) {
        N[j] = 0.0;
        if (grad) dN[j][0] = dN[j][1] = dN[j][2] = 0.0;
      }
      if (screen) {
        // the same distances from the coordinate arrays, in a loop the compiler vectorizes
        double b2[BLOCK];
        const double *xs = nodes.xs, *ys = xs + n, *zs = ys + n;
        for (int j = j0; j < j1; ++j) {
          const double dx = xs[j] - p[0], dy = ys[j] - p[1];
          double r2 = dx * dx + dy * dy;
          if (D == 3) {
            const double dz = zs[j] - p[2];
            r2 += dz * dz;
          }
          b2[j - j0] = r2;
        }
        for (int j = j0; j < j1; ++j) {
          const double r2 = b2[j - j0];
          cand[nc] = j;
          cr2[nc] = r2;
          nc += static_cast<int>(r2 < nodes.rr[j]);
        }
      } else {
        for (int j = j0; j < j1; ++j) {
          const double r2 = dist2<D>(nodes, j, p);
          const double R = nodes.R[j];
          cand[nc] = j;
          cr2[nc] = r2;
          nc += static_cast<int>(r2 < R * R) & static_cast<int>(nodes.vol[j] > 0.0);
        }
      }
      // independent weights: the sqrt latencies overlap across nodes; 1/R from the screening
      // copy takes the division (which shared the sqrt unit) out of the loop
      if (screen) {
        const double *ir = nodes.rr + n;
        for (int t = 0; t < nc; ++t) {
          const int j = cand[t];
          cphi[t] = nodes.vol[j] * kernel_w(std::sqrt(cr2[t]) * ir[j]);
        }
      } else {
        for (int t = 0; t < nc; ++t) {
          const int j = cand[t];
          cphi[t] = nodes.vol[j] * kernel_w(std::sqrt(cr2[t]) * (1.0 / nodes.R[j]));
        }
      }
      for (int t = 0; t < nc; ++t) {
        const double phi = cphi[t];
        if (!(phi > 0.0)) continue;
        const int j = cand[t];
        if (nsup < cap) sup[nsup] = j;
        ++nsup;
        double q[NB];
        q[0] = 1.0;
        for (int k = 0; k < D; ++k) q[k + 1] = (nodes.x[j][k] - p[k]) * ihs;
        N[j] = phi;
        mom.add(phi, q);
        if (grad) {
          // G^T G d for the metric kernel's gradient (d itself when isotropic)
          double d[D], gd[D];
          for (int k = 0; k < D; ++k) d[k] = nodes.x[j][k] - p[k];
          if (nodes.G) {
            const double *g = nodes.G[j];
            double e[D];
            for (int a = 0; a < D; ++a) {
              e[a] = 0.0;
              for (int b = 0; b < D; ++b) e[a] += g[3 * a + b] * d[b];
            }
            for (int b = 0; b < D; ++b) {
              gd[b] = 0.0;
              for (int a = 0; a < D; ++a) gd[b] += g[3 * a + b] * e[a];
            }
          } else {
            for (int k = 0; k < D; ++k) gd[k] = d[k];
          }
          // d phi / d x_k with x the evaluation point: d s / d x_k = -(x_J - x)_k / (r R)
          const double R = nodes.R[j];
          const double r = std::sqrt(cr2[t]);
          const double s = r / R;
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
    }

    mom.store(m);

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
    if (dim == 2) {
      if (dN) return mls_shape_impl<2, true>(p, nodes, hs, N, dN, rcond, rcond_min, sup, cap, nsup);
      return mls_shape_impl<2, false>(p, nodes, hs, N, dN, rcond, rcond_min, sup, cap, nsup);
    }
    if (dN) return mls_shape_impl<3, true>(p, nodes, hs, N, dN, rcond, rcond_min, sup, cap, nsup);
    return mls_shape_impl<3, false>(p, nodes, hs, N, dN, rcond, rcond_min, sup, cap, nsup);
  }

}    // namespace

void mls_screen_copy(MLSNodes &nodes, double *xs, double *rr)
{
  const int n = nodes.n;
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k < 3; ++k) xs[k * n + j] = nodes.x[j][k];
    const double R = nodes.R[j];
    rr[j] = nodes.vol[j] > 0.0 ? R * R : -std::numeric_limits<double>::infinity();
    rr[n + j] = 1.0 / R;
  }
  nodes.xs = xs;
  nodes.rr = rr;
}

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
