// The radio gateway's safety logic, as a pure class: which command (if any) may be sent to the
// robot right now. The robot's firmware keeps running its last setpoint forever, so the gateway
// must actively send zero when the planner goes quiet, its command expires, or its writer loses
// liveliness. Nothing here does I/O; times are passed in.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "roach.h"

namespace roachlab::radio {

struct GateSettings {
  std::uint16_t robot_id = 0x0001;        // commands for other robots are ignored (not an error)
  std::int64_t timeout_ns = 250'000'000;  // no valid command for this long -> failsafe
  double max_rate_hz = 12.0;              // |setpoint| clamp, rev/s (paper range up to ~12 Hz)
  double max_pwm = 0.95;                  // |duty| clamp, fraction of full scale (3800/4000)
  std::int64_t max_future_ns = 1'000'000'000;  // issue time further ahead = clock problem
};

enum class Action {
  kDrive,     // send the setpoints / duty below
  kFailsafe,  // send zero velocity (motors on, legs stopped) and report `reason`
  kStop,      // send PID_STOP_MOTORS (the planner asked for DRIVE_STOP)
};

struct Decision {
  Action action = Action::kFailsafe;
  roach::DriveMode mode = roach::DRIVE_STOP;
  double left = 0.0;  // rev/s (velocity) or duty fraction (PWM)
  double right = 0.0;
  bool clamped = false;
  std::uint32_t sequence = 0;
  std::int64_t input_time_ns = 0;  // the command's input time (its newest pose), 0 if unknown
  std::string reason;              // why a failsafe or stop, "" when driving
  // kDrive only: the monotonic time at which this decision turns into a failsafe if nothing new
  // arrives (the earlier of the timeout and the command's expiry). Wake up then.
  std::int64_t valid_until_mono_ns = 0;
};

// Why a command was refused by offer().
enum class Rejection {
  kNone,
  kOtherRobot,
  kExpired,
  kFromTheFuture,
  kNotFinite,
  kOutOfOrder,
  kBadMode
};
const char* rejection_name(Rejection r);

// Which command writers are delivering: the gateway's view of "one owner of the command topic".
// More than one writer within the window means ownership is not holding (a writer of equal
// strength, a reader without EXCLUSIVE ownership): the gateway raises a health alarm.
class WriterTracker {
 public:
  explicit WriterTracker(std::int64_t window_ns = 1'000'000'000) : window_ns_(window_ns) {}
  void saw(const std::string& writer, std::int64_t mono_ns);
  // Writers heard from in (mono_ns - window, mono_ns].
  int active(std::int64_t mono_ns) const;
  // Writers ever heard from.
  std::size_t total() const { return last_.size(); }

 private:
  std::int64_t window_ns_;
  std::vector<std::pair<std::string, std::int64_t>> last_;  // few writers: a flat list
};

class CommandGate {
 public:
  explicit CommandGate(GateSettings config = {}) : config_(config) {}

  // A command arrived. `wall_ns`: host wall clock (for the command's issue/expiry times);
  // `mono_ns`: monotonic receive time (for the timeout); `writer`: the DDS writer it came from
  // (its GUID; empty: the command's self-declared `source`). Returns why it was refused, if it
  // was. Commands of one writer must be newer than its last (sequence or issue time); a command of
  // another writer is not ordered against them: which writer's commands arrive is DDS's
  // EXCLUSIVE ownership (the strongest live planner), and ordering by a self-declared issue time
  // let a writer with a clock 0.9 s ahead lock the planner out (issue 18).
  Rejection offer(const roach::MotorCommand& command, std::int64_t wall_ns, std::int64_t mono_ns,
                  const std::string& writer = {});

  // The planner's writer liveliness (from the DDS reader's liveliness events).
  void set_writer_alive(bool alive) { writer_alive_ = alive; }

  // What to send now.
  Decision decide(std::int64_t wall_ns, std::int64_t mono_ns) const;

  // Forget the last command (e.g. after the radio link was re-established).
  void reset() { latest_.reset(); }

  const GateSettings& config() const { return config_; }

 private:
  struct Accepted {
    roach::MotorCommand command;
    std::int64_t received_mono_ns;
    std::string writer;
  };
  GateSettings config_;
  std::optional<Accepted> latest_;
  bool writer_alive_ = true;
};

}  // namespace roachlab::radio
