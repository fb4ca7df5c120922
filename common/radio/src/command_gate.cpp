#include "roachlab/radio/command_gate.hpp"

#include <algorithm>
#include <cmath>

namespace roachlab::radio {

const char* rejection_name(Rejection r) {
  switch (r) {
    case Rejection::kNone:
      return "none";
    case Rejection::kOtherRobot:
      return "other_robot";
    case Rejection::kExpired:
      return "expired";
    case Rejection::kFromTheFuture:
      return "from_the_future";
    case Rejection::kNotFinite:
      return "not_finite";
    case Rejection::kOutOfOrder:
      return "out_of_order";
    case Rejection::kBadMode:
      return "bad_mode";
  }
  return "?";
}

Rejection CommandGate::offer(const roach::MotorCommand& c, std::int64_t wall_ns,
                             std::int64_t mono_ns, const std::string& writer_guid) {
  const std::string writer = writer_guid.empty() ? std::string(c.source()) : writer_guid;
  if (c.robot_id() != config_.robot_id)
    return Rejection::kOtherRobot;
  if (c.mode() != roach::DRIVE_STOP && c.mode() != roach::DRIVE_VELOCITY &&
      c.mode() != roach::DRIVE_PWM) {
    return Rejection::kBadMode;
  }
  if (!std::isfinite(c.left_rate_hz()) || !std::isfinite(c.right_rate_hz()) ||
      !std::isfinite(c.left_pwm()) || !std::isfinite(c.right_pwm())) {
    return Rejection::kNotFinite;
  }
  if (c.expiry_time_ns() <= wall_ns)
    return Rejection::kExpired;
  if (c.issue_time_ns() > wall_ns + config_.max_future_ns)
    return Rejection::kFromTheFuture;
  if (latest_ && latest_->writer == writer) {
    // Same writer: sequence numbers must increase (a restarted planner starts again from a
    // lower number but also a later issue time, which is accepted).
    const bool older_seq = c.sequence_number() <= latest_->command.sequence_number();
    const bool not_newer = c.issue_time_ns() <= latest_->command.issue_time_ns();
    if (older_seq && not_newer)
      return Rejection::kOutOfOrder;
  }
  latest_ = Accepted{c, mono_ns, writer};
  return Rejection::kNone;
}

void WriterTracker::saw(const std::string& writer, std::int64_t mono_ns) {
  // Writers silent for a minute are forgotten (every planner restart is a new writer).
  const std::int64_t forget = 60 * window_ns_;
  last_.erase(std::remove_if(last_.begin(), last_.end(),
                             [&](const auto& e) { return mono_ns - e.second > forget; }),
              last_.end());
  for (auto& [w, t] : last_)
    if (w == writer) {
      t = mono_ns;
      return;
    }
  last_.emplace_back(writer, mono_ns);
}

int WriterTracker::active(std::int64_t mono_ns) const {
  int n = 0;
  for (const auto& [w, t] : last_)
    if (mono_ns - t < window_ns_)
      ++n;
  return n;
}

Decision CommandGate::decide(std::int64_t wall_ns, std::int64_t mono_ns) const {
  Decision d;
  if (!latest_) {
    d.reason = "no command received";
    return d;
  }
  const auto& c = latest_->command;
  d.sequence = c.sequence_number();
  d.input_time_ns = c.input_time_ns();
  if (c.mode() == roach::DRIVE_STOP) {
    // Stopped is already the safe state: a stop never expires into anything else.
    d.action = Action::kStop;
    d.mode = roach::DRIVE_STOP;
    d.reason = "planner commanded stop";
    return d;
  }
  const std::int64_t silence = mono_ns - latest_->received_mono_ns;
  if (silence > config_.timeout_ns) {
    d.reason = "no valid command for " + std::to_string(silence / 1'000'000) + " ms";
    return d;
  }
  if (wall_ns >= c.expiry_time_ns()) {
    d.reason = "command " + std::to_string(c.sequence_number()) + " expired";
    return d;
  }
  if (!writer_alive_) {
    d.reason = "planner writer lost liveliness";
    return d;
  }
  d.mode = c.mode();
  d.action = Action::kDrive;
  d.valid_until_mono_ns = std::min(latest_->received_mono_ns + config_.timeout_ns + 1,
                                   mono_ns + (c.expiry_time_ns() - wall_ns));
  const bool velocity = c.mode() == roach::DRIVE_VELOCITY;
  const double limit = velocity ? config_.max_rate_hz : config_.max_pwm;
  const double l = velocity ? c.left_rate_hz() : c.left_pwm();
  const double r = velocity ? c.right_rate_hz() : c.right_pwm();
  d.left = std::clamp(l, -limit, limit);
  d.right = std::clamp(r, -limit, limit);
  d.clamped = d.left != l || d.right != r;
  return d;
}

}  // namespace roachlab::radio
