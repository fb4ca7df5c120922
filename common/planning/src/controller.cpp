#include "roachlab/planning/controller.hpp"

namespace roachlab::planning {

Task make_task(PathKind kind, const Pose2& start, double scale) {
  return Task{make_path(kind, start, scale), default_weights(kind)};
}

void StopController::act(const ControlInput&, ControlOutput& out) {
  out.action = {0.0, 0.0};
  out.sequence.clear();
  out.predicted.clear();
  out.cost = out.cost_distance = out.cost_progress = out.cost_heading = 0.0;
  out.predicted_segment = 0;
  out.planning_seconds = 0.0;
}

}  // namespace roachlab::planning
