// planner's adapter: the newest RigidBodyPose, RobotTelemetry and TerrainFeatures and the latched
// PathSpec -> a controller (learned-model MPC, differential drive, explore, stop) at 10 Hz ->
// MotorCommand (with an expiry) and PlannerStatus.
//
// Threads: DDS listener threads only store the newest sample of each input under a mutex; the
// service's main thread (run()) owns the closed-loop step (input gating, state assembly, path
// tracking and checks: planning::ClosedLoopStep, the lockstep runner's per-step code too) and the
// controller, runs one planning step per period and is the only writer of commands. The service
// itself keeps the DDS I/O, the timing and the release.
#pragma once

#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "roachlab/dds/participant.hpp"
#include "roachlab/dds/status_reporter.hpp"
#include "roachlab/planning/baselines.hpp"
#include "roachlab/planning/closed_loop.hpp"
#include "roachlab/planning/controller.hpp"
#include "roachlab/planning/cost.hpp"
#include "roachlab/planning/mpc.hpp"
#include "roachlab/planning/registry.hpp"
#include "roachlab/runtime/service_app.hpp"
#include "roachlab/state/state.hpp"
#include "roachlab/topic_inputs/topic_inputs.hpp"

namespace roachlab::planner_service {

struct PlannerSettings {
  // The controller (planning::controller_table(): rs, cem, mppi, diff, explore, stop) and its
  // family: "mpc" for the sampling planners (rs, cem, mppi), else the planner's own name.
  std::string planner = planning::kDefaultPlanner;
  std::string mode = "mpc";         // derived from planner (PlannerStatus.mode)
  std::string planner_description;  // for the log
  std::string model_path;           // mpc: the trained model file
  std::string path = "straight";    // straight | left | right | zigzag | none (wait for PathSpec)
  std::string waypoints_file;       // custom path instead ("x y" per line, start-pose frame)
  double path_scale = 1.0;
  std::uint16_t robot_id = 1;
  std::int32_t body_id = -1;  // mocap rigid body of the robot (-1: the first one seen)
  double rate_hz = 10.0;
  double expiry_s = 0.2;  // each command's expiry after issue
  // [s] a planned command is sent this long after its tick (or when planned, if later): a fixed
  // input-to-command delay and evenly spaced commands whatever the step's planning time (0: send
  // as soon as planned). Stops keep the same spacing.
  double release_s = 0.015;
  planning::InputLimits inputs{};  // pose / telemetry staleness (the recorder's too)
  double max_features_age_s = 0.3;
  planning::ArenaBounds arena{};
  planning::MpcSettings mpc{};
  planning::EnsembleMode ensemble_mode = planning::EnsembleMode::kMean;  // an ensemble model
  planning::DifferentialDriveSettings diff{};
  planning::ExploreSettings explore{};
  // MotorCommand's EXCLUSIVE ownership strength: the gateway takes the strongest live writer's
  // commands only (a hot standby runs lower and takes over within the 300 ms liveliness lease).
  std::uint32_t ownership_strength = 100;
  int max_steps = 0;      // stop after this many steps (0: until the path is finished)
  std::string plot_file;  // PNG of desired vs executed path, written when the path ends
};

class PlannerNode {
 public:
  // Throws (with a clear message) if the mode needs a model and it is missing or incompatible.
  PlannerNode(runtime::ServiceApp& app, dds::Participant& participant, PlannerSettings config);
  void run();

 private:
  struct Inputs {
    std::optional<roach::RigidBodyPose> pose;
    std::optional<roach::RobotTelemetry> telemetry;
    std::optional<roach::TerrainFeatures> features;
    std::optional<roach::PathSpec> path;
  };
  void warm_up();
  // Sleeps until `next`, moving it to the first tick ahead (counted in skipped_ticks) when the
  // wake-up is more than half a period late. False when the service is stopping.
  bool wait_for_tick(std::chrono::steady_clock::time_point& next,
                     std::chrono::steady_clock::duration period);
  void step(std::int64_t step_index, std::chrono::steady_clock::time_point tick);
  void send(const state::Action& action, bool stop, planning::StopReason reason,
            std::int64_t input_time_ns = 0);
  void publish_status(const planning::ControlOutput* out, bool active, planning::StopReason reason,
                      double pose_age, double telemetry_age, double features_age);
  // False (and the reason in the service's last error) for a path that cannot be followed.
  bool set_task_from(const roach::PathSpec& spec, const planning::Pose2& start);
  // Publishes the task's path in the world frame (PlannerPath, latched) once it is set.
  void publish_path(const std::string& name, std::uint32_t revision);
  void report_executed_cost(const char* why);

  runtime::ServiceApp& app_;
  PlannerSettings config_;
  dds::StatusReporter status_;
  std::unique_ptr<dds::Writer<roach::MotorCommand>> command_writer_;
  std::unique_ptr<dds::Writer<roach::PlannerStatus>> status_writer_;
  std::unique_ptr<dds::Writer<roach::PlannerPath>> path_writer_;
  std::unique_ptr<dds::Reader<roach::RigidBodyPose>> pose_reader_;
  std::unique_ptr<dds::Reader<roach::RobotTelemetry>> telemetry_reader_;
  std::unique_ptr<dds::Reader<roach::TerrainFeatures>> features_reader_;
  std::unique_ptr<dds::Reader<roach::PathSpec>> path_reader_;

  std::mutex mutex_;
  Inputs inputs_;  // guarded by mutex_

  std::unique_ptr<planning::Controller> controller_;
  int conditioning_dim_ = 0;
  topic_inputs::TopicSampleConverter converter_;
  planning::ClosedLoopStep loop_;            // the task, its tracker and the executed trajectory
  std::vector<planning::Point2> waypoints_;  // --waypoints, read once at start-up
  std::uint32_t path_revision_ = 0;
  bool have_path_revision_ = false;
  learning::Vector last_features_;
  state::Action executing_{0.0, 0.0};
  std::chrono::steady_clock::duration release_{};       // config_.release_s
  std::chrono::steady_clock::time_point release_at_{};  // this step's commands leave then
  std::uint32_t sequence_ = 0;
  planning::StopReason stop_reason_ = planning::StopReason::kNone;  // of the last command sent
};

}  // namespace roachlab::planner_service
