// Cross-terrain transfer (roachlab/data/transfer.hpp) on two synthetic terrains whose speed per
// Hz differs by 2.25x: the model of one terrain mispredicts the other's positions, its own
// terrain's model does not; held-out sessions are never trained on.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "roachlab/data/transfer.hpp"

using namespace roachlab;

namespace {

// 40 rollouts per terrain, 30 steps, random setpoints in [2, 9] Hz; straight ahead along +x at
// speed gain[terrain] * (L+R)/2 over each step. Rollout r belongs to session r / 4.
data::Dataset two_terrains() {
  const double gain[2] = {0.02, 0.045};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(2.0, 9.0);
  std::normal_distribution<double> noise(0.0, 1e-3);
  data::Dataset ds;
  for (int r = 0; r < 80; ++r) {
    const int terrain = r < 40 ? 0 : 1;
    double x = 0, v = 0;
    for (int k = 0; k < 30; ++k) {
      const state::Action a{u(rng), u(rng)};
      state::State s{};
      s[state::kX] = x;
      s[state::kVx] = v;
      s[state::kCosRoll] = s[state::kCosPitch] = s[state::kCosYaw] = 1.0;
      s[state::kCosCrankL] = s[state::kCosCrankR] = 1.0;
      s[state::kVbat] = 3.9;
      // Small measurement noise on every value: a value that never changes would get the output
      // normaliser's std of 1 and the untrained network's output on it would count as error.
      for (double& value : s)
        value += noise(rng);
      ds.add_row(0.1 * k, r, k, terrain, s, a);
      v = gain[terrain] * 0.5 * (a[0] + a[1]);
      x += 0.1 * v;
    }
  }
  return ds;
}

}  // namespace

TEST(DataTransfer, ModelsTransferWorseToTheOtherTerrainSplitBySession) {
  const data::Dataset ds = two_terrains();
  data::TransferSettings ts;
  ts.hidden = {32};
  ts.epochs = 150;
  ts.held_out_fraction = 0.2;
  const auto session = [](std::int32_t id) { return "s" + std::to_string(id / 4); };
  const data::TransferResult t = data::transfer_ratios(ds, {0, 1}, session, ts);
  ASSERT_EQ(t.ratio.size(), 2u);
  for (int a = 0; a < 2; ++a) {
    EXPECT_EQ(t.test_sessions[static_cast<std::size_t>(a)], 2u);  // 20% of 10 sessions
    EXPECT_EQ(t.train_sessions[static_cast<std::size_t>(a)], 8u);
    EXPECT_EQ(t.test_rollouts[static_cast<std::size_t>(a)], 8u);  // whole sessions
    EXPECT_DOUBLE_EQ(t.ratio[static_cast<std::size_t>(a)][static_cast<std::size_t>(a)], 1.0);
  }
  // k = 5 steps at 0.1 s: the true advance is 0.5 s * gain * (L+R)/2, i.e. 0.05-0.10 m on
  // terrain 0 and 2.25x that on terrain 1; the wrong gain misses by a large fraction of it.
  EXPECT_GT(t.ratio[0][1], 2.0);
  EXPECT_GT(t.ratio[1][0], 2.0);
  EXPECT_LT(t.error[0][0], 0.5 * t.error[1][0]);
  EXPECT_LT(t.error[1][1], 0.5 * t.error[0][1]);
  // Same settings, same result (one training thread).
  const data::TransferResult again = data::transfer_ratios(ds, {0, 1}, session, ts);
  EXPECT_EQ(again.error, t.error);
  // One session only: no split possible.
  EXPECT_THROW(data::transfer_ratios(
                   ds, {0}, [](std::int32_t) { return std::string("one"); }, ts),
               std::invalid_argument);
}
