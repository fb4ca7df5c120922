// The host side of the VelociRoACH radio link: XBee API frames carrying robot payloads over a
// byte stream (the XBee's serial port). One exchange = one command written, and for commands
// that have one, the matching reply read back within a timeout. Every malformed, unexpected or
// missing reply is counted; none throws except a vanished device (io::IoError).
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "roachlab/io/byte_stream.hpp"
#include "roachlab/protocol/robot_payload.hpp"
#include "roachlab/protocol/xbee.hpp"

namespace roachlab::radio {

namespace robot = protocol::robot;
namespace xbee = protocol::xbee;

struct LinkSettings {
  std::uint16_t robot_address = xbee::kRobotAddress;
  xbee::ApiMode api_mode = xbee::ApiMode::unescaped;
  std::chrono::milliseconds reply_timeout{80};  // < the 100 ms control period
  // The paper's gains, both sides: Kp 1800, Ki 200, Kd 100, Kaw 0, Kff 0.
  robot::PidGains gains{1800, 200, 100, 0, 0};
};

struct LinkStats {
  // From the XBee deframer:
  std::uint64_t frames_ok = 0, checksum_errors = 0, truncated_frames = 0, oversize_length = 0,
                escape_errors = 0, bytes_discarded = 0;
  // From the payloads:
  std::uint64_t replies_ok = 0;       // a reply of the expected type arrived in time
  std::uint64_t reply_timeouts = 0;   // none did
  std::uint64_t unexpected_type = 0;  // a reply of another type (late reply, wrong command)
  // A reply of the expected type that belongs to an earlier command: waiting before the command
  // was written (it came after its own exchange timed out), or followed by a newer one in the
  // same read (the newest is the reply). Counted and dropped, never returned.
  std::uint64_t stale_replies = 0;
  std::uint64_t unexpected_source = 0;  // an RX frame from another radio address
  std::uint64_t undecodable = 0;        // an RX payload that did not decode
  std::uint64_t other_frames = 0;       // XBee frames that are not RX packets (TX status, AT)
  std::uint64_t commands_sent = 0;
  double rtt_last_ms = 0, rtt_p50_ms = 0, rtt_p99_ms = 0;  // over the last 200 exchanges
};

struct Reply {
  robot::DecodedReply payload;
  int rssi_dbm = 0;
  std::chrono::steady_clock::time_point received;
  double rtt_ms = 0;
};

class RobotLink {
 public:
  RobotLink(io::ByteStream& stream, LinkSettings config = {});

  // Writes one command; if `expect` is set, waits up to the reply timeout for a reply of that
  // type and returns it (replies of other types arriving meanwhile are counted and dropped).
  std::optional<Reply> exchange(const robot::Command& command,
                                std::optional<robot::CommandCode> expect);

  // The start-up sequence pieces. Each returns false (and counts why) when the robot did not
  // answer as it should.
  std::optional<std::string> who_am_i();
  bool set_pid_gains();  // true when the robot echoed exactly the gains sent
  std::optional<robot::ZeroPosReply> zero_position();
  void start_motors();
  void stop_motors();

  // The 10 Hz control exchanges; the reply carries the telemetry sample.
  std::optional<Reply> set_velocity(std::int16_t left_counts_per_ms,
                                    std::int16_t right_counts_per_ms);
  std::optional<Reply> set_thrust(std::int16_t left_pwm, std::int16_t right_pwm);

  LinkStats stats() const;
  const LinkSettings& config() const { return config_; }
  // Time the last command's bytes were written (for latency measurements).
  std::chrono::steady_clock::time_point last_write() const { return last_write_; }

 private:
  void write_command(const robot::Command& command);
  void record_rtt(double ms);
  // Reads and drops (counting them) the replies already waiting: called before each exchange.
  void drain_stale_replies();
  // A frame's robot reply (payload and RSSI), or nullopt with the reason counted (not an RX
  // packet, another address, undecodable).
  std::optional<Reply> reply_of(const xbee::Frame& frame);

  io::ByteStream& stream_;
  LinkSettings config_;
  xbee::Deframer deframer_;
  LinkStats stats_;
  std::deque<double> rtts_;
  std::chrono::steady_clock::time_point last_write_{};
};

}  // namespace roachlab::radio
