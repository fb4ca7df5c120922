// The batched rollout engine every sampling planner uses (Nav2 MPPI's optimizer + motion model
// split: the planners decide which action sequences to try, this engine predicts where they go).
//
// A planning step rolls `samples` candidate sequences of H free actions each through the motion
// model, all candidates of a chunk together (state_dim x chunk float matrices, one candidate per
// column), s(t+1) = s(t) + delta. With the action in flight (`in_flight`, the paper's code's
// latency compensation) the step first predicts the in-flight action once (one column, the same
// for every candidate) and the H free actions follow it: H + 1 predicted points per candidate.
// Without it: H points.
//
// Time budget (anytime planning): candidates are rolled out in chunks of `chunk` columns, all
// steps of a chunk before the next; no chunk starts once the deadline has passed. The last chunk
// overlaps the one before it, so every model call has the same width and the model's workspaces
// stay allocation-free. A planner that samples its candidates i.i.d. (random shooting) or in
// random order (CEM, MPPI beyond candidate 0) thus plans with an unbiased prefix.
//
// Spread: with a model that measures it (an ensemble in mean mode, MotionModel::has_spread()),
// points().spread holds each point's spread for the uncertainty critic; else it stays zero.
//
// Threads: the engine is used by one planning thread (the controller's act()); the model may use
// its own worker threads inside predict() (LearnedModelSettings::threads).
//
// Everything the loop touches is allocated in the constructor: begin_step() / roll_out() /
// roll_out_one() allocate nothing in our code.
#pragma once

#include <chrono>
#include <memory>
#include <vector>

#include "roachlab/planning/cost.hpp"
#include "roachlab/planning/motion_model.hpp"
#include "roachlab/state/state.hpp"

namespace roachlab::planning {

// Candidate action sequences: one 2 x samples matrix (rows left, right [rev/s]) per free step.
using ActionSet = std::vector<Matrix>;

struct RolloutShape {
  Eigen::Index samples = 500;  // candidates per roll_out() call (columns)
  int horizon = 4;             // H free actions per candidate
  bool in_flight = false;      // predict the action in flight first (H + 1 points)
  Eigen::Index chunk = 0;      // columns per model call; 0: all samples in one call
};

class RolloutEngine {
 public:
  using Clock = std::chrono::steady_clock;

  // Throws std::invalid_argument for samples < 1, horizon < 1, chunk < 0, a null model or a model
  // whose dimensions are not 24 / 2.
  RolloutEngine(std::unique_ptr<MotionModel> model, const RolloutShape& shape);

  const RolloutShape& shape() const { return shape_; }
  // Predicted points per candidate: H + 1 with the action in flight, H without.
  int points_per_candidate() const { return shape_.horizon + (shape_.in_flight ? 1 : 0); }
  MotionModel& model() { return *model_; }
  const MotionModel& model() const { return *model_; }

  // Starts a planning step: the conditioning goes to the model, the start state is kept and the
  // in-flight action (when shape().in_flight) is predicted once.
  void begin_step(const state::State& start, const state::Action& executing,
                  const learning::Vector& conditioning);

  // Rolls candidates [0, n) of `actions` (H matrices of 2 x samples; n <= samples) into points().
  // With `deadline`, no chunk starts after it. Returns the number rolled out: a prefix [0, r) with
  // r = n unless the deadline cut the step short (r >= one chunk always).
  Eigen::Index roll_out(const ActionSet& actions, Eigen::Index n,
                        const Clock::time_point* deadline = nullptr);

  // Rolls one sequence of H free actions (a plan that is not one of the candidates, e.g. MPPI's
  // weighted mean) into single_points() (1 x points_per_candidate()).
  void roll_out_one(const std::vector<state::Action>& sequence);

  const RolloutPoints& points() const { return points_; }
  const RolloutPoints& single_points() const { return single_; }

  // Model floating-point operations for `candidates` rolled out in one step (for reports).
  double model_flops(Eigen::Index candidates) const;

 private:
  void roll_chunk(const ActionSet& actions, Eigen::Index c0, Eigen::Index cols);

  std::unique_ptr<MotionModel> model_;
  RolloutShape shape_;
  Matrix state_a_, state_b_, delta_;               // state_dim x samples (ping-pong)
  Matrix start_;                                   // state_dim x 1: after the in-flight step if any
  Matrix one_a_, one_b_, one_action_, one_delta_;  // single-column buffers
  RolloutPoints points_;
  RolloutPoints single_;
  float in_flight_spread_ = 0.0F;  // the model's spread of the in-flight prediction
};

}  // namespace roachlab::planning
