#include "roachlab/planning/baselines.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace roachlab::planning {

namespace {

double clamp_to(double v, const ActionBounds& b) {
  return std::min(std::max(v, b.min), b.max);
}

void clear_plan(ControlOutput& out) {
  out.sequence.clear();
  out.predicted.clear();
  out.cost = out.cost_distance = out.cost_progress = out.cost_heading = 0.0;
  out.predicted_segment = 0;
  out.planning_seconds = 0.0;
}

}  // namespace

double signed_lateral_offset(const Path& path, int segment, double x, double y) {
  const Point2& s = path.segment_start(segment);
  const double h = path.segment_heading(segment);
  // cross(direction, point - start)
  return std::cos(h) * (y - s.y) - std::sin(h) * (x - s.x);
}

DifferentialDrive::DifferentialDrive(const DifferentialDriveSettings& settings)
    : settings_(settings) {
  if (!(settings_.max_turn >= 0.0) || settings_.left.min > settings_.left.max ||
      settings_.right.min > settings_.right.max)
    throw std::invalid_argument("differential drive: bad settings");
}

void DifferentialDrive::act(const ControlInput& in, ControlOutput& out) {
  if (in.task == nullptr)
    throw std::invalid_argument("differential drive: act() needs a task (path)");
  const Path& path = in.task->path;
  const int seg = std::min(std::max(in.segment, 0), path.segment_count() - 1);
  const double x = in.state[state::kX];
  const double y = in.state[state::kY];
  const double yaw = state::yaw_of(in.state);
  const double e_lat = signed_lateral_offset(path, seg, x, y);
  const double e_h = state::wrap_angle(yaw - path.segment_heading(seg));
  double u = -(settings_.k_lateral * e_lat + settings_.k_heading * e_h);
  u = std::min(std::max(u, -settings_.max_turn), settings_.max_turn);
  clear_plan(out);
  out.action = {clamp_to(settings_.nominal - u, settings_.left),
                clamp_to(settings_.nominal + u, settings_.right)};
}

Explore::Explore(const ExploreSettings& settings) : settings_(settings), rng_(settings.seed) {
  if (settings_.left.min > settings_.left.max || settings_.right.min > settings_.right.max ||
      !(settings_.range_small >= 0.0) || !(settings_.radius >= 0.0))
    throw std::invalid_argument("explore: bad settings");
}

void Explore::reset() {
  rng_ = SplitMix64(settings_.seed);
  steering_back_ = false;
  turn_ = 0;
}

void Explore::act(const ControlInput& in, ControlOutput& out) {
  clear_plan(out);
  const double dx = settings_.centre_x - in.state[state::kX];
  const double dy = settings_.centre_y - in.state[state::kY];
  const ActionBounds& L = settings_.left;
  const ActionBounds& R = settings_.right;
  steering_back_ = std::hypot(dx, dy) > settings_.radius;
  if (!steering_back_) {
    turn_ = 0;
    out.action = {rng_.uniform(L.min, L.max), rng_.uniform(R.min, R.max)};
    return;
  }
  const double bearing = state::wrap_angle(std::atan2(dy, dx) - state::yaw_of(in.state));
  turn_ = bearing >= 0.0 ? 1 : -1;
  const double rs = settings_.range_small;
  if (turn_ > 0) {  // turn left: slow left legs, fast right legs
    out.action = {rng_.uniform(L.min, std::min(L.min + rs, L.max)),
                  rng_.uniform(std::max(R.max - rs, R.min), R.max)};
  } else {
    out.action = {rng_.uniform(std::max(L.max - rs, L.min), L.max),
                  rng_.uniform(R.min, std::min(R.min + rs, R.max))};
  }
}

}  // namespace roachlab::planning
