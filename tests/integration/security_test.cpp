// DDS Security end to end (issue 18), in process over loopback: a lab made by deploy/security
// (openssl certificates, documents signed by the lab's permissions CA) and participants with and
// without its bundles. The gateway's reader here is the same rdds::Participant reader the
// radio_gateway service creates, with the radio_gateway identity.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "loopback_config.hpp"
#include "roachlab/dds/participant.hpp"
#include "roachlab/dds/topics.hpp"

// The sanitizer build's leak check, for this binary only: Debian's Fast DDS 2.9.1 security plugin
// (PKI-DH) leaks identity handles and OpenSSL objects on the failure paths these tests take on
// purpose (a participant whose permissions are refused, handshakes with another CA's identity):
// 11 kB in 240 allocations, all allocated inside libcrypto / libfastrtps. LeakSanitizer asks for
// this hook; other builds never call it.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libcrypto.so\nleak:libfastrtps.so\n";
}

namespace {
using namespace std::chrono_literals;
namespace rdds = roachlab::dds;
namespace fs = std::filesystem;

constexpr int kDomain = 99;

fs::path g_lab, g_rogue;

void sh(const std::string& cmd) {
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

class Security : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path root =
        fs::temp_directory_path() / ("roachlab_security_" + std::to_string(::getpid()));
    fs::remove_all(root);
    g_lab = root / "lab";
    g_rogue = root / "rogue";
    const std::string tool = std::string("bash ") + ROACHLAB_SECURITY_TOOL + " ";
    const std::string bin = std::string(" --roachlab ") + ROACHLAB_CLI_PATH + " >/dev/null";
    sh(tool + "init " + g_lab.string() + " --domains " + std::to_string(kDomain) + bin);
    for (const auto& [name, role] :
         std::vector<std::pair<std::string, std::string>>{{"planner@test", "planner"},
                                                          {"radio_gateway@test", "radio_gateway"},
                                                          {"monitor@test", "monitor"}}) {
      sh(tool + "issue " + g_lab.string() + " " + name + " --role " + role + bin);
    }
    // Another lab's CA: a planner identity that is valid, only not ours.
    sh(tool + "init " + g_rogue.string() + " --domains " + std::to_string(kDomain) + bin);
    sh(tool + "issue " + g_rogue.string() + " planner@test --role planner" + bin);
    // The rogue CA's grant of the planner's rights to the lab's monitor subject.
    sh(tool + "issue " + g_rogue.string() + " monitor@test --role planner" + bin);
  }
  static void TearDownTestSuite() { fs::remove_all(g_lab.parent_path()); }

  static rdds::ParticipantSettings config(const std::string& service, const fs::path& bundle) {
    auto c = roachlab::test::loopback_config(service, kDomain, ROACHLAB_QOS_FILE_PATH);
    c.security_dir = bundle.string();
    return c;
  }
  static fs::path identity(const fs::path& lab, const std::string& name) {
    return lab / "identities" / name;
  }
};

roach::MotorCommand command(std::uint32_t seq) {
  roach::MotorCommand c;
  c.robot_id(1);
  c.sequence_number(seq);
  c.left_rate_hz(5.0f);
  c.right_rate_hz(5.0f);
  return c;
}

struct Received {
  std::mutex m;
  std::set<std::uint32_t> seqs;
  auto callback() {
    return [this](const roach::MotorCommand& c, const rdds::SampleMeta&) {
      std::lock_guard<std::mutex> lock(m);
      seqs.insert(c.sequence_number());
    };
  }
  std::set<std::uint32_t> get() {
    std::lock_guard<std::mutex> lock(m);
    return seqs;
  }
};

template <class Pred>
bool wait_for(Pred pred, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!pred() && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(20ms);
  return pred();
}

// The lab's planner reaches the gateway; a participant without certificates and one whose
// certificates come from another CA neither reach it nor read the commands.
TEST_F(Security, OnlyTheLabsPlannerReachesTheGateway) {
  rdds::Participant gateway(config("radio_gateway", identity(g_lab, "radio_gateway@test")));
  Received at_gateway, at_outsider;
  auto gw_reader = gateway.create_reader(rdds::topics::kMotorCommand, at_gateway.callback());

  rdds::Participant planner(config("planner", identity(g_lab, "planner@test")));
  auto writer = planner.create_writer(rdds::topics::kMotorCommand);
  // Two uncertified participants: they find each other (so they work), never the lab.
  rdds::Participant outsider(config("evil", ""));
  auto outsider_writer = outsider.create_writer(rdds::topics::kMotorCommand);
  rdds::Participant outsider_listener(config("evil-ear", ""));
  auto outsider_reader =
      outsider_listener.create_reader(rdds::topics::kMotorCommand, at_outsider.callback());
  rdds::Participant rogue(config("planner", identity(g_rogue, "planner@test")));
  auto rogue_writer = rogue.create_writer(rdds::topics::kMotorCommand);

  ASSERT_TRUE(wait_for([&] { return writer->matched() >= 1; }, 15s))
      << "the lab's planner never matched the lab's gateway";
  // Discovery has had time to reach everyone who could be reached: give the others as long again.
  std::this_thread::sleep_for(1500ms);
  EXPECT_EQ(gw_reader->counters().current_matches.load(), 1) << "the gateway matched a stranger";
  EXPECT_EQ(outsider_writer->matched(), 1) << "the outsiders should see only each other";
  EXPECT_EQ(outsider_reader->counters().current_matches.load(), 1);
  EXPECT_EQ(rogue_writer->matched(), 0);
  for (std::uint32_t i = 0; i < 20; ++i) {
    writer->write(command(i));
    outsider_writer->write(command(1000 + i));
    rogue_writer->write(command(2000 + i));
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(wait_for([&] { return at_gateway.get().size() >= 20; }, 3s));
  std::this_thread::sleep_for(300ms);
  const auto got = at_gateway.get();
  EXPECT_EQ(got.size(), 20u);
  EXPECT_LT(*got.rbegin(), 1000u) << "a command from outside the lab reached the gateway";
  const auto overheard = at_outsider.get();
  ASSERT_FALSE(overheard.empty()) << "the outsiders did not even reach each other";
  EXPECT_GE(*overheard.begin(), 1000u) << "an uncertified participant read the lab's commands";
}

// An identity of the lab without the right to write commands (the monitor's) cannot create a
// command writer, and the gateway receives nothing from it; what the role grants (reading) works.
TEST_F(Security, AnIdentityWithoutThePermissionGetsNoCommandToTheRobot) {
  rdds::Participant gateway(config("radio_gateway", identity(g_lab, "radio_gateway@test")));
  Received at_gateway;
  auto gw_reader = gateway.create_reader(rdds::topics::kMotorCommand, at_gateway.callback());
  auto telemetry = gateway.create_writer(rdds::topics::kRobotTelemetry);

  rdds::Participant monitor(config("roachlab", identity(g_lab, "monitor@test")));
  EXPECT_THROW(monitor.create_writer(rdds::topics::kMotorCommand), rdds::DdsError);
  std::atomic<int> telemetry_read{0};
  auto tr = monitor.create_reader(
      rdds::topics::kRobotTelemetry,
      [&](const roach::RobotTelemetry&, const rdds::SampleMeta&) { ++telemetry_read; });
  ASSERT_TRUE(wait_for([&] { return telemetry->matched() >= 1; }, 15s))
      << "the monitor identity could not read telemetry";
  for (int i = 0; i < 5; ++i) {
    telemetry->write(roach::RobotTelemetry{});
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_TRUE(wait_for([&] { return telemetry_read.load() >= 5; }, 3s));
  EXPECT_EQ(gw_reader->counters().current_matches.load(), 0);
  EXPECT_TRUE(at_gateway.get().empty());
}

// The lab's monitor identity with a command-writing grant signed by another permissions CA: its
// own participant accepts it (the local check is the attacker's to skip anyway), the gateway
// checks the grant against the lab's permissions CA and never matches it.
TEST_F(Security, ForgedPermissionsAreRejectedByTheGateway) {
  const fs::path forged = g_lab.parent_path() / "forged";
  fs::remove_all(forged);
  fs::copy(identity(g_lab, "monitor@test"), forged, fs::copy_options::recursive);
  for (const char* f : {"permissions_ca.pem", "governance.p7s", "permissions.p7s"}) {
    fs::copy_file(identity(g_rogue, "monitor@test") / f, forged / f,
                  fs::copy_options::overwrite_existing);
  }
  rdds::Participant gateway(config("radio_gateway", identity(g_lab, "radio_gateway@test")));
  Received at_gateway;
  auto gw_reader = gateway.create_reader(rdds::topics::kMotorCommand, at_gateway.callback());
  rdds::Participant attacker(config("planner", forged));
  auto writer = attacker.create_writer(rdds::topics::kMotorCommand);  // allowed locally
  // The lab's planner as the control: it matches, so discovery had its chance.
  rdds::Participant planner(config("planner", identity(g_lab, "planner@test")));
  auto good = planner.create_writer(rdds::topics::kMotorCommand);
  ASSERT_TRUE(wait_for([&] { return good->matched() >= 1; }, 15s));
  std::this_thread::sleep_for(1500ms);
  EXPECT_EQ(writer->matched(), 0);
  EXPECT_EQ(gw_reader->counters().current_matches.load(), 1);
  for (std::uint32_t i = 0; i < 10; ++i) {
    writer->write(command(3000 + i));
    std::this_thread::sleep_for(30ms);
  }
  std::this_thread::sleep_for(300ms);
  EXPECT_TRUE(at_gateway.get().empty()) << "a forged grant got a command to the gateway";
}

// A bundle whose permissions belong to another identity (the planner's document beside the
// monitor's certificate) is refused when the participant starts, with a reason.
TEST_F(Security, BorrowedPermissionsAreRefusedAtStart) {
  const fs::path franken = g_lab.parent_path() / "franken";
  fs::remove_all(franken);
  fs::copy(identity(g_lab, "monitor@test"), franken, fs::copy_options::recursive);
  fs::copy_file(identity(g_lab, "planner@test") / "permissions.p7s", franken / "permissions.p7s",
                fs::copy_options::overwrite_existing);
  try {
    rdds::Participant p(config("roachlab", franken));
    ADD_FAILURE() << "a participant started with another identity's permissions";
  } catch (const rdds::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("security bundle"), std::string::npos) << e.what();
  }
  fs::remove(franken / "key.pem");
  EXPECT_THROW(rdds::Participant(config("roachlab", franken)), rdds::DdsError);
}

}  // namespace
