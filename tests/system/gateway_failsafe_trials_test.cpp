// The gateway's failsafe, ten times in a row (issue 18, label long): a commander driving the
// simulated robot's legs at 6 rev/s (`roachlab drive`, the fastest a planner asks for) is killed
// with SIGKILL. Each time the legs are below 3 rad/s within 300 ms of the kill, and they stay
// below it for 200 ms from at most 600 ms on. Prints, per trial, when they first fell below and
// from when they stayed below, and the leg and body trace of any trial that held only after
// 300 ms: issue 18 asks for the stop *held* within 300 ms, which is not met (docs/status.md):
// legs braked from 6 rev/s overshoot the ZERO_POS reference and the PID pulls them back at
// ~-4 rad/s (the body rolls back ~30 mm/s) for 150-200 ms.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "harness.hpp"
#include "process.hpp"
#include "roachlab/twin/realtime_twin.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using roachlab::test::ChildProcess;
constexpr int kDomain = 86;
constexpr int kTrials = 10;
constexpr double kStopped = 3.0;  // [rad/s]

struct Sample {
  Clock::time_point at;
  double rate;                         // the faster leg [rad/s]
  double left = 0, right = 0, vx = 0;  // crank rates [rad/s], body forward speed [m/s]
};

// The first time after which the legs stay below kStopped for `hold` (time_point{} if never).
Clock::time_point held_from(const std::vector<Sample>& s, Clock::duration hold) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i].rate >= kStopped)
      continue;
    std::size_t j = i;
    while (j < s.size() && s[j].rate < kStopped && s[j].at - s[i].at < hold)
      ++j;
    if (j < s.size() && s[j].at - s[i].at >= hold)
      return s[i].at;
    i = j;  // a bounce at j (or the end): look after it
  }
  return {};
}

TEST(GatewayFailsafe, TenKillsTheLegsStopWithin300msAndTheStopHoldsBy600ms) {
  roachlab::twin::TwinSettings cfg;
  cfg.seed = 6;
  cfg.radio_link = "/tmp/roachlab_failsafe_trials_" + std::to_string(getpid()) + "/radio0";
  roachlab::twin::RealtimeTwin twin(cfg);
  twin.start();
  ChildProcess gateway(
      roachlab::test::service_argv({RADIO_GATEWAY_PATH, "--device", twin.radio_device()}, kDomain));

  std::vector<double> first_ms, held_ms;
  for (int k = 0; k < kTrials; ++k) {
    ChildProcess commander(
        roachlab::test::service_argv({ROACHLAB_PATH, "drive", "--left", "6", "--right", "6",
                                      "--duration", "60", "--wait-ms", "15000"},
                                     kDomain));
    const auto give_up = Clock::now() + 20s;
    while (Clock::now() < give_up && twin.snapshot().truth.crank_rate[0] < 30.0)
      std::this_thread::sleep_for(5ms);
    ASSERT_GE(twin.snapshot().truth.crank_rate[0], 30.0) << "trial " << k << ": never walked";
    // A random phase of the 100 ms command period at the kill.
    std::this_thread::sleep_for(std::chrono::milliseconds(800 + 37 * k));
    const auto killed = Clock::now();
    commander.kill(SIGKILL);
    std::vector<Sample> s;
    while (Clock::now() - killed < 1500ms) {
      const auto t = twin.snapshot().truth;
      s.push_back({Clock::now(), std::max(std::abs(t.crank_rate[0]), std::abs(t.crank_rate[1])),
                   t.crank_rate[0], t.crank_rate[1], t.velocity_body[0]});
      std::this_thread::sleep_for(1ms);
    }
    commander.wait(2s);
    const auto first =
        std::find_if(s.begin(), s.end(), [](const Sample& x) { return x.rate < kStopped; });
    const auto held = held_from(s, 200ms);
    ASSERT_NE(held, Clock::time_point{}) << "trial " << k << ": the legs never stayed stopped";
    if (held - killed > 300ms) {  // where it went wrong: the trace from the kill, every 10 ms
      std::string trace;
      auto next = killed;
      for (const auto& x : s) {
        if (x.at < next || x.at > held + 50ms)
          continue;
        char b[48];
        std::snprintf(b, sizeof b, "%.1f,%.1f/%.0f ", x.left, x.right, x.vx * 1000);
        trace += b;
        next += 10ms;
      }
      std::printf(
          "trial %d, left,right [rad/s] / body forward [mm/s] every 10 ms from the kill: %s\n", k,
          trace.c_str());
    }
    first_ms.push_back(first == s.end()
                           ? -1.0
                           : std::chrono::duration<double, std::milli>(first->at - killed).count());
    held_ms.push_back(std::chrono::duration<double, std::milli>(held - killed).count());
    std::this_thread::sleep_for(300ms);
  }
  gateway.kill(SIGTERM);
  EXPECT_EQ(gateway.wait(5s), 0);
  twin.stop();

  std::string line;
  for (int k = 0; k < kTrials; ++k)
    line += std::to_string(static_cast<int>(first_ms[k])) + "/" +
            std::to_string(static_cast<int>(held_ms[k])) + " ";
  std::vector<double> sorted = held_ms;
  std::sort(sorted.begin(), sorted.end());
  std::printf(
      "first below 3 rad/s / stayed below from [ms after the kill]: %s\nheld: min %.0f "
      "median %.0f max %.0f\n",
      line.c_str(), sorted.front(), sorted[sorted.size() / 2], sorted.back());
  for (int k = 0; k < kTrials; ++k) {
    EXPECT_GE(first_ms[k], 0.0) << "trial " << k << ": the legs never fell below 3 rad/s";
    EXPECT_LE(first_ms[k], 300.0) << "trial " << k << ": below 3 rad/s only after " << first_ms[k]
                                  << " ms";
    EXPECT_LE(held_ms[k], 600.0) << "trial " << k << ": the stop held only from " << held_ms[k]
                                 << " ms";
  }
}

}  // namespace
