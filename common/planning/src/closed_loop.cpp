#include "roachlab/planning/closed_loop.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace roachlab::planning {

std::string to_string(StopReason reason, const InputLimits& limits) {
  switch (reason) {
    case StopReason::kNone:
      return "";
    case StopReason::kModeStop:
      return "mode stop";
    case StopReason::kNoPose:
      return "no pose yet";
    case StopReason::kPoseTooOld:
      return "pose older than " + std::to_string(std::lround(limits.max_pose_age_s * 1e3)) + " ms";
    case StopReason::kTrackingInvalid:
      return "mocap tracking invalid";
    case StopReason::kNoTelemetry:
      return "no telemetry yet";
    case StopReason::kTelemetryTooOld:
      return "telemetry too old";
    case StopReason::kStateNotAvailable:
      return "state not available";
    case StopReason::kWaitingForPath:
      return "waiting for a path";
    case StopReason::kPathFinished:
      return "path finished";
    case StopReason::kLeftArena:
      return "robot left the arena";
    case StopReason::kStepLimit:
      return "step limit";
    case StopReason::kShuttingDown:
      return "planner shutting down";
  }
  return "unknown stop reason";
}

bool is_input_fault(StopReason r) {
  return r == StopReason::kPoseTooOld || r == StopReason::kTrackingInvalid ||
         r == StopReason::kTelemetryTooOld || r == StopReason::kStateNotAvailable;
}

bool withholds_command(StopReason r, bool has_commanded) {
  return !has_commanded && (r == StopReason::kNoPose || r == StopReason::kNoTelemetry);
}

bool is_normal_stop(StopReason r) {
  return r == StopReason::kNone || r == StopReason::kModeStop || r == StopReason::kWaitingForPath ||
         r == StopReason::kPathFinished || r == StopReason::kStepLimit;
}

namespace {

bool positive_finite(double v) {
  return std::isfinite(v) && v > 0.0;
}

}  // namespace

StateInput::StateInput(InputLimits limits) : limits_(limits) {
  if (!positive_finite(limits_.max_pose_age_s) || !positive_finite(limits_.max_telemetry_age_s))
    throw std::invalid_argument("closed loop: input age limits must be finite and > 0");
}

void StateInput::reset() {
  assembler_.reset();
  have_previous_ = false;
}

AssembledState StateInput::update(const LoopInputs& in) {
  AssembledState a;
  // The order is the planner's: the first failing check names the stop. A non-finite age
  // (a broken clock) counts as too old.
  if (!in.pose)
    a.reason = StopReason::kNoPose;
  else if (!(in.pose_age_s <= limits_.max_pose_age_s))
    a.reason = StopReason::kPoseTooOld;
  else if (!in.pose->valid)
    a.reason = StopReason::kTrackingInvalid;
  else if (!in.telemetry)
    a.reason = StopReason::kNoTelemetry;
  else if (!(in.telemetry_age_s <= limits_.max_telemetry_age_s))
    a.reason = StopReason::kTelemetryTooOld;
  if (!a.ok()) {
    reset();
    return a;
  }
  const auto s = assembler_.update(*in.pose, *in.telemetry);
  if (!s) {  // the assembler has forgotten the previous samples itself
    have_previous_ = false;
    a.reason = StopReason::kStateNotAvailable;
    return a;
  }
  a.state = *s;
  a.pose = {(*s)[state::kX], (*s)[state::kY], state::yaw_of(*s)};
  a.rates_defined = have_previous_;
  have_previous_ = true;
  return a;
}

ClosedLoopStep::ClosedLoopStep(ClosedLoopSettings settings)
    : settings_(std::move(settings)), input_(settings_.inputs) {
  if (!(settings_.finish_tolerance >= 0.0) || !std::isfinite(settings_.finish_tolerance))
    throw std::invalid_argument("closed loop: finish tolerance must be finite and >= 0");
  if (!(settings_.arena_margin >= 0.0) || !std::isfinite(settings_.arena_margin))
    throw std::invalid_argument("closed loop: arena margin must be finite and >= 0");
  if (settings_.max_steps && *settings_.max_steps < 0)
    throw std::invalid_argument("closed loop: max_steps must be >= 0");
}

void ClosedLoopStep::set_task(Task task) {
  task_ = std::move(task);
  tracker_.emplace(task_->path, settings_.finish_tolerance);
  clear_executed();
  planned_ = 0;
  ended_ = false;
  last_ = StopReason::kNone;
}

void ClosedLoopStep::reset() {
  input_.reset();
  if (tracker_)
    tracker_->reset();
  clear_executed();
  planned_ = 0;
  ended_ = false;
  last_ = StopReason::kNone;
}

PathCostSummary ClosedLoopStep::executed_cost() const {
  return task_ ? cost_.summary(task_->weights) : PathCostSummary{};
}

void ClosedLoopStep::clear_executed() {
  executed_.clear();
  executed_count_ = 0;
  keep_every_ = 1;
  cost_ = ExecutedCost{};
}

void ClosedLoopStep::record_executed(const Pose2& pose) {
  if (task_)
    cost_.add(task_->path, pose);
  if (executed_count_ % keep_every_ == 0)
    executed_.push_back(pose);
  ++executed_count_;
  if (executed_.size() >= kExecutedKept) {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < executed_.size(); i += 2)
      executed_[kept++] = executed_[i];
    executed_.resize(kept);
    keep_every_ *= 2;
  }
}

LoopStep ClosedLoopStep::check(const AssembledState& a) {
  LoopStep r;
  r.state = a.state;
  r.pose = a.pose;
  if (!a.ok()) {
    r.reason = a.reason;
    r.segment = tracker_ ? tracker_->segment() : 0;
    last_ = r.reason;
    return r;
  }
  if (settings_.follow_path) {
    if (!tracker_) {
      r.reason = last_ = StopReason::kWaitingForPath;
      return r;
    }
    tracker_->update(a.pose.x, a.pose.y);
    r.finished = tracker_->finished();
  }
  r.segment = tracker_ ? tracker_->segment() : 0;
  r.off_arena =
      settings_.arena && off_arena(*settings_.arena, a.pose.x, a.pose.y, settings_.arena_margin);
  if (r.finished && settings_.stop_when_finished)
    r.reason = StopReason::kPathFinished;
  else if (r.off_arena)
    r.reason = StopReason::kLeftArena;
  else if (settings_.max_steps && planned_ >= *settings_.max_steps)
    r.reason = StopReason::kStepLimit;

  // Executed trajectory: planned poses, and the pose where a path-phase stop first fired.
  const bool first_of_stop = r.reason != last_;
  if (task_ && !ended_ && (r.plan() || first_of_stop))
    record_executed(a.pose);
  if (!ended_ && (r.reason == StopReason::kPathFinished || r.reason == StopReason::kStepLimit)) {
    ended_ = true;
    r.run_ended = true;
  }
  if (r.plan())
    ++planned_;
  last_ = r.reason;
  return r;
}

}  // namespace roachlab::planning
