// The simulator twin's robot radio: it sits where the XBee module is (the master side of a
// pseudo-terminal) and answers the host exactly as the VelociRoACH does over the air: XBee API
// TX-request frames in, RX-packet frames out, carrying the robot payload protocol. It can delay,
// drop and corrupt replies, and counts exactly what it did so tests can check the gateway's
// counters against it. Pure logic: bytes and times in, bytes out; the sim service does the I/O.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "roachlab/protocol/robot_payload.hpp"
#include "roachlab/protocol/xbee.hpp"

namespace roachlab::twin {

namespace robot = protocol::robot;
namespace xbee = protocol::xbee;

// What the emulated robot does with a command: the physics + firmware model implements this.
class RobotBackend {
 public:
  virtual ~RobotBackend() = default;
  virtual void set_velocity(std::int16_t left_counts_per_ms, std::int16_t right_counts_per_ms) = 0;
  virtual void set_thrust(std::int16_t left_pwm, std::int16_t right_pwm) = 0;
  virtual void start_motors() = 0;
  virtual void stop_motors() = 0;
  virtual void set_pid_gains(const robot::PidGains& left, const robot::PidGains& right) = 0;
  // Zeroes the crank counters; returns the positions before zeroing.
  virtual robot::ZeroPosReply zero_position() = 0;
  virtual robot::TelemetrySample telemetry() = 0;
};

struct RadioEmulatorSettings {
  std::uint16_t robot_address = xbee::kRobotAddress;
  xbee::ApiMode api_mode = xbee::ApiMode::unescaped;
  std::string firmware_version = "roachlab-twin VelociRoACH v2.5 (simulated)";
  double latency_ms = 8.0;    // mean one-way delay of a reply (radio + robot processing)
  double jitter_ms = 2.0;     // uniform +/- jitter on that delay
  double loss_rate = 0.0;     // probability a reply is never sent
  double corrupt_rate = 0.0;  // probability a reply's checksum is damaged on the wire
  std::uint8_t rssi = 45;     // reported as -45 dBm
  std::uint32_t seed = 1;
};

struct RadioEmulatorStats {
  std::uint64_t frames_in = 0;          // well-formed frames received from the host
  std::uint64_t ignored_frames = 0;     // not a TX request to us, or a payload we cannot parse
  std::uint64_t commands = 0;           // commands executed
  std::uint64_t replies_sent = 0;       // replies put on the wire (including corrupted ones)
  std::uint64_t replies_dropped = 0;    // replies the emulated radio lost
  std::uint64_t replies_corrupted = 0;  // replies sent with a damaged checksum
  std::uint64_t velocity_commands = 0;  // SET_VEL_GET_IMU executed
};

class RobotRadioEmulator {
 public:
  using Clock = std::chrono::steady_clock;

  RobotRadioEmulator(RobotBackend& backend, RadioEmulatorSettings config = {});

  // Bytes the host wrote, received at `now`.
  void receive(const std::uint8_t* data, std::size_t size, Clock::time_point now);
  // Bytes whose delivery time has come (append them to the pseudo-terminal).
  std::vector<std::uint8_t> take_due(Clock::time_point now);
  // When the next queued reply is due (Clock::time_point::max() if none).
  Clock::time_point next_due() const;

  const RadioEmulatorStats& stats() const { return stats_; }
  const xbee::DeframerStats& deframer_stats() const { return deframer_.stats(); }

 private:
  void handle(const robot::DecodedCommand& command, Clock::time_point now);
  void reply(const robot::Reply& r, Clock::time_point now);

  struct Pending {
    Clock::time_point due;
    std::vector<std::uint8_t> bytes;
  };
  RobotBackend& backend_;
  RadioEmulatorSettings config_;
  xbee::Deframer deframer_;
  std::mt19937 rng_;
  std::deque<Pending> pending_;  // in due order
  RadioEmulatorStats stats_;
};

}  // namespace roachlab::twin
