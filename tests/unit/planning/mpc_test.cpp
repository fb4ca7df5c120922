#include "roachlab/planning/mpc.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <thread>

#include "new_counter.hpp"
#include "roachlab/core/robot_constants.hpp"
#include "roachlab/learning/model.hpp"
#include "unicycle_model.hpp"

namespace rp = roachlab::planning;
namespace rl = roachlab::learning;
namespace rs = roachlab::state;
using planning_test::input;
using planning_test::pose_state;
using planning_test::UnicycleModel;

namespace {

using roachlab::kPi;

// The paper's random-shooting MPC (sampler "rs") on the analytic unicycle.
rp::SamplingMpc unicycle_mpc(rp::MpcSettings s = {}, UnicycleModel** raw = nullptr) {
  auto m = std::make_unique<UnicycleModel>();
  if (raw)
    *raw = m.get();
  return rp::SamplingMpc(std::move(m), rp::make_sampler("rs", s), s);
}

}  // namespace

// With a carpet-like turn rate (0.25 rad/s per rev/s of L - R) a 0.4 s horizon with the
// heading weight 5 barely turns toward the path (turning costs heading error before the distance
// drops, docs/planner.md "Cost"); these tests plan over H = 8 with the paper's weights.
TEST(PlanningMpc, TurnsTowardTheStraightPath) {
  rp::Task task = rp::make_task(rp::PathKind::kStraight);
  task.weights = rp::kPaperWeights;
  rp::MpcSettings ms;
  ms.horizon = 8;
  auto mpc = unicycle_mpc(ms);
  // Left of the path: turn right (left legs faster).
  auto out = mpc.act(input(task, pose_state(0.2, 0.3, 0.0)));
  EXPECT_GT(out.action[0] - out.action[1], 1.0);
  // Right of the path: turn left.
  out = mpc.act(input(task, pose_state(0.2, -0.3, 0.0)));
  EXPECT_GT(out.action[1] - out.action[0], 1.0);
  // On the path and aligned: go straight and fast (progress is rewarded).
  out = mpc.act(input(task, pose_state(0.2, 0.0, 0.0)));
  EXPECT_LT(std::abs(out.action[0] - out.action[1]), 2.0);
  double mean_rate = 0.0;
  for (const auto& a : out.sequence)
    mean_rate += 0.5 * (a[0] + a[1]) / static_cast<double>(out.sequence.size());
  // Progress is rewarded, but weakly over 0.8 s (10 x 0.03 m per rev/s): faster than the
  // uniform mean of 5.5 rev/s, and far cheaper than the average candidate.
  EXPECT_GT(mean_rate, 5.5);
  EXPECT_LT(out.cost, mpc.candidate_costs().total.mean() - 5.0);
  ASSERT_EQ(out.sequence.size(), 8u);
  ASSERT_EQ(out.predicted.size(), 8u);
  for (std::size_t h = 0; h < 8; ++h)
    EXPECT_LT(std::abs(out.predicted[h].y), 0.05);
  EXPECT_EQ(out.sequence[0], out.action);
  EXPECT_GT(out.predicted[7].x, 0.2);
  EXPECT_LT(out.cost_progress, 0.0);
  EXPECT_NEAR(out.cost,
              task.weights.fp * out.cost_distance + task.weights.ff * out.cost_progress +
                  task.weights.fh * out.cost_heading,
              1e-9);
}

// The paper's H = 4: its heading term makes turning back towards the line not pay, so from
// 0.3 m beside the path the MPC barely turns; the heading lookahead turns it back.
TEST(PlanningMpc, HeadingLookaheadTurnsBackAtTheShortHorizon) {
  rp::Task task = rp::make_task(rp::PathKind::kStraight);
  for (double y : {0.3, -0.3}) {
    rp::MpcSettings ms;  // N 500, H 4
    auto paper = unicycle_mpc(ms);
    ms.critics.heading_lookahead = 0.2;
    auto pursuit = unicycle_mpc(ms);
    const auto a = paper.act(input(task, pose_state(0.2, y, 0.0))).action;
    const auto b = pursuit.act(input(task, pose_state(0.2, y, 0.0))).action;
    const double sign = y > 0 ? 1.0 : -1.0;  // left of the path: turn right (left legs faster)
    EXPECT_GT(sign * (b[0] - b[1]), 2.0) << y;
    EXPECT_LT(sign * (a[0] - a[1]), 1.0) << y;
  }
}

TEST(PlanningMpc, ClosedLoopFollowsStraightAndLeftPaths) {
  UnicycleModel plant;
  for (auto kind : {rp::PathKind::kStraight, rp::PathKind::kLeft}) {
    const rp::Pose2 start{0.5, -0.25, 0.4};
    rp::Task task = rp::make_task(kind, start, 0.5);
    task.weights = rp::kPaperWeights;
    rp::MpcSettings ms;
    ms.horizon = 8;
    auto mpc = unicycle_mpc(ms);
    rp::PathTracker tracker(task.path);
    // Start 0.15 m off the path and 0.3 rad off its heading.
    rs::State s = pose_state(start.x - 0.15 * std::sin(start.yaw),
                             start.y + 0.15 * std::cos(start.yaw), start.yaw + 0.3);
    double late_distance = 0.0;
    const int steps = kind == rp::PathKind::kStraight ? 60 : 120;
    for (int k = 0; k < steps; ++k) {
      tracker.update(s[rs::kX], s[rs::kY]);
      const auto out = mpc.act(input(task, s, tracker.segment()));
      s = plant.step(s, out.action);
      if (k >= steps / 2)
        late_distance = std::max(late_distance, tracker.distance());
    }
    EXPECT_LT(late_distance, 0.05) << rp::path_kind_name(kind);
    if (kind == rp::PathKind::kLeft) {
      EXPECT_GE(tracker.segment(), 3);  // went round the corner onto the (2, y) leg
    }
  }
}

// The paper's code's horizon: H free actions after the action in flight, H + 1 scored points.
TEST(PlanningMpc, FixFirstActionUsesTheExecutingAction) {
  rp::MpcSettings ms;
  ms.horizon = 5;
  ms.fix_first_action = true;
  UnicycleModel* model = nullptr;
  auto mpc = unicycle_mpc(ms, &model);
  const rp::Task task = rp::make_task(rp::PathKind::kStraight);
  auto in = input(task, pose_state(0.3, 0.2, 0.1));
  in.executing = {3.0, 7.0};
  const Eigen::Index before = model->columns;
  const auto out = mpc.act(in);
  // Five free actions follow the one in flight; the first free action of the best is sent.
  ASSERT_EQ(out.sequence.size(), 5u);
  EXPECT_EQ(out.action, out.sequence[0]);
  EXPECT_FALSE((mpc.candidate_actions(0).row(0).array() == 3.0f).all());
  // The first predicted point is the executing action applied to the current state, computed
  // once (1 column) and shared: 1 + 5 N columns in all, 6 points per candidate.
  ASSERT_EQ(out.predicted.size(), 6u);
  const rs::State first = UnicycleModel().step(in.state, in.executing);
  EXPECT_NEAR(out.predicted[0].x, first[rs::kX], 1e-6);
  EXPECT_NEAR(out.predicted[0].y, first[rs::kY], 1e-6);
  EXPECT_EQ(model->columns - before, 1 + 5 * ms.samples);
  const auto& pts = mpc.rollout_points();
  ASSERT_EQ(pts.horizon(), 6);
  EXPECT_TRUE((pts.x.col(0).array() == pts.x(0, 0)).all());

  // The old roachlab horizon (legacy_horizon): H = 5 counted the action in flight, 4 free.
  ms.legacy_horizon = true;
  UnicycleModel* legacy_model = nullptr;
  auto legacy = unicycle_mpc(ms, &legacy_model);
  const auto ol = legacy.act(in);
  ASSERT_EQ(ol.sequence.size(), 4u);
  ASSERT_EQ(ol.predicted.size(), 5u);
  EXPECT_EQ(legacy_model->columns, 1 + 4 * ms.samples);

  // Without it the first action is sampled and sent, and H points are scored.
  auto plain = unicycle_mpc();
  const auto o2 = plain.act(in);
  EXPECT_EQ(o2.action, o2.sequence[0]);
  EXPECT_EQ(o2.predicted.size(), 4u);
  EXPECT_FALSE((plain.candidate_actions(0).row(0).array() == 3.0f).all());
}

TEST(PlanningMpc, SamplesWithinBoundsAndReproducible) {
  rp::MpcSettings ms;
  ms.left = {3.0, 4.0};
  ms.right = {6.0, 8.0};
  ms.seed = 7;
  auto a = unicycle_mpc(ms);
  auto b = unicycle_mpc(ms);
  const rp::Task task = rp::make_task(rp::PathKind::kZigzag);
  const auto in = input(task, pose_state(0.1, 0.05, 0.7));
  const auto oa = a.act(in);
  const auto ob = b.act(in);
  EXPECT_EQ(oa.action, ob.action);
  for (int h = 0; h < ms.horizon; ++h) {
    const auto& m = a.candidate_actions(h);
    EXPECT_GE(m.row(0).minCoeff(), 3.0f);
    EXPECT_LE(m.row(0).maxCoeff(), 4.0f);
    EXPECT_GE(m.row(1).minCoeff(), 6.0f);
    EXPECT_LE(m.row(1).maxCoeff(), 8.0f);
    EXPECT_GT(m.row(0).maxCoeff() - m.row(0).minCoeff(), 0.9f);  // spread over the range
    EXPECT_TRUE((m.array() == b.candidate_actions(h).array()).all());
  }
  const rl::Matrix first = a.candidate_actions(0);
  a.act(in);
  EXPECT_FALSE((a.candidate_actions(0).array() == first.array()).all());  // new draws
  a.reset();
  a.act(in);
  EXPECT_TRUE((a.candidate_actions(0).array() == first.array()).all());  // restarted
  ms.seed = 8;
  auto c = unicycle_mpc(ms);
  c.act(in);
  EXPECT_FALSE((c.candidate_actions(0).array() == first.array()).all());
}

TEST(PlanningMpc, BestCandidateHasTheLowestCost) {
  auto mpc = unicycle_mpc();
  const rp::Task task = rp::make_task(rp::PathKind::kRight);
  const auto out = mpc.act(input(task, pose_state(0.4, 0.1, -0.2)));
  const auto& c = mpc.candidate_costs();
  EXPECT_DOUBLE_EQ(out.cost, c.total.minCoeff());
  EXPECT_DOUBLE_EQ(c.total[mpc.best_candidate()], out.cost);
  EXPECT_EQ(out.action[0], mpc.candidate_actions(0)(0, mpc.best_candidate()));
}

TEST(PlanningMpc, NoOperatorNewInTheHotLoop) {
  rp::MpcSettings ms;
  ms.horizon = 5;
  ms.fix_first_action = true;
  auto mpc = unicycle_mpc(ms);
  const rp::Task task = rp::make_task(rp::PathKind::kStraight);
  auto in = input(task, pose_state(0.1, 0.1, 0.0));
  rp::ControlOutput out;
  mpc.act(in, out);  // sizes the output once
  const long before = g_news.load();
  for (int k = 0; k < 5; ++k)
    mpc.act(in, out);
  EXPECT_EQ(g_news.load() - before, 0);
  // With a time budget (chunked rollouts) too.
  ms.time_budget_s = 1.0;
  ms.budget_chunk = 64;
  auto chunked = unicycle_mpc(ms);
  chunked.act(in, out);
  const long before_chunked = g_news.load();
  for (int k = 0; k < 5; ++k)
    chunked.act(in, out);
  EXPECT_EQ(g_news.load() - before_chunked, 0);
}

// A budget that is never reached rolls the candidates out chunk by chunk (the last chunk
// overlapping the one before) and chooses exactly what one batch of N chooses.
TEST(PlanningMpc, ChunkedRolloutsChooseWhatOneBatchChooses) {
  for (const bool fix : {false, true}) {
    rp::MpcSettings ms;
    ms.horizon = 5;
    ms.fix_first_action = fix;
    ms.seed = 3;
    rp::MpcSettings chunked = ms;
    chunked.time_budget_s = 1000.0;
    chunked.budget_chunk = 64;  // 500 = 7 x 64 + an overlapping 64
    auto a = unicycle_mpc(ms);
    UnicycleModel* model = nullptr;
    auto b = unicycle_mpc(chunked, &model);
    const rp::Task task = rp::make_task(rp::PathKind::kLeft);
    auto in = input(task, pose_state(0.3, -0.1, 0.4));
    in.executing = {4.0, 6.0};
    for (int k = 0; k < 3; ++k) {
      const auto oa = a.act(in);
      const auto ob = b.act(in);
      EXPECT_EQ(ob.candidates, 500);
      EXPECT_EQ(oa.candidates, 500);
      EXPECT_EQ(oa.action, ob.action);
      EXPECT_EQ(oa.sequence, ob.sequence);
      EXPECT_DOUBLE_EQ(oa.cost, ob.cost);
      EXPECT_TRUE((a.candidate_costs().total == b.candidate_costs().total).all()) << fix;
      EXPECT_TRUE((a.rollout_points().y.array() == b.rollout_points().y.array()).all());
    }
    // Every model call but the shared first step is one chunk of 64 columns.
    const Eigen::Index per_step = (fix ? 1 : 0) + 8 * 64 * 5;
    EXPECT_EQ(model->columns, 3 * per_step);
  }
}

namespace {

// The unicycle, slowed down: each predict() sleeps (a machine that stalls the planner).
class SlowUnicycle final : public rp::MotionModel {
 public:
  explicit SlowUnicycle(std::chrono::microseconds per_call) : per_call_(per_call) {}
  void reserve(Eigen::Index n) override { inner_.reserve(n); }
  void begin_step(const rp::ConstMatrixRef& c) override { inner_.begin_step(c); }
  void predict(const rp::ConstMatrixRef& s, const rp::ConstMatrixRef& a,
               rp::MatrixRef delta) override {
    std::this_thread::sleep_for(per_call_);
    inner_.predict(s, a, delta);
  }
  UnicycleModel inner_;

 private:
  std::chrono::microseconds per_call_;
};

}  // namespace

// A step whose rollouts run past the budget stops after the chunk that crossed it and chooses
// the best of the candidates it rolled out; with time to spare it rolls out all N.
TEST(PlanningMpc, TimeBudgetCutsASlowStepShort) {
  rp::MpcSettings ms;
  ms.horizon = 4;
  ms.time_budget_s = 0.003;
  ms.budget_chunk = 50;
  auto slow = std::make_unique<SlowUnicycle>(std::chrono::milliseconds(1));
  SlowUnicycle* raw = slow.get();
  rp::SamplingMpc mpc(std::move(slow), rp::make_sampler("rs", ms), ms);
  const rp::Task task = rp::make_task(rp::PathKind::kStraight);
  const auto in = input(task, pose_state(0.2, 0.3, 0.0));
  const auto out = mpc.act(in);
  // One chunk is 4 calls of >= 1 ms each, past the 3 ms budget: only the first 50 candidates.
  EXPECT_EQ(out.candidates, 50);
  EXPECT_EQ(raw->inner_.columns, 4 * 50);
  EXPECT_LT(mpc.best_candidate(), 50);
  const auto& c = mpc.candidate_costs();
  EXPECT_DOUBLE_EQ(out.cost, c.total.head(50).minCoeff());
  EXPECT_TRUE(std::isinf(c.total.tail(450).minCoeff()));  // never chosen
  EXPECT_EQ(out.action[0], mpc.candidate_actions(0)(0, mpc.best_candidate()));
  // Even cut short it still turns right, towards the line.
  EXPECT_GT(out.action[0] - out.action[1], 0.0);

  // The same model with a budget of 10 s: all 500.
  ms.time_budget_s = 10.0;
  rp::SamplingMpc patient(std::make_unique<SlowUnicycle>(std::chrono::microseconds(100)),
                          rp::make_sampler("rs", ms), ms);
  EXPECT_EQ(patient.act(in).candidates, 500);
}

TEST(PlanningMpc, RejectsBadSettingsAndMissingTask) {
  rp::MpcSettings ms;
  ms.horizon = 1;
  ms.fix_first_action = true;
  ms.legacy_horizon = true;  // no free action left
  EXPECT_THROW(unicycle_mpc(ms), std::invalid_argument);
  ms = {};
  ms.horizon = 0;
  EXPECT_THROW(unicycle_mpc(ms), std::invalid_argument);
  ms = {};
  ms.samples = 0;
  EXPECT_THROW(unicycle_mpc(ms), std::invalid_argument);
  ms = {};
  ms.left = {5.0, 4.0};
  EXPECT_THROW(unicycle_mpc(ms), std::invalid_argument);
  ms = {};
  ms.critics.heading_lookahead = -0.1;
  EXPECT_THROW(unicycle_mpc(ms), std::invalid_argument);
  ms.critics.heading_lookahead = std::numeric_limits<double>::infinity();
  EXPECT_THROW(unicycle_mpc(ms), std::invalid_argument);
  ms = {};
  ms.time_budget_s = -0.001;
  EXPECT_THROW(unicycle_mpc(ms), std::invalid_argument);
  ms.time_budget_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(unicycle_mpc(ms), std::invalid_argument);
  ms = {};
  ms.budget_chunk = 0;
  EXPECT_THROW(unicycle_mpc(ms), std::invalid_argument);
  EXPECT_THROW(rp::SamplingMpc(nullptr, rp::make_sampler("rs", {}), {}), std::invalid_argument);
  EXPECT_THROW(rp::SamplingMpc(std::make_unique<UnicycleModel>(), nullptr, {}),
               std::invalid_argument);
  auto mpc = unicycle_mpc();
  EXPECT_THROW(mpc.act(rp::ControlInput{}), std::invalid_argument);
}

namespace {

// A default-size image-conditioned model with random weights and output statistics that keep
// the predicted changes small (so the cost separates the candidates).
rl::ImageConditionedModel small_step_image_model() {
  rl::ImageConditionedModel m{rl::ImageModelSettings{}};
  rl::Vector out_mean = rl::Vector::Zero(24), out_std = rl::Vector::Constant(24, 0.01f);
  out_mean[rs::kX] = 0.02f;
  m.set_normalizers(rl::Normalizer::identity(23), rl::Normalizer(out_mean, out_std));
  return m;
}

}  // namespace

TEST(PlanningMpc, FoldedAndUnfoldedChooseIdenticalActions) {
  const rl::ImageConditionedModel model = small_step_image_model();
  rp::MpcSettings ms;
  ms.horizon = 5;
  ms.fix_first_action = true;
  ms.seed = 3;
  auto folded_model = std::make_unique<rp::LearnedMotionModel>(model, rp::LearnedModelSettings{});
  rp::LearnedMotionModel* folded_raw = folded_model.get();
  rp::SamplingMpc folded(std::move(folded_model), rp::make_sampler("rs", ms), ms);
  rp::SamplingMpc unfolded(
      std::make_unique<rp::LearnedMotionModel>(model, rp::LearnedModelSettings{false, 1}),
      rp::make_sampler("rs", ms), ms);
  EXPECT_TRUE(folded_raw->folding());
  const rp::Task task = rp::make_task(rp::PathKind::kZigzag);
  rs::State s = pose_state(0.0, 0.0, 0.5);
  rp::ControlInput in = input(task, s);
  in.conditioning = rl::Vector::Constant(6, 0.3f);
  in.conditioning[5] = 1.0f;
  for (int k = 0; k < 6; ++k) {
    const auto a = folded.act(in);
    const auto b = unfolded.act(in);
    EXPECT_EQ(a.action, b.action) << "step " << k;
    EXPECT_NEAR(a.cost, b.cost, 1e-3 * (1.0 + std::abs(b.cost))) << "step " << k;
    in.executing = a.action;
    in.state[rs::kX] = a.predicted[0].x;  // move on along the plan
    in.state[rs::kY] = a.predicted[0].y;
    in.state[rs::kCosYaw] = std::cos(a.predicted[0].yaw);
    in.state[rs::kSinYaw] = std::sin(a.predicted[0].yaw);
  }
  EXPECT_EQ(folded_raw->folds(), 1);  // constant features: folded once
  in.conditioning[0] = -0.2f;
  const auto a = folded.act(in);
  const auto b = unfolded.act(in);
  EXPECT_EQ(a.action, b.action);
  EXPECT_EQ(folded_raw->folds(), 2);
  // Features are required for a conditioned model.
  in.conditioning.resize(0);
  EXPECT_THROW(folded.act(in), std::invalid_argument);
  EXPECT_GT(folded_raw->flops_per_column(), 0.0);
  EXPECT_LT(folded_raw->flops_per_column(),
            rp::LearnedMotionModel(model, {false, 1}).flops_per_column() / 4);
}

TEST(PlanningMpc, LearnedModelPredictsTheModelsRawDeltas) {
  rl::PlainModelSettings ps;
  ps.hidden = {16};
  const rl::PlainModel plain(ps);
  rp::LearnedMotionModel lm(plain);
  lm.reserve(8);
  lm.begin_step(rl::Matrix());
  const rl::Matrix s = rl::Matrix::Random(24, 8), a = rl::Matrix::Random(2, 8);
  rl::Matrix d(24, 8), d1(24, 1);
  lm.predict(s, a, d);
  const rl::Matrix ref = plain.predict(s, a);
  EXPECT_TRUE(d.isApprox(ref, 1e-6f));
  lm.predict(s.col(2), a.col(2), d1);  // single column (fix_first_action's first step)
  EXPECT_TRUE(d1.col(0).isApprox(ref.col(2), 1e-6f));
  EXPECT_FALSE(lm.folding());
  EXPECT_DOUBLE_EQ(lm.flops_per_column(), 2.0 * (16 * 23 + 24 * 16));
}
