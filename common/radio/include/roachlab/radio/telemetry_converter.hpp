// Robot telemetry samples (raw integers, protocol::robot::TelemetrySample) -> RobotTelemetry in
// SI units, keeping the raw values. Stateful: it unwraps the 32-bit crank counters and the robot
// clock, and derives crank rates from consecutive samples.
#pragma once

#include <cstdint>
#include <optional>

#include "roach.h"
#include "roachlab/core/robot_constants.hpp"
#include "roachlab/protocol/robot_payload.hpp"

namespace roachlab::radio {

struct TelemetryScales {
  // ADC scales (the robot's are not published; calibrate with a voltmeter, docs/protocols.md).
  double bemf_v_per_count = roachlab::kBemfVoltsPerCount;
  double battery_v_per_count =
      roachlab::kBatteryVoltsPerCount;  // ~930 counts on a fully charged 1S LiPo
};

struct TelemetryContext {
  std::uint16_t robot_id = 1;
  std::int64_t command_send_time_ns = 0;
  std::int64_t receive_time_ns = 0;
  int rssi_dbm = 0;
};

class TelemetryConverter {
 public:
  explicit TelemetryConverter(TelemetryScales scales = {}) : scales_(scales) {}

  roach::RobotTelemetry convert(const protocol::robot::TelemetrySample& raw,
                                const TelemetryContext& context);

  // Forget history (after a reconnect: the counters restart from the robot's zero).
  void reset() { last_.reset(); }
  // The robot's counters were zeroed mid-run (ZERO_POS) and read `before_left/right` just before:
  // published crank angles stay continuous across it.
  void on_zeroed(std::int32_t before_left, std::int32_t before_right);
  // Samples that repeated the previous one exactly (a duplicate reply: no new information).
  std::uint64_t repeated_samples() const { return repeated_; }

 private:
  struct Last {
    protocol::robot::TelemetrySample raw;
    std::int64_t pos_l = 0, pos_r = 0;  // unwrapped counts
    double rate_l = 0, rate_r = 0;      // rad/s
  };
  TelemetryScales scales_;
  std::optional<Last> last_;
  std::uint64_t repeated_ = 0;
};

}  // namespace roachlab::radio
