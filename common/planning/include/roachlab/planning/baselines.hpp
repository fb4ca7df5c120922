// Controllers without a model: the paper's differential-drive baseline and the random
// data-collection policy (method.md "Baseline", "Data").
#pragma once

#include <cstdint>

#include "roachlab/planning/controller.hpp"
#include "roachlab/planning/mpc.hpp"

namespace roachlab::planning {

// Differential drive: turn toward the path. With e_lat the signed perpendicular distance of the
// robot to its tracked segment (> 0: left of the path, looking along it) and e_h = wrap(yaw -
// segment direction) (> 0: pointing left of it), the turn command (> 0 = turn left, CCW) is
//   u = clamp(-(k_lateral e_lat + k_heading e_h), -max_turn, max_turn)
// and the setpoints are left = nominal - u, right = nominal + u, each clamped to its bounds
// (moving the right legs faster turns the robot left). Defaults: retuned on carpet in the
// simulator with the live stack's 25 ms command delay and the sampling planners' tuning seeds,
// the best straight + left sum of the grid (docs/planner.md "Differential drive").
struct DifferentialDriveSettings {
  double nominal = 3.5;     // leg rate on the path [rev/s]
  double k_lateral = 16.0;  // [rev/s per m]
  double k_heading = 6.0;   // [rev/s per rad]
  double max_turn = 3.5;    // |u| limit [rev/s]
  ActionBounds left{};      // output clamp per side [rev/s]
  ActionBounds right{};
};

class DifferentialDrive final : public Controller {
 public:
  explicit DifferentialDrive(const DifferentialDriveSettings& settings = {});
  const char* name() const override { return "differential_drive"; }
  using Controller::act;
  // Needs input.task (throws std::invalid_argument without one).
  void act(const ControlInput& input, ControlOutput& out) override;
  const DifferentialDriveSettings& settings() const { return settings_; }

 private:
  DifferentialDriveSettings settings_;
};

// Signed perpendicular offset of (x, y) from the line of segment `segment` (> 0: left of it).
double signed_lateral_offset(const Path& path, int segment, double x, double y);

// The random exploration policy: each step, each side uniform in [min, max]; outside a circle
// of `radius` around (centre_x, centre_y) it steers back toward the centre: to turn left,
// left in [min, min + range_small] and right in [max - range_small, max]; mirrored to turn
// right. The turn direction is the side the centre lies on, seen from the robot's heading.
struct ExploreSettings {
  ActionBounds left{};
  ActionBounds right{};
  double radius = 0.8;  // [m]
  double centre_x = 0.0, centre_y = 0.0;
  // Width of the steer-back ranges [rev/s]; the paper's code used 100 of its setpoint units
  // (crank counts per ms, i.e. 100 / 65.536 = 1.53 rev/s).
  double range_small = 1.5;
  std::uint64_t seed = 1;
};

class Explore final : public Controller {
 public:
  explicit Explore(const ExploreSettings& settings = {});
  const char* name() const override { return "explore"; }
  void reset() override;
  using Controller::act;
  // Works without a task.
  void act(const ControlInput& input, ControlOutput& out) override;
  const ExploreSettings& settings() const { return settings_; }
  // Whether the last act() was outside the circle, and the turn it chose (+1 left, -1 right).
  bool steering_back() const { return steering_back_; }
  int turn_direction() const { return turn_; }

 private:
  ExploreSettings settings_;
  SplitMix64 rng_;
  bool steering_back_ = false;
  int turn_ = 0;
};

}  // namespace roachlab::planning
