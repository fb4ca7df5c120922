// DDS Security's cost on the control loop's wire path (issue 18): round trips of a MotorCommand
// (planner identity) answered by a RobotTelemetry (radio_gateway identity) from a second process,
// over the loopback UDP transport, with and without security, in the same run. Also the time
// from creating the participants to the first match (authentication adds a handshake).
//
//   build/tests/bench/dds/security_latency_bench [--pings 2000] [--rate-hz 200] [--lab DIR]
//                                                [--domain 101]
// --lab: a security folder made by deploy/security with identities planner@bench and
// radio_gateway@bench; without it one is made in a temporary folder (needs openssl).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "bench_tools.hpp"
#include "roachlab/core/time.hpp"
#include "roachlab/dds/participant.hpp"
#include "roachlab/dds/topics.hpp"

namespace {
namespace rdds = roachlab::dds;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

struct Flags {
  int pings = 2000;
  double rate_hz = 200.0;
  std::string lab;
  int domain = 101;
};

rdds::ParticipantSettings config(const std::string& service, const Flags& f,
                                 const std::string& bundle) {
  rdds::ParticipantSettings c;
  c.service = service;
  c.host = "bench";
  c.domain_id = f.domain;
  c.qos_file = ROACHLAB_QOS_FILE_PATH;
  c.transport = "loopback";
  c.security_dir = bundle;
  return c;
}

// The gateway side: every command is answered by a telemetry sample carrying its sequence number
// and send time. Runs until the parent closes the pipe.
int echo(const Flags& f, const std::string& bundle, int stop_fd) {
  rdds::Participant p(config("radio_gateway", f, bundle));
  auto writer = p.create_writer(rdds::topics::kRobotTelemetry);
  auto reader = p.create_reader(rdds::topics::kMotorCommand,
                                [&](const roach::MotorCommand& c, const rdds::SampleMeta&) {
                                  roach::RobotTelemetry t;
                                  t.robot_id(c.robot_id());
                                  t.sample_index(c.sequence_number());
                                  t.command_send_time_ns(c.issue_time_ns());
                                  writer->write(t);
                                });
  char byte = 0;
  while (read(stop_fd, &byte, 1) < 0 && errno == EINTR) {
  }
  return 0;
}

struct Result {
  double match_ms = 0;
  std::vector<double> rtt_us;
  int lost = 0;
};

Result ping(const Flags& f, const std::string& planner_bundle, const std::string& gateway_bundle) {
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0)
    throw std::runtime_error("pipe");
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t child = fork();
  if (child == 0) {
    close(pipe_fd[1]);
    std::_Exit(echo(f, gateway_bundle, pipe_fd[0]));
  }
  close(pipe_fd[0]);
  Result r;
  {
    std::mutex m;
    std::vector<std::int64_t> sent(static_cast<std::size_t>(f.pings), 0);
    std::vector<double> rtt(static_cast<std::size_t>(f.pings), -1.0);
    rdds::Participant p(config("planner", f, planner_bundle));
    auto writer = p.create_writer(rdds::topics::kMotorCommand);
    std::atomic<bool> answered{false};
    auto reader = p.create_reader(rdds::topics::kRobotTelemetry,
                                  [&](const roach::RobotTelemetry& t, const rdds::SampleMeta&) {
                                    const std::int64_t now = roachlab::mono_now_ns();
                                    std::lock_guard<std::mutex> lock(m);
                                    const auto i = static_cast<std::size_t>(t.sample_index());
                                    if (i < rtt.size() && sent[i] != 0)
                                      rtt[i] = static_cast<double>(now - sent[i]) / 1e3;
                                    answered = true;
                                  });
    while (writer->matched() == 0 || reader->counters().current_matches.load() == 0) {
      if (std::chrono::steady_clock::now() - t0 > 30s)
        throw std::runtime_error("the echo process never matched (30 s)");
      std::this_thread::sleep_for(1ms);
    }
    r.match_ms = roachlab::test::since(t0) * 1e3;
    std::this_thread::sleep_for(500ms);  // let discovery of every endpoint settle
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / f.rate_hz));
    auto next = std::chrono::steady_clock::now();
    for (int i = 0; i < f.pings; ++i) {
      roach::MotorCommand c;
      c.robot_id(1);
      c.sequence_number(static_cast<std::uint32_t>(i));
      {
        std::lock_guard<std::mutex> lock(m);
        sent[static_cast<std::size_t>(i)] = roachlab::mono_now_ns();
      }
      writer->write(c);
      next += period;
      std::this_thread::sleep_until(next);
    }
    std::this_thread::sleep_for(200ms);
    std::lock_guard<std::mutex> lock(m);
    for (const double x : rtt) {
      if (x < 0)
        ++r.lost;
      else
        r.rtt_us.push_back(x);
    }
  }
  close(pipe_fd[1]);
  int status = 0;
  waitpid(child, &status, 0);
  std::sort(r.rtt_us.begin(), r.rtt_us.end());
  return r;
}

double pct(const std::vector<double>& v, double q) {
  if (v.empty())
    return 0.0;
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  Flags f;
  if (!roachlab::test::parse_flags(
          argc, argv,
          {{"--pings", [&](const std::string& v) { f.pings = std::stoi(v); }},
           {"--rate-hz", [&](const std::string& v) { f.rate_hz = std::stod(v); }},
           {"--lab", [&](const std::string& v) { f.lab = v; }},
           {"--domain", [&](const std::string& v) { f.domain = std::stoi(v); }}})) {
    std::fprintf(stderr,
                 "usage: security_latency_bench [--pings N] [--rate-hz R] [--lab DIR] "
                 "[--domain D]\n");
    return 2;
  }
  if (f.pings < 10 || f.rate_hz <= 0 || f.rate_hz > 2000) {
    std::fprintf(stderr, "--pings must be >= 10 and --rate-hz in (0, 2000]\n");
    return 2;
  }
  std::string tmp;
  if (f.lab.empty()) {
    tmp = (fs::temp_directory_path() / ("roachlab_secbench_" + std::to_string(getpid()))).string();
    const std::string tool = std::string("bash ") + ROACHLAB_SECURITY_TOOL;
    const std::string cli = std::string(" --roachlab ") + ROACHLAB_CLI_PATH + " >/dev/null";
    const std::string cmd = tool + " init " + tmp + cli + " && " + tool + " issue " + tmp +
                            " planner@bench --role planner" + cli + " && " + tool + " issue " +
                            tmp + " radio_gateway@bench --role radio_gateway" + cli;
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "could not make a security folder with deploy/security\n");
      return 1;
    }
    f.lab = tmp;
  }
  const std::string planner = f.lab + "/identities/planner@bench";
  const std::string gateway = f.lab + "/identities/radio_gateway@bench";
  std::printf(
      "# DDS round trip MotorCommand -> RobotTelemetry, two processes, loopback UDP, "
      "%d pings at %.0f Hz\n\n",
      f.pings, f.rate_hz);
  std::printf(
      "| security | first match [ms] | median [us] | p90 [us] | p99 [us] | max [us] | "
      "lost |\n|---|---|---|---|---|---|---|\n");
  double med[2] = {0, 0}, p99[2] = {0, 0};
  for (int secured = 0; secured < 2; ++secured) {
    const Result r = secured ? ping(f, planner, gateway) : ping(f, "", "");
    med[secured] = pct(r.rtt_us, 0.5);
    p99[secured] = pct(r.rtt_us, 0.99);
    std::printf("| %s | %.0f | %.0f | %.0f | %.0f | %.0f | %d |\n", secured ? "on" : "off",
                r.match_ms, med[secured], pct(r.rtt_us, 0.9), p99[secured],
                r.rtt_us.empty() ? 0.0 : r.rtt_us.back(), r.lost);
  }
  std::printf("\nratio on/off: median %.2fx, p99 %.2fx\n", med[1] / med[0], p99[1] / p99[0]);
  if (!tmp.empty())
    fs::remove_all(tmp);
  return 0;
}
