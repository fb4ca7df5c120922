// The mocap binary against the simulator twin's NatNet server (Motive on the wire, unicast on
// loopback) with 10% of the frames cut short and 5% reporting the body untracked: the service
// keeps running, publishes every good frame as a RigidBodyPose in the world frame matching the
// simulated robot (named from MODELDEF once its reply is in), and its counters match what the
// server injected.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>

#include "harness.hpp"
#include "process.hpp"
#include "roachlab/io/udp_socket.hpp"
#include "roachlab/protocol/natnet.hpp"
#include "roachlab/twin/realtime_twin.hpp"

namespace {

using namespace std::chrono_literals;
using roachlab::test::ChildProcess;
constexpr int kDomain = 77;
constexpr int kForgeryDomain = 86;  // its own: ctest runs the two tests in parallel

TEST(Mocap, StreamsEveryGoodFrameAndCountsTheBadOnes) {
  roachlab::twin::TwinSettings cfg;
  cfg.seed = 5;
  cfg.start = {0.3, -0.2, 0.7};
  roachlab::twin::NatnetServerSettings natnet;
  natnet.command_port = 0;  // any free port
  natnet.corrupt_rate = 0.10;
  natnet.dropout_rate = 0.05;
  natnet.body_id = 3;
  natnet.body_name = "roach3";
  cfg.natnet = natnet;
  roachlab::twin::RealtimeTwin twin(cfg);
  twin.start();

  roachlab::dds::Participant participant(roachlab::test::loopback_config("mocap_test", kDomain));
  roachlab::test::Collector<roach::RigidBodyPose> pose_samples;
  roachlab::test::Collector<roach::ServiceStatus> statuses;
  auto pose_reader =
      participant.create_reader(roachlab::dds::topics::kRigidBodyPose, pose_samples.callback());
  auto status_reader =
      participant.create_reader(roachlab::dds::topics::kServiceStatus, statuses.callback());

  ChildProcess mocap(roachlab::test::service_argv(
      {MOCAP_PATH, "--server", "127.0.0.1", "--command-port",
       std::to_string(twin.natnet_command_port()), "--interface", "127.0.0.1"},
      kDomain));
  std::this_thread::sleep_for(4s);
  twin.stop();                          // the stream ends; the server's counts are now final
  std::this_thread::sleep_for(2500ms);  // the mocap publishes its counters once a second
  const auto sent = twin.snapshot().natnet;
  ASSERT_TRUE(mocap.running()) << "mocap died on bad input";
  mocap.kill(SIGTERM);
  EXPECT_EQ(mocap.wait(5s), 0);

  const auto poses = pose_samples.samples();
  ASSERT_GT(sent.frames_sent, 300u);  // ~3.5 s at 120 Hz
  const auto st = roachlab::test::latest_status(statuses.samples(), "mocap");
  const std::uint64_t good = sent.frames_sent - sent.frames_corrupted;
  EXPECT_GT(sent.frames_corrupted, 10u);
  EXPECT_EQ(roachlab::test::counter_of(st, "malformed_packets"), sent.frames_corrupted);
  // The first frames may arrive before the client knows the stream version (SERVERINFO is in
  // flight); every frame after that is converted.
  EXPECT_LE(good - roachlab::test::counter_of(st, "frames"), 3u);
  EXPECT_EQ(roachlab::test::counter_of(st, "poses_published"),
            roachlab::test::counter_of(st, "frames"));
  EXPECT_LE(sent.frames_untracked - roachlab::test::counter_of(st, "invalid_bodies"), 1u);
  EXPECT_GE(poses.size(), roachlab::test::counter_of(st, "poses_published") * 95 /
                              100);  // best effort on loopback

  // Valid poses are the simulated robot's, in the Z-up world frame. The idle robot drifts a few
  // hundredths of a radian over the run, so the tight check is on the newest poses.
  const auto truth = twin.snapshot().truth;
  int valid = 0, invalid = 0;
  const std::size_t newest = poses.size() > 20 ? poses.size() - 20 : 0;
  std::size_t index = 0;
  // The name comes from MODELDEF, which the client requests after SERVERINFO: frames converted
  // before its reply carry "" (the IDL's "unknown"); from the first named pose on, every one is.
  bool named = false;
  int unnamed_first = 0;
  for (const auto& p : poses) {
    EXPECT_EQ(p.body_id(), 3);
    named = named || p.name() == std::string("roach3");
    if (named)
      EXPECT_EQ(p.name(), "roach3");
    else
      ++unnamed_first;
    if (!p.tracking_valid()) {
      ++invalid;
      ++index;
      continue;
    }
    ++valid;
    const bool recent = index++ >= newest;
    const double tol = recent ? 0.002 : 0.02;
    EXPECT_NEAR(p.position_m().x(), truth.position[0], tol);
    EXPECT_NEAR(p.position_m().y(), truth.position[1], tol);
    EXPECT_NEAR(p.position_m().z(), truth.position[2], tol);
    const double yaw = std::atan2(
        2 * (p.orientation().w() * p.orientation().z() + p.orientation().x() * p.orientation().y()),
        1 - 2 * (p.orientation().y() * p.orientation().y() +
                 p.orientation().z() * p.orientation().z()));
    EXPECT_NEAR(yaw, truth.yaw, recent ? 0.005 : 0.1);
    EXPECT_NEAR(p.system_latency_s(), 0.0056, 1e-4);
  }
  EXPECT_GT(valid, 250);
  EXPECT_TRUE(named) << "no pose carried the MODELDEF name";
  // The MODELDEF round trip on loopback takes milliseconds; allow half a second of 120 Hz frames
  // for a loaded machine.
  EXPECT_LE(unnamed_first, 60) << "poses published before the MODELDEF reply named them";
  EXPECT_GT(invalid, 3);
}

// A relay in front of the twin's NatNet server stands for Motive (it forwards both ways, so the
// mocap's command socket is known to the test); a forger on another port of the same host sends
// SERVERINFO claiming another stream version and clock, and garbage, to that socket while frames
// stream. The mocap reads none of it: it keeps its stream version, publishes every good frame,
// and counts exactly the forged datagrams in foreign_datagrams.
TEST(Mocap, DatagramsNotFromTheServerAreCountedAndDropped) {
  roachlab::twin::TwinSettings cfg;
  cfg.seed = 6;
  roachlab::twin::NatnetServerSettings server;
  server.command_port = 0;
  cfg.natnet = server;
  roachlab::twin::RealtimeTwin twin(cfg);
  twin.start();

  roachlab::io::UdpSocket front("127.0.0.1", 0);  // the address the mocap calls its server
  roachlab::io::UdpSocket back("127.0.0.1", 0);   // the relay's side towards the twin
  const roachlab::io::Endpoint twin_ep{"127.0.0.1", twin.natnet_command_port()};
  std::mutex mutex;
  std::optional<roachlab::io::Endpoint> client;
  std::atomic<bool> stop{false};
  std::thread relay([&] {
    std::uint8_t buf[65536];
    while (!stop) {
      pollfd fds[2] = {{front.fd(), POLLIN, 0}, {back.fd(), POLLIN, 0}};
      if (::poll(fds, 2, 50) <= 0)
        continue;
      roachlab::io::Endpoint from;
      if (fds[0].revents & POLLIN) {
        const std::size_t n = front.receive(buf, sizeof(buf), &from, 0ms);
        // The client is whoever sends the first NatNet CONNECT; anything else reaching this port
        // (on a shared host, a DDS participant's unicast discovery can land on any free port) is
        // neither forwarded nor taken for the mocap.
        std::lock_guard<std::mutex> lock(mutex);
        const auto msg =
            roachlab::protocol::natnet::split_message(roachlab::protocol::ByteSpan(buf, n));
        if (!client && msg.ok() &&
            static_cast<roachlab::protocol::natnet::MessageId>(msg->id) ==
                roachlab::protocol::natnet::MessageId::connect)
          client = from;
        if (n > 0 && client && from.address == client->address && from.port == client->port)
          back.send_to(buf, n, twin_ep);
      }
      if (fds[1].revents & POLLIN) {
        const std::size_t n = back.receive(buf, sizeof(buf), &from, 0ms);
        std::lock_guard<std::mutex> lock(mutex);
        if (n > 0 && client)
          front.send_to(buf, n, *client);
      }
    }
  });

  roachlab::dds::Participant participant(
      roachlab::test::loopback_config("mocap_forgery_test", kForgeryDomain));
  roachlab::test::Collector<roach::RigidBodyPose> pose_samples;
  roachlab::test::Collector<roach::ServiceStatus> statuses;
  auto pose_reader =
      participant.create_reader(roachlab::dds::topics::kRigidBodyPose, pose_samples.callback());
  auto status_reader =
      participant.create_reader(roachlab::dds::topics::kServiceStatus, statuses.callback());
  ChildProcess mocap(
      roachlab::test::service_argv({MOCAP_PATH, "--server", "127.0.0.1", "--command-port",
                                    std::to_string(front.local_port()), "--interface", "127.0.0.1"},
                                   kForgeryDomain));
  std::this_thread::sleep_for(1500ms);
  std::optional<roachlab::io::Endpoint> target;
  {
    std::lock_guard<std::mutex> lock(mutex);
    target = client;
  }
  ASSERT_TRUE(target.has_value()) << "the mocap never contacted its server";

  namespace natnet = roachlab::protocol::natnet;
  natnet::ServerInfo forged;
  forged.app_name = "evil";
  forged.natnet_version = {2, 0, 0, 0};
  forged.clock_frequency = 1;
  const auto payload = natnet::encode_server_info(forged);
  ASSERT_TRUE(payload.ok());
  const auto info = natnet::encode_message(
      natnet::MessageId::server_info,
      roachlab::protocol::ByteSpan(payload.value().data(), payload.value().size()));
  ASSERT_TRUE(info.ok());
  const std::uint8_t garbage[] = {7, 0, 3, 0, 1, 2, 3};
  roachlab::io::UdpSocket forger("127.0.0.1", 0);
  const std::size_t before = pose_samples.samples().size();
  constexpr int kForged = 40;
  for (int i = 0; i < kForged; ++i) {
    if (i % 2 == 0)
      forger.send_to(info.value().data(), info.value().size(), *target);
    else
      forger.send_to(garbage, sizeof(garbage), *target);
    std::this_thread::sleep_for(25ms);  // 1 s of forgery
  }
  std::this_thread::sleep_for(2500ms);  // frames keep coming; counters are published each second
  const std::size_t during = pose_samples.samples().size() - before;
  ASSERT_TRUE(mocap.running());
  mocap.kill(SIGTERM);
  EXPECT_EQ(mocap.wait(5s), 0);
  stop = true;
  relay.join();
  twin.stop();

  // 3.5 s at 120 Hz: nearly every frame still becomes a pose.
  EXPECT_GT(during, 350u);
  const auto st = roachlab::test::latest_status(statuses.samples(), "mocap");
  EXPECT_EQ(roachlab::test::counter_of(st, "foreign_datagrams"),
            static_cast<std::uint64_t>(kForged));
  EXPECT_EQ(roachlab::test::counter_of(st, "malformed_packets"), 0u);
  EXPECT_EQ(roachlab::test::counter_of(st, "natnet_version_x100"), 300u);
}

}  // namespace
