// Chi-square cdf / survival / quantile (filter/chi_square.hpp) against Boost.Math, including the
// gate probabilities used by default (0.999) and far tails (1e-9), for the dimensions the
// filters gate (1..kMaxGateDim) and some larger ones.
#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>

#include "uwb/core/check.hpp"
#include "uwb/filter/chi_square.hpp"
#include "uwb/filter/gating.hpp"

namespace uwb::filter {
namespace {

constexpr double kRelTol = 1e-11;  // agreement with Boost (both near double precision)

TEST(ChiSquare, QuantileMatchesBoost) {
  for (int k : {1, 2, 3, 4, 5, 6, 9, 12, 16, 30, 100}) {
    const boost::math::chi_squared_distribution<double> d(k);
    for (double p : {1e-9, 0.001, 0.05, 0.5, 0.9, 0.95, 0.99, 0.999, 0.9999, 1 - 1e-9}) {
      const double ref = boost::math::quantile(d, p);
      EXPECT_NEAR(chi_square_quantile(p, k), ref, kRelTol * ref) << "k " << k << " p " << p;
    }
  }
}

TEST(ChiSquare, CdfAndSurvivalMatchBoost) {
  for (int k : {1, 2, 3, 7, 16, 40}) {
    const boost::math::chi_squared_distribution<double> d(k);
    for (double x : {1e-6, 0.1, 1.0, 3.0, 10.0, 30.0, 80.0}) {
      EXPECT_NEAR(chi_square_cdf(x, k), boost::math::cdf(d, x), 1e-13) << k << " " << x;
      const double sf = boost::math::cdf(boost::math::complement(d, x));
      EXPECT_NEAR(chi_square_sf(x, k), sf, 1e-11 * sf + 1e-300) << k << " " << x;
    }
  }
  EXPECT_EQ(chi_square_cdf(0, 3), 0.0);
  EXPECT_EQ(chi_square_cdf(-1, 3), 0.0);
  EXPECT_EQ(chi_square_sf(-1, 3), 1.0);
}

TEST(ChiSquare, GateTableAndKnownValues) {
  const GateTable g(0.999);
  EXPECT_NEAR(g(1), 10.827566170662733, 1e-9);  // (Phi^-1(0.9995))^2
  EXPECT_NEAR(g(2), -2 * std::log(0.001), 1e-10);  // closed form for 2 dof
  EXPECT_NEAR(g(3), 16.266236196238129, 1e-9);
}

TEST(ChiSquare, PreconditionsFailLoudly) {
  EXPECT_THROW(chi_square_quantile(0.0, 2), PreconditionError);
  EXPECT_THROW(chi_square_quantile(1.0, 2), PreconditionError);
  EXPECT_THROW(chi_square_quantile(0.5, 0), PreconditionError);
}

}  // namespace
}  // namespace uwb::filter
