#include "roachlab/planning/mpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace roachlab::planning {

namespace {

const MpcSettings& checked(const MpcSettings& s) {
  if (s.samples < 1)
    throw std::invalid_argument("mpc: samples must be >= 1");
  if (s.free_actions() < 1)
    throw std::invalid_argument(s.legacy_horizon && s.fix_first_action
                                    ? "mpc: legacy_horizon with fix_first_action needs horizon >= 2"
                                    : "mpc: horizon must be >= 1");
  for (const ActionBounds* b : {&s.left, &s.right})
    if (!std::isfinite(b->min) || !std::isfinite(b->max) || b->min > b->max)
      throw std::invalid_argument("mpc: bad action bounds");
  if (!(s.time_budget_s >= 0.0) || !std::isfinite(s.time_budget_s))
    throw std::invalid_argument("mpc: time_budget_s must be finite and >= 0");
  if (s.budget_chunk < 1)
    throw std::invalid_argument("mpc: budget_chunk must be >= 1");
  validate(s.critics);
  validate(s.correction);
  return s;
}

RolloutShape shape_of(const MpcSettings& s) {
  RolloutShape r;
  r.samples = s.samples;
  r.horizon = s.free_actions();
  r.in_flight = s.fix_first_action;
  r.chunk = s.time_budget_s > 0.0 ? std::min(s.budget_chunk, s.samples) : 0;
  return r;
}

SamplerShape sampler_shape(const MpcSettings& s) {
  return {s.samples, s.free_actions(), s.left, s.right, s.seed};
}

void copy_costs(const CandidateCosts& from, Eigen::Index i, ControlOutput& out) {
  out.cost = from.total[i];
  out.cost_distance = from.distance[i];
  out.cost_progress = from.progress[i];
  out.cost_heading = from.heading[i];
  out.cost_smoothness = from.smoothness[i];
  out.cost_terminal_lateral = from.terminal_lateral[i];
  out.cost_terminal_remaining = from.terminal_remaining[i];
  out.cost_uncertainty = from.uncertainty[i];
  out.predicted_segment = from.segment[i];
}

void copy_points(const RolloutPoints& p, Eigen::Index i, ControlOutput& out) {
  out.predicted.resize(static_cast<std::size_t>(p.horizon()));
  for (Eigen::Index h = 0; h < p.horizon(); ++h)
    out.predicted[static_cast<std::size_t>(h)] = {
        p.x(i, h), p.y(i, h),
        std::atan2(static_cast<double>(p.sin_yaw(i, h)), static_cast<double>(p.cos_yaw(i, h)))};
}

// The model, wrapped in the pose-bias correction when it is on (`corrected` then points at it).
std::unique_ptr<MotionModel> with_correction(std::unique_ptr<MotionModel> model,
                                             const PoseCorrectionSettings& c,
                                             CorrectedMotionModel*& corrected) {
  if (!c.enabled() || !model)
    return model;
  auto wrapped = std::make_unique<CorrectedMotionModel>(std::move(model));
  corrected = wrapped.get();
  return wrapped;
}

Pose2 pose_of(const state::State& s) {
  return {s[state::kX], s[state::kY], std::atan2(s[state::kSinYaw], s[state::kCosYaw])};
}

}  // namespace

SamplingMpc::SamplingMpc(std::unique_ptr<MotionModel> model, std::unique_ptr<Sampler> sampler,
                         const MpcSettings& settings)
    : settings_(checked(settings)),
      engine_(with_correction(std::move(model), settings_.correction, corrected_),
              shape_of(settings_)),
      estimator_(settings_.correction),
      sampler_(std::move(sampler)),
      critics_(settings_.critics) {
  if (!sampler_)
    throw std::invalid_argument("mpc: null sampler");
  if (settings_.critics.w_uncertainty > 0.0 && !engine_.model().has_spread())
    throw std::invalid_argument(
        "mpc: the uncertainty critic (w_uncertainty > 0) needs a model that measures its spread: "
        "an ensemble of two or more members in mean mode");
  const auto H = static_cast<std::size_t>(settings_.free_actions());
  actions_.assign(H, Matrix(2, settings_.samples));
  costs_.resize(settings_.samples);
  plan_costs_.resize(1);
  plan_.resize(H);
  plan_actions_.assign(H, Matrix(2, 1));
}

void SamplingMpc::reset() {
  sampler_->reset();
  estimator_.reset();
  prev_step_ = -1;
  if (corrected_ != nullptr)
    corrected_->set_bias({});
}

void SamplingMpc::act(const ControlInput& in, ControlOutput& out) {
  using Clock = RolloutEngine::Clock;
  const auto t0 = Clock::now();
  if (in.task == nullptr)
    throw std::invalid_argument("mpc: act() needs a task (path and weights)");
  const bool budget = settings_.time_budget_s > 0.0;
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(settings_.time_budget_s));
  const Eigen::Index n = settings_.samples;

  const Pose2 now = pose_of(in.state);
  if (corrected_ != nullptr) {
    // Learn from the previous step only if it was the step just before (no gap, no restart).
    if (prev_step_ >= 0 && in.step == prev_step_ + 1)
      estimator_.observe(prev_pose_, prev_predicted_, now);
    corrected_->set_bias(estimator_.bias());
  }
  engine_.begin_step(in.state, in.executing, in.conditioning);
  sampler_->begin_step(in.executing);
  CriticInput ci{in.task, in.segment, &engine_.points(), &actions_, in.executing};
  Eigen::Index rolled = 0;
  int candidates = 0;
  iterations_ = 0;
  for (int it = 0; it < sampler_->iterations(); ++it) {
    sampler_->sample(it, actions_);
    rolled = engine_.roll_out(actions_, n, budget ? &deadline : nullptr);
    critics_.score(ci, costs_);
    // Candidates the budget skipped hold stale points, and a diverging model may give NaN: such
    // candidates are never chosen.
    for (Eigen::Index i = 0; i < n; ++i)
      if (i >= rolled || !std::isfinite(costs_.total[i]))
        costs_.total[i] = std::numeric_limits<double>::infinity();
    sampler_->update(it, actions_, costs_.total, rolled);
    candidates += static_cast<int>(rolled);
    ++iterations_;
    if (budget && Clock::now() > deadline)
      break;
  }
  best_ = sampler_->plan(actions_, costs_.total, rolled, plan_);

  out.action = plan_.front();
  out.sequence.assign(plan_.begin(), plan_.end());
  if (best_ >= 0) {
    copy_points(engine_.points(), best_, out);
    copy_costs(costs_, best_, out);
  } else {
    // The plan is not a candidate of the last iteration: predict and score it alone.
    engine_.roll_out_one(plan_);
    for (std::size_t h = 0; h < plan_.size(); ++h) {
      plan_actions_[h](0, 0) = static_cast<float>(plan_[h][0]);
      plan_actions_[h](1, 0) = static_cast<float>(plan_[h][1]);
    }
    const CriticInput single{in.task, in.segment, &engine_.single_points(), &plan_actions_,
                             in.executing};
    critics_.score(single, plan_costs_);
    copy_points(engine_.single_points(), 0, out);
    copy_costs(plan_costs_, 0, out);
  }
  if (corrected_ != nullptr) {
    prev_step_ = out.predicted.empty() ? -1 : in.step;
    prev_pose_ = now;
    if (!out.predicted.empty())
      prev_predicted_ = {out.predicted.front().x, out.predicted.front().y,
                         out.predicted.front().yaw};
  }
  out.candidates = candidates;
  out.candidates_planned = settings_.samples * sampler_->iterations();
  out.iterations = iterations_;
  out.planning_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
}

double SamplingMpc::model_flops_per_step() const {
  return engine_.model_flops(static_cast<Eigen::Index>(settings_.samples) * sampler_->iterations());
}

std::unique_ptr<Sampler> make_sampler(const std::string& name, const MpcSettings& s) {
  checked(s);
  if (name == "rs")
    return make_random_shooting(sampler_shape(s));
  if (name == "cem")
    return make_cem(sampler_shape(s), s.cem);
  if (name == "mppi")
    return make_mppi(sampler_shape(s), s.mppi);
  throw std::invalid_argument("unknown sampling planner '" + name + "' (rs, cem, mppi)");
}

std::unique_ptr<SamplingMpc> make_sampling_mpc(const std::string& name,
                                               std::unique_ptr<MotionModel> model,
                                               const MpcSettings& settings) {
  auto sampler = make_sampler(name, settings);
  return std::make_unique<SamplingMpc>(std::move(model), std::move(sampler), settings);
}

std::unique_ptr<SamplingMpc> make_random_shooting_mpc(std::unique_ptr<MotionModel> model,
                                                      const MpcSettings& settings) {
  return make_sampling_mpc("rs", std::move(model), settings);
}

}  // namespace roachlab::planning
