#include "roachlab/twin/sim_robot_backend.hpp"

namespace roachlab::twin {
namespace {
sim::PidGains to_sim(const robot::PidGains& g) {
  sim::PidGains out;
  out.kp = g.kp;
  out.ki = g.ki;
  out.kd = g.kd;
  out.kaw = g.kaw;
  out.kff = g.kff;
  return out;
}
}  // namespace

void SimRobotBackend::set_velocity(std::int16_t left, std::int16_t right) {
  left_ = left;
  right_ = right;
  if (motors_on_)
    sim_.set_velocity_setpoint(left, right);
}

void SimRobotBackend::set_thrust(std::int16_t left, std::int16_t right) {
  // Open-loop duty bypasses the PID (the firmware's SET_THRUST_GET_IMU), motors on or not.
  sim_.set_pwm(left, right);
}

void SimRobotBackend::start_motors() {
  motors_on_ = true;
  sim_.set_velocity_setpoint(left_, right_);
}

void SimRobotBackend::stop_motors() {
  motors_on_ = false;
  sim_.stop_motors();
}

void SimRobotBackend::set_pid_gains(const robot::PidGains& left, const robot::PidGains& right) {
  sim_.set_pid_gains(to_sim(left), to_sim(right));
}

robot::ZeroPosReply SimRobotBackend::zero_position() {
  const auto before = sim_.zero_position();
  return robot::ZeroPosReply{before[0], before[1]};
}

robot::TelemetrySample SimRobotBackend::telemetry() {
  return to_protocol(sim_.telemetry());
}

robot::TelemetrySample to_protocol(const sim::RobotTelemetry& t) {
  robot::TelemetrySample s;
  s.index = t.sample_index;
  s.time_us = t.time_us;
  s.pos_l = t.posL;
  s.pos_r = t.posR;
  s.compos_l = t.composL;
  s.compos_r = t.composR;
  s.dc_l = t.dcL;
  s.dc_r = t.dcR;
  s.gyro_x = t.gyroX;
  s.gyro_y = t.gyroY;
  s.gyro_z = t.gyroZ;
  s.acc_x = t.accelX;
  s.acc_y = t.accelY;
  s.acc_z = t.accelZ;
  s.bemf_l = t.bemfL;
  s.bemf_r = t.bemfR;
  s.vbatt = t.vBatt;
  return s;
}

}  // namespace roachlab::twin
