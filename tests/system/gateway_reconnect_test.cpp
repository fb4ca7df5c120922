// The radio device disappearing and coming back (a USB adapter unplugged and plugged in): the
// gateway reports it, reopens the device, runs the start-up sequence again and resumes
// publishing telemetry, without executing a command from before the reconnection.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <thread>

#include "harness.hpp"
#include "process.hpp"
#include "roachlab/twin/realtime_twin.hpp"

namespace {
using namespace std::chrono_literals;
using roachlab::test::ChildProcess;
constexpr int kDomain = 132;

TEST(GatewayReconnect, DeviceVanishesAndReturns) {
  roachlab::dds::Participant participant(roachlab::test::loopback_config("reconnect", kDomain));
  roachlab::test::Collector<roach::RobotTelemetry> telemetry;
  roachlab::test::Collector<roach::ServiceStatus> statuses;
  auto t = participant.create_reader(roachlab::dds::topics::kRobotTelemetry, telemetry.callback());
  auto s = participant.create_reader(roachlab::dds::topics::kServiceStatus, statuses.callback());

  roachlab::twin::TwinConfig cfg;
  cfg.radio_link = "/tmp/roachlab_reconnect_" + std::to_string(getpid()) + "/radio0";
  auto twin = std::make_unique<roachlab::twin::RealtimeTwin>(cfg);
  twin->start();
  ChildProcess gateway(
      roachlab::test::service_argv({RADIO_GATEWAY_PATH, "--device", cfg.radio_link}, kDomain));
  ChildProcess drive(roachlab::test::service_argv({ROACHLAB_PATH, "drive", "--left", "4", "--right",
                                                   "4", "--duration", "12", "--wait-ms", "10000"},
                                                  kDomain));
  std::this_thread::sleep_for(3s);
  const std::size_t before = telemetry.size();
  ASSERT_GT(before, 10u) << "no telemetry before the unplug";

  twin.reset();  // unplugged: the pty and its link are gone
  std::this_thread::sleep_for(2s);
  const std::size_t while_gone = telemetry.size();
  const auto degraded = roachlab::test::latest_status(statuses.samples(), "radio_gateway");
  EXPECT_EQ(degraded.state(), roach::SERVICE_DEGRADED);
  EXPECT_NE(std::string(degraded.last_error()).find(cfg.radio_link), std::string::npos)
      << degraded.last_error();

  twin = std::make_unique<roachlab::twin::RealtimeTwin>(cfg);  // plugged back in
  twin->start();
  std::this_thread::sleep_for(4s);
  const std::size_t after = telemetry.size();
  const auto final_status = roachlab::test::latest_status(statuses.samples(), "radio_gateway");
  drive.kill(SIGTERM);
  drive.wait(5s);
  gateway.kill(SIGTERM);
  EXPECT_EQ(gateway.wait(5s), 0);
  twin->stop();

  EXPECT_LE(while_gone - before, 3u) << "telemetry while the device was gone";
  EXPECT_GT(after - while_gone, 15u) << "telemetry did not resume after the device returned";
  EXPECT_GE(roachlab::test::counter_of(final_status, "reconnects"), 1u);
  EXPECT_EQ(final_status.state(), roach::SERVICE_RUNNING);
}

}  // namespace
