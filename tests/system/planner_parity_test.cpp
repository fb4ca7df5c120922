// The same MPC, the same model, the same seeds and start pose: once in-process in lockstep and
// once over DDS as separate processes (sim, radio_gateway, mocap, planner). The paper's cost of
// the executed path must agree within 20% (mean over the runs) on the straight and the left path
// on carpet. The lockstep runs model the live system's command latency (RunSettings::
// command_delay, 25 ms: the planner releases each command 15 ms after its tick, and mocap
// frame -> command bytes at the radio is 17-24 ms p50 over DDS). Both sides run the planner
// service's default: the default planner (planning::kDefaultPlanner) with its tuned settings,
// which include the pure-pursuit heading reference (with the paper's heading term single runs
// vary too much for 20% to be resolvable in a test's time, docs/planner.md). The test prints the
// ratio's standard error. A DDS run the planner had to interrupt (stale inputs) is repeated up to
// twice; the test prints how many runs were repeated and fails if one is still interrupted. Label
// `long` (~8 min with 16 runs per path):
//   ctest --test-dir build -L long -R PlannerParity
// Env: ROACHLAB_PARITY_RUNS, ROACHLAB_PARITY_FIRST_SEED, ROACHLAB_PARITY_DUMP (per-run traces).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <thread>
#include <vector>

#include "harness.hpp"
#include "process.hpp"
#include "roachlab/data/collection.hpp"
#include "roachlab/data/training_data.hpp"
#include "roachlab/learning/model.hpp"
#include "roachlab/learning/training.hpp"
#include "roachlab/planning/motion_model.hpp"
#include "roachlab/planning/mpc.hpp"
#include "roachlab/planning/registry.hpp"
#include "roachlab/planning/runner.hpp"

namespace {
using namespace std::chrono_literals;
using roachlab::test::ChildProcess;
namespace fs = std::filesystem;
namespace planning = roachlab::planning;
constexpr int kDomain = 98;
// Runs per path (env ROACHLAB_PARITY_RUNS): single runs' costs vary with a coefficient of
// variation of ~0.3 (docs/planner.md), so with 16 runs on each side the ratio of the means has a
// standard error of ~10%.
int runs() {
  const char* v = std::getenv("ROACHLAB_PARITY_RUNS");
  return v ? std::max(1, std::atoi(v)) : 16;
}
// First simulator seed (env ROACHLAB_PARITY_FIRST_SEED, default 1); seeds first .. first+runs-1.
int first_seed() {
  const char* v = std::getenv("ROACHLAB_PARITY_FIRST_SEED");
  return v ? std::max(1, std::atoi(v)) : 1;
}
// A DDS run that the planner had to interrupt (stale pose or telemetry: the machine starved a
// service) is not the controller's run: it is repeated, at most this many times, and reported;
// the test fails if a run is still interrupted after the last repeat.
constexpr int kRetries = 2;
// Env ROACHLAB_PARITY_DUMP=<dir>: per-run CSV traces (lockstep steps, the DDS planner's
// PlannerStatus per step, the sim's ground truth at 20 Hz) for comparing a run with its twin.
std::optional<fs::path> dump_dir() {
  const char* v = std::getenv("ROACHLAB_PARITY_DUMP");
  if (v == nullptr || *v == '\0')
    return std::nullopt;
  fs::create_directories(v);
  return fs::path(v);
}
std::FILE* open_dump(const fs::path& dir, const std::string& name, const char* header) {
  std::FILE* f = std::fopen((dir / name).string().c_str(), "w");
  if (f != nullptr)
    std::fputs(header, f);
  return f;
}
constexpr double kLiveDelay = 0.025;  // [s]

struct PathCase {
  const char* name;
  planning::PathKind kind;
  int steps;
};
const PathCase kCases[] = {{"straight", planning::PathKind::kStraight, 80},
                           {"left", planning::PathKind::kLeft, 150}};

std::optional<std::uint64_t> find_counter(const roach::ServiceStatus& s, const std::string& name) {
  for (const auto& c : s.counters())
    if (c.name() == name)
      return c.value();
  return std::nullopt;
}

TEST(PlannerParity, DdsCostWithin20PercentOfLockstep) {
  const int kRuns = runs();
  const int kFirst = first_seed();
  const fs::path dir = fs::temp_directory_path() / ("roachlab_parity_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string model_file = (dir / "carpet.model").string();

  // ---- a model trained in the simulator on carpet (150 rollouts, 200-200 plain model)
  roachlab::data::CollectionSettings cs;
  cs.sim.arena = roachlab::sim::ArenaSettings::uniform(roachlab::sim::Terrain::kCarpet);
  cs.rollouts = 150;
  cs.seed = 7;
  const auto ds = roachlab::data::collect(cs);
  roachlab::learning::PlainModelSettings ps;
  ps.hidden = {200, 200};
  roachlab::learning::PlainModel model(ps);
  roachlab::learning::TrainSettings ts;
  ts.epochs = 40;
  roachlab::learning::train(
      model, roachlab::data::to_training_data(ds, roachlab::data::Conditioning::kNone), ts);
  model.save(model_file);

  // ---- lockstep: the planner's default MPC (N 500, H 4, seed 1), start (0, 0, 0), seeds 1..K
  double lockstep[2] = {0, 0};
  std::vector<double> lockstep_runs[2], dds_runs[2];
  for (int c = 0; c < 2; ++c) {
    for (int k = kFirst; k < kFirst + kRuns; ++k) {
      roachlab::sim::SimSettings sc;
      sc.arena = cs.sim.arena;
      roachlab::sim::Simulator sim(sc);
      planning::RunSettings rs;
      rs.sim_seed = static_cast<std::uint64_t>(k);
      rs.max_steps = kCases[c].steps;
      rs.command_delay = kLiveDelay;
      const planning::Task task = planning::make_task(kCases[c].kind, {0, 0, 0});
      // The planner service's default: the default planner with its tuned settings.
      planning::ControllerSettings cc;
      cc.mpc = planning::tuned_mpc_settings(planning::kDefaultPlanner);
      cc.model = &model;
      const auto mpc = planning::make_controller(planning::kDefaultPlanner, cc);
      const auto r = planning::run_closed_loop(sim, *mpc, task, rs);
      if (const auto d = dump_dir()) {
        std::FILE* f = open_dump(
            *d, "lockstep_" + std::string(kCases[c].name) + "_" + std::to_string(k) + ".csv",
            "step,x,y,yaw,left_hz,right_hz\n");
        for (std::size_t i = 0; f != nullptr && i < r.trajectory.size(); ++i) {
          const auto a = i < r.actions.size() ? r.actions[i] : roachlab::state::Action{0, 0};
          std::fprintf(f, "%zu,%.5f,%.5f,%.5f,%.3f,%.3f\n", i, r.trajectory[i].x, r.trajectory[i].y,
                       r.trajectory[i].yaw, a[0], a[1]);
        }
        if (f != nullptr)
          std::fclose(f);
      }
      std::printf("lockstep %-8s seed %d: cost %.3f, %d steps\n", kCases[c].name, k, r.cost.mean(),
                  r.steps);
      lockstep[c] += r.cost.mean() / kRuns;
      lockstep_runs[c].push_back(r.cost.mean());
    }
  }

  // ---- over DDS: one sim + gateway + mocap; per run a SimControl reset and a fresh planner
  roachlab::dds::Participant participant(roachlab::test::loopback_config("parity", kDomain));
  roachlab::test::Collector<roach::ServiceStatus> status;
  roachlab::test::Collector<roach::SimGroundTruth> truth;
  roachlab::test::Collector<roach::PlannerStatus> planner_status;
  auto st = participant.create_reader(roachlab::dds::topics::kServiceStatus, status.callback());
  auto gt = participant.create_reader(roachlab::dds::topics::kSimGroundTruth, truth.callback());
  auto ps_reader =
      participant.create_reader(roachlab::dds::topics::kPlannerStatus, planner_status.callback());
  auto control = participant.create_writer(roachlab::dds::topics::kSimControl);
  const std::string port = std::to_string(20000 + (getpid() + 11) % 20000);
  const std::string link = (dir / "radio0").string();
  auto with = [](std::vector<std::string> v) {
    return roachlab::test::service_argv(std::move(v), kDomain);
  };
  ChildProcess sim(with({SIM_PATH, "--seed", "1", "--radio-link", link, "--natnet-port", port,
                         "--camera-rate", "0", "--ground-truth-rate", "20"}));
  std::this_thread::sleep_for(1s);
  ChildProcess gateway(with({RADIO_GATEWAY_PATH, "--device", link}));
  ChildProcess mocap(with(
      {MOCAP_PATH, "--server", "127.0.0.1", "--command-port", port, "--interface", "127.0.0.1"}));
  std::this_thread::sleep_for(2s);

  double dds[2] = {0, 0};
  int repeats = 0, runs_repeated = 0, still_interrupted = 0;
  std::uint32_t request = 100;
  for (int c = 0; c < 2; ++c) {
    for (int k = kFirst; k < kFirst + kRuns; ++k) {
      double cost = 0.0;
      bool have_cost = false;
      std::uint64_t interrupted = 0;
      for (int attempt = 0; attempt <= kRetries; ++attempt) {
        roach::SimControl reset;
        reset.robot_id(1);
        reset.request_id(++request);
        reset.seed(static_cast<std::uint64_t>(k));
        reset.random_start(false);
        control->write(reset);
        const auto deadline = std::chrono::steady_clock::now() + 5s;
        bool applied = false;
        while (!applied && std::chrono::steady_clock::now() < deadline) {
          std::this_thread::sleep_for(50ms);
          const auto g = truth.samples();
          applied = !g.empty() && g.back().run() == request;
        }
        ASSERT_TRUE(applied) << "the sim did not apply reset " << request;
        std::this_thread::sleep_for(300ms);  // at rest, as after the lockstep reset
        const std::size_t status_from = planner_status.size();
        ChildProcess planner(with({PLANNER_PATH, "--model", model_file, "--path", kCases[c].name,
                                   "--max-steps", std::to_string(kCases[c].steps)}));
        have_cost = false;
        const auto run_deadline =
            std::chrono::steady_clock::now() + std::chrono::seconds(kCases[c].steps / 10 + 20);
        while (!have_cost && std::chrono::steady_clock::now() < run_deadline) {
          std::this_thread::sleep_for(200ms);
          for (const auto& s : status.samples()) {
            if (s.pid() != static_cast<std::uint32_t>(planner.pid()) ||
                std::string(s.service()).rfind("planner@", 0) != 0)
              continue;
            if (const auto v = find_counter(s, "executed_cost_per_point_x1000")) {
              cost = static_cast<double>(static_cast<std::int64_t>(*v)) / 1000.0;
              have_cost = true;
              interrupted = find_counter(s, "interrupted_steps").value_or(0);
            }
          }
        }
        planner.kill(SIGTERM);
        EXPECT_EQ(planner.wait(5s), 0);
        if (const auto d = dump_dir()) {
          const std::string tag = std::string(kCases[c].name) + "_" + std::to_string(k) + "_" +
                                  std::to_string(attempt) + ".csv";
          std::FILE* f = open_dump(*d, "dds_status_" + tag,
                                   "step,active,stop_reason,left_hz,right_hz,pred_cost,"
                                   "planning_s,pose_age_s,telemetry_age_s,segment,stamp_ns\n");
          const auto all = planner_status.samples();
          for (std::size_t i = status_from; f != nullptr && i < all.size(); ++i) {
            const auto& q = all[i];
            const float l = q.best_actions().empty() ? 0.0F : q.best_actions()[0].left_rate_hz();
            const float rr = q.best_actions().empty() ? 0.0F : q.best_actions()[0].right_rate_hz();
            std::fprintf(f, "%u,%d,%s,%.3f,%.3f,%.4f,%.5f,%.5f,%.5f,%u,%lld\n", q.step(),
                         q.active() ? 1 : 0, q.stop_reason().c_str(), l, rr,
                         q.predicted_cost().total(), q.planning_time_s(), q.pose_age_s(),
                         q.telemetry_age_s(), q.path_segment(),
                         static_cast<long long>(q.stamp_ns()));
          }
          if (f != nullptr)
            std::fclose(f);
          f = open_dump(*d, "dds_truth_" + tag, "sim_time_s,x,y,qw,qz,stamp_ns\n");
          for (const auto& g : truth.samples()) {
            if (f == nullptr || g.run() != request)
              continue;
            std::fprintf(f, "%.4f,%.5f,%.5f,%.5f,%.5f,%lld\n", g.sim_time_s(), g.position_m().x(),
                         g.position_m().y(), g.orientation().w(), g.orientation().z(),
                         static_cast<long long>(g.stamp_ns()));
          }
          if (f != nullptr)
            std::fclose(f);
        }
        ASSERT_TRUE(have_cost) << kCases[c].name << " run " << k << ": no executed cost";
        if (interrupted == 0)
          break;
        if (attempt == kRetries)
          break;  // no repeats left: counted below
        ++repeats;
        if (attempt == 0)
          ++runs_repeated;
        std::printf("dds      %-8s seed %d: interrupted for %llu steps (cost %.3f), repeated\n",
                    kCases[c].name, k, static_cast<unsigned long long>(interrupted), cost);
      }
      if (interrupted > 0) {
        ++still_interrupted;
        std::printf("dds      %-8s seed %d: still interrupted for %llu steps after %d repeats\n",
                    kCases[c].name, k, static_cast<unsigned long long>(interrupted), kRetries);
      }
      std::printf("dds      %-8s seed %d: cost %.3f\n", kCases[c].name, k, cost);
      dds[c] += cost / kRuns;
      dds_runs[c].push_back(cost);
    }
  }
  for (ChildProcess* p : {&mocap, &gateway, &sim}) {
    p->kill(SIGTERM);
    EXPECT_EQ(p->wait(5s), 0);
  }
  std::printf(
      "%d of %d DDS runs repeated after an interruption (%d repeats), %d still "
      "interrupted after %d repeats\n",
      runs_repeated, 2 * kRuns, repeats, still_interrupted, kRetries);
  // A run the planner still had to interrupt is not the controller's run: its cost would compare
  // a starved system with the lockstep twin. The machine is too loaded for this test.
  EXPECT_EQ(still_interrupted, 0) << "DDS runs still interrupted after " << kRetries
                                  << " repeats (stale pose or telemetry: services starved)";
  // Standard error of a mean over the runs (sample standard deviation / sqrt(n)).
  auto standard_error = [](const std::vector<double>& v, double mean) {
    if (v.size() < 2)
      return 0.0;
    double ss = 0.0;
    for (double x : v)
      ss += (x - mean) * (x - mean);
    return std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
  };
  for (int c = 0; c < 2; ++c) {
    const double ratio = dds[c] / lockstep[c];
    // The ratio's standard error (first order: the relative errors of the two means add).
    const double se_d = standard_error(dds_runs[c], dds[c]) / dds[c];
    const double se_l = standard_error(lockstep_runs[c], lockstep[c]) / lockstep[c];
    const double se = ratio * std::sqrt(se_d * se_d + se_l * se_l);
    std::printf(
        "%-8s mean cost over %d runs: DDS %.3f, lockstep %.3f, ratio %.2f (+/- %.2f standard "
        "error, 95%% interval %.2f-%.2f)\n",
        kCases[c].name, kRuns, dds[c], lockstep[c], ratio, se, ratio - 1.96 * se,
        ratio + 1.96 * se);
    EXPECT_GT(ratio, 0.8) << kCases[c].name;
    EXPECT_LT(ratio, 1.2) << kCases[c].name;
  }
  fs::remove_all(dir);
}

}  // namespace
