// Unit tests of the per-particle numerics of the reference build (gsph_build.h): the support
// metric of a deformed particle, and partner pruning with the least-norm correction that
// restores linear consistency, sum_J B_J = 0 and sum_J X_J (x) B_J = I, in 2D and 3D.

#include "gsph_build.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace GSPH;

namespace {

struct PrunedCloud {
  int dim = 3, n = 0;
  std::vector<double> x, B;
  std::vector<char> keep;
};

// a random cloud about the particle (the first node at the origin) whose gradients are
// linearly consistent but for a few tiny ones, most of them below the pruning tolerance
PrunedCloud make_cloud(int dim, int n, unsigned seed)
{
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PrunedCloud c;
  c.dim = dim;
  c.n = n;
  c.x.assign(3 * n, 0.0);
  c.B.assign(3 * n, 0.0);
  c.keep.assign(n, 1);
  for (int k = 1; k < n; k++)
    for (int a = 0; a < dim; a++) c.x[3 * k + a] = u(gen);
  for (int k = 0; k < n; k++) {
    const double scale = (k % 4 == 3) ? 1.0e-4 : 1.0;    // every fourth node nearly zero
    for (int a = 0; a < dim; a++) c.B[3 * k + a] = scale * u(gen);
  }
  return c;
}

// sum_J B_J and sum_J X_J (x) B_J - I over the kept nodes, largest entry
double consistency_error(const PrunedCloud &c)
{
  double s[3] = {0.0, 0.0, 0.0}, m[3][3] = {{0.0}};
  for (int k = 0; k < c.n; k++) {
    if (!c.keep[k]) continue;
    for (int b = 0; b < 3; b++) {
      s[b] += c.B[3 * k + b];
      for (int a = 0; a < 3; a++) m[a][b] += c.x[3 * k + a] * c.B[3 * k + b];
    }
  }
  double err = 0.0;
  for (int a = 0; a < c.dim; a++) {
    err = std::max(err, std::fabs(s[a]));
    for (int b = 0; b < c.dim; b++) err = std::max(err, std::fabs(m[a][b] - (a == b ? 1.0 : 0.0)));
  }
  return err;
}

}    // namespace

class PruneTest : public ::testing::TestWithParam<int> {};

TEST_P(PruneTest, RestoresLinearConsistency)
{
  const int dim = GetParam();
  PrunedCloud c = make_cloud(dim, dim == 3 ? 60 : 25, 4321 + dim);
  EXPECT_GT(consistency_error(c), 0.1);    // random gradients: far from consistent
  const std::vector<double> B0 = c.B;
  const int ndrop = prune_gradients(dim, c.n, c.x.data(), c.B.data(), c.keep.data(), 1.0e-2);
  int nkept = 0;
  for (int k = 0; k < c.n; k++) nkept += c.keep[k];
  EXPECT_EQ(ndrop, c.n / 4);
  EXPECT_EQ(nkept + ndrop, c.n);
  for (int k = 0; k < c.n; k++) {
    EXPECT_EQ(c.keep[k] == 0, k % 4 == 3) << "node " << k;
    if (!c.keep[k])
      for (int a = 0; a < 3; a++) EXPECT_EQ(c.B[3 * k + a], B0[3 * k + a]);
    if (dim == 2) EXPECT_EQ(c.B[3 * k + 2], 0.0);
  }
  EXPECT_LT(consistency_error(c), 1.0e-12);
}

TEST_P(PruneTest, ShapeValuesAndZeroToleranceKeepAll)
{
  const int dim = GetParam();
  PrunedCloud c = make_cloud(dim, 30, 99 + dim);
  const std::vector<double> B0 = c.B;
  EXPECT_EQ(prune_gradients(dim, c.n, c.x.data(), c.B.data(), c.keep.data(), 0.0), 0);
  for (int k = 0; k < c.n; k++) EXPECT_TRUE(c.keep[k]);
  EXPECT_EQ(c.B, B0);
  // a nonzero shape value exempts a node from pruning
  std::vector<double> N(c.n, 1.0);
  EXPECT_EQ(prune_gradients(dim, c.n, c.x.data(), c.B.data(), c.keep.data(), 1.0e-2, N.data()), 0);
  EXPECT_EQ(c.B, B0);
}

INSTANTIATE_TEST_SUITE_P(Dims, PruneTest, ::testing::Values(2, 3));

TEST(SupportMetric, FloorsSingularValues)
{
  // F = R diag(2, 0.5, 1), R a rotation about z by 30 degrees: with the compressed direction
  // floored at 1, G = diag(1/2, 1, 1) R^T (F^-1 would have 2 in place of 1); extent factor 2
  const double c = std::cos(M_PI / 6.0), s = std::sin(M_PI / 6.0);
  const double F[9] = {2.0 * c, -0.5 * s, 0.0, 2.0 * s, 0.5 * c, 0.0, 0.0, 0.0, 1.0};
  double G[9];
  EXPECT_NEAR(support_metric(F, G), 2.0, 1.0e-14);
  const double Gx[9] = {0.5 * c, 0.5 * s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0};
  for (int k = 0; k < 9; k++) EXPECT_NEAR(G[k], Gx[k], 1.0e-14) << k;
  // singular F: identity metric, the undeformed extent
  const double F0[9] = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0};
  EXPECT_EQ(support_metric(F0, G), 1.0);
  for (int k = 0; k < 9; k++) EXPECT_EQ(G[k], (k % 4 == 0) ? 1.0 : 0.0);
}

TEST(SupportMetric, CapBoundsTheStretch)
{
  // F = R diag(4, 0.5, 1.5): with cap 2 the semi-axes are 2, 1, 1.5, so G = diag(1/2, 1, 1/1.5)
  // R^T and the extent factor 2; a cap above the stretch changes nothing
  const double c = std::cos(M_PI / 6.0), s = std::sin(M_PI / 6.0);
  const double F[9] = {4.0 * c, -0.5 * s, 0.0, 4.0 * s, 0.5 * c, 0.0, 0.0, 0.0, 1.5};
  double G[9], Gfree[9], Gbig[9];
  EXPECT_NEAR(support_metric(F, G, 2.0), 2.0, 1.0e-14);
  const double Gx[9] = {0.5 * c, 0.5 * s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0 / 1.5};
  for (int k = 0; k < 9; k++) EXPECT_NEAR(G[k], Gx[k], 1.0e-14) << k;
  EXPECT_NEAR(support_metric(F, Gfree), 4.0, 1.0e-14);
  EXPECT_NEAR(support_metric(F, Gbig, 5.0), 4.0, 1.0e-14);
  for (int k = 0; k < 9; k++) EXPECT_EQ(Gbig[k], Gfree[k]) << k;
}

TEST(LargestStretch, RotatedStretchAndShear)
{
  // F = R diag(0.5, 3, 1): a rotation does not change the stretches; a simple shear of amount
  // g stretches by g/2 + sqrt(1 + g^2/4)
  const double c = std::cos(M_PI / 5.0), s = std::sin(M_PI / 5.0);
  const double F[9] = {0.5 * c, -3.0 * s, 0.0, 0.5 * s, 3.0 * c, 0.0, 0.0, 0.0, 1.0};
  EXPECT_NEAR(largest_stretch(F), 3.0, 1.0e-14);
  const double g = 1.5;
  const double S[9] = {1.0, g, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  EXPECT_NEAR(largest_stretch(S), 0.5 * g + std::sqrt(1.0 + 0.25 * g * g), 1.0e-14);
}
