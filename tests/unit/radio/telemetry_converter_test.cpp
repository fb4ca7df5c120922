// The gateway's telemetry conversion: SI units, unwrapping of 32-bit counters and clocks,
// continuity across ZERO_POS, duplicate replies.
#include "roachlab/radio/telemetry_converter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "roachlab/core/robot_constants.hpp"

namespace {

roachlab::protocol::robot::TelemetrySample sample(std::uint32_t index, std::uint32_t t_us,
                                                  std::int32_t l, std::int32_t r) {
  roachlab::protocol::robot::TelemetrySample s;
  s.index = index;
  s.time_us = t_us;
  s.pos_l = l;
  s.pos_r = r;
  s.compos_l = static_cast<std::int32_t>(static_cast<std::int64_t>(l) + 1000);
  s.compos_r = static_cast<std::int32_t>(static_cast<std::int64_t>(r) - 1000);
  s.gyro_z = 164;  // 10 deg/s
  s.acc_z = 4096;  // 1 g
  s.dc_l = 2000;
  s.vbatt = 930;
  return s;
}

TEST(TelemetryConverter, SiUnitsRatesAndRawValuesKept) {
  roachlab::radio::TelemetryConverter conv;
  roachlab::radio::TelemetryContext ctx;
  ctx.robot_id = 1;
  ctx.rssi_dbm = -40;
  conv.convert(sample(1, 1'000'000, 0, 0), ctx);
  // 0.1 s later the left crank has turned one revolution (65536 counts): 2*pi / 0.1 rad/s.
  const auto t = conv.convert(sample(2, 1'100'000, 65536, -32768), ctx);
  EXPECT_NEAR(t.crank_angle_left_rad(), 2 * roachlab::kPi, 1e-9);
  EXPECT_NEAR(t.crank_rate_left_rad_s(), 2 * roachlab::kPi / 0.1, 1e-6);
  EXPECT_NEAR(t.crank_rate_right_rad_s(), -roachlab::kPi / 0.1, 1e-6);
  EXPECT_NEAR(t.commanded_angle_left_rad(), (65536 + 1000) * 2 * roachlab::kPi / 65536, 1e-9);
  EXPECT_NEAR(t.gyro_rad_s().z(), 10.0 * roachlab::kPi / 180.0, 1e-6);
  EXPECT_NEAR(t.accel_m_s2().z(), 9.80665, 1e-6);
  EXPECT_NEAR(t.pwm_left(), 0.5, 1e-6);
  EXPECT_NEAR(t.battery_v(), 4.2, 1e-4);
  EXPECT_EQ(t.raw_pos_left(), 65536);
  EXPECT_EQ(t.raw_gyro_z(), 164);
  EXPECT_EQ(t.rssi_dbm(), -40);
}

TEST(TelemetryConverter, UnwrapsThe32BitCounterAndTheRobotClock) {
  roachlab::radio::TelemetryConverter conv;
  roachlab::radio::TelemetryContext ctx;
  const std::int32_t near_max = 2147483647 - 1000;
  conv.convert(sample(1, 4294900000u, near_max, 0), ctx);
  // 1000 counts to INT32_MAX, one more to INT32_MIN, 6535 more: 7536 counts in all, while the
  // robot's microsecond clock also wraps.
  const std::int32_t wrapped = std::numeric_limits<std::int32_t>::min() + 6535;
  const auto t = conv.convert(sample(2, 4294900000u + 100000u, wrapped, 0), ctx);
  const double before = near_max * (2 * roachlab::kPi) / 65536.0;
  EXPECT_NEAR(t.crank_angle_left_rad() - before, 7536 * 2 * roachlab::kPi / 65536.0, 1e-6);
  EXPECT_NEAR(t.crank_rate_left_rad_s(), 7536 * 2 * roachlab::kPi / 65536.0 / 0.1, 1e-3);
}

TEST(TelemetryConverter, AnglesStayContinuousAcrossZeroPos) {
  roachlab::radio::TelemetryConverter conv;
  roachlab::radio::TelemetryContext ctx;
  conv.convert(sample(1, 0, 100000, 50000), ctx);
  conv.on_zeroed(100500, 50200);  // read just before zeroing
  const auto t = conv.convert(sample(2, 100000, 300, 100), ctx);
  EXPECT_NEAR(t.crank_angle_left_rad(), (100500 + 300) * 2 * roachlab::kPi / 65536.0, 1e-9);
  EXPECT_NEAR(t.crank_angle_right_rad(), (50200 + 100) * 2 * roachlab::kPi / 65536.0, 1e-9);
}

TEST(TelemetryConverter, RepeatedSampleIsCountedAndKeepsTheRate) {
  roachlab::radio::TelemetryConverter conv;
  roachlab::radio::TelemetryContext ctx;
  conv.convert(sample(1, 0, 0, 0), ctx);
  const auto a = conv.convert(sample(2, 100000, 6554, 0), ctx);
  const auto b = conv.convert(sample(2, 100000, 6554, 0), ctx);
  EXPECT_EQ(conv.repeated_samples(), 1u);
  EXPECT_DOUBLE_EQ(a.crank_rate_left_rad_s(), b.crank_rate_left_rad_s());
}

}  // namespace
