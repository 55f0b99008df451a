// Unit tests of the GSPH constitutive models (gsph_material.*): closed-form answers for the
// elastic laws, the Hencky/von Mises radial return, Johnson-Cook rate and thermal terms,
// objectivity under large rigid rotation, and the keyword factory.

#include "gsph_material.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace {

using GSPH::Material;
using Mat3 = Eigen::Matrix3d;
using Params = std::vector<std::pair<std::string, double>>;

// Taylor bar (paper 5.2), projectile (eq. 40), AA5083-H116 target (eqs. 38-39)
const Params kTaylor = {{"E", 117e9}, {"nu", 0.35}, {"sigma0", 0.4e9}, {"H", 0.1e9}};
const Params kProjectile = {{"E", 204e9}, {"nu", 0.3}, {"sigma0", 1190e6}, {"Et", 15e9}};
constexpr double kA = 59e6, kB = 511e6, kN = 0.285, kC = 0.008, kM = 0.859;
constexpr double kTr = 293.0, kTm = 893.0, kRho = 2700.0, kCp = 910.0, kChi = 0.9;
constexpr double kEal = 70e9, kNual = 0.3;

Params jc_params(double rate, double soften, double heat, double B = kB)
{
  return {{"E", kEal},   {"nu", kNual},  {"A", kA},          {"B", B},
          {"n", kN},     {"C", kC},      {"m", kM},          {"eps0", 1.0},
          {"Tr", kTr},   {"Tm", kTm},    {"Cp", kCp},        {"chi", kChi},
          {"rho", kRho}, {"rate", rate}, {"soften", soften}, {"heat", heat}};
}

std::unique_ptr<Material> make(const std::string &model, const Params &p)
{
  std::string err;
  auto m = GSPH::create_material(model, p, err);
  EXPECT_TRUE(m != nullptr) << err;
  return m;
}

Mat3 diag(double a, double b, double c)
{
  return Eigen::Vector3d(a, b, c).asDiagonal();
}

Mat3 rotation(double angle, const Eigen::Vector3d &axis)
{
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

Mat3 sym(const double *s)
{
  Mat3 m;
  m << s[0], s[3], s[4], s[3], s[1], s[5], s[4], s[5], s[2];
  return m;
}

void to_row(const Mat3 &m, double *a)
{
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> map(a);
  map = m;
}

double von_mises(const Mat3 &s)
{
  const Mat3 d = s - s.trace() / 3.0 * Mat3::Identity();
  return std::sqrt(1.5 * d.squaredNorm());
}

double rel_diff(const Mat3 &a, const Mat3 &b)
{
  return (a - b).norm() / b.norm();
}

// One particle driven through Material::update_point; copyable for trial steps.
struct Point {
  const Material *mat;
  std::vector<double> h;
  GSPH::MaterialPoint mp;
  Mat3 F = Mat3::Identity();
  double sigma[6] = {0, 0, 0, 0, 0, 0};
  double psi = 0.0, dwp = 0.0;

  explicit Point(const Material &m, double T0 = kTr) : mat(&m), h(m.nhistory() + 1, 0.0)
  {
    m.init_history(h.data());
    mp.eps_p = 0.0;
    mp.eps_p_rate = 0.0;
    mp.temperature = T0;
  }

  int step(const Mat3 &Fn, double dt = 1e-6)
  {
    double a[9], b[9];
    to_row(Fn, a);
    to_row(F, b);
    const int r = mat->update_point(a, b, dt, h.data(), mp, sigma, &psi, &dwp);
    F = Fn;
    return r;
  }

  Mat3 cauchy() const { return sym(sigma); }
  Mat3 kirchhoff() const { return F.determinant() * cauchy(); }
  Mat3 be() const { return Mat3::Identity() + sym(h.data()); }
};

// root of an increasing function g on [lo, hi] (Illinois regula falsi), |g| <= tol
double solve_increasing(const std::function<double(double)> &g, double lo, double hi, double tol)
{
  double glo = g(lo), ghi = g(hi);
  for (int i = 0; i < 60 && glo > 0.0; ++i) {
    lo -= (hi - lo);
    glo = g(lo);
  }
  for (int i = 0; i < 60 && ghi < 0.0; ++i) {
    hi += (hi - lo);
    ghi = g(hi);
  }
  EXPECT_LE(glo, 0.0);
  EXPECT_GE(ghi, 0.0);
  int side = 0;
  double x = lo;
  for (int it = 0; it < 300; ++it) {
    x = (lo * ghi - hi * glo) / (ghi - glo);
    const double gx = g(x);
    // x is a log strain: 4e-16 is its last digits, and so is g's noise
    if (std::fabs(gx) <= tol || hi - lo <= 4e-16) return x;
    if (gx > 0.0) {
      hi = x;
      ghi = gx;
      if (side == 1) glo *= 0.5;
      side = 1;
    } else {
      lo = x;
      glo = gx;
      if (side == -1) ghi *= 0.5;
      side = -1;
    }
  }
  ADD_FAILURE() << "lateral stress solve did not converge";
  return x;
}

// Advance p to axial stretch lam along x under uniaxial stress: F = diag(lam, lt, lt) with lt
// such that sigma_yy = sigma_zz = 0 (equal by symmetry). Returns lt.
double uniaxial_step(Point &p, double lam, double dt, double stress_scale)
{
  const double x0 = std::log(p.F(1, 1));
  const double dx = std::fabs(std::log(lam) - std::log(p.F(0, 0))) + 1e-12;
  auto g = [&](double x) {
    Point t = p;
    t.step(diag(lam, std::exp(x), std::exp(x)), dt);
    return t.sigma[1];
  };
  const double x = solve_increasing(g, x0 - dx, x0 + dx, 1e-13 * stress_scale);
  p.step(diag(lam, std::exp(x), std::exp(x)), dt);
  return std::exp(x);
}

double jc_flow_stress(double ep, double rate, double T, int rate_mode, bool soften)
{
  double s = kA + kB * std::pow(ep, kN);
  if (rate_mode == 1) s *= std::pow(1.0 + rate, kC);
  if (rate_mode == 2) s *= 1.0 + kC * std::log(std::max(rate, 1.0));
  if (soften) {
    const double ts = std::min(std::max((T - kTr) / (kTm - kTr), 0.0), 1.0);
    s *= 1.0 - std::pow(ts, kM);
  }
  return s;
}

struct ElasticCase {
  const char *model;
  double incremental;
};
const ElasticCase kElasticCases[] = {
    {"linear", 0}, {"linear", 1}, {"neohookean", 0}, {"neohookean", 1}};

Params elastic_params(const ElasticCase &c)
{
  return {{"E", 200e9}, {"nu", 0.3}, {"incremental", c.incremental}};
}

}    // namespace

/* ---------------------------------------------------------------------- */
// every model: no stress, no energy at F = I

TEST(Material, ZeroStressAtIdentity)
{
  std::vector<std::unique_ptr<Material>> models;
  for (const auto &c : kElasticCases) models.push_back(make(c.model, elastic_params(c)));
  models.push_back(make("j2", kTaylor));
  models.push_back(make("johnson_cook", jc_params(1, 1, 1)));
  for (const auto &m : models) {
    Point p(*m);
    ASSERT_EQ(p.step(Mat3::Identity()), -1) << m->name();
    for (double s : p.sigma) EXPECT_EQ(s, 0.0) << m->name();
    EXPECT_EQ(p.psi, 0.0) << m->name();
    EXPECT_EQ(p.dwp, 0.0) << m->name();
  }
}

// small strain: sigma = lambda tr(eps) I + 2 mu eps + O(eps^2); the O(eps^2) remainder
// shrinks 4x when the strain is halved
TEST(Material, SmallStrainIsLinearElastic)
{
  const double E = 200e9, nu = 0.3;
  const double lam = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  Mat3 G;
  G << 0.7, -0.3, 0.2, 0.5, -0.4, 0.1, -0.6, 0.8, 0.3;
  std::vector<std::unique_ptr<Material>> models;
  for (const auto &c : kElasticCases) models.push_back(make(c.model, elastic_params(c)));
  models.push_back(make("j2", {{"E", E}, {"nu", nu}, {"sigma0", 1e9}, {"H", 0.0}}));
  for (const auto &m : models) {
    double rem[2], rel = 0;
    for (int i = 0; i < 2; ++i) {
      const double d = (i == 0 ? 1e-4 : 0.5e-4);
      Point p(*m);
      p.step(Mat3::Identity() + d * G);
      const Mat3 eps = 0.5 * d * (G + G.transpose());
      const Mat3 lin = lam * eps.trace() * Mat3::Identity() + 2 * mu * eps;
      rem[i] = (p.cauchy() - lin).norm();
      if (i == 0) rel = rem[i] / lin.norm();
    }
    EXPECT_LT(rel, 10 * 1e-4) << m->name();    // relative remainder O(strain)
    EXPECT_NEAR(rem[0] / rem[1], 4.0, 0.2) << m->name();
  }
}

// St. Venant-Kirchhoff, uniaxial strain F = diag(a,1,1): E11 = (a^2-1)/2,
// S11 = (lambda + 2 mu) E11, S22 = lambda E11, sigma = F S F^T / J
TEST(Material, StVenantKirchhoffUniaxialStrain)
{
  const double E = 200e9, nu = 0.3;
  const double lam = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  auto m = make("linear", {{"E", E}, {"nu", nu}});
  for (double a : {0.6, 0.9, 1.3, 2.0}) {
    Point p(*m);
    p.step(diag(a, 1, 1));
    const double E11 = 0.5 * (a * a - 1);
    EXPECT_NEAR(p.sigma[0], a * (lam + 2 * mu) * E11, 1e-13 * E) << a;
    EXPECT_NEAR(p.sigma[1], lam * E11 / a, 1e-13 * E) << a;
    EXPECT_NEAR(p.sigma[2], lam * E11 / a, 1e-13 * E) << a;
    EXPECT_NEAR(p.psi, 0.5 * (lam + 2 * mu) * E11 * E11, 1e-13 * E) << a;
  }
}

// neo-Hookean, uniaxial stress F = diag(l, t, t): lateral stress free when
// mu (t^2 - 1) + lambda ln(l t^2) = 0, then sigma_11 = mu (l^2 - t^2) / (l t^2);
// equibiaxial F = diag(l, l, t): mu (t^2 - 1) + lambda ln(l^2 t) = 0, sigma_11 = mu (l^2 - t^2)/J
TEST(Material, NeoHookeanUniaxialAndBiaxialClosedForm)
{
  const double E = 1.0, nu = 0.45;
  const double lam = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  for (double inc : {0.0, 1.0}) {
    auto m = make("neohookean", {{"E", E}, {"nu", nu}, {"incremental", inc}});
    for (double l : {0.5, 0.8, 1.5, 2.5}) {
      for (int biax = 0; biax < 2; ++biax) {
        const double p_l = biax ? 2.0 : 1.0;    // power of l in J
        // closed form lateral stretch by Newton on mu (t^2-1) + lam (p_l ln l + q_t ln t)
        const double q_t = biax ? 1.0 : 2.0;
        double y = 0.0;    // ln t; the residual is increasing and convex in y
        for (int it = 0; it < 60; ++it)
          y -= (mu * (std::exp(2 * y) - 1) + lam * (p_l * std::log(l) + q_t * y)) /
              (2 * mu * std::exp(2 * y) + lam * q_t);
        const double t = std::exp(y);
        const double J = std::pow(l, p_l) * std::pow(t, q_t);
        // the model as a black box: find the stress-free lateral stretch
        Point p(*m);
        auto F_of = [&](double x) {
          return biax ? diag(l, l, std::exp(x)) : diag(l, std::exp(x), std::exp(x));
        };
        const int lat = biax ? 2 : 1;
        auto g = [&](double x) {
          Point tp = p;
          tp.step(F_of(x));
          return tp.sigma[lat];
        };
        const double x = solve_increasing(g, -1.0, 1.0, 1e-14);
        p.step(F_of(x));
        EXPECT_NEAR(std::exp(x), t, 1e-12) << l << " biax " << biax;
        EXPECT_NEAR(p.sigma[0], mu * (l * l - t * t) / J, 1e-12) << l << " biax " << biax;
        if (biax) { EXPECT_NEAR(p.sigma[1], p.sigma[0], 1e-14); }
        EXPECT_NEAR(p.sigma[3], 0.0, 1e-15);
      }
    }
  }
}

// hyperelasticity: P = J sigma F^-T equals d psi / d F (central differences); for j2 in its
// elastic range this checks the Hencky law through the exponential-map update
TEST(Material, StoredEnergyConsistentWithStress)
{
  Mat3 F;
  F << 1.15, 0.2, -0.1, 0.05, 0.9, 0.15, -0.12, 0.08, 1.05;
  std::vector<std::unique_ptr<Material>> models;
  for (const auto &c : kElasticCases) models.push_back(make(c.model, elastic_params(c)));
  models.push_back(make("j2", {{"E", 200e9}, {"nu", 0.3}, {"sigma0", 1e12}, {"H", 0.0}}));
  models.push_back(make("johnson_cook",
                        {{"E", 200e9},
                         {"nu", 0.3},
                         {"A", 1e12},
                         {"B", 0},
                         {"n", 1},
                         {"rate", 0},
                         {"soften", 0},
                         {"heat", 0}}));
  for (const auto &m : models) {
    auto psi = [&](const Mat3 &Fx) {
      Point p(*m);
      p.step(Fx);
      EXPECT_EQ(p.mp.eps_p, 0.0);
      return p.psi;
    };
    Point p(*m);
    p.step(F);
    const Mat3 P = F.determinant() * p.cauchy() * F.inverse().transpose();
    Mat3 Pfd;
    const double hstep = 1e-6;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        Mat3 dF = Mat3::Zero();
        dF(i, j) = hstep;
        Pfd(i, j) = (psi(F + dF) - psi(F - dF)) / (2 * hstep);
      }
    EXPECT_LT(rel_diff(Pfd, P), 1e-7) << m->name();
  }
}

// objectivity of the elastic laws: sigma(R F) = R sigma(F) R^T, in one step (total F) and
// through 400 rotation increments (incremental history)
TEST(Material, ElasticObjectivity)
{
  Mat3 F0;
  F0 << 1.2, 0.1, 0.0, -0.05, 0.85, 0.2, 0.1, 0.0, 1.1;
  const Eigen::Vector3d axis(1, 2, 3);
  for (const auto &c : kElasticCases) {
    auto m = make(c.model, elastic_params(c));
    Point p(*m);
    p.step(F0);
    const Mat3 s0 = p.cauchy();
    const int nsteps = 400;
    const double total = 2.0;    // radians
    for (int k = 1; k <= nsteps; ++k) p.step(rotation(total * k / nsteps, axis) * F0);
    const Mat3 R = rotation(total, axis);
    EXPECT_LT(rel_diff(p.cauchy(), R * s0 * R.transpose()), 1e-12)
        << c.model << " inc " << c.incremental;
  }
}

// the update depends on f = F_new F_old^-1 and the history only: a caller that resets its
// reference mid-path (F measured from the current configuration) gets the same answer
TEST(Material, ReferenceResetInvariance)
{
  std::vector<std::unique_ptr<Material>> models;
  models.push_back(make("linear", {{"E", 200e9}, {"nu", 0.3}, {"incremental", 1}}));
  models.push_back(make("neohookean", {{"E", 200e9}, {"nu", 0.3}, {"incremental", 1}}));
  models.push_back(make("j2", kTaylor));
  models.push_back(make("johnson_cook", jc_params(1, 1, 1)));
  Mat3 D;
  D << 0.3, 0.1, -0.05, 0.0, -0.2, 0.1, 0.05, 0.02, -0.1;
  for (const auto &m : models) {
    Point a(*m), b(*m);
    Mat3 Fref = Mat3::Identity();
    for (int k = 1; k <= 60; ++k) {
      const Mat3 F = (Mat3::Identity() + D * (k / 60.0)) * rotation(0.02 * k, {0, 1, 1});
      a.step(F);
      if (k % 20 == 0) {    // reset: b's reference becomes the current configuration
        b.step(F * Fref.inverse());
        Fref = F;
        b.F = Mat3::Identity();
      } else {
        b.step(F * Fref.inverse());
      }
    }
    EXPECT_LT(rel_diff(b.cauchy(), a.cauchy()), 1e-12) << m->name();
    EXPECT_NEAR(b.mp.eps_p, a.mp.eps_p, 1e-14) << m->name();
  }
}

/* ---------------------------------------------------------------------- */
// J2: uniaxial stress in log strain eps = ln(l) and Kirchhoff stress tau = J sigma:
// tau = E eps until tau = sigma0, then tau = sigma0 + E H/(E+H) (eps - sigma0/E), and
// eps_p = (tau - sigma0)/H; unloading is elastic with slope E

TEST(MaterialJ2, UniaxialYieldHardeningAndUnloading)
{
  const double E = 117e9, s0 = 0.4e9, H = 0.1e9;
  const double Ep = E * H / (E + H);
  auto m = make("j2", kTaylor);
  Point p(*m);
  // the same path in oblique axes must give the rotated stress (double eigenvalue of be)
  Point ob(*m);
  const Mat3 Q = rotation(1.1, {1, 1, -2});
  double worst_oblique = 0;
  const int nload = 200;
  const double eps_max = 0.05, ey = s0 / E;
  double tau_a = 0, eps_a = 0;
  for (int k = 1; k <= nload; ++k) {
    const double eps = eps_max * k / nload;
    const double lt = uniaxial_step(p, std::exp(eps), 1e-6, s0);
    ob.step(Q * diag(std::exp(eps), lt, lt) * Q.transpose());
    worst_oblique = std::max(worst_oblique, rel_diff(ob.cauchy(), Q * p.cauchy() * Q.transpose()));
    const double tau = p.kirchhoff()(0, 0);
    const double tau_exact = eps <= ey ? E * eps : s0 + Ep * (eps - ey);
    ASSERT_NEAR(tau, tau_exact, 1e-10 * s0) << "eps " << eps;
    EXPECT_NEAR(p.mp.eps_p, std::max(0.0, (tau_exact - s0) / H), 1e-10 * s0 / H);
    // true (Cauchy) stress = tau / J
    EXPECT_NEAR(p.sigma[0], tau / (std::exp(eps) * lt * lt), 1e-10 * s0);
    if (k == nload / 4) tau_a = tau, eps_a = eps;
  }
  // each increment carries ~1e-16 of strain rounding; 200 of them on 2G / sigma0 ~ 200
  EXPECT_LT(worst_oblique, 1e-10);
  EXPECT_NEAR(ob.mp.eps_p, p.mp.eps_p, 1e-14);
  // hardening slope over the plastic range
  const double slope = (p.kirchhoff()(0, 0) - tau_a) / (eps_max - eps_a);
  EXPECT_NEAR(slope / Ep, 1.0, 1e-8);
  // stored energy of a uniaxial stress state: tau^2 / (2E)
  EXPECT_NEAR(p.psi, p.kirchhoff()(0, 0) * p.kirchhoff()(0, 0) / (2 * E), 1e-9 * s0 * s0 / E);
  // elastic unloading, down to reverse yield at -(sigma0 + H eps_p)
  const double ep_max = p.mp.eps_p, tau_max = p.kirchhoff()(0, 0);
  const double eps_rev = eps_max - (tau_max + s0 + H * ep_max) / E;
  for (int k = 1; k <= 50; ++k) {
    const double eps = eps_max - (eps_max - eps_rev) * 0.98 * k / 50;
    uniaxial_step(p, std::exp(eps), 1e-6, s0);
    EXPECT_NEAR(p.kirchhoff()(0, 0), tau_max - E * (eps_max - eps), 1e-10 * s0);
    EXPECT_EQ(p.mp.eps_p, ep_max);
  }
  // past reverse yield: hardening continues with the same slope in compression
  const double eps_c = eps_rev - 0.01;
  uniaxial_step(p, std::exp(eps_c), 1e-6, s0);
  EXPECT_NEAR(p.kirchhoff()(0, 0), -(s0 + H * ep_max) - Ep * (eps_rev - eps_c), 1e-10 * s0);
  EXPECT_NEAR(p.mp.eps_p, ep_max + E / (E + H) * (eps_rev - eps_c), 1e-12);
}

// bilinear law of eq. 40 given by its tangent modulus Et: uniaxial slope after yield is Et
TEST(MaterialJ2, BilinearTangentModulus)
{
  const double E = 204e9, s0 = 1190e6, Et = 15e9;
  auto m = make("j2", kProjectile);
  Point p(*m);
  const double ey = s0 / E;
  double tau1 = 0;
  for (int k = 1; k <= 100; ++k) {
    const double eps = 0.03 * k / 100;
    uniaxial_step(p, std::exp(eps), 1e-6, s0);
    const double tau = p.kirchhoff()(0, 0);
    EXPECT_NEAR(tau, eps <= ey ? E * eps : s0 + Et * (eps - ey), 1e-10 * s0) << eps;
    if (k == 50) tau1 = tau;
  }
  EXPECT_NEAR((p.kirchhoff()(0, 0) - tau1) / 0.015 / Et, 1.0, 1e-8);
}

// pure shear (isochoric stretch diag(e^g, e^-g, 1) seen in axes turned 45 deg about z, i.e. a
// shear stress state): yield at tau_xy = sigma0/sqrt(3); then tau_xy = (sigma0 + H eps_p)/sqrt(3)
TEST(MaterialJ2, PureShearYieldsAtSigma0OverSqrt3)
{
  const double E = 117e9, nu = 0.35, s0 = 0.4e9;
  const double G = E / (2 * (1 + nu));
  const Mat3 Q = rotation(M_PI / 4, {0, 0, 1});
  for (double H : {0.0, 0.1e9}) {
    auto m = make("j2", {{"E", E}, {"nu", nu}, {"sigma0", s0}, {"H", H}});
    Point p(*m);
    const double gy = s0 / (2 * std::sqrt(3.0) * G);    // 2 G g = sigma0 / sqrt(3)
    for (int k = 1; k <= 100; ++k) {
      const double g = 5 * gy * k / 100;
      p.step(Q * diag(std::exp(g), std::exp(-g), 1) * Q.transpose());
      const Mat3 t = Q.transpose() * p.kirchhoff() * Q;    // principal frame of the stretch
      const double shear = p.kirchhoff()(0, 1);            // tau_xy in the turned axes
      // input rounding of F alone gives ~ G * 1e-16 of stress noise
      EXPECT_NEAR(p.kirchhoff()(0, 0), 0.0, 1e-12 * s0);
      EXPECT_NEAR(shear, 0.5 * (t(0, 0) - t(1, 1)), 1e-12 * s0);
      if (g <= gy) {
        EXPECT_EQ(p.mp.eps_p, 0.0) << g;
        EXPECT_NEAR(shear, 2 * G * g, 1e-10 * s0);
      } else {
        EXPECT_GT(p.mp.eps_p, 0.0) << g;
        EXPECT_NEAR(shear, (s0 + H * p.mp.eps_p) / std::sqrt(3.0), 1e-10 * s0) << g;
        // plastic shear strain: eps_p = (2/sqrt3) (g - elastic part)
        EXPECT_NEAR(p.mp.eps_p, 2 / std::sqrt(3.0) * (g - shear / (2 * G)), 1e-12);
      }
    }
  }
}

// plastic flow is isochoric: det be = J^2 along a general plastic path, and the pressure is the
// Hencky bulk response p = -K ln J / J
TEST(MaterialJ2, PlasticFlowIsIsochoric)
{
  const double E = 117e9, nu = 0.35;
  const double K = E / (3 * (1 - 2 * nu));
  auto m = make("j2", kTaylor);
  Point p(*m);
  Mat3 D;
  D << 0.4, 0.3, -0.1, 0.1, -0.25, 0.2, 0.0, 0.15, -0.3;
  for (int k = 1; k <= 200; ++k) {
    const Mat3 F = (Mat3::Identity() + D * (k / 200.0)) * rotation(0.01 * k, {1, -1, 2});
    ASSERT_EQ(p.step(F), -1);
    const double J = F.determinant();
    EXPECT_NEAR(p.be().determinant() / (J * J), 1.0, 1e-13) << k;
    EXPECT_NEAR(-p.cauchy().trace() / 3.0, -K * std::log(J) / J, 1e-10 * K * 1e-2) << k;
  }
  EXPECT_GT(p.mp.eps_p, 0.1);
}

// large rigid rotation of a plastically pre-strained state: sigma -> R sigma R^T exactly, no
// plastic strain, no heating, same stored energy (j2; johnson_cook without rate term). With the
// rate term the overstress of the pre-strain rate relaxes while F is held: the rotated run must
// then equal the non-rotated one, rotated.
TEST(MaterialJ2, RigidRotationOfPlasticState)
{
  std::vector<std::unique_ptr<Material>> models;
  models.push_back(make("j2", kTaylor));
  models.push_back(make("johnson_cook", jc_params(0, 1, 1)));
  models.push_back(make("johnson_cook", jc_params(1, 1, 1)));
  Mat3 D;
  D << 1.0, 0.4, 0.1, 0.2, -0.3, 0.5, 0.0, 0.1, -0.2;
  const Eigen::Vector3d axis(1, 2, 3);
  const Mat3 Q = rotation(0.7, {3, -1, 2});
  // pre-strains: general, and uniaxial in oblique axes (be has a double eigenvalue, where a
  // closed-form 3x3 eigensolver loses half its digits)
  const std::function<Mat3(double)> prestrain[2] = {
      [&](double s) -> Mat3 {
        return Mat3::Identity() + 0.03 * D * s;
      },
      [&](double s) -> Mat3 {
        const double l = 1 + 0.03 * s;
        return Q * diag(l, 1 / std::sqrt(l), 1 / std::sqrt(l)) * Q.transpose();
      }};
  for (std::size_t icase = 0; icase < 2 * models.size(); ++icase) {
    const std::size_t im = icase / 2;
    const Material &m = *models[im];
    const bool relaxes = (im == 2);
    Point p(m);
    for (int k = 1; k <= 30; ++k) p.step(prestrain[icase % 2](k / 30.0), 1e-6);
    const Mat3 F0 = p.F, s0 = p.cauchy();
    const double ep0 = p.mp.eps_p, T0 = p.mp.temperature, psi0 = p.psi;
    ASSERT_GT(ep0, 0.01) << m.name();
    Point held = p;    // same history, F held fixed
    const int nsteps = 600;
    const double total = 2 * M_PI / 3;    // 120 degrees
    double worst = 0;
    for (int k = 1; k <= nsteps; ++k) {
      const Mat3 R = rotation(total * k / nsteps, axis);
      p.step(R * F0, 1e-6);
      held.step(F0, 1e-6);
      worst = std::max(worst, rel_diff(p.cauchy(), R * held.cauchy() * R.transpose()));
      ASSERT_NEAR(p.mp.eps_p, held.mp.eps_p, 1e-14) << m.name() << " step " << k;
      ASSERT_NEAR(p.mp.temperature, held.mp.temperature, 1e-12 * kTr);
      if (!relaxes) {
        ASSERT_EQ(p.mp.eps_p, ep0) << m.name() << " step " << k;
        ASSERT_LT(rel_diff(held.cauchy(), s0), 1e-12);
      }
    }
    EXPECT_LT(worst, 1e-10) << m.name();
    if (relaxes) {
      EXPECT_GT(p.mp.eps_p, ep0);    // the relaxation did happen
      EXPECT_LT(von_mises(p.cauchy()), von_mises(s0));
    } else {
      EXPECT_EQ(p.mp.temperature, T0);
      EXPECT_EQ(p.mp.eps_p_rate, 0.0);
      EXPECT_NEAR(p.psi, psi0, 1e-10 * psi0);
    }
  }
}

/* ---------------------------------------------------------------------- */
// Johnson-Cook rate term: steady plastic flow in pure shear at a constant equivalent plastic
// strain rate r (elastic strain constant, so all the deformation rate is plastic). With B = 0
// the flow stress is A (1 + r)^C, resp. A (1 + C ln max(r, 1)).

namespace {
double steady_shear_flow_stress(const Material &m, double rate)
{
  Point p(m);
  const double dg = 1e-4;                              // shear log strain per step
  const double dt = dg * 2 / std::sqrt(3.0) / rate;    // eps_eq rate = (2/sqrt3) dg/dt
  for (int k = 1; k <= 300; ++k) {
    const double g = dg * k;
    p.step(diag(std::exp(g), std::exp(-g), 1), dt);
  }
  EXPECT_NEAR(p.mp.eps_p_rate / rate, 1.0, 1e-10);
  return von_mises(p.kirchhoff());
}
}    // namespace

TEST(MaterialJohnsonCook, PowerLawRateFactor)
{
  auto m = make("johnson_cook", jc_params(1, 0, 0, 0.0));
  const double r1 = 1e2, r2 = 1e4;
  const double q1 = steady_shear_flow_stress(*m, r1), q2 = steady_shear_flow_stress(*m, r2);
  EXPECT_NEAR(q1, kA * std::pow(1 + r1, kC), 1e-10 * kA);
  EXPECT_NEAR(q2, kA * std::pow(1 + r2, kC), 1e-10 * kA);
  EXPECT_NEAR(q2 / q1, std::pow((1 + r2) / (1 + r1), kC), 1e-10);
}

TEST(MaterialJohnsonCook, LogarithmicRateFactorFlooredAtReferenceRate)
{
  auto m = make("johnson_cook", jc_params(2, 0, 0, 0.0));
  const double q0 = steady_shear_flow_stress(*m, 0.5);    // below eps0: factor 1
  const double q1 = steady_shear_flow_stress(*m, 1e3);
  EXPECT_NEAR(q0, kA, 1e-10 * kA);
  EXPECT_NEAR(q1, kA * (1 + kC * std::log(1e3)), 1e-10 * kA);
  auto off = make("johnson_cook", jc_params(0, 0, 0, 0.0));
  EXPECT_NEAR(steady_shear_flow_stress(*off, 1e3), kA, 1e-10 * kA);
}

// all options on (AA5083-H116), uniaxial stress at 1e3/s: after every plastic step the
// Kirchhoff von Mises stress equals eq. 38 at the new (eps_p, rate, T) and the temperature
// rise is exactly chi sum(dwp) / (rho Cp) (eq. 39, dwp = sigma_y d eps_p)
TEST(MaterialJohnsonCook, FlowStressIsTheLawAtTheUpdatedState)
{
  for (int rate_mode : {1, 2}) {
    auto m = make("johnson_cook", jc_params(rate_mode, 1, 1));
    ASSERT_TRUE(m->needs_temperature());
    Point p(*m);
    const double rate = 1e3, deps = 1e-3, dt = deps / rate;
    double wp = 0;
    int nplastic = 0;
    for (int k = 1; k <= 400; ++k) {
      uniaxial_step(p, std::exp(deps * k), dt, kA);
      wp += p.dwp;
      if (p.mp.eps_p > 0 && p.dwp > 0) {
        ++nplastic;
        const double s =
            jc_flow_stress(p.mp.eps_p, p.mp.eps_p_rate, p.mp.temperature, rate_mode, true);
        ASSERT_NEAR(von_mises(p.kirchhoff()) / s, 1.0, 1e-12) << k;
      }
    }
    EXPECT_GT(nplastic, 390);
    EXPECT_GT(p.mp.eps_p_rate, 0.9 * rate);
    EXPECT_GT(p.mp.temperature - kTr, 10.0);
    EXPECT_NEAR(p.mp.temperature - kTr, kChi * wp / (kRho * kCp), 1e-12 * kTr);
  }
}

// adiabatic heating with softening (rate term off), uniaxial stress: the temperature follows
// dT/deps_p = chi sigma(eps_p, T) / (rho Cp) (eq. 39 with eq. 38); reference by RK4 in
// eps_p = s^4 (smooth despite eps_p^n). The update is backward Euler in eps_p: first-order
// error, bounded by one step's stress change times chi/(rho Cp), halving with the step.
namespace {
double adiabatic_reference(double ep_end, bool soften)
{
  const double c = kChi / (kRho * kCp);
  auto f = [&](double s, double T) {
    return c * jc_flow_stress(std::pow(s, 4), 0, T, 0, soften) * 4 * s * s * s;
  };
  const int n = 20000;
  const double hs = std::pow(ep_end, 0.25) / n;
  double T = kTr, s = 0;
  for (int i = 0; i < n; ++i, s += hs) {
    const double k1 = f(s, T), k2 = f(s + hs / 2, T + hs / 2 * k1);
    const double k3 = f(s + hs / 2, T + hs / 2 * k2), k4 = f(s + hs, T + hs * k3);
    T += hs / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return T;
}

struct AdiabaticRun {
  double error, bound, ep;
};

AdiabaticRun adiabatic_run(bool soften, int nsteps)
{
  auto m = make("johnson_cook", jc_params(0, soften, 1));
  Point p(*m);
  double dep_max = 0;
  for (int k = 1; k <= nsteps; ++k) {
    const double ep_old = p.mp.eps_p;
    uniaxial_step(p, std::exp(0.3 * k / nsteps), 1e-6, kA);
    const double s = jc_flow_stress(p.mp.eps_p, 0, p.mp.temperature, 0, soften);
    if (p.mp.eps_p > 0) { EXPECT_NEAR(von_mises(p.kirchhoff()) / s, 1.0, 1e-12); }
    dep_max = std::max(dep_max, p.mp.eps_p - ep_old);
  }
  const double s_last = von_mises(p.kirchhoff());
  AdiabaticRun r;
  r.ep = p.mp.eps_p;
  r.error = p.mp.temperature - adiabatic_reference(p.mp.eps_p, soften);
  // right-rectangle rule on an increasing integrand from sigma(0) = A
  r.bound = kChi / (kRho * kCp) * dep_max * (s_last - kA);
  return r;
}
}    // namespace

TEST(MaterialJohnsonCook, AdiabaticHeatingWithSoftening)
{
  const AdiabaticRun a = adiabatic_run(true, 500), b = adiabatic_run(true, 1000);
  EXPECT_GT(a.ep, 0.25);
  EXPECT_LT(std::fabs(a.error), a.bound);
  EXPECT_LT(std::fabs(b.error), b.bound);
  EXPECT_NEAR(a.error / b.error, 2.0, 0.1);    // first order: converges to the integral
}

// heating without softening: the flow stress ignores T and the rise is the closed form
// chi (A eps_p + B eps_p^(n+1)/(n+1)) / (rho Cp)
TEST(MaterialJohnsonCook, HeatingWithoutSoftening)
{
  const AdiabaticRun a = adiabatic_run(false, 500), b = adiabatic_run(false, 1000);
  auto closed = [](double ep) {
    return kTr + kChi / (kRho * kCp) * (kA * ep + kB * std::pow(ep, kN + 1) / (kN + 1));
  };
  EXPECT_NEAR(adiabatic_reference(b.ep, false), closed(b.ep), 1e-9);    // the reference itself
  EXPECT_LT(std::fabs(a.error), a.bound);
  EXPECT_LT(std::fabs(b.error), b.bound);
  EXPECT_NEAR(a.error / b.error, 2.0, 0.1);
}

// softening without heating: temperature is an input only; the flow stress is eq. 38 at that
// temperature, and zero at or above the melting point
TEST(MaterialJohnsonCook, SofteningWithoutHeating)
{
  auto m = make("johnson_cook", jc_params(0, 1, 0));
  ASSERT_TRUE(m->needs_temperature());
  for (double T : {293.0, 500.0, 800.0, 893.0, 1000.0}) {
    Point p(*m, T);
    for (int k = 1; k <= 100; ++k) {
      uniaxial_step(p, std::exp(0.002 * k), 1e-6, kA);
      EXPECT_EQ(p.mp.temperature, T);
    }
    const double s = jc_flow_stress(p.mp.eps_p, 0, T, 0, true);
    if (T >= kTm) {
      EXPECT_LT(von_mises(p.kirchhoff()), 1e-6 * kA) << T;
    } else {
      EXPECT_NEAR(von_mises(p.kirchhoff()) / s, 1.0, 1e-12) << T;
    }
  }
}

// all options off: no temperature array needed, flow stress A + B eps_p^n
TEST(MaterialJohnsonCook, AllOptionsOff)
{
  auto m = make("johnson_cook", jc_params(0, 0, 0));
  ASSERT_FALSE(m->needs_temperature());
  const int n = 3;
  double F[n][9], Fo[n][9], sig[n][6], ep[n] = {0, 0, 0}, rate[n] = {0, 0, 0};
  std::vector<double> h(6 * n, 0.0);
  for (int k = 1; k <= 60; ++k) {
    for (int i = 0; i < n; ++i) {
      const double g = 1e-3 * (k - 1) * (i + 1), g1 = 1e-3 * k * (i + 1);
      const Mat3 A = diag(std::exp(g), std::exp(-g), 1), B = diag(std::exp(g1), std::exp(-g1), 1);
      to_row(A, Fo[i]);
      to_row(B, F[i]);
    }
    ASSERT_EQ(m->update(n, F, Fo, 1e-6, h.data(), ep, rate, nullptr, sig, nullptr, nullptr), -1);
  }
  for (int i = 0; i < n; ++i) {
    ASSERT_GT(ep[i], 0.0);
    EXPECT_NEAR(von_mises(sym(sig[i])) / (kA + kB * std::pow(ep[i], kN)), 1.0, 1e-12);
  }
}

/* ---------------------------------------------------------------------- */

// a batch with bad deformation gradients: the first bad index is returned, the bad particle
// gets zero stress, the others are updated as if alone
TEST(Material, BadDeformationGradientReported)
{
  std::vector<std::unique_ptr<Material>> models;
  for (const auto &c : kElasticCases) models.push_back(make(c.model, elastic_params(c)));
  models.push_back(make("j2", kTaylor));
  models.push_back(make("johnson_cook", jc_params(1, 1, 1)));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Mat3 good = diag(1.01, 0.99, 1.0), neg = diag(-1.0, 1.0, 1.0);
  Mat3 bad_nan = good;
  bad_nan(1, 2) = nan;
  const Mat3 Fs[4] = {good, neg, bad_nan, good};
  for (const auto &m : models) {
    const int n = 4, nh = m->nhistory();
    double F[n][9], Fo[n][9], sig[n][6], psi[n], dwp[n];
    double ep[n] = {0, 0, 0, 0}, rate[n] = {0, 0, 0, 0}, T[n] = {kTr, kTr, kTr, kTr};
    std::vector<double> h(nh * n + 1, 0.0);
    for (int i = 0; i < n; ++i) {
      to_row(Fs[i], F[i]);
      to_row(Mat3::Identity(), Fo[i]);
    }
    EXPECT_EQ(m->update(n, F, Fo, 1e-6, h.data(), ep, rate, T, sig, psi, dwp), 1) << m->name();
    for (int c = 0; c < 6; ++c) {
      EXPECT_EQ(sig[1][c], 0.0);
      EXPECT_EQ(sig[2][c], 0.0);
      EXPECT_EQ(sig[3][c], sig[0][c]);
    }
    for (int c = 0; c < nh; ++c) EXPECT_EQ(h[nh + c], 0.0);
    EXPECT_NE(sig[0][0], 0.0);
  }
}

TEST(Material, ModuliAndWaveSpeed)
{
  auto m = make("j2", kTaylor);
  const double E = 117e9, nu = 0.35, rho = 8930;
  EXPECT_DOUBLE_EQ(m->bulk_modulus(), E / (3 * (1 - 2 * nu)));
  EXPECT_DOUBLE_EQ(m->shear_modulus(), E / (2 * (1 + nu)));
  // P-wave modulus E (1 - nu) / ((1 + nu)(1 - 2 nu))
  EXPECT_NEAR(m->wave_speed(rho), std::sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) / rho),
              1e-12 * 4000);
  EXPECT_EQ(m->nhistory(), 6);
  EXPECT_TRUE(m->is_plastic());
  EXPECT_FALSE(m->needs_temperature());
  EXPECT_STREQ(m->name(), "j2");
  auto l = make("linear", {{"E", 1}, {"nu", 0.2}});
  EXPECT_EQ(l->nhistory(), 0);
  EXPECT_FALSE(l->is_plastic());
  EXPECT_STREQ(l->name(), "linear");
  EXPECT_STREQ(make("neohookean", {{"E", 1}, {"nu", 0.2}, {"incremental", 1}})->name(),
               "neohookean");
  EXPECT_EQ(make("neohookean", {{"E", 1}, {"nu", 0.2}, {"incremental", 1}})->nhistory(), 6);
  EXPECT_STREQ(make("johnson_cook", jc_params(1, 0, 1))->name(), "johnson_cook");
  EXPECT_TRUE(make("johnson_cook", jc_params(0, 0, 1))->needs_temperature());
}

// the factory names the offending keyword
TEST(Material, FactoryRejectsBadInput)
{
  struct Case {
    std::string model;
    Params p;
    std::string expect;    // substring of the error
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Params jc_no_rho = jc_params(1, 1, 1);
  jc_no_rho.pop_back();    // heat
  for (auto it = jc_no_rho.begin(); it != jc_no_rho.end(); ++it)
    if (it->first == "rho") {
      jc_no_rho.erase(it);
      break;
    }
  auto with = [](Params p, const std::string &k, double v) {
    for (auto &kv : p)
      if (kv.first == k) kv.second = v;
    return p;
  };
  auto without = [](Params p, const std::string &k) {
    for (auto it = p.begin(); it != p.end(); ++it)
      if (it->first == k) {
        p.erase(it);
        break;
      }
    return p;
  };
  const std::vector<Case> cases = {
      {"plastic", {{"E", 1}, {"nu", 0.3}}, "plastic"},
      {"linear", {{"E", 1}}, "'nu'"},
      {"linear", {{"nu", 0.3}}, "'E'"},
      {"linear", {{"E", -1}, {"nu", 0.3}}, "'E'"},
      {"linear", {{"E", 0}, {"nu", 0.3}}, "'E'"},
      {"neohookean", {{"E", 1}, {"nu", 0.5}}, "'nu'"},
      {"neohookean", {{"E", 1}, {"nu", -1}}, "'nu'"},
      {"neohookean", {{"E", 1}, {"nu", 0.3}, {"Ex", 2}}, "'Ex'"},
      {"neohookean", {{"E", 1}, {"nu", 0.3}, {"E", 2}}, "'E'"},
      {"linear", {{"E", nan}, {"nu", 0.3}}, "'E'"},
      {"linear", {{"E", 1}, {"nu", 0.3}, {"incremental", 2}}, "'incremental'"},
      {"j2", {{"E", 1e9}, {"nu", 0.3}, {"sigma0", 1e6}}, "'H'"},
      {"j2", {{"E", 1e9}, {"nu", 0.3}, {"sigma0", 1e6}, {"H", 1e6}, {"Et", 1e6}}, "'Et'"},
      {"j2", {{"E", 1e9}, {"nu", 0.3}, {"sigma0", 1e6}, {"Et", 1e9}}, "'Et'"},
      {"j2", {{"E", 1e9}, {"nu", 0.3}, {"sigma0", 1e6}, {"Et", -1}}, "'Et'"},
      {"j2", {{"E", 1e9}, {"nu", 0.3}, {"sigma0", 1e6}, {"H", -1}}, "'H'"},
      {"j2", {{"E", 1e9}, {"nu", 0.3}, {"sigma0", 0}, {"H", 1}}, "'sigma0'"},
      {"j2", {{"E", 1e9}, {"nu", 0.3}, {"H", 1}}, "'sigma0'"},
      {"j2", {{"E", 1e9}, {"nu", 0.3}, {"sigma0", 1e6}, {"H", 1}, {"A", 1}}, "'A'"},
      {"johnson_cook", without(jc_params(1, 1, 1), "A"), "'A'"},
      {"johnson_cook", with(jc_params(1, 1, 1), "n", 0), "'n'"},
      {"johnson_cook", with(jc_params(1, 1, 1), "B", -1), "'B'"},
      {"johnson_cook", with(jc_params(1, 1, 1), "rate", 3), "'rate'"},
      {"johnson_cook", with(jc_params(1, 1, 1), "soften", 0.5), "'soften'"},
      {"johnson_cook", with(jc_params(1, 1, 1), "heat", -1), "'heat'"},
      {"johnson_cook", without(jc_params(1, 1, 1), "C"), "'C'"},
      {"johnson_cook", with(jc_params(1, 1, 1), "eps0", 0), "'eps0'"},
      {"johnson_cook", without(jc_params(1, 1, 1), "Tm"), "'Tm'"},
      {"johnson_cook", with(jc_params(1, 1, 1), "Tm", 200), "'Tm'"},
      {"johnson_cook", without(jc_params(1, 1, 1), "m"), "'m'"},
      {"johnson_cook", jc_no_rho, "'rho'"},
      {"johnson_cook", without(jc_params(1, 1, 1), "Cp"), "'Cp'"},
      {"johnson_cook", with(jc_params(1, 1, 1), "chi", 1.5), "'chi'"},
      {"johnson_cook",
       [&] {
         Params q = jc_params(1, 1, 1);
         q.emplace_back("sigma0", 1.0);
         return q;
       }(),
       "'sigma0'"},
  };
  for (const auto &c : cases) {
    std::string err;
    auto m = GSPH::create_material(c.model, c.p, err);
    EXPECT_EQ(m, nullptr) << c.model << " expected error " << c.expect;
    EXPECT_NE(err.find(c.expect), std::string::npos) << "error was: " << err;
  }
  // options that are off do not need their parameters
  std::string err;
  EXPECT_NE(GSPH::create_material("johnson_cook",
                                  {{"E", kEal},
                                   {"nu", kNual},
                                   {"A", kA},
                                   {"B", kB},
                                   {"n", kN},
                                   {"rate", 0},
                                   {"soften", 0},
                                   {"heat", 0}},
                                  err),
            nullptr)
      << err;
  EXPECT_TRUE(err.empty());
}

/* ---------------------------------------------------------------------- */
// The J2 update takes log(be) and exp by power series at small elastic strains and by an
// eigendecomposition at larger ones: both must give the closed-form radial return (from an
// independent, iterative eigensolver here), on either side of the switch.

namespace {
Mat3 spectral(const Mat3 &A, double (*f)(double))
{
  Eigen::SelfAdjointEigenSolver<Mat3> es(A);
  Eigen::Vector3d d = es.eigenvalues();
  for (int k = 0; k < 3; ++k) d(k) = f(d(k));
  return es.eigenvectors() * d.asDiagonal() * es.eigenvectors().transpose();
}
}    // namespace

TEST(MaterialJ2, SeriesAndSpectralPathsGiveTheClosedFormReturn)
{
  const double E = 117e9, nu = 0.35, s0 = 0.4e9, H = 0.1e9;
  const double K = E / (3.0 * (1.0 - 2.0 * nu)), G = E / (2.0 * (1.0 + nu));
  auto m = make("j2", kTaylor);
  const Mat3 Q = rotation(0.7, Eigen::Vector3d(1.0, -2.0, 0.5));
  // trial |be - I| ~ 2.3 amp: 0.005 (elastic) and 0.029 (series; the switch is at 0.03),
  // 0.040 and 0.092 (spectral); yield at amp ~ 0.0033
  for (double amp : {0.002, 0.0125, 0.0175, 0.04}) {
    const Mat3 U =
        Q * diag(std::exp(amp), std::exp(-0.3 * amp), std::exp(-0.5 * amp)) * Q.transpose();
    Point p(*m);
    p.step(U);
    const Mat3 Etr = 0.5 * spectral(U * U, [](double x) {
                       return std::log(x);
                     });
    const double theta = Etr.trace();
    const Mat3 dtr = Etr - theta / 3.0 * Mat3::Identity();
    const double qtr = std::sqrt(1.5) * 2.0 * G * dtr.norm();
    const double dep = std::max(0.0, (qtr - s0) / (3.0 * G + H));
    const Mat3 dev = (1.0 - 3.0 * G * dep / qtr) * dtr;
    const Mat3 tau = K * theta * Mat3::Identity() + 2.0 * G * dev;
    // the stretch itself is rounded (~1e-16): strains are known to that, stresses to moduli
    // times that
    EXPECT_LT((p.kirchhoff() - tau).norm(), 1e-14 * (K + 2.0 * G)) << "amp " << amp;
    EXPECT_NEAR(p.mp.eps_p, dep, 1e-15) << "amp " << amp;
    const Mat3 be = spectral(2.0 * (dev + theta / 3.0 * Mat3::Identity()), [](double x) {
      return std::exp(x);
    });
    EXPECT_LT((p.be() - be).norm(), 1e-14) << "amp " << amp;
    EXPECT_EQ(amp > 0.003, dep > 0.0);
  }
}

// a fix gsph/material defined again over deformed atoms takes its history from their stress:
// for the Hencky models the elastic strain follows from the stress exactly, so the taken
// history equals the one the model kept (elastic and plastic states, rotated, compressed),
// and a step from it gives the same stress as a step from the kept one
TEST(MaterialJ2, HistoryFromStressRecoversTheElasticState)
{
  std::vector<std::unique_ptr<Material>> models;
  models.push_back(make("j2", kTaylor));
  models.push_back(make("johnson_cook", jc_params(1, 1, 1)));
  Mat3 D;
  D << 0.6, 0.3, -0.1, 0.1, -0.45, 0.2, 0.0, 0.15, -0.3;
  for (const auto &m : models) {
    for (double amount : {1e-4, 0.3}) {    // elastic only, then well into plastic flow
      Point p(*m);
      for (int k = 1; k <= 50; ++k) {
        const Mat3 F =
            (Mat3::Identity() + amount * D * (k / 50.0)) * rotation(0.02 * k, {1, 2, -1});
        ASSERT_EQ(p.step(F), -1);
      }
      EXPECT_EQ(p.mp.eps_p > 0.0, amount > 0.01) << m->name();
      double Fr[9], h[6];
      to_row(p.F, Fr);
      ASSERT_TRUE(m->history_from_stress(Fr, p.sigma, h));
      for (int c = 0; c < 6; ++c)
        EXPECT_NEAR(h[c], p.h[c], 1e-13 * (1.0 + std::fabs(p.h[c]))) << m->name() << " " << c;
      // one more step from each: the same stress
      Point q = p;
      std::copy(h, h + 6, q.h.begin());
      const Mat3 Fn = p.F * (Mat3::Identity() + 1e-3 * D);
      ASSERT_EQ(p.step(Fn), -1);
      ASSERT_EQ(q.step(Fn), -1);
      for (int c = 0; c < 6; ++c)
        EXPECT_NEAR(q.sigma[c], p.sigma[c], 1e-12 * p.cauchy().norm()) << m->name() << " " << c;
    }
  }
  // models that keep no history, or cannot tell it from the stress, say so
  const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, s[6] = {1, 0, 0, 0, 0, 0};
  double h[6];
  EXPECT_FALSE(make("neohookean", {{"E", 1.0}, {"nu", 0.3}})->history_from_stress(I, s, h));
  EXPECT_FALSE(
      make("linear", {{"E", 1.0}, {"nu", 0.3}, {"incremental", 1}})->history_from_stress(I, s, h));
}
