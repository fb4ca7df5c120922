// k-step evaluation, baselines, routing, and the data set -> training data conversion.
#include "roachlab/data/evaluation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "roachlab/data/training_data.hpp"

using namespace roachlab;
using learning::Matrix;

namespace {

// Rollouts of a robot moving in a straight line at constant world velocity (vx, vy), heading
// turning at `yaw_rate`, rows every 0.1 s. Rollout r has velocity (0.1 + 0.05 r, -0.02 r).
data::Dataset straight_lines(int rollouts, int steps, double yaw_rate) {
  data::Dataset ds;
  for (int r = 0; r < rollouts; ++r) {
    const double vx = 0.1 + 0.05 * r, vy = -0.02 * r;
    for (int k = 0; k < steps; ++k) {
      state::State s{};
      s[state::kX] = 0.3 * r + vx * 0.1 * k;
      s[state::kY] = vy * 0.1 * k;
      s[state::kVx] = vx;
      s[state::kVy] = vy;
      const double yaw = state::wrap_angle(3.0 + yaw_rate * 0.1 * k);
      s[state::kCosYaw] = std::cos(yaw);
      s[state::kSinYaw] = std::sin(yaw);
      s[state::kCosRoll] = s[state::kCosPitch] = 1.0;
      s[state::kCosCrankL] = s[state::kCosCrankR] = 1.0;
      s[state::kVbat] = 3.9;
      ds.add_row(0.1 * k, r, k, r % 4, s, {1.0 + r, 2.0});
    }
  }
  return ds;
}

}  // namespace

TEST(DataEvaluation, ConstantVelocityIsExactOnStraightLinesAndNoChangeIsNot) {
  const data::Dataset ds = straight_lines(3, 20, 0.0);
  const Matrix none(0, static_cast<Eigen::Index>(ds.size()));
  const data::Evaluation cv =
      data::evaluate("cv", data::constant_velocity_predictor(0.1), ds, none);
  const data::Evaluation nc = data::evaluate("nc", data::no_change_predictor(), ds, none);
  for (int k : {1, 5, 10}) {
    SCOPED_TRACE(k);
    EXPECT_EQ(cv.at(k).starts, 3u * static_cast<std::size_t>(20 - k));
    EXPECT_NEAR(cv.at(k)[data::Metric::kPosition], 0.0, 1e-5);
    EXPECT_NEAR(cv.at(k)[data::Metric::kHeading], 0.0, 1e-6);
    // No change misses the travelled distance |v| k dt: RMS over the three rollouts' speeds.
    double ms = 0;
    for (int r = 0; r < 3; ++r)
      ms += (std::pow(0.1 + 0.05 * r, 2) + std::pow(0.02 * r, 2)) * std::pow(0.1 * k, 2);
    EXPECT_NEAR(nc.at(k)[data::Metric::kPosition], std::sqrt(ms / 3), 1e-5);
    EXPECT_NEAR(nc.at(k)[data::Metric::kVelocity], 0.0, 1e-7);
  }
  EXPECT_THROW(cv.at(3), std::out_of_range);
}

TEST(DataEvaluation, PositionIsReportedInTheHorizontalPlaneAndIn3D) {
  // x grows 1 cm and z 2 cm per step: no change misses sqrt(1 + 4) cm in 3-D, 1 cm in xy.
  data::Dataset ds;
  for (int k = 0; k < 6; ++k) {
    state::State s{};
    s[state::kX] = 0.01 * k;
    s[state::kZ] = 0.02 * k;
    s[state::kCosYaw] = s[state::kCosRoll] = s[state::kCosPitch] = 1.0;
    s[state::kCosCrankL] = s[state::kCosCrankR] = 1.0;
    ds.add_row(0.1 * k, 0, k, 0, s, {1.0, 1.0});
  }
  const data::Evaluation nc = data::evaluate("nc", data::no_change_predictor(), ds,
                                             Matrix(0, static_cast<Eigen::Index>(ds.size())));
  EXPECT_NEAR(nc.at(1)[data::Metric::kPositionXY], 0.01, 1e-6);
  EXPECT_NEAR(nc.at(1)[data::Metric::kPosition], std::sqrt(0.0005), 1e-6);
  EXPECT_NEAR(nc.at(5)[data::Metric::kPositionXY], 0.05, 1e-6);
  EXPECT_STREQ(data::metric_name(data::Metric::kPositionXY), "position_xy");
  EXPECT_STREQ(data::metric_name(data::Metric::kPosition), "position_3d");
}

TEST(DataEvaluation, HeadingErrorIsWrapped) {
  // Heading turns at 2 rad/s through +-pi (starts at 3 rad): no change misses k * 0.2 rad.
  const data::Dataset ds = straight_lines(2, 15, 2.0);
  const data::Evaluation nc = data::evaluate("nc", data::no_change_predictor(), ds,
                                             Matrix(0, static_cast<Eigen::Index>(ds.size())));
  EXPECT_NEAR(nc.at(1)[data::Metric::kHeading], 0.2, 1e-5);
  EXPECT_NEAR(nc.at(5)[data::Metric::kHeading], 1.0, 1e-5);
  EXPECT_NEAR(nc.at(10)[data::Metric::kHeading], 2.0, 1e-5);
}

TEST(DataEvaluation, ExactModelHasZeroErrorAndChainsRespectGapsAndRollouts) {
  data::Dataset ds = straight_lines(4, 12, 0.5);
  // Drop step 6 of rollout 0: chains cannot cross the gap.
  data::Dataset gapped;
  for (std::size_t i = 0; i < ds.size(); ++i)
    if (!(ds.rollout[i] == 0 && ds.step[i] == 6))
      gapped.add_row(ds.t[i], ds.rollout[i], ds.step[i], ds.terrain[i], ds.states[i],
                     ds.actions[i]);
  // The exact one-step model of these data: position += v dt, yaw += 0.05.
  const data::StepPredictor exact = [](const Matrix& s, const Matrix&, const Matrix&) {
    Matrix d = Matrix::Zero(s.rows(), s.cols());
    for (Eigen::Index j = 0; j < s.cols(); ++j) {
      d(state::kX, j) = s(state::kVx, j) * 0.1f;
      d(state::kY, j) = s(state::kVy, j) * 0.1f;
      const double yaw = std::atan2(s(state::kSinYaw, j), s(state::kCosYaw, j)) + 0.05;
      d(state::kCosYaw, j) = static_cast<float>(std::cos(yaw)) - s(state::kCosYaw, j);
      d(state::kSinYaw, j) = static_cast<float>(std::sin(yaw)) - s(state::kSinYaw, j);
    }
    return d;
  };
  const Matrix none(0, static_cast<Eigen::Index>(gapped.size()));
  const data::Evaluation e = data::evaluate("exact", exact, gapped, none, {0, 2});
  for (const auto& h : e.horizons) {
    for (double v : h.rmse)
      EXPECT_NEAR(v, 0.0, 1e-4);
    EXPECT_NEAR(h.change_nmse, 0.0, 1e-6);
  }
  // Rollout 0: steps 0-5 and 7-11 (5 + 4 one-step chains), rollout 2: 12 rows, 11 chains.
  // k = 5: 1 + 0 + 7; k = 10: 0 + 0 + 2.
  EXPECT_EQ(e.at(1).starts, 5u + 4u + 11u);
  EXPECT_EQ(e.at(5).starts, 1u + 0u + 7u);
  EXPECT_EQ(e.at(10).starts, 0u + 0u + 2u);
  const data::Evaluation nc = data::evaluate("nc", data::no_change_predictor(), gapped, none);
  EXPECT_GT(nc.at(1).change_nmse, 0.9);  // ~1 when predicting no change
}

TEST(DataEvaluation, ModelPredictorAndRoutingUseTheRightModel) {
  const data::Dataset ds = straight_lines(4, 6, 0.0);
  const Matrix hot = data::conditioning_matrix(ds, data::Conditioning::kOneHot);
  ASSERT_EQ(hot.rows(), 4);
  // Predictor for label l adds l + 1 to vbat.
  std::vector<data::StepPredictor> per;
  for (int l = 0; l < 4; ++l)
    per.push_back([l](const Matrix& s, const Matrix&, const Matrix& c) {
      EXPECT_EQ(c.rows(), 0);
      Matrix d = Matrix::Zero(s.rows(), s.cols());
      d.row(state::kVbat).setConstant(static_cast<float>(l + 1));
      return d;
    });
  const data::StepPredictor routed = data::terrain_routed_predictor(per);
  Matrix s = Matrix::Zero(24, 3), a = Matrix::Zero(2, 3), c = Matrix::Zero(4, 3);
  c(2, 0) = 1;
  c(0, 1) = 1;
  c(3, 2) = 1;
  const Matrix d = routed(s, a, c);
  EXPECT_FLOAT_EQ(d(state::kVbat, 0), 3.0f);
  EXPECT_FLOAT_EQ(d(state::kVbat, 1), 1.0f);
  EXPECT_FLOAT_EQ(d(state::kVbat, 2), 4.0f);
  c(3, 2) = 0;
  EXPECT_THROW(routed(s, a, c), std::invalid_argument);

  // model_predictor == model.predict for a (randomly initialised) plain model.
  learning::PlainModelSettings ps;
  ps.hidden = {16};
  learning::PlainModel model(ps);
  Matrix st = Matrix::Random(24, 5), ac = Matrix::Random(2, 5);
  const Matrix want = model.predict(st, ac);
  const Matrix got = data::model_predictor(model, 2)(st, ac, Matrix(0, 5));
  EXPECT_TRUE(got.isApprox(want, 1e-6f));
  EXPECT_FALSE(data::evaluation_table(
                   {data::evaluate("m", data::model_predictor(model), ds, Matrix(0, 24))}, 5)
                   .empty());
}

TEST(DataTrainingData, TransitionsDeltasAndConditioning) {
  data::Dataset ds = straight_lines(2, 4, 0.0);
  ds.step[3] = 7;  // rollout 0: steps 0,1,2,7 -> transitions from rows 0, 1 only
  data::set_rollout_features(ds, 3, "fx", [](std::int32_t rollout, std::int32_t terrain) {
    return std::vector<float>{static_cast<float>(rollout), static_cast<float>(terrain), 1.0f};
  });
  EXPECT_EQ(ds.info.feature_extractor, "fx");
  const learning::TrainingData f = data::to_training_data(ds, data::Conditioning::kFeatures);
  ASSERT_EQ(f.size(), 2 + 3);
  EXPECT_EQ(f.rollout_ids, (std::vector<std::int64_t>{0, 0, 1, 1, 1}));
  EXPECT_FLOAT_EQ(f.deltas(state::kX, 0), static_cast<float>(ds.states[1][0] - ds.states[0][0]));
  EXPECT_FLOAT_EQ(f.actions(0, 4), 2.0f);
  EXPECT_FLOAT_EQ(f.conditioning(0, 4), 1.0f);
  EXPECT_FLOAT_EQ(f.conditioning(1, 4), 1.0f);  // rollout 1 has terrain 1
  const learning::TrainingData h = data::to_training_data(ds, data::Conditioning::kOneHot);
  EXPECT_EQ(h.conditioning.rows(), 4);
  EXPECT_FLOAT_EQ(h.conditioning(1, 2), 1.0f);
  EXPECT_FLOAT_EQ(h.conditioning.col(2).sum(), 1.0f);
  const learning::TrainingData p = data::to_training_data(ds, data::Conditioning::kNone);
  EXPECT_EQ(p.conditioning.size(), 0);
  data::Dataset plain = straight_lines(1, 3, 0.0);
  EXPECT_THROW(data::to_training_data(plain, data::Conditioning::kFeatures), std::invalid_argument);
}
