// Motion models for the MPC rollouts (Nav2 MPPI's "motion model" role): a batched map
// (state 24 x N, action 2 x N) -> raw state change 24 x N, s(t+1) = s(t) + delta.
//
// LearnedMotionModel wraps a roachlab_learning DynamicsModel (plain, image- or one-hot-
// conditioned). For a conditioned model the conditioning (image features e or a one-hot label)
// is constant within a planning step, so by default the model is folded once per step
// (learning::fold, the fused layer collapses to a 200 x 200 matrix) and the folded network is
// used for every rollout step; the fold is cached and redone only when the conditioning
// changes (the paper uses one image per rollout, so normally once per run).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "roachlab/learning/ensemble.hpp"
#include "roachlab/learning/folded.hpp"
#include "roachlab/learning/model.hpp"

namespace roachlab::planning {

using learning::ConstMatrixRef;
using learning::Matrix;
using learning::MatrixRef;
using learning::Vector;

class MotionModel {
 public:
  virtual ~MotionModel() = default;

  virtual int state_dim() const { return 24; }
  virtual int action_dim() const { return 2; }
  virtual int conditioning_dim() const { return 0; }

  // Preallocates for batches of up to max_cols columns (called once by the MPC constructor).
  virtual void reserve(Eigen::Index max_cols) = 0;
  // Called once per planning step before the rollouts with that step's conditioning
  // (conditioning_dim() x 1; empty when conditioning_dim() == 0).
  virtual void begin_step(const ConstMatrixRef& conditioning) = 0;
  // Raw state change for each column. Allocation-free in our code after reserve().
  virtual void predict(const ConstMatrixRef& state, const ConstMatrixRef& action,
                       MatrixRef delta) = 0;
  // Floating-point operations per predicted column (2 per multiply-add of the dense layers),
  // for reports; 0 if unknown.
  virtual double flops_per_column() const { return 0.0; }

  // Whether predict() also measures how much the model is unsure of each column (an ensemble's
  // members disagreeing); then the first columns-of-the-last-predict() entries of spread() hold
  // it [m] (EnsembleMotionModel says how). The rollout engine records it per point for the
  // uncertainty critic.
  virtual bool has_spread() const { return false; }
  virtual const Eigen::VectorXf& spread() const;
};

struct LearnedModelSettings {
  bool fold = true;  // fold conditioned models once per step (no effect on the plain model)
  int threads =
      1;  // worker threads (std::thread) of the model's column chunks (1: single-threaded)
};

class LearnedMotionModel final : public MotionModel {
 public:
  // Keeps its own copy of the model (model.clone()).
  explicit LearnedMotionModel(const learning::DynamicsModel& model,
                              LearnedModelSettings options = {});

  int state_dim() const override;
  int action_dim() const override;
  int conditioning_dim() const override;
  void reserve(Eigen::Index max_cols) override;
  // Throws std::invalid_argument when a conditioned model gets no / wrong-sized conditioning.
  void begin_step(const ConstMatrixRef& conditioning) override;
  void predict(const ConstMatrixRef& state, const ConstMatrixRef& action, MatrixRef delta) override;
  double flops_per_column() const override;

  const learning::DynamicsModel& model() const { return *model_; }
  bool folding() const { return conditioned_ != nullptr && options_.fold; }
  // Number of fold() calls so far (the cache makes it 1 per distinct conditioning).
  long folds() const { return folds_; }

 private:
  std::unique_ptr<learning::DynamicsModel> model_;
  const learning::ConditionedModel* conditioned_ = nullptr;  // model_ if conditioned
  LearnedModelSettings options_;
  // The learning workspaces are shaped for one column count; the MPC predicts full batches
  // (reserved size) and, with fix_first_action, single columns: one workspace for each.
  learning::PredictWorkspace ws_;
  learning::PredictWorkspace ws_other_;
  learning::FoldedConditionedModel folded_;
  Matrix conditioning_;  // this step's conditioning (conditioning_dim x 1)
  Matrix folded_for_;    // conditioning the folded model was built for
  bool have_fold_ = false;
  long folds_ = 0;
  Eigen::Index reserved_ = 0;
};

// How an ensemble (learning::Ensemble, K > 1 members) predicts for the planner:
//   kMean          every member predicts every column; delta = the members' mean, and spread =
//                  the members' disagreement on the position change, sqrt(mean over members of
//                  |d_xy(member) - d_xy(mean)|^2) [m] per step, for the uncertainty critic.
//                  K model calls per column.
//   kPerCandidate  each column is predicted by one member only: the columns of a call are cut
//                  into K equal blocks (the last one overlapping the one before it, so every
//                  member call has the same width), block m by member m. The rollout engine
//                  keeps a candidate in the same column for its whole horizon, so a candidate is
//                  propagated by one member throughout (PETS's "TS-inf"; PETS's TS-1 draws a new
//                  member every step). One model call per column, as a single model. A call of
//                  one column (the action in flight, MPPI's mean plan) takes the members' mean.
//                  No spread.
enum class EnsembleMode { kMean, kPerCandidate };

// "mean" or "per-candidate" -> the mode; throws std::invalid_argument naming both.
EnsembleMode ensemble_mode_from_name(const std::string& name);
const char* ensemble_mode_name(EnsembleMode mode);

class EnsembleMotionModel final : public MotionModel {
 public:
  // Copies the members. Throws std::invalid_argument for an ensemble of one member (use
  // LearnedMotionModel) or as LearnedMotionModel does.
  EnsembleMotionModel(const learning::Ensemble& ensemble, EnsembleMode mode,
                      LearnedModelSettings options = {});

  int state_dim() const override { return members_.front()->state_dim(); }
  int action_dim() const override { return members_.front()->action_dim(); }
  int conditioning_dim() const override { return members_.front()->conditioning_dim(); }
  void reserve(Eigen::Index max_cols) override;
  void begin_step(const ConstMatrixRef& conditioning) override;
  void predict(const ConstMatrixRef& state, const ConstMatrixRef& action, MatrixRef delta) override;
  double flops_per_column() const override;
  bool has_spread() const override { return mode_ == EnsembleMode::kMean; }
  const Eigen::VectorXf& spread() const override { return spread_; }

  int members() const { return static_cast<int>(members_.size()); }
  EnsembleMode mode() const { return mode_; }
  // The member that predicts column `column` of a call `cols` wide (kPerCandidate, cols > 1).
  static int member_of_column(Eigen::Index column, Eigen::Index cols, int members);

 private:
  void predict_mean(const ConstMatrixRef& state, const ConstMatrixRef& action, MatrixRef delta);

  std::vector<std::unique_ptr<LearnedMotionModel>> members_;
  EnsembleMode mode_;
  Matrix scratch_;           // state_dim x reserved: one member's prediction
  Eigen::MatrixXf dx_, dy_;  // members x reserved: each member's position change
  Eigen::VectorXf spread_;   // reserved
};

}  // namespace roachlab::planning
