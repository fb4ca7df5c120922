// The simulator twin's OptiTrack: a NatNet server that behaves like Motive on the wire. It
// answers CONNECT with SERVERINFO, REQUEST_MODELDEF with MODELDEF, ECHOREQUEST with
// ECHORESPONSE, and streams FRAMEOFDATA (NatNet 3.0 by default, 4.1 selectable) at the mocap rate
// with the robot as a rigid body, in Motive's Y-up frame, unicast to every client that connected
// (and kept alive) or to a multicast group. Noise, dropouts (tracking invalid) and corrupted
// datagrams are configurable and counted.
//
// Owned by one thread (the twin's loop): poll() handles requests, maybe_send_frame() streams.
#pragma once

#include <chrono>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "roachlab/io/udp_socket.hpp"
#include "roachlab/protocol/natnet.hpp"
#include "roachlab/sim/simulator.hpp"

namespace roachlab::twin {

struct NatnetServerSettings {
  std::string address = "127.0.0.1";  // the command socket binds here
  std::uint16_t command_port = 1510;
  std::uint16_t data_port = 1511;
  bool multicast = false;
  std::string multicast_group = "239.255.42.99";
  protocol::natnet::Version version{3, 0, 0, 0};  // stream version (3.0 or 4.1)
  double rate_hz = 120.0;
  std::int32_t body_id = 1;
  std::string body_name = "velociroach";
  double position_noise_m = 0.0002;  // per axis, Gaussian
  double dropout_rate = 0.0;         // per frame: the body is reported untracked
  double corrupt_rate = 0.0;         // per frame: the datagram is cut short (always malformed)
  double latency_s = 0.0056;         // mid-exposure to transmit (PrimeX 41 at <= 180 Hz)
  std::uint32_t seed = 1;
  std::chrono::seconds client_timeout{5};  // unicast clients must keep alive
};

struct NatnetServerStats {
  std::uint64_t frames_sent = 0;       // FRAMEOFDATA datagrams sent (counting each frame once)
  std::uint64_t frames_corrupted = 0;  // of those, sent cut short
  std::uint64_t frames_untracked = 0;  // of the intact ones, body reported not tracked
  std::uint64_t requests = 0;          // command-socket messages handled
  std::uint64_t bad_requests = 0;      // command-socket datagrams that did not parse
  std::uint64_t clients = 0;           // unicast clients currently streamed to
};

class NatnetServer {
 public:
  using Clock = std::chrono::steady_clock;
  explicit NatnetServer(NatnetServerSettings config);

  // Handles pending requests on the command socket (never blocks).
  void poll(Clock::time_point now);
  // Sends a frame of `truth` if one is due at `now` (frames are spaced 1/rate_hz apart).
  void maybe_send_frame(const sim::GroundTruth& truth, Clock::time_point now);

  const NatnetServerStats& stats() const { return stats_; }
  std::uint16_t command_port() const { return command_.local_port(); }
  protocol::natnet::ModelDef model() const;
  static constexpr std::uint64_t kClockFrequency = 10'000'000;  // ticks per second

 private:
  struct Client {
    io::Endpoint endpoint;
    Clock::time_point last_heard;
  };
  void send_to(const std::vector<std::uint8_t>& message, const io::Endpoint& to);
  void remember(const io::Endpoint& from, Clock::time_point now);

  NatnetServerSettings config_;
  io::UdpSocket command_;
  io::UdpSocket data_;
  std::vector<Client> clients_;
  std::mt19937 rng_;
  std::int32_t frame_number_ = 0;
  Clock::time_point next_frame_{};
  Clock::time_point origin_;
  NatnetServerStats stats_;
};

}  // namespace roachlab::twin
