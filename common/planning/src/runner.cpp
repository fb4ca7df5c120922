#include "roachlab/planning/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "roachlab/core/robot_constants.hpp"

namespace roachlab::planning {

namespace {
using roachlab::kPi;
}

state::PoseSample pose_from_ground_truth(const sim::GroundTruth& g) {
  state::PoseSample p;
  p.t = g.time;
  p.x = g.position[0];
  p.y = g.position[1];
  p.z = g.position[2];
  p.qw = g.quaternion[0];
  p.qx = g.quaternion[1];
  p.qy = g.quaternion[2];
  p.qz = g.quaternion[3];
  p.valid = true;
  return p;
}

state::TelemetrySample telemetry_from_robot(const sim::RobotTelemetry& r, const SensorScales& s) {
  const double gyro = kPi / 180.0 / s.gyro_lsb_per_deg_s;
  state::TelemetrySample t;
  t.crank_left_rad = sim::counts_to_rad(r.posL);
  t.crank_right_rad = sim::counts_to_rad(r.posR);
  t.gyro_x = r.gyroX * gyro;
  t.gyro_y = r.gyroY * gyro;
  t.gyro_z = r.gyroZ * gyro;
  t.bemf_left_v = r.bemfL * s.bemf_v_per_count;
  t.bemf_right_v = r.bemfR * s.bemf_v_per_count;
  t.battery_v = r.vBatt * s.battery_v_per_count;
  t.t = r.time_us * 1e-6;
  return t;
}

state::TelemetrySample SimTelemetryConverter::convert(const sim::RobotTelemetry& raw) {
  auto delta = [](std::int32_t now, std::int32_t before) {
    return static_cast<std::int32_t>(static_cast<std::uint32_t>(now) -
                                     static_cast<std::uint32_t>(before));
  };
  if (have_last_) {
    unwrapped_l_ += delta(raw.posL, last_l_);
    unwrapped_r_ += delta(raw.posR, last_r_);
  } else {
    unwrapped_l_ = raw.posL;
    unwrapped_r_ = raw.posR;
    have_last_ = true;
  }
  last_l_ = raw.posL;
  last_r_ = raw.posR;
  state::TelemetrySample t = telemetry_from_robot(raw, scales_);
  t.crank_left_rad = sim::counts_to_rad(static_cast<double>(unwrapped_l_));
  t.crank_right_rad = sim::counts_to_rad(static_cast<double>(unwrapped_r_));
  return t;
}

std::int32_t setpoint_counts_per_ms(double rev_per_s) {
  return static_cast<std::int32_t>(std::lround(rev_per_s * sim::kCountsPerMsPerHz));
}

ArenaBounds arena_bounds(const sim::ArenaSettings& a) {
  const double hx = 0.5 * a.nx * a.cell_size;
  const double hy = 0.5 * a.ny * a.cell_size;
  return {-hx, hx, -hy, hy};
}

ClosedLoopSettings closed_loop_settings(const RunSettings& settings) {
  ClosedLoopSettings c;
  c.follow_path = true;
  c.finish_tolerance = settings.finish_tolerance;
  c.stop_when_finished = settings.stop_when_finished;
  c.arena = settings.arena;
  c.arena_margin = settings.arena_margin;
  c.max_steps = settings.max_steps;
  return c;
}

RunResult run_closed_loop(sim::Simulator& sim, Controller& controller, const Task& task,
                          const RunSettings& settings) {
  if (settings.max_steps < 0 || settings.settle_steps < 0 || !(settings.control_period > 0.0))
    throw std::invalid_argument("runner: bad settings");
  if (!(settings.command_delay >= 0.0 && settings.command_delay < settings.control_period))
    throw std::invalid_argument("runner: command_delay must be in [0, control_period)");
  const double delay = settings.command_latency ? 0.0 : settings.command_delay;
  RunResult r;
  sim.reset(settings.sim_seed, settings.start);
  controller.reset();
  // The same per-step code as the planner service; in lockstep every sample is fresh (age 0).
  ClosedLoopStep loop(closed_loop_settings(settings));
  loop.set_task(task);
  SimTelemetryConverter telemetry(settings.scales);
  auto inputs = [&](const sim::GroundTruth& truth, const sim::RobotTelemetry& raw) {
    LoopInputs in;
    in.pose = pose_from_ground_truth(truth);
    in.telemetry = telemetry.convert(raw);
    return in;
  };
  r.states.reserve(static_cast<std::size_t>(settings.max_steps) + 1);

  for (int k = 0; k < settings.settle_steps; ++k) {
    loop.assemble(inputs(sim.ground_truth(), sim.telemetry()));
    sim.stop_motors();
    sim.advance(settings.control_period);
  }

  ControlInput in;
  in.task = &task;
  in.conditioning = settings.conditioning;
  ControlOutput out;
  state::Action executing{0.0, 0.0};  // what the robot runs in the coming interval
  state::Action pending{0.0, 0.0};    // latency: decided last step, takes effect now

  // With telemetry_from_last_command: the reply the robot sent to the last command.
  sim::RobotTelemetry reply = sim.telemetry();
  for (int step = 0;; ++step) {
    const sim::GroundTruth truth = sim.ground_truth();
    r.diverged = r.diverged || truth.diverged;
    const LoopStep s =
        loop.step(inputs(truth, settings.telemetry_from_last_command ? reply : sim.telemetry()));
    if (is_input_fault(s.reason)) {
      if (r.diverged) {  // a blown-up simulation has no state to record: the run ends diverged
        r.stop_reason = s.reason;
        break;
      }
      throw std::logic_error("runner: the simulator's state was rejected (" + to_string(s.reason) +
                             ")");
    }
    r.states.push_back(s.state);
    r.segments.push_back(s.segment);
    r.finished = r.finished || s.finished;
    r.left_arena = r.left_arena || s.off_arena;
    r.stop_reason = s.reason;
    if (!s.plan() || r.diverged)
      break;

    in.state = s.state;
    in.segment = s.segment;
    in.step = step;
    in.executing = settings.command_latency ? pending : executing;
    if (settings.update_conditioning)
      settings.update_conditioning(sim, step, in.conditioning);
    const auto t0 = std::chrono::steady_clock::now();
    controller.act(in, out);
    r.planning_seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    r.actions.push_back(out.action);

    state::Action apply = out.action;
    if (settings.command_latency) {
      apply = pending;
      pending = out.action;
    }
    executing = apply;
    r.applied.push_back(apply);
    // Whole 1 kHz ticks: the delay part, then the rest of the period (the period's tick count
    // is unchanged by the split).
    const auto period_ticks =
        static_cast<std::int64_t>(std::llround(settings.control_period * 1000.0));
    const std::int64_t delay_ticks =
        std::min(period_ticks, static_cast<std::int64_t>(std::llround(delay * 1000.0)));
    if (delay_ticks > 0)
      sim.advance_ticks(delay_ticks);  // the previous setpoint is still the robot's
    sim.set_velocity_setpoint(setpoint_counts_per_ms(apply[0]), setpoint_counts_per_ms(apply[1]));
    reply = sim.telemetry();
    sim.advance_ticks(period_ticks - delay_ticks);
    ++r.steps;
  }
  sim.stop_motors();
  r.trajectory = loop.executed();
  r.cost = loop.executed_cost();
  return r;
}

}  // namespace roachlab::planning
