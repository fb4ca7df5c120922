#include "roachlab/state/state.hpp"

#include <cmath>

#include "roachlab/core/robot_constants.hpp"

namespace roachlab::state {

const char* state_name(int i) {
  static const char* names[kStateDim] = {"x",
                                         "y",
                                         "z",
                                         "vx",
                                         "vy",
                                         "vz",
                                         "cos_roll",
                                         "sin_roll",
                                         "cos_pitch",
                                         "sin_pitch",
                                         "cos_yaw",
                                         "sin_yaw",
                                         "wx",
                                         "wy",
                                         "wz",
                                         "cos_crank_l",
                                         "sin_crank_l",
                                         "cos_crank_r",
                                         "sin_crank_r",
                                         "crank_rate_l",
                                         "crank_rate_r",
                                         "bemf_l",
                                         "bemf_r",
                                         "vbat"};
  return (i >= 0 && i < kStateDim) ? names[i] : "?";
}

Group group_of(int i) {
  if (i <= kZ)
    return Group::kPosition;
  if (i <= kVz)
    return Group::kVelocity;
  if (i == kCosYaw || i == kSinYaw)
    return Group::kHeading;
  if (i <= kSinPitch)
    return Group::kAttitude;
  if (i <= kWz)
    return Group::kBodyRate;
  if (i <= kCrankRateR)
    return Group::kCranks;
  return Group::kMotor;
}

const char* group_name(Group g) {
  switch (g) {
    case Group::kPosition:
      return "position";
    case Group::kVelocity:
      return "velocity";
    case Group::kHeading:
      return "heading";
    case Group::kAttitude:
      return "attitude";
    case Group::kBodyRate:
      return "body_rate";
    case Group::kCranks:
      return "cranks";
    case Group::kMotor:
      return "motor";
  }
  return "?";
}

double wrap_angle(double a) {
  a = std::fmod(a + roachlab::kPi, 2.0 * roachlab::kPi);
  if (a <= 0)
    a += 2.0 * roachlab::kPi;
  return a - roachlab::kPi;
}

Euler euler_zyx(double qx, double qy, double qz, double qw) {
  const double n = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
  if (n > 0) {
    qx /= n;
    qy /= n;
    qz /= n;
    qw /= n;
  }
  Euler e;
  e.roll = std::atan2(2.0 * (qw * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy));
  const double s = 2.0 * (qw * qy - qz * qx);
  e.pitch = std::abs(s) >= 1.0 ? std::copysign(roachlab::kPi / 2, s) : std::asin(s);
  e.yaw = std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
  return e;
}

double yaw_of(const State& s) {
  return std::atan2(s[kSinYaw], s[kCosYaw]);
}

std::optional<State> StateAssembler::update(const PoseSample& pose,
                                            const TelemetrySample& telemetry) {
  const bool finite_pose = std::isfinite(pose.t) && std::isfinite(pose.x) &&
                           std::isfinite(pose.y) && std::isfinite(pose.z) &&
                           std::isfinite(pose.qx) && std::isfinite(pose.qy) &&
                           std::isfinite(pose.qz) && std::isfinite(pose.qw);
  const bool finite_telemetry =
      std::isfinite(telemetry.t) && std::isfinite(telemetry.crank_left_rad) &&
      std::isfinite(telemetry.crank_right_rad) && std::isfinite(telemetry.gyro_x) &&
      std::isfinite(telemetry.gyro_y) && std::isfinite(telemetry.gyro_z) &&
      std::isfinite(telemetry.bemf_left_v) && std::isfinite(telemetry.bemf_right_v) &&
      std::isfinite(telemetry.battery_v);
  if (!pose.valid || !finite_pose || !finite_telemetry) {
    previous_.reset();  // differences across a tracking gap would be wrong
    return std::nullopt;
  }
  State s{};
  s[kX] = pose.x;
  s[kY] = pose.y;
  s[kZ] = pose.z;
  const Euler e = euler_zyx(pose.qx, pose.qy, pose.qz, pose.qw);
  s[kCosRoll] = std::cos(e.roll);
  s[kSinRoll] = std::sin(e.roll);
  s[kCosPitch] = std::cos(e.pitch);
  s[kSinPitch] = std::sin(e.pitch);
  s[kCosYaw] = std::cos(e.yaw);
  s[kSinYaw] = std::sin(e.yaw);
  s[kWx] = telemetry.gyro_x;
  s[kWy] = telemetry.gyro_y;
  s[kWz] = telemetry.gyro_z;
  s[kCosCrankL] = std::cos(telemetry.crank_left_rad);
  s[kSinCrankL] = std::sin(telemetry.crank_left_rad);
  s[kCosCrankR] = std::cos(telemetry.crank_right_rad);
  s[kSinCrankR] = std::sin(telemetry.crank_right_rad);
  s[kBemfL] = telemetry.bemf_left_v;
  s[kBemfR] = telemetry.bemf_right_v;
  s[kVbat] = telemetry.battery_v;
  if (previous_) {
    const double dt = pose.t - previous_->pose.t;
    if (dt > 1e-4) {
      s[kVx] = (pose.x - previous_->pose.x) / dt;
      s[kVy] = (pose.y - previous_->pose.y) / dt;
      s[kVz] = (pose.z - previous_->pose.z) / dt;
    }
    const double dtt = telemetry.t - previous_->telemetry.t;
    if (dtt > 1e-4) {
      // Unwrapped angles: the difference is the true travel even across many revolutions.
      s[kCrankRateL] = (telemetry.crank_left_rad - previous_->telemetry.crank_left_rad) / dtt;
      s[kCrankRateR] = (telemetry.crank_right_rad - previous_->telemetry.crank_right_rad) / dtt;
    }
  }
  previous_ = Previous{pose, telemetry};
  return s;
}

}  // namespace roachlab::state
