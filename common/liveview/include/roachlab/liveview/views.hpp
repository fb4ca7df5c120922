// Derived views of the live topics for viewers: what Foxglove's 3D and Plot panels and the live
// page draw, as JSON messages on "roachlab/view/..." channels, so a viewer needs no CDR decoder
// and no knowledge of roachlab's frames.
//
//   roachlab/view/robot                 foxglove.PoseInFrame   the robot's pose (<= 30 Hz)
//   roachlab/view/trail                 foxglove.PosesInFrame  where it has been (<= 5 Hz)
//   roachlab/view/desired_path          foxglove.PosesInFrame  the planner's path (latched)
//   roachlab/view/predicted_trajectory  foxglove.PosesInFrame  the MPC's prediction of its plan
//   roachlab/view/command               roachlab.LegCommand    left / right leg rates commanded
//   roachlab/view/status                roachlab.LabStatus     terrain, planner state, services
//
// Every pose is in the world frame ("world"), z = 0 for planar ones. Pure logic: the bridge feeds
// samples in with the time it received them and publishes what comes out.
#pragma once

#include <climits>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "roach.h"

namespace roachlab::liveview {

struct ViewChannel {
  std::string topic;
  std::string schema_name;
  std::string schema;  // JSON Schema
};

struct ViewMessage {
  std::string topic;
  std::string json;
};

struct LiveViewSettings {
  double robot_rate_hz = 30;        // robot pose messages at most this often
  double trail_rate_hz = 5;         // trail messages at most this often
  double trail_spacing_m = 0.01;    // a trail point when the robot moved this far
  std::size_t trail_points = 3000;  // the oldest points go first
  double status_rate_hz = 2;        // status messages at most this often
  double service_timeout_s = 5;     // a service silent this long shows as "silent"
};

class LiveView {
 public:
  explicit LiveView(LiveViewSettings settings = {});

  static const std::vector<ViewChannel>& channels();

  std::vector<ViewMessage> on_pose(const roach::RigidBodyPose& p, std::int64_t now_ns);
  std::vector<ViewMessage> on_planner_status(const roach::PlannerStatus& s, std::int64_t now_ns);
  std::vector<ViewMessage> on_planner_path(const roach::PlannerPath& p, std::int64_t now_ns);
  std::vector<ViewMessage> on_command(const roach::MotorCommand& c, std::int64_t now_ns);
  std::vector<ViewMessage> on_service_status(const roach::ServiceStatus& s, std::int64_t now_ns);
  std::vector<ViewMessage> on_ground_truth(const roach::SimGroundTruth& g, std::int64_t now_ns);
  std::vector<ViewMessage> on_features(const roach::TerrainFeatures& f, std::int64_t now_ns);
  // The status view now (services that went silent show so even when nothing arrives).
  std::vector<ViewMessage> tick(std::int64_t now_ns);

  // The newest message of a view, for a client that subscribes later (every view keeps it).
  std::optional<ViewMessage> latest(std::string_view topic) const;
  std::size_t trail_size() const { return trail_.size(); }

  static constexpr std::int64_t kNever = INT64_MIN;  // "not yet" for the throttles

 private:
  struct Service {
    std::string host, state, last_error;
    std::int64_t seen_ns = 0;
  };
  ViewMessage keep(std::string topic, std::string json);
  std::vector<ViewMessage> status_if_due(std::int64_t now_ns, bool force);

  LiveViewSettings settings_;
  std::map<std::string, ViewMessage, std::less<>> latest_;
  std::int64_t last_robot_ns_ = kNever, last_trail_ns_ = kNever, last_status_ns_ = kNever;
  std::deque<std::pair<double, double>> trail_;
  std::map<std::string, Service> services_;
  std::string terrain_ = "unknown", extractor_;
  std::optional<roach::PlannerStatus> planner_;
};

}  // namespace roachlab::liveview
