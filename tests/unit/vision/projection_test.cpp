// The fixed random projection and the fitted standardisation.
#include "roachlab/vision/projection.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace roachlab::vision {
namespace {

TEST(RandomProjection, MatchesNumpyLegacyUniformWithSeed0) {
  // numpy: np.random.seed(0); np.random.rand(10) =
  //   0.5488135 0.71518937 0.60276338 0.54488318 0.4236548
  //   0.64589411 0.43758721 0.891773 0.96366276 0.38344152
  // and uniform(-1, 1) = -1 + 2 * rand, in row-major order.
  const double rand10[10] = {0.5488135,  0.71518937, 0.60276338, 0.54488318, 0.4236548,
                             0.64589411, 0.43758721, 0.891773,   0.96366276, 0.38344152};
  const RandomProjection p(1000, 5, 0);
  for (int k = 0; k < 10; ++k) {
    EXPECT_NEAR(p.weight(k / 5, k % 5), -1.0 + 2.0 * rand10[k], 2e-8) << k;
  }
}

TEST(RandomProjection, RangeShapeAndSeeds) {
  const RandomProjection p(1000, 5, 0);
  EXPECT_EQ(p.in_dim(), 1000);
  EXPECT_EQ(p.out_dim(), 5);
  ASSERT_EQ(p.weights().size(), 5000u);
  double sum = 0, sq = 0;
  for (double w : p.weights()) {
    ASSERT_GE(w, -1.0);
    ASSERT_LT(w, 1.0);
    sum += w;
    sq += w * w;
  }
  EXPECT_NEAR(sum / 5000, 0.0, 0.03);
  EXPECT_NEAR(sq / 5000, 1.0 / 3.0, 0.02);  // variance of U(-1, 1)
  EXPECT_EQ(RandomProjection(1000, 5, 0).weights(), p.weights());
  EXPECT_NE(RandomProjection(1000, 5, 1).weights(), p.weights());
  EXPECT_THROW(RandomProjection(0, 5, 0), std::invalid_argument);
}

TEST(RandomProjection, ApplyIsTheMatrixProduct) {
  const RandomProjection p(4, 3, 42);
  std::vector<float> out;
  p.apply({0.0f, 1.0f, 0.0f, 0.0f}, out);
  ASSERT_EQ(out.size(), 3u);
  for (int j = 0; j < 3; ++j) {
    EXPECT_FLOAT_EQ(out[j], static_cast<float>(p.weight(1, j)));
  }
  p.apply({1.0f, 2.0f, -1.0f, 0.5f}, out);
  for (int j = 0; j < 3; ++j) {
    const double expect =
        p.weight(0, j) + 2 * p.weight(1, j) - p.weight(2, j) + 0.5 * p.weight(3, j);
    EXPECT_NEAR(out[j], expect, 1e-6);
  }
  EXPECT_THROW(p.apply({1.0f}, out), std::invalid_argument);
}

TEST(Standardisation, FitsPopulationMeanAndStd) {
  const Standardisation s = Standardisation::fit({{1, 10, 5}, {3, 10, 7}, {5, 10, 9}});
  ASSERT_EQ(s.dim(), 3);
  EXPECT_FLOAT_EQ(s.mean[0], 3.0f);
  EXPECT_FLOAT_EQ(s.stddev[0], std::sqrt(8.0f / 3.0f));
  EXPECT_FLOAT_EQ(s.mean[1], 10.0f);
  EXPECT_FLOAT_EQ(s.stddev[1], 1.0f);  // constant dimension: only centred
  std::vector<float> x{5, 11, 7};
  s.apply(x);
  EXPECT_NEAR(x[0], 2.0 / std::sqrt(8.0 / 3.0), 1e-6);
  EXPECT_FLOAT_EQ(x[1], 1.0f);
  EXPECT_FLOAT_EQ(x[2], 0.0f);
  EXPECT_THROW(Standardisation::fit({{1, 2}}), std::invalid_argument);
  EXPECT_THROW(Standardisation::fit({{1, 2}, {1}}), std::invalid_argument);
  EXPECT_THROW(Standardisation::fit({{1, NAN}, {1, 2}}), std::invalid_argument);
  std::vector<float> wrong{1};
  EXPECT_THROW(s.apply(wrong), std::invalid_argument);
}

}  // namespace
}  // namespace roachlab::vision
