// multi_host_probe: the multi-host test's measuring tool (tests/system/multi_host_netns.sh). It
// joins the lab's domain like any service (--domain, --transport, ROS_DISCOVERY_SERVER...) and
// reads the simulator's SimGroundTruth:
//   --walk-seconds S    how far the robot walks in S seconds ("walked_m X", "max_crank_rad_s Y")
//   --kill-pid-file F   waits until the legs turn, SIGKILLs the process whose pid is in F and
//                       measures when both legs have stopped, from the ground truth's own stamps
//                       ("legs_stopped_ms X"); exit 1 if they still turn 2 s later.
// Test tool, not a service.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "roachlab/core/time.hpp"
#include "roachlab/dds/participant.hpp"
#include "roachlab/runtime/service_app.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr double kWalking = 12.0;  // [rad/s] ~2 rev/s, the lowest leg-rate setpoint
constexpr double kStopped = 3.0;   // [rad/s]

class Truth {
 public:
  void add(const roach::SimGroundTruth& t) {
    std::lock_guard<std::mutex> lock(mutex_);
    samples_.push_back(t);
  }
  std::vector<roach::SimGroundTruth> since(std::size_t from) const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (from >= samples_.size())
      return {};
    return {samples_.begin() + static_cast<std::ptrdiff_t>(from), samples_.end()};
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_.size();
  }
  bool latest(roach::SimGroundTruth& out) const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (samples_.empty())
      return false;
    out = samples_.back();
    return true;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<roach::SimGroundTruth> samples_;
};

double leg_rate(const roach::SimGroundTruth& t) {
  return std::max(std::abs(t.crank_rate_left_rad_s()), std::abs(t.crank_rate_right_rad_s()));
}

}  // namespace

int main(int argc, char** argv) {
  roachlab::runtime::ServiceApp app("multi_host_probe",
                                    "Measures the robot from SimGroundTruth (multi-host test)");
  double walk_seconds = 0;
  std::string pid_file;
  double timeout_s = 20;
  app.cli().add_option("--walk-seconds", walk_seconds, "Report how far the robot walks in S s");
  app.cli().add_option("--kill-pid-file", pid_file,
                       "SIGKILL this process while the legs turn; report when they stopped");
  app.cli()
      .add_option("--timeout", timeout_s, "Give up waiting for ground truth / walking [s]")
      ->capture_default_str();
  if (auto rc = app.parse(argc, argv))
    return *rc;

  return app.run([&]() -> int {
    roachlab::dds::Participant participant(app.participant_config());
    Truth truth;
    auto reader = participant.create_reader(
        roachlab::dds::topics::kSimGroundTruth,
        [&](const roach::SimGroundTruth& t, const roachlab::dds::SampleMeta&) { truth.add(t); });
    const auto give_up = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (truth.size() == 0 && Clock::now() < give_up && !app.stop_requested())
      std::this_thread::sleep_for(10ms);
    if (truth.size() == 0) {
      std::fprintf(stderr, "multi_host_probe: no SimGroundTruth within %.0f s\n", timeout_s);
      return 3;
    }
    int rc = 0;
    if (!pid_file.empty()) {
      // Walking steadily for 1 s first, so the stop is the failsafe's and not a planner pause.
      // "Steadily" is judged over the last second of ground truth: the mean leg rate above the
      // lowest setpoint and no sample at a standstill. The instantaneous crank rate swings
      // within a stride and while MPPI changes rates, so a single sample below kWalking is not
      // a pause (a run at 2-3 rev/s failed that stricter test while walking at 20 rad/s).
      roach::SimGroundTruth t;
      bool steady = false;
      double window_mean = 0, window_min = 0;
      while (Clock::now() < give_up && !app.stop_requested()) {
        truth.latest(t);
        // Ground truth comes at up to a few hundred Hz: the last 1000 samples cover a second.
        const std::size_t have = truth.size();
        const auto all = truth.since(have > 1000 ? have - 1000 : 0);
        if (!all.empty()) {
          const std::int64_t end_ns = all.back().stamp_ns();
          double sum = 0, lowest = 1e9;
          std::size_t n = 0;
          std::int64_t first_ns = end_ns;
          for (auto it = all.rbegin(); it != all.rend() && end_ns - it->stamp_ns() <= 1'000'000'000;
               ++it) {
            sum += leg_rate(*it);
            lowest = std::min(lowest, leg_rate(*it));
            first_ns = it->stamp_ns();
            ++n;
          }
          window_mean = n ? sum / static_cast<double>(n) : 0;
          window_min = n ? lowest : 0;
          // The window must really span (nearly) a second of samples.
          if (end_ns - first_ns >= 900'000'000 && window_mean > kWalking && window_min > kStopped) {
            steady = true;
            break;
          }
        }
        std::this_thread::sleep_for(10ms);
      }
      if (!steady) {
        std::fprintf(stderr,
                     "multi_host_probe: the legs never turned steadily for 1 s (last second: mean "
                     "%.1f rad/s, min %.1f rad/s; needs mean > %.0f, min > %.0f)\n",
                     window_mean, window_min, kWalking, kStopped);
        return 4;
      }
      long pid = 0;
      std::ifstream(pid_file) >> pid;
      if (pid <= 1) {
        std::fprintf(stderr, "multi_host_probe: no pid in %s\n", pid_file.c_str());
        return 2;
      }
      const std::size_t mark = truth.size();
      const std::int64_t killed_ns = roachlab::wall_now_ns();
      if (::kill(static_cast<pid_t>(pid), SIGKILL) != 0) {
        std::perror("multi_host_probe: kill");
        return 2;
      }
      std::printf("killed pid %ld while the legs turned at %.1f rad/s\n", pid, leg_rate(t));
      double stopped_ms = -1;
      const auto deadline = Clock::now() + 2s;
      while (Clock::now() < deadline && stopped_ms < 0) {
        for (const auto& s : truth.since(mark)) {
          if (s.stamp_ns() >= killed_ns && leg_rate(s) < kStopped) {
            stopped_ms = (s.stamp_ns() - killed_ns) * 1e-6;
            break;
          }
        }
        std::this_thread::sleep_for(5ms);
      }
      if (stopped_ms < 0) {
        std::printf("legs_stopped_ms never (still turning 2 s after the kill)\n");
        rc = 1;
      } else {
        std::printf("legs_stopped_ms %.0f\n", stopped_ms);
      }
    }
    if (walk_seconds > 0) {
      const std::size_t mark = truth.size();
      app.sleep_for(std::chrono::duration_cast<std::chrono::milliseconds>(
          std::chrono::duration<double>(walk_seconds)));
      const auto got = truth.since(mark);
      if (got.size() < 2) {
        std::fprintf(stderr, "multi_host_probe: ground truth stopped arriving\n");
        return 3;
      }
      double max_rate = 0;
      for (const auto& s : got)
        max_rate = std::max(max_rate, leg_rate(s));
      const auto& a = got.front().position_m();
      const auto& b = got.back().position_m();
      std::printf("walked_m %.3f\nmax_crank_rad_s %.1f\nground_truth_samples %zu\n",
                  std::hypot(b.x() - a.x(), b.y() - a.y()), max_rate, got.size());
    }
    std::fflush(stdout);
    return rc;
  });
}
