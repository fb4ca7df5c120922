// Issue 7's closed-loop figures over DDS, 60 s: a plain model trained in the simulator (collect +
// train by the roachlab binary), then sim, radio_gateway, mocap and the planner with the default
// MPC (mppi, its tuned settings) as
// separate processes. The planner must never miss its command deadline while it is driving, and
// the gateway reports the loop latency (mocap frame received -> command bytes written to the
// radio) as p50 / p99. Label "long" (about 80 s): ctest --test-dir build -L long
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>

#include "harness.hpp"
#include "process.hpp"

namespace {
using namespace std::chrono_literals;
using roachlab::test::ChildProcess;
using roachlab::test::counter_of;
constexpr int kDomain = 84;

TEST(PlannerSoak, SixtySecondsOfMpcOverDdsWithoutADeadlineMiss) {
  const std::string dir = "/tmp/roachlab_soak_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    ChildProcess collect({ROACHLAB_PATH, "collect", "--terrain", "carpet", "--rollouts", "150",
                          "--out", dir + "/data"});
    ASSERT_EQ(collect.wait(120s), 0);
    ChildProcess train({ROACHLAB_PATH, "train", "--data", dir + "/data", "--model", "plain",
                        "--epochs", "30", "--out", dir + "/plain.model"},
                       ChildProcess::Output::kCaptureStdout);
    train.read_all_stdout();
    ASSERT_EQ(train.wait(120s), 0);
  }
  roachlab::dds::Participant participant(roachlab::test::loopback_config("soak", kDomain));
  roachlab::test::Collector<roach::ServiceStatus> statuses;
  roachlab::test::Collector<roach::PlannerStatus> planner_status;
  auto s = participant.create_reader(roachlab::dds::topics::kServiceStatus, statuses.callback());
  auto p =
      participant.create_reader(roachlab::dds::topics::kPlannerStatus, planner_status.callback());
  const std::string port = std::to_string(20000 + (getpid() + 21) % 20000);
  auto with = [](std::vector<std::string> v) {
    return roachlab::test::service_argv(std::move(v), kDomain);
  };
  ChildProcess sim(with({SIM_PATH, "--seed", "6", "--radio-link", dir + "/radio0", "--natnet-port",
                         port, "--camera-rate", "0", "--arena", "1x1:40:carpet"}));
  std::this_thread::sleep_for(1s);
  ChildProcess gateway(with({RADIO_GATEWAY_PATH, "--device", dir + "/radio0"}));
  ChildProcess mocap(with(
      {MOCAP_PATH, "--server", "127.0.0.1", "--command-port", port, "--interface", "127.0.0.1"}));
  std::this_thread::sleep_for(1500ms);
  // The straight path is 39 m long: the robot is still on it after a minute, and the arena is
  // large enough not to stop it.
  ChildProcess planner(with({PLANNER_PATH, "--planner", "mppi", "--model", dir + "/plain.model",
                             "--path", "straight", "--arena-half-size", "30"}));
  std::this_thread::sleep_for(61s);
  const auto all = statuses.samples();
  const auto gw = roachlab::test::latest_status(all, "radio_gateway");
  // The planner's deadline counter from its final status (sent at exit, after the last step):
  // the periodic status is up to a second old.
  planner.kill(SIGTERM);
  EXPECT_EQ(planner.wait(5s), 0);
  std::this_thread::sleep_for(200ms);
  const auto pl = roachlab::test::latest_status(statuses.samples(), "planner");
  EXPECT_EQ(pl.state(), roach::SERVICE_STOPPING);
  for (ChildProcess* c : {&mocap, &gateway, &sim}) {
    c->kill(SIGTERM);
    EXPECT_EQ(c->wait(5s), 0);
  }
  std::size_t active = 0;
  double planning_max = 0;
  // Gaps between consecutive planning steps (PlannerStatus is written right after the command):
  // a command-deadline miss is a gap over 120 ms; report the three largest and where they were.
  const auto steps = planner_status.samples();
  std::vector<std::pair<double, std::size_t>> gaps;
  for (std::size_t i = 1; i < steps.size(); ++i)
    gaps.emplace_back((steps[i].stamp_ns() - steps[i - 1].stamp_ns()) * 1e-6, i);
  std::sort(gaps.rbegin(), gaps.rend());
  for (std::size_t g = 0; g < std::min<std::size_t>(3, gaps.size()); ++g) {
    const auto& cur = steps[gaps[g].second];
    const auto& prev = steps[gaps[g].second - 1];
    std::printf(
        "gap %.1f ms before step %u (of %zu): planning %.1f ms (%u candidates), the step "
        "before %.1f ms\n",
        gaps[g].first, cur.step(), steps.size(), cur.planning_time_s() * 1e3, cur.candidates(),
        prev.planning_time_s() * 1e3);
  }
  std::size_t cut = 0;
  std::uint32_t fewest = 1u << 30, planned = 0;
  for (const auto& st : steps) {
    if (!st.active())
      continue;
    ++active;
    planning_max = std::max(planning_max, static_cast<double>(st.planning_time_s()));
    EXPECT_EQ(st.planner(), "mppi");
    planned = st.candidates_planned();
    if (st.candidates() < st.candidates_planned())
      ++cut;
    fewest = std::min(fewest, st.candidates());
  }
  std::printf("time budget: %zu of %zu steps cut short, fewest candidates %u of %u\n", cut, active,
              fewest, planned);
  std::printf(
      "60 s over DDS: %zu planning steps, planning time max %.1f ms; planner offered "
      "deadline misses %llu; gateway: requested deadline misses %llu, loop latency p50 %.1f ms "
      "p99 %.1f ms over %llu commands, %llu failsafe entries\n",
      active, planning_max * 1e3,
      static_cast<unsigned long long>(counter_of(pl, "offered_deadline_misses")),
      static_cast<unsigned long long>(counter_of(gw, "command_deadline_misses")),
      counter_of(gw, "loop_latency_us_p50") / 1000.0,
      counter_of(gw, "loop_latency_us_p99") / 1000.0,
      static_cast<unsigned long long>(counter_of(gw, "loop_latency_samples")),
      static_cast<unsigned long long>(counter_of(gw, "failsafe_entries")));
  EXPECT_GT(active, 550u);  // ~10 Hz for 60 s
  // The budget is for the rare stalled step: on a machine with room, nearly every step plans
  // with all its candidates.
  EXPECT_LE(cut, active / 20);
  EXPECT_EQ(counter_of(pl, "offered_deadline_misses"), 0u);
  // The receiving side too (its status of up to a second before the end: the gateway's final
  // status would count the misses after the planner was stopped).
  EXPECT_EQ(counter_of(gw, "command_deadline_misses"), 0u);
  EXPECT_EQ(counter_of(gw, "failsafe_entries"), 1u);  // only the one before the planner started
  EXPECT_LT(counter_of(gw, "loop_latency_us_p99"), 100000u);
  std::filesystem::remove_all(dir);
}

}  // namespace
