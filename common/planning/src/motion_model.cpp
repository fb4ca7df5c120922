#include "roachlab/planning/motion_model.hpp"

#include <stdexcept>
#include <string>

namespace roachlab::planning {

namespace {

double dense_flops(const learning::LayerList& layers, std::size_t first, std::size_t last) {
  double f = 0.0;
  for (std::size_t i = first; i <= last && i < layers.size(); ++i)
    f += 2.0 * static_cast<double>(layers[i].weight.size());
  return f;
}

}  // namespace

LearnedMotionModel::LearnedMotionModel(const learning::DynamicsModel& model,
                                       LearnedModelOptions options)
    : model_(model.clone()), options_(options) {
  if (model_->conditioning_dim() > 0) {
    conditioned_ = dynamic_cast<const learning::ConditionedModel*>(model_.get());
    if (conditioned_ == nullptr)
      throw std::invalid_argument("motion model: conditioned model of an unknown class");
  }
  ws_.threads = options_.threads < 1 ? 1 : options_.threads;
  ws_other_.threads = ws_.threads;
  conditioning_.resize(model_->conditioning_dim(), model_->conditioning_dim() > 0 ? 1 : 0);
  conditioning_.setZero();
}

int LearnedMotionModel::state_dim() const {
  return model_->layout().state_dim;
}
int LearnedMotionModel::action_dim() const {
  return model_->layout().action_dim;
}
int LearnedMotionModel::conditioning_dim() const {
  return model_->conditioning_dim();
}

void LearnedMotionModel::reserve(Eigen::Index max_cols) {
  reserved_ = max_cols;
  model_->reserve(ws_, max_cols);
  if (have_fold_)
    folded_.reserve(ws_, max_cols);
}

void LearnedMotionModel::begin_step(const ConstMatrixRef& conditioning) {
  if (conditioned_ == nullptr)
    return;
  if (conditioning.rows() != model_->conditioning_dim() || conditioning.cols() != 1)
    throw std::invalid_argument("motion model: conditioning must be " +
                                std::to_string(model_->conditioning_dim()) + " x 1, got " +
                                std::to_string(conditioning.rows()) + " x " +
                                std::to_string(conditioning.cols()));
  conditioning_ = conditioning;  // same size: no allocation
  if (!options_.fold)
    return;
  if (have_fold_ && folded_for_ == conditioning_)
    return;
  folded_ = learning::fold(*conditioned_, conditioning_);
  folded_for_ = conditioning_;
  have_fold_ = true;
  ++folds_;
  if (reserved_ > 0)
    folded_.reserve(ws_, reserved_);
}

void LearnedMotionModel::predict(const ConstMatrixRef& state, const ConstMatrixRef& action,
                                 MatrixRef delta) {
  learning::PredictWorkspace& ws = state.cols() == reserved_ ? ws_ : ws_other_;
  if (conditioned_ == nullptr) {
    model_->predict(state, action, Matrix(), delta, ws);
  } else if (options_.fold) {
    if (!have_fold_)
      throw std::logic_error("motion model: begin_step() was not called");
    folded_.predict(state, action, delta, ws);
  } else {
    model_->predict(state, action, conditioning_, delta, ws);
  }
}

double LearnedMotionModel::flops_per_column() const {
  const learning::LayerList& L = model_->layers();
  if (conditioned_ == nullptr)
    return dense_flops(L, 0, L.size() - 1);
  if (options_.fold) {
    // state layer, folded fused layer (fused_hidden x state_hidden), output layer
    const double fused = 2.0 * static_cast<double>(L[conditioned_->fused_layer()].weight.rows()) *
                         static_cast<double>(L[conditioned_->state_layer()].weight.rows());
    return dense_flops(L, conditioned_->state_layer(), conditioned_->state_layer()) + fused +
           dense_flops(L, conditioned_->output_layer(), conditioned_->output_layer());
  }
  // Unfolded: the conditioning branch runs once per batch (broadcast), so per column it is the
  // state layer, the outer product (U V multiplies), the fused and output layers.
  const double outer = static_cast<double>(L[conditioned_->state_layer()].weight.rows()) *
                       static_cast<double>(L[conditioned_->conditioning_out_layer()].weight.rows());
  return dense_flops(L, conditioned_->state_layer(), conditioned_->state_layer()) + outer +
         dense_flops(L, conditioned_->fused_layer(), conditioned_->output_layer());
}

}  // namespace roachlab::planning
