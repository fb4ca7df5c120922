#include "gateway_node.hpp"

#include <unistd.h>

#include <algorithm>
#include <variant>
#include <vector>

#include "roachlab/core/log.hpp"
#include "roachlab/core/time.hpp"
#include "roachlab/protocol/robot_payload.hpp"

namespace roachlab::radio_gateway_service {

namespace units = protocol::robot::units;
using Clock = std::chrono::steady_clock;

GatewayNode::GatewayNode(runtime::ServiceApp& app, dds::Participant& participant,
                         GatewaySettings config)
    : app_(app),
      config_(std::move(config)),
      status_(participant, runtime::local_host_name(), static_cast<std::uint32_t>(getpid())),
      converter_(config_.scales),
      gate_(config_.gate),
      commands_received_(status_.counter("commands_received")),
      commands_rejected_(status_.counter("commands_rejected")),
      failsafe_entries_(status_.counter("failsafe_entries")),
      telemetry_published_(status_.counter("telemetry_published")),
      reconnects_(status_.counter("reconnects")),
      clamped_(status_.counter("setpoints_clamped")) {
  participant.set_event_callback([this](const dds::Event& e) { on_event(e); });
  telemetry_writer_ = participant.create_writer(dds::topics::kRobotTelemetry);
  command_reader_ = participant.create_reader(
      dds::topics::kMotorCommand, [this](const roach::MotorCommand& c, const dds::SampleMeta& m) {
        on_command(c, m.writer_guid);
      });
}

void GatewayNode::on_command(const roach::MotorCommand& command, const std::string& writer) {
  ++commands_received_;
  radio::Rejection why;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::int64_t mono = mono_now_ns();
    if (command.robot_id() == config_.gate.robot_id)
      writers_.saw(writer, mono);
    why = gate_.offer(command, wall_now_ns(), mono, writer);
    if (why == radio::Rejection::kNone)
      new_command_ = true;
  }
  if (why == radio::Rejection::kOtherRobot)
    return;  // another gateway's robot: not ours
  if (why != radio::Rejection::kNone) {
    ++commands_rejected_;
    status_.counter(std::string("rejected_") + radio::rejection_name(why)) += 1;
    log::debug("command ", command.sequence_number(), " rejected: ", radio::rejection_name(why));
    return;
  }
  wake_.notify_one();
}

void GatewayNode::set_running(const std::string& detail) {
  int active = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    active = writers_.active(mono_now_ns());
  }
  if (active > 1) {
    status_.set_state(roach::SERVICE_DEGRADED,
                      std::to_string(active) +
                          " writers deliver roach/motor_command (one owner expected: check "
                          "--ownership-strength and who else writes)");
    return;
  }
  status_.set_state(roach::SERVICE_RUNNING, detail);
}

void GatewayNode::on_event(const dds::Event& e) {
  if (e.topic != dds::topics::kMotorCommand.name || e.is_writer) {
    if (e.kind == dds::EventKind::kIncompatibleQos)
      log::warn(e.topic, ": ", e.detail);
    return;
  }
  if (e.kind == dds::EventKind::kLivelinessLost || e.kind == dds::EventKind::kLivelinessRecovered) {
    const bool alive = command_reader_ && command_reader_->counters().alive_writers.load() > 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      gate_.set_writer_alive(alive);
    }
    log::info("planner writer ", alive ? "alive" : "lost liveliness");
    wake_.notify_one();
  }
}

bool GatewayNode::stop_robot_at_start(const GatewaySettings& config) {
  try {
    io::SerialPort port(config.device, config.baud);
    radio::RobotLink link(port, config.link);
    link.stop_motors();
    return true;
  } catch (const std::exception& e) {
    log::warn("could not stop the robot at start-up (", e.what(), "); retrying with the link");
    return false;
  }
}

bool GatewayNode::connect_and_start(radio::RobotLink& link) {
  // Whatever the robot runs (the setpoint of a gateway that died) stops first: the firmware has
  // no watchdog, and the start-up exchanges below may take a while or fail.
  link.stop_motors();
  std::optional<std::string> version;
  for (int attempt = 0; attempt < 3 && !version && !app_.stop_requested(); ++attempt) {
    version = link.who_am_i();
  }
  if (!version) {
    status_.set_state(roach::SERVICE_DEGRADED,
                      "robot does not answer WHO_AM_I on " + config_.device);
    return false;
  }
  log::info("robot firmware: ", *version);
  if (!link.set_pid_gains()) {
    status_.set_state(roach::SERVICE_DEGRADED, "robot did not echo the PID gains");
    return false;
  }
  const auto before = link.zero_position();
  if (!before) {
    status_.set_state(roach::SERVICE_DEGRADED, "robot did not answer ZERO_POS");
    return false;
  }
  converter_.reset();
  link.start_motors();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    gate_.reset();  // a command from before the (re)connection is never executed
  }
  log::info("robot ready: gains ", config_.link.gains.kp, "/", config_.link.gains.ki, "/",
            config_.link.gains.kd, ", encoders zeroed (were ", before->left, ", ", before->right,
            ")");
  return true;
}

void GatewayNode::publish_telemetry(const radio::Reply& reply, Clock::time_point sent) {
  const auto* sample = std::get_if<protocol::robot::TelemetrySample>(&reply.payload.reply);
  if (sample == nullptr)
    return;
  const std::int64_t wall = wall_now_ns();
  const auto now = Clock::now();
  radio::TelemetryContext ctx;
  ctx.robot_id = config_.gate.robot_id;
  ctx.rssi_dbm = reply.rssi_dbm;
  ctx.receive_time_ns =
      wall - std::chrono::duration_cast<std::chrono::nanoseconds>(now - reply.received).count();
  ctx.command_send_time_ns =
      wall - std::chrono::duration_cast<std::chrono::nanoseconds>(now - sent).count();
  telemetry_writer_->write(converter_.convert(*sample, ctx));
  ++telemetry_published_;
}

void GatewayNode::record_loop_latency(const radio::Decision& d, const radio::RobotLink& link) {
  if (d.input_time_ns <= 0 || (measured_any_ && d.sequence == last_measured_sequence_))
    return;
  measured_any_ = true;
  last_measured_sequence_ = d.sequence;
  const auto since_write = std::chrono::steady_clock::now() - link.last_write();
  const std::int64_t written =
      wall_now_ns() - std::chrono::duration_cast<std::chrono::nanoseconds>(since_write).count();
  loop_latency_ms_.push_back((written - d.input_time_ns) * 1e-6);
  if (loop_latency_ms_.size() > 600)
    loop_latency_ms_.pop_front();
}

void GatewayNode::update_link_counters(const radio::RobotLink& link) {
  if (!loop_latency_ms_.empty()) {
    std::vector<double> sorted(loop_latency_ms_.begin(), loop_latency_ms_.end());
    std::sort(sorted.begin(), sorted.end());
    auto at = [&](double q) {
      return static_cast<std::uint64_t>(std::max(
          0.0,
          sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(q * sorted.size()))] * 1000));
    };
    status_.set("loop_latency_us_p50", at(0.5));
    status_.set("loop_latency_us_p99", at(0.99));
    status_.set("loop_latency_samples", sorted.size());
  }
  if (command_reader_) {
    status_.set("command_deadline_misses", command_reader_->counters().deadline_missed.load());
    status_.set("command_writers_matched",
                static_cast<std::uint64_t>(
                    std::max(0, command_reader_->counters().current_matches.load())));
    std::lock_guard<std::mutex> lock(mutex_);
    status_.set("command_writers_active",
                static_cast<std::uint64_t>(writers_.active(mono_now_ns())));
  }
  const auto s = link.stats();
  status_.set("frames_ok", s.frames_ok);
  status_.set("checksum_errors", s.checksum_errors);
  status_.set("truncated_frames", s.truncated_frames);
  status_.set("bad_length_frames", s.oversize_length);
  status_.set("escape_errors", s.escape_errors);
  status_.set("bytes_discarded", s.bytes_discarded);
  status_.set("replies_ok", s.replies_ok);
  status_.set("reply_timeouts", s.reply_timeouts);
  status_.set("unexpected_type", s.unexpected_type);
  status_.set("stale_replies", s.stale_replies);
  status_.set("unexpected_source", s.unexpected_source);
  status_.set("undecodable", s.undecodable);
  status_.set("rtt_us_last", static_cast<std::uint64_t>(s.rtt_last_ms * 1000));
  status_.set("rtt_us_p50", static_cast<std::uint64_t>(s.rtt_p50_ms * 1000));
  status_.set("rtt_us_p99", static_cast<std::uint64_t>(s.rtt_p99_ms * 1000));
  status_.set("telemetry_repeated", converter_.repeated_samples());
}

void GatewayNode::control(radio::RobotLink& link) {
  bool motors_on = true;
  bool in_failsafe = false;
  auto last_exchange = Clock::now() - config_.period;
  auto last_status = Clock::now();
  while (!app_.stop_requested()) {
    radio::Decision d;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      d = gate_.decide(wall_now_ns(), mono_now_ns());
      auto wake_at = last_exchange + config_.period;
      if (d.action == radio::Action::kDrive) {
        const auto until = Clock::time_point(std::chrono::nanoseconds(d.valid_until_mono_ns));
        wake_at = std::min(wake_at, until);
      }
      if (!new_command_) {
        wake_.wait_until(lock, std::min(wake_at, Clock::now() + config_.period),
                         [this] { return new_command_ || app_.stop_requested(); });
      }
      new_command_ = false;
      d = gate_.decide(wall_now_ns(), mono_now_ns());
    }
    if (app_.stop_requested())
      break;
    const auto now = Clock::now();

    std::optional<radio::Reply> reply;
    switch (d.action) {
      case radio::Action::kDrive: {
        if (in_failsafe) {
          log::info("failsafe cleared by command ", d.sequence);
          in_failsafe = false;
        }
        if (!motors_on) {
          link.start_motors();
          motors_on = true;
        }
        if (d.clamped)
          ++clamped_;
        if (d.mode == roach::DRIVE_VELOCITY) {
          reply = link.set_velocity(units::rev_per_s_to_counts_per_ms(d.left),
                                    units::rev_per_s_to_counts_per_ms(d.right));
        } else {
          reply = link.set_thrust(units::fraction_to_pwm(d.left), units::fraction_to_pwm(d.right));
        }
        last_exchange = link.last_write();
        record_loop_latency(d, link);
        set_running();
        break;
      }
      case radio::Action::kFailsafe: {
        if (!in_failsafe) {
          ++failsafe_entries_;
          in_failsafe = true;
          // Zero velocity, then ZERO_POS: it clears the PID's position error, so the legs stop
          // where they are instead of running on to catch up the lagging reference (in the
          // simulator ~25 ms instead of up to ~250 ms at 6 rev/s). Motors that are off stay off.
          reply = link.set_velocity(0, 0);
          if (reply)
            publish_telemetry(*reply, link.last_write());
          reply.reset();
          if (motors_on) {
            if (const auto before = link.zero_position()) {
              converter_.on_zeroed(before->left, before->right);
            }
          }
          last_exchange = link.last_write();
          log::warn("failsafe: ", d.reason, ": legs stopped");
          status_.set_state(roach::SERVICE_FAILSAFE, d.reason);
        }
        if (now - last_exchange >= config_.period) {
          reply = link.set_velocity(0, 0);
          last_exchange = link.last_write();
        }
        break;
      }
      case radio::Action::kStop: {
        if (motors_on) {
          reply = link.set_velocity(0, 0);
          link.stop_motors();
          motors_on = false;
          log::info("motors stopped by the planner");
          set_running("motors stopped by the planner");
          last_exchange = link.last_write();
        } else if (now - last_exchange >= config_.period) {
          // Keep polling while stopped (motors stay off): a planner needs telemetry before it
          // drives, so without it a restarted planner would wait for telemetry forever.
          reply = link.set_velocity(0, 0);
          last_exchange = link.last_write();
        }
        break;
      }
    }
    if (reply)
      publish_telemetry(*reply, link.last_write());
    if (Clock::now() - last_status >= std::chrono::seconds(1)) {
      update_link_counters(link);
      status_.publish();
      last_status = Clock::now();
    }
  }
}

void GatewayNode::run() {
  status_.set_state(roach::SERVICE_STARTING);
  while (!app_.stop_requested()) {
    std::unique_ptr<io::SerialPort> port;
    try {
      port = std::make_unique<io::SerialPort>(config_.device, config_.baud);
    } catch (const io::IoError& e) {
      status_.set_state(roach::SERVICE_DEGRADED, e.what());
      log::warn(e.what(), "; retrying");
      status_.publish();
      app_.sleep_for(config_.reconnect_delay);
      continue;
    }
    radio::RobotLink link(*port, config_.link);
    try {
      if (!connect_and_start(link)) {
        update_link_counters(link);
        status_.publish();
        app_.sleep_for(config_.reconnect_delay);
        continue;
      }
      control(link);
      // Clean stop: legs to zero, then the PID off.
      if (const auto last = link.set_velocity(0, 0))
        publish_telemetry(*last, link.last_write());
      link.stop_motors();
      update_link_counters(link);
      status_.set_state(roach::SERVICE_STOPPING, "");
      status_.publish();
      log::info("robot stopped, gateway exiting");
      return;
    } catch (const io::IoError& e) {
      ++reconnects_;
      update_link_counters(link);
      status_.set_state(roach::SERVICE_DEGRADED, std::string("radio device lost: ") + e.what());
      log::warn("radio device lost (", e.what(), "); reconnecting");
      app_.sleep_for(config_.reconnect_delay);
    }
  }
}

}  // namespace roachlab::radio_gateway_service
