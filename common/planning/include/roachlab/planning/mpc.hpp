// Random-shooting MPC (method.md "Controller"), split as Nav2's MPPI controller: this optimiser
// samples and rolls out action sequences through a MotionModel (motion_model.hpp) and scores them
// with the path critic (score_candidates in cost.hpp).
//
// Every step: N sequences of H actions, each action uniform per side in [min, max] from a seeded
// generator; all N are rolled through the model together, one batch (state_dim x N) per horizon
// step; the cheapest sequence wins and its first action is sent. With fix_first_action (the
// paper's code: latency compensation, used with H = 5) the first action of every sequence is the
// action being executed (ControlInput::executing) and the second action of the best sequence is
// sent; the first rollout step is then the same for every candidate and is predicted once.
//
// Everything the hot loop touches is allocated in the constructor: act() allocates nothing in
// our code (ControlOutput's vectors keep their size when `out` is reused; Eigen's GEMM inside
// the model may use its own packing buffers, see docs/learning.md).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "roachlab/planning/controller.hpp"
#include "roachlab/planning/cost.hpp"
#include "roachlab/planning/motion_model.hpp"

namespace roachlab::planning {

struct MpcSettings {
  int samples = 500;              // N (paper and code: 500; the code used 400 for camera models)
  int horizon = 4;                // H (paper: 4; code: 5 with fix_first_action)
  bool fix_first_action = false;  // code's latency compensation (needs horizon >= 2)
  ActionBounds left{};            // per-side sampling range [rev/s]
  ActionBounds right{};
  std::uint64_t seed = 1;  // sampling generator seed (reset() restarts it)
  // [m] score_candidates' heading_lookahead (0: the paper's heading term).
  double heading_lookahead = 0.0;
};

// Small portable generator (SplitMix64): the same samples on every platform and library.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed = 1) : state_(seed) {}
  std::uint64_t next();
  double uniform();  // [0, 1), 53 random bits
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

class RandomShootingMpc final : public Controller {
 public:
  // Throws std::invalid_argument for samples < 1, horizon < 1 (< 2 with fix_first_action),
  // min > max or non-finite bounds, a negative or non-finite heading_lookahead, a null model, or a
  // model whose dimensions are not 24 / 2.
  RandomShootingMpc(std::unique_ptr<MotionModel> model, const MpcSettings& settings = {});

  const char* name() const override { return "mpc"; }
  void reset() override;
  using Controller::act;
  // Needs input.task (throws std::invalid_argument without one).
  void act(const ControlInput& input, ControlOutput& out) override;

  const MpcSettings& settings() const { return settings_; }
  MotionModel& model() { return *model_; }
  // Inspection of the last act(): candidate actions of step h (2 x N: left, right rows), the
  // predicted points and the per-candidate costs, and the index of the best candidate.
  const Matrix& candidate_actions(int h) const { return actions_[static_cast<std::size_t>(h)]; }
  const RolloutPoints& rollout_points() const { return points_; }
  const CandidateCosts& candidate_costs() const { return costs_; }
  Eigen::Index best_candidate() const { return best_; }
  // Floating-point operations of one act() in the model (flops_per_column x predicted columns).
  double model_flops_per_step() const;

 private:
  void sample_actions(const state::Action& executing);

  std::unique_ptr<MotionModel> model_;
  MpcSettings settings_;
  SplitMix64 rng_;
  std::vector<Matrix> actions_;       // H matrices of 2 x N
  Matrix state_a_, state_b_;          // state_dim x N (ping-pong)
  Matrix delta_;                      // state_dim x N
  Matrix state1_, action1_, delta1_;  // single-column first step (fix_first_action)
  RolloutPoints points_;
  CandidateCosts costs_;
  Eigen::Index best_ = 0;
};

}  // namespace roachlab::planning
