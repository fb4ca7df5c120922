#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/planning/correction.hpp"
#include "roachlab/planning/mpc.hpp"
#include "unicycle_model.hpp"

namespace rp = roachlab::planning;
namespace rs = roachlab::state;
using planning_test::input;
using planning_test::pose_state;
using planning_test::UnicycleModel;

namespace {

using roachlab::kPi;

rp::PoseCorrectionSettings gain(double g) {
  rp::PoseCorrectionSettings s;
  s.gain = g;
  return s;
}

}  // namespace

TEST(PoseCorrection, ErrorIsTakenInTheBodyFrameOfTheStartPose) {
  rp::PoseBiasEstimator e(gain(1.0));
  // Heading +90 degrees: world +y is body forward, world -x is body left.
  const rp::Pose2 from{1.0, 1.0, kPi / 2};
  const rp::Pose2 predicted{1.0, 1.01, kPi / 2};
  const rp::Pose2 measured{0.995, 1.013, kPi / 2 + 0.02};
  ASSERT_TRUE(e.observe(from, predicted, measured));
  EXPECT_NEAR(e.bias().forward, 0.003, 1e-9);
  EXPECT_NEAR(e.bias().left, 0.005, 1e-9);
  EXPECT_NEAR(e.bias().yaw, 0.02, 1e-9);
  EXPECT_EQ(e.observations(), 1);
}

TEST(PoseCorrection, FiltersWithItsGainAndClampsAndResets) {
  rp::PoseCorrectionSettings s = gain(0.25);
  s.max_yaw_rad = 0.05;
  rp::PoseBiasEstimator e(s);
  const rp::Pose2 from{};
  // The prediction carries the estimate, so a constant true error e0 leaves e0 - b each step:
  // b(k+1) = b(k) + g (e0 - b(k)), which tends to e0.
  const double e0 = 0.008;
  for (int k = 0; k < 60; ++k) {
    const double b = e.bias().forward;
    ASSERT_TRUE(e.observe(from, {b, 0.0, 0.0}, {e0, 0.0, 0.0}));
  }
  EXPECT_NEAR(e.bias().forward, e0, 1e-6);
  // One step of the filter by hand.
  rp::PoseBiasEstimator one(s);
  one.observe(from, {0.0, 0.0, 0.0}, {0.0, 0.004, 0.0});
  EXPECT_NEAR(one.bias().left, 0.25 * 0.004, 1e-12);
  // The yaw estimate is clamped.
  for (int k = 0; k < 30; ++k)
    e.observe(from, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.3});
  EXPECT_DOUBLE_EQ(e.bias().yaw, 0.05);
  e.reset();
  EXPECT_EQ(e.bias().forward, 0.0);
  EXPECT_EQ(e.bias().yaw, 0.0);
  EXPECT_EQ(e.observations(), 0);
}

TEST(PoseCorrection, GatesAndNonFiniteValuesAreNotLearnedFrom) {
  rp::PoseBiasEstimator e(gain(0.5));
  const rp::Pose2 from{};
  EXPECT_FALSE(e.observe(from, {0.0, 0.0, 0.0}, {0.2, 0.0, 0.0}));  // 0.2 m > gate 0.1 m
  EXPECT_FALSE(e.observe(from, {0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}));  // 1 rad > gate 0.6 rad
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(e.observe(from, {0.0, 0.0, 0.0}, {nan, 0.0, 0.0}));
  EXPECT_EQ(e.rejected(), 3);
  EXPECT_EQ(e.observations(), 0);
  EXPECT_EQ(e.bias().forward, 0.0);
  // Yaw errors wrap: 2 pi - 0.01 is an error of -0.01.
  EXPECT_TRUE(e.observe(from, {0.0, 0.0, 0.0}, {0.0, 0.0, 2 * kPi - 0.01}));
  EXPECT_NEAR(e.bias().yaw, -0.005, 1e-9);
}

TEST(PoseCorrection, SettingsAreValidated) {
  EXPECT_THROW(rp::PoseBiasEstimator(gain(1.5)), std::invalid_argument);
  EXPECT_THROW(rp::PoseBiasEstimator(gain(-0.1)), std::invalid_argument);
  rp::PoseCorrectionSettings s = gain(0.2);
  s.gate_m = std::numeric_limits<double>::infinity();
  EXPECT_THROW(rp::PoseBiasEstimator{s}, std::invalid_argument);
  rp::MpcSettings ms;
  ms.correction.gain = 2.0;
  EXPECT_THROW(rp::SamplingMpc(std::make_unique<UnicycleModel>(), rp::make_sampler("rs", {}), ms),
               std::invalid_argument);
}

TEST(PoseCorrection, ModelAddsTheBiasInEachColumnsBodyFrame) {
  rp::CorrectedMotionModel m(std::make_unique<UnicycleModel>());
  UnicycleModel plain;
  rp::Matrix s(24, 2), a(2, 2), d(24, 2), d0(24, 2);
  const auto s0 = pose_state(0.0, 0.0, 0.0);
  const auto s1 = pose_state(1.0, 2.0, kPi / 2);
  for (int r = 0; r < 24; ++r) {
    s(r, 0) = static_cast<float>(s0[static_cast<std::size_t>(r)]);
    s(r, 1) = static_cast<float>(s1[static_cast<std::size_t>(r)]);
  }
  a << 4, 6, 4, 6;
  plain.predict(s, a, d0);
  m.predict(s, a, d);
  EXPECT_TRUE(d.isApprox(d0)) << "a zero bias changes nothing";

  m.set_bias({0.01, 0.002, 0.05});
  m.predict(s, a, d);
  // Column 0 heads +x: forward is +x, left is +y.
  EXPECT_NEAR(d(rs::kX, 0) - d0(rs::kX, 0), 0.01, 1e-6);
  EXPECT_NEAR(d(rs::kY, 0) - d0(rs::kY, 0), 0.002, 1e-6);
  // Column 1 heads +y: forward is +y, left is -x.
  EXPECT_NEAR(d(rs::kX, 1) - d0(rs::kX, 1), -0.002, 1e-6);
  EXPECT_NEAR(d(rs::kY, 1) - d0(rs::kY, 1), 0.01, 1e-6);
  for (int j = 0; j < 2; ++j) {
    const double yaw0 =
        std::atan2(s(rs::kSinYaw, j) + d0(rs::kSinYaw, j), s(rs::kCosYaw, j) + d0(rs::kCosYaw, j));
    const double yaw =
        std::atan2(s(rs::kSinYaw, j) + d(rs::kSinYaw, j), s(rs::kCosYaw, j) + d(rs::kCosYaw, j));
    EXPECT_NEAR(rs::wrap_angle(yaw - yaw0), 0.05, 1e-5);
  }
  // Everything else is the inner model's.
  EXPECT_EQ(d.row(rs::kVx), d0.row(rs::kVx));
}

// A robot that drifts to the left (a constant extra yaw rate the model does not know): the MPC
// with the correction holds the line much closer than without it.
TEST(PoseCorrection, RemovesTheSteadyOffsetOfADriftingRobot) {
  auto run = [](double g) {
    rp::MpcSettings ms;
    ms.horizon = 8;
    ms.samples = 300;
    ms.correction.gain = g;
    rp::SamplingMpc mpc(std::make_unique<UnicycleModel>(), rp::make_sampler("rs", ms), ms);
    rp::Task task = rp::make_task(rp::PathKind::kStraight);
    UnicycleModel plant;
    rs::State s = pose_state(0.0, 0.0, 0.0);
    double late = 0.0;
    for (int k = 0; k < 60; ++k) {
      rp::ControlInput in = input(task, s);
      in.step = k;
      const auto out = mpc.act(in);
      s = plant.step(s, out.action);
      // The drift: 0.04 rad per step to the left.
      const double yaw = std::atan2(s[rs::kSinYaw], s[rs::kCosYaw]) + 0.04;
      s[rs::kCosYaw] = std::cos(yaw);
      s[rs::kSinYaw] = std::sin(yaw);
      if (k >= 30)
        late += std::abs(s[rs::kY]) / 30.0;
    }
    return std::make_pair(late, mpc.correction().bias().yaw);
  };
  const auto [off_without, b0] = run(0.0);
  const auto [off_with, b1] = run(0.3);
  EXPECT_EQ(b0, 0.0);
  EXPECT_NEAR(b1, 0.04, 0.015) << "the estimate finds the drift";
  EXPECT_LT(off_with, 0.5 * off_without) << off_with << " vs " << off_without;
}
