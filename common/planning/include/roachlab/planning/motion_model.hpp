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
};

struct LearnedModelOptions {
  bool fold = true;  // fold conditioned models once per step (no effect on the plain model)
  int threads = 1;   // worker threads (std::thread) of the model's column chunks (1: single-threaded)
};

class LearnedMotionModel final : public MotionModel {
 public:
  // Keeps its own copy of the model (model.clone()).
  explicit LearnedMotionModel(const learning::DynamicsModel& model,
                              LearnedModelOptions options = {});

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
  LearnedModelOptions options_;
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

}  // namespace roachlab::planning
