// mocap's adapter: a NatNet client (unicast CONNECT/KEEPALIVE, or multicast on a chosen
// interface) whose frames become RigidBodyPose samples at the full mocap rate, with the counters
// in ServiceStatus. One thread (run()) owns both sockets; it is the only writer.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "roachlab/dds/participant.hpp"
#include "roachlab/dds/status_reporter.hpp"
#include "roachlab/io/udp_socket.hpp"
#include "roachlab/mocap/frame_converter.hpp"
#include "roachlab/mocap/source_filter.hpp"
#include "roachlab/runtime/service_app.hpp"

namespace roachlab::mocap_service {

struct MocapSettings {
  std::string server = "127.0.0.1";  // Motive's address
  std::uint16_t command_port = 1510;
  std::uint16_t data_port = 1511;
  bool multicast = false;
  std::string multicast_group = "239.255.42.99";
  std::string interface_address = "0.0.0.0";         // local address to bind / join multicast on
  std::optional<protocol::natnet::Version> version;  // stream version; default: from SERVERINFO
  mocap::ConverterSettings converter{};
  std::chrono::milliseconds keepalive{1000};
  std::chrono::milliseconds silence_timeout{2000};  // no frames this long -> reconnect
};

class MocapNode {
 public:
  MocapNode(runtime::ServiceApp& app, dds::Participant& participant, MocapSettings config);
  void run();

 private:
  void send(const std::vector<std::uint8_t>& message);
  void handle(const std::uint8_t* data, std::size_t size);
  void drop_foreign(const io::Endpoint& from);
  void publish_counters();

  runtime::ServiceApp& app_;
  MocapSettings config_;
  mocap::SourceFilter filter_;  // only the server's datagrams are read
  dds::StatusReporter status_;
  std::unique_ptr<dds::Writer<roach::RigidBodyPose>> writer_;
  io::UdpSocket command_;
  std::unique_ptr<io::UdpSocket> data_;  // multicast only
  mocap::FrameConverter converter_;
  std::optional<protocol::natnet::Version> version_;
  std::chrono::steady_clock::time_point last_frame_{};
  std::atomic<std::uint64_t>& malformed_;
  std::atomic<std::uint64_t>& poses_published_;
  std::atomic<std::uint64_t>& connects_;
  std::atomic<std::uint64_t>& foreign_;
  std::chrono::steady_clock::time_point last_foreign_log_{};
};

}  // namespace roachlab::mocap_service
