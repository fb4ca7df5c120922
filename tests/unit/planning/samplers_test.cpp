// The planner family: samplers (random shooting, CEM, MPPI), critics and the controller registry.
// Hand-computed cases and known optima; the closed-loop checks use the analytic unicycle.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <string>

#include "new_counter.hpp"
#include "roachlab/learning/model.hpp"
#include "roachlab/planning/critics.hpp"
#include "roachlab/planning/mpc.hpp"
#include "roachlab/planning/registry.hpp"
#include "roachlab/planning/sampler.hpp"
#include "unicycle_model.hpp"

namespace rp = roachlab::planning;
namespace rl = roachlab::learning;
namespace rs = roachlab::state;
using planning_test::input;
using planning_test::pose_state;
using planning_test::UnicycleModel;

namespace {

rp::SamplerShape shape(Eigen::Index n, int horizon, std::uint64_t seed = 5) {
  rp::SamplerShape s;
  s.samples = n;
  s.horizon = horizon;
  s.seed = seed;
  return s;
}

rp::ActionSet action_set(const rp::SamplerShape& s) {
  return rp::ActionSet(static_cast<std::size_t>(s.horizon), rl::Matrix(2, s.samples));
}

// A quadratic with its optimum at (left, right) = (4 + 0.2 h, 7 - 0.3 h) in step h.
Eigen::ArrayXd quadratic_costs(const rp::ActionSet& a) {
  Eigen::ArrayXd c = Eigen::ArrayXd::Zero(a.front().cols());
  for (std::size_t h = 0; h < a.size(); ++h)
    for (Eigen::Index i = 0; i < c.size(); ++i) {
      const double dl = a[h](0, i) - (4.0 + 0.2 * static_cast<double>(h));
      const double dr = a[h](1, i) - (7.0 - 0.3 * static_cast<double>(h));
      c[i] += dl * dl + dr * dr;
    }
  return c;
}

// Runs one planning step of `sampler` against the quadratic; returns the plan.
std::vector<rs::Action> plan_quadratic(rp::Sampler& sampler, rp::ActionSet& a) {
  sampler.begin_step({5.0, 5.0});
  Eigen::ArrayXd costs;
  for (int it = 0; it < sampler.iterations(); ++it) {
    sampler.sample(it, a);
    costs = quadratic_costs(a);
    sampler.update(it, a, costs, costs.size());
  }
  std::vector<rs::Action> plan;
  sampler.plan(a, costs, costs.size(), plan);
  return plan;
}

}  // namespace

TEST(PlanningSamplers, NormalsHaveUnitVarianceAndAreSeeded) {
  rp::SplitMix64 a(3), b(3), c(4);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.01);
  EXPECT_NE(rp::SplitMix64(3).normal(), c.normal());
}

TEST(PlanningSamplers, EverySamplerIsDeterministicWithinBoundsAndRestartsOnReset) {
  rp::SamplerShape s = shape(64, 4, 11);
  s.left = {3.0, 5.0};
  s.right = {6.0, 8.5};
  for (const std::string name : {"rs", "cem", "mppi"}) {
    rp::MpcSettings ms;
    ms.samples = 64;
    ms.horizon = 4;
    ms.left = s.left;
    ms.right = s.right;
    ms.seed = 11;
    ms.cem.elites = 8;
    auto x = rp::make_sampler(name, ms);
    auto y = rp::make_sampler(name, ms);
    rp::ActionSet ax = action_set(s), ay = action_set(s);
    const auto px = plan_quadratic(*x, ax);
    const auto py = plan_quadratic(*y, ay);
    EXPECT_EQ(px, py) << name;
    for (std::size_t h = 0; h < ax.size(); ++h) {
      EXPECT_TRUE((ax[h].array() == ay[h].array()).all()) << name;
      EXPECT_GE(ax[h].row(0).minCoeff(), 3.0f) << name;
      EXPECT_LE(ax[h].row(0).maxCoeff(), 5.0f) << name;
      EXPECT_GE(ax[h].row(1).minCoeff(), 6.0f) << name;
      EXPECT_LE(ax[h].row(1).maxCoeff(), 8.5f) << name;
    }
    // A second step differs (new draws, warm start); after reset() the first comes again.
    plan_quadratic(*x, ax);
    const rl::Matrix second = ax[1];
    x->reset();
    const auto again = plan_quadratic(*x, ax);
    EXPECT_EQ(again, px) << name;
    EXPECT_FALSE((ax[1].array() == second.array()).all()) << name;
    // Another seed, other candidates.
    ms.seed = 12;
    auto z = rp::make_sampler(name, ms);
    rp::ActionSet az = action_set(s);
    plan_quadratic(*z, az);
    EXPECT_FALSE((az[2].array() == ay[2].array()).all()) << name;
  }
}

TEST(PlanningSamplers, CemConvergesOnAKnownQuadratic) {
  rp::CemSettings c;
  c.iterations = 12;
  c.elites = 20;
  c.alpha = 0.1;
  const rp::SamplerShape s = shape(200, 5);
  auto cem = rp::make_cem(s, c);
  rp::ActionSet a = action_set(s);
  const auto plan = plan_quadratic(*cem, a);
  ASSERT_EQ(plan.size(), 5u);
  for (std::size_t h = 0; h < plan.size(); ++h) {
    EXPECT_NEAR(plan[h][0], 4.0 + 0.2 * static_cast<double>(h), 0.1) << h;
    EXPECT_NEAR(plan[h][1], 7.0 - 0.3 * static_cast<double>(h), 0.1) << h;
  }
  // Random shooting with the same 2400 evaluations in one batch is far less precise.
  auto rs_sampler = rp::make_random_shooting(shape(2400, 5));
  rp::ActionSet b = action_set(shape(2400, 5));
  const auto rs_plan = plan_quadratic(*rs_sampler, b);
  double cem_err = 0, rs_err = 0;
  for (std::size_t h = 0; h < plan.size(); ++h) {
    const double tl = 4.0 + 0.2 * static_cast<double>(h), tr = 7.0 - 0.3 * static_cast<double>(h);
    cem_err += std::hypot(plan[h][0] - tl, plan[h][1] - tr);
    rs_err += std::hypot(rs_plan[h][0] - tl, rs_plan[h][1] - tr);
  }
  EXPECT_LT(cem_err * 5.0, rs_err);
}

TEST(PlanningSamplers, WarmStartShiftsThePreviousPlanByOneStep) {
  for (const std::string name : {"cem", "mppi"}) {
    rp::MpcSettings ms;
    ms.samples = 100;
    ms.horizon = 5;
    ms.cem.elites = 10;
    ms.cem.iterations = 3;
    ms.mppi.iterations = 3;
    auto sampler = rp::make_sampler(name, ms);
    rp::ActionSet a = action_set(shape(100, 5));
    // The first step starts from the centre of the bounds: candidate 0 is (5.5, 5.5) everywhere.
    sampler->begin_step({5.0, 5.0});
    sampler->sample(0, a);
    for (const auto& m : a) {
      EXPECT_FLOAT_EQ(m(0, 0), 5.5f) << name;
      EXPECT_FLOAT_EQ(m(1, 0), 5.5f) << name;
    }
    Eigen::ArrayXd costs = quadratic_costs(a);
    sampler->update(0, a, costs, costs.size());
    for (int it = 1; it < 3; ++it) {
      sampler->sample(it, a);
      costs = quadratic_costs(a);
      sampler->update(it, a, costs, costs.size());
    }
    // Candidate 0 of the next sample is the refitted mean / nominal.
    sampler->sample(3, a);
    std::vector<rs::Action> mean;
    for (const auto& m : a)
      mean.push_back({m(0, 0), m(1, 0)});
    // Next step: that sequence shifted by one, its last action repeated.
    sampler->begin_step({5.0, 5.0});
    sampler->sample(0, a);
    for (std::size_t h = 0; h + 1 < a.size(); ++h) {
      EXPECT_NEAR(a[h](0, 0), mean[h + 1][0], 1e-5) << name << " step " << h;
      EXPECT_NEAR(a[h](1, 0), mean[h + 1][1], 1e-5) << name << " step " << h;
    }
    EXPECT_NEAR(a.back()(0, 0), mean.back()[0], 1e-5) << name;
    EXPECT_NEAR(a.back()(1, 0), mean.back()[1], 1e-5) << name;
    // reset() forgets the warm start.
    sampler->reset();
    sampler->begin_step({5.0, 5.0});
    sampler->sample(0, a);
    EXPECT_FLOAT_EQ(a[0](0, 0), 5.5f) << name;
  }
}

TEST(PlanningSamplers, MppiWeightsMatchAHandComputation) {
  Eigen::ArrayXd costs(4), w(4);
  costs << 3.0, 1.0, 2.0, std::numeric_limits<double>::infinity();
  rp::mppi_weights(costs, 4, 1.0, w);
  // exp(-(c - 1) / 1): e^-2, 1, e^-1, 0; sum 1 + e^-1 + e^-2 = 1.503214724...
  const double sum = 1.0 + std::exp(-1.0) + std::exp(-2.0);
  EXPECT_NEAR(w[0], std::exp(-2.0) / sum, 1e-12);
  EXPECT_NEAR(w[1], 1.0 / sum, 1e-12);
  EXPECT_NEAR(w[2], std::exp(-1.0) / sum, 1e-12);
  EXPECT_EQ(w[3], 0.0);
  // Temperature 2: exp(-(c - 1) / 2).
  rp::mppi_weights(costs, 3, 2.0, w);
  const double s2 = std::exp(-1.0) + 1.0 + std::exp(-0.5);
  EXPECT_NEAR(w[0], std::exp(-1.0) / s2, 1e-12);
  EXPECT_NEAR(w[2], std::exp(-0.5) / s2, 1e-12);
  // No finite cost: the plain mean.
  costs.setConstant(std::numeric_limits<double>::infinity());
  rp::mppi_weights(costs, 4, 1.0, w);
  EXPECT_TRUE((w == 0.25).all());
  EXPECT_THROW(rp::mppi_weights(costs, 0, 1.0, w), std::invalid_argument);
}

TEST(PlanningSamplers, MppiPlanIsTheWeightedMeanOfTheCandidates) {
  rp::MppiSettings m;
  m.temperature = 0.5;
  const rp::SamplerShape s = shape(3, 2);
  auto mppi = rp::make_mppi(s, m);
  rp::ActionSet a = action_set(s);
  mppi->begin_step({5.0, 5.0});
  mppi->sample(0, a);
  Eigen::ArrayXd costs(3);
  costs << 0.4, 0.0, 1.0;
  mppi->update(0, a, costs, 3);
  std::vector<rs::Action> plan;
  EXPECT_EQ(mppi->plan(a, costs, 3, plan), -1);  // not one of the candidates
  const double w0 = std::exp(-0.8), w1 = 1.0, w2 = std::exp(-2.0), sum = w0 + w1 + w2;
  for (std::size_t h = 0; h < 2; ++h)
    for (int side = 0; side < 2; ++side)
      EXPECT_NEAR(plan[h][static_cast<std::size_t>(side)],
                  (w0 * a[h](side, 0) + w1 * a[h](side, 1) + w2 * a[h](side, 2)) / sum, 1e-5);
  // Only the rolled-out prefix counts: with rolled = 1 the plan is candidate 0.
  mppi->update(0, a, costs, 1);
  mppi->plan(a, costs, 1, plan);
  EXPECT_NEAR(plan[1][0], a[1](0, 0), 1e-6);
}

TEST(PlanningSamplers, MppiNoiseIsCorrelatedAlongTheHorizon) {
  for (const double rho : {0.0, 0.8}) {
    rp::MppiSettings m;
    m.correlation = rho;
    m.sd_speed = 0.5;  // small: the clamp to [2, 9] around 5.5 stays rare
    m.sd_turn = 0.5;
    const rp::SamplerShape s = shape(4000, 2);
    auto mppi = rp::make_mppi(s, m);
    rp::ActionSet a = action_set(s);
    mppi->begin_step({5.0, 5.0});
    mppi->sample(0, a);
    // Correlation of the speed noise of step 0 and step 1 over the candidates (1..n).
    double sxy = 0, sxx = 0, syy = 0;
    for (Eigen::Index i = 1; i < s.samples; ++i) {
      const double x = 0.5 * (a[0](0, i) + a[0](1, i)) - 5.5;
      const double y = 0.5 * (a[1](0, i) + a[1](1, i)) - 5.5;
      sxy += x * y;
      sxx += x * x;
      syy += y * y;
    }
    EXPECT_NEAR(sxy / std::sqrt(sxx * syy), rho, 0.05) << rho;
    EXPECT_NEAR(std::sqrt(syy / (s.samples - 1)), 0.5, 0.03) << rho;  // stationary sd
  }
}

TEST(PlanningSamplers, BadSettingsAreRejected) {
  rp::MpcSettings ms;
  EXPECT_THROW(rp::make_sampler("annealing", ms), std::invalid_argument);
  try {
    rp::make_sampler("annealing", ms);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rs, cem, mppi"), std::string::npos);
  }
  ms.cem.elites = ms.samples + 1;
  EXPECT_THROW(rp::make_sampler("cem", ms), std::invalid_argument);
  ms = {};
  ms.cem.alpha = 1.0;
  EXPECT_THROW(rp::make_sampler("cem", ms), std::invalid_argument);
  ms = {};
  ms.cem.init_sd_turn = 0.0;
  EXPECT_THROW(rp::make_sampler("cem", ms), std::invalid_argument);
  ms = {};
  ms.mppi.temperature = 0.0;
  EXPECT_THROW(rp::make_sampler("mppi", ms), std::invalid_argument);
  ms = {};
  ms.mppi.correlation = 1.0;
  EXPECT_THROW(rp::make_sampler("mppi", ms), std::invalid_argument);
  ms = {};
  ms.mppi.sd_speed = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(rp::make_sampler("mppi", ms), std::invalid_argument);
  ms = {};
  ms.critics.w_smooth = -1.0;
  EXPECT_THROW(rp::make_sampler("rs", ms), std::invalid_argument);
}

// ---------------------------------------------------------------------------------- critics

namespace {

rp::RolloutPoints points_of(const std::vector<std::vector<rp::Pose2>>& rows) {
  rp::RolloutPoints p;
  p.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows[0].size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t h = 0; h < rows[i].size(); ++h) {
      const auto r = static_cast<Eigen::Index>(i), c = static_cast<Eigen::Index>(h);
      p.x(r, c) = static_cast<float>(rows[i][h].x);
      p.y(r, c) = static_cast<float>(rows[i][h].y);
      p.cos_yaw(r, c) = static_cast<float>(std::cos(rows[i][h].yaw));
      p.sin_yaw(r, c) = static_cast<float>(std::sin(rows[i][h].yaw));
    }
  return p;
}

}  // namespace

TEST(PlanningCritics, SmoothnessSumsSquaredActionChangesFromTheActionInFlight) {
  rp::Task task;
  task.path = rp::Path({{0, 0}, {1, 0}});
  const rp::RolloutPoints pts = points_of({{{0.1, 0, 0}, {0.2, 0, 0}}, {{0.1, 0, 0}, {0.2, 0, 0}}});
  rp::ActionSet a(2, rl::Matrix(2, 2));
  a[0] << 6, 5,  // left of candidates 0, 1
      5, 5;      // right
  a[1] << 6, 5, 7, 5;
  rp::CriticSettings cs;
  cs.w_smooth = 0.5;
  const rp::CriticSet critics(cs);
  rp::CandidateCosts c;
  critics.score({&task, 0, &pts, &a, {5.0, 5.0}}, c);
  // Candidate 0: (6-5)^2 + 0 + 0 + (7-5)^2 = 5; candidate 1: no change.
  EXPECT_DOUBLE_EQ(c.smoothness[0], 5.0);
  EXPECT_DOUBLE_EQ(c.smoothness[1], 0.0);
  // The path terms are the same for both (same points): the difference is 0.5 x 5.
  EXPECT_NEAR(c.total[0] - c.total[1], 2.5, 1e-12);
  EXPECT_EQ(critics.critics().size(), 2u);
}

TEST(PlanningCritics, TerminalTermsMeasureTheLastPointAgainstTheWholePath) {
  rp::Task task;
  task.path = rp::Path({{0, 0}, {1, 0}, {2, 0}, {2, 1}});  // 3 m
  // Candidate 0 ends at (1.5, 0.2) on segment 1: 0.2 m off, 0.5 + 1 = 1.5 m left.
  // Candidate 1 ends past the corner on segment 2 at (2.1, 0.4): 0.1 m off, 0.6 m left.
  // Candidate 2 ends beyond the path's end (2, 1.3): clamped, 0 m left, 0.3 m off.
  const rp::RolloutPoints pts = points_of({{{0.9, 0.1, 0}, {1.5, 0.2, 0}},
                                           {{1.8, 0.0, 0}, {2.1, 0.4, 1.57}},
                                           {{2.0, 0.9, 1.57}, {2.0, 1.3, 1.57}}});
  rp::ActionSet a(2, rl::Matrix::Constant(2, 3, 5.0f));
  rp::CriticSettings cs;
  cs.w_terminal_lateral = 10.0;
  cs.w_terminal_remaining = 2.0;
  const rp::CriticSet with(cs);
  const rp::CriticSet without(rp::CriticSettings{});
  rp::CandidateCosts c, base;
  with.score({&task, 1, &pts, &a, {5.0, 5.0}}, c);
  without.score({&task, 1, &pts, &a, {5.0, 5.0}}, base);
  EXPECT_NEAR(c.terminal_lateral[0], 0.2, 1e-6);
  EXPECT_NEAR(c.terminal_remaining[0], 1.5, 1e-6);
  EXPECT_EQ(c.segment[1], 2);
  EXPECT_NEAR(c.terminal_lateral[1], 0.1, 1e-6);
  EXPECT_NEAR(c.terminal_remaining[1], 0.6, 1e-6);
  EXPECT_NEAR(c.terminal_lateral[2], 0.3, 1e-6);
  EXPECT_NEAR(c.terminal_remaining[2], 0.0, 1e-12);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(c.total[i] - base.total[i],
                10.0 * c.terminal_lateral[i] + 2.0 * c.terminal_remaining[i], 1e-9);
  EXPECT_TRUE((base.terminal_remaining == 0.0).all());  // off: not computed
  EXPECT_DOUBLE_EQ(rp::remaining_length(task.path, 0, -0.5), 3.0);
  EXPECT_THROW(rp::remaining_length(task.path, 3, 0.0), std::out_of_range);
}

TEST(PlanningCritics, BadWeightsAreRejected) {
  for (double v : {-1.0, std::numeric_limits<double>::infinity()}) {
    rp::CriticSettings cs;
    cs.w_terminal_remaining = v;
    EXPECT_THROW(rp::CriticSet{cs}, std::invalid_argument);
    cs = {};
    cs.heading_lookahead = v;
    EXPECT_THROW(rp::CriticSet{cs}, std::invalid_argument);
  }
}

// ---------------------------------------------------------------------------------- planners

TEST(PlanningPlanners, CemAndMppiFollowStraightAndLeftPathsOnTheUnicycle) {
  UnicycleModel plant;
  for (const std::string name : {"cem", "mppi"}) {
    for (auto kind : {rp::PathKind::kStraight, rp::PathKind::kLeft}) {
      const rp::Pose2 start{0.5, -0.25, 0.4};
      rp::Task task = rp::make_task(kind, start, 0.5);
      rp::MpcSettings ms = rp::tuned_mpc_settings(name);
      auto mpc = rp::make_sampling_mpc(name, std::make_unique<UnicycleModel>(), ms);
      rp::PathTracker tracker(task.path);
      rs::State s = pose_state(start.x - 0.15 * std::sin(start.yaw),
                               start.y + 0.15 * std::cos(start.yaw), start.yaw + 0.3);
      double late = 0.0;
      const int steps = kind == rp::PathKind::kStraight ? 60 : 120;
      rs::Action executing{0, 0};
      for (int k = 0; k < steps; ++k) {
        tracker.update(s[rs::kX], s[rs::kY]);
        auto in = input(task, s, tracker.segment());
        in.executing = executing;
        const auto out = mpc->act(in);
        EXPECT_EQ(out.iterations, name == "cem" ? ms.cem.iterations : ms.mppi.iterations);
        EXPECT_EQ(out.candidates, out.candidates_planned);
        s = plant.step(s, executing);  // the action in flight runs first (one-step latency)
        executing = out.action;
        if (k >= steps / 2)
          late = std::max(late, tracker.distance());
      }
      EXPECT_LT(late, 0.06) << name << " " << rp::path_kind_name(kind);
      if (kind == rp::PathKind::kLeft) {
        EXPECT_GE(tracker.segment(), 3) << name;
      }
    }
  }
}

TEST(PlanningPlanners, APlanThatIsNoCandidateIsRolledOutAloneAndScored) {
  rp::MpcSettings ms;
  ms.samples = 50;
  ms.horizon = 6;
  ms.fix_first_action = true;
  auto mpc = rp::make_sampling_mpc("mppi", std::make_unique<UnicycleModel>(), ms);
  const rp::Task task = rp::make_task(rp::PathKind::kStraight);
  auto in = input(task, pose_state(0.3, 0.2, 0.1));
  in.executing = {6.0, 4.0};
  const auto out = mpc->act(in);
  EXPECT_EQ(mpc->best_candidate(), -1);
  ASSERT_EQ(out.sequence.size(), 6u);
  ASSERT_EQ(out.predicted.size(), 7u);
  // Replay the plan through the plant: the predicted points are its trajectory.
  UnicycleModel plant;
  rs::State s = plant.step(in.state, in.executing);
  EXPECT_NEAR(out.predicted[0].x, s[rs::kX], 1e-5);
  for (std::size_t h = 0; h < out.sequence.size(); ++h) {
    s = plant.step(s, out.sequence[h]);
    EXPECT_NEAR(out.predicted[h + 1].x, s[rs::kX], 1e-4) << h;
    EXPECT_NEAR(out.predicted[h + 1].y, s[rs::kY], 1e-4) << h;
  }
  // Its cost is the critics' on those points.
  EXPECT_NEAR(out.cost,
              task.weights.fp * out.cost_distance + task.weights.ff * out.cost_progress +
                  task.weights.fh * out.cost_heading,
              1e-6);
}

TEST(PlanningPlanners, NoOperatorNewInTheHotLoopOfCemAndMppi) {
  for (const std::string name : {"cem", "mppi"}) {
    rp::MpcSettings ms = rp::tuned_mpc_settings(name);
    ms.critics.w_smooth = 0.1;
    ms.critics.w_terminal_remaining = 1.0;
    ms.time_budget_s = 1.0;
    ms.budget_chunk = 32;
    auto mpc = rp::make_sampling_mpc(name, std::make_unique<UnicycleModel>(), ms);
    const rp::Task task = rp::make_task(rp::PathKind::kLeft);
    const auto in = input(task, pose_state(0.1, 0.1, 0.0));
    rp::ControlOutput out;
    mpc->act(in, out);
    const long before = g_news.load();
    for (int k = 0; k < 5; ++k)
      mpc->act(in, out);
    EXPECT_EQ(g_news.load() - before, 0) << name;
  }
}

TEST(PlanningPlanners, TimeBudgetStopsFurtherIterations) {
  // A budget of 1 ns: the first chunk of the first iteration is rolled out, nothing more.
  rp::MpcSettings ms;
  ms.samples = 100;
  ms.time_budget_s = 1e-9;
  ms.budget_chunk = 25;
  ms.cem.iterations = 5;
  ms.cem.elites = 5;
  auto mpc = rp::make_sampling_mpc("cem", std::make_unique<UnicycleModel>(), ms);
  const rp::Task task = rp::make_task(rp::PathKind::kStraight);
  const auto out = mpc->act(input(task, pose_state(0.2, 0.3, 0.0)));
  EXPECT_EQ(out.iterations, 1);
  EXPECT_EQ(out.candidates, 25);
  EXPECT_EQ(out.candidates_planned, 500);
  EXPECT_TRUE(std::isfinite(out.cost));
}

// ---------------------------------------------------------------------------------- registry

TEST(PlanningRegistry, EveryNameBuildsItsControllerAndUnknownNamesAreRefused) {
  EXPECT_EQ(rp::controller_names(),
            (std::vector<std::string>{"rs", "cem", "mppi", "diff", "explore", "stop"}));
  rl::PlainModelSettings ps;
  ps.hidden = {8};
  const rl::PlainModel model(ps);
  for (const auto& name : rp::controller_names()) {
    rp::ControllerSettings cc;
    if (rp::is_sampling_planner(name)) {
      cc.mpc = rp::tuned_mpc_settings(name);
      EXPECT_THROW(rp::make_controller(name, cc), std::invalid_argument) << "no model: " << name;
      cc.model = &model;
    }
    const auto c = rp::make_controller(name, cc);
    ASSERT_NE(c, nullptr);
    const std::string got = c->name();
    const std::string expected = name == "diff" ? "differential_drive" : name;
    EXPECT_EQ(got, expected);
    EXPECT_EQ(rp::controller_entry(name).needs_model, rp::is_sampling_planner(name));
  }
  try {
    rp::make_controller("pid", {});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'pid'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("rs, cem, mppi, diff, explore, stop"), std::string::npos);
  }
  EXPECT_THROW(rp::tuned_mpc_settings("diff"), std::invalid_argument);
  EXPECT_TRUE(rp::is_sampling_planner(rp::kDefaultPlanner));
}
