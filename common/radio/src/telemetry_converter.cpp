#include "roachlab/radio/telemetry_converter.hpp"

#include <cstring>

namespace roachlab::radio {
namespace {

namespace units = protocol::robot::units;

bool same(const protocol::robot::TelemetrySample& a, const protocol::robot::TelemetrySample& b) {
  return a.index == b.index && a.time_us == b.time_us && a.pos_l == b.pos_l && a.pos_r == b.pos_r &&
         a.compos_l == b.compos_l && a.compos_r == b.compos_r && a.gyro_x == b.gyro_x &&
         a.gyro_y == b.gyro_y && a.gyro_z == b.gyro_z && a.bemf_l == b.bemf_l &&
         a.bemf_r == b.bemf_r && a.vbatt == b.vbatt;
}

// Difference of two 32-bit counter readings, correct across wrap-around.
std::int64_t wrap_delta(std::int32_t now, std::int32_t before) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(now) -
                                   static_cast<std::uint32_t>(before));
}

roach::Vector3 vec(double x, double y, double z) {
  roach::Vector3 v;
  v.x(x);
  v.y(y);
  v.z(z);
  return v;
}

}  // namespace

void TelemetryConverter::on_zeroed(std::int32_t before_left, std::int32_t before_right) {
  if (!last_)
    return;
  // The next reading r relates to the old scale as before + r: shift the reference reading so
  // that wrap_delta(r, reference) = (before + r) - previous reading.
  last_->raw.pos_l = static_cast<std::int32_t>(static_cast<std::uint32_t>(last_->raw.pos_l) -
                                               static_cast<std::uint32_t>(before_left));
  last_->raw.pos_r = static_cast<std::int32_t>(static_cast<std::uint32_t>(last_->raw.pos_r) -
                                               static_cast<std::uint32_t>(before_right));
}

roach::RobotTelemetry TelemetryConverter::convert(const protocol::robot::TelemetrySample& raw,
                                                  const TelemetryContext& ctx) {
  Last next;
  next.raw = raw;
  if (last_) {
    next.pos_l = last_->pos_l + wrap_delta(raw.pos_l, last_->raw.pos_l);
    next.pos_r = last_->pos_r + wrap_delta(raw.pos_r, last_->raw.pos_r);
    const std::uint32_t dt_us = raw.time_us - last_->raw.time_us;  // wraps correctly
    if (same(raw, last_->raw)) {
      ++repeated_;
      next.rate_l = last_->rate_l;
      next.rate_r = last_->rate_r;
    } else if (dt_us > 0 && dt_us < 5'000'000) {
      const double dt = dt_us * 1e-6;
      next.rate_l = units::counts_to_rad(next.pos_l - last_->pos_l) / dt;
      next.rate_r = units::counts_to_rad(next.pos_r - last_->pos_r) / dt;
    }
  } else {
    next.pos_l = raw.pos_l;
    next.pos_r = raw.pos_r;
  }

  roach::RobotTelemetry t;
  t.robot_id(ctx.robot_id);
  t.sample_index(raw.index);
  t.robot_time_us(raw.time_us);
  t.command_send_time_ns(ctx.command_send_time_ns);
  t.gateway_receive_time_ns(ctx.receive_time_ns);
  t.crank_angle_left_rad(units::counts_to_rad(next.pos_l));
  t.crank_angle_right_rad(units::counts_to_rad(next.pos_r));
  t.crank_rate_left_rad_s(next.rate_l);
  t.crank_rate_right_rad_s(next.rate_r);
  // Commanded positions are unwrapped with the same offset as the measured ones.
  t.commanded_angle_left_rad(
      units::counts_to_rad(next.pos_l + wrap_delta(raw.compos_l, raw.pos_l)));
  t.commanded_angle_right_rad(
      units::counts_to_rad(next.pos_r + wrap_delta(raw.compos_r, raw.pos_r)));
  t.pwm_left(static_cast<float>(units::pwm_to_fraction(raw.dc_l)));
  t.pwm_right(static_cast<float>(units::pwm_to_fraction(raw.dc_r)));
  t.gyro_rad_s(vec(units::gyro_to_rad_per_s(raw.gyro_x), units::gyro_to_rad_per_s(raw.gyro_y),
                   units::gyro_to_rad_per_s(raw.gyro_z)));
  t.accel_m_s2(vec(units::accel_to_m_per_s2(raw.acc_x), units::accel_to_m_per_s2(raw.acc_y),
                   units::accel_to_m_per_s2(raw.acc_z)));
  t.bemf_left_v(static_cast<float>(raw.bemf_l * scales_.bemf_v_per_count));
  t.bemf_right_v(static_cast<float>(raw.bemf_r * scales_.bemf_v_per_count));
  t.battery_v(static_cast<float>(raw.vbatt * scales_.battery_v_per_count));
  t.raw_pos_left(raw.pos_l);
  t.raw_pos_right(raw.pos_r);
  t.raw_compos_left(raw.compos_l);
  t.raw_compos_right(raw.compos_r);
  t.raw_duty_left(raw.dc_l);
  t.raw_duty_right(raw.dc_r);
  t.raw_gyro_x(raw.gyro_x);
  t.raw_gyro_y(raw.gyro_y);
  t.raw_gyro_z(raw.gyro_z);
  t.raw_accel_x(raw.acc_x);
  t.raw_accel_y(raw.acc_y);
  t.raw_accel_z(raw.acc_z);
  t.raw_bemf_left(raw.bemf_l);
  t.raw_bemf_right(raw.bemf_r);
  t.raw_vbatt(raw.vbatt);
  t.rssi_dbm(static_cast<std::int16_t>(ctx.rssi_dbm));
  last_ = next;
  return t;
}

}  // namespace roachlab::radio
