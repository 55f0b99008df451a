// Unit tests of the quadratic-basis MLS shape values (stabilization) and of the smallest
// stretch used to scale the stabilization: exact reproduction of every quadratic field on
// regular and irregular clouds in 2D and 3D, failures where the basis is not determined, and
// the closed-form smallest eigenvalue of F^T F against Eigen.

#include "gsph_mls.h"
#include "gsph_tensor.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

using namespace GSPH;

namespace {

struct Cloud {
  std::vector<std::array<double, 3>> x;
  std::vector<double> vol, R;
  MLSNodes nodes() const
  {
    return MLSNodes{(int) x.size(), reinterpret_cast<const double(*)[3]>(x.data()), vol.data(),
                    R.data()};
  }
};

constexpr double DX = 0.1;

// n^dim lattice of spacing DX centred on the origin, perturbed by up to perturb * DX
Cloud lattice(int dim, int n, double R, double perturb, unsigned seed = 7)
{
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Cloud c;
  const int nz = dim == 3 ? n : 1;
  const double h = 0.5 * (n - 1) * DX;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        std::array<double, 3> p = {i * DX - h, j * DX - h, dim == 3 ? k * DX - h : 0.0};
        for (int d = 0; d < dim; ++d) p[d] += perturb * DX * u(gen);
        c.x.push_back(p);
        c.vol.push_back(std::pow(DX, dim) * (1.0 + 0.2 * u(gen)));
        c.R.push_back(R * (1.0 + 0.1 * u(gen)));
      }
  return c;
}

// max over the monomials 1, x_a, x_a x_b of |sum_J N_J m(x_J) - m(p)|
double quadratic_error(int dim, const Cloud &c, const double p[3], const std::vector<double> &N)
{
  double err = 0.0;
  double s0 = 0.0, s1[3] = {0, 0, 0}, s2[3][3] = {};
  for (size_t j = 0; j < c.x.size(); ++j) {
    s0 += N[j];
    for (int a = 0; a < dim; ++a) {
      s1[a] += N[j] * c.x[j][a];
      for (int b = 0; b < dim; ++b) s2[a][b] += N[j] * c.x[j][a] * c.x[j][b];
    }
  }
  err = std::fabs(s0 - 1.0);
  for (int a = 0; a < dim; ++a) {
    err = std::max(err, std::fabs(s1[a] - p[a]) / DX);
    for (int b = 0; b < dim; ++b)
      err = std::max(err, std::fabs(s2[a][b] - p[a] * p[b]) / (DX * DX));
  }
  return err;
}

class QuadraticMLS : public ::testing::TestWithParam<std::tuple<int, double>> {};

}    // namespace

TEST_P(QuadraticMLS, ReproducesQuadraticFields)
{
  const int dim = std::get<0>(GetParam());
  const double perturb = std::get<1>(GetParam());
  const Cloud c = lattice(dim, dim == 3 ? 7 : 9, 3.0 * DX, perturb);
  const MLSNodes nodes = c.nodes();
  std::vector<double> N(c.x.size());
  const double pts[3][3] = {{0.0, 0.0, 0.0}, {0.37 * DX, -0.21 * DX, 0.13 * DX}, {DX, -DX, DX}};
  for (const auto &p0 : pts) {
    double p[3] = {p0[0], p0[1], dim == 3 ? p0[2] : 0.0};
    double rc = 0.0;
    ASSERT_EQ(mls_shape_quadratic(dim, p, nodes, 3.0 * DX, N.data(), &rc), MLS_OK);
    EXPECT_GT(rc, 1e-6);
    EXPECT_LT(quadratic_error(dim, c, p, N), 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Clouds, QuadraticMLS,
                         ::testing::Combine(::testing::Values(2, 3), ::testing::Values(0.0, 0.3)));

TEST(QuadraticMLS, StabilizationDeviationVanishesForQuadraticMotionOnly)
{
  // d = x_I - sum_J N_J(X_I) x_J: zero for a quadratic motion, not for a rough one that the
  // linear basis would see in the same way
  const int dim = 2;
  const Cloud c = lattice(dim, 9, 3.0 * DX, 0.2);
  std::vector<double> N(c.x.size());
  const int I = 40;    // the centre node
  const double *p = c.x[I].data();
  ASSERT_EQ(mls_shape_quadratic(dim, p, c.nodes(), 3.0 * DX, N.data()), MLS_OK);
  auto deviation = [&](auto motion) {
    double d[2] = {motion(c.x[I].data(), 0), motion(c.x[I].data(), 1)};
    for (size_t j = 0; j < c.x.size(); ++j)
      for (int a = 0; a < 2; ++a) d[a] -= N[j] * motion(c.x[j].data(), a);
    return std::hypot(d[0], d[1]);
  };
  auto bend = [](const double *x, int a) {
    return a == 0 ? x[0] + 3.0 * x[0] * x[1] : x[1] - 1.5 * x[0] * x[0] + 0.7 * x[1] * x[1];
  };
  EXPECT_LT(deviation(bend), 1e-13);
  const double x0 = c.x[I][1];
  auto zigzag = [x0](const double *x, int a) {
    return a == 0 ? 0.01 * DX * std::cos(M_PI * std::round((x[1] - x0) / DX)) : 0.0;
  };
  EXPECT_GT(deviation(zigzag), 0.003 * DX);
}

TEST(QuadraticMLS, UndeterminedBasisFails)
{
  // a 3 x 3 patch covers the point with 9 nodes, but with R = 1.01 spacings only the 5 of the
  // cross: too few for the 6 quadratic terms in 2D
  Cloud c = lattice(2, 3, 1.01 * DX, 0.0);
  for (auto &r : c.R) r = 1.01 * DX;
  std::vector<double> N(c.x.size(), 1.0);
  const double p[3] = {0.0, 0.0, 0.0};
  double rc = 1.0;
  EXPECT_EQ(mls_shape_quadratic(2, p, c.nodes(), DX, N.data(), &rc), MLS_TOO_FEW);
  EXPECT_EQ(rc, 0.0);
  for (double v : N) EXPECT_EQ(v, 0.0);
  // nodes on two lines y = 0, y = DX: y^2 is indistinguishable from DX y
  Cloud two;
  for (int i = -3; i <= 3; ++i)
    for (int j = 0; j < 2; ++j) {
      two.x.push_back({i * DX, j * DX, 0.0});
      two.vol.push_back(DX * DX);
      two.R.push_back(4.0 * DX);
    }
  N.assign(two.x.size(), 1.0);
  EXPECT_EQ(mls_shape_quadratic(2, p, two.nodes(), DX, N.data(), &rc), MLS_ILL_CONDITIONED);
  for (double v : N) EXPECT_EQ(v, 0.0);
  // the linear basis still works there (the fix falls back to it)
  EXPECT_EQ(mls_shape(2, p, two.nodes(), DX, N.data(), nullptr), MLS_OK);
}

TEST(SmallestStretch, MatchesSingularValues)
{
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int t = 0; t < 200; ++t) {
    double F[9];
    for (double &v : F) v = u(gen);
    for (int a = 0; a < 3; ++a) F[4 * a] += 1.5;
    if (t % 4 == 0) {    // strongly anisotropic: a squeezed direction
      for (int a = 0; a < 3; ++a) F[3 + a] *= 0.05;
    }
    Eigen::Matrix3d M;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) M(a, b) = F[3 * a + b];
    const double s3 = Eigen::JacobiSVD<Eigen::Matrix3d>(M).singularValues()(2);
    EXPECT_NEAR(smallest_stretch2(3, F), s3 * s3, 1e-12 * (1.0 + s3 * s3));
    const double s2 =
        Eigen::JacobiSVD<Eigen::Matrix2d>(M.topLeftCorner<2, 2>()).singularValues()(1);
    EXPECT_NEAR(smallest_stretch2(2, F), s2 * s2, 1e-12 * (1.0 + s2 * s2));
  }
  const double I[9] = {2, 0, 0, 0, 2, 0, 0, 0, 2};
  EXPECT_DOUBLE_EQ(smallest_stretch2(3, I), 4.0);
  const double D[9] = {2.54, 0, 0, 0, 0.34, 0, 0, 0, 1};
  EXPECT_NEAR(smallest_stretch2(2, D), 0.34 * 0.34, 1e-15);
  EXPECT_NEAR(smallest_stretch2(3, D), 0.34 * 0.34, 1e-14);
}
