// State assembly: Euler angles, finite differences, wrap-around of yaw and of crank angles.
#include "roachlab/state/state.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "roachlab/core/robot_constants.hpp"

namespace {
using namespace roachlab::state;

PoseSample pose(double t, double x, double y, double yaw) {
  PoseSample p;
  p.t = t;
  p.x = x;
  p.y = y;
  p.z = 0.05;
  p.qz = std::sin(yaw / 2);
  p.qw = std::cos(yaw / 2);
  return p;
}

TelemetrySample tele(double t, double l, double r) {
  TelemetrySample s;
  s.t = t;
  s.crank_left_rad = l;
  s.crank_right_rad = r;
  s.gyro_z = 0.5;
  s.battery_v = 3.9;
  return s;
}

TEST(State, EulerZyxOfKnownRotations) {
  const double a = 0.3, b = -0.2, c = 2.5;  // roll, pitch, yaw
  // q = qz(c) * qy(b) * qx(a)
  const double cr = std::cos(a / 2), sr = std::sin(a / 2), cp = std::cos(b / 2),
               sp = std::sin(b / 2), cy = std::cos(c / 2), sy = std::sin(c / 2);
  const double qw = cy * cp * cr + sy * sp * sr, qx = cy * cp * sr - sy * sp * cr,
               qy = cy * sp * cr + sy * cp * sr, qz = sy * cp * cr - cy * sp * sr;
  const Euler e = euler_zyx(qx, qy, qz, qw);
  EXPECT_NEAR(e.roll, a, 1e-12);
  EXPECT_NEAR(e.pitch, b, 1e-12);
  EXPECT_NEAR(e.yaw, c, 1e-12);
}

TEST(State, FiniteDifferenceVelocitiesAndRates) {
  StateAssembler as;
  ASSERT_TRUE(as.update(pose(0.0, 1.0, 2.0, 0.0), tele(0.0, 0.0, 0.0)));
  const auto s = as.update(pose(0.1, 1.03, 1.99, 0.1), tele(0.1, 3.0, 2.5));
  ASSERT_TRUE(s);
  EXPECT_NEAR((*s)[kVx], 0.3, 1e-12);
  EXPECT_NEAR((*s)[kVy], -0.1, 1e-12);
  EXPECT_NEAR((*s)[kCrankRateL], 30.0, 1e-9);
  EXPECT_NEAR((*s)[kCrankRateR], 25.0, 1e-9);
  EXPECT_NEAR(yaw_of(*s), 0.1, 1e-12);
  EXPECT_DOUBLE_EQ((*s)[kWz], 0.5);
  EXPECT_DOUBLE_EQ((*s)[kVbat], 3.9);
}

TEST(State, CrankRatesAreCorrectAcrossManyRevolutionsAndTheSinCosAreContinuous) {
  StateAssembler as;
  const double two_pi = 2 * roachlab::kPi;
  as.update(pose(0, 0, 0, 0), tele(0, 100 * two_pi - 0.1, -50 * two_pi + 0.05));
  const auto s = as.update(pose(0.1, 0, 0, 0), tele(0.1, 100 * two_pi + 3.9, -50 * two_pi - 0.15));
  ASSERT_TRUE(s);
  EXPECT_NEAR((*s)[kCrankRateL], 40.0, 1e-6);  // 4 rad in 0.1 s, across the 2*pi boundary
  EXPECT_NEAR((*s)[kCrankRateR], -2.0, 1e-6);
  EXPECT_NEAR((*s)[kCosCrankL], std::cos(3.9), 1e-9);
  EXPECT_NEAR((*s)[kSinCrankR], std::sin(-0.15), 1e-9);
}

TEST(State, YawAcrossPlusMinusPiIsContinuousInSinCos) {
  StateAssembler as;
  const auto a = as.update(pose(0, 0, 0, roachlab::kPi - 0.01), tele(0, 0, 0));
  const auto b = as.update(pose(0.1, 0, 0, -roachlab::kPi + 0.01), tele(0.1, 0, 0));
  ASSERT_TRUE(a && b);
  EXPECT_NEAR((*a)[kCosYaw], (*b)[kCosYaw], 1e-3);
  EXPECT_NEAR(wrap_angle(yaw_of(*b) - yaw_of(*a)), 0.02, 1e-9);
  EXPECT_NEAR(wrap_angle(3 * roachlab::kPi), roachlab::kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-roachlab::kPi), roachlab::kPi, 1e-12);
}

TEST(State, InvalidPoseGivesNoStateAndRestartsTheDifferences) {
  StateAssembler as;
  as.update(pose(0, 0, 0, 0), tele(0, 0, 0));
  PoseSample lost = pose(0.1, 5, 5, 0);
  lost.valid = false;
  EXPECT_FALSE(as.update(lost, tele(0.1, 1, 1)));
  const auto s = as.update(pose(0.2, 1, 1, 0), tele(0.2, 2, 2));
  ASSERT_TRUE(s);
  EXPECT_EQ((*s)[kVx], 0.0);  // no difference across the gap
}

TEST(State, NonFiniteValuesGiveNoStateAndRestartTheDifferences) {
  StateAssembler as;
  ASSERT_TRUE(as.update(pose(0, 0, 0, 0), tele(0, 0, 0)));
  TelemetrySample bad_gyro = tele(0.1, 1, 1);
  bad_gyro.gyro_z = std::nan("");
  EXPECT_FALSE(as.update(pose(0.1, 0.1, 0, 0), bad_gyro));
  PoseSample bad_quaternion = pose(0.2, 0.2, 0, 0);
  bad_quaternion.qw = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(as.update(bad_quaternion, tele(0.2, 2, 2)));
  TelemetrySample bad_time = tele(0.3, 3, 3);
  bad_time.t = std::nan("");
  EXPECT_FALSE(as.update(pose(0.3, 0.3, 0, 0), bad_time));
  const auto s = as.update(pose(0.4, 0.4, 0, 0), tele(0.4, 4, 4));
  ASSERT_TRUE(s);
  EXPECT_EQ((*s)[kVx], 0.0);
  EXPECT_EQ((*s)[kCrankRateL], 0.0);
}

TEST(State, NamesAndGroups) {
  EXPECT_STREQ(state_name(kVx), "vx");
  EXPECT_STREQ(state_name(kVbat), "vbat");
  EXPECT_EQ(group_of(kY), Group::kPosition);
  EXPECT_EQ(group_of(kSinYaw), Group::kHeading);
  EXPECT_EQ(group_of(kCrankRateR), Group::kCranks);
}

}  // namespace
