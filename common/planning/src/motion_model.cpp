#include "roachlab/planning/motion_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "roachlab/state/state.hpp"

namespace roachlab::planning {

namespace {

double dense_flops(const learning::LayerList& layers, std::size_t first, std::size_t last) {
  double f = 0.0;
  for (std::size_t i = first; i <= last && i < layers.size(); ++i)
    f += 2.0 * static_cast<double>(layers[i].weight.size());
  return f;
}

}  // namespace

const Eigen::VectorXf& MotionModel::spread() const {
  throw std::logic_error("motion model: this model measures no spread (has_spread() is false)");
}

LearnedMotionModel::LearnedMotionModel(const learning::DynamicsModel& model,
                                       LearnedModelSettings options)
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

EnsembleMode ensemble_mode_from_name(const std::string& name) {
  if (name == "mean")
    return EnsembleMode::kMean;
  if (name == "per-candidate")
    return EnsembleMode::kPerCandidate;
  throw std::invalid_argument("unknown ensemble mode '" + name + "' (mean, per-candidate)");
}

const char* ensemble_mode_name(EnsembleMode mode) {
  return mode == EnsembleMode::kMean ? "mean" : "per-candidate";
}

EnsembleMotionModel::EnsembleMotionModel(const learning::Ensemble& ensemble, EnsembleMode mode,
                                         LearnedModelSettings options)
    : mode_(mode) {
  if (ensemble.size() < 2)
    throw std::invalid_argument(
        "ensemble motion model: needs at least 2 members (a single model is a "
        "LearnedMotionModel)");
  for (int m = 0; m < ensemble.size(); ++m)
    members_.push_back(std::make_unique<LearnedMotionModel>(ensemble.member(m), options));
  dx_.setZero(ensemble.size(), 1);
  dy_.setZero(ensemble.size(), 1);
  spread_.setZero(1);
  scratch_.setZero(members_.front()->state_dim(), 1);
}

int EnsembleMotionModel::member_of_column(Eigen::Index column, Eigen::Index cols, int members) {
  const Eigen::Index w = (cols + members - 1) / members;
  const Eigen::Index blocks = (cols + w - 1) / w;
  return column >= cols - w ? static_cast<int>(blocks - 1) : static_cast<int>(column / w);
}

void EnsembleMotionModel::reserve(Eigen::Index max_cols) {
  const Eigen::Index cols = std::max<Eigen::Index>(max_cols, 1);
  const auto k = static_cast<Eigen::Index>(members_.size());
  for (auto& m : members_)
    m->reserve(mode_ == EnsembleMode::kMean ? cols : (cols + k - 1) / k);
  scratch_.setZero(members_.front()->state_dim(), cols);
  dx_.setZero(k, cols);
  dy_.setZero(k, cols);
  spread_.setZero(cols);
}

void EnsembleMotionModel::begin_step(const ConstMatrixRef& conditioning) {
  for (auto& m : members_)
    m->begin_step(conditioning);
}

void EnsembleMotionModel::predict_mean(const ConstMatrixRef& state, const ConstMatrixRef& action,
                                       MatrixRef delta) {
  const Eigen::Index n = state.cols();
  if (n > scratch_.cols())
    reserve(n);  // only for callers that did not reserve (tests); the engine always does
  const auto k = static_cast<Eigen::Index>(members_.size());
  auto one = scratch_.leftCols(n);
  for (Eigen::Index m = 0; m < k; ++m) {
    members_[static_cast<std::size_t>(m)]->predict(state, action, one);
    if (m == 0)
      delta = one;
    else
      delta += one;
    dx_.row(m).head(n) = one.row(state::kX);
    dy_.row(m).head(n) = one.row(state::kY);
  }
  delta /= static_cast<float>(k);
  const float inv_k = 1.0F / static_cast<float>(k);
  for (Eigen::Index j = 0; j < n; ++j) {
    const float mx = delta(state::kX, j), my = delta(state::kY, j);
    const float v =
        ((dx_.col(j).head(k).array() - mx).square() + (dy_.col(j).head(k).array() - my).square())
            .sum() *
        inv_k;
    spread_(j) = std::sqrt(v);
  }
}

void EnsembleMotionModel::predict(const ConstMatrixRef& state, const ConstMatrixRef& action,
                                  MatrixRef delta) {
  const Eigen::Index cols = state.cols();
  if (mode_ == EnsembleMode::kMean || cols <= 1) {
    predict_mean(state, action, delta);
    return;
  }
  const auto k = static_cast<Eigen::Index>(members_.size());
  const Eigen::Index w = (cols + k - 1) / k;
  for (Eigen::Index b = 0; b * w < cols; ++b) {
    const Eigen::Index c0 = std::min(b * w, cols - w);  // the last block overlaps
    members_[static_cast<std::size_t>(b)]->predict(
        state.middleCols(c0, w), action.middleCols(c0, w), delta.middleCols(c0, w));
  }
}

double EnsembleMotionModel::flops_per_column() const {
  const double one = members_.front()->flops_per_column();
  return mode_ == EnsembleMode::kMean ? one * static_cast<double>(members_.size()) : one;
}

}  // namespace roachlab::planning
