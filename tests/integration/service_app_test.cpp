// The service skeleton (services/runtime) as a real process: --help, bad flags and bad config
// values exit non-zero with a clear message; SIGINT/SIGTERM stop it cleanly and promptly.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "process.hpp"

namespace {

using roachlab::test::ChildProcess;
using Output = ChildProcess::Output;
using namespace std::chrono_literals;

std::string temp_file(const std::string& name, const std::string& text) {
  const std::string path =
      "/tmp/roachlab_service_app_test_" + std::to_string(getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(ServiceApp, HelpListsTheCommonFlagsAndExitsZero) {
  ChildProcess p({DDS_PROBE_PATH, "--help"}, Output::kCaptureBoth);
  const std::string out = p.read_all_stdout();
  EXPECT_EQ(p.wait(10s), 0);
  for (const char* flag : {"--config", "--domain", "--qos-file", "--transport", "--log-level"}) {
    EXPECT_NE(out.find(flag), std::string::npos) << flag << " missing from --help:\n" << out;
  }
}

TEST(ServiceApp, UnknownFlagIsAnErrorWithExitCode2) {
  ChildProcess p({DDS_PROBE_PATH, "--no-such-flag"}, Output::kCaptureBoth);
  const std::string out = p.read_all_stdout();
  EXPECT_EQ(p.wait(10s), 2);
  EXPECT_NE(out.find("no-such-flag"), std::string::npos) << out;
}

TEST(ServiceApp, OutOfRangeValueIsAnError) {
  ChildProcess p({DDS_PROBE_PATH, "--domain", "999"}, Output::kCaptureBoth);
  const std::string out = p.read_all_stdout();
  EXPECT_EQ(p.wait(10s), 2);
  EXPECT_NE(out.find("domain"), std::string::npos) << out;
}

TEST(ServiceApp, BadTransportNameIsAnError) {
  ChildProcess p({DDS_PROBE_PATH, "--transport", "tcp9"}, Output::kCaptureBoth);
  const std::string out = p.read_all_stdout();
  EXPECT_EQ(p.wait(10s), 2);
  EXPECT_NE(out.find("tcp9"), std::string::npos) << out;
}

TEST(ServiceApp, ConfigFileWithUnknownKeyIsAnError) {
  const auto cfg = temp_file("bad.toml", "domain = 5\nno_such_key = 3\n");
  ChildProcess p({DDS_PROBE_PATH, "--config", cfg}, Output::kCaptureBoth);
  const std::string out = p.read_all_stdout();
  EXPECT_EQ(p.wait(10s), 2);
  EXPECT_NE(out.find("no_such_key"), std::string::npos) << out;
  std::remove(cfg.c_str());
}

TEST(ServiceApp, ConfigFileWithBadValueIsAnError) {
  const auto cfg = temp_file("badvalue.toml", "domain = \"seven\"\n");
  ChildProcess p({DDS_PROBE_PATH, "--config", cfg}, Output::kCaptureBoth);
  const std::string out = p.read_all_stdout();
  EXPECT_EQ(p.wait(10s), 2);
  EXPECT_NE(out.find("seven"), std::string::npos) << out;
  std::remove(cfg.c_str());
}

TEST(ServiceApp, MissingConfigFileIsAnError) {
  ChildProcess p({DDS_PROBE_PATH, "--config", "/nonexistent/x.toml"}, Output::kCaptureBoth);
  const std::string out = p.read_all_stdout();
  EXPECT_EQ(p.wait(10s), 2);
  EXPECT_NE(out.find("/nonexistent/x.toml"), std::string::npos) << out;
}

void stops_cleanly_on(int signal) {
  // A valid config file sets the flags; the probe then waits for a reader that never comes.
  const auto cfg = temp_file("good.toml",
                             "domain = 74\ntransport = \"loopback\"\nwait-readers = 1\n"
                             "match-timeout-ms = 60000\nlog-level = \"warn\"\n");
  ChildProcess p({DDS_PROBE_PATH, "--config", cfg}, Output::kCaptureBoth);
  std::this_thread::sleep_for(1500ms);
  ASSERT_TRUE(p.running()) << "probe exited before the signal";
  const auto sent = std::chrono::steady_clock::now();
  p.kill(signal);
  const int rc = p.wait(5s);
  const auto took = std::chrono::steady_clock::now() - sent;
  // The probe treats "stopped before a reader matched" as its documented exit code 3: the point
  // is that it exits by itself (not killed by the signal) and quickly.
  EXPECT_EQ(rc, 3) << p.read_all_stdout();
  EXPECT_LT(std::chrono::duration_cast<std::chrono::milliseconds>(took).count(), 2000);
  std::remove(cfg.c_str());
}

TEST(ServiceApp, SigtermStopsCleanly) {
  stops_cleanly_on(SIGTERM);
}
TEST(ServiceApp, SigintStopsCleanly) {
  stops_cleanly_on(SIGINT);
}

}  // namespace
