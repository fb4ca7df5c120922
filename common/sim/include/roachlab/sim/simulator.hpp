// Lockstep MuJoCo simulator of the VelociRoACH with its onboard firmware (1 kHz PID, motors,
// battery, sensors). No wall clock, no threads, no I/O: time advances only in advance().
//
//   roachlab::sim::SimSettings cfg;                       // carpet arena, paper gains
//   roachlab::sim::Simulator sim(cfg);
//   sim.reset(42, {0.0, 0.0, 0.0});
//   sim.set_velocity_setpoint(300, 300);                // crank counts per ms, each side
//   sim.advance(0.1);
//   roachlab::sim::RobotTelemetry t = sim.telemetry();  // raw ints, like the robot's reply
//   roachlab::sim::GroundTruth g = sim.ground_truth();  // true pose, velocities, terrain
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/sim/firmware.hpp"
#include "roachlab/sim/terrain.hpp"

namespace roachlab::sim {

// Geometry and mass of the robot model (see docs/simulator.md for the leg mechanism).
struct RobotSettings {
  double body_length = 0.100;  // torso box [m]
  double body_width = 0.040;
  double body_height = 0.010;
  double body_mass = 0.0255;  // [kg]; legs add 6 x leg_mass
  double leg_mass = 0.0008;
  double hip_spacing = 0.045;  // front/rear hip x offset from the middle hip [m]
  double hip_y = 0.030;        // lateral hip offset from the centre line [m]
  double hip_z = 0.0;          // hip height relative to the torso centre [m]
  double leg_radius = 0.013;   // hip-to-toe distance [m]
  double toe_radius = 0.003;   // contact sphere radius [m]
  int toe_count = 1;           // contact spheres per leg, on an arc centred on the leg axis
  double toe_spread = 0.60;    // angle between neighbouring toes of one leg [rad]
  double toe_friction = 0.1;   // robot side of the contact; terrain geoms have priority
  // The shell (belly) slides: it has contact priority over the terrain, with this friction.
  double shell_friction = 0.3;
  // Centre-of-mass offset of the torso (x forward, y left) [m]; a lateral offset gives a turn bias.
  double com_x = 0.0;
  double com_y = 0.0;
  // Unmodelled yaw disturbances (leg-to-leg differences, floor irregularities): a torque about
  // world z, Ornstein-Uhlenbeck with this standard deviation [N m] and correlation time [s], plus a
  // constant bias (the real robot drifts CCW at L = R).
  double yaw_disturbance = 0.0015;
  double yaw_disturbance_tau = 0.05;
  double yaw_bias_torque = 0.0;
  // Coupling constraint softness between the three legs of a side.
  double coupling_timeconst = 0.004;
};

// Sensor noise (standard deviations, in the raw units the robot reports unless stated).
struct NoiseSettings {
  double gyro_lsb = 3.0;        // white noise per sample
  double gyro_bias_lsb = 15.0;  // per-run bias, each axis (drawn once per reset)
  double accel_lsb = 25.0;
  double accel_bias_lsb = 40.0;
  double encoder_lsb14 = 0.4;  // 14-bit encoder jitter (in 14-bit LSB)
  double bemf_raw = 12.0;
  double vbatt_raw = 2.0;
  // Scales: bemf raw = bemf_gain * k*w [V]; Vbatt raw = vbatt_gain * V.
  double bemf_gain = 80.0;           // ADC counts per volt of back-EMF
  double vbatt_gain = 1023.0 / 4.5;  // ADC counts per battery volt
  bool enabled = true;               // false: exact sensors (no noise, no bias)
};

struct SimSettings {
  ArenaSettings arena{};
  double timestep = 0.001;  // physics step [s]; must divide the 1 ms firmware tick
  RobotSettings robot{};
  FirmwareSettings firmware{};
  MotorSettings motor{};
  BatterySettings battery{};
  NoiseSettings noise{};
  bool terrain_variation = true;  // draw per-run terrain parameter variations in reset()
};

struct StartState {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

// The robot's 46-byte telemetry reply (type 0x20), field for field, raw integers.
struct RobotTelemetry {
  std::uint32_t sample_index = 0;                   // firmware ticks (1 kHz) since reset
  std::uint32_t time_us = 0;                        // robot clock
  std::int32_t posL = 0, posR = 0;                  // crank counts (65536/rev, 2 low bits zero)
  std::int32_t composL = 0, composR = 0;            // PID reference positions
  std::int16_t dcL = 0, dcR = 0;                    // duty, +/-3800
  std::int16_t gyroX = 0, gyroY = 0, gyroZ = 0;     // 16.4 LSB per deg/s, body frame
  std::int16_t accelX = 0, accelY = 0, accelZ = 0;  // 4096 LSB per g, body frame
  std::int16_t bemfL = 0, bemfR = 0;  // raw ADC (left positive, right negative walking forward)
  std::int16_t vBatt = 0;             // raw ADC
};

struct GroundTruth {
  double time = 0.0;                              // [s]
  std::array<double, 3> position{};               // world [m], z up
  std::array<double, 4> quaternion{};             // w, x, y, z (body to world)
  double roll = 0.0, pitch = 0.0, yaw = 0.0;      // ZYX Euler [rad]
  std::array<double, 3> velocity_world{};         // [m/s]
  std::array<double, 3> velocity_body{};          // [m/s], x forward, y left
  std::array<double, 3> angular_velocity_body{};  // [rad/s]
  double yaw_rate = 0.0;                          // world z angular rate [rad/s], + = CCW
  std::array<double, 2> crank_angle{};            // true crank angles L, R [rad] (since reset)
  std::array<double, 2> crank_rate{};             // [rad/s]
  std::array<double, 2> motor_current{};          // [A]
  double battery_voltage = 0.0;                   // terminal [V]
  double battery_charge = 0.0;                    // 0..1
  Terrain terrain = Terrain::kCarpet;             // under the body centre
  bool diverged = false;                          // physics blew up (state was reset to rest)
};

// Terrain parameters as drawn for the current run (after the per-run variation).
struct ActiveTerrain {
  Terrain terrain = Terrain::kCarpet;
  double friction = 0.0;
  double solref_timeconst = 0.0;
  double roughness = 0.0;
};

enum class DriveMode : std::uint8_t { kStopped, kVelocity, kPwm };

class Simulator {
 public:
  // Builds and compiles the MuJoCo model (throws std::runtime_error / std::invalid_argument on a
  // bad configuration). The simulator is at rest at the origin until reset() is called.
  explicit Simulator(const SimSettings& cfg);
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // New run: terrain variation, height fields, sensor biases, battery charge and noise streams are
  // drawn from `seed`; the robot stands at `start` with the alternating-tripod phase; time is 0,
  // encoders read 0, motors are stopped.
  void reset(std::uint64_t seed, const StartState& start = {});

  // Commands, as the robot's radio handler applies them (take effect at the next 1 kHz tick).
  void set_velocity_setpoint(std::int32_t left_counts_per_ms, std::int32_t right_counts_per_ms);
  void set_pwm(std::int32_t left_duty, std::int32_t right_duty);
  void stop_motors();
  // Zeroes encoders and PID references; returns the positions before zeroing (posL, posR).
  std::array<std::int32_t, 2> zero_position();
  void set_pid_gains(const PidGains& left, const PidGains& right);

  // Runs whole 1 kHz firmware ticks (physics substeps in between) for `seconds`, rounded to ms.
  void advance(double seconds);
  // Runs exactly n firmware ticks.
  void advance_ticks(std::int64_t n);

  RobotTelemetry telemetry() const;  // the latest 1 kHz sample
  GroundTruth ground_truth() const;
  double time() const;  // [s], a multiple of 1 ms
  std::int64_t ticks() const;
  DriveMode mode() const;
  std::array<std::int32_t, 2> setpoint() const;
  const SimSettings& config() const;
  std::array<ActiveTerrain, kTerrainCount> active_terrains() const;
  // The generated MJCF of this simulator.
  const std::string& mjcf() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// MJCF for a configuration (what Simulator compiles; height-field elevations are filled at reset).
std::string build_mjcf(const SimSettings& cfg);

// Conversions of the robot's raw units.
using roachlab::kAccelLsbPerG;
using roachlab::kGyroLsbPerDegS;
using roachlab::kStandardGravity;
double counts_to_rad(double counts);
double rad_to_counts(double rad);
// Hz (crank revolutions per second) <-> setpoint in counts per ms.
inline constexpr double kCountsPerMsPerHz = roachlab::kCountsPerMsPerRevPerS;

}  // namespace roachlab::sim
