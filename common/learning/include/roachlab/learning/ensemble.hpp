// Ensembles of dynamics models (PETS, Chua et al. 2018): K members of one kind, shape and frame,
// each trained with its own initialisation (the caller seeds each member), its own data order
// and, optionally, its own bootstrap resample of the training rollouts. The planner uses an
// ensemble as the members' mean, as one member per candidate, or with the members' spread as an
// uncertainty cost (planning::EnsembleMotionModel); evaluation uses the mean.
//
// Ensemble file format (integers little-endian):
//
//   offset  size  field
//   0       8     magic "RLENSMBL"
//   8       4     u32 format version 1
//   12      4     u32 member count K (1..kMaxMembers)
//   16            K times: u64 size S, then S bytes of a complete model file (model_io.hpp)
//   end     4     u32 CRC-32 (model_io.hpp's crc32) of every byte before it
//
// load_ensemble() reads either an ensemble file or a single model file (an ensemble of one), so
// every tool that takes a model takes an ensemble; save_ensemble() of one member writes a plain
// model file, readable by older builds.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "roachlab/learning/model.hpp"
#include "roachlab/learning/training.hpp"

namespace roachlab::learning {

inline constexpr char kEnsembleMagic[8] = {'R', 'L', 'E', 'N', 'S', 'M', 'B', 'L'};
inline constexpr std::uint32_t kEnsembleFormatVersion = 1;
inline constexpr int kMaxMembers = 64;

class Ensemble {
 public:
  // Throws std::invalid_argument for no members, more than kMaxMembers, a null member, or
  // members that differ in kind, state layout (dimensions, frame), conditioning size or
  // architecture.
  explicit Ensemble(std::vector<std::unique_ptr<DynamicsModel>> members);
  Ensemble(const Ensemble& other);
  Ensemble& operator=(const Ensemble& other);
  Ensemble(Ensemble&&) = default;
  Ensemble& operator=(Ensemble&&) = default;

  int size() const { return static_cast<int>(members_.size()); }
  const DynamicsModel& member(int i) const { return *members_.at(static_cast<std::size_t>(i)); }
  DynamicsModel& member(int i) { return *members_.at(static_cast<std::size_t>(i)); }
  // Member 0: kind, layout and conditioning size of every member.
  const DynamicsModel& front() const { return *members_.front(); }

  // The members' mean raw state change (state_dim x N); arguments as DynamicsModel::predict.
  Matrix predict(const ConstMatrixRef& state, const ConstMatrixRef& action,
                 const ConstMatrixRef& conditioning = Matrix()) const;

 private:
  std::vector<std::unique_ptr<DynamicsModel>> members_;
};

std::vector<std::uint8_t> ensemble_to_bytes(const Ensemble& ensemble);
// An ensemble file, or a model file (K = 1). Throws ModelFormatError (model_io.hpp); a member
// that fails to parse is reported with its index.
Ensemble ensemble_from_bytes(const std::uint8_t* data, std::size_t size);
// K = 1 writes a model file, K > 1 an ensemble file (atomically: a temporary then a rename).
void save_ensemble(const Ensemble& ensemble, const std::filesystem::path& path);
// Either kind of file; throws ModelFormatError naming the path.
Ensemble load_ensemble(const std::filesystem::path& path);
// Whether the bytes start like an ensemble file (the magic only).
bool is_ensemble_bytes(const std::uint8_t* data, std::size_t size);

// Rollout-level bootstrap: the training rollouts of `data` (those not in `held_out`) drawn
// `count` times with replacement (count 0: as many as there are), seeded; each draw is a copy
// with a fresh rollout id (above every id in `data`), so multi-step chains stay within a copy.
// The held-out rollouts are appended unchanged. Throws std::invalid_argument when no training
// rollout is left.
TrainingData bootstrap_rollouts(const TrainingData& data, const std::vector<std::int64_t>& held_out,
                                std::uint64_t seed, std::size_t count = 0);

struct EnsembleTrainResult {
  std::vector<TrainResult> members;
  std::vector<std::int64_t> validation_rollouts;  // shared by every member, ascending
  double seconds = 0.0;
};

// Trains every member in place on `data`. One validation split (settings.validation_fraction,
// settings.seed, or settings.validation_rollouts) is shared by all members, so early stopping
// compares them on the same rollouts; member m trains with seed settings.seed + m (data order,
// input noise) on, with `bootstrap`, its own bootstrap resample of the training rollouts. The
// members' initialisations are the caller's (seed each one differently). Throws as train().
EnsembleTrainResult train_ensemble(Ensemble& ensemble, const TrainingData& data,
                                   const TrainSettings& settings, bool bootstrap);

}  // namespace roachlab::learning
