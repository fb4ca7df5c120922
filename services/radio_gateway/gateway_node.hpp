// radio_gateway's adapter: MotorCommand (DDS) -> CommandGate -> RobotLink (serial device), and the
// robot's telemetry replies -> RobotTelemetry (DDS), with link health in ServiceStatus.
//
// Threads: Fast DDS's listener thread only offers commands to the gate (under a mutex) and wakes
// the link thread; the link thread (run()) owns the serial device and the RobotLink, and is the
// only one that writes to the robot.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>

#include "roachlab/dds/participant.hpp"
#include "roachlab/dds/status_reporter.hpp"
#include "roachlab/io/serial_port.hpp"
#include "roachlab/radio/command_gate.hpp"
#include "roachlab/radio/robot_link.hpp"
#include "roachlab/radio/telemetry_converter.hpp"
#include "roachlab/runtime/service_app.hpp"

namespace roachlab::radio_gateway_service {

struct GatewaySettings {
  std::string device = "/dev/ttyUSB0";
  int baud = 57600;
  radio::LinkSettings link{};
  radio::GateSettings gate{};
  radio::TelemetryScales scales{};
  // Exchange period while no new command arrives (the current setpoint is repeated): bounds
  // the age of the telemetry the planner plans from.
  std::chrono::milliseconds period{25};
  std::chrono::milliseconds reconnect_delay{1000};
};

class GatewayNode {
 public:
  GatewayNode(runtime::ServiceApp& app, dds::Participant& participant, GatewaySettings config);

  // Before anything else at start-up (before DDS): one PID_STOP_MOTORS to the robot, which has no
  // watchdog and keeps a dead gateway's last setpoint. Best effort: false (nothing sent) if the
  // device cannot be opened now; the start-up sequence stops the motors again when it connects.
  static bool stop_robot_at_start(const GatewaySettings& config);
  // Runs until the app is stopped: connects, runs the start-up sequence, exchanges commands and
  // telemetry, reconnects when the device vanishes, and stops the robot on the way out.
  void run();

 private:
  void on_command(const roach::MotorCommand& command, const std::string& writer);
  // RUNNING with `detail`, or DEGRADED while more than one command writer delivers.
  void set_running(const std::string& detail = {});
  void on_event(const dds::Event& event);
  bool connect_and_start(radio::RobotLink& link);
  void control(radio::RobotLink& link);
  void publish_telemetry(const radio::Reply& reply, std::chrono::steady_clock::time_point sent);
  void update_link_counters(const radio::RobotLink& link);
  void record_loop_latency(const radio::Decision& d, const radio::RobotLink& link);

  runtime::ServiceApp& app_;
  GatewaySettings config_;
  dds::StatusReporter status_;
  std::unique_ptr<dds::Writer<roach::RobotTelemetry>> telemetry_writer_;
  std::unique_ptr<dds::Reader<roach::MotorCommand>> command_reader_;
  radio::TelemetryConverter converter_;
  std::deque<double> loop_latency_ms_;  // mocap frame received -> command bytes written
  std::uint32_t last_measured_sequence_ = 0;
  bool measured_any_ = false;

  std::mutex mutex_;
  std::condition_variable wake_;
  radio::CommandGate gate_;       // guarded by mutex_
  radio::WriterTracker writers_;  // guarded by mutex_
  bool new_command_ = false;      // guarded by mutex_

  std::atomic<std::uint64_t>& commands_received_;
  std::atomic<std::uint64_t>& commands_rejected_;
  std::atomic<std::uint64_t>& failsafe_entries_;
  std::atomic<std::uint64_t>& telemetry_published_;
  std::atomic<std::uint64_t>& reconnects_;
  std::atomic<std::uint64_t>& clamped_;
};

}  // namespace roachlab::radio_gateway_service
