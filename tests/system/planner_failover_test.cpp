// Twenty failovers while following a path (issue 18, label long): a hot-standby planner
// (ownership strength 50) follows the straight path against the simulator twin; twenty times a
// primary planner (strength 100) is started, takes the command topic over, and is killed with
// SIGKILL. A primary takes over with a planned command (never a stop while it waits for its
// inputs). Each time the robot's leg-rate commands, as an EXCLUSIVE-ownership reader like the
// gateway receives them, are interrupted no longer than 300 ms, and at the end the standby has
// finished its path. Prints every gap.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "process.hpp"
#include "twin_stack.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using roachlab::test::ChildProcess;
constexpr int kDomain = 100;
constexpr int kKills = 20;

struct Delivered {
  Clock::time_point at;
  std::string writer;
  bool stop = false;  // a zero-rate command
};

class Log {
 public:
  void add(const std::string& writer, bool stop) {
    std::lock_guard<std::mutex> lock(m_);
    all_.push_back({Clock::now(), writer, stop});
  }
  std::vector<Delivered> copy() const {
    std::lock_guard<std::mutex> lock(m_);
    return all_;
  }

 private:
  mutable std::mutex m_;
  std::vector<Delivered> all_;
};

double ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

TEST(PlannerFailover, TwentyKillsOfThePrimaryWhileFollowingAPath) {
  roachlab::twin::RealtimeTwin twin(
      roachlab::test::twin_with_natnet(5, {-4.0, 0.0, 0.0}, "failover_test"));
  twin.start();

  roachlab::dds::Participant participant(roachlab::test::loopback_config("failover_test", kDomain));
  Log log;
  auto commands = participant.create_reader(
      roachlab::dds::topics::kMotorCommand,
      [&](const roach::MotorCommand& c, const roachlab::dds::SampleMeta& meta) {
        log.add(meta.writer_guid, c.left_rate_hz() == 0.0f && c.right_rate_hz() == 0.0f);
      });
  roachlab::test::Collector<roach::ServiceStatus> statuses;
  auto status_reader =
      participant.create_reader(roachlab::dds::topics::kServiceStatus, statuses.callback());

  auto with = [](std::vector<std::string> v) {
    return roachlab::test::service_argv(std::move(v), kDomain);
  };
  ChildProcess gateway(roachlab::test::gateway_argv(RADIO_GATEWAY_PATH, twin, kDomain));
  ChildProcess mocap(roachlab::test::mocap_argv(MOCAP_PATH, twin, kDomain));
  // A 9.75 m straight path in 0.25 m segments (the whole run walks most of it).
  auto planner = [&](const char* strength, const char* host) {
    return with({PLANNER_PATH, "--planner", "diff", "--path", "straight", "--path-scale", "0.25",
                 "--arena-half-size", "20", "--ownership-strength", strength, "--host-name", host});
  };
  ChildProcess standby(planner("50", "standby"));

  // The standby drives alone first: its writer is the first one delivered.
  const auto give_up = Clock::now() + 20s;
  while (Clock::now() < give_up && twin.snapshot().truth.crank_rate[0] < 12.0)
    std::this_thread::sleep_for(10ms);
  ASSERT_GE(twin.snapshot().truth.crank_rate[0], 12.0) << "the standby never drove the robot";
  while (Clock::now() < give_up && log.copy().empty())
    std::this_thread::sleep_for(10ms);
  ASSERT_FALSE(log.copy().empty()) << "the test's reader received no command";
  const std::string standby_writer = log.copy().front().writer;

  std::vector<double> gaps;
  int takeover_stops = 0;
  for (int k = 0; k < kKills; ++k) {
    ChildProcess primary(planner("100", "primary"));
    // Wait until the primary owns the topic and has driven for half a second.
    std::string primary_writer;
    Clock::time_point owned{};
    const auto until = Clock::now() + 15s;
    while (Clock::now() < until) {
      const auto d = log.copy();
      if (!d.empty() && d.back().writer != standby_writer) {
        if (primary_writer.empty()) {
          primary_writer = d.back().writer;
          owned = d.back().at;
        }
        if (Clock::now() - owned > 500ms)
          break;
      }
      std::this_thread::sleep_for(10ms);
    }
    ASSERT_FALSE(primary_writer.empty()) << "primary " << k << " never took the topic over";
    // The takeover does not stop the robot: the newcomer's first command is a plan, not the stop
    // of a planner still waiting for its inputs (planning::withholds_command).
    for (const auto& e : log.copy())
      if (e.writer == primary_writer) {
        takeover_stops += e.stop ? 1 : 0;
        break;
      }
    primary.kill(SIGKILL);
    primary.wait(5s);
    std::this_thread::sleep_for(700ms);  // the standby is back well within this
    const auto d = log.copy();
    Clock::time_point last_primary{}, next{};
    for (const auto& e : d)
      if (e.writer == primary_writer)
        last_primary = e.at;
    for (const auto& e : d)
      if (e.at > last_primary && e.writer != primary_writer) {
        next = e.at;
        break;
      }
    ASSERT_NE(next, Clock::time_point{}) << "no command after primary " << k << " died";
    gaps.push_back(ms(next - last_primary));
  }

  // The standby finishes its path (its status carries executed_steps once it has).
  bool finished = false;
  const auto finish_by = Clock::now() + 90s;
  while (!finished && Clock::now() < finish_by && standby.running()) {
    for (const auto& st : statuses.samples()) {
      if (std::string(st.service()) != "planner@standby")
        continue;
      for (const auto& c : st.counters())
        finished = finished || c.name() == "executed_steps";
    }
    std::this_thread::sleep_for(200ms);
  }
  const auto truth = twin.snapshot().truth;
  for (ChildProcess* p : {&standby, &mocap, &gateway}) {
    p->kill(SIGTERM);
    p->wait(5s);
  }
  twin.stop();

  std::string line;
  for (const double g : gaps)
    line += std::to_string(static_cast<int>(g)) + " ";
  const auto [lo, hi] = std::minmax_element(gaps.begin(), gaps.end());
  std::vector<double> sorted = gaps;
  std::sort(sorted.begin(), sorted.end());
  std::printf(
      "command gaps at the %d failovers [ms]: %s\nmin %.0f median %.0f max %.0f; robot at "
      "x = %.2f m\n",
      kKills, line.c_str(), *lo, sorted[sorted.size() / 2], *hi, truth.position[0]);
  EXPECT_EQ(gaps.size(), static_cast<std::size_t>(kKills));
  EXPECT_LE(*hi, 300.0) << "a failover interrupted the leg-rate commands for longer than 300 ms";
  EXPECT_TRUE(finished) << "the standby did not finish its path";
  EXPECT_EQ(takeover_stops, 0) << "primaries took over with a stop command";
}

}  // namespace
