// Lockstep random-policy data collection in the simulator (the paper's "Data" procedure,
// ../shared/reference/method.md).
//
// Per rollout: the simulator is reset with a per-rollout seed at a random start pose (x, y
// uniform in the disc of radius start_radius around the arena centre, yaw uniform), then for
// step = 0 .. steps-1 at t = 0.1 step:
//   1. the state is assembled exactly as the live system does it: pose = ground-truth position and
//      quaternion (what the mocap publishes), telemetry = the robot's raw reply converted with the
//      live scales (cranks counts -> rad, unwrapped; gyro 16.4 LSB per deg/s; bemf 3.3/1024 and
//      battery 4.2/930 V per count, the radio gateway's defaults; crank rates over the robot
//      clock), fed to roachlab::state::StateAssembler. Step 0 differences against a sample taken
//      one control period earlier at rest, so its velocities are the true zero;
//   2. the random policy picks a(t) from s(t); the setpoints are sent as counts per ms
//      (round(rev/s x 65.536)) and the simulator advances 0.1 s.
// Each row records t, s(t), a(t), the terrain under the body (label = roachlab::sim::Terrain,
// matching default_terrain_names()) and the rollout's features (from the callback, once per
// rollout at its start, or none).
//
// Rollouts run on `threads` threads, one Simulator each. Every rollout's seed and start depend
// only on (seed, rollout index), so the result is the same for any thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "roachlab/data/dataset.hpp"
#include "roachlab/planning/runner.hpp"
#include "roachlab/sim/simulator.hpp"

namespace roachlab::data {

// The paper code's random policy: inside a circle each side's setpoint is uniform in
// [min, max] every step; outside it a heuristic steers back toward the centre: to turn left the
// left side is uniform in [min, min + band] and the right in [max - band, max] (mirrored to turn
// right), band = 100 counts/ms = 100 / 65.536 rev/s.
struct RandomPolicySettings {
  double min_rev_s = 131.0 / 65.536;  // 2 Hz: the lab's later setpoint range (2-9 Hz)
  double max_rev_s = 590.0 / 65.536;  // 9 Hz
  double circle_radius = 0.8;         // [m]
  double centre_x = 0.0, centre_y = 0.0;
  double turn_band_rev_s = 100.0 / 65.536;
};

class RandomPolicy {
 public:
  explicit RandomPolicy(const RandomPolicySettings& settings, std::uint64_t seed);
  // The action for state s; `steering` (optional) tells whether the heuristic was used
  // (-1 = turning right, +1 = turning left, 0 = uniform inside the circle).
  state::Action next(const state::State& s, int* steering = nullptr);
  const RandomPolicySettings& settings() const { return settings_; }

 private:
  double uniform(double lo, double hi);
  RandomPolicySettings settings_;
  std::mt19937_64 rng_;
};

// Context handed to the feature callback at the start of each rollout.
struct RolloutStart {
  int thread = 0;         // worker index: keep one FeaturePipeline per thread
  std::size_t index = 0;  // rollout index in this collection
  std::int32_t rollout_id = 0;
  const sim::Simulator* simulator = nullptr;  // at the start pose (e.g. to render a camera view)
};

// [s] The delay from sampling the state to the robot acting on the command decided from it, in
// the paper's lab as the real logs show it: with it the twin's crank response to the previous
// command (calibration cell c, lag b2) matches the real robot on all four terrains (0 ms:
// 0.31-0.68x of the real b2; 18 ms: 0.70-1.39x; docs/simulator.md). The live roachlab stack
// measures 17-24 ms (p50) for the same path.
inline constexpr double kLabCommandDelay = 0.018;

struct CollectionSettings {
  sim::SimSettings sim{};  // arena (terrain), robot, noise...
  RandomPolicySettings policy{};
  std::size_t rollouts = 200;
  int steps = 50;
  double control_period = 0.1;  // [s]
  // [s, 0 <= delay < control_period] The action decided from the state sampled at t reaches the
  // robot command_delay later (host computation, serial link, radio); until then the previous
  // action keeps running, as in the lab and in planning::RunnerSettings::command_delay. 0 = the
  // idealised lockstep (the command acts at the instant the state was sampled).
  double command_delay = kLabCommandDelay;
  double start_radius = 0.8;  // [m] start positions: uniform in this disc
  std::uint64_t seed = 1;
  std::int32_t first_rollout_id = 0;
  int threads = 2;
  // Features: feature_dim values per rollout from the callback (may be empty when 0).
  int feature_dim = 0;
  std::string feature_extractor;
  std::function<std::vector<float>(const RolloutStart&)> features;
  // Replay instead of the random policy (e.g. the real lab logs' command sequences,
  // read_lab_commands): when not empty, rollout i sends replay[i % replay.size()][step] at each
  // step and runs min(steps, that sequence's length) steps. The start pose and seed are drawn as
  // for the random policy.
  std::vector<std::vector<state::Action>> replay;
  // Called for each finished rollout (rows [begin, end) of the partial data set passed), under a
  // lock, in completion order: e.g. DatasetWriter::write_rollout for live recording.
  std::function<void(const Dataset& rollout)> on_rollout;
};

struct CollectionReport {
  std::size_t rollouts = 0;           // completed
  std::size_t diverged_rollouts = 0;  // physics blew up: dropped
  std::size_t steered_steps = 0;      // steps where the steer-back heuristic acted
  double wall_seconds = 0.0;
  double simulated_seconds = 0.0;
};

// Runs the collection; rows are ordered by rollout index. Throws std::invalid_argument for bad
// settings (and rethrows the first exception of a worker).
Dataset collect(const CollectionSettings& settings, CollectionReport* report = nullptr);

// On-policy data (issue 17): appends one closed-loop run (planning::run_closed_loop, e.g. the MPC
// following a path) to `ds` as rollout `rollout`: row t holds the state at step t and the action
// decided there (the one that acts during (t, t+1], as in collected and recorded data), at time t
// x control_period, on terrain `terrain_label`; the final state's row gets the action {0, 0} (the
// motors are stopped after a run). Throws std::invalid_argument when the run has no states or
// its actions do not match its states, or the rollout id is already in ds.
void append_run(Dataset& ds, const planning::RunResult& run, std::int32_t rollout,
                std::int32_t terrain_label, double control_period = 0.1);

// The telemetry -> TelemetrySample conversion used above: the planner's, so that collected
// states and planned-on states are built the same way (unwraps the 32-bit crank counters).
using TelemetryToSample = planning::SimTelemetryConverter;

}  // namespace roachlab::data
