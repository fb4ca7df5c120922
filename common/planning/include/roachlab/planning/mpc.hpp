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
// Time budget (anytime planning): with time_budget_s > 0 the candidates are rolled out in chunks
// of budget_chunk columns (all H steps of a chunk, then the next chunk); once a chunk ends past the
// budget (measured from the start of act()) the remaining candidates are skipped and the best of
// those rolled out wins (ControlOutput::candidates). The candidates are i.i.d., so a prefix is an
// unbiased smaller sample: a step the machine slows down plans with fewer samples instead of
// sending its command late. The last chunk overlaps the one before, so every chunk has the same
// width. time_budget_s = 0 rolls all N out as one batch.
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
  // [s] planning time after which no further chunk starts (0: no budget, one batch of N).
  double time_budget_s = 0.0;
  int budget_chunk = 100;  // candidates per chunk when time_budget_s > 0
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
  // min > max or non-finite bounds, a negative or non-finite heading_lookahead or time_budget_s,
  // budget_chunk < 1, a null model, or a model whose dimensions are not 24 / 2.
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
  // Rolls candidates [c0, c0 + cols) through all H steps into points_.
  void roll_out(Eigen::Index c0, Eigen::Index cols);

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
  Eigen::Index chunk_ = 0;  // columns per model call (N without a budget)
};

}  // namespace roachlab::planning
