// Ensembles in the planner: the mean mode predicts the members' mean and measures their spread,
// the per-candidate mode gives every column to one member (the same member for a candidate's
// whole horizon), the rollout engine records the spread per point, the uncertainty critic scores
// it and steers the choice, and the registry builds ensemble planners.
#include "roachlab/learning/ensemble.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "roachlab/planning/mpc.hpp"
#include "roachlab/planning/registry.hpp"
#include "roachlab/planning/rollout.hpp"
#include "unicycle_model.hpp"

namespace rp = roachlab::planning;
namespace rl = roachlab::learning;
namespace rs = roachlab::state;
using planning_test::input;
using planning_test::pose_state;

namespace {

// Small plain members whose outputs are scaled down (output std 0.01), so a predicted step moves
// centimetres, as the robot does.
rl::Ensemble small_ensemble(int k, std::uint64_t seed = 1) {
  std::vector<std::unique_ptr<rl::DynamicsModel>> members;
  for (int m = 0; m < k; ++m) {
    rl::PlainModelSettings ps;
    ps.hidden = {16};
    ps.seed = seed + static_cast<std::uint64_t>(m);
    auto p = std::make_unique<rl::PlainModel>(ps);
    p->set_normalizers(
        rl::Normalizer(rl::Vector::Zero(p->input_dim()), rl::Vector::Ones(p->input_dim())),
        rl::Normalizer(rl::Vector::Zero(24), rl::Vector::Constant(24, 0.01f)));
    members.push_back(std::move(p));
  }
  return rl::Ensemble(std::move(members));
}

rl::Matrix states(Eigen::Index n) {
  rl::Matrix s = rl::Matrix::Random(24, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const float yaw = 0.3f * static_cast<float>(j);
    s(rs::kCosYaw, j) = std::cos(yaw);
    s(rs::kSinYaw, j) = std::sin(yaw);
  }
  return s;
}

}  // namespace

TEST(PlanningEnsemble, MeanModePredictsTheMeanAndTheMembersSpread) {
  const rl::Ensemble e = small_ensemble(3);
  rp::EnsembleMotionModel em(e, rp::EnsembleMode::kMean);
  em.reserve(9);
  em.begin_step(rl::Matrix());
  ASSERT_TRUE(em.has_spread());
  const rl::Matrix s = states(9), a = rl::Matrix::Random(2, 9) * 5.0f;
  rl::Matrix d(24, 9);
  em.predict(s, a, d);
  const rl::Matrix p0 = e.member(0).predict(s, a), p1 = e.member(1).predict(s, a),
                   p2 = e.member(2).predict(s, a);
  EXPECT_TRUE(d.isApprox((p0 + p1 + p2) / 3.0f, 1e-5f));
  for (Eigen::Index j = 0; j < 9; ++j) {
    double v = 0.0;
    for (const rl::Matrix* p : {&p0, &p1, &p2}) {
      const double dx = (*p)(rs::kX, j) - d(rs::kX, j), dy = (*p)(rs::kY, j) - d(rs::kY, j);
      v += (dx * dx + dy * dy) / 3.0;
    }
    EXPECT_NEAR(em.spread()(j), std::sqrt(v), 1e-6) << "column " << j;
    EXPECT_GT(em.spread()(j), 0.0f);
  }
  // Identical members agree: no spread.
  std::vector<std::unique_ptr<rl::DynamicsModel>> same;
  for (int m = 0; m < 3; ++m)
    same.push_back(e.member(0).clone());
  rp::EnsembleMotionModel agree(rl::Ensemble(std::move(same)), rp::EnsembleMode::kMean);
  agree.reserve(9);
  agree.begin_step(rl::Matrix());
  agree.predict(s, a, d);
  EXPECT_TRUE(d.isApprox(p0, 1e-5f));
  EXPECT_LT(agree.spread().head(9).maxCoeff(), 1e-7f);
  EXPECT_DOUBLE_EQ(em.flops_per_column(),
                   3 * rp::LearnedMotionModel(e.member(0)).flops_per_column());
  EXPECT_THROW(rp::EnsembleMotionModel(small_ensemble(1), rp::EnsembleMode::kMean),
               std::invalid_argument);
}

TEST(PlanningEnsemble, PerCandidateModeGivesEachColumnToOneMember) {
  const int k = 3;
  const rl::Ensemble e = small_ensemble(k, 5);
  for (const Eigen::Index cols : {1, 2, 3, 7, 9, 10, 64}) {
    rp::EnsembleMotionModel em(e, rp::EnsembleMode::kPerCandidate);
    em.reserve(cols);
    em.begin_step(rl::Matrix());
    EXPECT_FALSE(em.has_spread());
    const rl::Matrix s = states(cols), a = rl::Matrix::Random(2, cols) * 5.0f;
    rl::Matrix d(24, cols);
    em.predict(s, a, d);
    if (cols == 1) {  // one column (the action in flight): the members' mean
      EXPECT_TRUE(d.isApprox(e.predict(s, a), 1e-5f));
      continue;
    }
    std::set<int> used;
    for (Eigen::Index j = 0; j < cols; ++j) {
      const int m = rp::EnsembleMotionModel::member_of_column(j, cols, k);
      ASSERT_GE(m, 0);
      ASSERT_LT(m, k);
      used.insert(m);
      EXPECT_TRUE(d.col(j).isApprox(e.member(m).predict(s.col(j), a.col(j)).col(0), 1e-5f))
          << cols << " columns, column " << j << ", member " << m;
    }
    EXPECT_EQ(used.size(), static_cast<std::size_t>(std::min<Eigen::Index>(cols, k)));
  }
  EXPECT_DOUBLE_EQ(rp::EnsembleMotionModel(e, rp::EnsembleMode::kPerCandidate).flops_per_column(),
                   rp::LearnedMotionModel(e.member(0)).flops_per_column());
}

TEST(PlanningEnsemble, TheEngineRecordsEachPointsSpread) {
  const rl::Ensemble e = small_ensemble(4, 9);
  rp::RolloutShape shape;
  shape.samples = 12;
  shape.horizon = 3;
  shape.in_flight = true;
  shape.chunk = 5;  // chunks of 5, the last overlapping
  rp::RolloutEngine engine(std::make_unique<rp::EnsembleMotionModel>(e, rp::EnsembleMode::kMean),
                           shape);
  rp::ActionSet actions(3, rl::Matrix::Random(2, 12) * 5.0f);
  const rs::State start = pose_state(0.1, 0.2, 0.3);
  engine.begin_step(start, {3.0, 4.0}, rl::Vector());
  engine.roll_out(actions, 12);
  const auto& p = engine.points();
  ASSERT_EQ(p.spread.rows(), 12);
  ASSERT_EQ(p.spread.cols(), 4);
  EXPECT_GT(p.spread.minCoeff(), 0.0f);
  // The in-flight point is the same for every candidate, and so is its spread.
  EXPECT_FLOAT_EQ(p.spread.col(0).maxCoeff(), p.spread.col(0).minCoeff());
  // A single model measures none: the spread stays zero.
  rp::RolloutEngine single(std::make_unique<rp::LearnedMotionModel>(e.member(0)), shape);
  single.begin_step(start, {3.0, 4.0}, rl::Vector());
  single.roll_out(actions, 12);
  EXPECT_EQ(single.points().spread.cwiseAbs().maxCoeff(), 0.0f);
}

TEST(PlanningEnsemble, TheUncertaintyCriticScoresTheSpreadAndSteersTheChoice) {
  const rl::Ensemble e = small_ensemble(5, 21);
  const rp::Task task = rp::make_task(rp::PathKind::kLeft);
  const auto in = input(task, pose_state(0.1, 0.05, 0.2));
  rp::MpcSettings ms;
  ms.samples = 400;
  ms.horizon = 4;
  ms.seed = 7;
  auto make = [&](double w) {
    rp::MpcSettings s = ms;
    s.critics.w_uncertainty = w;
    return rp::SamplingMpc(std::make_unique<rp::EnsembleMotionModel>(e, rp::EnsembleMode::kMean),
                           rp::make_sampler("rs", s), s);
  };
  auto plain = make(0.0);
  auto careful = make(200.0);
  const auto a = plain.act(in);
  const auto b = careful.act(in);
  const auto& ca = plain.candidate_costs();
  const auto& cb = careful.candidate_costs();
  // Off: not computed. On: the summed spread, weighted into the total.
  EXPECT_EQ(ca.uncertainty.abs().maxCoeff(), 0.0);
  EXPECT_GT(cb.uncertainty.minCoeff(), 0.0);
  for (Eigen::Index i = 0; i < cb.total.size(); i += 37)
    EXPECT_NEAR(cb.total[i], ca.total[i] + 200.0 * cb.uncertainty[i], 1e-6 * (1 + cb.total[i]));
  // Same candidates (same seed): the one chosen with the critic is no less certain than the one
  // chosen without it, and here strictly more certain.
  const Eigen::Index ia = plain.best_candidate(), ib = careful.best_candidate();
  EXPECT_LE(cb.uncertainty[ib], cb.uncertainty[ia]);
  EXPECT_NE(ia, ib);
  EXPECT_NEAR(b.cost_uncertainty, cb.uncertainty[ib], 1e-9);
  EXPECT_EQ(a.cost_uncertainty, 0.0);
  // The critic needs a model that measures its spread.
  rp::MpcSettings s = ms;
  s.critics.w_uncertainty = 1.0;
  EXPECT_THROW(rp::SamplingMpc(std::make_unique<rp::LearnedMotionModel>(e.member(0)),
                               rp::make_sampler("rs", s), s),
               std::invalid_argument);
  EXPECT_THROW(
      rp::SamplingMpc(std::make_unique<rp::EnsembleMotionModel>(e, rp::EnsembleMode::kPerCandidate),
                      rp::make_sampler("rs", s), s),
      std::invalid_argument);
  s.critics.w_uncertainty = -1.0;
  EXPECT_THROW(rp::validate(s.critics), std::invalid_argument);
}

TEST(PlanningEnsemble, TheRegistryBuildsEnsemblePlanners) {
  const rl::Ensemble three = small_ensemble(3, 31);
  const rl::Ensemble one = small_ensemble(1, 31);
  const rp::Task task = rp::make_task(rp::PathKind::kStraight);
  const auto in = input(task, pose_state(0.1, 0.1, 0.0));
  rp::ControllerSettings c;
  c.mpc = rp::tuned_mpc_settings("rs");
  // An ensemble of one plans exactly as its model.
  c.ensemble = &one;
  const auto from_one = rp::make_controller("rs", c)->act(in);
  rp::ControllerSettings m = c;
  m.ensemble = nullptr;
  m.model = &one.front();
  EXPECT_EQ(rp::make_controller("rs", m)->act(in).action, from_one.action);
  for (const char* planner : {"rs", "cem", "mppi"}) {
    for (auto mode : {rp::EnsembleMode::kMean, rp::EnsembleMode::kPerCandidate}) {
      rp::ControllerSettings cc;
      cc.mpc = rp::tuned_mpc_settings(planner);
      cc.ensemble = &three;
      cc.ensemble_mode = mode;
      const auto out = rp::make_controller(planner, cc)->act(in);
      EXPECT_TRUE(std::isfinite(out.cost)) << planner << " " << rp::ensemble_mode_name(mode);
      EXPECT_GE(out.action[0], cc.mpc.left.min);
      EXPECT_LE(out.action[0], cc.mpc.left.max);
    }
  }
  EXPECT_EQ(rp::ensemble_mode_from_name("per-candidate"), rp::EnsembleMode::kPerCandidate);
  EXPECT_EQ(rp::ensemble_mode_from_name("mean"), rp::EnsembleMode::kMean);
  EXPECT_THROW(rp::ensemble_mode_from_name("ts1"), std::invalid_argument);
}
