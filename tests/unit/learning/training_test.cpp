// Training: learning a known function, reproducibility, rollout split, callback, noise, Adam.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <set>

#include "synthetic_dynamics.hpp"
#include "test_helpers.hpp"

namespace roachlab::learning {
namespace {

TrainingData small_data(int rollouts = 60, int terrains = 1) {
  test::SyntheticSettings o;
  o.rollouts = rollouts;
  o.terrains = terrains;
  return test::make_synthetic_data(o);
}

PlainModelSettings small_plain() {
  PlainModelSettings s;
  s.hidden = {64, 64};
  s.seed = 4;
  return s;
}

TrainSettings quick(int epochs = 40) {
  TrainSettings t;
  t.epochs = epochs;
  t.batch_size = 100;
  t.threads = 1;
  t.seed = 9;
  return t;
}

TEST(LearningTraining, EpochOrderIsASeededPermutation) {
  const auto a = epoch_order(1, 1, 1000);
  std::vector<Eigen::Index> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  for (Eigen::Index i = 0; i < 1000; ++i)
    ASSERT_EQ(sorted[static_cast<std::size_t>(i)], i);
  EXPECT_EQ(a, epoch_order(1, 1, 1000));
  EXPECT_NE(a, epoch_order(1, 2, 1000));
  EXPECT_NE(a, epoch_order(2, 1, 1000));
}

TEST(LearningTraining, SplitIsByRollout) {
  std::vector<std::int64_t> ids;
  for (int r = 0; r < 40; ++r) {
    for (int k = 0; k < 5; ++k)
      ids.push_back(100 + r);
  }
  const RolloutSplit s = split_by_rollout(ids, 0.1, 3);
  EXPECT_EQ(s.validation_rollouts.size(), 4u);
  EXPECT_EQ(s.validation.size(), 20u);
  EXPECT_EQ(s.train.size(), 180u);
  std::set<std::int64_t> val_ids, train_ids;
  for (auto i : s.validation)
    val_ids.insert(ids[static_cast<std::size_t>(i)]);
  for (auto i : s.train)
    train_ids.insert(ids[static_cast<std::size_t>(i)]);
  EXPECT_EQ(val_ids.size(), 4u);
  for (auto id : val_ids)
    EXPECT_EQ(train_ids.count(id), 0u) << "rollout " << id << " in both";
  EXPECT_NE(split_by_rollout(ids, 0.1, 4).validation_rollouts, s.validation_rollouts);
  EXPECT_EQ(split_by_rollout(ids, 0.0, 3).validation.size(), 0u);
  EXPECT_EQ(split_by_rollout(std::vector<std::int64_t>(10, 1), 0.5, 3).train.size(), 10u);
  EXPECT_THROW(split_by_rollout(ids, 1.0, 3), std::invalid_argument);
}

TEST(LearningTraining, AdamFirstStepIsLearningRateTimesSign) {
  LayerList p(1);
  p[0].weight = Matrix::Constant(2, 2, 1.0f);
  p[0].weight(1, 1) = -3.0f;
  p[0].bias = Vector::Zero(2);
  LayerList g = zeros_like(p);
  g[0].weight << 0.5f, -2.0f, 1e-3f, 4.0f;
  g[0].bias << 0.0f, 1.0f;
  Adam adam(p, 0.01f, 0.9f, 0.999f, 1e-8f);
  adam.step(p, g);
  // after bias correction m_hat = g, v_hat = g^2: step = lr * g / (|g| + eps)
  EXPECT_NEAR(p[0].weight(0, 0), 1.0f - 0.01f, 1e-6);
  EXPECT_NEAR(p[0].weight(0, 1), 1.0f + 0.01f, 1e-6);
  EXPECT_NEAR(p[0].weight(1, 0), 1.0f - 0.01f, 1e-5);
  EXPECT_NEAR(p[0].weight(1, 1), -3.0f - 0.01f, 1e-6);
  EXPECT_FLOAT_EQ(p[0].bias(0), 0.0f);
  EXPECT_NEAR(p[0].bias(1), -0.01f, 1e-6);
  EXPECT_EQ(adam.steps(), 1);
}

TEST(LearningTraining, LearnsSyntheticDynamics) {
  const TrainingData data = small_data();
  PlainModel m(small_plain());
  std::vector<EpochReport> seen;
  TrainSettings t = quick();
  t.on_epoch = [&seen](const EpochReport& r) { seen.push_back(r); };
  const TrainResult r = train(m, data, t);
  ASSERT_EQ(r.history.size(), 40u);
  ASSERT_EQ(seen.size(), 40u);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].epoch, static_cast<int>(i) + 1);
    EXPECT_EQ(seen[i].validation_loss, r.history[i].validation_loss);
    if (i > 0) {
      EXPECT_GE(seen[i].elapsed_seconds, seen[i - 1].elapsed_seconds);
    }
  }
  EXPECT_EQ(r.validation_rollouts.size(), 6u);
  EXPECT_EQ(r.validation_samples, 300);
  EXPECT_EQ(r.train_samples, 2700);
  // Predicting the mean gives a normalised MSE of about 1.
  const double first = r.history.front().validation_loss;
  const double last = r.final_validation_loss();
  EXPECT_LT(last, 0.05) << "first epoch " << first;
  EXPECT_LT(last, first / 15.0) << "first epoch " << first;
  EXPECT_LT(r.history.back().train_loss, 0.05);
  // The stored normalisers are the training split's statistics: the raw-unit prediction of a
  // training sample is close to its true delta.
  const Matrix pred = m.predict(data.states.leftCols(50), data.actions.leftCols(50));
  const Matrix err = pred - data.deltas.leftCols(50);
  const Matrix scaled = err.array().colwise() / m.output_normalizer().stddev().array();
  EXPECT_LT(scaled.squaredNorm() / static_cast<double>(scaled.size()), 0.05);
}

TEST(LearningTraining, SeededSingleThreadTrainingIsBitForBitReproducible) {
  const TrainingData data = small_data(20);
  TrainSettings t = quick(3);
  t.input_noise = true;
  PlainModel a(small_plain()), b(small_plain());
  const TrainResult ra = train(a, data, t);
  const TrainResult rb = train(b, data, t);
  for (std::size_t i = 0; i < a.layers().size(); ++i) {
    EXPECT_EQ(a.layers()[i].weight, b.layers()[i].weight) << "layer " << i;
    EXPECT_EQ(a.layers()[i].bias, b.layers()[i].bias) << "layer " << i;
  }
  for (std::size_t e = 0; e < ra.history.size(); ++e) {
    EXPECT_EQ(ra.history[e].train_loss, rb.history[e].train_loss);
    EXPECT_EQ(ra.history[e].validation_loss, rb.history[e].validation_loss);
  }
  EXPECT_EQ(a.to_bytes(), b.to_bytes());
  // another seed: another split/order/noise, other weights
  PlainModel c(small_plain());
  t.seed = 10;
  train(c, data, t);
  EXPECT_NE(a.layers()[0].weight, c.layers()[0].weight);
}

TEST(LearningTraining, InputNoiseChangesTheRunButStillLearns) {
  const TrainingData data = small_data(30);
  PlainModel clean(small_plain()), noisy(small_plain());
  TrainSettings t = quick(25);
  const TrainResult r_clean = train(clean, data, t);
  t.input_noise = true;
  const TrainResult r_noisy = train(noisy, data, t);
  EXPECT_NE(clean.layers()[0].weight, noisy.layers()[0].weight);
  EXPECT_NE(r_clean.history[0].train_loss, r_noisy.history[0].train_loss);
  EXPECT_LT(r_noisy.final_validation_loss(), r_noisy.history[0].validation_loss / 5.0);
  EXPECT_LT(r_clean.final_validation_loss(), r_clean.history[0].validation_loss / 5.0);
}

TEST(LearningTraining, TwoThreadsLearnToo) {
  const TrainingData data = small_data(30);
  PlainModel m(small_plain());
  TrainSettings t = quick(25);
  t.threads = 2;
  t.batch_size = 200;  // >= 128 columns, so both threads get a chunk of every batch
  const TrainResult r = train(m, data, t);
  EXPECT_LT(r.final_validation_loss(), r.history.front().validation_loss / 5.0);
}

// Four terrains with different traction: the one-hot model can tell them apart, the plain
// model of similar size cannot, so conditioning must pay off on validation rollouts.
TEST(LearningTraining, OneHotModelUsesTheTerrainLabel) {
  const TrainingData data = small_data(80, 4);
  OneHotModelSettings os;
  os.state_hidden = 48;
  os.fused_hidden = 48;
  os.seed = 2;
  OneHotConditionedModel oh(os);
  PlainModel plain(small_plain());
  TrainSettings t = quick(40);
  const TrainResult r_oh = train(oh, data, t);
  const TrainResult r_plain = train(plain, data, t);
  // Error on the validation rollouts of the traction-dependent outputs (vx, vy, wz).
  const RolloutSplit split = split_by_rollout(data.rollout_ids, t.validation_fraction, t.seed);
  ASSERT_EQ(split.validation_rollouts, r_oh.validation_rollouts);
  Matrix s(24, 0), a(2, 0), c(4, 0), dlt(24, 0);
  for (auto i : split.validation) {
    s.conservativeResize(Eigen::NoChange, s.cols() + 1);
    a.conservativeResize(Eigen::NoChange, a.cols() + 1);
    c.conservativeResize(Eigen::NoChange, c.cols() + 1);
    dlt.conservativeResize(Eigen::NoChange, dlt.cols() + 1);
    s.rightCols(1) = data.states.col(i);
    a.rightCols(1) = data.actions.col(i);
    c.rightCols(1) = data.conditioning.col(i);
    dlt.rightCols(1) = data.deltas.col(i);
  }
  auto traction_error = [&](const DynamicsModel& m, const Matrix& cond) {
    const Matrix e = m.predict(s, a, cond) - dlt;
    double sum = 0.0;
    for (int row : {3, 4, 14}) {
      sum += e.row(row).squaredNorm() /
             std::pow(static_cast<double>(m.output_normalizer().stddev()[row]), 2);
    }
    return sum / (3.0 * static_cast<double>(e.cols()));
  };
  const double e_oh = traction_error(oh, c);
  const double e_plain = traction_error(plain, Matrix());
  std::cout << "val loss one-hot " << r_oh.final_validation_loss() << " plain "
            << r_plain.final_validation_loss() << "; traction rows one-hot " << e_oh << " plain "
            << e_plain << "\n";
  EXPECT_LT(e_oh, 0.7 * e_plain);
  EXPECT_LT(r_oh.final_validation_loss(), r_plain.final_validation_loss());
}

// Per-output loss weights live in the output normaliser (std / sqrt(w)): the raw-unit predictions
// keep their scale, and the fit spends its capacity on the heavily weighted outputs.
TEST(LearningTraining, OutputWeightsScaleTheNormaliserAndSteerTheFit) {
  const TrainingData data = small_data();
  PlainModelSettings ms = small_plain();
  ms.hidden = {16};  // small enough that the outputs compete for capacity
  PlainModel plain(ms), weighted(ms);
  TrainSettings t = quick(15);
  train(plain, data, t);
  const int n = plain.output_dim();
  t.output_weights.assign(static_cast<std::size_t>(n), 0.05F);
  const int favoured = 3;
  t.output_weights[favoured] = 20.0F;
  train(weighted, data, t);
  const Vector& sd = plain.output_normalizer().stddev();
  const Vector& sdw = weighted.output_normalizer().stddev();
  EXPECT_EQ(plain.output_normalizer().mean(), weighted.output_normalizer().mean());
  for (int j = 0; j < n; ++j)
    EXPECT_NEAR(sdw(j), sd(j) / std::sqrt(t.output_weights[static_cast<std::size_t>(j)]),
                1e-5 * sd(j));
  // Error of each output in units of its own spread, on the same samples.
  auto rel_error = [&](const PlainModel& m, int j) {
    const Matrix pred = m.predict(data.states.leftCols(1000), data.actions.leftCols(1000));
    const Eigen::ArrayXf e = (pred.row(j) - data.deltas.row(j).leftCols(1000)).array() / sd(j);
    return std::sqrt(e.square().mean());
  };
  double others_plain = 0.0, others_weighted = 0.0;
  for (int j = 0; j < n; ++j) {
    if (j == favoured)
      continue;
    others_plain += rel_error(plain, j);
    others_weighted += rel_error(weighted, j);
  }
  EXPECT_LT(rel_error(weighted, favoured), rel_error(plain, favoured));
  EXPECT_GT(others_weighted, others_plain);

  TrainSettings bad = quick(1);
  bad.output_weights = {1.0F, 2.0F};
  EXPECT_THROW(train(weighted, data, bad), std::invalid_argument);
  bad.output_weights.assign(static_cast<std::size_t>(n), 1.0F);
  bad.output_weights[0] = 0.0F;
  EXPECT_THROW(train(weighted, data, bad), std::invalid_argument);
  bad.output_weights[0] = 1.0F;
  bad.fit_normalization = false;
  EXPECT_THROW(train(weighted, data, bad), std::invalid_argument);
}

TEST(LearningTraining, RejectsInconsistentData) {
  TrainingData data = small_data(4);
  PlainModel m(small_plain());
  data.rollout_ids.pop_back();
  EXPECT_THROW(train(m, data, quick(1)), std::invalid_argument);
  TrainingData d2 = small_data(4);
  OneHotConditionedModel oh;
  d2.conditioning = Matrix();
  EXPECT_THROW(train(oh, d2, quick(1)), std::invalid_argument);
  TrainSettings bad = quick(1);
  bad.batch_size = 0;
  EXPECT_THROW(train(m, small_data(4), bad), std::invalid_argument);
}

// Subset of the samples whose rollout is in `ids`.
TrainingData rollouts_of(const TrainingData& d, const std::vector<std::int64_t>& ids) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < d.size(); ++i)
    if (std::find(ids.begin(), ids.end(), d.rollout_ids[static_cast<std::size_t>(i)]) != ids.end())
      keep.push_back(i);
  TrainingData out;
  const auto n = static_cast<Eigen::Index>(keep.size());
  out.states.resize(d.states.rows(), n);
  out.actions.resize(d.actions.rows(), n);
  out.deltas.resize(d.deltas.rows(), n);
  for (Eigen::Index c = 0; c < n; ++c) {
    const Eigen::Index i = keep[static_cast<std::size_t>(c)];
    out.states.col(c) = d.states.col(i);
    out.actions.col(c) = d.actions.col(i);
    out.deltas.col(c) = d.deltas.col(i);
    out.rollout_ids.push_back(d.rollout_ids[static_cast<std::size_t>(i)]);
    out.steps.push_back(d.steps[static_cast<std::size_t>(i)]);
  }
  return out;
}

// With noisy measurements of the state (as mocap finite differences are) the one-step fit
// regresses on noisy inputs and its errors compound; training on the k-step loss gives the lower
// k-step error on held-out rollouts, for the same epochs and data (measured: 0.299 against 0.343).
TEST(LearningTraining, MultiStepLossLowersTheKStepErrorOnHeldOutRollouts) {
  test::SyntheticSettings o;
  o.rollouts = 80;
  o.observation_noise = 0.02;
  const TrainingData data = test::make_synthetic_data(o);
  o.seed = 99;
  o.rollouts = 20;
  const TrainingData test_data = test::make_synthetic_data(o);
  double k_step_loss[2] = {0, 0};
  for (int variant = 0; variant < 2; ++variant) {
    PlainModel m(small_plain());
    TrainSettings t = quick(100);
    t.rollout_steps = variant == 0 ? 1 : 5;
    const TrainResult r = train(m, data, t);
    EXPECT_LT(r.history.back().train_loss, r.history.front().train_loss);
    k_step_loss[variant] = multistep_loss(m, test_data, 5);
  }
  std::cout << "5-step loss, held out: one-step training " << k_step_loss[0] << ", 5-step training "
            << k_step_loss[1] << "\n";
  EXPECT_LT(k_step_loss[1], 0.95 * k_step_loss[0]);
}

TEST(LearningTraining, MultiStepTrainingIsSeededAndReproducible) {
  const TrainingData data = small_data(20);
  TrainSettings t = quick(3);
  t.rollout_steps = 4;
  PlainModel a(small_plain()), b(small_plain());
  const TrainResult ra = train(a, data, t);
  const TrainResult rb = train(b, data, t);
  EXPECT_EQ(ra.history.back().train_loss, rb.history.back().train_loss);
  EXPECT_EQ(a.layers()[0].weight, b.layers()[0].weight);
  // the validation loss is the 4-step loss of the held-out rollouts
  EXPECT_NEAR(ra.final_validation_loss(),
              multistep_loss(a, rollouts_of(data, ra.validation_rollouts), 4),
              1e-5 * ra.final_validation_loss());
}

TEST(LearningTraining, EarlyStoppingStopsAndKeepsTheBestEpoch) {
  // 8 rollouts and a wide model over-fit within a few hundred steps: the validation loss turns.
  const TrainingData data = small_data(8);
  PlainModelSettings ps = small_plain();
  ps.hidden = {256, 256};
  PlainModel m(ps);
  TrainSettings t = quick(400);
  t.batch_size = 32;
  t.validation_fraction = 0.25;
  t.patience = 5;
  t.keep_best_epoch = true;
  const TrainResult r = train(m, data, t);
  EXPECT_TRUE(r.stopped_early);
  ASSERT_LT(r.history.size(), 400u);
  ASSERT_GE(r.best_epoch, 1);
  EXPECT_EQ(static_cast<int>(r.history.size()), r.best_epoch + t.patience);
  double best = r.history[0].validation_loss;
  for (const EpochReport& e : r.history)
    best = std::min(best, e.validation_loss);
  EXPECT_EQ(r.history[static_cast<std::size_t>(r.best_epoch - 1)].validation_loss, best);
  EXPECT_TRUE(r.restored_best);
  EXPECT_EQ(r.final_validation_loss(), best);
  // the model holds the best epoch's layers: its validation loss is the best one, not the last
  const double now = normalized_mse(m, rollouts_of(data, r.validation_rollouts), 1);
  EXPECT_NEAR(now, best, 1e-5 * best);
  EXPECT_GT(r.history.back().validation_loss, best);
}

TEST(LearningTraining, DivergedTrainingNeverReturnsNonFiniteLayers) {
  // A run that goes non-finite (here forced: a NaN written into a weight after epoch 3, as a
  // runaway multi-step rollout leaves them) is never returned as it is.
  const TrainingData data = small_data(20);
  TrainSettings t = quick(10);
  t.rollout_steps = 5;
  auto poison_after_epoch_3 = [](PlainModel& m) {
    return [&m](const EpochReport& e) {
      if (e.epoch == 3)
        m.layers()[0].weight(0, 0) = std::numeric_limits<float>::quiet_NaN();
    };
  };
  PlainModel a(small_plain());
  t.on_epoch = poison_after_epoch_3(a);
  EXPECT_THROW(train(a, data, t), std::runtime_error);  // no best epoch to fall back on
  // with a validation split and keep_best_epoch: the best finite epoch comes back
  t.validation_fraction = 0.2;
  t.keep_best_epoch = true;
  PlainModel b(small_plain());
  t.on_epoch = poison_after_epoch_3(b);
  const TrainResult r = train(b, data, t);
  EXPECT_TRUE(r.diverged);
  EXPECT_TRUE(r.restored_best);
  EXPECT_EQ(r.history.size(), 4u);
  EXPECT_LE(r.best_epoch, 3);
  for (const DenseLayer& l : b.layers())
    EXPECT_TRUE(l.weight.allFinite() && l.bias.allFinite());
  EXPECT_TRUE(std::isfinite(r.final_validation_loss()));
}

TEST(LearningTraining, RejectsBadMultiStepAndEarlyStoppingSettings) {
  PlainModel m(small_plain());
  TrainSettings t = quick(1);
  t.rollout_steps = 0;
  EXPECT_THROW(train(m, small_data(4), t), std::invalid_argument);
  t.rollout_steps = 3;
  TrainingData no_steps = small_data(4);
  no_steps.steps.clear();
  EXPECT_THROW(train(m, no_steps, t), std::invalid_argument);
  t.rollout_steps = 60;  // longer than any rollout
  EXPECT_THROW(train(m, small_data(4), t), std::invalid_argument);
  TrainSettings e = quick(1);
  e.validation_fraction = 0.0;
  e.patience = 3;
  EXPECT_THROW(train(m, small_data(4), e), std::invalid_argument);
  e.patience = 0;
  e.keep_best_epoch = true;
  EXPECT_THROW(train(m, small_data(4), e), std::invalid_argument);
  e.keep_best_epoch = false;
  e.patience = -1;
  e.validation_fraction = 0.1;
  EXPECT_THROW(train(m, small_data(4), e), std::invalid_argument);
}

}  // namespace
}  // namespace roachlab::learning
