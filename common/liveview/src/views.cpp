#include "roachlab/liveview/views.hpp"

#include <cmath>

#include "roachlab/core/json_text.hpp"
#include "roachlab/dds/status_reporter.hpp"

namespace roachlab::liveview {
namespace {

constexpr const char* kRobot = "roachlab/view/robot";
constexpr const char* kTrail = "roachlab/view/trail";
constexpr const char* kPath = "roachlab/view/desired_path";
constexpr const char* kPredicted = "roachlab/view/predicted_trajectory";
constexpr const char* kCommand = "roachlab/view/command";
constexpr const char* kStatus = "roachlab/view/status";

std::string num(double v) {
  return json_number(v, 9);
}

std::string stamp(std::int64_t ns) {
  const std::int64_t sec = ns / 1'000'000'000;
  return "{\"sec\":" + std::to_string(sec) +
         ",\"nsec\":" + std::to_string(ns - sec * 1'000'000'000) + "}";
}

std::string pose_json(double x, double y, double z, double qx, double qy, double qz, double qw) {
  return "{\"position\":{\"x\":" + num(x) + ",\"y\":" + num(y) + ",\"z\":" + num(z) +
         "},\"orientation\":{\"x\":" + num(qx) + ",\"y\":" + num(qy) + ",\"z\":" + num(qz) +
         ",\"w\":" + num(qw) + "}}";
}

std::string planar_pose(double x, double y, double yaw) {
  return pose_json(x, y, 0, 0, 0, std::sin(yaw / 2), std::cos(yaw / 2));
}

// foxglove.PosesInFrame from planar points; the heading of each is towards the next.
template <class Points>
std::string poses_in_frame(std::int64_t ns, const Points& pts) {
  std::string out = "{\"timestamp\":" + stamp(ns) + ",\"frame_id\":\"world\",\"poses\":[";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto& a = pts[i];
    const auto& b = pts[i + 1 < pts.size() ? i + 1 : i];
    const auto& c = pts[i > 0 ? i - 1 : i];
    const double yaw = i + 1 < pts.size() ? std::atan2(b.second - a.second, b.first - a.first)
                                          : std::atan2(a.second - c.second, a.first - c.first);
    if (i > 0)
      out += ',';
    out += planar_pose(a.first, a.second, yaw);
  }
  out += "]}";
  return out;
}

bool due(std::int64_t& last, std::int64_t now, double rate_hz) {
  if (last != LiveView::kNever && static_cast<double>(now - last) < 1e9 / rate_hz)
    return false;
  last = now;
  return true;
}

const char* kPoseSchema =
    R"({"title":"foxglove.PoseInFrame","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"frame_id":{"type":"string"},"pose":{"type":"object","properties":{"position":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"orientation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}}}})";
const char* kPosesSchema =
    R"({"title":"foxglove.PosesInFrame","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"frame_id":{"type":"string"},"poses":{"type":"array","items":{"type":"object","properties":{"position":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"orientation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}}}}})";
const char* kCommandSchema =
    R"({"title":"roachlab.LegCommand","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"left_rate_hz":{"type":"number","description":"rev/s"},"right_rate_hz":{"type":"number","description":"rev/s"},"source":{"type":"string"}}})";
const char* kStatusSchema =
    R"({"title":"roachlab.LabStatus","type":"object","properties":{"timestamp":{"type":"object"},"terrain":{"type":"string"},"extractor":{"type":"string"},"planner":{"type":"object","properties":{"planner":{"type":"string"},"active":{"type":"boolean"},"stop_reason":{"type":"string"},"step":{"type":"integer"},"planning_time_s":{"type":"number"}}},"services":{"type":"array","items":{"type":"object","properties":{"service":{"type":"string"},"host":{"type":"string"},"state":{"type":"string"},"last_error":{"type":"string"},"age_s":{"type":"number"}}}}}})";

}  // namespace

LiveView::LiveView(LiveViewSettings settings) : settings_(settings) {}

const std::vector<ViewChannel>& LiveView::channels() {
  static const std::vector<ViewChannel> c{
      {kRobot, "foxglove.PoseInFrame", kPoseSchema},
      {kTrail, "foxglove.PosesInFrame", kPosesSchema},
      {kPath, "foxglove.PosesInFrame", kPosesSchema},
      {kPredicted, "foxglove.PosesInFrame", kPosesSchema},
      {kCommand, "roachlab.LegCommand", kCommandSchema},
      {kStatus, "roachlab.LabStatus", kStatusSchema},
  };
  return c;
}

ViewMessage LiveView::keep(std::string topic, std::string json) {
  ViewMessage m{std::move(topic), std::move(json)};
  latest_[m.topic] = m;
  return m;
}

std::optional<ViewMessage> LiveView::latest(std::string_view topic) const {
  auto it = latest_.find(topic);
  if (it == latest_.end())
    return std::nullopt;
  return it->second;
}

std::vector<ViewMessage> LiveView::on_pose(const roach::RigidBodyPose& p, std::int64_t now_ns) {
  std::vector<ViewMessage> out;
  if (!p.tracking_valid())
    return out;
  const double x = p.position_m().x(), y = p.position_m().y();
  if (!std::isfinite(x) || !std::isfinite(y))
    return out;
  if (trail_.empty() ||
      std::hypot(x - trail_.back().first, y - trail_.back().second) >= settings_.trail_spacing_m) {
    trail_.emplace_back(x, y);
    while (trail_.size() > settings_.trail_points)
      trail_.pop_front();
  }
  if (due(last_robot_ns_, now_ns, settings_.robot_rate_hz)) {
    const auto& q = p.orientation();
    out.push_back(keep(kRobot, "{\"timestamp\":" + stamp(p.receive_time_ns()) +
                                   ",\"frame_id\":\"world\",\"pose\":" +
                                   pose_json(x, y, p.position_m().z(), q.x(), q.y(), q.z(), q.w()) +
                                   "}"));
  }
  if (due(last_trail_ns_, now_ns, settings_.trail_rate_hz))
    out.push_back(keep(kTrail, poses_in_frame(now_ns, trail_)));
  return out;
}

std::vector<ViewMessage> LiveView::on_planner_status(const roach::PlannerStatus& s,
                                                     std::int64_t now_ns) {
  planner_ = s;
  std::vector<std::pair<double, double>> pts;
  for (const auto& p : s.predicted_trajectory())
    pts.emplace_back(p.x(), p.y());
  std::vector<ViewMessage> out{keep(kPredicted, poses_in_frame(s.stamp_ns(), pts))};
  for (auto& m : status_if_due(now_ns, false))
    out.push_back(std::move(m));
  return out;
}

std::vector<ViewMessage> LiveView::on_planner_path(const roach::PlannerPath& p, std::int64_t) {
  std::vector<std::pair<double, double>> pts;
  for (const auto& w : p.waypoints())
    pts.emplace_back(w.x(), w.y());
  return {keep(kPath, poses_in_frame(p.stamp_ns(), pts))};
}

std::vector<ViewMessage> LiveView::on_command(const roach::MotorCommand& c, std::int64_t) {
  std::string json = "{\"timestamp\":" + stamp(c.issue_time_ns()) +
                     ",\"left_rate_hz\":" + num(c.left_rate_hz()) +
                     ",\"right_rate_hz\":" + num(c.right_rate_hz()) + ",\"source\":";
  append_json_string(json, c.source().to_string());
  json += '}';
  return {keep(kCommand, std::move(json))};
}

std::vector<ViewMessage> LiveView::on_service_status(const roach::ServiceStatus& s,
                                                     std::int64_t now_ns) {
  auto& svc = services_[s.service().to_string()];
  const std::string state = dds::service_state_name(s.state());
  const bool changed = svc.state != state;
  svc.host = s.host().to_string();
  svc.state = state;
  svc.last_error = s.last_error().to_string();
  svc.seen_ns = now_ns;
  return status_if_due(now_ns, changed);
}

std::vector<ViewMessage> LiveView::on_ground_truth(const roach::SimGroundTruth& g,
                                                   std::int64_t now_ns) {
  const bool changed = terrain_ != g.terrain().to_string();
  terrain_ = g.terrain().to_string();
  return status_if_due(now_ns, changed);
}

std::vector<ViewMessage> LiveView::on_features(const roach::TerrainFeatures& f,
                                               std::int64_t now_ns) {
  extractor_ = f.extractor().to_string();
  return status_if_due(now_ns, false);
}

std::vector<ViewMessage> LiveView::tick(std::int64_t now_ns) {
  return status_if_due(now_ns, false);
}

std::vector<ViewMessage> LiveView::status_if_due(std::int64_t now_ns, bool force) {
  if (!force && !due(last_status_ns_, now_ns, settings_.status_rate_hz))
    return {};
  last_status_ns_ = now_ns;
  std::string json = "{\"timestamp\":" + stamp(now_ns) + ",\"terrain\":";
  append_json_string(json, terrain_);
  json += ",\"extractor\":";
  append_json_string(json, extractor_);
  json += ",\"planner\":";
  if (planner_) {
    json += "{\"planner\":";
    append_json_string(json, planner_->planner().to_string());
    json +=
        std::string(",\"active\":") + (planner_->active() ? "true" : "false") + ",\"stop_reason\":";
    append_json_string(json, planner_->stop_reason().to_string());
    json += ",\"step\":" + std::to_string(planner_->step()) +
            ",\"planning_time_s\":" + num(planner_->planning_time_s()) + "}";
  } else {
    json += "null";
  }
  json += ",\"services\":[";
  bool first = true;
  for (const auto& [name, s] : services_) {
    const double age = static_cast<double>(now_ns - s.seen_ns) * 1e-9;
    json += first ? "{" : ",{";
    first = false;
    json += "\"service\":";
    append_json_string(json, name);
    json += ",\"host\":";
    append_json_string(json, s.host);
    json += ",\"state\":";
    append_json_string(json, age > settings_.service_timeout_s ? "silent" : s.state);
    json += ",\"last_error\":";
    append_json_string(json, s.last_error);
    json += ",\"age_s\":" + num(age) + "}";
  }
  json += "]}";
  return {keep(kStatus, std::move(json))};
}

}  // namespace roachlab::liveview
