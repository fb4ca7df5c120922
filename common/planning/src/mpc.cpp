#include "roachlab/planning/mpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace roachlab::planning {

std::uint64_t SplitMix64::next() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double SplitMix64::uniform() {
  return static_cast<double>(next() >> 11) * 0x1.0p-53;
}

namespace {

void check_bounds(const ActionBounds& b, const char* side) {
  if (!std::isfinite(b.min) || !std::isfinite(b.max) || b.min > b.max)
    throw std::invalid_argument(std::string("mpc: bad ") + side + " action bounds");
}

}  // namespace

RandomShootingMpc::RandomShootingMpc(std::unique_ptr<MotionModel> model,
                                     const MpcSettings& settings)
    : model_(std::move(model)), settings_(settings), rng_(settings.seed) {
  if (!model_)
    throw std::invalid_argument("mpc: null motion model");
  if (settings_.samples < 1)
    throw std::invalid_argument("mpc: samples must be >= 1");
  if (settings_.horizon < (settings_.fix_first_action ? 2 : 1))
    throw std::invalid_argument(settings_.fix_first_action
                                    ? "mpc: fix_first_action needs horizon >= 2"
                                    : "mpc: horizon must be >= 1");
  if (!(settings_.heading_lookahead >= 0.0) || !std::isfinite(settings_.heading_lookahead))
    throw std::invalid_argument("mpc: heading_lookahead must be finite and >= 0");
  if (!(settings_.time_budget_s >= 0.0) || !std::isfinite(settings_.time_budget_s))
    throw std::invalid_argument("mpc: time_budget_s must be finite and >= 0");
  if (settings_.budget_chunk < 1)
    throw std::invalid_argument("mpc: budget_chunk must be >= 1");
  check_bounds(settings_.left, "left");
  check_bounds(settings_.right, "right");
  if (model_->state_dim() != state::kStateDim || model_->action_dim() != state::kActionDim)
    throw std::invalid_argument("mpc: the motion model must map 24 states and 2 actions");
  const Eigen::Index n = settings_.samples;
  const Eigen::Index sd = model_->state_dim();
  chunk_ = settings_.time_budget_s > 0.0 ? std::min<Eigen::Index>(settings_.budget_chunk, n) : n;
  actions_.assign(static_cast<std::size_t>(settings_.horizon), Matrix(2, n));
  state_a_.resize(sd, n);
  state_b_.resize(sd, n);
  delta_.resize(sd, n);
  state1_.resize(sd, 1);
  action1_.resize(2, 1);
  delta1_.resize(sd, 1);
  points_.resize(n, settings_.horizon);
  costs_.resize(n);
  model_->reserve(chunk_);
}

void RandomShootingMpc::reset() {
  rng_ = SplitMix64(settings_.seed);
}

void RandomShootingMpc::sample_actions(const state::Action& executing) {
  const Eigen::Index n = settings_.samples;
  for (std::size_t h = 0; h < actions_.size(); ++h) {
    Matrix& a = actions_[h];
    if (h == 0 && settings_.fix_first_action) {
      a.row(0).setConstant(static_cast<float>(executing[0]));
      a.row(1).setConstant(static_cast<float>(executing[1]));
      continue;
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      a(0, i) = static_cast<float>(rng_.uniform(settings_.left.min, settings_.left.max));
      a(1, i) = static_cast<float>(rng_.uniform(settings_.right.min, settings_.right.max));
    }
  }
}

void RandomShootingMpc::act(const ControlInput& in, ControlOutput& out) {
  const auto t0 = std::chrono::steady_clock::now();
  if (in.task == nullptr)
    throw std::invalid_argument("mpc: act() needs a task (path and weights)");
  const Path& path = in.task->path;
  const Eigen::Index n = settings_.samples;
  const int horizon = settings_.horizon;

  model_->begin_step(in.conditioning);
  sample_actions(in.executing);

  // Step 0 starts from the current state for every candidate; with fix_first_action the first
  // step is the same for all of them and is predicted once.
  for (int r = 0; r < state::kStateDim; ++r)
    state1_(r, 0) = static_cast<float>(in.state[static_cast<std::size_t>(r)]);
  if (settings_.fix_first_action) {
    action1_ = actions_[0].col(0);
    model_->predict(state1_, action1_, delta1_);
    state1_ += delta1_;
  }
  Eigen::Index rolled = 0;  // candidates [0, rolled) have their points
  while (rolled < n) {
    const Eigen::Index c0 = std::min(rolled, n - chunk_);  // the last chunk overlaps
    roll_out(c0, chunk_);
    rolled = c0 + chunk_;
    if (settings_.time_budget_s > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >
            settings_.time_budget_s)
      break;
  }

  score_candidates(path, in.segment, in.task->weights, points_, costs_,
                   settings_.heading_lookahead);
  // Candidates the budget skipped hold the previous step's points: never choose them.
  costs_.total.tail(n - rolled).setConstant(std::numeric_limits<double>::infinity());
  Eigen::Index best = 0;
  for (Eigen::Index i = 1; i < rolled; ++i) {
    if (costs_.total[i] < costs_.total[best])
      best = i;
  }
  best_ = best;
  out.candidates = static_cast<int>(rolled);

  const int sent = settings_.fix_first_action ? 1 : 0;
  out.action = {actions_[static_cast<std::size_t>(sent)](0, best),
                actions_[static_cast<std::size_t>(sent)](1, best)};
  out.sequence.resize(static_cast<std::size_t>(horizon));
  out.predicted.resize(static_cast<std::size_t>(horizon));
  for (int h = 0; h < horizon; ++h) {
    const auto hs = static_cast<std::size_t>(h);
    out.sequence[hs] = {actions_[hs](0, best), actions_[hs](1, best)};
    out.predicted[hs] = {points_.x(best, h), points_.y(best, h),
                         std::atan2(static_cast<double>(points_.sin_yaw(best, h)),
                                    static_cast<double>(points_.cos_yaw(best, h)))};
  }
  out.cost = costs_.total[best];
  out.cost_distance = costs_.distance[best];
  out.cost_progress = costs_.progress[best];
  out.cost_heading = costs_.heading[best];
  out.predicted_segment = costs_.segment[best];
  out.planning_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void RandomShootingMpc::roll_out(Eigen::Index c0, Eigen::Index cols) {
  auto cur = state_a_.middleCols(c0, cols);
  auto nxt = state_b_.middleCols(c0, cols);
  auto delta = delta_.middleCols(c0, cols);
  auto record = [&](const auto& s, int h) {
    points_.x.col(h).segment(c0, cols) = s.row(state::kX).transpose();
    points_.y.col(h).segment(c0, cols) = s.row(state::kY).transpose();
    points_.cos_yaw.col(h).segment(c0, cols) = s.row(state::kCosYaw).transpose();
    points_.sin_yaw.col(h).segment(c0, cols) = s.row(state::kSinYaw).transpose();
  };
  // Step 0 into `cur`, then ping-pong: even steps end in `cur`'s buffer, odd ones in `nxt`'s.
  if (settings_.fix_first_action) {
    cur.colwise() = state1_.col(0);
  } else {
    nxt.colwise() = state1_.col(0);
    model_->predict(nxt, actions_[0].middleCols(c0, cols), delta);
    cur = nxt + delta;
  }
  record(cur, 0);
  for (int h = 1; h < settings_.horizon; ++h) {
    auto& from = (h % 2 == 1) ? cur : nxt;
    auto& to = (h % 2 == 1) ? nxt : cur;
    model_->predict(from, actions_[static_cast<std::size_t>(h)].middleCols(c0, cols), delta);
    to = from + delta;
    record(to, h);
  }
}

double RandomShootingMpc::model_flops_per_step() const {
  const double cols = settings_.fix_first_action
                          ? 1.0 + static_cast<double>(settings_.samples) * (settings_.horizon - 1)
                          : static_cast<double>(settings_.samples) * settings_.horizon;
  return model_->flops_per_column() * cols;
}

}  // namespace roachlab::planning
