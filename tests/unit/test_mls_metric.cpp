// MLS with an anisotropic kernel metric per node (kernel w(|G_J (x_J - p)| / R_J)):
// consistency must hold for any metric, and the gradient must match finite differences.
#include "gsph_mls.h"

#include "gtest/gtest.h"

#include <cmath>
#include <random>
#include <vector>

namespace {

struct Cloud {
  std::vector<double> x, vol, R, G;
};

Cloud sheared_cloud(int dim, unsigned seed)
{
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  Cloud c;
  const int m = dim == 3 ? 6 : 10;
  // lattice deformed by F = [[2.0, 0.4, 0], [0, 0.5, 0], [0, 0, 1.2]]; metric G = F^-1
  const double F[9] = {2.0, 0.4, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 1.2};
  const double G[9] = {0.5, -0.4, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0 / 1.2};
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < (dim == 3 ? m : 1); ++k) {
        const double X[3] = {i + u(gen), j + u(gen), dim == 3 ? k + u(gen) : 0.0};
        for (int a = 0; a < 3; ++a)
          c.x.push_back(F[3 * a] * X[0] + F[3 * a + 1] * X[1] + F[3 * a + 2] * X[2]);
        c.vol.push_back(1.0);
        c.R.push_back(2.0);
        for (double g : G) c.G.push_back(g);
      }
  return c;
}

void check(int dim)
{
  Cloud c = sheared_cloud(dim, 7);
  const int n = static_cast<int>(c.vol.size());
  GSPH::MLSNodes nodes{n, reinterpret_cast<const double(*)[3]>(c.x.data()), c.vol.data(),
                       c.R.data(), reinterpret_cast<const double(*)[9]>(c.G.data())};
  const double mid = dim == 3 ? 2.5 : 4.5;
  // evaluation points: interior and near the edge of the deformed cloud
  const double pts[2][3] = {{2.0 * mid + 0.4 * mid, 0.5 * mid, dim == 3 ? 1.2 * mid : 0.0},
                            {0.3, 0.2, dim == 3 ? 0.5 : 0.0}};
  std::vector<double> N(n), Np(n), Nm(n);
  std::vector<double> dN(3 * n);
  for (const auto &p : pts) {
    ASSERT_EQ(
        GSPH::mls_shape(dim, p, nodes, 2.0, N.data(), reinterpret_cast<double(*)[3]>(dN.data())),
        GSPH::MLS_OK);
    double s0 = 0.0, s1[3] = {0, 0, 0}, g0[3] = {0, 0, 0}, g1[3][3] = {};
    for (int j = 0; j < n; ++j) {
      s0 += N[j];
      for (int a = 0; a < 3; ++a) {
        s1[a] += N[j] * c.x[3 * j + a];
        g0[a] += dN[3 * j + a];
        for (int b = 0; b < 3; ++b) g1[a][b] += c.x[3 * j + a] * dN[3 * j + b];
      }
    }
    EXPECT_NEAR(s0, 1.0, 1e-12);
    for (int a = 0; a < dim; ++a) {
      EXPECT_NEAR(s1[a], p[a], 1e-11);
      EXPECT_NEAR(g0[a], 0.0, 1e-11);
      for (int b = 0; b < dim; ++b) EXPECT_NEAR(g1[a][b], a == b ? 1.0 : 0.0, 1e-11);
    }
    // gradient against central differences
    const double h = 1e-6;
    for (int k = 0; k < dim; ++k) {
      double pp[3] = {p[0], p[1], p[2]}, pm[3] = {p[0], p[1], p[2]};
      pp[k] += h;
      pm[k] -= h;
      GSPH::mls_shape(dim, pp, nodes, 2.0, Np.data(), nullptr);
      GSPH::mls_shape(dim, pm, nodes, 2.0, Nm.data(), nullptr);
      double gmax = 0.0, err = 0.0;
      for (int j = 0; j < n; ++j) {
        gmax = std::max(gmax, std::fabs(dN[3 * j + k]));
        err = std::max(err, std::fabs((Np[j] - Nm[j]) / (2 * h) - dN[3 * j + k]));
      }
      EXPECT_LT(err, 1e-6 * gmax);
    }
  }
}

}    // namespace

TEST(MLSMetric, ConsistencyAndGradient2D)
{
  check(2);
}

TEST(MLSMetric, ConsistencyAndGradient3D)
{
  check(3);
}

TEST(MLSMetric, IdentityMetricEqualsIsotropic)
{
  Cloud c = sheared_cloud(3, 3);
  const int n = static_cast<int>(c.vol.size());
  std::vector<double> I(9 * n, 0.0);
  for (int j = 0; j < n; ++j) I[9 * j] = I[9 * j + 4] = I[9 * j + 8] = 1.0;
  GSPH::MLSNodes iso{n, reinterpret_cast<const double(*)[3]>(c.x.data()), c.vol.data(), c.R.data()};
  GSPH::MLSNodes met{n, reinterpret_cast<const double(*)[3]>(c.x.data()), c.vol.data(), c.R.data(),
                     reinterpret_cast<const double(*)[9]>(I.data())};
  const double p[3] = {5.0, 1.0, 3.0};
  std::vector<double> a(n), b(n);
  ASSERT_EQ(GSPH::mls_shape(3, p, iso, 2.0, a.data(), nullptr), GSPH::MLS_OK);
  ASSERT_EQ(GSPH::mls_shape(3, p, met, 2.0, b.data(), nullptr), GSPH::MLS_OK);
  for (int j = 0; j < n; ++j) EXPECT_DOUBLE_EQ(a[j], b[j]);
}
