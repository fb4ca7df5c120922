// Live topics -> closed-loop inputs, once for every consumer: the planner service and the
// recorder (`roachlab record`) convert RigidBodyPose and RobotTelemetry samples here, gate them
// with the same planning::InputLimits and assemble states with the same planning::StateInput, so
// recorded data and live planning see identical states for the same samples.
//
// Time bases (docs/planner.md, "Closed loop"):
//   pose       t = receive_time_ns, the host clock of the receiving host (the mocap frames'
//              spacing; both consumers always used it);
//   telemetry  t = robot_time_us, the robot's own clock, unwrapped across its 2^32 us wrap
//              (71.6 min). The crank counts were sampled on that clock, so crank rates (state
//              values 19-20) are travel over the robot's sampling interval. The gateway's receive
//              time adds the radio's queueing and retry jitter (several ms against a 100 ms
//              step) to every interval, and a repeated reply would look like a new sample.
//   ages       pose: now - receive_time_ns; telemetry: now - gateway_receive_time_ns (the host
//              clock: the robot's clock is not comparable with the host's).
// No DDS endpoints and no process-level I/O: the types only (roachlab_idl).
#pragma once

#include <cstdint>
#include <optional>

#include "roach.h"
#include "roachlab/planning/closed_loop.hpp"
#include "roachlab/state/state.hpp"

namespace roachlab::topic_inputs {

// The robot's 32-bit microsecond clock -> continuous seconds. Consecutive readings differ by
// their signed 32-bit difference, so a wrap of the counter moves time forward by the true
// interval, and a clock that restarts (robot reboot) moves it back: a negative interval, over
// which the assembler computes no rate.
class RobotClock {
 public:
  double seconds(std::uint32_t time_us);
  void reset() { have_last_ = false; }

 private:
  bool have_last_ = false;
  std::uint32_t last_us_ = 0;
  std::int64_t unwrapped_us_ = 0;
};

class TopicSampleConverter {
 public:
  // The pose in the state's units; valid = tracking_valid, t = receive_time_ns [s].
  static state::PoseSample pose(const roach::RigidBodyPose& p);
  // The telemetry in the state's units; t = the unwrapped robot clock [s]. Stateful (the clock):
  // feed the samples of one robot in order (the same sample twice is fine).
  state::TelemetrySample telemetry(const roach::RobotTelemetry& t);
  // The newest samples at a tick `now_ns` (host clock) -> inputs with their ages.
  planning::LoopInputs inputs(const std::optional<roach::RigidBodyPose>& pose,
                              const std::optional<roach::RobotTelemetry>& telemetry,
                              std::int64_t now_ns);
  void reset() { clock_.reset(); }

 private:
  RobotClock clock_;
};

// What the recorder does with one tick.
enum class RecordAction {
  kRow,   // write `state` and `command` as the next row of the open rollout
  kSeed,  // the first state after a start or a gap: it only seeds the finite differences
  kSkip,  // inputs missing, stale or invalid: close the open rollout
};

struct RecorderTick {
  RecordAction action = RecordAction::kSkip;
  planning::StopReason reason = planning::StopReason::kNone;  // why the inputs were not usable
  bool features_missing = false;  // kSkip because the features were missing or of another size
  state::State state{};
  state::Action command{0.0, 0.0};  // the command being executed now [rev/s] (zero if none)
};

// The recorder's per-tick logic: the planner's input gating and state assembly (the same
// InputLimits and StateInput), plus what only the recorder needs (features of a given size, the
// first state after a gap dropped, the executed command).
class RecorderStep {
 public:
  // feature_dim > 0: a tick needs TerrainFeatures with exactly that many values.
  explicit RecorderStep(planning::InputLimits limits = {}, int feature_dim = 0);
  RecorderTick update(const std::optional<roach::RigidBodyPose>& pose,
                      const std::optional<roach::RobotTelemetry>& telemetry,
                      const std::optional<roach::TerrainFeatures>& features,
                      const std::optional<roach::MotorCommand>& command, std::int64_t now_ns);
  const planning::InputLimits& limits() const { return input_.limits(); }

 private:
  TopicSampleConverter converter_;
  planning::StateInput input_;
  int feature_dim_;
};

// The action a MotorCommand makes the robot execute at `now_ns`: its rates in velocity mode
// before its expiry, zero otherwise (stop mode, expired, none).
state::Action executed_action(const std::optional<roach::MotorCommand>& command,
                              std::int64_t now_ns);

}  // namespace roachlab::topic_inputs
