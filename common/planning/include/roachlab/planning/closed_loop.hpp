// One closed-loop step, shared by the lockstep runner (run_closed_loop, the simulator) and the
// planner service (live topics), and its input stage shared with the recorder (`roachlab
// record`): the same input gating, state assembly, path tracking, arena and step-limit checks and
// stop reasons wherever a controller is driven. The callers keep only what differs: where the
// samples come from (simulator, DDS topics), timing, sending commands.
//
// Per control step:
//   1. gating (StateInput): the newest pose and telemetry with their ages at the tick; a missing
//      or too old sample, an untracked pose or a state that cannot be built stops the robot;
//   2. state assembly (state::StateAssembler): finite differences against the previous tick;
//      any stop at this stage resets the assembler (rates across a gap would not be "over the
//      last control step", the paper's definition), so the first state after a gap has zero
//      rates (AssembledState::rates_defined false);
//   3. tracking and checks (ClosedLoopStep::check): the task's PathTracker, finish, arena, step
//      limit; the executed trajectory of the current path, for the executed-path cost.
// No DDS, no clock, no process-level I/O: ages are given by the caller.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "roachlab/planning/controller.hpp"
#include "roachlab/planning/cost.hpp"
#include "roachlab/planning/paths.hpp"
#include "roachlab/state/state.hpp"

namespace roachlab::planning {

// Why a step does not plan. to_string() gives the text the planner publishes in
// PlannerStatus.stop_reason and its ServiceStatus error.
enum class StopReason {
  kNone,               // not stopped: plan from the state
  kModeStop,           // "mode stop": the stop controller was asked for
  kNoPose,             // "no pose yet"
  kPoseTooOld,         // "pose older than 200 ms" (the limit, InputLimits::max_pose_age_s)
  kTrackingInvalid,    // "mocap tracking invalid"
  kNoTelemetry,        // "no telemetry yet"
  kTelemetryTooOld,    // "telemetry too old"
  kStateNotAvailable,  // "state not available": non-finite pose or telemetry values
  kWaitingForPath,     // "waiting for a path"
  kPathFinished,       // "path finished"
  kLeftArena,          // "robot left the arena"
  kStepLimit,          // "step limit"
  kShuttingDown,       // "planner shutting down"
};

// Staleness limits of the inputs at a control tick. One struct for the planner and the recorder.
struct InputLimits {
  double max_pose_age_s = 0.2;
  double max_telemetry_age_s = 0.35;
};

// The text of a stop reason ("" for kNone). The pose limit is printed from `limits` in whole
// milliseconds: "pose older than 200 ms" with the defaults.
std::string to_string(StopReason reason, const InputLimits& limits = {});
// Stale, missing-in-the-middle or invalid inputs: a stop the controller did not choose
// (kPoseTooOld, kTrackingInvalid, kTelemetryTooOld, kStateNotAvailable).
bool is_input_fault(StopReason reason);
// A planner that has sent no command since it started writes none while it waits for its first
// pose and telemetry (kNoPose, kNoTelemetry): on the EXCLUSIVE command topic a newcomer's stop
// would take over from a hot standby that is driving and halt the legs, and a lone planner
// leaves the gateway's failsafe in charge (it stops the legs 250 ms after the last command).
// Every other stop is written.
bool withholds_command(StopReason reason, bool has_commanded);
// Stopped as normal operation (kNone, kModeStop, kWaitingForPath, kPathFinished, kStepLimit);
// the others are safety stops (the planner reports DEGRADED).
bool is_normal_stop(StopReason reason);

// The newest samples at a control tick and their ages then [s] (tick time minus the sample's
// time on the same clock). Nothing: no sample received yet. PoseSample::valid is the mocap
// tracking flag.
struct LoopInputs {
  std::optional<state::PoseSample> pose;
  double pose_age_s = 0.0;
  std::optional<state::TelemetrySample> telemetry;
  double telemetry_age_s = 0.0;
};

struct AssembledState {
  StopReason reason = StopReason::kNone;  // kNone: `state` holds the state of this tick
  state::State state{};
  Pose2 pose{};                // x, y, yaw of `state`
  bool rates_defined = false;  // velocities and crank rates are differences over the last tick
  bool ok() const { return reason == StopReason::kNone; }
};

// Gating + state assembly (steps 1-2 above). The recorder uses it alone, the ClosedLoopStep
// inside; fed the same samples they build the same states.
class StateInput {
 public:
  // Throws std::invalid_argument for limits that are not finite and > 0.
  explicit StateInput(InputLimits limits = {});
  AssembledState update(const LoopInputs& in);
  void reset();  // forget the previous tick (a new run)
  const InputLimits& limits() const { return limits_; }

 private:
  InputLimits limits_;
  state::StateAssembler assembler_;
  bool have_previous_ = false;
};

struct ClosedLoopSettings {
  InputLimits inputs{};
  // false (exploration): no path is needed or tracked; the arena and step limit still apply.
  bool follow_path = true;
  double finish_tolerance = 0.1;  // PathTracker: within this of the last waypoint [m]
  bool stop_when_finished = true;
  std::optional<ArenaBounds> arena;  // stop when the robot leaves it (shrunk by arena_margin)
  double arena_margin = 0.0;
  // Stop after this many planned steps on the current path (since the start without a path);
  // nothing: no limit.
  std::optional<int> max_steps;
};

struct LoopStep {
  StopReason reason = StopReason::kNone;  // kNone: plan from `state` on `segment`
  state::State state{};
  Pose2 pose{};
  int segment = 0;         // tracked segment of the task's path (0 without one)
  bool finished = false;   // the path is finished (also when stop_when_finished is false)
  bool off_arena = false;  // outside the arena (also when another reason came first)
  // This step ended the run on the current path (finished or step limit, once per path): the
  // executed trajectory is complete.
  bool run_ended = false;
  bool plan() const { return reason == StopReason::kNone; }
};

// The per-step library code of every closed loop (steps 1-3 above). The task is set by the
// caller (the planner anchors relative paths at the first assembled pose, so assemble() and
// check() are separate calls; step() does both).
//
// Executed trajectory: the pose of every step that plans on the current path, plus the pose at
// which a path-phase stop (finished, step limit, left the arena) fired first; nothing after the
// run ended. The runner's trajectory (one pose per state, the last included) is this list.
class ClosedLoopStep {
 public:
  // Throws std::invalid_argument for bad settings (limits, tolerance, margin, max_steps < 0).
  explicit ClosedLoopStep(ClosedLoopSettings settings = {});

  AssembledState assemble(const LoopInputs& in) { return input_.update(in); }
  LoopStep check(const AssembledState& assembled);
  LoopStep step(const LoopInputs& in) { return check(assemble(in)); }

  // A new path: a fresh tracker, the executed trajectory and the planned-step count cleared.
  void set_task(Task task);
  const Task* task() const { return task_ ? &*task_ : nullptr; }
  const PathTracker* tracker() const { return tracker_ ? &*tracker_ : nullptr; }
  // Resets the inputs and the progress on the task (the task stays).
  void reset();

  // The executed trajectory, for plots: every pose up to kExecutedKept, then thinned (every
  // second pose dropped each time it fills, the shape kept), so a run of any length holds a
  // bounded record. executed_count() counts every pose; the cost is summed over all of them.
  const std::vector<Pose2>& executed() const { return executed_; }
  std::size_t executed_count() const { return executed_count_; }
  static constexpr std::size_t kExecutedKept = 20000;
  // The paper's cost of the executed trajectory against the task (zero points without a task).
  PathCostSummary executed_cost() const;
  int planned_steps() const { return planned_; }
  // Following a path that has started and not ended: an input fault now interrupts the run.
  bool run_in_progress() const { return task_ && executed_count_ > 0 && !ended_; }
  bool run_ended() const { return ended_; }
  const ClosedLoopSettings& settings() const { return settings_; }

 private:
  ClosedLoopSettings settings_;
  StateInput input_;
  std::optional<Task> task_;
  std::optional<PathTracker> tracker_;
  void record_executed(const Pose2& pose);
  void clear_executed();

  std::vector<Pose2> executed_;
  std::size_t executed_count_ = 0, keep_every_ = 1;
  ExecutedCost cost_;
  int planned_ = 0;
  bool ended_ = false;
  StopReason last_ = StopReason::kNone;
};

}  // namespace roachlab::planning
