// Training: mean-squared error on normalised outputs, Adam, mini-batches, validation split by
// rollout. Backpropagation is hand-written (DynamicsModel::backward).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "roachlab/learning/model.hpp"

namespace roachlab::learning {

// Raw (unnormalised) training samples, one per column.
struct TrainingData {
  Matrix states;        // state_dim x N
  Matrix actions;       // action_dim x N
  Matrix deltas;        // state_dim x N: s(t+1) - s(t)
  Matrix conditioning;  // conditioning_dim x N for conditioned models, empty for plain
  std::vector<std::int64_t> rollout_ids;  // N: samples with equal id form one rollout
  // N: the step of each sample's start row in its rollout; samples i, j of one rollout with
  // steps[j] = steps[i] + 1 are consecutive transitions (state j = state i + delta i). Needed
  // only by the multi-step loss (TrainSettings::rollout_steps > 1); empty otherwise allowed.
  std::vector<std::int32_t> steps;

  Eigen::Index size() const { return states.cols(); }
};

struct EpochReport {
  int epoch = 0;            // 1-based
  double train_loss = 0.0;  // mean of this epoch's mini-batch losses, weighted by size
  double validation_loss = std::numeric_limits<double>::quiet_NaN();  // NaN without validation
  double elapsed_seconds = 0.0;                                       // since train() started
  int member = 0;  // the ensemble member being trained (train_ensemble); 0 for a single model
};

struct TrainSettings {
  float learning_rate = 1e-3f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float epsilon = 1e-8f;
  int batch_size = 1000;
  int epochs = 50;
  std::uint64_t seed = 1;  // split, shuffling and noise
  // Gaussian noise added to the normalised inputs of every mini-batch: std = noise_to_signal
  // times the (unit) std of the normalised inputs. The paper's code used 0.01; the paper does
  // not mention it, so it is off by default.
  bool input_noise = false;
  float noise_to_signal = 0.01f;
  double validation_fraction = 0.1;  // of the rollouts (rounded, at least 1 if > 0)
  // Explicit held-out rollouts (ids in the data); when non-empty they replace the seeded split by
  // validation_fraction (an ensemble's members share one split this way).
  std::vector<std::int64_t> validation_rollouts;
  int threads = 2;                   // threads splitting each batch's columns (1: bit-exact)
  bool fit_normalization = true;     // fit normalisers on the training split, else keep model's
  // Per-output loss weights (empty: all 1; else output_dim values, each finite and > 0). The
  // loss is the mean of w_j * e_j^2 over the normalised errors e_j. Implemented in the fitted
  // output normaliser (std_j / sqrt(w_j)), so the saved model predicts in raw units as before
  // and the losses reported are the weighted ones. Needs fit_normalization.
  std::vector<float> output_weights;
  // Multi-step loss over k = rollout_steps transitions (1: the one-step loss). Each chain of k
  // consecutive transitions of a rollout is rolled out open loop from its true first state with
  // the recorded actions, s^(j+1) = s^(j) + f(s^(j), a_j), and the loss is the mean over the k
  // steps and the outputs of ((s^(j+1) - s_(j+1)) / std)^2, std the output normaliser's (the
  // one-step loss's scale, output_weights included); the gradient flows back through the
  // predicted states (backpropagation through the rollout). For k = 1 it is the one-step loss.
  // An epoch visits the transitions once, as non-overlapping chains starting at a random offset
  // per rollout run, in batches of max(1, batch_size / k) chains (so an epoch costs about what a
  // one-step epoch costs). Needs TrainingData::steps; the validation loss is the same k-step
  // loss over the held-out chains.
  int rollout_steps = 1;
  // Early stopping on the validation loss (needs a validation split): stop after `patience`
  // epochs in a row without a lower validation loss (0: run every epoch), and with
  // keep_best_epoch restore the layers of the epoch with the lowest one.
  int patience = 0;
  bool keep_best_epoch = false;
  std::function<void(const EpochReport&)> on_epoch;
};

struct TrainResult {
  std::vector<EpochReport> history;
  std::vector<std::int64_t> validation_rollouts;  // ascending
  Eigen::Index train_samples = 0;
  Eigen::Index validation_samples = 0;
  double seconds = 0.0;
  int best_epoch = 0;          // epoch with the lowest validation loss (0: no validation)
  bool stopped_early = false;  // patience ran out before settings.epochs
  bool restored_best = false;  // the model holds best_epoch's layers (keep_best_epoch)
  // The training loss stopped being finite; train() then restored the best epoch
  // (keep_best_epoch) or threw std::runtime_error.
  bool diverged = false;
  // The validation loss of the layers the model holds: the last epoch's, or best_epoch's when
  // they were restored.
  double final_validation_loss() const {
    if (history.empty())
      return std::numeric_limits<double>::quiet_NaN();
    if (restored_best && best_epoch >= 1 && best_epoch <= static_cast<int>(history.size()))
      return history[static_cast<std::size_t>(best_epoch - 1)].validation_loss;
    return history.back().validation_loss;
  }
};

struct RolloutSplit {
  std::vector<Eigen::Index> train;       // sample indices, ascending
  std::vector<Eigen::Index> validation;  // sample indices, ascending
  std::vector<std::int64_t> validation_rollouts;
};

// Holds out round(fraction * rollouts) rollouts (at least 1 when fraction > 0 and there are
// at least 2 rollouts; never all of them), chosen by a seeded shuffle of the distinct ids.
RolloutSplit split_by_rollout(const std::vector<std::int64_t>& rollout_ids, double fraction,
                              std::uint64_t seed);

// The split with exactly these held-out rollout ids. Throws std::invalid_argument for an id that
// is not in rollout_ids or when nothing is left to train on.
RolloutSplit split_by_ids(const std::vector<std::int64_t>& rollout_ids,
                          std::vector<std::int64_t> held_out);

// train()'s split: split_by_ids(settings.validation_rollouts) when that is non-empty, else
// split_by_rollout(validation_fraction, seed).
RolloutSplit training_split(const std::vector<std::int64_t>& rollout_ids,
                            const TrainSettings& settings);

// The order (a permutation of 0..n-1) in which train() visits the training samples in
// `epoch` (1-based); a pure function of (seed, epoch, n), so other tools can reproduce it.
std::vector<Eigen::Index> epoch_order(std::uint64_t seed, int epoch, Eigen::Index n);

// Adam (as torch.optim.Adam without weight decay / amsgrad).
class Adam {
 public:
  Adam(const LayerList& shapes, float learning_rate, float beta1, float beta2, float epsilon);
  // threads > 1 splits large tensors element-wise over threads (same result).
  void step(LayerList& params, const LayerList& grads, int threads = 1);
  long steps() const { return t_; }

 private:
  float lr_, b1_, b2_, eps_;
  long t_ = 0;
  LayerList m_, v_;
};

// Normalised-space MSE loss (mean over all output elements) and its gradient for one batch.
double loss_and_gradient(const DynamicsModel& model, const ConstMatrixRef& x,
                         const ConstMatrixRef& conditioning, const ConstMatrixRef& y,
                         LayerList& grads, ForwardCache& cache, BackwardScratch& scratch,
                         Matrix& d_output, int threads = 1);

// Normalised-space MSE of the model on raw samples (all of `data`).
double normalized_mse(const DynamicsModel& model, const TrainingData& data, int threads = 1);

// The k-step loss of `model` (as TrainSettings::rollout_steps describes) over every chain of k
// consecutive transitions of `data` (overlapping starts), with the model's normalisers; NaN
// when there is none. k = 1 gives normalized_mse(). Needs data.steps.
double multistep_loss(const DynamicsModel& model, const TrainingData& data, int k, int threads = 1);

// The same loss and its gradient w.r.t. every parameter (grads resized to the layers' shapes), in
// one batch of every chain; what train() steps on (exposed for tests).
double multistep_loss_and_gradient(const DynamicsModel& model, const TrainingData& data, int k,
                                   LayerList& grads, int threads = 1);

// Trains `model` in place. Throws std::invalid_argument for inconsistent data or settings and
// std::runtime_error when the loss stops being finite with no best epoch to fall back on.
TrainResult train(DynamicsModel& model, const TrainingData& data, const TrainSettings& settings);

}  // namespace roachlab::learning
