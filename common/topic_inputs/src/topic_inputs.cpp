#include "roachlab/topic_inputs/topic_inputs.hpp"

#include <stdexcept>

namespace roachlab::topic_inputs {

double RobotClock::seconds(std::uint32_t time_us) {
  if (have_last_) {
    unwrapped_us_ += static_cast<std::int32_t>(time_us - last_us_);
  } else {
    unwrapped_us_ = time_us;
    have_last_ = true;
  }
  last_us_ = time_us;
  return static_cast<double>(unwrapped_us_) * 1e-6;
}

state::PoseSample TopicSampleConverter::pose(const roach::RigidBodyPose& p) {
  state::PoseSample s;
  s.t = static_cast<double>(p.receive_time_ns()) * 1e-9;
  s.x = p.position_m().x();
  s.y = p.position_m().y();
  s.z = p.position_m().z();
  s.qx = p.orientation().x();
  s.qy = p.orientation().y();
  s.qz = p.orientation().z();
  s.qw = p.orientation().w();
  s.valid = p.tracking_valid();
  return s;
}

state::TelemetrySample TopicSampleConverter::telemetry(const roach::RobotTelemetry& t) {
  state::TelemetrySample s;
  s.t = clock_.seconds(t.robot_time_us());
  s.crank_left_rad = t.crank_angle_left_rad();
  s.crank_right_rad = t.crank_angle_right_rad();
  s.gyro_x = t.gyro_rad_s().x();
  s.gyro_y = t.gyro_rad_s().y();
  s.gyro_z = t.gyro_rad_s().z();
  s.bemf_left_v = t.bemf_left_v();
  s.bemf_right_v = t.bemf_right_v();
  s.battery_v = t.battery_v();
  return s;
}

planning::LoopInputs TopicSampleConverter::inputs(
    const std::optional<roach::RigidBodyPose>& pose,
    const std::optional<roach::RobotTelemetry>& telemetry, std::int64_t now_ns) {
  planning::LoopInputs in;
  if (pose) {
    in.pose = TopicSampleConverter::pose(*pose);
    in.pose_age_s = static_cast<double>(now_ns - pose->receive_time_ns()) * 1e-9;
  }
  if (telemetry) {
    in.telemetry = TopicSampleConverter::telemetry(*telemetry);
    in.telemetry_age_s = static_cast<double>(now_ns - telemetry->gateway_receive_time_ns()) * 1e-9;
  }
  return in;
}

state::Action executed_action(const std::optional<roach::MotorCommand>& c, std::int64_t now_ns) {
  if (c && c->mode() == roach::DRIVE_VELOCITY && c->expiry_time_ns() > now_ns)
    return {c->left_rate_hz(), c->right_rate_hz()};
  return {0.0, 0.0};
}

RecorderStep::RecorderStep(planning::InputLimits limits, int feature_dim)
    : input_(limits), feature_dim_(feature_dim) {
  if (feature_dim < 0)
    throw std::invalid_argument("recorder: feature_dim must be >= 0");
}

RecorderTick RecorderStep::update(const std::optional<roach::RigidBodyPose>& pose,
                                  const std::optional<roach::RobotTelemetry>& telemetry,
                                  const std::optional<roach::TerrainFeatures>& features,
                                  const std::optional<roach::MotorCommand>& command,
                                  std::int64_t now_ns) {
  RecorderTick tick;
  // Converted every tick, so the robot clock is unwrapped whatever the gating decides.
  const planning::LoopInputs in = converter_.inputs(pose, telemetry, now_ns);
  if (feature_dim_ > 0 &&
      !(features && static_cast<int>(features->features().size()) == feature_dim_)) {
    input_.reset();
    tick.features_missing = true;
    return tick;
  }
  const planning::AssembledState a = input_.update(in);
  if (!a.ok()) {
    tick.reason = a.reason;
    return tick;
  }
  tick.state = a.state;
  tick.action = a.rates_defined ? RecordAction::kRow : RecordAction::kSeed;
  tick.command = executed_action(command, now_ns);
  return tick;
}

}  // namespace roachlab::topic_inputs
