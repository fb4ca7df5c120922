#include "roachlab/planning/rollout.hpp"

#include <algorithm>
#include <stdexcept>

namespace roachlab::planning {

RolloutEngine::RolloutEngine(std::unique_ptr<MotionModel> model, const RolloutShape& shape)
    : model_(std::move(model)), shape_(shape) {
  if (!model_)
    throw std::invalid_argument("rollout: null motion model");
  if (shape_.samples < 1)
    throw std::invalid_argument("rollout: samples must be >= 1");
  if (shape_.horizon < 1)
    throw std::invalid_argument("rollout: horizon must be >= 1");
  if (shape_.chunk < 0)
    throw std::invalid_argument("rollout: chunk must be >= 0");
  if (model_->state_dim() != state::kStateDim || model_->action_dim() != state::kActionDim)
    throw std::invalid_argument("rollout: the motion model must map 24 states and 2 actions");
  if (shape_.chunk == 0 || shape_.chunk > shape_.samples)
    shape_.chunk = shape_.samples;
  const Eigen::Index n = shape_.samples;
  const Eigen::Index sd = model_->state_dim();
  state_a_.resize(sd, n);
  state_b_.resize(sd, n);
  delta_.resize(sd, n);
  start_.resize(sd, 1);
  one_a_.resize(sd, 1);
  one_b_.resize(sd, 1);
  one_action_.resize(2, 1);
  one_delta_.resize(sd, 1);
  points_.resize(n, points_per_candidate());
  single_.resize(1, points_per_candidate());
  model_->reserve(shape_.chunk);
}

void RolloutEngine::begin_step(const state::State& s, const state::Action& executing,
                               const learning::Vector& conditioning) {
  model_->begin_step(conditioning);
  for (int r = 0; r < state::kStateDim; ++r)
    start_(r, 0) = static_cast<float>(s[static_cast<std::size_t>(r)]);
  if (!shape_.in_flight)
    return;
  one_action_(0, 0) = static_cast<float>(executing[0]);
  one_action_(1, 0) = static_cast<float>(executing[1]);
  model_->predict(start_, one_action_, one_delta_);
  in_flight_spread_ = model_->has_spread() ? model_->spread()(0) : 0.0F;
  start_ += one_delta_;
}

Eigen::Index RolloutEngine::roll_out(const ActionSet& actions, Eigen::Index n,
                                     const Clock::time_point* deadline) {
  if (static_cast<int>(actions.size()) != shape_.horizon)
    throw std::invalid_argument("rollout: expected one action matrix per free step");
  n = std::clamp<Eigen::Index>(n, 1, shape_.samples);
  const Eigen::Index chunk = std::min(shape_.chunk, n);
  Eigen::Index rolled = 0;
  while (rolled < n) {
    const Eigen::Index c0 = std::min(rolled, n - chunk);  // the last chunk overlaps
    roll_chunk(actions, c0, chunk);
    rolled = c0 + chunk;
    if (deadline != nullptr && Clock::now() > *deadline)
      break;
  }
  return rolled;
}

void RolloutEngine::roll_chunk(const ActionSet& actions, Eigen::Index c0, Eigen::Index cols) {
  auto a = state_a_.middleCols(c0, cols);
  auto b = state_b_.middleCols(c0, cols);
  auto delta = delta_.middleCols(c0, cols);
  auto record = [&](const auto& s, int col) {
    points_.x.col(col).segment(c0, cols) = s.row(state::kX).transpose();
    points_.y.col(col).segment(c0, cols) = s.row(state::kY).transpose();
    points_.cos_yaw.col(col).segment(c0, cols) = s.row(state::kCosYaw).transpose();
    points_.sin_yaw.col(col).segment(c0, cols) = s.row(state::kSinYaw).transpose();
  };
  const bool spread = model_->has_spread();
  int col = 0;
  a.colwise() = start_.col(0);
  if (shape_.in_flight) {
    if (spread)
      points_.spread.col(col).segment(c0, cols).setConstant(in_flight_spread_);
    record(a, col++);
  }
  // Ping-pong: step h reads `a` and writes `b` when h is even, the other way round when odd.
  for (int h = 0; h < shape_.horizon; ++h) {
    auto& from = (h % 2 == 0) ? a : b;
    auto& to = (h % 2 == 0) ? b : a;
    model_->predict(from, actions[static_cast<std::size_t>(h)].middleCols(c0, cols), delta);
    to = from + delta;
    if (spread)
      points_.spread.col(col).segment(c0, cols) = model_->spread().head(cols);
    record(to, col++);
  }
}

void RolloutEngine::roll_out_one(const std::vector<state::Action>& sequence) {
  if (static_cast<int>(sequence.size()) != shape_.horizon)
    throw std::invalid_argument("rollout: a sequence needs one action per free step");
  auto record = [&](const Matrix& s, int col) {
    single_.x(0, col) = s(state::kX, 0);
    single_.y(0, col) = s(state::kY, 0);
    single_.cos_yaw(0, col) = s(state::kCosYaw, 0);
    single_.sin_yaw(0, col) = s(state::kSinYaw, 0);
  };
  const bool spread = model_->has_spread();
  int col = 0;
  one_a_ = start_;
  if (shape_.in_flight) {
    single_.spread(0, col) = spread ? in_flight_spread_ : 0.0F;
    record(one_a_, col++);
  }
  for (int h = 0; h < shape_.horizon; ++h) {
    Matrix& from = (h % 2 == 0) ? one_a_ : one_b_;
    Matrix& to = (h % 2 == 0) ? one_b_ : one_a_;
    one_action_(0, 0) = static_cast<float>(sequence[static_cast<std::size_t>(h)][0]);
    one_action_(1, 0) = static_cast<float>(sequence[static_cast<std::size_t>(h)][1]);
    model_->predict(from, one_action_, one_delta_);
    to = from + one_delta_;
    single_.spread(0, col) = spread ? model_->spread()(0) : 0.0F;
    record(to, col++);
  }
}

double RolloutEngine::model_flops(Eigen::Index candidates) const {
  const double cols = (shape_.in_flight ? 1.0 : 0.0) +
                      static_cast<double>(candidates) * static_cast<double>(shape_.horizon);
  return model_->flops_per_column() * cols;
}

}  // namespace roachlab::planning
