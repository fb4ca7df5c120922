// Samplers: how a sampling planner chooses the action sequences it rolls out (Nav2 MPPI's
// optimizer role, MuJoCo MPC's planner role; the rollout engine and the critics are shared).
//
// One planning step is
//   begin_step(executing)                       warm start: shift the previous plan by one step
//   for it in [0, iterations()):
//     sample(it, actions)                       fill the candidates' free actions
//     (the planner rolls them out and scores them)
//     update(it, actions, costs, rolled)        refit from the costs of the first `rolled`
//   plan(actions, costs, rolled, sequence)      the H actions to execute (first one is sent)
//
// Samplers are seeded and deterministic: the same inputs and seed give the same candidates on
// every platform (SplitMix64, Box-Muller normals). reset() restarts the generator and forgets the
// warm start. All buffers are sized in the constructor: nothing allocates per step.
//
//   rs    random shooting (the paper): each action uniform per side within the bounds, i.i.d.;
//         the cheapest candidate wins.
//   cem   cross-entropy method: a Gaussian per step over (speed, turn) or (left, right) (noise
//         optionally correlated along the horizon, as MPPI's), refit to
//         the `elites` cheapest candidates each iteration (smoothed by alpha), warm-started from
//         the previous step's mean shifted one step; candidate 0 is the mean itself; the
//         cheapest candidate seen in the step wins.
//   mppi  model-predictive path integral: a nominal sequence plus Gaussian noise that is
//         correlated along the horizon (AR(1), coefficient `correlation`) on (speed, turn) or
//         (left, right); the nominal becomes the exponentially weighted mean of the candidates,
//         w_i = exp(-(c_i - c_min) / temperature); warm-started by shifting; candidate 0 is the
//         nominal; the plan is the final nominal.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "roachlab/planning/controller.hpp"
#include "roachlab/planning/rollout.hpp"

namespace roachlab::planning {

// Small portable generator (SplitMix64): the same samples on every platform and library.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed = 1) : state_(seed) {}
  std::uint64_t next();
  double uniform();  // [0, 1), 53 random bits
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal();  // standard normal (Box-Muller, both values used)

 private:
  std::uint64_t state_;
  double spare_ = 0.0;
  bool have_spare_ = false;
};

// The space a Gaussian sampler draws in: the legs' rates, or speed = (left + right) / 2 and
// turn = (right - left) / 2 (> 0 turns left), where noise on turn alone steers without slowing.
enum class ActionSpace { kLeftRight, kSpeedTurn };

struct CemSettings {
  int iterations = 4;          // sample / refit rounds per step
  int elites = 25;             // refit on this many cheapest candidates of each iteration
  double alpha = 0.1;          // new = alpha old + (1 - alpha) elite statistics
  double init_sd_speed = 2.0;  // [rev/s] sd of the first step's Gaussian, speed or left
  double init_sd_turn = 2.0;   // [rev/s] turn or right
  double min_sd = 0.2;         // [rev/s] floor of every sd
  double correlation = 0.0;    // AR(1) coefficient of the noise along the horizon, [0, 1)
  ActionSpace space = ActionSpace::kSpeedTurn;
};

struct MppiSettings {
  int iterations = 1;
  double temperature = 1.0;  // lambda, in cost units
  double sd_speed = 1.5;     // [rev/s] noise sd, speed or left
  double sd_turn = 1.5;      // [rev/s] turn or right
  double correlation = 0.5;  // AR(1) coefficient of the noise along the horizon, [0, 1)
  ActionSpace space = ActionSpace::kSpeedTurn;
};

// What a sampler needs to know of the problem.
struct SamplerShape {
  Eigen::Index samples = 500;  // candidates per iteration
  int horizon = 4;             // free actions per candidate
  ActionBounds left{}, right{};
  std::uint64_t seed = 1;
};

class Sampler {
 public:
  virtual ~Sampler() = default;
  virtual const char* name() const = 0;
  virtual int iterations() const { return 1; }
  virtual void reset() = 0;
  virtual void begin_step(const state::Action& executing) = 0;
  // Fills columns [0, samples) of `actions` (H matrices of 2 x samples) for iteration `it`.
  virtual void sample(int it, ActionSet& actions) = 0;
  // Candidates [0, rolled) were rolled out and scored (costs[i] finite); the rest were not.
  virtual void update(int it, const ActionSet& actions, const Eigen::ArrayXd& costs,
                      Eigen::Index rolled) = 0;
  // The sequence to execute (H actions). Returns the index of the candidate of the last
  // iteration it equals, or -1 when it is not one of them (the planner then rolls it out alone).
  virtual Eigen::Index plan(const ActionSet& actions, const Eigen::ArrayXd& costs,
                            Eigen::Index rolled, std::vector<state::Action>& sequence) = 0;
};

// Random shooting (the paper's sampler).
std::unique_ptr<Sampler> make_random_shooting(const SamplerShape& shape);
// Throws std::invalid_argument for bad settings (iterations < 1, elites outside [1, samples],
// alpha outside [0, 1), sd not finite and > 0, ...).
std::unique_ptr<Sampler> make_cem(const SamplerShape& shape, const CemSettings& settings);
std::unique_ptr<Sampler> make_mppi(const SamplerShape& shape, const MppiSettings& settings);

void validate(const CemSettings& settings, Eigen::Index samples);
void validate(const MppiSettings& settings);

// Exponential MPPI weights of costs[0, n): w_i = exp(-(c_i - min) / temperature), normalised to
// sum 1 (written into weights[0, n)). Exposed for tests.
void mppi_weights(const Eigen::ArrayXd& costs, Eigen::Index n, double temperature,
                  Eigen::ArrayXd& weights);

}  // namespace roachlab::planning
