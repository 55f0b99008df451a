/* ----------------------------------------------------------------------
   GSPH constitutive models: St. Venant-Kirchhoff, neo-Hookean, and Hencky
   hyperelastic-plastic von Mises models (linear hardening, Johnson-Cook).
------------------------------------------------------------------------- */

#include "gsph_material.h"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace GSPH {

namespace {

  using Mat3 = Eigen::Matrix3d;
  using Vec3 = Eigen::Vector3d;
  using RowMat3Map = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;

  static constexpr double kSqrt6 = 2.449489742783178098;
  // a trial state counts as plastic only beyond this relative overshoot of the yield
  // surface: a state on the surface that is merely rotated must not creep plastically
  static constexpr double kYieldTol = 1e-12;
  // scalar return mapping: residual relative to q_trial, bracket relative width, iterations
  static constexpr double kReturnTol = 1e-13;
  static constexpr double kBracketTol = 4e-16;
  static constexpr int kMaxReturnIter = 100;
  // eigenpairs of computeDirect are repaired when two eigenvalues are closer than this
  // fraction of the spread (its error there is ~1e-16 / fraction)
  static constexpr double kEigRepairGap = 1e-2;
  static constexpr double kDefaultChi = 0.9;
  static constexpr double kDefaultEps0 = 1.0;

  inline Mat3 load_F(const double *a)
  {
    return RowMat3Map(a);
  }

  inline Mat3 load_sym(const double *h)
  {
    Mat3 m;
    m << h[0], h[3], h[4], h[3], h[1], h[5], h[4], h[5], h[2];
    return m;
  }

  inline void store_sym(const Mat3 &m, double *h)
  {
    h[0] = m(0, 0);
    h[1] = m(1, 1);
    h[2] = m(2, 2);
    h[3] = m(0, 1);
    h[4] = m(0, 2);
    h[5] = m(1, 2);
  }

  inline void zero6(double *s)
  {
    for (int i = 0; i < 6; ++i) s[i] = 0.0;
  }

  // positive and finite (NaN fails)
  inline bool valid_det(double J)
  {
    return J > 0.0 && J < std::numeric_limits<double>::infinity();
  }

  // det(I + A) - 1 without the cancellation of forming I + A (small strains)
  inline double det_m1(const Mat3 &A)
  {
    const double tr = A.trace();
    const double trAA = A.cwiseProduct(A.transpose()).sum();
    return tr + 0.5 * (tr * tr - trAA) + A.determinant();
  }

  // b - I pushed forward by f = F_new F_old^-1 = I + g:
  // f (I + bm) f^T - I = f bm f^T + g + g^T + g g^T, exact in symmetry
  inline Mat3 push_forward(const Mat3 &bm, const Mat3 &g)
  {
    const Mat3 fb = bm + g * bm;
    const Mat3 r = fb + fb * g.transpose() + g + g.transpose() + g * g.transpose();
    return 0.5 * (r + r.transpose());
  }

  // g = F_new F_old^-1 - I, formed from the difference so small increments keep their digits
  inline Mat3 increment(const Mat3 &Fn, const Mat3 &Fo)
  {
    return (Fn - Fo) * Fo.inverse();
  }

  // A = V diag(d) V^T for symmetric A. computeDirect (closed form, shifted and scaled by the
  // deviator) is fast, but near a double eigenvalue (every uniaxial state) the close pair loses
  // about half its digits and its vectors are orthogonal only to ~1e-8. The third eigenvalue
  // is always well separated (one of the two gaps is at least half the spread), so its vector
  // is accurate: keep it, orthonormalise the other two against it and diagonalise A on their
  // plane exactly with one Jacobi rotation. Result: backward stable, |V D V^T - A| ~ eps |A|.
  inline void sym_eig(const Mat3 &A, Vec3 &d, Mat3 &V)
  {
    Eigen::SelfAdjointEigenSolver<Mat3> es;
    es.computeDirect(A);
    const Vec3 &ev = es.eigenvalues();
    const Mat3 &W = es.eigenvectors();
    const double gap_lo = ev(1) - ev(0), gap_hi = ev(2) - ev(1);
    // errors grow like eps / (relative gap): clean separation needs no repair
    if (std::min(gap_lo, gap_hi) > kEigRepairGap * (gap_lo + gap_hi)) {
      d = ev;
      V = W;
      return;
    }
    const int k = gap_hi > gap_lo ? 2 : 0;    // most distinct eigenvalue
    const Vec3 a = W.col(k);
    const Vec3 b = (W.col(1) - a.dot(W.col(1)) * a).normalized();
    const Vec3 c = a.cross(b);
    const Vec3 Ab = A * b, Ac = A * c;
    const double dbb = b.dot(Ab), dcc = c.dot(Ac), dbc = b.dot(Ac);
    double tb = 0.0;    // tan of the rotation angle in the (b, c) plane
    if (dbc != 0.0) {
      const double theta = 0.5 * (dcc - dbb) / dbc;
      tb = 1.0 / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
      if (theta < 0.0) tb = -tb;
    }
    const double cs = 1.0 / std::sqrt(tb * tb + 1.0), sn = tb * cs;
    V.col(0) = a;
    V.col(1) = cs * b - sn * c;
    V.col(2) = sn * b + cs * c;
    d = Vec3(a.dot(A * a), dbb - tb * dbc, dcc + tb * dbc);
  }

  // Below this |b_e - I| (every metal: elastic strains ~1e-3) log and exp are power series
  // of the matrix itself, without eigenvectors (the closed-form eigensolver with its
  // trigonometry was a tenth of a Taylor bar step). Every matrix in a series is a polynomial
  // in one symmetric matrix, so all of them commute and their products are symmetric: six
  // components each (Sym, order xx yy zz xy xz yz).
  static constexpr double kSeriesNorm = 0.03;

  struct Sym {
    double xx, yy, zz, xy, xz, yz;
  };

  inline Sym to_sym(const Mat3 &m)
  {
    return {m(0, 0),
            m(1, 1),
            m(2, 2),
            0.5 * (m(0, 1) + m(1, 0)),
            0.5 * (m(0, 2) + m(2, 0)),
            0.5 * (m(1, 2) + m(2, 1))};
  }

  inline Mat3 to_mat(const Sym &a)
  {
    Mat3 m;
    m << a.xx, a.xy, a.xz, a.xy, a.yy, a.yz, a.xz, a.yz, a.zz;
    return m;
  }

  // A B for commuting symmetric A, B (then A B is symmetric: its upper triangle)
  inline Sym mul_commuting(const Sym &a, const Sym &b)
  {
    return {a.xx * b.xx + a.xy * b.xy + a.xz * b.xz, a.xy * b.xy + a.yy * b.yy + a.yz * b.yz,
            a.xz * b.xz + a.yz * b.yz + a.zz * b.zz, a.xx * b.xy + a.xy * b.yy + a.xz * b.yz,
            a.xx * b.xz + a.xy * b.yz + a.xz * b.zz, a.xy * b.xz + a.yy * b.yz + a.yz * b.zz};
  }

  // c I + A B
  inline Sym shift_mul(double c, const Sym &a, const Sym &b)
  {
    Sym r = mul_commuting(a, b);
    r.xx += c;
    r.yy += c;
    r.zz += c;
    return r;
  }

  // log(I + A), |A|_F < kSeriesNorm: 2 atanh(Z), Z = A (2I + A)^-1 (|Z| ~ |A|/2), through
  // Z^11: the first term left out is below |Z|^12 / 13 < 1e-23 |Z|
  inline Mat3 log1p_series(const Mat3 &Am)
  {
    const Sym a = to_sym(Am);
    // (2I + A)^-1 by cofactors (symmetric)
    const double m00 = 2.0 + a.xx, m11 = 2.0 + a.yy, m22 = 2.0 + a.zz;
    const double c00 = m11 * m22 - a.yz * a.yz, c11 = m00 * m22 - a.xz * a.xz,
                 c22 = m00 * m11 - a.xy * a.xy, c01 = a.xz * a.yz - a.xy * m22,
                 c02 = a.xy * a.yz - a.xz * m11, c12 = a.xy * a.xz - m00 * a.yz;
    const double idet = 1.0 / (m00 * c00 + a.xy * c01 + a.xz * c02);
    const Sym inv = {c00 * idet, c11 * idet, c22 * idet, c01 * idet, c02 * idet, c12 * idet};
    const Sym z = mul_commuting(a, inv), z2 = mul_commuting(z, z);
    // Horner in Z^2: 1 + Z^2/3 + Z^4/5 + ... + Z^10/11
    Sym h = {1.0 / 11.0, 1.0 / 11.0, 1.0 / 11.0, 0.0, 0.0, 0.0};
    for (int k = 9; k >= 1; k -= 2) h = shift_mul(1.0 / k, z2, h);
    Sym r = mul_commuting(z, h);
    return 2.0 * to_mat(r);
  }

  // exp(A) - I, |A|_F < kSeriesNorm, through A^9 (left out: < |A|^10 / 10! ~ 1e-22 |A|):
  // A (I + A/2 (I + A/3 (... (I + A/9))))
  inline Mat3 expm1_series(const Mat3 &Am)
  {
    const Sym a = to_sym(Am);
    Sym h = {1.0, 1.0, 1.0, 0.0, 0.0, 0.0};
    for (int k = 9; k >= 2; --k) {
      const Sym s = {a.xx / k, a.yy / k, a.zz / k, a.xy / k, a.xz / k, a.yz / k};
      h = shift_mul(1.0, s, h);
    }
    return to_mat(mul_commuting(a, h));
  }

  // V diag(w) V^T into 6 comps
  inline void store_spectral(const Mat3 &V, const Vec3 &w, double *s)
  {
    s[0] = V(0, 0) * V(0, 0) * w(0) + V(0, 1) * V(0, 1) * w(1) + V(0, 2) * V(0, 2) * w(2);
    s[1] = V(1, 0) * V(1, 0) * w(0) + V(1, 1) * V(1, 1) * w(1) + V(1, 2) * V(1, 2) * w(2);
    s[2] = V(2, 0) * V(2, 0) * w(0) + V(2, 1) * V(2, 1) * w(1) + V(2, 2) * V(2, 2) * w(2);
    s[3] = V(0, 0) * V(1, 0) * w(0) + V(0, 1) * V(1, 1) * w(1) + V(0, 2) * V(1, 2) * w(2);
    s[4] = V(0, 0) * V(2, 0) * w(0) + V(0, 1) * V(2, 1) * w(1) + V(0, 2) * V(2, 2) * w(2);
    s[5] = V(1, 0) * V(2, 0) * w(0) + V(1, 1) * V(2, 1) * w(1) + V(1, 2) * V(2, 2) * w(2);
  }

  /* ----------------------------------------------------------------------
     hyperelastic laws in terms of bm = b - I and ln J: Kirchhoff stress and energy
  ------------------------------------------------------------------------- */

  // St. Venant-Kirchhoff: tau = F S F^T = lambda trE b + 2 mu F E F^T with
  // trE = tr(bm)/2 and 2 F E F^T = b bm = bm + bm^2; E:E = tr(bm^2)/4
  struct SVKLaw {
    static constexpr const char *kName = "linear";
    static void kirchhoff(const Mat3 &bm, double /*lnJ*/, double lam, double mu, Mat3 &tau,
                          double &psi)
    {
      const double trE = 0.5 * bm.trace();
      const Mat3 bm2 = bm * bm;
      tau = lam * trE * (Mat3::Identity() + bm) + mu * (bm + bm2);
      psi = 0.5 * lam * trE * trE + 0.25 * mu * bm2.trace();
    }
  };

  // compressible neo-Hookean: tau = mu (b - I) + lambda lnJ I,
  // psi = mu/2 (I1 - 3) - mu lnJ + lambda/2 lnJ^2
  struct NeoHookeanLaw {
    static constexpr const char *kName = "neohookean";
    static void kirchhoff(const Mat3 &bm, double lnJ, double lam, double mu, Mat3 &tau, double &psi)
    {
      tau = mu * bm;
      tau.diagonal().array() += lam * lnJ;
      psi = 0.5 * mu * bm.trace() - mu * lnJ + 0.5 * lam * lnJ * lnJ;
    }
  };

  template <class Law, bool Incremental> class ElasticMaterial final : public Material {
   public:
    ElasticMaterial(double K, double G) : K_(K), G_(G), lam_(K - 2.0 * G / 3.0) {}
    const char *name() const override { return Law::kName; }
    int nhistory() const override { return Incremental ? 6 : 0; }
    double bulk_modulus() const override { return K_; }
    double shear_modulus() const override { return G_; }

    int update(int n, const double (*F_new)[9], const double (*F_old)[9], double /*dt*/, double *h,
               double * /*eps_p*/, double *eps_p_rate, double * /*temperature*/, double (*sigma)[6],
               double *psi, double *dwp) const override
    {
      int bad = -1;
      for (int k = 0; k < n; ++k) {
        if (eps_p_rate) eps_p_rate[k] = 0.0;
        if (dwp) dwp[k] = 0.0;
        const Mat3 Fn = load_F(F_new[k]);
        const double J = Fn.determinant();
        Mat3 bm;
        double lnJ;
        if (Incremental) {
          const Mat3 Fo = load_F(F_old[k]);
          if (!valid_det(J) || !valid_det(Fo.determinant())) {
            if (bad < 0) bad = k;
            zero6(sigma[k]);
            if (psi) psi[k] = 0.0;
            continue;
          }
          double *hk = h + 6 * k;
          bm = push_forward(load_sym(hk), increment(Fn, Fo));
          store_sym(bm, hk);
          // J from b itself, so a reset reference does not lose the volume change
          lnJ = 0.5 * std::log1p(det_m1(bm));
        } else {
          if (!valid_det(J)) {
            if (bad < 0) bad = k;
            zero6(sigma[k]);
            if (psi) psi[k] = 0.0;
            continue;
          }
          const Mat3 H = Fn - Mat3::Identity();
          bm = H + H.transpose() + H * H.transpose();
          lnJ = std::log1p(det_m1(H));
        }
        Mat3 tau;
        double e;
        Law::kirchhoff(bm, lnJ, lam_, G_, tau, e);
        store_sym(tau * std::exp(-lnJ), sigma[k]);
        if (psi) psi[k] = e;
      }
      return bad;
    }

   private:
    double K_, G_, lam_;
  };

  /* ----------------------------------------------------------------------
     yield laws for the radial return. return_map() gets the trial von Mises Kirchhoff
     stress q_tr and returns false for an elastic step, else the plastic strain increment
     dep with q_tr - 3G dep = sigma_y(eps_p + dep, ...) and the new temperature.
  ------------------------------------------------------------------------- */

  struct LinearHardeningLaw {
    static constexpr const char *kName = "j2";
    static constexpr bool kUsesT = false;
    double sigma0, H;

    bool return_map(double q_tr, double ep_n, double /*T_n*/, double threeG, double /*dt*/,
                    double &dep, double & /*T_new*/) const
    {
      const double sy = sigma0 + H * ep_n;
      const double phi = q_tr - sy;
      if (!(phi > kYieldTol * sy)) return false;
      dep = phi / (threeG + H);
      return true;
    }
  };

  // Rate: 0 off, 1 (1 + r*)^C, 2 1 + C ln max(r*, 1); r* = (dep/dt)/eps0
  template <int Rate, bool Soften, bool Heat> struct JohnsonCookLaw {
    static constexpr const char *kName = "johnson_cook";
    static constexpr bool kUsesT = Soften || Heat;
    double A, B, n, C, inv_eps0, Tr, inv_Tm_Tr, m, heat_c;    // heat_c = chi / (rho Cp)

    double hardening(double ep, double &dY) const
    {
      if (ep <= 0.0) {
        dY = 0.0;    // unused: the return never evaluates at ep = 0
        return A;
      }
      const double p = std::pow(ep, n);
      dY = n * B * p / ep;
      return A + B * p;
    }

    double rate_factor(double dep, double inv_dt, double &dR) const
    {
      dR = 0.0;
      if (Rate == 0) return 1.0;
      const double k = inv_dt * inv_eps0;
      const double rs = dep * k;
      if (Rate == 1) {
        const double p = std::pow(1.0 + rs, C);
        dR = C * p / (1.0 + rs) * k;
        return p;
      }
      if (rs <= 1.0) return 1.0;
      dR = C / dep;
      return 1.0 + C * std::log(rs);
    }

    double thermal(double T, double &dth) const
    {
      dth = 0.0;
      if (!Soften) return 1.0;
      const double ts = (T - Tr) * inv_Tm_Tr;
      if (ts <= 0.0) return 1.0;
      if (ts >= 1.0) return 0.0;
      const double p = std::pow(ts, m);
      dth = -m * p / ts * inv_Tm_Tr;
      return 1.0 - p;
    }

    bool return_map(double q_tr, double ep_n, double T_n, double threeG, double dt, double &dep,
                    double &T_new) const
    {
      double dY0, dth0;
      const double th0 = thermal(T_n, dth0);
      // rate term is 1 at zero plastic rate: the trial check needs no rate
      const double sy0 = hardening(ep_n, dY0) * th0;
      const double phi = q_tr - sy0;
      if (!(phi > kYieldTol * sy0)) return false;
      const double inv_dt = dt > 0.0 ? 1.0 / dt : 0.0;    // dt <= 0: no rate term

      // r(x) = q_tr - 3G x - sigma_y(x); with heating T(x) = T_n + c (q_tr - 3G x) x, i.e.
      // the heat of the converged flow stress (fully implicit, no staggering)
      auto residual = [&](double x, double &dr) {
        double dY, dR, dth;
        const double Y = hardening(ep_n + x, dY);
        const double R = rate_factor(x, inv_dt, dR);
        double th = 1.0, dthdx = 0.0;
        if (Soften) {
          if (Heat) {
            th = thermal(T_n + heat_c * (q_tr - threeG * x) * x, dth);
            dthdx = dth * heat_c * (q_tr - 2.0 * threeG * x);
          } else {
            th = th0;
          }
        }
        dr = -threeG - (dY * R * th + Y * dR * th + Y * R * dthdx);
        return q_tr - threeG * x - Y * R * th;
      };

      // r(0) = phi > 0 and r(q_tr/3G) = -sigma_y <= 0 bracket the root
      double lo = 0.0, hi = q_tr / threeG;
      double x = phi / (threeG + dY0 * th0);
      // first yield: the hardening slope is infinite at eps_p = 0 (n < 1). The root obeys
      // 3G x <= phi and B x^n th0 <= phi (exactly without heating): start from the tighter
      if (ep_n <= 0.0 && B > 0.0) x = std::min(x, std::pow(phi / (B * th0), 1.0 / n));
      if (!(x > 0.0 && x <= hi)) x = 0.5 * hi;
      for (int it = 0; it < kMaxReturnIter; ++it) {
        double dr;
        const double r = residual(x, dr);
        if (r > 0.0)
          lo = x;
        else
          hi = x;
        if (std::fabs(r) <= kReturnTol * q_tr || hi - lo <= kBracketTol * hi) break;
        double xn = x - r / dr;
        if (!(xn > lo && xn <= hi)) xn = 0.5 * (lo + hi);    // safeguard: bisect
        x = xn;
      }
      dep = x;
      if (Heat) T_new = T_n + heat_c * (q_tr - threeG * x) * x;
      return true;
    }
  };

  template <class Law> class HenckyPlasticMaterial final : public Material {
   public:
    HenckyPlasticMaterial(double K, double G, const Law &law) : K_(K), G_(G), law_(law) {}
    const char *name() const override { return Law::kName; }
    int nhistory() const override { return 6; }
    bool needs_temperature() const override { return Law::kUsesT; }
    bool is_plastic() const override { return true; }
    double bulk_modulus() const override { return K_; }
    double shear_modulus() const override { return G_; }

    int update(int n, const double (*F_new)[9], const double (*F_old)[9], double dt, double *h,
               double *eps_p, double *eps_p_rate, double *temperature, double (*sigma)[6],
               double *psi, double *dwp) const override
    {
      const double K = K_, G = G_;
      int bad = -1;
      for (int k = 0; k < n; ++k) {
        const Mat3 Fn = load_F(F_new[k]);
        const Mat3 Fo = load_F(F_old[k]);
        double *hk = h + 6 * k;
        Vec3 mu;
        Mat3 V;
        bool ok = valid_det(Fn.determinant()) && valid_det(Fo.determinant());
        Mat3 bm;
        bool series = false;
        if (ok) {
          // elastic trial: be_tr = f be_n f^T, kept as be - I
          bm = push_forward(load_sym(hk), increment(Fn, Fo));
          const double nb = bm.norm();
          series = nb < kSeriesNorm;
          if (series) {
            ok = true;
          } else {
            sym_eig(bm, mu, V);
            ok = mu.minCoeff() > -1.0 && mu.allFinite() && std::isfinite(nb);
          }
        }
        if (!ok) {
          if (bad < 0) bad = k;
          zero6(sigma[k]);
          if (psi) psi[k] = 0.0;
          if (dwp) dwp[k] = 0.0;
          eps_p_rate[k] = 0.0;
          continue;
        }
        double *Tk = Law::kUsesT ? &temperature[k] : nullptr;
        double *psik = psi ? &psi[k] : nullptr, *dwpk = dwp ? &dwp[k] : nullptr;
        if (series) {
          // the same update in matrix form: E = log(be)/2, be = exp(2 E)
          const Mat3 E = 0.5 * log1p_series(bm);
          const double theta = E.trace();
          Mat3 dev = E - (theta / 3.0) * Mat3::Identity();
          if (radial_return(theta, dev, dt, eps_p[k], eps_p_rate[k], Tk, psik, dwpk))
            store_sym(expm1_series(2.0 * dev + (2.0 * theta / 3.0) * Mat3::Identity()), hk);
          else
            store_sym(bm, hk);
          const double invJ = std::exp(-theta);
          store_sym((K * theta * Mat3::Identity() + 2.0 * G * dev) * invJ, sigma[k]);
          continue;
        }
        // principal logarithmic elastic strains, volumetric/deviatoric split
        Vec3 e(0.5 * std::log1p(mu(0)), 0.5 * std::log1p(mu(1)), 0.5 * std::log1p(mu(2)));
        const double theta = e.sum();
        Vec3 dev = e.array() - theta / 3.0;
        if (radial_return(theta, dev, dt, eps_p[k], eps_p_rate[k], Tk, psik, dwpk)) {
          const Vec3 ee = dev.array() + theta / 3.0;
          const Vec3 w(std::expm1(2.0 * ee(0)), std::expm1(2.0 * ee(1)), std::expm1(2.0 * ee(2)));
          store_spectral(V, w, hk);    // be = exp(2 ee) in the trial eigenbasis
        } else {
          store_sym(bm, hk);
        }

        // Hencky: principal Kirchhoff stress K theta + 2G dev; Cauchy = tau / J, J = e^theta
        const double invJ = std::exp(-theta);
        const Vec3 s = (K * theta + 2.0 * G * dev.array()) * invJ;
        store_spectral(V, s, sigma[k]);
      }
      return bad;
    }

    // Hencky: tau = J sigma = K theta I + 2G dev(E) with E = log(be) / 2 (plastic flow keeps
    // the volume), so the elastic strain and be follow from the stress in its eigenbasis
    bool history_from_stress(const double F[9], const double sigma[6], double *h) const override
    {
      const double J = load_F(F).determinant();
      if (!valid_det(J)) return false;
      const Mat3 tau = J * load_sym(sigma);
      if (!tau.allFinite()) return false;
      Vec3 t;
      Mat3 V;
      sym_eig(tau, t, V);
      const double p = t.sum() / 3.0, theta = p / K_;
      Vec3 w;
      for (int a = 0; a < 3; ++a) w(a) = std::expm1(2.0 * ((t(a) - p) / (2.0 * G_) + theta / 3.0));
      store_spectral(V, w, h);
      return true;
    }

   private:
    double K_, G_;
    Law law_;

    // Radial return of the logarithmic elastic deviator, given as principal values (Vec3) or
    // as a matrix (series path): the scalar law is the same for both. Updates eps_p, its rate,
    // the temperature (if the law uses it), energy density and plastic work; true if plastic.
    template <class Dev>
    bool radial_return(double theta, Dev &dev, double dt, double &eps_p, double &eps_p_rate,
                       double *temperature, double *psi, double *dwp) const
    {
      const double G = G_, threeG = 3.0 * G_;
      const double q_tr = kSqrt6 * G * dev.norm();    // sqrt(3/2) |2G dev|
      const double T_n = temperature ? *temperature : 0.0;
      double dep = 0.0, T_new = T_n;
      double q = q_tr;
      const bool plastic = law_.return_map(q_tr, eps_p, T_n, threeG, dt, dep, T_new);
      if (plastic) {
        // the deviator shrinks along its own direction
        const double factor = 1.0 - threeG * dep / q_tr;
        dev *= factor;
        q = q_tr * factor;
        eps_p += dep;
      }
      eps_p_rate = dt > 0.0 ? dep / dt : 0.0;
      if (temperature) *temperature = T_new;
      if (dwp) *dwp = q * dep;    // backward Euler: sigma_y(n+1) dep
      if (psi) *psi = 0.5 * K_ * theta * theta + G * dev.squaredNorm();
      return plastic;
    }
  };

  /* ----------------------------------------------------------------------
     keyword parsing
  ------------------------------------------------------------------------- */

  class Keywords {
   public:
    Keywords(const std::string &model, std::string &err) : model_(model), err_(err) {}

    bool parse(const std::vector<std::pair<std::string, double>> &params,
               const std::vector<const char *> &allowed)
    {
      for (const auto &kv : params) {
        bool known = false;
        for (const char *a : allowed) known = known || kv.first == a;
        if (!known) return fail("unknown keyword '" + kv.first + "'");
        if (values_.count(kv.first)) return fail("keyword '" + kv.first + "' given twice");
        if (!std::isfinite(kv.second)) return fail("keyword '" + kv.first + "' is not finite");
        values_[kv.first] = kv.second;
      }
      return true;
    }

    bool has(const std::string &key) const { return values_.count(key) != 0; }

    // required value with an open/closed range check; fills err on failure
    bool get(const std::string &key, double &v, const char *what, bool (*ok)(double))
    {
      if (!has(key)) return fail("missing keyword '" + key + "'");
      v = values_.at(key);
      if (!ok(v)) return fail("keyword '" + key + "' must be " + what);
      return true;
    }

    bool get_or(const std::string &key, double def, double &v, const char *what, bool (*ok)(double))
    {
      if (!has(key)) {
        v = def;
        return true;
      }
      return get(key, v, what, ok);
    }

    bool fail(const std::string &msg)
    {
      err_ = model_ + ": " + msg;
      return false;
    }

   private:
    std::string model_;
    std::string &err_;
    std::map<std::string, double> values_;
  };

  bool positive(double v)
  {
    return v > 0.0;
  }
  bool non_negative(double v)
  {
    return v >= 0.0;
  }
  bool poisson(double v)
  {
    return v > -1.0 && v < 0.5;
  }
  bool flag(double v)
  {
    return v == 0.0 || v == 1.0;
  }
  bool rate_flag(double v)
  {
    return v == 0.0 || v == 1.0 || v == 2.0;
  }
  bool unit_interval(double v)
  {
    return v >= 0.0 && v <= 1.0;
  }

  bool elastic_constants(Keywords &kw, double &K, double &G)
  {
    double E, nu;
    if (!kw.get("E", E, "> 0", positive)) return false;
    if (!kw.get("nu", nu, "in (-1, 0.5)", poisson)) return false;
    K = E / (3.0 * (1.0 - 2.0 * nu));
    G = E / (2.0 * (1.0 + nu));
    return true;
  }

  template <class Law>
  std::unique_ptr<Material> make_elastic(Keywords &kw,
                                         const std::vector<std::pair<std::string, double>> &p)
  {
    double K, G, inc;
    if (!kw.parse(p, {"E", "nu", "incremental"})) return nullptr;
    if (!elastic_constants(kw, K, G)) return nullptr;
    if (!kw.get_or("incremental", 0.0, inc, "0 or 1", flag)) return nullptr;
    if (inc != 0.0) return std::make_unique<ElasticMaterial<Law, true>>(K, G);
    return std::make_unique<ElasticMaterial<Law, false>>(K, G);
  }

  std::unique_ptr<Material> make_j2(Keywords &kw,
                                    const std::vector<std::pair<std::string, double>> &p)
  {
    if (!kw.parse(p, {"E", "nu", "sigma0", "H", "Et"})) return nullptr;
    double K, G, E;
    if (!elastic_constants(kw, K, G)) return nullptr;
    kw.get("E", E, "> 0", positive);
    LinearHardeningLaw law{};
    if (!kw.get("sigma0", law.sigma0, "> 0", positive)) return nullptr;
    if (kw.has("H") == kw.has("Et")) {
      kw.fail("give exactly one of keywords 'H' (hardening modulus) or 'Et' (tangent modulus)");
      return nullptr;
    }
    if (kw.has("H")) {
      if (!kw.get("H", law.H, ">= 0", non_negative)) return nullptr;
    } else {
      double Et;
      if (!kw.get("Et", Et, ">= 0", non_negative)) return nullptr;
      if (!(Et < E)) {
        kw.fail("keyword 'Et' must be < E");
        return nullptr;
      }
      // bilinear uniaxial law: 1/Et = 1/E + 1/H
      law.H = E * Et / (E - Et);
    }
    return std::make_unique<HenckyPlasticMaterial<LinearHardeningLaw>>(K, G, law);
  }

  template <int Rate, bool Soften, bool Heat>
  std::unique_ptr<Material> make_jc_instance(double K, double G, const double *c)
  {
    JohnsonCookLaw<Rate, Soften, Heat> law{};
    law.A = c[0];
    law.B = c[1];
    law.n = c[2];
    law.C = c[3];
    law.inv_eps0 = c[4];
    law.Tr = c[5];
    law.inv_Tm_Tr = c[6];
    law.m = c[7];
    law.heat_c = c[8];
    return std::make_unique<HenckyPlasticMaterial<JohnsonCookLaw<Rate, Soften, Heat>>>(K, G, law);
  }

  // one instantiation per option set, chosen once here: no per-particle option branches
  template <int Rate>
  std::unique_ptr<Material> make_jc_rate(bool soften, bool heat, double K, double G,
                                         const double *c)
  {
    if (soften && heat) return make_jc_instance<Rate, true, true>(K, G, c);
    if (soften) return make_jc_instance<Rate, true, false>(K, G, c);
    if (heat) return make_jc_instance<Rate, false, true>(K, G, c);
    return make_jc_instance<Rate, false, false>(K, G, c);
  }

  std::unique_ptr<Material> make_jc(Keywords &kw,
                                    const std::vector<std::pair<std::string, double>> &p)
  {
    if (!kw.parse(p,
                  {"E", "nu", "A", "B", "n", "C", "m", "eps0", "Tr", "Tm", "Cp", "chi", "rate",
                   "soften", "heat", "rho"}))
      return nullptr;
    double K, G;
    if (!elastic_constants(kw, K, G)) return nullptr;
    double A, B, n, rate, soften, heat;
    if (!kw.get("A", A, "> 0", positive)) return nullptr;
    if (!kw.get("B", B, ">= 0", non_negative)) return nullptr;
    if (!kw.get("n", n, "> 0", positive)) return nullptr;
    if (!kw.get_or("rate", 1.0, rate, "0 (off), 1 (power law) or 2 (logarithmic)", rate_flag))
      return nullptr;
    if (!kw.get_or("soften", 1.0, soften, "0 or 1", flag)) return nullptr;
    if (!kw.get_or("heat", 1.0, heat, "0 or 1", flag)) return nullptr;

    double C = 0.0, eps0 = kDefaultEps0, Tr = 0.0, Tm = 1.0, m = 1.0, rho = 1.0, Cp = 1.0;
    double chi = kDefaultChi;
    if (rate != 0.0) {
      if (!kw.get("C", C, ">= 0", non_negative)) return nullptr;
      if (!kw.get_or("eps0", kDefaultEps0, eps0, "> 0", positive)) return nullptr;
    }
    if (soften != 0.0) {
      if (!kw.get("Tr", Tr, "> 0 (kelvin)", positive)) return nullptr;
      if (!kw.get("Tm", Tm, "> 0 (kelvin)", positive)) return nullptr;
      if (!(Tm > Tr)) {
        kw.fail("keyword 'Tm' must be > Tr");
        return nullptr;
      }
      if (!kw.get("m", m, "> 0", positive)) return nullptr;
    }
    if (heat != 0.0) {
      if (!kw.get("rho", rho, "> 0", positive)) return nullptr;
      if (!kw.get("Cp", Cp, "> 0", positive)) return nullptr;
      if (!kw.get_or("chi", kDefaultChi, chi, "in [0, 1]", unit_interval)) return nullptr;
    }
    const double c[9] = {A, B, n, C, 1.0 / eps0, Tr, 1.0 / (Tm - Tr), m, chi / (rho * Cp)};
    const bool s = soften != 0.0, h = heat != 0.0;
    if (rate == 1.0) return make_jc_rate<1>(s, h, K, G, c);
    if (rate == 2.0) return make_jc_rate<2>(s, h, K, G, c);
    return make_jc_rate<0>(s, h, K, G, c);
  }

}    // namespace

/* ---------------------------------------------------------------------- */

bool Material::history_from_stress(const double *, const double *, double *) const
{
  return false;
}

void Material::init_history(double *h) const
{
  for (int i = 0; i < nhistory(); ++i) h[i] = 0.0;
}

int Material::update_point(const double F_new[9], const double F_old[9], double dt, double *h,
                           MaterialPoint &mp, double sigma[6], double *psi, double *dwp) const
{
  return update(1, reinterpret_cast<const double(*)[9]>(F_new),
                reinterpret_cast<const double(*)[9]>(F_old), dt, h, &mp.eps_p, &mp.eps_p_rate,
                &mp.temperature, reinterpret_cast<double(*)[6]>(sigma), psi, dwp);
}

double Material::wave_speed(double rho0) const
{
  return std::sqrt((bulk_modulus() + 4.0 / 3.0 * shear_modulus()) / rho0);
}

std::unique_ptr<Material> create_material(const std::string &model,
                                          const std::vector<std::pair<std::string, double>> &params,
                                          std::string &err)
{
  err.clear();
  Keywords kw(model, err);
  if (model == "linear") return make_elastic<SVKLaw>(kw, params);
  if (model == "neohookean") return make_elastic<NeoHookeanLaw>(kw, params);
  if (model == "j2") return make_j2(kw, params);
  if (model == "johnson_cook") return make_jc(kw, params);
  err = "unknown material model '" + model + "' (linear, neohookean, j2, johnson_cook)";
  return nullptr;
}

}    // namespace GSPH
