#include "planner_node.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>

#include "roachlab/core/log.hpp"
#include "roachlab/core/time.hpp"
#include "roachlab/learning/ensemble.hpp"
#include "roachlab/learning/model_io.hpp"
#include "roachlab/planning/motion_model.hpp"
#include "roachlab/planning/paths.hpp"
#include "roachlab/planning/registry.hpp"
#include "roachlab/plot/plot.hpp"

namespace roachlab::planner_service {

using Clock = std::chrono::steady_clock;

namespace {

roach::PlannerMode mode_of(const std::string& mode) {
  if (mode == "mpc")
    return roach::PLANNER_MPC;
  if (mode == "diff")
    return roach::PLANNER_DIFF_DRIVE;
  if (mode == "explore")
    return roach::PLANNER_EXPLORE;
  return roach::PLANNER_STOP;
}

double age_s(std::int64_t then_ns, std::int64_t now_ns) {
  return (now_ns - then_ns) * 1e-9;
}

planning::ClosedLoopSettings loop_settings(const PlannerSettings& c) {
  planning::ClosedLoopSettings s;
  s.inputs = c.inputs;
  s.follow_path = c.mode != "explore";
  s.arena = c.arena;
  if (c.max_steps > 0)
    s.max_steps = c.max_steps;
  return s;
}

}  // namespace

PlannerNode::PlannerNode(runtime::ServiceApp& app, dds::Participant& participant,
                         PlannerSettings config)
    : app_(app),
      config_(std::move(config)),
      status_(participant, runtime::local_host_name(), static_cast<std::uint32_t>(getpid())),
      loop_(loop_settings(config_)) {
  if (!(config_.release_s >= 0.0) || config_.release_s >= 1.0 / config_.rate_hz)
    throw std::invalid_argument("--release-ms must be >= 0 and shorter than the period (1/rate)");
  release_ =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config_.release_s));
  if (!config_.waypoints_file.empty())
    waypoints_ = planning::read_waypoints(config_.waypoints_file);  // a bad file: no start
  // The loop's timing counters are reported from the start, 0 until something happens.
  for (const char* name : {"skipped_ticks", "stale_commands_dropped", "budget_cut_steps"})
    status_.set(name, 0);
  if (config_.mode == "mpc") {
    if (config_.model_path.empty()) {
      throw std::invalid_argument("--mode mpc needs --model <file> (train one: docs/learning.md)");
    }
    std::optional<learning::Ensemble> ensemble;  // a model file is an ensemble of one
    try {
      ensemble.emplace(learning::load_ensemble(config_.model_path));
    } catch (const std::exception& e) {
      throw std::invalid_argument("cannot use model " + config_.model_path + ": " + e.what());
    }
    const learning::DynamicsModel* model = &ensemble->front();
    if (model->layout().state_dim != state::kStateDim ||
        model->layout().action_dim != state::kActionDim) {
      throw std::invalid_argument("model " + config_.model_path + " predicts " +
                                  std::to_string(model->layout().state_dim) + " states / " +
                                  std::to_string(model->layout().action_dim) +
                                  " actions; the robot has 24 / 2");
    }
    conditioning_dim_ = model->conditioning_dim();
    planning::ControllerSettings cc;
    cc.mpc = config_.mpc;
    cc.ensemble = &*ensemble;
    cc.ensemble_mode = config_.ensemble_mode;
    controller_ = planning::make_controller(config_.planner, cc);
    log::info("MPC with ", learning::to_string(model->kind()), " model ", config_.model_path,
              ensemble->size() > 1 ? " (ensemble of " + std::to_string(ensemble->size()) + ", " +
                                         planning::ensemble_mode_name(config_.ensemble_mode) + ")"
                                   : std::string(),
              ": ", config_.planner_description);
    warm_up();
  } else {
    planning::ControllerSettings cc;
    cc.diff = config_.diff;
    cc.explore = config_.explore;
    controller_ = planning::make_controller(config_.planner, cc);
  }
  command_writer_ =
      participant.create_writer(dds::topics::kMotorCommand, {}, config_.ownership_strength);
  status_writer_ = participant.create_writer(dds::topics::kPlannerStatus);
  path_writer_ = participant.create_writer(dds::topics::kPlannerPath);
  pose_reader_ = participant.create_reader(
      dds::topics::kRigidBodyPose, [this](const roach::RigidBodyPose& p, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (config_.body_id < 0)
          config_.body_id = p.body_id();
        if (p.body_id() == config_.body_id)
          inputs_.pose = p;
      });
  telemetry_reader_ = participant.create_reader(
      dds::topics::kRobotTelemetry, [this](const roach::RobotTelemetry& t, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (t.robot_id() == config_.robot_id)
          inputs_.telemetry = t;
      });
  features_reader_ =
      participant.create_reader(dds::topics::kTerrainFeatures,
                                [this](const roach::TerrainFeatures& f, const dds::SampleMeta&) {
                                  std::lock_guard<std::mutex> lock(mutex_);
                                  if (f.source_id() == config_.robot_id)
                                    inputs_.features = f;
                                });
  path_reader_ = participant.create_reader(
      dds::topics::kPathSpec, [this](const roach::PathSpec& s, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (s.robot_id() == config_.robot_id)
          inputs_.path = s;
      });
}

void PlannerNode::warm_up() {
  // A few planning steps before the loop starts: the first steps of a fresh process are slow
  // (page faults, cold caches, Eigen's packing buffers) and would otherwise be the loop's first
  // commands. Their median says whether the time budget fits N.
  state::State s{};
  s[state::kCosRoll] = s[state::kCosPitch] = s[state::kCosYaw] = 1.0;
  s[state::kCosCrankL] = s[state::kCosCrankR] = 1.0;
  s[state::kVbat] = 3.9;
  const planning::Task task = planning::make_task(planning::PathKind::kStraight);
  planning::ControlInput in;
  in.state = s;
  in.task = &task;
  if (conditioning_dim_ > 0) {
    in.conditioning = learning::Vector::Zero(conditioning_dim_);
    in.conditioning(conditioning_dim_ - 1) = 1.0F;
  }
  std::vector<double> times;
  std::vector<int> candidates;
  planning::ControlOutput out;
  for (int k = 0; k < 7; ++k) {
    controller_->act(in, out);
    times.push_back(out.planning_seconds);
    candidates.push_back(out.candidates);
  }
  controller_->reset();  // the run's samples start from the seed
  std::sort(times.begin(), times.end());
  std::sort(candidates.begin(), candidates.end());
  const double median_ms = times[times.size() / 2] * 1e3;
  const int median_candidates = candidates[candidates.size() / 2];
  log::info("planning step ", median_ms, " ms (median of ", times.size(), " warm-up steps), ",
            median_candidates, " of ", out.candidates_planned, " candidates; time budget ",
            config_.mpc.time_budget_s * 1e3, " ms");
  if (median_candidates < out.candidates_planned)
    log::warn("the ", config_.mpc.time_budget_s * 1e3,
              " ms planning budget cuts most steps to about ", median_candidates, " of ",
              out.candidates_planned,
              " candidates on this machine: lower --samples, or raise --planning-budget-ms (keep "
              "it under --release-ms, or steps send late; docs/planner.md)");
}

bool PlannerNode::set_task_from(const roach::PathSpec& spec, const planning::Pose2& start) {
  std::vector<planning::Point2> pts;
  for (const auto& w : spec.waypoints()) {
    double x = w.x(), y = w.y();
    if (spec.relative_to_start()) {
      const double c = std::cos(start.yaw), s = std::sin(start.yaw);
      x = start.x + c * w.x() - s * w.y();
      y = start.y + s * w.x() + c * w.y();
    }
    pts.push_back({x, y});
  }
  if (pts.size() < 2) {
    status_.set_error("PathSpec with fewer than 2 waypoints");
    return false;
  }
  planning::Task task;
  try {
    task.path = planning::Path(pts);
  } catch (const std::invalid_argument& e) {
    // A path from the network with a repeated or non-finite waypoint: keep the current task.
    log::warn("PathSpec '", spec.name(), "' revision ", spec.revision(), " rejected: ", e.what());
    status_.set_error(std::string("PathSpec rejected: ") + e.what());
    return false;
  }
  task.weights = {spec.weights().perpendicular(), spec.weights().forward(),
                  spec.weights().heading()};
  loop_.set_task(std::move(task));
  log::info("path '", spec.name(), "' revision ", spec.revision(), ": ", pts.size(), " waypoints");
  publish_path(spec.name().to_string(), spec.revision());
  return true;
}

void PlannerNode::publish_path(const std::string& name, std::uint32_t revision) {
  const planning::Task* task = loop_.task();
  if (task == nullptr)
    return;
  roach::PlannerPath p;
  p.robot_id(static_cast<std::uint16_t>(config_.robot_id));
  p.revision(revision);
  p.name(name.substr(0, 32));
  const auto& pts = task->path.waypoints();
  // The IDL bound is the --waypoints cap; a longer path (none is accepted today) is cut there.
  const std::size_t n = std::min<std::size_t>(pts.size(), 10000);
  for (std::size_t i = 0; i < n; ++i) {
    roach::Point2 q;
    q.x(pts[i].x);
    q.y(pts[i].y);
    p.waypoints().push_back(q);
  }
  p.stamp_ns(wall_now_ns());
  path_writer_->write(p);
}

void PlannerNode::report_executed_cost(const char* why) {
  const auto& executed = loop_.executed();
  const std::size_t steps = loop_.executed_count();
  if (loop_.task() == nullptr || steps < 2)
    return;
  const auto cost = loop_.executed_cost();
  log::info("path ", why, " after ", steps, " steps: the paper's cost ", cost.mean(), " per point");
  // The cost can be negative (the progress term rewards moving forward): counters are unsigned,
  // so the value is the two's complement of the signed milli-cost (read it back as int64).
  const auto milli = static_cast<std::int64_t>(std::llround(cost.mean() * 1000.0));
  status_.set("executed_cost_per_point_x1000", static_cast<std::uint64_t>(milli));
  status_.set("executed_steps", steps);
  if (!config_.plot_file.empty()) {
    try {
      char title[96];
      std::snprintf(title, sizeof title, "planner %s, %s path: cost %.3f per point (%zu steps)",
                    config_.mode.c_str(), config_.path.c_str(), cost.mean(), steps);
      plot::plot_paths(loop_.task()->path, {{executed, ""}}, config_.plot_file, title);
      log::info("plot: ", config_.plot_file);
    } catch (const std::exception& e) {
      // A plot that cannot be written must not stop the control loop.
      log::warn("cannot write the plot: ", e.what());
    }
  }
}

void PlannerNode::send(const state::Action& action, bool stop, planning::StopReason reason,
                       std::int64_t input_time_ns) {
  // Every command of a step (planned or stop) leaves at the step's release time: evenly spaced
  // commands. A stop waits at most release_s too, which is small against the 200 ms pose-age
  // limit and the commands' expiry. A shutdown cuts the wait short.
  if (Clock::now() < release_at_)
    app_.sleep_until(release_at_);
  if (!stop && input_time_ns > 0 &&
      age_s(input_time_ns, wall_now_ns()) > config_.inputs.max_pose_age_s) {
    // Planned from a pose that is too old by now (the process stalled after reading it): never
    // send a stale plan; the next step plans from fresh inputs.
    ++status_.counter("stale_commands_dropped");
    return;
  }
  roach::MotorCommand c;
  c.robot_id(config_.robot_id);
  c.sequence_number(sequence_++);
  c.issue_time_ns(wall_now_ns());
  c.expiry_time_ns(c.issue_time_ns() + s_to_ns(config_.expiry_s));
  c.mode(stop ? roach::DRIVE_STOP : roach::DRIVE_VELOCITY);
  c.left_rate_hz(static_cast<float>(stop ? 0.0 : action[0]));
  c.right_rate_hz(static_cast<float>(stop ? 0.0 : action[1]));
  c.source(status_.snapshot().service());
  c.input_time_ns(input_time_ns);
  command_writer_->write(c);
  executing_ = stop ? state::Action{0.0, 0.0} : action;
  if (stop && reason != stop_reason_) {
    const std::string text = planning::to_string(reason, config_.inputs);
    log::warn("stopping the robot: ", text);
    status_.set_error(text);
  }
  stop_reason_ = stop ? reason : planning::StopReason::kNone;
}

void PlannerNode::publish_status(const planning::ControlOutput* out, bool active,
                                 planning::StopReason reason, double pose_age, double telemetry_age,
                                 double features_age) {
  roach::PlannerStatus s;
  s.robot_id(config_.robot_id);
  s.mode(mode_of(config_.mode));
  s.planner(config_.planner);
  s.step(sequence_);
  s.active(active);
  s.stop_reason(planning::to_string(reason, config_.inputs).substr(0, 128));
  if (out != nullptr) {
    for (const auto& a : out->sequence) {
      if (s.best_actions().size() >= 16)
        break;
      roach::ActionPair p;
      p.left_rate_hz(static_cast<float>(a[0]));
      p.right_rate_hz(static_cast<float>(a[1]));
      s.best_actions().push_back(p);
    }
    for (const auto& q : out->predicted) {
      if (s.predicted_trajectory().size() >= 17)
        break;
      roach::Pose2 p;
      p.x(q.x);
      p.y(q.y);
      p.yaw(q.yaw);
      s.predicted_trajectory().push_back(p);
    }
    roach::CostTerms c;
    c.total(static_cast<float>(out->cost));
    c.perpendicular(static_cast<float>(out->cost_distance));
    c.forward(static_cast<float>(out->cost_progress));
    c.heading(static_cast<float>(out->cost_heading));
    c.smoothness(static_cast<float>(out->cost_smoothness));
    c.terminal_lateral(static_cast<float>(out->cost_terminal_lateral));
    c.terminal_remaining(static_cast<float>(out->cost_terminal_remaining));
    c.uncertainty(static_cast<float>(out->cost_uncertainty));
    s.predicted_cost(c);
    s.planning_time_s(static_cast<float>(out->planning_seconds));
    s.candidates(static_cast<std::uint32_t>(out->candidates));
    s.iterations(static_cast<std::uint32_t>(out->iterations));
    s.candidates_planned(static_cast<std::uint32_t>(out->candidates_planned));
  }
  const planning::PathTracker* tracker = loop_.tracker();
  s.path_segment(tracker != nullptr ? static_cast<std::uint32_t>(tracker->segment()) : 0u);
  s.pose_age_s(static_cast<float>(pose_age));
  s.telemetry_age_s(static_cast<float>(telemetry_age));
  s.features_age_s(static_cast<float>(features_age));
  s.stamp_ns(wall_now_ns());
  status_writer_->write(s);
}

void PlannerNode::step(std::int64_t step_index, Clock::time_point tick) {
  using planning::StopReason;
  release_at_ = tick + release_;
  Inputs in;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    in = inputs_;
  }
  const std::int64_t now = wall_now_ns();
  // The one conversion of the topics (the recorder's too): telemetry on the robot's clock.
  const planning::LoopInputs inputs = converter_.inputs(in.pose, in.telemetry, now);
  const double pose_age = inputs.pose ? inputs.pose_age_s : -1.0;
  const double tele_age = inputs.telemetry ? inputs.telemetry_age_s : -1.0;
  const double feat_age = in.features ? age_s(in.features->capture_time_ns(), now) : -1.0;
  auto stop = [&](StopReason reason) {
    if (planning::withholds_command(reason, sequence_ > 0))
      ++status_.counter("withheld_commands");
    else
      send({0.0, 0.0}, true, reason);
    publish_status(nullptr, false, reason, pose_age, tele_age, feat_age);
    ++status_.counter("stopped_steps");
    // A stop for stale or invalid inputs after the path started (and before it ended) breaks
    // the run: the robot stood still while the path's clock ran on.
    if (planning::is_input_fault(reason) && loop_.run_in_progress())
      ++status_.counter("interrupted_steps");
  };

  if (config_.mode == "stop")
    return stop(StopReason::kModeStop);

  // Gating and state assembly; then the path (relative paths start at this pose); then
  // tracking, finish, arena and step limit: the lockstep runner's per-step code.
  const planning::AssembledState assembled = loop_.assemble(inputs);
  if (assembled.ok()) {
    const planning::Pose2& here = assembled.pose;
    if (in.path && (!have_path_revision_ || in.path->revision() != path_revision_)) {
      have_path_revision_ = true;
      path_revision_ = in.path->revision();
      set_task_from(*in.path, here);  // a bad PathSpec is reported and ignored
    }
    if (loop_.task() == nullptr && config_.mode != "explore" && config_.path != "none") {
      if (!config_.waypoints_file.empty()) {
        roach::PathSpec spec;
        spec.name(config_.waypoints_file.substr(0, 32));
        spec.relative_to_start(true);
        for (const auto& w : waypoints_) {
          roach::Point2 q;
          q.x(w.x * config_.path_scale);
          q.y(w.y * config_.path_scale);
          spec.waypoints().push_back(q);
        }
        const auto wts = planning::default_weights(planning::PathKind::kCustom);
        spec.weights().perpendicular(static_cast<float>(wts.fp));
        spec.weights().forward(static_cast<float>(wts.ff));
        spec.weights().heading(static_cast<float>(wts.fh));
        set_task_from(spec, here);
      } else {
        const auto kind = planning::path_kind_from_name(config_.path);
        loop_.set_task(planning::make_task(*kind, here, config_.path_scale));
        log::info("path ", config_.path, " from (", here.x, ", ", here.y, ", ", here.yaw, ")");
        publish_path(config_.path, 0);
      }
    }
  }
  const planning::LoopStep checked = loop_.check(assembled);
  if (checked.run_ended)
    report_executed_cost(checked.reason == StopReason::kPathFinished ? "finished" : "step limit");
  if (!checked.plan())
    return stop(checked.reason);

  planning::ControlInput input;
  input.state = checked.state;
  input.task = loop_.task();
  input.segment = checked.segment;
  input.executing = executing_;
  input.step = step_index;
  if (conditioning_dim_ > 0) {
    // Conditioning on the newest features; stale or missing features fall back to the last good
    // ones (or the data set's mean, all zeros + the constant 1) and are reported.
    if (in.features && feat_age <= config_.max_features_age_s &&
        static_cast<int>(in.features->features().size()) == conditioning_dim_) {
      last_features_ =
          Eigen::Map<const learning::Vector>(in.features->features().data(), conditioning_dim_);
    } else {
      ++status_.counter("stale_feature_steps");
      if (last_features_.size() != conditioning_dim_) {
        last_features_ = learning::Vector::Zero(conditioning_dim_);
        last_features_(conditioning_dim_ - 1) = 1.0F;
      }
    }
    input.conditioning = last_features_;
  }
  planning::ControlOutput out;
  controller_->act(input, out);
  send(out.action, false, StopReason::kNone, in.pose->receive_time_ns());
  publish_status(&out, true, StopReason::kNone, pose_age, tele_age, feat_age);
  ++status_.counter("planning_steps");
  status_.set("planning_us_last", static_cast<std::uint64_t>(out.planning_seconds * 1e6));
  if (config_.mode == "mpc" && out.candidates < out.candidates_planned)
    ++status_.counter("budget_cut_steps");
}

bool PlannerNode::wait_for_tick(Clock::time_point& next, Clock::duration period) {
  for (;;) {
    if (!app_.sleep_until(next))
      return false;
    // Late by more than half a period (a step overran, or the process was frozen): skip to the
    // first tick ahead instead of planning the missed ones back to back, so commands stay on
    // the grid.
    const auto late = Clock::now() - next;
    if (late <= period / 2)
      return true;
    const auto behind = late / period + 1;
    next += behind * period;
    status_.counter("skipped_ticks") += static_cast<std::uint64_t>(behind);
  }
}

void PlannerNode::run() {
  status_.set_state(roach::SERVICE_RUNNING);
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / config_.rate_hz));
  auto next = Clock::now();
  auto last_status = Clock::now();
  std::int64_t k = 0;
  while (!app_.stop_requested()) {
    step(k++, next);
    if (Clock::now() - last_status > std::chrono::seconds(1)) {
      // Stopped for safety (stale or invalid inputs, off the arena) is DEGRADED; stopped because
      // the path is done or no path was given is normal operation.
      const bool normal = planning::is_normal_stop(stop_reason_);
      status_.set_state(normal ? roach::SERVICE_RUNNING : roach::SERVICE_DEGRADED,
                        planning::to_string(stop_reason_, config_.inputs));
      status_.set("offered_deadline_misses", command_writer_->counters().deadline_missed.load());
      status_.publish();
      last_status = Clock::now();
    }
    next += period;
    if (!wait_for_tick(next, period))
      break;
  }
  release_at_ = Clock::now();
  send({0.0, 0.0}, true, planning::StopReason::kShuttingDown);
  status_.set("offered_deadline_misses", command_writer_->counters().deadline_missed.load());
  status_.set_state(roach::SERVICE_STOPPING);
}

}  // namespace roachlab::planner_service
