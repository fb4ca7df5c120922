// Cross-terrain transfer of a learned dynamics model (calibration cell f, docs/simulator.md): the
// k-step position error of a plain model trained on terrain A and evaluated on terrain B, over
// that of the model trained on B, with the rollouts split by RECORDING SESSION (a session's
// rollouts are all trained on or all held out, so neighbouring rollouts of one session cannot
// leak into the evaluation). The same function runs on the real logs and on the twin's data sets.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "roachlab/data/dataset.hpp"

namespace roachlab::data {

struct TransferSettings {
  std::vector<int> hidden{500, 500};  // plain model hidden layers (the paper's size)
  int epochs = 20;                    // Adam lr 1e-3, batch 1000 (learning::TrainSettings)
  std::uint64_t seed = 1;             // session split, initialisation, shuffling
  int threads = 1;                    // training threads (1: bit-for-bit reproducible)
  double held_out_fraction = 0.2;     // of each terrain's sessions (learning::split_by_rollout)
  int k = 5;                          // horizon of the position error
};

struct TransferResult {
  std::vector<std::int32_t> labels;  // the terrains, in the order given
  std::vector<std::size_t> train_rollouts, test_rollouts, train_sessions, test_sessions;
  // error[a][b]: k-step position RMSE [m] of the model trained on labels[a], evaluated on the
  // held-out sessions of labels[b]; ratio[a][b] = error[a][b] / error[b][b].
  std::vector<std::vector<double>> error;
  std::vector<std::vector<double>> ratio;
};

// The rows of each label (ds.terrain of a rollout's first row) are split by session_of(rollout
// id); one plain model per label is trained on its training sessions. Throws
// std::invalid_argument if a label has fewer than 2 sessions or no k-step chain to evaluate.
TransferResult transfer_ratios(const Dataset& ds, const std::vector<std::int32_t>& labels,
                               const std::function<std::string(std::int32_t)>& session_of,
                               const TransferSettings& settings = {});

}  // namespace roachlab::data
