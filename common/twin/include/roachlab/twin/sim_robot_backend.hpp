// The RobotBackend of the simulator twin: radio commands applied to the MuJoCo robot exactly as
// the onboard firmware applies them. PID_START_MOTORS enables the PID; a velocity setpoint sent
// while the motors are stopped is stored and takes effect at the next start, as on the robot.
#pragma once

#include "roachlab/sim/simulator.hpp"
#include "roachlab/twin/robot_radio_emulator.hpp"

namespace roachlab::twin {

class SimRobotBackend : public RobotBackend {
 public:
  explicit SimRobotBackend(sim::Simulator& sim) : sim_(sim) {}

  void set_velocity(std::int16_t left, std::int16_t right) override;
  void set_thrust(std::int16_t left, std::int16_t right) override;
  void start_motors() override;
  void stop_motors() override;
  void set_pid_gains(const robot::PidGains& left, const robot::PidGains& right) override;
  robot::ZeroPosReply zero_position() override;
  robot::TelemetrySample telemetry() override;

  bool motors_on() const { return motors_on_; }

 private:
  sim::Simulator& sim_;
  bool motors_on_ = false;
  std::int16_t left_ = 0, right_ = 0;
};

// The simulator's raw telemetry in the protocol's struct (field for field).
robot::TelemetrySample to_protocol(const sim::RobotTelemetry& t);

}  // namespace roachlab::twin
