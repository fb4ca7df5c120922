// Random policy, telemetry conversion and lockstep collection in the simulator.
#include "roachlab/data/collection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <mutex>
#include <set>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/planning/controller.hpp"
#include "roachlab/planning/registry.hpp"

using namespace roachlab;

namespace {

state::State at(double x, double y, double yaw) {
  state::State s{};
  s[state::kX] = x;
  s[state::kY] = y;
  s[state::kCosYaw] = std::cos(yaw);
  s[state::kSinYaw] = std::sin(yaw);
  return s;
}

}  // namespace

TEST(DataRandomPolicy, UniformInsideTheCircle) {
  data::RandomPolicySettings p;
  p.min_rev_s = 2.0;
  p.max_rev_s = 9.0;
  data::RandomPolicy policy(p, 7);
  double lo = 1e9, hi = -1e9, sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    int steering = 99;
    const state::Action a = policy.next(at(0.3, -0.2, 1.0), &steering);
    ASSERT_EQ(steering, 0);
    for (double v : a) {
      ASSERT_GE(v, 2.0);
      ASSERT_LE(v, 9.0);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      sum += v;
    }
  }
  EXPECT_LT(lo, 2.01);
  EXPECT_GT(hi, 8.99);
  EXPECT_NEAR(sum / (2 * n), 5.5, 0.05);
}

TEST(DataRandomPolicy, SteersBackOutsideTheCircle) {
  data::RandomPolicySettings p;
  p.min_rev_s = 2.0;
  p.max_rev_s = 9.0;
  const double band = 100.0 / 65.536;
  data::RandomPolicy policy(p, 3);
  // At (1, 0) facing +y: the centre is to the robot's left (behind-left) -> turn left:
  // left slow in [min, min + band], right fast in [max - band, max].
  for (int i = 0; i < 1000; ++i) {
    int steering = 0;
    const state::Action a = policy.next(at(1.0, 0.0, roachlab::kPi / 2), &steering);
    ASSERT_EQ(steering, +1);
    ASSERT_GE(a[0], 2.0);
    ASSERT_LE(a[0], 2.0 + band);
    ASSERT_GE(a[1], 9.0 - band);
    ASSERT_LE(a[1], 9.0);
  }
  // Facing -y at the same place: the centre is to the right -> mirrored.
  for (int i = 0; i < 1000; ++i) {
    int steering = 0;
    const state::Action a = policy.next(at(1.0, 0.0, -roachlab::kPi / 2), &steering);
    ASSERT_EQ(steering, -1);
    ASSERT_GE(a[0], 9.0 - band);
    ASSERT_LE(a[1], 2.0 + band);
  }
  EXPECT_THROW(data::RandomPolicy(data::RandomPolicySettings{9.0, 2.0}, 1), std::invalid_argument);
}

TEST(DataTelemetryToSample, UnwrapsCountersAndScales) {
  data::TelemetryToSample conv;
  sim::RobotTelemetry raw;
  raw.posL = 2147483000;  // near the int32 limit
  raw.posR = -65536;
  raw.gyroZ = 164;  // 10 deg/s
  raw.bemfL = 1024;
  raw.vBatt = 930;
  raw.time_us = 1000000;
  state::TelemetrySample a = conv.convert(raw);
  EXPECT_NEAR(a.crank_right_rad, -2 * roachlab::kPi, 1e-12);
  EXPECT_NEAR(a.gyro_z, 10 * roachlab::kPi / 180, 1e-12);
  EXPECT_NEAR(a.bemf_left_v, 3.3, 1e-12);
  EXPECT_NEAR(a.battery_v, 4.2, 1e-12);
  EXPECT_DOUBLE_EQ(a.t, 1.0);
  raw.posL = static_cast<std::int32_t>(2147483000u + 65536u * 2u);  // wrapped past INT32_MAX
  const state::TelemetrySample b = conv.convert(raw);
  EXPECT_NEAR(b.crank_left_rad - a.crank_left_rad, 4 * roachlab::kPi, 1e-9);
}

TEST(DataCollection, LockstepRolloutsAreConsistentAndThreadIndependent) {
  data::CollectionSettings cs;
  cs.sim.arena = sim::ArenaSettings::uniform(sim::Terrain::kStyrofoam);
  cs.rollouts = 6;
  cs.steps = 30;
  cs.seed = 11;
  cs.first_rollout_id = 500;
  cs.feature_dim = 2;
  cs.feature_extractor = "test";
  std::mutex m;
  std::set<int> threads_seen;
  cs.features = [&](const data::RolloutStart& r) {
    std::lock_guard<std::mutex> lock(m);
    threads_seen.insert(r.thread);
    EXPECT_NE(r.simulator, nullptr);
    return std::vector<float>{static_cast<float>(r.rollout_id), 0.5f};
  };
  std::size_t callbacks = 0;
  cs.on_rollout = [&](const data::Dataset& d) {
    ++callbacks;
    EXPECT_EQ(d.size(), 30u);
  };
  data::CollectionReport rep;
  cs.threads = 2;
  const data::Dataset two = data::collect(cs, &rep);
  cs.threads = 1;
  cs.on_rollout = nullptr;
  const data::Dataset one = data::collect(cs);
  EXPECT_EQ(callbacks, 6u);
  EXPECT_EQ(threads_seen.size(), 2u);
  ASSERT_EQ(rep.rollouts, 6u);
  ASSERT_EQ(two.size(), 180u);
  EXPECT_EQ(two.states, one.states);  // same seeds per rollout, any thread count
  EXPECT_EQ(two.actions, one.actions);
  EXPECT_EQ(data::transition_rows(two).size(), 6u * 29u);

  const double band_lo = cs.policy.min_rev_s, band_hi = cs.policy.max_rev_s;
  for (const auto& r : data::rollout_ranges(two)) {
    EXPECT_GE(r.id, 500);
    EXPECT_LT(r.id, 506);
    const state::State& s0 = two.states[r.begin];
    EXPECT_LE(std::hypot(s0[state::kX], s0[state::kY]), cs.start_radius + 0.05);
    EXPECT_NEAR(std::hypot(s0[state::kVx], s0[state::kVy]), 0.0, 0.1);  // starts at rest
    for (std::size_t i = r.begin; i < r.end; ++i) {
      EXPECT_EQ(two.terrain[i], 1);  // styrofoam
      EXPECT_EQ(two.features_of(i)[0], static_cast<float>(r.id));
      EXPECT_NEAR(two.t[i], 0.1 * two.step[i], 1e-9);
      for (double a : two.actions[i]) {
        EXPECT_GE(a, band_lo);
        EXPECT_LE(a, band_hi);
      }
      const state::State& s = two.states[i];
      EXPECT_NEAR(s[state::kCosYaw] * s[state::kCosYaw] + s[state::kSinYaw] * s[state::kSinYaw],
                  1.0, 1e-9);
      EXPECT_GT(s[state::kVbat], 3.0);
      EXPECT_LT(s[state::kVbat], 4.3);
      if (i > r.begin) {
        // Velocity is the finite difference of the positions over the 0.1 s step.
        const state::State& p = two.states[i - 1];
        EXPECT_NEAR(s[state::kVx], (s[state::kX] - p[state::kX]) / 0.1, 1e-6);
        EXPECT_NEAR(s[state::kVy], (s[state::kY] - p[state::kY]) / 0.1, 1e-6);
      }
    }
    // The robot walks: the crank rate follows the setpoint of the previous step (PID tracking).
    double sum_ratio = 0;
    int n = 0;
    for (std::size_t i = r.begin + 5; i < r.end; ++i) {
      sum_ratio += two.states[i][state::kCrankRateL] / (2 * roachlab::kPi * two.actions[i - 1][0]);
      ++n;
    }
    EXPECT_GT(sum_ratio / n, 0.6);
    EXPECT_LT(sum_ratio / n, 1.3);
  }
}

TEST(DataCollection, SteerBackKeepsTheRobotNearTheCircle) {
  // Small circle: most steps are outside it, the heuristic must act and turn the robot around.
  data::CollectionSettings cs;
  cs.rollouts = 4;
  cs.steps = 50;
  cs.policy.circle_radius = 0.1;
  cs.policy.min_rev_s = 4.0;
  cs.policy.max_rev_s = 12.0;
  cs.start_radius = 0.3;
  data::CollectionReport rep;
  const data::Dataset ds = data::collect(cs, &rep);
  ASSERT_EQ(rep.rollouts, 4u);
  EXPECT_GT(rep.steered_steps, 100u);
  for (const auto& r : data::rollout_ranges(ds)) {
    double max_dist = 0;
    for (std::size_t i = r.begin; i < r.end; ++i)
      max_dist = std::max(max_dist, std::hypot(ds.states[i][state::kX], ds.states[i][state::kY]));
    EXPECT_LT(max_dist, 1.2) << "rollout " << r.id << " wandered off";
  }
}

TEST(DataCollection, ReplaysGivenCommandSequences) {
  data::CollectionSettings cs;
  cs.rollouts = 3;
  cs.steps = 50;
  cs.threads = 1;
  std::vector<state::Action> a, b;
  for (int k = 0; k < 20; ++k) {
    a.push_back({k == 0 ? 0.0 : 3.0 + 0.1 * k, 5.0});
    b.push_back({k == 0 ? 0.0 : 8.0, k == 0 ? 0.0 : 2.0});
  }
  cs.replay = {a, b};
  const data::Dataset ds = data::collect(cs);
  const auto ranges = data::rollout_ranges(ds);
  ASSERT_EQ(ranges.size(), 3u);
  for (std::size_t r = 0; r < 3; ++r) {
    const std::vector<state::Action>& want = r % 2 == 0 ? a : b;
    ASSERT_EQ(ranges[r].end - ranges[r].begin, 20u);  // the sequence's length
    for (std::size_t i = ranges[r].begin; i < ranges[r].end; ++i)
      EXPECT_EQ(ds.actions[i], want[i - ranges[r].begin]);
  }
  // Rollout 1 (left 8, right 2 Hz) turns the robot clockwise (at L - R below about 4 Hz the real
  // robot's counter-clockwise drift, which the twin has, cancels most of the turn: STATS.md).
  // (Summed step by step: over 1.9 s it may turn further than half a revolution.)
  double turned = 0.0;
  for (std::size_t i = ranges[1].begin + 1; i < ranges[1].end; ++i)
    turned += state::wrap_angle(state::yaw_of(ds.states[i]) - state::yaw_of(ds.states[i - 1]));
  EXPECT_LT(turned, -0.3);
  cs.replay = {{}};
  EXPECT_THROW(data::collect(cs), std::invalid_argument);
}

TEST(DataCollection, CommandDelayKeepsThePreviousActionRunning) {
  // Standing still, then 6 Hz on both sides: over the first interval after the command the cranks
  // turn less when the command reaches the robot 50 ms after the state was sampled (the stop
  // runs for those 50 ms), and afterwards both runs walk at the same rate.
  auto crank_rates = [](double delay) {
    data::CollectionSettings cs;
    cs.rollouts = 1;
    cs.steps = 12;
    cs.threads = 1;
    cs.command_delay = delay;
    cs.sim.noise.enabled = false;
    std::vector<state::Action> seq(12, state::Action{6.0, 6.0});
    seq[0] = seq[1] = state::Action{0.0, 0.0};
    cs.replay = {seq};
    const data::Dataset ds = data::collect(cs);
    std::vector<double> rate;
    for (std::size_t i = 0; i < ds.size(); ++i)
      rate.push_back(0.5 * (ds.states[i][state::kCrankRateL] + ds.states[i][state::kCrankRateR]));
    return rate;  // [rad/s] over the interval ending at each step
  };
  const std::vector<double> now = crank_rates(0.0);
  const std::vector<double> late = crank_rates(0.05);
  ASSERT_EQ(now.size(), 12u);
  ASSERT_EQ(late.size(), 12u);
  const double full = 6.0 * 2.0 * roachlab::kPi;  // [rad/s]
  // Step 3 reports the interval in which 6 Hz was first commanded (a_2).
  EXPECT_GT(now[3], 0.4 * full);  // from rest: about 0.58
  EXPECT_LT(late[3], 0.75 * now[3]);
  EXPECT_GT(late[3], 0.1 * full);  // the command did act, 50 ms late
  EXPECT_NEAR(late[10], now[10], 0.15 * full);
  EXPECT_NEAR(late[10], full, 0.2 * full);
}

TEST(DataCollection, BadSettingsThrow) {
  {
    data::CollectionSettings cs;
    cs.rollouts = 1;
    cs.command_delay = 0.1;  // a whole period: the command would never act in its own step
    EXPECT_THROW(data::collect(cs), std::invalid_argument);
    cs.command_delay = -0.01;
    EXPECT_THROW(data::collect(cs), std::invalid_argument);
  }
  data::CollectionSettings cs;
  cs.rollouts = 1;
  cs.feature_dim = 3;  // no callback
  EXPECT_THROW(data::collect(cs), std::invalid_argument);
  cs.feature_dim = 0;
  cs.steps = 0;
  EXPECT_THROW(data::collect(cs), std::invalid_argument);
}

TEST(DataCollection, AppendRunAddsAClosedLoopRunAsOneRollout) {
  // The differential drive along the straight path for 12 steps in the lockstep simulator: the
  // run becomes rollout 7 with one row per state, the decided action on each row, every pair of
  // rows a transition.
  sim::SimSettings sc;
  sim::Simulator simulator(sc);
  planning::RunSettings rs;
  rs.max_steps = 12;
  rs.sim_seed = 3;
  const planning::Task task = planning::make_task(planning::PathKind::kStraight);
  const auto controller = planning::make_controller("diff", planning::ControllerSettings{});
  const planning::RunResult run = planning::run_closed_loop(simulator, *controller, task, rs);
  ASSERT_EQ(run.steps, 12);
  data::Dataset ds;
  data::append_run(ds, run, 7, 0);
  ASSERT_EQ(ds.size(), 13u);
  EXPECT_EQ(data::transition_rows(ds).size(), 12u);
  for (std::size_t t = 0; t < ds.size(); ++t) {
    EXPECT_EQ(ds.rollout[t], 7);
    EXPECT_EQ(ds.step[t], static_cast<std::int32_t>(t));
    EXPECT_NEAR(ds.t[t], 0.1 * static_cast<double>(t), 1e-12);
    EXPECT_EQ(ds.states[t], run.states[t]);
    if (t < 12) {
      EXPECT_EQ(ds.actions[t], run.actions[t]);
    }
  }
  EXPECT_EQ(ds.actions[12], (state::Action{0.0, 0.0}));
  EXPECT_THROW(data::append_run(ds, run, 7, 0), std::invalid_argument);  // id taken
  planning::RunResult bad = run;
  bad.actions.pop_back();
  EXPECT_THROW(data::append_run(ds, bad, 8, 0), std::invalid_argument);
  EXPECT_THROW(data::append_run(ds, planning::RunResult{}, 9, 0), std::invalid_argument);
}
