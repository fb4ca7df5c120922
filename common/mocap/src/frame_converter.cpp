#include "roachlab/mocap/frame_converter.hpp"

#include <algorithm>
#include <cmath>

namespace roachlab::mocap {
namespace {

bool finite(const protocol::natnet::RigidBodyData& b) {
  return std::isfinite(b.position.x) && std::isfinite(b.position.y) &&
         std::isfinite(b.position.z) && std::isfinite(b.orientation.x) &&
         std::isfinite(b.orientation.y) && std::isfinite(b.orientation.z) &&
         std::isfinite(b.orientation.w);
}

}  // namespace

roach::Vector3 to_world(const protocol::natnet::Vec3& p, UpAxis up) {
  roach::Vector3 v;
  if (up == UpAxis::kY) {
    v.x(p.x);
    v.y(-static_cast<double>(p.z));
    v.z(p.y);
  } else {
    v.x(p.x);
    v.y(p.y);
    v.z(p.z);
  }
  return v;
}

roach::Quaternion to_world(const protocol::natnet::Quat& q, UpAxis up) {
  roach::Quaternion out;
  if (up == UpAxis::kY) {
    // q_c * q * q_c^-1 with q_c = +90 deg about X: the vector part rotates like a position,
    // the scalar part is unchanged.
    out.x(q.x);
    out.y(-static_cast<double>(q.z));
    out.z(q.y);
    out.w(q.w);
  } else {
    out.x(q.x);
    out.y(q.y);
    out.z(q.z);
    out.w(q.w);
  }
  return out;
}

void FrameConverter::set_model(const protocol::natnet::ModelDef& model) {
  names_.clear();
  for (const auto* body : model.rigid_bodies())
    names_[body->id] = body->name;
}

std::string FrameConverter::name_of(std::int32_t id) const {
  const auto it = names_.find(id);
  return it == names_.end() ? std::string() : it->second;
}

std::vector<roach::RigidBodyPose> FrameConverter::convert(
    const protocol::natnet::FrameOfData& frame, std::int64_t receive_time_ns) {
  ++counters_.frames;
  if (last_frame_) {
    const std::int64_t step = static_cast<std::int64_t>(frame.frame_number) - *last_frame_;
    if (step > 1)
      counters_.dropped_frames += static_cast<std::uint64_t>(step - 1);
    if (step <= 0)
      ++counters_.out_of_order;
  }
  last_frame_ = frame.frame_number;

  float latency_s = -1.0F;  // unknown
  if (config_.clock_frequency_hz > 0.0 && frame.transmit_timestamp > frame.camera_mid_exposure &&
      frame.camera_mid_exposure != 0) {
    latency_s = static_cast<float>(
        static_cast<double>(frame.transmit_timestamp - frame.camera_mid_exposure) /
        config_.clock_frequency_hz);
  } else if (frame.software_latency > 0.0F) {
    latency_s = frame.software_latency;  // streams before 3.0
  }
  const std::int64_t mid_exposure_ns =
      latency_s >= 0.0F ? receive_time_ns - static_cast<std::int64_t>(latency_s * 1e9)
                        : receive_time_ns;

  std::vector<roach::RigidBodyPose> out;
  for (const auto& body : frame.rigid_bodies) {
    if (!config_.body_ids.empty() && std::find(config_.body_ids.begin(), config_.body_ids.end(),
                                               body.id) == config_.body_ids.end()) {
      continue;
    }
    roach::RigidBodyPose pose;
    pose.body_id(body.id);
    pose.name(name_of(body.id).substr(0, 64));
    pose.frame_number(static_cast<std::uint32_t>(frame.frame_number));
    pose.frame(roach::FRAME_WORLD_Z_UP);
    const bool valid = body.tracking_valid() && finite(body);
    if (valid) {
      pose.position_m(to_world(body.position, config_.up));
      pose.orientation(to_world(body.orientation, config_.up));
    } else {
      roach::Quaternion identity;
      identity.w(1.0);
      pose.orientation(identity);  // position stays 0: an untracked body has no pose
    }
    pose.mean_marker_error_m(std::isfinite(body.mean_error) ? body.mean_error : -1.0F);
    pose.tracking_valid(valid);
    pose.system_latency_s(latency_s);
    pose.camera_mid_exposure_time_ns(mid_exposure_ns);
    pose.receive_time_ns(receive_time_ns);
    if (!valid)
      ++counters_.invalid_bodies;
    ++counters_.bodies_published;
    out.push_back(pose);
  }
  return out;
}

}  // namespace roachlab::mocap
