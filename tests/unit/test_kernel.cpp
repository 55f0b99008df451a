// Unit tests of the quartic spline kernel (paper eq. 11).

#include "gsph_kernel.h"

#include <gtest/gtest.h>

#include <cmath>

using GSPH::kernel_dwds;
using GSPH::kernel_w;

TEST(Kernel, EndpointValues)
{
  EXPECT_DOUBLE_EQ(kernel_w(0.0), 1.0);
  EXPECT_EQ(kernel_w(1.0), 0.0);
  EXPECT_EQ(kernel_dwds(0.0), 0.0);
  EXPECT_EQ(kernel_dwds(1.0), 0.0);
}

TEST(Kernel, ZeroOutsideSupport)
{
  for (double s : {1.0, 1.0 + 1e-12, 1.3, 2.0, 100.0}) {
    EXPECT_EQ(kernel_w(s), 0.0) << "s=" << s;
    EXPECT_EQ(kernel_dwds(s), 0.0) << "s=" << s;
  }
}

TEST(Kernel, MatchesPolynomial)
{
  for (double s = 0.0; s < 1.0; s += 0.0625) {
    const double ref = 1.0 - 6.0 * s * s + 8.0 * s * s * s - 3.0 * s * s * s * s;
    EXPECT_NEAR(kernel_w(s), ref, 1e-15) << "s=" << s;
    const double dref = -12.0 * s + 24.0 * s * s - 12.0 * s * s * s;
    EXPECT_NEAR(kernel_dwds(s), dref, 1e-14) << "s=" << s;
  }
  EXPECT_DOUBLE_EQ(kernel_w(0.5), 0.3125);
}

TEST(Kernel, PositiveAndDecreasingInside)
{
  double prev = kernel_w(0.0);
  for (int i = 1; i < 1000; ++i) {
    const double s = i / 1000.0;
    const double w = kernel_w(s);
    EXPECT_GT(w, 0.0) << "s=" << s;
    EXPECT_LT(w, prev) << "s=" << s;
    EXPECT_LT(kernel_dwds(s), 0.0) << "s=" << s;
    prev = w;
  }
}

TEST(Kernel, DerivativeMatchesFiniteDifference)
{
  static constexpr double h = 1e-6;
  for (int i = 1; i < 200; ++i) {
    const double s = i / 200.0;
    const double fd = (kernel_w(s + h) - kernel_w(s - h)) / (2.0 * h);
    EXPECT_NEAR(kernel_dwds(s), fd, 1e-8) << "s=" << s;
  }
  // C1 across s = 1: one-sided differences on both sides vanish to O(h^2)
  EXPECT_NEAR((kernel_w(1.0) - kernel_w(1.0 - h)) / h, 0.0, 1e-9);
}

TEST(Kernel, SecondDerivativeVanishesAtSupportEdge)
{
  // w''(s) = 12 (3s - 1)(1 - s): C2 at s = 1, so the MLS shape functions are C2
  static constexpr double h = 1e-4;
  for (double s : {0.3, 0.7, 1.0 - 2.0 * h}) {
    const double d2 = (kernel_w(s + h) - 2.0 * kernel_w(s) + kernel_w(s - h)) / (h * h);
    EXPECT_NEAR(d2, 12.0 * (3.0 * s - 1.0) * (1.0 - s), 1e-6) << "s=" << s;
  }
}
