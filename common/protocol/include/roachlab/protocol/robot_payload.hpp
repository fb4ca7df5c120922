// VelociRoACH robot payloads: the RF data inside XBee TX / RX frames.
//
// payload = status (uint8, the host sends 0) | type (uint8, command code) | data
// Data fields are little-endian and packed. Command codes and layouts follow the lab firmware
// (biomimetics/roach cmd.c) and the paper's host code; see /work/shared/reference/
// velociroach-radio.md and docs/protocols.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/protocol/bytes.hpp"
#include "roachlab/protocol/result.hpp"

namespace roachlab::protocol::robot {

enum class CommandCode : std::uint8_t {
  echo = 0x1F,
  telemetry = 0x20,  // robot -> host telemetry sample
  set_thrust_open_loop = 0x80,
  pid_start_motors = 0x81,
  set_pid_gains = 0x82,
  get_ams_pos = 0x84,
  set_vel_profile = 0x8D,
  who_am_i = 0x8E,
  start_telemetry = 0x8F,
  zero_pos = 0x90,
  start_timed_run = 0x91,
  pid_stop_motors = 0x92,
  set_phase = 0x93,
  set_thrust_get_imu = 0x95,      // inferred from the paper's host code
  set_vel_get_imu = 0x96,         // inferred from the paper's host code
  set_pid_output_channel = 0x97,  // inferred
};

// "ECHO", "SET_VEL_GET_IMU", ...; "UNKNOWN" for other codes.
const char* command_name(std::uint8_t code) noexcept;

inline constexpr std::size_t kHeaderSize = 2;
inline constexpr std::size_t kTelemetrySize = 46;  // data bytes of a telemetry reply
// Largest data part that fits one XBee frame (100 RF-data bytes minus the 2-byte header).
inline constexpr std::size_t kMaxDataSize = 98;

struct PayloadHeader {
  std::uint8_t status = 0;
  std::uint8_t type = 0;
};
// Errors: truncated when fewer than 2 bytes.
Result<PayloadHeader> decode_header(ByteSpan payload);

// ---- host -> robot commands ---------------------------------------------------------------------

struct PidGains {
  std::int16_t kp = 0, ki = 0, kd = 0, kaw = 0, kff = 0;
  bool operator==(const PidGains& o) const noexcept {
    return kp == o.kp && ki == o.ki && kd == o.kd && kaw == o.kaw && kff == o.kff;
  }
};

struct VelProfileSide {
  std::int16_t period_ms = 0;
  std::array<std::int16_t, 4> deltas{};  // fraction of a revolution x 0x4000 per segment
  std::int16_t flag = 0;
  bool operator==(const VelProfileSide& o) const noexcept {
    return period_ms == o.period_ms && deltas == o.deltas && flag == o.flag;
  }
};

struct Echo {
  std::vector<std::uint8_t> data;  // any bytes
};
struct SetThrustOpenLoop {
  std::int16_t channel = 0;
  std::int16_t duty = 0;
};
struct PidStartMotors {};  // any data bytes are ignored (some hosts send 5 x int16)
struct SetPidGains {
  PidGains left, right;
};
struct GetAmsPos {};
struct SetVelProfile {
  VelProfileSide left, right;
};
struct WhoAmI {};  // hosts send filler text ("Robot Echo"): ignored
struct StartTelemetry {
  std::uint32_t samples = 0;
};
struct ZeroPos {};  // hosts send filler ("zero"): ignored
struct StartTimedRun {
  std::int16_t duration_ms = 0;
};
struct PidStopMotors {};
struct SetPhase {
  std::int32_t offset = 0;  // 0x8000 = 180 degrees (alternating tripod)
};
struct SetThrustGetImu {
  std::int16_t left = 0, right = 0;  // PWM counts
};
struct SetVelGetImu {
  std::int16_t left = 0, right = 0;  // crank counts per ms
};
struct SetPidOutputChannel {
  std::int16_t channel = 0;
};

using Command =
    std::variant<Echo, SetThrustOpenLoop, PidStartMotors, SetPidGains, GetAmsPos, SetVelProfile,
                 WhoAmI, StartTelemetry, ZeroPos, StartTimedRun, PidStopMotors, SetPhase,
                 SetThrustGetImu, SetVelGetImu, SetPidOutputChannel>;

CommandCode command_code(const Command& command) noexcept;

struct DecodedCommand {
  std::uint8_t status = 0;
  Command command;
};

// Payload bytes for a command. Errors: payload_too_large when an Echo carries more than
// kMaxDataSize bytes.
Result<std::vector<std::uint8_t>> encode_command(const Command& command, std::uint8_t status = 0);

// What the simulated robot does with received RF data. Errors: truncated (< 2 bytes),
// unknown_type (a code that is not a host command), bad_length (data size differs from the
// command's layout; commands without data accept and ignore any data, as the firmware does).
Result<DecodedCommand> decode_command(ByteSpan payload);

// ---- robot -> host replies ----------------------------------------------------------------------

struct TelemetrySample {
  std::uint32_t index = 0;
  std::uint32_t time_us = 0;
  std::int32_t pos_l = 0, pos_r = 0;                // crank counts (65536 per revolution)
  std::int32_t compos_l = 0, compos_r = 0;          // commanded crank counts
  std::int16_t dc_l = 0, dc_r = 0;                  // PWM duty (+/-3800)
  std::int16_t gyro_x = 0, gyro_y = 0, gyro_z = 0;  // 16.4 LSB per deg/s
  std::int16_t acc_x = 0, acc_y = 0, acc_z = 0;     // 4096 LSB per g
  std::int16_t bemf_l = 0, bemf_r = 0;              // raw ADC
  std::int16_t vbatt = 0;                           // raw ADC
};

struct EchoReply {
  std::vector<std::uint8_t> data;
};
struct WhoAmIReply {
  std::string version;  // ASCII version string (trailing NULs stripped by the decoder)
};
struct PidGainsReply {
  PidGains left, right;  // echo of SET_PID_GAINS
};
struct AmsPosReply {
  std::int32_t left = 0, right = 0;  // GET_AMS_POS crank positions
};
struct ZeroPosReply {
  std::int32_t left = 0, right = 0;  // positions before zeroing
};

using Reply =
    std::variant<TelemetrySample, EchoReply, WhoAmIReply, PidGainsReply, AmsPosReply, ZeroPosReply>;

CommandCode reply_code(const Reply& reply) noexcept;

struct DecodedReply {
  std::uint8_t status = 0;
  Reply reply;
};

// Payload bytes for a reply. Errors: payload_too_large for echo data / version strings longer
// than kMaxDataSize.
Result<std::vector<std::uint8_t>> encode_reply(const Reply& reply, std::uint8_t status = 0);

// What the gateway does with RF data from the robot. Telemetry is type 0x20 (sent in reply to
// SET_THRUST_GET_IMU / SET_VEL_GET_IMU and by START_TELEMETRY). Errors: truncated, unknown_type,
// bad_length (telemetry not exactly 46 data bytes, gains not 20, positions not 8).
Result<DecodedReply> decode_reply(ByteSpan payload);

// Shortcuts for the common cases.
std::vector<std::uint8_t> encode_telemetry(const TelemetrySample& sample, std::uint8_t status = 0);
Result<TelemetrySample> decode_telemetry(ByteSpan payload);

// ---- unit conversions ---------------------------------------------------------------------------
namespace units {

// The robot's scales have one definition, in roachlab/core/robot_constants.hpp.
using roachlab::kAccelLsbPerG;
using roachlab::kCountsPerMsPerRevPerS;
using roachlab::kCountsPerRev;
using roachlab::kGyroLsbPerDegS;
using roachlab::kPi;
using roachlab::kStandardGravity;
inline constexpr double kPwmFullScale = 4000.0;  // PWM counts at 100 % duty
inline constexpr std::int16_t kPwmClip = 3800;   // firmware clips duty to +/-3800

// Crank position counts -> radians (2 pi per 65536 counts).
double counts_to_rad(std::int64_t counts) noexcept;
// Radians -> counts, rounded to nearest and saturated to int32.
std::int32_t rad_to_counts(double rad) noexcept;

// Setpoint in crank revolutions per second -> counts per millisecond (x 65.536), rounded to
// nearest and saturated to int16 (NaN -> 0).
std::int16_t rev_per_s_to_counts_per_ms(double rev_per_s) noexcept;
double counts_per_ms_to_rev_per_s(double counts_per_ms) noexcept;
// Crank velocity in counts per ms -> rad/s.
double counts_per_ms_to_rad_per_s(double counts_per_ms) noexcept;

// Gyro LSB -> rad/s and accelerometer LSB -> m/s^2.
double gyro_to_rad_per_s(std::int16_t raw) noexcept;
double accel_to_m_per_s2(std::int16_t raw) noexcept;

// PWM counts -> fraction of full scale (4000 = 1.0).
double pwm_to_fraction(std::int16_t counts) noexcept;
// Fraction of full scale -> PWM counts, rounded and clipped to +/-3800 as the firmware would
// (NaN -> 0).
std::int16_t fraction_to_pwm(double fraction) noexcept;

}  // namespace units

}  // namespace roachlab::protocol::robot
