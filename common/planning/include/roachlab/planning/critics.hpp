// The MPC's critics (Nav2 MPPI's critic role): composable cost terms over the candidates' predicted
// points and actions, each with its weight in one settings struct (CriticSettings). A planner sums
// them; the cheapest candidate (random shooting), the elites (CEM) or the exponential weights
// (MPPI) follow from the sum.
//
// Terms (candidate i; points h = 0..P-1, P = H or H + 1 with the action in flight; actions
// a_0..a_{H-1} free, a_{-1} = the action in flight):
//   path        the paper's Eqn. 1 as its code evaluates it (score_candidates in cost.hpp):
//               fp * distance + ff * progress + fh * heading, the weights of the Task; with
//               heading_lookahead > 0 the heading error is measured against the pure-pursuit
//               direction (towards the point heading_lookahead ahead on the segment's line).
//   smoothness  w_smooth * sum_h |a_h - a_{h-1}|^2 [(rev/s)^2]: penalises action changes, the
//               chattering that best-of-N picks from i.i.d. samples.
//   terminal    w_terminal_lateral * (distance of the last point to its segment) [m]
//             + w_terminal_remaining * (path length left after the last point) [m], the last
//               point's projection clamped to its segment (no credit beyond the segment's end;
//               with the candidate's own segment switching). A short horizon's cost then still
//               sees where the candidate ends relative to the whole path.
//   uncertainty w_uncertainty * sum_h spread(h) [m]: the ensemble members' disagreement on the
//               position change of each predicted step (EnsembleMotionModel, mean mode), so the
//               planner prefers actions the models agree on (mean + beta * spread). Needs a
//               model that measures spread; SamplingMpc refuses the weight otherwise.
// A term with weight 0 is not computed (its array stays 0).
#pragma once

#include <memory>
#include <vector>

#include "roachlab/planning/controller.hpp"
#include "roachlab/planning/cost.hpp"
#include "roachlab/planning/rollout.hpp"

namespace roachlab::planning {

struct CriticSettings {
  double heading_lookahead = 0.0;     // [m] pure-pursuit heading reference (0: the paper's)
  double w_smooth = 0.0;              // per (rev/s)^2 of action change
  double w_terminal_lateral = 0.0;    // per m of final lateral offset
  double w_terminal_remaining = 0.0;  // per m of path left after the last point
  double w_uncertainty = 0.0;         // per m of summed ensemble spread
};

// Throws std::invalid_argument for a negative or non-finite weight or lookahead.
void validate(const CriticSettings& settings);

// What every critic sees of one planning step.
struct CriticInput {
  const Task* task = nullptr;
  int start_segment = 0;                  // the robot's tracked segment
  const RolloutPoints* points = nullptr;  // candidates x P
  const ActionSet* actions = nullptr;     // H matrices 2 x candidates
  state::Action executing{};              // a_{-1}
};

class Critic {
 public:
  virtual ~Critic() = default;
  virtual const char* name() const = 0;
  // Adds its weighted cost of every candidate (rows of *in.points) to costs.total and writes its
  // unweighted values into its own arrays of `costs` (sized by the caller). Allocation-free.
  virtual void score(const CriticInput& in, CandidateCosts& costs) const = 0;
};

// The critics the settings switch on, in a fixed order (path first: it sets total).
class CriticSet {
 public:
  explicit CriticSet(const CriticSettings& settings);
  // costs.total = the sum of every critic's weighted term (resizes costs once if needed).
  void score(const CriticInput& in, CandidateCosts& costs) const;
  const std::vector<std::unique_ptr<Critic>>& critics() const { return critics_; }
  const CriticSettings& settings() const { return settings_; }

 private:
  CriticSettings settings_;
  std::vector<std::unique_ptr<Critic>> critics_;
};

}  // namespace roachlab::planning
