#include "roachlab/planning/runner.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/learning/training.hpp"
#include "roachlab/planning/baselines.hpp"
#include "roachlab/planning/mpc.hpp"

namespace rp = roachlab::planning;
namespace rs = roachlab::state;
namespace sim = roachlab::sim;

namespace {

using roachlab::kPi;

// Holds one action (open loop), for comparisons.
class ConstantController final : public rp::Controller {
 public:
  explicit ConstantController(rs::Action a) : a_(a) {}
  const char* name() const override { return "constant"; }
  using rp::Controller::act;
  void act(const rp::ControlInput&, rp::ControlOutput& out) override { out.action = a_; }

 private:
  rs::Action a_;
};

// Changes its action every step (to see which step's action the robot ran).
class CountingController final : public rp::Controller {
 public:
  const char* name() const override { return "counting"; }
  void reset() override { k_ = 0; }
  using rp::Controller::act;
  void act(const rp::ControlInput& in, rp::ControlOutput& out) override {
    executing.push_back(in.executing);
    out.action = {3.0 + (k_ % 5), 3.0 + (k_ % 5)};
    ++k_;
  }
  std::vector<rs::Action> executing;

 private:
  int k_ = 0;
};

// Walks straight at 6 Hz and records the conditioning it was given each step.
class ConditioningRecorder final : public rp::Controller {
 public:
  const char* name() const override { return "recorder"; }
  using rp::Controller::act;
  void act(const rp::ControlInput& in, rp::ControlOutput& out) override {
    seen.push_back(in.conditioning);
    steps.push_back(in.step);
    out.action = {6.0, 6.0};
  }
  std::vector<roachlab::learning::Vector> seen;
  std::vector<std::int64_t> steps;
};

}  // namespace

TEST(PlanningRunner, ConditioningIsUpdatedEveryStepFromTheSimulator) {
  // Carpet for x < 0, styrofoam beyond: walking +x from x = -0.3 crosses onto styrofoam, and a
  // one-hot of the terrain under the robot, updated before each decision, follows it.
  sim::SimSettings sc;
  sc.arena =
      sim::ArenaSettings::patches(2, 1, 4.0, {sim::Terrain::kCarpet, sim::Terrain::kStyrofoam});
  sim::Simulator simulator(sc);
  rp::RunSettings s;
  s.start = {-0.3, 0.0, 0.0};
  s.max_steps = 25;
  s.stop_when_finished = false;
  s.conditioning = roachlab::learning::Vector::Zero(4);
  int calls = 0;
  s.update_conditioning = [&](const sim::Simulator& sm, int step, roachlab::learning::Vector& c) {
    EXPECT_EQ(step, calls);
    ++calls;
    c.setZero();
    c(static_cast<int>(sm.ground_truth().terrain)) = 1.0F;
  };
  ConditioningRecorder rec;
  const auto r =
      rp::run_closed_loop(simulator, rec, rp::make_task(rp::PathKind::kStraight, {-0.3, 0, 0}), s);
  ASSERT_EQ(r.steps, 25);
  ASSERT_EQ(rec.seen.size(), 25u);
  EXPECT_EQ(calls, 25);
  EXPECT_EQ(rec.seen.front()(0), 1.0F);  // carpet at the start
  EXPECT_EQ(rec.seen.back()(1), 1.0F);   // styrofoam after about 0.3 m
  int switches = 0;
  for (std::size_t k = 1; k < rec.seen.size(); ++k) {
    switches += rec.seen[k] != rec.seen[k - 1];
    const double x = r.states[k][rs::kX];
    EXPECT_EQ(rec.seen[k](x < 0 ? 0 : 1), 1.0F) << "step " << k << " x " << x;
  }
  EXPECT_EQ(switches, 1);
}

TEST(PlanningRunner, ConvertsTelemetryLikeTheGateway) {
  sim::RobotTelemetry raw;
  raw.posL = 65536;
  raw.posR = -16384;
  raw.gyroZ = 164;  // 10 deg/s
  raw.gyroX = -1640;
  raw.bemfL = 1024;
  raw.bemfR = -512;
  raw.vBatt = 930;
  raw.time_us = 2'500'000;
  const auto t = rp::telemetry_from_robot(raw);
  EXPECT_NEAR(t.crank_left_rad, 2 * kPi, 1e-9);
  EXPECT_NEAR(t.crank_right_rad, -kPi / 2, 1e-9);
  EXPECT_NEAR(t.gyro_z, 10.0 * kPi / 180.0, 1e-9);
  EXPECT_NEAR(t.gyro_x, -100.0 * kPi / 180.0, 1e-9);
  EXPECT_NEAR(t.bemf_left_v, 3.3, 1e-9);
  EXPECT_NEAR(t.bemf_right_v, -1.65, 1e-9);
  EXPECT_NEAR(t.battery_v, 4.2, 1e-9);
  EXPECT_NEAR(t.t, 2.5, 1e-12);
  EXPECT_EQ(rp::setpoint_counts_per_ms(5.0), 328);  // 5 x 65.536 = 327.68
  EXPECT_EQ(rp::setpoint_counts_per_ms(0.0), 0);
  const auto a = rp::arena_bounds(
      sim::ArenaSettings::patches(2, 1, 1.5, {sim::Terrain::kCarpet, sim::Terrain::kTurf}));
  EXPECT_DOUBLE_EQ(a.min_x, -1.5);
  EXPECT_DOUBLE_EQ(a.max_x, 1.5);
  EXPECT_DOUBLE_EQ(a.max_y, 0.75);
}

// The differential-drive baseline follows the paper's straight path on carpet (tuned gains,
// 80 steps as the paper's straight runs, one-step command latency as on the real system).
// Bound: mean per-point cost (Eqn. 1, straight weights 30/10/5) below 3.5. Measured with these
// settings over seeds 1-10: 1.33-2.61 (mean 1.80; mean distance 2-4 cm, mean heading error
// 0.19-0.34 rad, the gait's yaw wobble); the open-loop walk at the same rate (6, 6 rev/s) scores
// 5.0-30 as it drifts 0.6-2 m off the line. 3.5 leaves ~35% margin over the worst seed and is
// below the best open-loop run, so a controller that lost the line fails it.
TEST(PlanningRunner, DifferentialDriveFollowsTheStraightPathOnCarpet) {
  sim::Simulator simulator(sim::SimSettings{});
  rp::RunSettings rs_;
  rs_.start = {-1.0, 0.0, 0.0};
  rs_.max_steps = 80;
  rs_.command_latency = true;
  rs_.arena = rp::arena_bounds(simulator.config().arena);
  const rp::Task task = rp::make_task(rp::PathKind::kStraight, rp::to_pose(rs_.start));
  rp::DifferentialDrive dd;
  ConstantController open_loop({dd.settings().nominal, dd.settings().nominal});
  for (std::uint64_t seed : {1u, 2u}) {
    rs_.sim_seed = seed;
    const rp::RunResult r = rp::run_closed_loop(simulator, dd, task, rs_);
    EXPECT_EQ(r.steps, 80);
    EXPECT_EQ(r.states.size(), 81u);
    EXPECT_EQ(r.actions.size(), 80u);
    EXPECT_EQ(r.planning_seconds.size(), 80u);
    EXPECT_FALSE(r.left_arena);
    EXPECT_FALSE(r.diverged);
    EXPECT_EQ(r.cost.points, 81);
    const double forward = r.trajectory.back().x - r.trajectory.front().x;
    EXPECT_GT(forward, 1.0) << "seed " << seed;  // ~0.2 m/s for 8 s
    EXPECT_LT(r.cost.mean(), 3.5) << "seed " << seed;
    double max_dev = 0.0;
    for (std::size_t k = 20; k < r.trajectory.size(); ++k)
      max_dev = std::max(max_dev, std::abs(r.trajectory[k].y));
    EXPECT_LT(max_dev, 0.3) << "seed " << seed;  // seeds 1-10: 0.06-0.19 m
    const rp::RunResult o = rp::run_closed_loop(simulator, open_loop, task, rs_);
    EXPECT_LT(r.cost.mean(), o.cost.mean()) << "seed " << seed;
    // The state is the live system's: velocity = finite difference of the pose over 0.1 s.
    const auto& s = r.states[40];
    const auto& p = r.states[39];
    EXPECT_NEAR(s[rs::kVx], (s[rs::kX] - p[rs::kX]) / 0.1, 1e-6);
    EXPECT_GT(s[rs::kVbat], 3.0);
    EXPECT_LT(s[rs::kVbat], 4.5);
    EXPECT_GT(s[rs::kCrankRateL], 2 * kPi * 2.0);  // legs turning at more than 2 rev/s
  }
}

TEST(PlanningRunner, OneStepCommandLatency) {
  sim::Simulator simulator(sim::SimSettings{});
  const rp::Task task = rp::make_task(rp::PathKind::kStraight);
  CountingController c;
  rp::RunSettings s;
  s.max_steps = 6;
  s.command_latency = true;
  auto r = rp::run_closed_loop(simulator, c, task, s);
  ASSERT_EQ(r.applied.size(), 6u);
  EXPECT_EQ(r.applied[0], (rs::Action{0.0, 0.0}));
  for (std::size_t k = 1; k < 6; ++k) {
    EXPECT_EQ(r.applied[k], r.actions[k - 1]);
    EXPECT_EQ(c.executing[k], r.applied[k]);  // the controller is told what is in flight
  }
  c.executing.clear();
  s.command_latency = false;
  r = rp::run_closed_loop(simulator, c, task, s);
  for (std::size_t k = 0; k < 6; ++k)
    EXPECT_EQ(r.applied[k], r.actions[k]);
  for (std::size_t k = 1; k < 6; ++k)
    EXPECT_EQ(c.executing[k], r.applied[k - 1]);  // the previous command
}

TEST(PlanningRunner, TelemetryFromTheLastCommandIsOneStepOld) {
  // Open loop (the trajectory does not depend on the telemetry): with the option, the telemetry
  // part of state k is what the fresh run had at state k - 1 (the reply to the command sent
  // then); the pose part is the same in both.
  const rp::Task task = rp::make_task(rp::PathKind::kStraight);
  rp::RunSettings s;
  s.max_steps = 8;
  ConstantController c({6.0, 5.0});
  sim::Simulator a(sim::SimSettings{}), b(sim::SimSettings{});
  const auto fresh = rp::run_closed_loop(a, c, task, s);
  s.telemetry_from_last_command = true;
  const auto stale = rp::run_closed_loop(b, c, task, s);
  ASSERT_EQ(stale.states.size(), fresh.states.size());
  for (std::size_t k = 1; k < stale.states.size(); ++k) {
    for (int i : {rs::kCosCrankL, rs::kSinCrankR, rs::kWz, rs::kBemfL})
      EXPECT_DOUBLE_EQ(stale.states[k][i], fresh.states[k - 1][i]) << "state " << k << " " << i;
    EXPECT_DOUBLE_EQ(stale.states[k][rs::kX], fresh.states[k][rs::kX]) << k;
  }
  // The legs turn, so the two really differ.
  EXPECT_NE(stale.states[4][rs::kCosCrankL], fresh.states[4][rs::kCosCrankL]);
}

TEST(PlanningRunner, StopsWhenFinishedOrOffTheArena) {
  sim::Simulator simulator(sim::SimSettings{});
  rp::DifferentialDrive dd;
  rp::RunSettings s;
  s.max_steps = 200;
  // A 0.4 m path: finished long before 200 steps.
  const rp::Task short_task{rp::Path({{0, 0}, {0.2, 0}, {0.4, 0}}), rp::kPaperWeights};
  auto r = rp::run_closed_loop(simulator, dd, short_task, s);
  EXPECT_TRUE(r.finished);
  EXPECT_LT(r.steps, 60);
  EXPECT_EQ(r.segments.back(), 1);
  // A small arena: leaves it first.
  s.arena = rp::ArenaBounds{-0.3, 0.3, -0.3, 0.3};
  r = rp::run_closed_loop(simulator, dd, rp::make_task(rp::PathKind::kStraight), s);
  EXPECT_TRUE(r.left_arena);
  EXPECT_FALSE(r.finished);
  EXPECT_GT(r.trajectory.back().x, 0.3);
  // Stopped legs: the robot stays put.
  rp::StopController stop;
  s.arena.reset();
  s.max_steps = 20;
  r = rp::run_closed_loop(simulator, stop, rp::make_task(rp::PathKind::kStraight), s);
  EXPECT_LT(std::hypot(r.trajectory.back().x - r.trajectory.front().x,
                       r.trajectory.back().y - r.trajectory.front().y),
            0.01);
}

// End to end as the paper: random-policy data in the simulator (Explore, 40 rollouts x 50
// steps on carpet), a small plain model trained on it (128-128, 40 epochs, about 0.1 s), then
// the MPC in the paper's code mode (N = 500, H = 5, fix_first_action) on the straight path with
// the one-step command latency. Same bound as the differential drive (3.5 per point); measured
// over seeds 1-10: 1.03-2.93 (mean 1.84).
TEST(PlanningRunner, MpcWithAQuicklyTrainedModelFollowsTheStraightPath) {
  namespace rl = roachlab::learning;
  sim::Simulator simulator(sim::SimSettings{});
  rp::Explore explore;
  rp::RunSettings collect;
  collect.max_steps = 50;
  collect.stop_when_finished = false;
  const rp::Task unused = rp::make_task(rp::PathKind::kStraight);
  rl::TrainingData data;
  std::vector<rp::RunResult> runs;
  Eigen::Index n = 0;
  double max_radius = 0.0;
  for (int r = 0; r < 40; ++r) {
    collect.sim_seed = 100 + static_cast<std::uint64_t>(r);
    collect.start = {0.3 * std::cos(r), 0.3 * std::sin(r), 0.7 * r};
    runs.push_back(rp::run_closed_loop(simulator, explore, unused, collect));
    n += runs.back().steps - 2;
    for (const auto& p : runs.back().trajectory)
      max_radius = std::max(max_radius, std::hypot(p.x, p.y));
  }
  EXPECT_LT(max_radius, 1.6);  // the steer-back heuristic keeps the robot near the centre
  data.states.resize(24, n);
  data.actions.resize(2, n);
  data.deltas.resize(24, n);
  Eigen::Index c = 0;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const auto& run = runs[r];
    // From step 2: the finite-difference rates are defined (as the data pipeline does).
    for (int k = 2; k < run.steps; ++k, ++c) {
      const auto ks = static_cast<std::size_t>(k);
      for (int i = 0; i < 24; ++i) {
        const auto is = static_cast<std::size_t>(i);
        data.states(i, c) = static_cast<float>(run.states[ks][is]);
        data.deltas(i, c) = static_cast<float>(run.states[ks + 1][is] - run.states[ks][is]);
      }
      data.actions(0, c) = static_cast<float>(run.applied[ks][0]);
      data.actions(1, c) = static_cast<float>(run.applied[ks][1]);
      data.rollout_ids.push_back(static_cast<std::int64_t>(r));
    }
  }
  rl::PlainModelSettings ps;
  ps.hidden = {128, 128};
  rl::PlainModel model(ps);
  rl::TrainSettings ts;
  ts.epochs = 40;
  ts.batch_size = 250;
  ts.threads = 1;
  const auto trained = rl::train(model, data, ts);
  EXPECT_LT(trained.final_validation_loss(), 0.5);

  rp::MpcSettings ms;
  ms.horizon = 5;
  ms.fix_first_action = true;
  auto mpc_ptr = rp::make_random_shooting_mpc(std::make_unique<rp::LearnedMotionModel>(model), ms);
  rp::SamplingMpc& mpc = *mpc_ptr;
  rp::RunSettings rs_;
  rs_.start = {-1.0, 0.0, 0.0};
  rs_.max_steps = 80;
  rs_.command_latency = true;
  const rp::Task task = rp::make_task(rp::PathKind::kStraight, rp::to_pose(rs_.start));
  for (std::uint64_t seed : {1u, 2u}) {
    rs_.sim_seed = seed;
    const auto r = rp::run_closed_loop(simulator, mpc, task, rs_);
    EXPECT_EQ(r.steps, 80);
    EXPECT_GT(r.trajectory.back().x - r.trajectory.front().x, 1.0) << "seed " << seed;
    EXPECT_LT(r.cost.mean(), 3.5) << "seed " << seed;
  }
}
