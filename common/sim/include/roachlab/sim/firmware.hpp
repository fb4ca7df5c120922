// Onboard behaviour of the VelociRoACH (ImageProc 2.5 firmware) as the simulator runs it:
// the 1 kHz crank PID, the DC motor + gearbox and the battery. Pure C++, no MuJoCo: testable alone.
#pragma once

#include <cstdint>

#include "roachlab/core/robot_constants.hpp"

namespace roachlab::sim {

using roachlab::kCountsPerRev;  // crank counts per revolution (roachlab/core/robot_constants.hpp)
inline constexpr int kPwmFullScale = 4000;  // duty-cycle full scale

// Gains as the robot receives them (SET_PID_GAINS, int16 each).
struct PidGains {
  std::int16_t kp = 1800;
  std::int16_t ki = 200;
  std::int16_t kd = 100;
  std::int16_t kaw = 0;
  std::int16_t kff = 0;
};

// Fixed-point scaling of the gains inside the firmware. With position error e [counts], its sum
// over the 1 kHz ticks S [counts*ticks] and the velocity error ev [counts/ms]:
//   duty = Kp*e/p_div + Ki*S/i_div + Kd*ev/d_div + Kff*setpoint/ff_div   (then saturated)
// and with Kaw != 0 the integrator is bled by Kaw*(unsaturated - saturated)/aw_div each tick.
struct FirmwareSettings {
  PidGains left{};
  PidGains right{};
  double p_div = 65536.0;
  double i_div = 16777216.0;
  double d_div = 16.0;
  double ff_div = 1.0;
  double aw_div = 1.0;
  std::int16_t pwm_limit = 3800;  // |duty| clip (of kPwmFullScale)
  // |Ki*S/i_div| is clamped to this many duty counts (integrator windup limit).
  double i_term_limit = 3800.0;
  // The reference may lead/lag the crank by at most this many counts; beyond that it is dragged
  // along (counts that cannot be caught up are dropped, as on the robot when the PWM saturates).
  std::int32_t max_position_error = 24576;
  // Each velocity command restarts the reference at the measured crank position (the lag
  // accumulated under the previous command is forgotten; the integrator is kept).
  bool restart_reference_on_command = false;
};

// One side's PID, integer state like the dsPIC's. Call tick() once per millisecond.
class CrankPid {
 public:
  void set_gains(const PidGains& g) { gains_ = g; }
  const PidGains& gains() const { return gains_; }
  // Start tracking from the measured position (PID_START_MOTORS / first setpoint after a stop).
  void start(std::int32_t measured_position);
  // Move the reference to the measured position, keeping the integrator.
  void restart_reference(std::int32_t measured_position) { reference_ = measured_position; }
  // Set the reference to `position` and clear the integrator (ZERO_POS).
  void rebase(std::int32_t position);
  // One 1 kHz step: integrate the setpoint [counts/ms] into the reference, return the duty.
  std::int16_t tick(std::int32_t setpoint_counts_per_ms, std::int32_t measured_position,
                    const FirmwareSettings& cfg);
  std::int32_t reference() const { return reference_; }
  std::int64_t integral() const { return integral_; }

 private:
  PidGains gains_{};
  std::int32_t reference_ = 0;
  std::int32_t last_measured_ = 0;
  std::int64_t integral_ = 0;
};

// Brushed DC motor + gearbox, constants referred to the crank.
//   i = (duty*V - k*w)/R,  torque at the crank = efficiency*k*i - friction
struct MotorSettings {
  double k = 0.025;                  // back-EMF / torque constant at the crank [V s/rad] = [N m/A]
  double resistance = 5.0;           // winding + driver [ohm]
  double efficiency = 0.8;           // gearbox efficiency
  double armature = 3.0e-6;          // rotor inertia reflected to the crank [kg m^2]
  double friction = 2.0e-4;          // Coulomb friction at the crank [N m]
  double viscous = 1.0e-5;           // extra viscous friction at the crank [N m s/rad]
  double strength_variation = 0.03;  // per-run, per-side relative variation of k/R (seeded)
};

// Single-cell LiPo with internal resistance, linear open-circuit curve, slow drain.
struct BatterySettings {
  double v_empty = 3.55;  // open-circuit voltage at 0 % charge [V]
  double v_full = 4.20;   // open-circuit voltage at 100 % [V]
  double capacity_mah = 300.0;
  double internal_resistance = 0.45;  // cell + wiring [ohm]
  double idle_current = 0.08;         // board + radio [A]
  double charge_min = 0.45;           // initial charge drawn uniformly in [charge_min, charge_max]
  double charge_max = 0.85;
};

class Battery {
 public:
  void reset(const BatterySettings& p, double charge);
  double open_circuit() const;
  // Terminal voltage with both motors driven at duty fractions d (in [-1, 1]) while the cranks turn
  // at w [rad/s]; solves V = Voc - Rb * (I0 + sum d_j (d_j V - k_j w_j)/R_j) exactly.
  double terminal_voltage(const double d[2], const double w[2], const double k[2],
                          const double r[2]) const;
  // Drain by `current` [A] for `dt` [s].
  void drain(double current, double dt);
  double charge() const { return charge_; }
  const BatterySettings& params() const { return p_; }

 private:
  BatterySettings p_{};
  double charge_ = 0.8;
};

}  // namespace roachlab::sim
