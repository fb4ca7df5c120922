// Sampling MPC (method.md "Controller"), split as Nav2's MPPI controller and MuJoCo MPC: a
// Sampler (sampler.hpp: random shooting, CEM, MPPI) proposes action sequences, the RolloutEngine
// (rollout.hpp) predicts them through a MotionModel (motion_model.hpp), the critics (critics.hpp)
// score them. One settings struct, MpcSettings, holds every planner's parameters.
//
// Horizon (the paper's code, compute_action.py): H is the number of FREE actions. With
// fix_first_action (latency compensation) every candidate starts with the action in flight
// (ControlInput::executing), predicted once for all, followed by its H free actions; H + 1
// predicted points are scored and the first free action is sent. Without it the H free actions
// start now and H points are scored. roachlab before 2026-12 counted the in-flight action in H
// (H = 5 meant 4 free actions); `legacy_horizon` reproduces that exactly (H - 1 free actions when
// fix_first_action is set, with the same random draws).
//
// Every step: sampler.begin_step (warm start) then, per iteration, sample -> roll out -> score ->
// update; the sampler's plan is executed. A plan that is not one of the last iteration's
// candidates (MPPI's weighted mean, a CEM elite of an earlier iteration) is rolled out once more
// alone for its predicted trajectory and its cost terms.
//
// Time budget (anytime planning): with time_budget_s > 0, measured from the start of act(),
// candidates are rolled out in chunks of budget_chunk columns and no chunk (and no further
// iteration) starts after the budget; only candidates rolled out are ever chosen, and
// ControlOutput::candidates counts them over all iterations.
//
// Everything the hot loop touches is allocated in the constructor: act() allocates nothing in
// our code (ControlOutput's vectors keep their size when `out` is reused; Eigen's GEMM inside
// the model may use its own packing buffers, see docs/learning.md).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "roachlab/planning/controller.hpp"
#include "roachlab/planning/correction.hpp"
#include "roachlab/planning/cost.hpp"
#include "roachlab/planning/critics.hpp"
#include "roachlab/planning/motion_model.hpp"
#include "roachlab/planning/rollout.hpp"
#include "roachlab/planning/sampler.hpp"

namespace roachlab::planning {

struct MpcSettings {
  int samples = 500;  // candidates per iteration (paper: N = 500)
  int horizon = 4;    // H free actions (paper: 4; its code: 4 after the action in flight)
  bool fix_first_action = false;  // start every candidate with the action in flight
  bool legacy_horizon = false;    // H counts the action in flight (roachlab before 2026-12)
  ActionBounds left{};            // per-side action range [rev/s]
  ActionBounds right{};
  std::uint64_t seed = 1;  // sampling generator seed (reset() restarts it)
  // [s] planning time after which no further chunk or iteration starts (0: no budget).
  double time_budget_s = 0.0;
  int budget_chunk = 100;  // candidates per chunk when time_budget_s > 0
  CriticSettings critics{};
  CemSettings cem{};
  MppiSettings mppi{};
  // Online pose-bias correction of the model (correction.hpp; gain 0: off, the paper's MPC).
  PoseCorrectionSettings correction{};
  // Free actions per candidate after the legacy rule.
  int free_actions() const { return legacy_horizon && fix_first_action ? horizon - 1 : horizon; }
};

class SamplingMpc final : public Controller {
 public:
  // Throws std::invalid_argument for samples < 1, fewer than 1 free action, bad bounds, a
  // negative or non-finite critic weight or time_budget_s, budget_chunk < 1, a null model or
  // sampler, or a model whose dimensions are not 24 / 2. The sampler must have been made for
  // the same samples, free actions, bounds and seed (make_sampling_mpc does that).
  SamplingMpc(std::unique_ptr<MotionModel> model, std::unique_ptr<Sampler> sampler,
              const MpcSettings& settings);

  const char* name() const override { return sampler_->name(); }
  void reset() override;
  using Controller::act;
  // Needs input.task (throws std::invalid_argument without one).
  void act(const ControlInput& input, ControlOutput& out) override;

  const MpcSettings& settings() const { return settings_; }
  MotionModel& model() { return engine_.model(); }
  Sampler& sampler() { return *sampler_; }
  // Inspection of the last iteration of the last act(): candidate free actions of step h (2 x N),
  // the predicted points (N x points), the per-candidate costs, and the index of the chosen
  // candidate (-1 when the plan was not one of them).
  const Matrix& candidate_actions(int h) const { return actions_[static_cast<std::size_t>(h)]; }
  const RolloutPoints& rollout_points() const { return engine_.points(); }
  const CandidateCosts& candidate_costs() const { return costs_; }
  Eigen::Index best_candidate() const { return best_; }
  int iterations_last_step() const { return iterations_; }
  // Model floating-point operations of one full act() (all iterations, for reports).
  double model_flops_per_step() const;
  // The pose-bias correction (settings().correction): its estimate as used by the last act().
  const PoseBiasEstimator& correction() const { return estimator_; }

 private:
  MpcSettings settings_;
  CorrectedMotionModel* corrected_ = nullptr;  // inside engine_ when the correction is on
  RolloutEngine engine_;
  PoseBiasEstimator estimator_;
  // The previous act()'s step, pose and its prediction of this step's pose (the correction's
  // one-step error).
  std::int64_t prev_step_ = -1;
  Pose2 prev_pose_{};
  Pose2 prev_predicted_{};
  std::unique_ptr<Sampler> sampler_;
  CriticSet critics_;
  ActionSet actions_;  // H matrices of 2 x N
  CandidateCosts costs_;
  CandidateCosts plan_costs_;  // of a plan rolled out alone
  std::vector<state::Action> plan_;
  ActionSet plan_actions_;  // plan_ as H matrices of 2 x 1, for the critics
  Eigen::Index best_ = 0;
  int iterations_ = 0;
};

// The sampler `name` ("rs", "cem", "mppi") for these settings. Throws std::invalid_argument for an
// unknown name (listing the known ones) or bad settings.
std::unique_ptr<Sampler> make_sampler(const std::string& name, const MpcSettings& settings);
// SamplingMpc with the sampler `name`.
std::unique_ptr<SamplingMpc> make_sampling_mpc(const std::string& name,
                                               std::unique_ptr<MotionModel> model,
                                               const MpcSettings& settings);
// The paper's random-shooting MPC (sampler "rs").
std::unique_ptr<SamplingMpc> make_random_shooting_mpc(std::unique_ptr<MotionModel> model,
                                                      const MpcSettings& settings = {});

}  // namespace roachlab::planning
