// Feature folding for the MPC. Within one planning step the conditioning (image features e) is
// constant, so v is constant and the fused layer
//     W_f vec(u v^T) = sum_j v_j W_f[:, j*U .. (j+1)*U) u = W_fold u,
// a fused_hidden x U matrix applied to u. The folded network
//     [s';a] -> U ReLU = u -> W_fold u + b_f, ReLU -> output
// gives the same predictions as the conditioned model for that conditioning, at about the cost
// of a small plain MLP (23*200 + 200*200 + 200*24 multiply-adds per column).
#pragma once

#include "roachlab/learning/model.hpp"

namespace roachlab::learning {

class FoldedConditionedModel {
 public:
  FoldedConditionedModel() = default;

  const StateLayout& layout() const { return layout_; }
  // Layers: [0] state layer (-> u), [1] folded fused layer, [2] output layer.
  const LayerList& layers() const { return layers_; }
  const Vector& conditioning_code() const { return v_; }

  Matrix predict(const ConstMatrixRef& state, const ConstMatrixRef& action) const;
  // Allocation-free once ws has been reserved for at least N columns.
  void predict(const ConstMatrixRef& state, const ConstMatrixRef& action, MatrixRef delta,
               PredictWorkspace& ws) const;
  void reserve(PredictWorkspace& ws, Eigen::Index max_cols) const;

 private:
  friend FoldedConditionedModel fold(const ConditionedModel&, const ConstMatrixRef&);
  StateLayout layout_;
  Normalizer input_norm_;
  Normalizer output_norm_;
  LayerList layers_;
  Vector v_;
};

using FoldedImageModel = FoldedConditionedModel;

// conditioning: raw conditioning vector (conditioning_dim x 1).
FoldedConditionedModel fold(const ConditionedModel& model, const ConstMatrixRef& conditioning);

}  // namespace roachlab::learning
