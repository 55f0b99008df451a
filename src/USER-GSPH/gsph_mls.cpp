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

#include <Eigen/Dense>

#include <algorithm>
#if defined(__SSE2__) && defined(__GNUC__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#define GSPH_MLS_AVX2 1
#include <immintrin.h>
#endif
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

  // squared distance of node j of the screening copy (xs, ys, zs) from p
  template <int D>
  inline double screen_r2(const double *xs, const double *ys, const double *zs, int j,
                          const double p[3])
  {
    const double dx = xs[j] - p[0], dy = ys[j] - p[1];
    double r2 = dx * dx + dy * dy;
    if (D == 3) {
      const double dz = zs[j] - p[2];
      r2 += dz * dz;
    }
    return r2;
  }

  // index of entry (a, e), a <= e, of an NB x NB upper triangle stored row by row
  template <int NB> inline int triangle_index(int a, int e)
  {
    return a * (2 * NB - a + 1) / 2 + e - a;
  }

  // W independent values that go through the same arithmetic, one per lane: with W = 2 the
  // compiler turns each operation into one SSE2 instruction (sqrt and division are correctly
  // rounded either way, so every lane gets the bits of the scalar code)
  template <int W> struct Lanes {
    double v[W];
  };
  template <int W> inline Lanes<W> operator+(Lanes<W> a, Lanes<W> b)
  {
    for (int l = 0; l < W; ++l) a.v[l] += b.v[l];
    return a;
  }
  template <int W> inline Lanes<W> operator-(Lanes<W> a, Lanes<W> b)
  {
    for (int l = 0; l < W; ++l) a.v[l] -= b.v[l];
    return a;
  }
  template <int W> inline Lanes<W> operator*(Lanes<W> a, Lanes<W> b)
  {
    for (int l = 0; l < W; ++l) a.v[l] *= b.v[l];
    return a;
  }
  template <int W> inline Lanes<W> operator/(Lanes<W> a, Lanes<W> b)
  {
    for (int l = 0; l < W; ++l) a.v[l] /= b.v[l];
    return a;
  }
  template <int W> inline Lanes<W> lanes_of(double x)
  {
    Lanes<W> a;
    for (int l = 0; l < W; ++l) a.v[l] = x;
    return a;
  }
  template <int W> inline Lanes<W> lanes_sqrt(Lanes<W> a)
  {
    for (int l = 0; l < W; ++l) a.v[l] = std::sqrt(a.v[l]);
    return a;
  }
  template <int W> inline Lanes<W> lanes_fabs(Lanes<W> a)
  {
    for (int l = 0; l < W; ++l) a.v[l] = std::fabs(a.v[l]);
    return a;
  }

  template <int W> inline double lane(const Lanes<W> &a, int l)
  {
    return a.v[l];
  }

  // weight ph of a node at both points where it covers them (r2 < R^2, s < 1, ph > 0), else 0
  template <int W> inline Lanes<W> lanes_cover(Lanes<W> ph, Lanes<W> r2, double rr, Lanes<W> s)
  {
    for (int l = 0; l < W; ++l)
      ph.v[l] = (r2.v[l] < rr) & (s.v[l] < 1.0) & (ph.v[l] > 0.0) ? ph.v[l] : 0.0;
    return ph;
  }

#if defined(__SSE2__) && defined(__GNUC__)
  // two lanes as one SSE2 register: GCC does not pair the generic loops by itself
  template <> struct Lanes<2> {
    __m128d v;
  };
  inline Lanes<2> operator+(Lanes<2> a, Lanes<2> b)
  {
    return {_mm_add_pd(a.v, b.v)};
  }
  inline Lanes<2> operator-(Lanes<2> a, Lanes<2> b)
  {
    return {_mm_sub_pd(a.v, b.v)};
  }
  inline Lanes<2> operator*(Lanes<2> a, Lanes<2> b)
  {
    return {_mm_mul_pd(a.v, b.v)};
  }
  inline Lanes<2> operator/(Lanes<2> a, Lanes<2> b)
  {
    return {_mm_div_pd(a.v, b.v)};
  }
  template <> inline Lanes<2> lanes_of<2>(double x)
  {
    return {_mm_set1_pd(x)};
  }
  template <> inline Lanes<2> lanes_sqrt<2>(Lanes<2> a)
  {
    return {_mm_sqrt_pd(a.v)};
  }
  // |x| by clearing the sign bit, as fabs
  template <> inline Lanes<2> lanes_fabs<2>(Lanes<2> a)
  {
    return {_mm_andnot_pd(_mm_set1_pd(-0.0), a.v)};
  }
  template <> inline Lanes<2> lanes_cover<2>(Lanes<2> ph, Lanes<2> r2, double rr, Lanes<2> s)
  {
    const __m128d in = _mm_and_pd(
        _mm_and_pd(_mm_cmplt_pd(r2.v, _mm_set1_pd(rr)), _mm_cmplt_pd(s.v, _mm_set1_pd(1.0))),
        _mm_cmpgt_pd(ph.v, _mm_setzero_pd()));
    return {_mm_and_pd(in, ph.v)};
  }
  inline Lanes<2> lanes_pair(double a, double b)
  {
    return {_mm_set_pd(b, a)};
  }
  inline double lane(const Lanes<2> &a, int l)
  {
    return l == 0 ? _mm_cvtsd_f64(a.v) : _mm_cvtsd_f64(_mm_unpackhi_pd(a.v, a.v));
  }
#else
  inline Lanes<2> lanes_pair(double a, double b)
  {
    return {{a, b}};
  }
#endif

#ifdef GSPH_MLS_AVX2
  // four lanes as one AVX2 register, for the batch of mls_accumulate_avx2 only: compiled for
  // AVX2 without FMA (nothing can be contracted, every lane keeps the scalar bits) and reached
  // only after a run-time check of the CPU
#define GSPH_AVX2 __attribute__((target("avx2")))
  template <> struct Lanes<4> {
    __m256d v;
  };
  GSPH_AVX2 inline Lanes<4> operator+(Lanes<4> a, Lanes<4> b)
  {
    return {_mm256_add_pd(a.v, b.v)};
  }
  GSPH_AVX2 inline Lanes<4> operator-(Lanes<4> a, Lanes<4> b)
  {
    return {_mm256_sub_pd(a.v, b.v)};
  }
  GSPH_AVX2 inline Lanes<4> operator*(Lanes<4> a, Lanes<4> b)
  {
    return {_mm256_mul_pd(a.v, b.v)};
  }
  GSPH_AVX2 inline Lanes<4> operator/(Lanes<4> a, Lanes<4> b)
  {
    return {_mm256_div_pd(a.v, b.v)};
  }
  template <> GSPH_AVX2 inline Lanes<4> lanes_of<4>(double x)
  {
    return {_mm256_set1_pd(x)};
  }
  template <> GSPH_AVX2 inline Lanes<4> lanes_sqrt<4>(Lanes<4> a)
  {
    return {_mm256_sqrt_pd(a.v)};
  }
  template <> GSPH_AVX2 inline Lanes<4> lanes_fabs<4>(Lanes<4> a)
  {
    return {_mm256_andnot_pd(_mm256_set1_pd(-0.0), a.v)};
  }
  GSPH_AVX2 inline double lane(const Lanes<4> &a, int l)
  {
    alignas(32) double v[4];
    _mm256_store_pd(v, a.v);
    return v[l];
  }

  // Left-packing of 4 lanes by a 4-bit mask m: PACK.i[m] lists the selected lanes in order
  // (then lane 0, so packed node indices stay valid), PACK.n[m] counts them
  struct PackTable {
    int i[16][4], n[16];
  };
  constexpr PackTable make_pack_table()
  {
    PackTable t{};
    for (int m = 0; m < 16; ++m) {
      int k = 0;
      for (int l = 0; l < 4; ++l)
        if (m & (1 << l)) t.i[m][k++] = l;
      t.n[m] = k;
      for (; k < 4; ++k) t.i[m][k] = 0;
    }
    return t;
  }
  constexpr PackTable PACK = make_pack_table();

  // (a[j[0]], .., a[j[3]])
  GSPH_AVX2 inline Lanes<4> pick4(const double *a, const int j[4])
  {
    return {_mm256_setr_pd(a[j[0]], a[j[1]], a[j[2]], a[j[3]])};
  }

  // rows r[u] = (a_0[u], .., a_3[u]) -> c[l] = (a_l[0], .., a_l[3])
  GSPH_AVX2 inline void transpose4(const Lanes<4> r[4], Lanes<4> c[4])
  {
    const __m256d t0 = _mm256_unpacklo_pd(r[0].v, r[1].v), t1 = _mm256_unpackhi_pd(r[0].v, r[1].v);
    const __m256d t2 = _mm256_unpacklo_pd(r[2].v, r[3].v), t3 = _mm256_unpackhi_pd(r[2].v, r[3].v);
    c[0].v = _mm256_permute2f128_pd(t0, t2, 0x20);
    c[1].v = _mm256_permute2f128_pd(t1, t3, 0x20);
    c[2].v = _mm256_permute2f128_pd(t0, t2, 0x31);
    c[3].v = _mm256_permute2f128_pd(t1, t3, 0x31);
  }
#endif

  // Upper triangle of the moment matrix M = sum w q q^T (q_0 = 1), held in named scalars so it
  // stays in registers through the node loop (an array went through the stack, with
  // store-forwarding stalls on the vector reloads). add() does m_ab += (w q_a) q_b. T = double,
  // or Lanes<2> (Lanes<4>) for two (four) points at once (a node that does not cover one of
  // them comes with w = 0 in that lane and adds exact zeros: the sums start at +0, so they
  // never become -0 and x + (+-0) = x leaves every bit). w by reference, as in kernel_w_poly.
  template <int D, class T = double> struct Moments;
  template <class T> struct Moments<3, T> {
    T m00 = T(), m01 = T(), m02 = T(), m03 = T(), m11 = T(), m12 = T(), m13 = T(), m22 = T(),
      m23 = T(), m33 = T();
    void add(const T &w, const T q[4])
    {
      m00 = m00 + w;
      m01 = m01 + w * q[1];
      m02 = m02 + w * q[2];
      m03 = m03 + w * q[3];
      const T a = w * q[1], b = w * q[2], c = w * q[3];
      m11 = m11 + a * q[1];
      m12 = m12 + a * q[2];
      m13 = m13 + a * q[3];
      m22 = m22 + b * q[2];
      m23 = m23 + b * q[3];
      m33 = m33 + c * q[3];
    }
    void store(T m[4][4]) const
    {
      m[0][0] = m00, m[0][1] = m01, m[0][2] = m02, m[0][3] = m03;
      m[1][1] = m11, m[1][2] = m12, m[1][3] = m13;
      m[2][2] = m22, m[2][3] = m23, m[3][3] = m33;
    }
  };
  template <class T> struct Moments<2, T> {
    T m00 = T(), m01 = T(), m02 = T(), m11 = T(), m12 = T(), m22 = T();
    void add(const T &w, const T q[3])
    {
      m00 = m00 + w;
      m01 = m01 + w * q[1];
      m02 = m02 + w * q[2];
      const T a = w * q[1], b = w * q[2];
      m11 = m11 + a * q[1];
      m12 = m12 + a * q[2];
      m22 = m22 + b * q[2];
    }
    void store(T m[3][3]) const
    {
      m[0][0] = m00, m[0][1] = m01, m[0][2] = m02;
      m[1][1] = m11, m[1][2] = m12, m[2][2] = m22;
    }
  };

  // Cholesky M = L L^T and the explicit inverse M^-1 = L^-T L^-1, hand-unrolled for the tiny
  // fixed size (Eigen's matrix-RHS solve takes a generic blocked path that dominated the
  // cost). The inverse gives the exact 1-norm condition number, and b = M^-1 e1, c_k are
  // then matrix-vector products. m holds the upper triangle on entry (the lower one is
  // filled in); rc[l] receives rcond of lane l (0 if M is not positive definite, Minv is then
  // meaningless). Shared by the single-point fits (W = 1) and the batched ones (W = 2 or 4
  // matrices at once), so all give the same bits. Branch-free up to the conditioning tests
  // at the end: a non-positive pivot is only recorded (its square root is taken of |d|), and
  // the garbage it makes downstream is discarded.
  template <int NB, int W>
  inline void moment_inverse(Lanes<W> m[NB][NB], Lanes<W> Minv[NB][NB], double rc[W])
  {
    using T = Lanes<W>;
    for (int a = 0; a < NB; ++a)
      for (int e = 0; e < a; ++e) m[a][e] = m[e][a];
    T L[NB][NB], Li[NB][NB], piv[NB];
    for (int j = 0; j < NB; ++j) {
      T d = m[j][j];
      for (int k = 0; k < j; ++k) d = d - L[j][k] * L[j][k];
      piv[j] = d;
      L[j][j] = lanes_sqrt(lanes_fabs(d));    // = sqrt(d) when positive definite
      const T il = lanes_of<W>(1.0) / L[j][j];
      for (int i = j + 1; i < NB; ++i) {
        T v = m[i][j];
        for (int k = 0; k < j; ++k) v = v - L[i][k] * L[j][k];
        L[i][j] = v * il;
      }
    }
    for (int j = 0; j < NB; ++j) {
      Li[j][j] = lanes_of<W>(1.0) / L[j][j];
      for (int i = j + 1; i < NB; ++i) {
        T v = lanes_of<W>(0.0);
        for (int k = j; k < i; ++k) v = v - L[i][k] * Li[k][j];
        Li[i][j] = v / L[i][i];
      }
    }
    for (int a = 0; a < NB; ++a)
      for (int e = a; e < NB; ++e) {
        T v = lanes_of<W>(0.0);
        for (int k = e; k < NB; ++k) v = v + Li[k][a] * Li[k][e];
        Minv[a][e] = Minv[e][a] = v;
      }
    T sm[NB], si[NB];
    for (int e = 0; e < NB; ++e) {
      sm[e] = si[e] = lanes_of<W>(0.0);
      for (int a = 0; a < NB; ++a) {
        sm[e] = sm[e] + lanes_fabs(m[a][e]);
        si[e] = si[e] + lanes_fabs(Minv[a][e]);
      }
    }
    for (int l = 0; l < W; ++l) {
      bool spd = true;
      for (int j = 0; j < NB; ++j) spd = spd && lane(piv[j], l) > 0.0;
      double nm = 0.0, ni = 0.0;
      for (int e = 0; e < NB; ++e) {
        nm = std::max(nm, lane(sm[e], l));
        ni = std::max(ni, lane(si[e], l));
      }
      rc[l] = (spd && nm > 0.0 && ni > 0.0 && std::isfinite(ni)) ? 1.0 / (nm * ni) : 0.0;
    }
  }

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
        for (int j = j0; j < j1; ++j) b2[j - j0] = screen_r2<D>(xs, ys, zs, j, p);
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

    double Minv[NB][NB], rc;
    {
      Lanes<1> ml[NB][NB], mi[NB][NB];
      for (int a = 0; a < NB; ++a)
        for (int e = a; e < NB; ++e) ml[a][e].v[0] = m[a][e];
      moment_inverse<NB, 1>(ml, mi, &rc);
      for (int a = 0; a < NB; ++a)
        for (int e = 0; e < NB; ++e) Minv[a][e] = mi[a][e].v[0];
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

  // status[f] of the batched fits from the number of covering nodes and rcond (set to 0 with
  // too few nodes), as mls_shape_impl; returns the worst
  int batch_status(int np, const int *nsup, int nb, double *rcond, double rcond_min, int *status)
  {
    int worst = MLS_OK;
    for (int f = 0; f < np; ++f) {
      if (nsup[f] < nb) {
        status[f] = MLS_TOO_FEW;
        rcond[f] = 0.0;
      } else
        status[f] = rcond[f] >= rcond_min ? MLS_OK : MLS_ILL_CONDITIONED;
      worst = std::max(worst, status[f]);
    }
    return worst;
  }

  // mls_shape_accumulate for one dimension: the arithmetic of mls_shape_impl<D, false> with
  // the screening copy (see there), restructured for many points on one cloud. Pass 1 screens,
  // weighs and sums the moments of two points at a time and keeps each point's covering nodes
  // (index, weight) instead of zeroing and scattering an N array of all nodes; the small
  // solves then run two points at a time as well; pass 2 adds N_J w into B directly, point by
  // point in the callers' order.
  template <int D>
  int mls_accumulate_impl(int np, const double (*p)[3], const double (*wt)[3],
                          const MLSNodes &nodes, double hs, double (*B)[3], int *status,
                          double *rcond, double rcond_min, MLSBatchWork &w)
  {
    static constexpr int NB = D + 1;
    const int n = nodes.n;
    const double ihs = 1.0 / hs;
    if ((int) w.d2.size() < n) {
      w.d2.resize(n);
      w.d2b.resize(n);
      w.phi.resize(n);
      w.phib.resize(n);
      w.cand.resize(n);
      w.dmn.resize(n);
    }
    const std::size_t cap = static_cast<std::size_t>(np) * n;
    if (w.sj.size() < cap) {
      w.sj.resize(cap);
      w.sphi.resize(cap);
    }
    if ((int) w.nsup.size() < np) w.nsup.resize(np);
    if ((int) w.b.size() < NB * np) w.b.resize(NB * np);
    if ((int) w.mom.size() < NB * (NB + 1) / 2 * np) w.mom.resize(NB * (NB + 1) / 2 * np);
    double *d2a = w.d2.data(), *d2b = w.d2b.data(), *pha = w.phi.data(), *phb = w.phib.data();
    int *cand = w.cand.data();
    double *dmn = w.dmn.data();
    const double *xs = nodes.xs, *ys = xs + n, *zs = ys + n;
    const double *rr = nodes.rr, *ir = nodes.rr + n;

    // Points go in pairs, each with its nearest unpaired successor (faces that meet at a
    // corner of the cell share most of their nodes): one screen, one weight loop and one
    // moment loop over the nodes that cover either point serve both, two lanes at a time.
    // Every point keeps its own list of covering nodes (in index order, as mls_shape).
    std::vector<int> &pairs = w.pairs;
    pairs.clear();
    w.used.assign(np, 0);
    for (int f = 0; f < np; ++f) {
      if (w.used[f]) continue;
      int g = f;
      double best = std::numeric_limits<double>::infinity();
      for (int h = f + 1; h < np; ++h) {
        if (w.used[h]) continue;
        double r2 = 0.0;
        for (int k = 0; k < D; ++k) r2 += (p[h][k] - p[f][k]) * (p[h][k] - p[f][k]);
        if (r2 < best) best = r2, g = h;
      }
      w.used[f] = w.used[g] = 1;
      pairs.push_back(f);
      pairs.push_back(g);
    }

    // pass 1: covering nodes, their weights and the moments of every point
    const int npair = (int) pairs.size() / 2;
    for (int ip = 0; ip < npair; ++ip) {
      const int f = pairs[2 * ip], g = pairs[2 * ip + 1];
      // the points in locals: the stores below could alias p as far as the compiler knows
      const double pf[3] = {p[f][0], p[f][1], p[f][2]}, pg[3] = {p[g][0], p[g][1], p[g][2]};
      for (int j = 0; j < n; ++j) d2a[j] = screen_r2<D>(xs, ys, zs, j, pf);
      for (int j = 0; j < n; ++j) {
        const double r2 = screen_r2<D>(xs, ys, zs, j, pg);
        d2b[j] = r2;
        dmn[j] = d2a[j] < r2 ? d2a[j] : r2;    // j covers either point if dmn < R^2
      }
      int nc = 0;
      for (int j = 0; j < n; ++j) {
        cand[nc] = j;
        nc += static_cast<int>(dmn[j] < rr[j]);
      }
      // weights V_J kernel_w(s) at both points, 0 where the node does not cover one (kernel_w's
      // polynomial without its branches; a weight that rounds to <= 0 is dropped as there)
      for (int t = 0; t < nc; ++t) {
        const int j = cand[t];
        const Lanes<2> r2 = lanes_pair(d2a[j], d2b[j]);
        const Lanes<2> sv = lanes_sqrt(r2) * lanes_of<2>(ir[j]);
        const Lanes<2> wk = kernel_w_poly(sv, lanes_of<2>);
        const Lanes<2> ph = lanes_cover(lanes_of<2>(nodes.vol[j]) * wk, r2, rr[j], sv);
        pha[t] = lane(ph, 0);
        phb[t] = lane(ph, 1);
      }
      Moments<D, Lanes<2>> mom;
      int *sja = w.sj.data() + static_cast<std::size_t>(f) * n;
      int *sjb = w.sj.data() + static_cast<std::size_t>(g) * n;
      double *spa = w.sphi.data() + static_cast<std::size_t>(f) * n;
      double *spb = w.sphi.data() + static_cast<std::size_t>(g) * n;
      const Lanes<2> ihs2 = lanes_of<2>(ihs);
      int nsa = 0, nsb = 0;
      for (int t = 0; t < nc; ++t) {
        const int j = cand[t];
        const Lanes<2> phi = lanes_pair(pha[t], phb[t]);
        Lanes<2> q[NB];
        q[0] = lanes_of<2>(1.0);
        for (int k = 0; k < D; ++k)
          q[k + 1] = (lanes_of<2>(nodes.x[j][k]) - lanes_pair(pf[k], pg[k])) * ihs2;
        mom.add(phi, q);
        sja[nsa] = j;
        spa[nsa] = pha[t];
        nsa += static_cast<int>(pha[t] > 0.0);
        sjb[nsb] = j;
        spb[nsb] = phb[t];
        nsb += static_cast<int>(phb[t] > 0.0);
      }
      w.nsup[f] = nsa;
      w.nsup[g] = nsb;
      Lanes<2> m[NB][NB];
      mom.store(m);
      for (int a = 0; a < NB; ++a)
        for (int e = a; e < NB; ++e) {
          const int u = triangle_index<NB>(a, e);
          w.mom[u * np + f] = lane(m[a][e], 0);
          w.mom[u * np + g] = lane(m[a][e], 1);
        }
    }

    // the solves, two matrices at a time (Lanes<2>); an odd last point is paired with itself
    const double *mo = w.mom.data();
    double *bv = w.b.data();
    for (int f = 0; f < np; f += 2) {
      const int g = std::min(f + 1, np - 1);
      Lanes<2> m[NB][NB], Minv[NB][NB];
      double rc[2];
      for (int a = 0; a < NB; ++a)
        for (int e = a; e < NB; ++e) {
          const int u = triangle_index<NB>(a, e);
          m[a][e] = lanes_pair(mo[u * np + f], mo[u * np + g]);
        }
      moment_inverse<NB, 2>(m, Minv, rc);
      rcond[f] = rc[0];
      rcond[g] = rc[1];
      for (int a = 0; a < NB; ++a) {
        bv[a * np + f] = lane(Minv[a][0], 0);
        bv[a * np + g] = lane(Minv[a][0], 1);
      }
    }
    const int worst = batch_status(np, w.nsup.data(), NB, rcond, rcond_min, status);
    if (worst != MLS_OK) return worst;

    // pass 2: B_J += N_J w with N_J = phi_J b . q_J, points in order
    for (int f = 0; f < np; ++f) {
      const double *pf = p[f], *wf = wt[f];
      double b[NB];
      for (int a = 0; a < NB; ++a) b[a] = bv[a * np + f];
      const int *sj = w.sj.data() + static_cast<std::size_t>(f) * n;
      const double *sphi = w.sphi.data() + static_cast<std::size_t>(f) * n;
      const int ns = w.nsup[f];
      for (int t = 0; t < ns; ++t) {
        const int j = sj[t];
        double q[NB];
        q[0] = 1.0;
        for (int k = 0; k < D; ++k) q[k + 1] = (nodes.x[j][k] - pf[k]) * ihs;
        double bq = 0.0;
        for (int a = 0; a < NB; ++a) bq += b[a] * q[a];
        const double Nj = sphi[t] * bq;
        B[j][0] += Nj * wf[0];
        B[j][1] += Nj * wf[1];
        B[j][2] += Nj * wf[2];
      }
    }
    return MLS_OK;
  }

#ifdef GSPH_MLS_AVX2
  // mls_accumulate_impl for CPUs with AVX2, four points (one per lane) at a time. The lanes
  // need not share nodes: each lane runs its own list of covering nodes in index order, the
  // shorter lists of a group padded with zero weights (which add exact zeros, see Moments), so
  // each point gets the sums of mls_shape, and no work goes to nodes that cover only another
  // point of the group. Per group: a branch-free screen packs each point's node indices (r^2 <
  // R^2), one loop then takes the weights, basis values and moments of the four lists at once,
  // the four solves run together, and N_J = phi_J b . q_J goes to a list per point that pass 2
  // adds into B point by point, in the callers' order.
  // Lists have stride S (n rounded up to 4, plus 4 for the full-register stores past their
  // end): J and Nl hold a list per point; grp holds phi and q_1..q_D of the current group,
  // (D + 1) * 4 values per step; nl and ns hold the screened and covering counts per point.
  template <int D>
  GSPH_AVX2 __attribute__((flatten)) int
  mls_accumulate_avx2(int np, const double (*p)[3], const double (*wt)[3], const MLSNodes &nodes,
                      double hs, double (*B)[3], int *status, double *rcond, double rcond_min,
                      int S, int *J, double *Nl, double *grp, int *nl, int *ns, int *ord)
  {
    static constexpr int NB = D + 1;
    const int n = nodes.n;
    const double ihs = 1.0 / hs;
    const double *xs = nodes.xs, *ys = xs + n, *zs = ys + n;
    const double *rr = nodes.rr, *ir = nodes.rr + n, *vol = nodes.vol;
    const double *src[3] = {xs, ys, zs};
    const Lanes<4> ihs4 = lanes_of<4>(ihs), zero = lanes_of<4>(0.0);
    // the last partial block of nodes is read with a mask (zeros: r^2 < 0 selects nothing)
    const __m256i tailmask =
        _mm256_cmpgt_epi64(_mm256_set1_epi64x(n & 3), _mm256_setr_epi64x(0, 1, 2, 3));

    // screen, four points and node blocks of 4 at a time: r^2 as screen_r2; output pointers
    // rather than counts (GCC packs an int[4] of counts into two registers)
    for (int f0 = 0; f0 < np; f0 += 4) {
      const int nf = std::min(4, np - f0);
      Lanes<4> pc[4][D];
      int *jp[4];
      for (int l = 0; l < nf; ++l) {
        jp[l] = J + static_cast<std::size_t>(f0 + l) * S;
        for (int k = 0; k < D; ++k) pc[l][k] = lanes_of<4>(p[f0 + l][k]);
      }
      for (int j0 = 0; j0 < n; j0 += 4) {
        Lanes<4> x[D], r;
        if (j0 + 4 <= n) {
          for (int k = 0; k < D; ++k) x[k].v = _mm256_loadu_pd(src[k] + j0);
          r.v = _mm256_loadu_pd(rr + j0);
        } else {
          for (int k = 0; k < D; ++k) x[k].v = _mm256_maskload_pd(src[k] + j0, tailmask);
          r.v = _mm256_maskload_pd(rr + j0, tailmask);
        }
        const __m128i jb = _mm_set1_epi32(j0);
        for (int l = 0; l < nf; ++l) {
          Lanes<4> d[D];
          for (int k = 0; k < D; ++k) d[k] = x[k] - pc[l][k];
          Lanes<4> r2 = d[0] * d[0] + d[1] * d[1];
          if (D == 3) r2 = r2 + d[2] * d[2];
          const int m = _mm256_movemask_pd(_mm256_cmp_pd(r2.v, r.v, _CMP_LT_OQ));
          _mm_storeu_si128(
              reinterpret_cast<__m128i *>(jp[l]),
              _mm_add_epi32(jb, _mm_loadu_si128(reinterpret_cast<const __m128i *>(PACK.i[m]))));
          jp[l] += PACK.n[m];
        }
      }
      for (int l = 0; l < nf; ++l)
        nl[f0 + l] = static_cast<int>(jp[l] - (J + static_cast<std::size_t>(f0 + l) * S));
    }
    // groups of four points with lists of similar length (less padding): by length, longest
    // first
    for (int i = 0; i < np; ++i) {
      int h = i;
      for (; h > 0 && nl[ord[h - 1]] < nl[i]; --h) ord[h] = ord[h - 1];
      ord[h] = i;
    }

    for (int g0 = 0; g0 < np; g0 += 4) {
      const int nf = std::min(4, np - g0);
      // a missing point of the last group repeats the first (its results are not kept)
      int fl[4], *jl[4], c[4];
      for (int l = 0; l < 4; ++l) {
        const int f = ord[g0 + (l < nf ? l : 0)];
        fl[l] = f;
        jl[l] = J + static_cast<std::size_t>(f) * S;
        c[l] = nl[f];
      }
      int longest = 0;
      for (int l = 0; l < 4; ++l) longest = std::max(longest, c[l]);
      longest = (longest + 3) & ~3;
      // the lists padded to the longest with node 0 (finite q, weight 0 below)
      for (int l = 0; l < nf; ++l)
        for (int t = c[l]; t < longest; t += 4)
          _mm_storeu_si128(reinterpret_cast<__m128i *>(jl[l] + t), _mm_setzero_si128());

      // weights V_J kernel_w(s) as in mls_accumulate_impl (0 past the end of a list and where
      // the weight rounds to <= 0), q_k = (x_J - p)_k / hs, and the moments of the four lists,
      // node data loaded one by one (faster than gathers)
      const __m256i cv = _mm256_setr_epi64x(c[0], c[1], c[2], c[3]);
      Lanes<4> pv[D];
      for (int k = 0; k < D; ++k)
        pv[k].v = _mm256_setr_pd(p[fl[0]][k], p[fl[1]][k], p[fl[2]][k], p[fl[3]][k]);
      Moments<D, Lanes<4>> mom;
      __m256i cnt = _mm256_setzero_si256();
      for (int t = 0; t < longest; ++t) {
        const int j[4] = {jl[0][t], jl[1][t], jl[2][t], jl[3][t]};
        const __m256d valid = _mm256_castsi256_pd(_mm256_cmpgt_epi64(cv, _mm256_set1_epi64x(t)));
        Lanes<4> q[NB];
        q[0] = lanes_of<4>(1.0);
        Lanes<4> d[D];
        for (int k = 0; k < D; ++k) d[k] = pick4(src[k], j) - pv[k];
        Lanes<4> r2 = d[0] * d[0] + d[1] * d[1];
        if (D == 3) r2 = r2 + d[2] * d[2];
        const Lanes<4> sv = lanes_sqrt(r2) * pick4(ir, j);
        const Lanes<4> phv = pick4(vol, j) * kernel_w_poly(sv, lanes_of<4>);
        const __m256d in =
            _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(sv.v, _mm256_set1_pd(1.0), _CMP_LT_OQ),
                                        _mm256_cmp_pd(phv.v, zero.v, _CMP_GT_OQ)),
                          valid);
        const Lanes<4> ph{_mm256_and_pd(in, phv.v)};
        cnt = _mm256_sub_epi64(cnt, _mm256_castpd_si256(in));
        for (int k = 0; k < D; ++k) q[k + 1] = d[k] * ihs4;
        mom.add(ph, q);
        double *e = grp + static_cast<std::size_t>(t) * (4 * NB);
        _mm256_storeu_pd(e, ph.v);
        for (int k = 0; k < D; ++k) _mm256_storeu_pd(e + 4 * (k + 1), q[k + 1].v);
      }
      alignas(32) long long cn[4];
      _mm256_store_si256(reinterpret_cast<__m256i *>(cn), cnt);

      Lanes<4> m[NB][NB], Minv[NB][NB];
      double rc[4];
      mom.store(m);
      moment_inverse<NB, 4>(m, Minv, rc);

      // N_J = phi_J b . q_J as pass 2 of mls_accumulate_impl, four steps at a time, transposed
      // into the lists of the points
      for (int t = 0; t < longest; t += 4) {
        Lanes<4> Nv[4];
        for (int u = 0; u < 4; ++u) {
          const double *e = grp + static_cast<std::size_t>(t + u) * (4 * NB);
          Lanes<4> q[NB];
          q[0] = lanes_of<4>(1.0);
          for (int k = 0; k < D; ++k) q[k + 1].v = _mm256_loadu_pd(e + 4 * (k + 1));
          Lanes<4> bq = zero;
          for (int a = 0; a < NB; ++a) bq = bq + Minv[a][0] * q[a];
          Nv[u] = Lanes<4>{_mm256_loadu_pd(e)} * bq;
        }
        Lanes<4> Nt[4];
        transpose4(Nv, Nt);
        for (int l = 0; l < nf; ++l)
          _mm256_storeu_pd(Nl + static_cast<std::size_t>(fl[l]) * S + t, Nt[l].v);
      }
      for (int l = 0; l < nf; ++l) {
        const int f = fl[l];
        rcond[f] = rc[l];
        ns[f] = static_cast<int>(cn[l]);
        if (ns[f] == c[l]) continue;
        // rare: nodes of zero weight leave the list
        int *jf = jl[l];
        double *Nf = Nl + static_cast<std::size_t>(f) * S;
        int k2 = 0;
        for (int t = 0; t < c[l]; ++t)
          if (grp[static_cast<std::size_t>(t) * (4 * NB) + l] > 0.0) {
            jf[k2] = jf[t];
            Nf[k2++] = Nf[t];
          }
      }
    }

    const int worst = batch_status(np, ns, NB, rcond, rcond_min, status);
    if (worst != MLS_OK) return worst;

    // pass 2: B_J += N_J w, points in order (x and y in one register)
    for (int f = 0; f < np; ++f) {
      const __m128d wxy = _mm_loadu_pd(wt[f]);
      const double wz = wt[f][2];
      const int *jf = J + static_cast<std::size_t>(f) * S;
      const double *Nf = Nl + static_cast<std::size_t>(f) * S;
      for (int t = 0; t < ns[f]; ++t) {
        double *Bj = B[jf[t]];
        const double Nj = Nf[t];
        _mm_storeu_pd(Bj, _mm_add_pd(_mm_loadu_pd(Bj), _mm_mul_pd(_mm_set1_pd(Nj), wxy)));
        Bj[2] += Nj * wz;
      }
    }
    return MLS_OK;
  }

  bool avx2_allowed = true;    // see mls_accumulate_simd

  // the AVX2 batch when the CPU has it (checked once) and the tests allow it
  bool avx2_batch()
  {
    static const bool has = __builtin_cpu_supports("avx2");
    return has && avx2_allowed;
  }

  // sizes the buffers of mls_accumulate_avx2 (outside it: flatten would inline the vector code)
  template <int D>
  int mls_accumulate_vec(int np, const double (*p)[3], const double (*wt)[3], const MLSNodes &nodes,
                         double hs, double (*B)[3], int *status, double *rcond, double rcond_min,
                         MLSBatchWork &w)
  {
    const int n = nodes.n;
    const int S = ((n + 3) & ~3) + 4;
    const std::size_t cap = static_cast<std::size_t>(np) * S;
    if (w.sj.size() < cap) {
      w.sj.resize(cap);
      w.sphi.resize(cap);
    }
    if (w.grp.size() < static_cast<std::size_t>(4 * (D + 1) * S)) w.grp.resize(4 * (D + 1) * S);
    if ((int) w.nsup.size() < np) w.nsup.resize(np);
    if ((int) w.nlist.size() < 2 * np) w.nlist.resize(2 * np);
    return mls_accumulate_avx2<D>(np, p, wt, nodes, hs, B, status, rcond, rcond_min, S, w.sj.data(),
                                  w.sphi.data(), w.grp.data(), w.nlist.data(), w.nsup.data(),
                                  w.nlist.data() + np);
  }
#endif

  // Shape values with the complete quadratic basis (mls_shape_quadratic), for the
  // stabilization only: its deviation d_I = x_I - sum_J N_J(X_I) x_J then vanishes for every
  // quadratic displacement field, so the penalty leaves smooth bending and barrelling alone to
  // O(h^3) instead of O(h^2) with the linear basis, and acts on the rough patterns.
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
      const double r2 = dist2<D>(nodes, j, p);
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

int mls_shape_accumulate(int dim, int np, const double (*p)[3], const double (*wt)[3],
                         const MLSNodes &nodes, double hs, double (*B)[3], int *status,
                         double *rcond, double rcond_min, MLSBatchWork &work)
{
#ifdef GSPH_MLS_AVX2
  if (avx2_batch()) {
    if (dim == 2)
      return mls_accumulate_vec<2>(np, p, wt, nodes, hs, B, status, rcond, rcond_min, work);
    return mls_accumulate_vec<3>(np, p, wt, nodes, hs, B, status, rcond, rcond_min, work);
  }
#endif
  if (dim == 2)
    return mls_accumulate_impl<2>(np, p, wt, nodes, hs, B, status, rcond, rcond_min, work);
  return mls_accumulate_impl<3>(np, p, wt, nodes, hs, B, status, rcond, rcond_min, work);
}

int mls_shape_quadratic(int dim, const double p[3], const MLSNodes &nodes, double hs, double *N,
                        double *rcond, double rcond_min)
{
  if (dim == 2) return quadratic_impl<2>(p, nodes, hs, N, rcond, rcond_min);
  return quadratic_impl<3>(p, nodes, hs, N, rcond, rcond_min);
}

bool mls_accumulate_simd(bool enable)
{
#ifdef GSPH_MLS_AVX2
  const bool was = avx2_allowed;
  avx2_allowed = enable;
  return was;
#else
  (void) enable;
  return false;
#endif
}

}    // namespace GSPH
