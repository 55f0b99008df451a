// Unit tests of the MLS shape functions (paper eqs. 10-23): linear reproduction of values and
// gradients on regular and irregular clouds, interior and free-surface points, 2D and 3D,
// finite-difference check of the exact gradient, degenerate clouds.

#include "gsph_mls.h"

#include "gsph_kernel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

using namespace GSPH;

namespace {

struct Cloud {
  int dim = 3;
  std::vector<std::array<double, 3>> x;
  std::vector<double> vol, R;
  MLSNodes nodes() const
  {
    return MLSNodes{(int) x.size(), reinterpret_cast<const double(*)[3]>(x.data()), vol.data(),
                    R.data()};
  }
};

static constexpr double DX = 0.1;
static constexpr double ORIGIN[3] = {0.3, -0.2, 0.5};

// n^dim block of spacing DX starting at ORIGIN; perturb = max displacement per coordinate in
// units of DX; rvar/vvar = relative random spread of support radii / volumes.
Cloud make_block(int dim, int n, double R, double perturb = 0.0, double rvar = 0.0,
                 double vvar = 0.0, unsigned seed = 1234)
{
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Cloud c;
  c.dim = dim;
  const int nz = dim == 3 ? n : 1;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        std::array<double, 3> p = {ORIGIN[0] + i * DX, ORIGIN[1] + j * DX,
                                   dim == 3 ? ORIGIN[2] + k * DX : ORIGIN[2]};
        for (int d = 0; d < dim; ++d) p[d] += perturb * DX * u(gen);
        c.x.push_back(p);
        c.vol.push_back(std::pow(DX, dim) * (1.0 + vvar * u(gen)));
        c.R.push_back(R * (1.0 + rvar * 0.5 * (1.0 + u(gen))));
      }
  return c;
}

// Points of the block [ORIGIN - DX/2, ORIGIN + (n-1/2) DX]: interior, face, edge and corner
// points on its surface (where SCNI puts box-face centroids) and the node positions themselves.
std::vector<std::array<double, 3>> probe_points(int dim, int n)
{
  const double lo = -0.5 * DX, hi = (n - 0.5) * DX, mid = 0.5 * (n - 1) * DX;
  std::vector<std::array<double, 3>> pts;
  auto add = [&](double a, double b, double c) {
    pts.push_back({ORIGIN[0] + a, ORIGIN[1] + b, ORIGIN[2] + (dim == 3 ? c : 0.0)});
  };
  add(mid, mid, mid);                                        // interior
  add(mid + 0.37 * DX, mid - 0.21 * DX, mid + 0.13 * DX);    // interior, off-node
  add(2 * DX, 1 * DX, 2 * DX);                               // on a node
  add(lo, mid + 0.3 * DX, mid - 0.2 * DX);                   // face (outside the node hull)
  add(mid - 0.1 * DX, hi, mid + 0.4 * DX);                   // face
  add(0.0, 0.0, 0.0);                                        // corner node
  add(lo, lo, mid);                                          // edge
  add(lo, lo, lo);                                           // corner of the block
  add(hi, hi, hi);                                           // opposite corner
  add(hi, 0.25 * DX, lo);                                    // edge
  return pts;
}

struct Sums {
  double s0;          // sum N - 1
  double s1[3];       // sum N x_j - p
  double g0[3];       // sum dN
  double g1[3][3];    // sum x_j (x) dN - I
};

Sums reproduction(const Cloud &c, const double p[3], int &status, double *rcond = nullptr)
{
  const int n = (int) c.x.size();
  std::vector<double> N(n);
  std::vector<std::array<double, 3>> dN(n);
  status = mls_shape(c.dim, p, c.nodes(), c.R[0], N.data(),
                     reinterpret_cast<double(*)[3]>(dN.data()), rcond);
  Sums s{};
  s.s0 = -1.0;
  for (int a = 0; a < c.dim; ++a) {
    s.s1[a] = -p[a];
    s.g1[a][a] = -1.0;
  }
  for (int j = 0; j < n; ++j) {
    s.s0 += N[j];
    for (int a = 0; a < c.dim; ++a) {
      s.s1[a] += N[j] * c.x[j][a];
      s.g0[a] += dN[j][a];
      for (int b = 0; b < c.dim; ++b) s.g1[a][b] += c.x[j][a] * dN[j][b];
    }
    if (c.dim == 2) { EXPECT_EQ(dN[j][2], 0.0); }
  }
  return s;
}

void expect_linear_reproduction(const Cloud &c, const std::vector<std::array<double, 3>> &pts)
{
  // values are O(1), positions O(1), gradients O(1/DX)
  static constexpr double tol = 1e-12;
  for (const auto &pa : pts) {
    const double *p = pa.data();
    int st = -1;
    double rc = 0.0;
    const Sums s = reproduction(c, p, st, &rc);
    ASSERT_EQ(st, MLS_OK) << "p=" << p[0] << "," << p[1] << "," << p[2];
    EXPECT_GT(rc, 1e-6);
    EXPECT_NEAR(s.s0, 0.0, tol);
    for (int a = 0; a < c.dim; ++a) {
      EXPECT_NEAR(s.s1[a], 0.0, tol) << "a=" << a;
      EXPECT_NEAR(s.g0[a], 0.0, tol / DX) << "a=" << a;
      for (int b = 0; b < c.dim; ++b) EXPECT_NEAR(s.g1[a][b], 0.0, tol) << a << b;
    }
  }
}

}    // namespace

TEST(MLS, LinearReproductionLattice2D)
{
  const Cloud c = make_block(2, 10, 2.0 * DX);
  expect_linear_reproduction(c, probe_points(2, 10));
}

TEST(MLS, LinearReproductionLattice3D)
{
  const Cloud c = make_block(3, 6, 2.0 * DX);
  expect_linear_reproduction(c, probe_points(3, 6));
}

TEST(MLS, LinearReproductionPerturbed2D)
{
  // irregular cloud with node-dependent supports and volumes
  const Cloud c = make_block(2, 10, 2.2 * DX, 0.25, 0.2, 0.3, 77);
  expect_linear_reproduction(c, probe_points(2, 10));
}

TEST(MLS, LinearReproductionPerturbed3D)
{
  const Cloud c = make_block(3, 6, 2.2 * DX, 0.25, 0.2, 0.3, 78);
  expect_linear_reproduction(c, probe_points(3, 6));
}

TEST(MLS, ZeroOutsideSupport)
{
  const Cloud c = make_block(3, 6, 2.0 * DX, 0.2, 0.0, 0.0, 5);
  const int n = (int) c.x.size();
  std::vector<double> N(n);
  std::vector<std::array<double, 3>> dN(n);
  const double p[3] = {ORIGIN[0] + 2.3 * DX, ORIGIN[1] + 2.6 * DX, ORIGIN[2] + 1.9 * DX};
  ASSERT_EQ(
      mls_shape(3, p, c.nodes(), 2.0 * DX, N.data(), reinterpret_cast<double(*)[3]>(dN.data())),
      MLS_OK);
  int inside = 0;
  for (int j = 0; j < n; ++j) {
    const double r = std::sqrt(std::pow(c.x[j][0] - p[0], 2) + std::pow(c.x[j][1] - p[1], 2) +
                               std::pow(c.x[j][2] - p[2], 2));
    if (r >= c.R[j]) {
      EXPECT_EQ(N[j], 0.0);
      EXPECT_EQ(dN[j][0], 0.0);
      EXPECT_EQ(dN[j][1], 0.0);
      EXPECT_EQ(dN[j][2], 0.0);
    } else {
      ++inside;
    }
  }
  EXPECT_GT(inside, 10);
}

// The screening copy (mls_screen_copy) only changes how the covering nodes are found: the
// shape functions, gradients, supports and rcond are bitwise those of the plain call, also with
// zero-volume nodes and more nodes than one screening block.
TEST(MLS, ScreenCopyIsBitwiseIdentical)
{
  for (int dim : {2, 3}) {
    Cloud c = make_block(dim, dim == 3 ? 6 : 12, 2.2 * DX, 0.25, 0.2, 0.3, 91);
    c.vol[7] = 0.0;
    const int n = (int) c.x.size();
    MLSNodes plain = c.nodes(), fast = c.nodes();
    std::vector<double> xs(3 * n), rr(2 * n);
    mls_screen_copy(fast, xs.data(), rr.data());
    std::vector<double> N1(n), N2(n);
    std::vector<std::array<double, 3>> dN1(n), dN2(n);
    std::vector<int> s1(n), s2(n);
    for (const auto &pa : probe_points(dim, dim == 3 ? 6 : 12)) {
      int n1 = 0, n2 = 0;
      double rc1 = 0.0, rc2 = 0.0;
      const int st1 =
          mls_shape_support(dim, pa.data(), plain, c.R[0], N1.data(),
                            reinterpret_cast<double(*)[3]>(dN1.data()), s1.data(), &n1, &rc1);
      const int st2 =
          mls_shape_support(dim, pa.data(), fast, c.R[0], N2.data(),
                            reinterpret_cast<double(*)[3]>(dN2.data()), s2.data(), &n2, &rc2);
      ASSERT_EQ(st1, st2);
      ASSERT_EQ(n1, n2);
      EXPECT_EQ(rc1, rc2);
      for (int i = 0; i < n1; ++i) EXPECT_EQ(s1[i], s2[i]);
      for (int j = 0; j < n; ++j) {
        EXPECT_EQ(N1[j], N2[j]);
        for (int a = 0; a < 3; ++a) EXPECT_EQ(dN1[j][a], dN2[j][a]);
      }
    }
  }
}

// dN against central differences of N
void expect_gradient_matches_fd(const Cloud &c, const std::vector<std::array<double, 3>> &pts)
{
  const int n = (int) c.x.size();
  const MLSNodes nodes = c.nodes();
  const double hs = c.R[0];
  std::vector<double> N(n), Np(n), Nm(n);
  std::vector<std::array<double, 3>> dN(n);
  static constexpr double h = 1e-6;    // = 1e-5 DX
  for (const auto &pa : pts) {
    ASSERT_EQ(
        mls_shape(c.dim, pa.data(), nodes, hs, N.data(), reinterpret_cast<double(*)[3]>(dN.data())),
        MLS_OK);
    double gmax = 0.0;
    for (int j = 0; j < n; ++j)
      for (int a = 0; a < c.dim; ++a) gmax = std::max(gmax, std::fabs(dN[j][a]));
    ASSERT_GT(gmax, 0.1);    // non-trivial gradients (scale 1/R ~ 4.5)
    for (int a = 0; a < c.dim; ++a) {
      auto pp = pa, pm = pa;
      pp[a] += h;
      pm[a] -= h;
      ASSERT_EQ(mls_shape(c.dim, pp.data(), nodes, hs, Np.data(), nullptr), MLS_OK);
      ASSERT_EQ(mls_shape(c.dim, pm.data(), nodes, hs, Nm.data(), nullptr), MLS_OK);
      for (int j = 0; j < n; ++j)
        EXPECT_NEAR(dN[j][a], (Np[j] - Nm[j]) / (2.0 * h), 1e-6 * gmax)
            << "node " << j << " dir " << a;
    }
  }
}

TEST(MLS, GradientMatchesFiniteDifference2D)
{
  expect_gradient_matches_fd(make_block(2, 10, 2.2 * DX, 0.25, 0.2, 0.3, 11), probe_points(2, 10));
}

TEST(MLS, GradientMatchesFiniteDifference3D)
{
  expect_gradient_matches_fd(make_block(3, 6, 2.2 * DX, 0.25, 0.2, 0.3, 12), probe_points(3, 6));
}

TEST(MLS, IndependentOfBasisScale)
{
  // hs only conditions M: N and dN are the same for any hs
  const Cloud c = make_block(3, 6, 2.2 * DX, 0.25, 0.0, 0.0, 13);
  const int n = (int) c.x.size();
  std::vector<double> N1(n), N2(n);
  std::vector<std::array<double, 3>> d1(n), d2(n);
  const double p[3] = {ORIGIN[0] + 1.7 * DX, ORIGIN[1] - 0.4 * DX, ORIGIN[2] + 2.2 * DX};
  ASSERT_EQ(
      mls_shape(3, p, c.nodes(), 2.2 * DX, N1.data(), reinterpret_cast<double(*)[3]>(d1.data())),
      MLS_OK);
  ASSERT_EQ(
      mls_shape(3, p, c.nodes(), 0.7 * DX, N2.data(), reinterpret_cast<double(*)[3]>(d2.data())),
      MLS_OK);
  for (int j = 0; j < n; ++j) {
    EXPECT_NEAR(N1[j], N2[j], 1e-13);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(d1[j][a], d2[j][a], 1e-12);
  }
}

TEST(MLS, TwoDimensionalIgnoresZ)
{
  Cloud c = make_block(2, 10, 2.2 * DX, 0.25, 0.0, 0.0, 14);
  Cloud cz = c;
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (auto &x : cz.x) x[2] = u(gen);
  const int n = (int) c.x.size();
  std::vector<double> N1(n), N2(n);
  std::vector<std::array<double, 3>> d1(n), d2(n);
  const double p[3] = {ORIGIN[0] + 3.3 * DX, ORIGIN[1] + 4.1 * DX, 17.0};
  ASSERT_EQ(
      mls_shape(2, p, c.nodes(), 2.2 * DX, N1.data(), reinterpret_cast<double(*)[3]>(d1.data())),
      MLS_OK);
  ASSERT_EQ(
      mls_shape(2, p, cz.nodes(), 2.2 * DX, N2.data(), reinterpret_cast<double(*)[3]>(d2.data())),
      MLS_OK);
  for (int j = 0; j < n; ++j) {
    EXPECT_EQ(N1[j], N2[j]);
    EXPECT_EQ(d1[j][0], d2[j][0]);
    EXPECT_EQ(d1[j][1], d2[j][1]);
    EXPECT_EQ(d2[j][2], 0.0);
  }
}

namespace {
int status_of(const Cloud &c, const double p[3], double *rcond, std::vector<double> &N)
{
  N.assign(c.x.size(), -7.0);
  std::vector<std::array<double, 3>> dN(c.x.size());
  return mls_shape(c.dim, p, c.nodes(), c.R[0], N.data(), reinterpret_cast<double(*)[3]>(dN.data()),
                   rcond);
}
}    // namespace

TEST(MLS, TooFewNodes)
{
  Cloud c;
  c.dim = 2;
  c.x = {{0.0, 0.0, 0.0}, {DX, 0.0, 0.0}, {0.0, DX, 0.0}, {5 * DX, 5 * DX, 0.0}};
  c.vol.assign(4, DX * DX);
  c.R.assign(4, 2.0 * DX);
  std::vector<double> N;
  double rc = 1.0;
  // only two nodes cover this point (the third is at distance > R)
  const double p[3] = {0.5 * DX, -1.5 * DX, 0.0};
  EXPECT_EQ(status_of(c, p, &rc, N), MLS_TOO_FEW);
  EXPECT_EQ(rc, 0.0);
  for (double v : N) EXPECT_EQ(v, 0.0);
  // three non-collinear nodes are enough in 2D
  const double q[3] = {0.3 * DX, 0.3 * DX, 0.0};
  EXPECT_EQ(status_of(c, q, &rc, N), MLS_OK);
  // but not in 3D
  c.dim = 3;
  EXPECT_EQ(status_of(c, q, &rc, N), MLS_TOO_FEW);
}

TEST(MLS, CollinearNodes2D)
{
  Cloud c;
  c.dim = 2;
  for (int i = 0; i < 6; ++i) c.x.push_back({i * DX, 0.0, 0.0});
  c.vol.assign(6, DX * DX);
  c.R.assign(6, 2.5 * DX);
  std::vector<double> N;
  double rc = 1.0;
  const double p[3] = {2.5 * DX, 0.1 * DX, 0.0};
  EXPECT_EQ(status_of(c, p, &rc, N), MLS_ILL_CONDITIONED);
  EXPECT_LT(rc, 1e-10);
  for (double v : N) EXPECT_EQ(v, 0.0);
}

TEST(MLS, CoplanarNodes3D)
{
  Cloud c = make_block(2, 6, 2.5 * DX);    // a square lattice in the plane z = ORIGIN[2]
  c.dim = 3;
  std::vector<double> N;
  double rc = 1.0;
  const double p[3] = {ORIGIN[0] + 2.5 * DX, ORIGIN[1] + 2.2 * DX, ORIGIN[2] + 0.3 * DX};
  EXPECT_EQ(status_of(c, p, &rc, N), MLS_ILL_CONDITIONED);
  EXPECT_LT(rc, 1e-10);
  // the same nodes are fine in 2D
  c.dim = 2;
  EXPECT_EQ(status_of(c, p, &rc, N), MLS_OK);
  EXPECT_GT(rc, 1e-3);
}

TEST(MLS, ConditioningThreshold)
{
  // a nearly collinear 2D cloud passes with the default threshold only if rcond >= rcond_min
  Cloud c;
  c.dim = 2;
  for (int i = 0; i < 6; ++i) c.x.push_back({i * DX, (i % 2) * 1e-3 * DX, 0.0});
  c.vol.assign(6, DX * DX);
  c.R.assign(6, 2.5 * DX);
  const int n = (int) c.x.size();
  std::vector<double> N(n);
  const double p[3] = {2.5 * DX, 0.0, 0.0};
  double rc = 0.0;
  ASSERT_EQ(mls_shape(2, p, c.nodes(), 2.5 * DX, N.data(), nullptr, &rc), MLS_OK);
  EXPECT_LT(rc, 1e-4);
  EXPECT_EQ(mls_shape(2, p, c.nodes(), 2.5 * DX, N.data(), nullptr, &rc, 2.0 * rc),
            MLS_ILL_CONDITIONED);
  EXPECT_EQ(mls_shape(2, p, c.nodes(), 2.5 * DX, N.data(), nullptr, &rc, 0.5 * rc), MLS_OK);
}

// mls_shape_accumulate (the batched quadrature of scni_gradients) gives, point for point, the
// bits of mls_shape: B = sum_f N(p_f) w_f added in the order of the points, rcond and status
// per point; numbers of points that fill the batches' pairs and groups of four or not, a node
// count that is no multiple of 4, zero-volume nodes, a node screened in with a zero weight.
// With a failing point, every status/rcond is still reported and B is left untouched.
TEST(MLS, AccumulateIsBitwiseMlsShape)
{
  // 2D and 3D, with both batch paths (four points per AVX2 register where the CPU has AVX2,
  // two per SSE2 register)
  for (int run = 0; run < 4; ++run) {
    const int dim = 2 + run % 2;
    const bool was = mls_accumulate_simd(run < 2);
    Cloud c = make_block(dim, dim == 3 ? 6 : 12, 2.2 * DX, 0.25, 0.2, 0.3, 17);
    c.vol[5] = 0.0;
    auto pts = probe_points(dim, dim == 3 ? 6 : 12);
    // a node whose kernel just reaches pts[0]: r^2 < R^2 and s < 1, but the weight rounds to
    // <= 0, so the node passes the screen and is dropped after
    const double R = c.R[0], *p0 = pts[0].data();
    bool edge = false;
    for (int k = 1; k < 100000 && !edge; ++k) {
      const double xj = p0[0] + R * (1.0 - k * 1e-9), dx = xj - p0[0];
      const double s = std::sqrt(dx * dx) * (1.0 / R);
      if (dx * dx < R * R && s < 1.0 && kernel_w(s) <= 0.0) {
        c.x.push_back({xj, p0[1], p0[2]});
        c.vol.push_back(std::pow(DX, dim));
        c.R.push_back(R);
        edge = true;
      }
    }
    ASSERT_TRUE(edge);
    // a node count not divisible by 4 (the last node block of the AVX2 screen is partial)
    if (c.x.size() % 4 == 0) {
      c.x.push_back({p0[0] + 0.3 * DX, p0[1] - 0.2 * DX, p0[2]});
      c.vol.push_back(std::pow(DX, dim));
      c.R.push_back(R);
    }
    const int n = (int) c.x.size();
    MLSNodes nodes = c.nodes();
    std::vector<double> xs(3 * n), rr(2 * n);
    mls_screen_copy(nodes, xs.data(), rr.data());
    std::mt19937 gen(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<std::array<double, 3>> wt;
    for (size_t f = 0; f < pts.size(); ++f) wt.push_back({u(gen), u(gen), u(gen)});
    MLSBatchWork work;
    // the first np points of pts, weights wt, into B
    auto accumulate = [&](int np, std::vector<std::array<double, 3>> &B, std::vector<int> &st,
                          std::vector<double> &rc) {
      return mls_shape_accumulate(dim, np, reinterpret_cast<const double(*)[3]>(pts.data()),
                                  reinterpret_cast<const double(*)[3]>(wt.data()), nodes, c.R[0],
                                  reinterpret_cast<double(*)[3]>(B.data()), st.data(), rc.data(),
                                  1e-10, work);
    };
    // groups of four points, full and partial
    for (int np : {1, 2, 3, 4, 5, 6, 7, 9, (int) pts.size()}) {
      std::vector<std::array<double, 3>> Bref(n, {0.0, 0.0, 0.0}), B(n, {0.0, 0.0, 0.0});
      std::vector<double> N(n), rcref(np), rc(np);
      std::vector<int> st(np);
      for (int f = 0; f < np; ++f) {
        ASSERT_EQ(mls_shape(dim, pts[f].data(), nodes, c.R[0], N.data(), nullptr, &rcref[f]),
                  MLS_OK);
        for (int j = 0; j < n; ++j)
          for (int a = 0; a < 3; ++a) Bref[j][a] += N[j] * wt[f][a];
      }
      ASSERT_EQ(accumulate(np, B, st, rc), MLS_OK);
      for (int f = 0; f < np; ++f) {
        EXPECT_EQ(st[f], MLS_OK);
        EXPECT_EQ(rc[f], rcref[f]);
      }
      for (int j = 0; j < n; ++j)
        for (int a = 0; a < 3; ++a) EXPECT_EQ(B[j][a], Bref[j][a]) << "run " << run << " np " << np;
    }
    // a point far from every node fails; the others are still reported
    pts.insert(pts.begin() + 3, {ORIGIN[0] + 50 * DX, ORIGIN[1], ORIGIN[2]});
    wt.push_back({1.0, 1.0, 1.0});
    const int np = (int) pts.size();
    std::vector<std::array<double, 3>> B(n, {0.5, 0.5, 0.5});
    std::vector<double> rc(np, -1.0);
    std::vector<int> st(np, -1);
    EXPECT_EQ(accumulate(np, B, st, rc), MLS_TOO_FEW);
    for (int f = 0; f < np; ++f) {
      EXPECT_EQ(st[f], f == 3 ? MLS_TOO_FEW : MLS_OK) << f;
      if (f == 3)
        EXPECT_EQ(rc[f], 0.0);
      else
        EXPECT_GT(rc[f], 1e-10);
    }
    for (const auto &b : B) EXPECT_TRUE(b[0] == 0.5 && b[1] == 0.5 && b[2] == 0.5);
    mls_accumulate_simd(was);
  }
}
