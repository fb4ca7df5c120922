// JSON encoders for every IDL type (one object per sample, field names as in idl/roach.idl).
// Doubles print with 17 significant digits and floats with 9, so parsing the text gives back
// the same value; a non-finite number prints as null (JSON has no NaN). Enums print as their
// IDL names, sequences as arrays, keys as in the IDL. CameraImage prints its metadata and
// "data_bytes" instead of the pixels unless `full` is set.
#pragma once

#include <string>

#include "roach.h"
#include "roachlab/core/json_text.hpp"

namespace roachlab::monitor {

struct JsonSettings {
  bool full = false;  // CameraImage: include the pixel bytes as an array
};

std::string to_json(const roach::MotorCommand& v, const JsonSettings& o = {});
std::string to_json(const roach::RobotTelemetry& v, const JsonSettings& o = {});
std::string to_json(const roach::RigidBodyPose& v, const JsonSettings& o = {});
std::string to_json(const roach::CameraImage& v, const JsonSettings& o = {});
std::string to_json(const roach::TerrainFeatures& v, const JsonSettings& o = {});
std::string to_json(const roach::PathSpec& v, const JsonSettings& o = {});
std::string to_json(const roach::PlannerStatus& v, const JsonSettings& o = {});
std::string to_json(const roach::ServiceStatus& v, const JsonSettings& o = {});
std::string to_json(const roach::SimGroundTruth& v, const JsonSettings& o = {});
std::string to_json(const roach::SimControl& v, const JsonSettings& o = {});
std::string to_json(const roach::PlannerPath& v, const JsonSettings& o = {});

// Building blocks, also used by the monitor's own JSON reports.
using roachlab::json_string;        // quoted and escaped (roachlab_core)
std::string json_number(double v);  // %.17g, null if not finite
std::string json_number(float v);   // %.9g, null if not finite

}  // namespace roachlab::monitor
