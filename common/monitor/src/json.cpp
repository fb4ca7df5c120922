#include "roachlab/monitor/json.hpp"

#include <cmath>
#include <cstdio>
#include <type_traits>

#include "roachlab/core/json_text.hpp"

namespace roachlab::monitor {

std::string json_number(double v) {
  return roachlab::json_number(v, 17);
}

std::string json_number(float v) {
  return roachlab::json_number(static_cast<double>(v), 9);
}

namespace {

const char* name_of(roach::DriveMode v) {
  switch (v) {
    case roach::DRIVE_STOP:
      return "DRIVE_STOP";
    case roach::DRIVE_VELOCITY:
      return "DRIVE_VELOCITY";
    case roach::DRIVE_PWM:
      return "DRIVE_PWM";
  }
  return nullptr;
}
const char* name_of(roach::FrameConvention v) {
  switch (v) {
    case roach::FRAME_WORLD_Z_UP:
      return "FRAME_WORLD_Z_UP";
    case roach::FRAME_MOCAP_Y_UP:
      return "FRAME_MOCAP_Y_UP";
  }
  return nullptr;
}
const char* name_of(roach::ImageEncoding v) {
  switch (v) {
    case roach::IMAGE_MONO8:
      return "IMAGE_MONO8";
    case roach::IMAGE_BGR8:
      return "IMAGE_BGR8";
    case roach::IMAGE_JPEG:
      return "IMAGE_JPEG";
  }
  return nullptr;
}
const char* name_of(roach::PlannerMode v) {
  switch (v) {
    case roach::PLANNER_STOP:
      return "PLANNER_STOP";
    case roach::PLANNER_MPC:
      return "PLANNER_MPC";
    case roach::PLANNER_DIFF_DRIVE:
      return "PLANNER_DIFF_DRIVE";
    case roach::PLANNER_EXPLORE:
      return "PLANNER_EXPLORE";
  }
  return nullptr;
}
const char* name_of(roach::ServiceState v) {
  switch (v) {
    case roach::SERVICE_STARTING:
      return "SERVICE_STARTING";
    case roach::SERVICE_RUNNING:
      return "SERVICE_RUNNING";
    case roach::SERVICE_DEGRADED:
      return "SERVICE_DEGRADED";
    case roach::SERVICE_FAILSAFE:
      return "SERVICE_FAILSAFE";
    case roach::SERVICE_STOPPING:
      return "SERVICE_STOPPING";
    case roach::SERVICE_ERROR:
      return "SERVICE_ERROR";
  }
  return nullptr;
}

// Appends "key":value pairs to one JSON object.
class Obj {
 public:
  Obj() : out_("{") {}
  Obj& raw(const char* key, const std::string& json) {
    if (!first_)
      out_ += ',';
    first_ = false;
    out_ += '"';
    out_ += key;
    out_ += "\":";
    out_ += json;
    return *this;
  }
  template <class T>
  Obj& num(const char* key, T v) {
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, float>) {
      return raw(key, json_number(v));
    } else if constexpr (std::is_same_v<T, bool>) {
      return raw(key, v ? "true" : "false");
    } else {
      return raw(key, std::to_string(v));
    }
  }
  Obj& str(const char* key, const std::string& v) { return raw(key, json_string(v)); }
  // An enum by its IDL name; an out-of-range value (a newer peer) as its number.
  template <class E>
  Obj& enumeration(const char* key, E v) {
    const char* n = name_of(v);
    return n != nullptr ? raw(key, json_string(n))
                        : raw(key, std::to_string(static_cast<long long>(v)));
  }
  std::string done() { return out_ + "}"; }

 private:
  std::string out_;
  bool first_ = true;
};

template <class Seq, class F>
std::string array(const Seq& seq, F&& element) {
  std::string out = "[";
  bool first = true;
  for (const auto& e : seq) {
    if (!first)
      out += ',';
    first = false;
    out += element(e);
  }
  return out + "]";
}

std::string vec3(const roach::Vector3& v) {
  return Obj().num("x", v.x()).num("y", v.y()).num("z", v.z()).done();
}
std::string quat(const roach::Quaternion& q) {
  return Obj().num("x", q.x()).num("y", q.y()).num("z", q.z()).num("w", q.w()).done();
}
std::string pose2(const roach::Pose2& p) {
  return Obj().num("x", p.x()).num("y", p.y()).num("yaw", p.yaw()).done();
}

}  // namespace

std::string to_json(const roach::MotorCommand& v, const JsonSettings&) {
  return Obj()
      .num("robot_id", v.robot_id())
      .num("sequence_number", v.sequence_number())
      .num("issue_time_ns", v.issue_time_ns())
      .num("expiry_time_ns", v.expiry_time_ns())
      .enumeration("mode", v.mode())
      .num("left_rate_hz", v.left_rate_hz())
      .num("right_rate_hz", v.right_rate_hz())
      .num("left_pwm", v.left_pwm())
      .num("right_pwm", v.right_pwm())
      .str("source", v.source().to_string())
      .num("input_time_ns", v.input_time_ns())
      .done();
}

std::string to_json(const roach::RobotTelemetry& v, const JsonSettings&) {
  return Obj()
      .num("robot_id", v.robot_id())
      .num("sample_index", v.sample_index())
      .num("robot_time_us", v.robot_time_us())
      .num("command_send_time_ns", v.command_send_time_ns())
      .num("gateway_receive_time_ns", v.gateway_receive_time_ns())
      .num("crank_angle_left_rad", v.crank_angle_left_rad())
      .num("crank_angle_right_rad", v.crank_angle_right_rad())
      .num("crank_rate_left_rad_s", v.crank_rate_left_rad_s())
      .num("crank_rate_right_rad_s", v.crank_rate_right_rad_s())
      .num("commanded_angle_left_rad", v.commanded_angle_left_rad())
      .num("commanded_angle_right_rad", v.commanded_angle_right_rad())
      .num("pwm_left", v.pwm_left())
      .num("pwm_right", v.pwm_right())
      .raw("gyro_rad_s", vec3(v.gyro_rad_s()))
      .raw("accel_m_s2", vec3(v.accel_m_s2()))
      .num("bemf_left_v", v.bemf_left_v())
      .num("bemf_right_v", v.bemf_right_v())
      .num("battery_v", v.battery_v())
      .num("raw_pos_left", v.raw_pos_left())
      .num("raw_pos_right", v.raw_pos_right())
      .num("raw_compos_left", v.raw_compos_left())
      .num("raw_compos_right", v.raw_compos_right())
      .num("raw_duty_left", v.raw_duty_left())
      .num("raw_duty_right", v.raw_duty_right())
      .num("raw_gyro_x", v.raw_gyro_x())
      .num("raw_gyro_y", v.raw_gyro_y())
      .num("raw_gyro_z", v.raw_gyro_z())
      .num("raw_accel_x", v.raw_accel_x())
      .num("raw_accel_y", v.raw_accel_y())
      .num("raw_accel_z", v.raw_accel_z())
      .num("raw_bemf_left", v.raw_bemf_left())
      .num("raw_bemf_right", v.raw_bemf_right())
      .num("raw_vbatt", v.raw_vbatt())
      .num("rssi_dbm", v.rssi_dbm())
      .done();
}

std::string to_json(const roach::RigidBodyPose& v, const JsonSettings&) {
  return Obj()
      .num("body_id", v.body_id())
      .str("name", v.name().to_string())
      .num("frame_number", v.frame_number())
      .enumeration("frame", v.frame())
      .raw("position_m", vec3(v.position_m()))
      .raw("orientation", quat(v.orientation()))
      .num("mean_marker_error_m", v.mean_marker_error_m())
      .num("tracking_valid", v.tracking_valid())
      .num("system_latency_s", v.system_latency_s())
      .num("camera_mid_exposure_time_ns", v.camera_mid_exposure_time_ns())
      .num("receive_time_ns", v.receive_time_ns())
      .done();
}

std::string to_json(const roach::CameraImage& v, const JsonSettings& o) {
  Obj obj;
  obj.num("camera_id", v.camera_id())
      .num("frame_number", v.frame_number())
      .num("width", v.width())
      .num("height", v.height())
      .enumeration("encoding", v.encoding())
      .num("step", v.step())
      .num("data_bytes", v.data().size());
  if (o.full)
    obj.raw("data", array(v.data(), [](std::uint8_t b) { return std::to_string(b); }));
  return obj.num("capture_time_ns", v.capture_time_ns()).done();
}

std::string to_json(const roach::TerrainFeatures& v, const JsonSettings&) {
  return Obj()
      .num("source_id", v.source_id())
      .num("frame_number", v.frame_number())
      .raw("features", array(v.features(), [](float f) { return json_number(f); }))
      .str("extractor", v.extractor().to_string())
      .num("capture_time_ns", v.capture_time_ns())
      .num("publish_time_ns", v.publish_time_ns())
      .done();
}

std::string to_json(const roach::PathSpec& v, const JsonSettings&) {
  const auto& w = v.weights();
  return Obj()
      .num("robot_id", v.robot_id())
      .num("revision", v.revision())
      .str("name", v.name().to_string())
      .num("relative_to_start", v.relative_to_start())
      .raw("waypoints", array(v.waypoints(),
                              [](const roach::Point2& p) {
                                return Obj().num("x", p.x()).num("y", p.y()).done();
                              }))
      .raw("weights", Obj()
                          .num("perpendicular", w.perpendicular())
                          .num("forward", w.forward())
                          .num("heading", w.heading())
                          .done())
      .done();
}

std::string to_json(const roach::PlannerPath& v, const JsonSettings&) {
  return Obj()
      .num("robot_id", v.robot_id())
      .num("revision", v.revision())
      .str("name", v.name().to_string())
      .raw("waypoints", array(v.waypoints(),
                              [](const roach::Point2& p) {
                                return Obj().num("x", p.x()).num("y", p.y()).done();
                              }))
      .num("stamp_ns", v.stamp_ns())
      .done();
}

std::string to_json(const roach::PlannerStatus& v, const JsonSettings&) {
  const auto& c = v.predicted_cost();
  return Obj()
      .num("robot_id", v.robot_id())
      .enumeration("mode", v.mode())
      .num("step", v.step())
      .num("active", v.active())
      .str("stop_reason", v.stop_reason().to_string())
      .raw("best_actions", array(v.best_actions(),
                                 [](const roach::ActionPair& a) {
                                   return Obj()
                                       .num("left_rate_hz", a.left_rate_hz())
                                       .num("right_rate_hz", a.right_rate_hz())
                                       .done();
                                 }))
      .raw("predicted_trajectory", array(v.predicted_trajectory(), pose2))
      .raw("predicted_cost", Obj()
                                 .num("total", c.total())
                                 .num("perpendicular", c.perpendicular())
                                 .num("forward", c.forward())
                                 .num("heading", c.heading())
                                 .done())
      .num("path_segment", v.path_segment())
      .num("planning_time_s", v.planning_time_s())
      .num("candidates", v.candidates())
      .num("pose_age_s", v.pose_age_s())
      .num("telemetry_age_s", v.telemetry_age_s())
      .num("features_age_s", v.features_age_s())
      .num("stamp_ns", v.stamp_ns())
      .done();
}

std::string to_json(const roach::ServiceStatus& v, const JsonSettings&) {
  return Obj()
      .str("service", v.service().to_string())
      .str("host", v.host().to_string())
      .num("pid", v.pid())
      .enumeration("state", v.state())
      .raw("counters",
           array(v.counters(),
                 [](const roach::Counter& c) {
                   return Obj().str("name", c.name().to_string()).num("value", c.value()).done();
                 }))
      .str("last_error", v.last_error().to_string())
      .num("stamp_ns", v.stamp_ns())
      .done();
}

std::string to_json(const roach::SimGroundTruth& v, const JsonSettings&) {
  return Obj()
      .num("robot_id", v.robot_id())
      .num("run", v.run())
      .num("sim_time_s", v.sim_time_s())
      .raw("position_m", vec3(v.position_m()))
      .raw("orientation", quat(v.orientation()))
      .raw("velocity_m_s", vec3(v.velocity_m_s()))
      .raw("angular_velocity_rad_s", vec3(v.angular_velocity_rad_s()))
      .num("crank_angle_left_rad", v.crank_angle_left_rad())
      .num("crank_angle_right_rad", v.crank_angle_right_rad())
      .num("crank_rate_left_rad_s", v.crank_rate_left_rad_s())
      .num("crank_rate_right_rad_s", v.crank_rate_right_rad_s())
      .num("battery_v", v.battery_v())
      .str("terrain", v.terrain().to_string())
      .num("stamp_ns", v.stamp_ns())
      .done();
}

std::string to_json(const roach::SimControl& v, const JsonSettings&) {
  return Obj()
      .num("robot_id", v.robot_id())
      .num("request_id", v.request_id())
      .num("seed", v.seed())
      .num("random_start", v.random_start())
      .raw("start", pose2(v.start()))
      .done();
}

}  // namespace roachlab::monitor
