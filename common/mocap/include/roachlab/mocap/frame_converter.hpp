// Decoded NatNet frames -> RigidBodyPose samples in the roachlab world frame, with the mocap
// service's counters. Pure: the service hands in frames and receive times.
//
// Frames. Motive streams Y-up by default; roachlab's world is Z-up (docs/topics.md). With
// UpAxis::kY the converter rotates +90 degrees about X: p_world = (x, -z, y), and the orientation
// by the same rotation on both sides (q_c * q * q_c^-1), so a rigid body created in a Y-up Motive
// with identity orientation is identity in the Z-up world too (body +X forward, +Z up). With
// UpAxis::kZ (Motive set to Z-up) values pass unchanged.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "roach.h"
#include "roachlab/protocol/natnet.hpp"

namespace roachlab::mocap {

enum class UpAxis { kY, kZ };

struct ConverterSettings {
  UpAxis up = UpAxis::kY;
  std::vector<std::int32_t> body_ids;  // rigid bodies to publish; empty = every body in the frame
  double clock_frequency_hz = 0.0;     // SERVERINFO high-resolution clock; 0 = unknown
};

struct FrameCounters {
  std::uint64_t frames = 0;          // frames converted
  std::uint64_t dropped_frames = 0;  // frame-number gaps (frames the mocap sent that we missed)
  std::uint64_t out_of_order = 0;    // frame number went backwards (reordering or Motive restart)
  std::uint64_t bodies_published = 0;
  std::uint64_t invalid_bodies = 0;  // published with tracking_valid = false
};

class FrameConverter {
 public:
  explicit FrameConverter(ConverterSettings config = {}) : config_(std::move(config)) {}

  // Rigid-body names from a MODELDEF (bodies not named there publish an empty name).
  void set_model(const protocol::natnet::ModelDef& model);
  void set_clock_frequency(double hz) { config_.clock_frequency_hz = hz; }

  // One pose per configured body present in the frame. A body that is not tracked in this frame,
  // or whose numbers are not finite, is published with tracking_valid = false (never held).
  std::vector<roach::RigidBodyPose> convert(const protocol::natnet::FrameOfData& frame,
                                            std::int64_t receive_time_ns);

  const FrameCounters& counters() const { return counters_; }
  const ConverterSettings& config() const { return config_; }
  std::string name_of(std::int32_t id) const;

 private:
  ConverterSettings config_;
  std::map<std::int32_t, std::string> names_;
  std::optional<std::int32_t> last_frame_;
  FrameCounters counters_;
};

// The Y-up -> Z-up change of frame on its own (for tests and tools).
roach::Vector3 to_world(const protocol::natnet::Vec3& p, UpAxis up);
roach::Quaternion to_world(const protocol::natnet::Quat& q, UpAxis up);

}  // namespace roachlab::mocap
