// Lockstep closed loop: a Controller drives the MuJoCo Simulator at the control rate (10 Hz) on a
// Task, with the state assembled exactly as the live system assembles it (StateAssembler):
//   pose       <- ground-truth position + quaternion (the motion-capture role);
//   cranks     <- telemetry crank counts (65536 per revolution);
//   gyro       <- telemetry raw / 16.4 LSB per deg/s, in rad/s;
//   bemf, vbat <- telemetry raw x the radio gateway's default scales (3.3/1024 V and 4.2/930 V
//                 per count, roachlab_radio TelemetryScales).
// Setpoints go to the firmware in crank counts per ms (rev/s x 65.536). This is what the
// evaluation and the demo use. No wall clock: simulated time advances only in the loop.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/planning/closed_loop.hpp"
#include "roachlab/planning/controller.hpp"
#include "roachlab/planning/cost.hpp"
#include "roachlab/sim/simulator.hpp"
#include "roachlab/state/state.hpp"

namespace roachlab::planning {

struct SensorScales {
  double gyro_lsb_per_deg_s = roachlab::kGyroLsbPerDegS;
  double bemf_v_per_count = roachlab::kBemfVoltsPerCount;
  double battery_v_per_count = roachlab::kBatteryVoltsPerCount;
};

struct RunSettings {
  sim::StartState start{};      // the robot's start pose (build the task's path from the same)
  std::uint64_t sim_seed = 1;   // Simulator::reset seed (terrain variation, sensor noise)
  int max_steps = 200;          // control steps at most
  double control_period = 0.1;  // [s]
  // Control periods with the motors stopped after the reset, seen by the StateAssembler but not
  // recorded, so that the first recorded state has defined finite-difference rates (as the
  // data collection in the simulator does: a reference sample at rest, then 0.1 s stopped).
  int settle_steps = 1;
  // One-step command latency, as on the real system: the action decided at step t takes
  // effect at step t + 1 (during [t, t+1) the robot runs the action decided at t - 1).
  bool command_latency = false;
  // A fractional delay instead [s, 0 <= delay < control_period; ignored with command_latency]:
  // the previous action keeps running for `command_delay` after each decision, then the new
  // one takes over, as on the live system (mocap frame -> command bytes at the radio, ~10-30 ms,
  // plus the radio's own latency).
  double command_delay = 0.0;
  // The telemetry in each state is the robot's reply to the previous command (sampled when that
  // command arrived, ~0.1 s old), as over the radio when the gateway exchanges only once per
  // command; false: telemetry sampled at the decision, as the data collection does.
  bool telemetry_from_last_command = false;
  double finish_tolerance = 0.1;  // PathTracker: within this of the last waypoint [m]
  bool stop_when_finished = true;
  std::optional<ArenaBounds> arena;  // stop when the robot leaves it (shrunk by arena_margin)
  double arena_margin = 0.0;
  learning::Vector conditioning;  // passed to the controller every step (constant per run)
  // When set, called before every planning step with the simulator at the decision instant: it
  // may rewrite the conditioning the controller sees, as the live planner takes the newest
  // vision features (e.g. the camera's view ahead where the terrain changes during a run).
  std::function<void(const sim::Simulator&, int step, learning::Vector& conditioning)>
      update_conditioning;
  SensorScales scales{};
};

struct RunResult {
  // One entry per control step, the final state included (states.size() = steps + 1).
  std::vector<state::State> states;
  std::vector<Pose2> trajectory;  // x, y, yaw of states
  std::vector<int> segments;      // tracked segment at each state
  // One entry per step taken: the action decided and the action the robot ran in [t, t+1).
  std::vector<state::Action> actions;
  std::vector<state::Action> applied;
  std::vector<double> planning_seconds;  // time in Controller::act per step
  PathCostSummary cost;                  // the paper's Eqn. 1 on the executed trajectory
  int steps = 0;
  bool finished = false;  // reached the end of the path
  bool left_arena = false;
  bool diverged = false;  // the physics reported a blow-up
  // Why the loop ended: kPathFinished, kLeftArena or kStepLimit; kNone when it ended because
  // the physics diverged (kStateNotAvailable if its pose was not finite: no final state then).
  StopReason stop_reason = StopReason::kNone;
};

// Resets the simulator (settings.sim_seed, settings.start) and the controller, then runs until
// the path is finished (if stop_when_finished), the robot leaves the arena, or max_steps.
// Stops the motors at the end. Each step is a ClosedLoopStep (closed_loop.hpp), the planner
// service's per-step code, fed the simulator's samples with age 0.
RunResult run_closed_loop(sim::Simulator& sim, Controller& controller, const Task& task,
                          const RunSettings& settings = {});

// The ClosedLoopStep settings of a run (finish, arena, step limit; input limits default).
ClosedLoopSettings closed_loop_settings(const RunSettings& settings);

// The live system's conversions, exposed for tools and tests.
state::PoseSample pose_from_ground_truth(const sim::GroundTruth& truth);
state::TelemetrySample telemetry_from_robot(const sim::RobotTelemetry& raw,
                                            const SensorScales& scales = {});
// The simulator's raw telemetry -> TelemetrySample across a run: unwraps the 32-bit crank
// counters between calls (telemetry_from_robot converts one sample on its own). The runner and the
// data collection both use it, so training states and planning states are built the same way.
class SimTelemetryConverter {
 public:
  explicit SimTelemetryConverter(SensorScales scales = {}) : scales_(scales) {}
  state::TelemetrySample convert(const sim::RobotTelemetry& raw);
  void reset() { have_last_ = false; }

 private:
  SensorScales scales_;
  bool have_last_ = false;
  std::int32_t last_l_ = 0, last_r_ = 0;
  std::int64_t unwrapped_l_ = 0, unwrapped_r_ = 0;
};
// rev/s -> firmware setpoint (crank counts per ms), rounded.
std::int32_t setpoint_counts_per_ms(double rev_per_s);
// The arena rectangle of a simulator arena configuration.
ArenaBounds arena_bounds(const sim::ArenaSettings& arena);
// Start pose of a simulator start state.
inline Pose2 to_pose(const sim::StartState& s) {
  return {s.x, s.y, s.yaw};
}

}  // namespace roachlab::planning
