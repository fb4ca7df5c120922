// `roachlab monitor` against a running stack: sim, radio_gateway, mocap and the planner
// (explore mode: random driving) as processes on one loopback domain. The monitor's verbs run as
// the roachlab binary; their JSON output is parsed (roachlab_data's RFC 8259 parser) and checked:
// participants with their service, host and pid; topics with types, writers and readers; the
// pose (~120 Hz) and command (~10 Hz) rates; echo lines with finite fields; health 0 while
// commands flow, 1 with an incompatible reader, 1 after the planner is killed.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

#include "harness.hpp"
#include "process.hpp"
#include "roachlab/core/json_value.hpp"  // the project's JSON reader

namespace {
using namespace std::chrono_literals;
using roachlab::test::ChildProcess;
namespace json = roachlab::json;
constexpr int kDomain = 90;

struct CliRun {
  int rc;
  std::string out;
};

// Runs `roachlab monitor <args...>` on the test's domain; stdout and exit code.
CliRun monitor(std::vector<std::string> args) {
  std::vector<std::string> argv{ROACHLAB_PATH, "monitor"};
  argv.insert(argv.end(), args.begin(), args.end());
  ChildProcess p(roachlab::test::service_argv(argv, kDomain), ChildProcess::Output::kCaptureStdout);
  CliRun r;
  r.out = p.read_all_stdout();
  r.rc = p.wait(30s);
  return r;
}

const json::Value* find_by(const json::Value& array, const std::string& key,
                           const std::string& value) {
  for (const auto& v : array.as_array(key)) {
    if (v.at(key).as_string(key) == value)
      return &v;
  }
  return nullptr;
}

bool all_numbers_finite(const json::Value& v) {
  switch (v.type()) {
    case json::Value::Type::kNull:
      return false;  // the encoder prints non-finite numbers as null
    case json::Value::Type::kNumber:
      return std::isfinite(v.as_number("n"));
    case json::Value::Type::kArray:
      for (const auto& x : v.as_array("a")) {
        if (!all_numbers_finite(x))
          return false;
      }
      return true;
    case json::Value::Type::kObject:
      for (const auto& [k, x] : v.as_object("o")) {
        if (!all_numbers_finite(x))
          return false;
      }
      return true;
    default:
      return true;
  }
}

TEST(Monitor, SeesTheLiveStackAndJudgesItsHealth) {
  const std::string port = std::to_string(20000 + (getpid() + 11) % 20000);
  const std::string link = "/tmp/roachlab_monitor_test_" + std::to_string(getpid()) + "/radio0";
  // The services announce the host they are given (roachlab.host), here a made-up one.
  auto with = [](std::vector<std::string> v) {
    v.insert(v.begin() + 1, {"--host-name", "lab1"});
    return roachlab::test::service_argv(std::move(v), kDomain);
  };
  ChildProcess sim(with({SIM_PATH, "--seed", "4", "--radio-link", link, "--natnet-port", port,
                         "--camera-rate", "0", "--ground-truth-rate", "0"}));
  std::this_thread::sleep_for(1s);
  ChildProcess gateway(with({RADIO_GATEWAY_PATH, "--device", link}));
  ChildProcess mocap(with(
      {MOCAP_PATH, "--server", "127.0.0.1", "--command-port", port, "--interface", "127.0.0.1"}));
  std::this_thread::sleep_for(1500ms);
  ChildProcess planner(with({PLANNER_PATH, "--planner", "explore"}));
  std::this_thread::sleep_for(2s);

  // ---- participants: every service with its host and pid.
  {
    const CliRun r = monitor({"participants", "--json", "--wait", "2"});
    ASSERT_EQ(r.rc, 0) << r.out;
    const auto doc = json::parse(r.out, "participants");
    const auto& ps = doc.at("participants");
    for (auto [name, pid] : {std::pair<std::string, pid_t>{"sim@lab1", sim.pid()},
                             {"radio_gateway@lab1", gateway.pid()},
                             {"mocap@lab1", mocap.pid()},
                             {"planner@lab1", planner.pid()}}) {
      const json::Value* p = find_by(ps, "name", name);
      ASSERT_NE(p, nullptr) << name << " not listed:\n" << r.out;
      EXPECT_EQ(p->at("service").as_string("s"), name.substr(0, name.find('@')));
      EXPECT_EQ(p->at("host").as_string("h"), "lab1");
      EXPECT_EQ(p->at("pid").as_string("p"), std::to_string(pid));
      EXPECT_TRUE(p->at("roachlab").as_bool("r"));
    }
    std::printf("participants:\n%s", monitor({"participants", "--wait", "1.5"}).out.c_str());
  }

  // ---- topics: types, writers and readers.
  {
    const CliRun r = monitor({"topics", "--json", "--wait", "2"});
    ASSERT_EQ(r.rc, 0) << r.out;
    const auto doc = json::parse(r.out, "topics");
    const json::Value* pose = find_by(doc.at("topics"), "topic", "roach/rigid_body_pose");
    ASSERT_NE(pose, nullptr) << r.out;
    EXPECT_EQ(pose->at("type").as_string("t"), "roach::RigidBodyPose");
    EXPECT_NE(find_by(pose->at("writers"), "participant", "mocap@lab1"), nullptr) << r.out;
    EXPECT_NE(find_by(pose->at("readers"), "participant", "planner@lab1"), nullptr) << r.out;
    const json::Value* cmd = find_by(doc.at("topics"), "topic", "roach/motor_command");
    ASSERT_NE(cmd, nullptr) << r.out;
    EXPECT_EQ(cmd->at("type").as_string("t"), "roach::MotorCommand");
    const json::Value* w = find_by(cmd->at("writers"), "participant", "planner@lab1");
    ASSERT_NE(w, nullptr) << r.out;
    EXPECT_NE(w->at("qos").as_string("q").find("RELIABLE"), std::string::npos);
    EXPECT_NE(w->at("qos").as_string("q").find("deadline 120 ms"), std::string::npos);
    EXPECT_NE(find_by(cmd->at("readers"), "participant", "radio_gateway@lab1"), nullptr);
    EXPECT_TRUE(doc.at("incompatible").as_array("i").empty()) << r.out;
  }

  // ---- rates over 4 s: pose ~120 Hz, commands ~10 Hz.
  {
    const CliRun r = monitor({"rates", "--window", "4", "--json"});
    ASSERT_EQ(r.rc, 0) << r.out;
    std::istringstream lines(r.out);
    std::string line;
    double pose_hz = 0, cmd_hz = 0, cmd_p99 = -1;
    while (std::getline(lines, line)) {
      const auto v = json::parse(line, "rates");
      const std::string topic = v.at("topic").as_string("t");
      if (topic == "roach/rigid_body_pose")
        pose_hz = v.at("rate_hz").as_number("r");
      if (topic == "roach/motor_command") {
        cmd_hz = v.at("rate_hz").as_number("r");
        cmd_p99 = v.at("latency_p99_ms").as_number("l");
      }
    }
    std::printf("rates: pose %.1f Hz, commands %.2f Hz (latency p99 %.2f ms)\n", pose_hz, cmd_hz,
                cmd_p99);
    EXPECT_NEAR(pose_hz, 120.0, 15.0) << r.out;  // the sim paces NatNet at 120 Hz
    EXPECT_NEAR(cmd_hz, 10.0, 1.0) << r.out;
    EXPECT_GE(cmd_p99, 0.0);
    EXPECT_LT(cmd_p99, 100.0);
  }

  // ---- echo: JSON lines of poses with finite fields.
  {
    const CliRun r = monitor({"echo", "roach/rigid_body_pose", "--count", "3", "--timeout", "10"});
    ASSERT_EQ(r.rc, 0) << r.out;
    std::istringstream lines(r.out);
    std::string line;
    int n = 0;
    while (std::getline(lines, line)) {
      const auto v = json::parse(line, "echo");
      EXPECT_EQ(v.at("topic").as_string("t"), "roach/rigid_body_pose");
      const auto& data = v.at("data");
      EXPECT_TRUE(all_numbers_finite(data)) << line;
      EXPECT_TRUE(data.at("tracking_valid").as_bool("v"));
      EXPECT_GT(v.at("reception_timestamp_ns").as_number("r"), 0);
      ++n;
    }
    EXPECT_EQ(n, 3) << r.out;
    // An unknown topic is a usage error with the valid names.
    const CliRun bad = monitor({"echo", "roach/nope", "--count", "1"});
    EXPECT_EQ(bad.rc, 2);
  }

  // ---- health while commands flow (no vision service runs: its topic is left out).
  {
    const CliRun r = monitor({"health", "--window", "2", "--ignore", "roach/terrain_features"});
    std::printf("health (running):\n%s", r.out.c_str());
    EXPECT_EQ(r.rc, 0) << r.out;
    const CliRun strict = monitor({"health", "--window", "2"});
    EXPECT_EQ(strict.rc, 1) << "the planner's TerrainFeatures reader has no writer:\n"
                            << strict.out;
    EXPECT_NE(strict.out.find("roach/terrain_features"), std::string::npos);
  }

  // ---- an incompatible reader: RELIABLE + MANUAL_BY_TOPIC liveliness asked of the mocap's
  //      BEST_EFFORT, AUTOMATIC pose writer.
  {
    roachlab::dds::Participant participant(
        roachlab::test::loopback_config("monitor_test", kDomain));
    auto bad = participant.create_reader(
        roachlab::dds::topics::kRigidBodyPose,
        [](const roach::RigidBodyPose&, const roachlab::dds::SampleMeta&) {}, "control_command");
    const CliRun r = monitor({"topics", "--json", "--wait", "2"});
    ASSERT_EQ(r.rc, 0) << r.out;
    const auto doc = json::parse(r.out, "topics");
    bool flagged = false;
    for (const auto& m : doc.at("incompatible").as_array("i")) {
      if (m.at("reader").at("participant").as_string("p") != "monitor_test@test")
        continue;
      EXPECT_EQ(m.at("writer").at("participant").as_string("p"), "mocap@lab1");
      std::string policies;
      for (const auto& x : m.at("reasons").as_array("r"))
        policies += x.at("policy").as_string("p") + " ";
      EXPECT_NE(policies.find("RELIABILITY"), std::string::npos) << policies;
      EXPECT_NE(policies.find("LIVELINESS"), std::string::npos) << policies;
      flagged = true;
    }
    EXPECT_TRUE(flagged) << r.out;
    EXPECT_GT(bad->counters().incompatible_qos.load(), 0u);  // DDS agrees
    const CliRun text = monitor({"topics", "--wait", "2"});
    std::printf("topics with the incompatible reader:\n%s", text.out.c_str());
    EXPECT_NE(text.out.find("INCOMPATIBLE writer mocap@lab1"), std::string::npos);
    const CliRun h = monitor({"health", "--window", "1", "--ignore", "roach/terrain_features"});
    EXPECT_EQ(h.rc, 1) << h.out;
    EXPECT_NE(h.out.find("incompatible-qos"), std::string::npos) << h.out;
  }

  // ---- the commander dies while a health check listens: the commands' deadline is being
  //      missed at the end of its window.
  {
    std::vector<std::string> argv{
        ROACHLAB_PATH, "monitor", "health", "--window", "3", "--ignore", "roach/terrain_features"};
    ChildProcess h(roachlab::test::service_argv(argv, kDomain),
                   ChildProcess::Output::kCaptureStdout);
    std::this_thread::sleep_for(1500ms);
    planner.kill(SIGKILL);
    planner.wait(5s);
    const std::string out = h.read_all_stdout();
    std::printf("health (planner killed during the window):\n%s", out.c_str());
    EXPECT_EQ(h.wait(30s), 1) << out;
    EXPECT_NE(out.find("roach/motor_command      deadline"), std::string::npos) << out;
  }
  std::this_thread::sleep_for(3s);  // past the 3 s participant lease: the writer is gone
  {
    const CliRun r = monitor({"health", "--window", "2", "--ignore", "roach/terrain_features"});
    std::printf("health (planner gone):\n%s", r.out.c_str());
    EXPECT_EQ(r.rc, 1) << r.out;
    EXPECT_NE(r.out.find("roach/motor_command"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("no-writer"), std::string::npos) << r.out;
  }

  for (ChildProcess* p : {&mocap, &gateway, &sim}) {
    p->kill(SIGTERM);
    EXPECT_EQ(p->wait(5s), 0);
  }
}

}  // namespace
