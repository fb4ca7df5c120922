#include "roachlab/sim/firmware.hpp"

#include <algorithm>
#include <cmath>

namespace roachlab::sim {

void CrankPid::start(std::int32_t measured_position) {
  reference_ = measured_position;
  last_measured_ = measured_position;
  integral_ = 0;
}

void CrankPid::rebase(std::int32_t position) {
  start(position);
}

std::int16_t CrankPid::tick(std::int32_t setpoint, std::int32_t measured,
                            const FirmwareSettings& cfg) {
  // Wrapping int32 arithmetic as on the dsPIC (through uint32 to stay defined behaviour).
  reference_ = static_cast<std::int32_t>(static_cast<std::uint32_t>(reference_) +
                                         static_cast<std::uint32_t>(setpoint));
  std::int32_t err = static_cast<std::int32_t>(static_cast<std::uint32_t>(reference_) -
                                               static_cast<std::uint32_t>(measured));
  const std::int32_t emax = cfg.max_position_error;
  if (emax > 0 && (err > emax || err < -emax)) {
    err = err > 0 ? emax : -emax;
    reference_ = static_cast<std::int32_t>(static_cast<std::uint32_t>(measured) +
                                           static_cast<std::uint32_t>(err));
  }
  const std::int32_t velocity = static_cast<std::int32_t>(
      static_cast<std::uint32_t>(measured) - static_cast<std::uint32_t>(last_measured_));
  last_measured_ = measured;
  const double v_err = static_cast<double>(setpoint) - static_cast<double>(velocity);

  integral_ += err;
  double i_term = gains_.ki * static_cast<double>(integral_) / cfg.i_div;
  if (gains_.ki != 0 && std::abs(i_term) > cfg.i_term_limit) {
    i_term = std::copysign(cfg.i_term_limit, i_term);
    integral_ = static_cast<std::int64_t>(i_term * cfg.i_div / gains_.ki);
  }
  const double p_term = gains_.kp * static_cast<double>(err) / cfg.p_div;
  const double d_term = gains_.kd * v_err / cfg.d_div;
  const double ff_term = gains_.kff * static_cast<double>(setpoint) / cfg.ff_div;
  const double pre = p_term + i_term + d_term + ff_term;
  const double lim = cfg.pwm_limit;
  const double sat = std::clamp(pre, -lim, lim);
  if (gains_.kaw != 0 && gains_.ki != 0 && sat != pre) {
    const double bleed = gains_.kaw * (pre - sat) / cfg.aw_div;  // duty counts
    integral_ -= static_cast<std::int64_t>(bleed * cfg.i_div / gains_.ki);
  }
  return static_cast<std::int16_t>(std::lround(sat));
}

void Battery::reset(const BatterySettings& p, double charge) {
  p_ = p;
  charge_ = std::clamp(charge, 0.0, 1.0);
}

double Battery::open_circuit() const {
  return p_.v_empty + (p_.v_full - p_.v_empty) * charge_;
}

double Battery::terminal_voltage(const double d[2], const double w[2], const double k[2],
                                 const double r[2]) const {
  double a = 1.0;
  double b = open_circuit() - p_.internal_resistance * p_.idle_current;
  for (int j = 0; j < 2; ++j) {
    a += p_.internal_resistance * d[j] * d[j] / r[j];
    b += p_.internal_resistance * d[j] * k[j] * w[j] / r[j];
  }
  return std::max(0.0, b / a);
}

void Battery::drain(double current, double dt) {
  const double coulombs = p_.capacity_mah * 3.6;
  charge_ = std::clamp(charge_ - current * dt / coulombs, 0.0, 1.0);
}

}  // namespace roachlab::sim
