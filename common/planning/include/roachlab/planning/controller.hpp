// One interface for every controller (MuJoCo MPC's planner/task split: the Task is the path
// and its cost weights, the controller plans against it). Controllers are called once per
// control step (10 Hz) with the current state and return the leg-rate setpoints to send.
// They read no clock that changes their decisions: given the same inputs and seed, the same
// actions come out (the planning time they report is measured with std::chrono::steady_clock
// for reporting only).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "roachlab/learning/types.hpp"
#include "roachlab/planning/paths.hpp"
#include "roachlab/state/state.hpp"

namespace roachlab::planning {

// What the robot should do: follow `path`, scored with `weights`.
struct Task {
  Path path;
  CostWeights weights = kPaperWeights;
};

// Task for the paper's path `kind` from `start` (scaled), with that path's default weights.
Task make_task(PathKind kind, const Pose2& start = {}, double scale = 1.0);

// Action bounds per side [rev/s].
struct ActionBounds {
  double min = 2.0;  // the paper's B-terrain range, 2..9 Hz
  double max = 9.0;
};

struct ControlInput {
  state::State state{};           // current state (24 values, SI units)
  const Task* task = nullptr;     // path + weights (null: no path, e.g. exploring / stopped)
  int segment = 0;                // the robot's tracked segment of task->path (PathTracker)
  state::Action executing{};      // the action being executed now (in flight while planning)
  learning::Vector conditioning;  // image features e / one-hot label; empty for plain models
  std::int64_t step = 0;          // control step index since the start of the run
};

// A predicted planar pose of the chosen plan.
struct PlannedPose {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

struct ControlOutput {
  state::Action action{};  // the setpoints to send [rev/s] (left, right)
  // MPC only (empty / zero otherwise):
  std::vector<state::Action> sequence;  // the plan: H free actions (the first is `action`)
  // Its predicted trajectory, one pose per scored point (H + 1 with the action in flight).
  std::vector<PlannedPose> predicted;
  double cost = 0.0;           // the plan's total cost (every critic, weighted)
  double cost_distance = 0.0;  // its unweighted sums of p, f, h (the paper's terms)
  double cost_progress = 0.0;
  double cost_heading = 0.0;
  double cost_smoothness = 0.0;          // unweighted critic values (critics.hpp; 0 when off)
  double cost_terminal_lateral = 0.0;    // [m]
  double cost_terminal_remaining = 0.0;  // [m]
  double cost_uncertainty = 0.0;         // [m] summed ensemble spread (0: critic off)
  int predicted_segment = 0;             // segment after the last predicted point
  int candidates = 0;  // candidates rolled out over all iterations (fewer when the budget cut)
  int candidates_planned = 0;     // samples x the sampler's iterations: candidates without a cut
  int iterations = 0;             // sampler iterations run (CEM / MPPI; 1 for random shooting)
  double planning_seconds = 0.0;  // time spent in act() (reporting only)
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual const char* name() const = 0;
  // Starts a new run (clears internal state, re-seeds random generators with their seed).
  virtual void reset() {}
  // Decides the action for this step. Writing into a reused `out` allocates nothing once its
  // vectors have their size (the MPC's hot loop never allocates).
  virtual void act(const ControlInput& input, ControlOutput& out) = 0;
  ControlOutput act(const ControlInput& input) {
    ControlOutput out;
    act(input, out);
    return out;
  }
};

// Sends zero setpoints (legs stopped).
class StopController final : public Controller {
 public:
  const char* name() const override { return "stop"; }
  using Controller::act;
  void act(const ControlInput&, ControlOutput& out) override;
};

}  // namespace roachlab::planning
