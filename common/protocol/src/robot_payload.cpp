#include "roachlab/protocol/robot_payload.hpp"

#include <cmath>
#include <limits>
#include <type_traits>

namespace roachlab::protocol::robot {
namespace {

constexpr std::uint8_t code_of(CommandCode c) noexcept {
  return static_cast<std::uint8_t>(c);
}

void write_gains(Writer& w, const PidGains& g) {
  w.i16le(g.kp);
  w.i16le(g.ki);
  w.i16le(g.kd);
  w.i16le(g.kaw);
  w.i16le(g.kff);
}

PidGains read_gains(Reader& r) {
  PidGains g;
  g.kp = r.i16le("Kp");
  g.ki = r.i16le("Ki");
  g.kd = r.i16le("Kd");
  g.kaw = r.i16le("Kaw");
  g.kff = r.i16le("Kff");
  return g;
}

void write_profile(Writer& w, const VelProfileSide& s) {
  w.i16le(s.period_ms);
  for (const std::int16_t d : s.deltas) {
    w.i16le(d);
  }
  w.i16le(s.flag);
}

VelProfileSide read_profile(Reader& r) {
  VelProfileSide s;
  s.period_ms = r.i16le("profile period");
  for (auto& d : s.deltas) {
    d = r.i16le("profile delta");
  }
  s.flag = r.i16le("profile flag");
  return s;
}

Error length_error(std::size_t data_size, const char* what) {
  return Error{Errc::bad_length, kHeaderSize + data_size, what};
}

// Integer saturation helper for rounding conversions.
template <typename Int>
Int saturate_round(double v) noexcept {
  if (std::isnan(v)) {
    return 0;
  }
  const double r = std::round(v);
  if (r <= static_cast<double>(std::numeric_limits<Int>::min())) {
    return std::numeric_limits<Int>::min();
  }
  if (r >= static_cast<double>(std::numeric_limits<Int>::max())) {
    return std::numeric_limits<Int>::max();
  }
  return static_cast<Int>(r);
}

template <typename T>
struct CodeOf;
template <>
struct CodeOf<Echo> {
  static constexpr CommandCode value = CommandCode::echo;
};
template <>
struct CodeOf<SetThrustOpenLoop> {
  static constexpr CommandCode value = CommandCode::set_thrust_open_loop;
};
template <>
struct CodeOf<PidStartMotors> {
  static constexpr CommandCode value = CommandCode::pid_start_motors;
};
template <>
struct CodeOf<SetPidGains> {
  static constexpr CommandCode value = CommandCode::set_pid_gains;
};
template <>
struct CodeOf<GetAmsPos> {
  static constexpr CommandCode value = CommandCode::get_ams_pos;
};
template <>
struct CodeOf<SetVelProfile> {
  static constexpr CommandCode value = CommandCode::set_vel_profile;
};
template <>
struct CodeOf<WhoAmI> {
  static constexpr CommandCode value = CommandCode::who_am_i;
};
template <>
struct CodeOf<StartTelemetry> {
  static constexpr CommandCode value = CommandCode::start_telemetry;
};
template <>
struct CodeOf<ZeroPos> {
  static constexpr CommandCode value = CommandCode::zero_pos;
};
template <>
struct CodeOf<StartTimedRun> {
  static constexpr CommandCode value = CommandCode::start_timed_run;
};
template <>
struct CodeOf<PidStopMotors> {
  static constexpr CommandCode value = CommandCode::pid_stop_motors;
};
template <>
struct CodeOf<SetPhase> {
  static constexpr CommandCode value = CommandCode::set_phase;
};
template <>
struct CodeOf<SetThrustGetImu> {
  static constexpr CommandCode value = CommandCode::set_thrust_get_imu;
};
template <>
struct CodeOf<SetVelGetImu> {
  static constexpr CommandCode value = CommandCode::set_vel_get_imu;
};
template <>
struct CodeOf<SetPidOutputChannel> {
  static constexpr CommandCode value = CommandCode::set_pid_output_channel;
};
template <>
struct CodeOf<TelemetrySample> {
  static constexpr CommandCode value = CommandCode::telemetry;
};
template <>
struct CodeOf<EchoReply> {
  static constexpr CommandCode value = CommandCode::echo;
};
template <>
struct CodeOf<WhoAmIReply> {
  static constexpr CommandCode value = CommandCode::who_am_i;
};
template <>
struct CodeOf<PidGainsReply> {
  static constexpr CommandCode value = CommandCode::set_pid_gains;
};
template <>
struct CodeOf<AmsPosReply> {
  static constexpr CommandCode value = CommandCode::get_ams_pos;
};
template <>
struct CodeOf<ZeroPosReply> {
  static constexpr CommandCode value = CommandCode::zero_pos;
};

struct CommandWriter {
  Writer& w;
  void operator()(const Echo& c) const { w.bytes(c.data); }
  void operator()(const SetThrustOpenLoop& c) const {
    w.i16le(c.channel);
    w.i16le(c.duty);
  }
  void operator()(const PidStartMotors&) const {}
  void operator()(const SetPidGains& c) const {
    write_gains(w, c.left);
    write_gains(w, c.right);
  }
  void operator()(const GetAmsPos&) const {}
  void operator()(const SetVelProfile& c) const {
    write_profile(w, c.left);
    write_profile(w, c.right);
  }
  void operator()(const WhoAmI&) const {}
  void operator()(const StartTelemetry& c) const { w.u32le(c.samples); }
  void operator()(const ZeroPos&) const {}
  void operator()(const StartTimedRun& c) const { w.i16le(c.duration_ms); }
  void operator()(const PidStopMotors&) const {}
  void operator()(const SetPhase& c) const { w.i32le(c.offset); }
  void operator()(const SetThrustGetImu& c) const {
    w.i16le(c.left);
    w.i16le(c.right);
  }
  void operator()(const SetVelGetImu& c) const {
    w.i16le(c.left);
    w.i16le(c.right);
  }
  void operator()(const SetPidOutputChannel& c) const { w.i16le(c.channel); }
};

void write_telemetry(Writer& w, const TelemetrySample& t) {
  w.u32le(t.index);
  w.u32le(t.time_us);
  w.i32le(t.pos_l);
  w.i32le(t.pos_r);
  w.i32le(t.compos_l);
  w.i32le(t.compos_r);
  for (const std::int16_t v : {t.dc_l, t.dc_r, t.gyro_x, t.gyro_y, t.gyro_z, t.acc_x, t.acc_y,
                               t.acc_z, t.bemf_l, t.bemf_r, t.vbatt}) {
    w.i16le(v);
  }
}

TelemetrySample read_telemetry(Reader& r) {
  TelemetrySample t;
  t.index = r.u32le("telemetry index");
  t.time_us = r.u32le("telemetry time");
  t.pos_l = r.i32le("posL");
  t.pos_r = r.i32le("posR");
  t.compos_l = r.i32le("composL");
  t.compos_r = r.i32le("composR");
  t.dc_l = r.i16le("dcL");
  t.dc_r = r.i16le("dcR");
  t.gyro_x = r.i16le("gyroX");
  t.gyro_y = r.i16le("gyroY");
  t.gyro_z = r.i16le("gyroZ");
  t.acc_x = r.i16le("accX");
  t.acc_y = r.i16le("accY");
  t.acc_z = r.i16le("accZ");
  t.bemf_l = r.i16le("bemfL");
  t.bemf_r = r.i16le("bemfR");
  t.vbatt = r.i16le("Vbatt");
  return t;
}

struct ReplyWriter {
  Writer& w;
  void operator()(const TelemetrySample& t) const { write_telemetry(w, t); }
  void operator()(const EchoReply& e) const { w.bytes(e.data); }
  void operator()(const WhoAmIReply& v) const {
    w.bytes(ByteSpan(reinterpret_cast<const std::uint8_t*>(v.version.data()), v.version.size()));
  }
  void operator()(const PidGainsReply& g) const {
    write_gains(w, g.left);
    write_gains(w, g.right);
  }
  void operator()(const AmsPosReply& p) const {
    w.i32le(p.left);
    w.i32le(p.right);
  }
  void operator()(const ZeroPosReply& p) const {
    w.i32le(p.left);
    w.i32le(p.right);
  }
};

}  // namespace

const char* command_name(std::uint8_t code) noexcept {
  switch (static_cast<CommandCode>(code)) {
    case CommandCode::echo:
      return "ECHO";
    case CommandCode::telemetry:
      return "TELEMETRY";
    case CommandCode::set_thrust_open_loop:
      return "SET_THRUST_OPEN_LOOP";
    case CommandCode::pid_start_motors:
      return "PID_START_MOTORS";
    case CommandCode::set_pid_gains:
      return "SET_PID_GAINS";
    case CommandCode::get_ams_pos:
      return "GET_AMS_POS";
    case CommandCode::set_vel_profile:
      return "SET_VEL_PROFILE";
    case CommandCode::who_am_i:
      return "WHO_AM_I";
    case CommandCode::start_telemetry:
      return "START_TELEMETRY";
    case CommandCode::zero_pos:
      return "ZERO_POS";
    case CommandCode::start_timed_run:
      return "START_TIMED_RUN";
    case CommandCode::pid_stop_motors:
      return "PID_STOP_MOTORS";
    case CommandCode::set_phase:
      return "SET_PHASE";
    case CommandCode::set_thrust_get_imu:
      return "SET_THRUST_GET_IMU";
    case CommandCode::set_vel_get_imu:
      return "SET_VEL_GET_IMU";
    case CommandCode::set_pid_output_channel:
      return "SET_PID_OUTPUT_CHANNEL";
  }
  return "UNKNOWN";
}

Result<PayloadHeader> decode_header(ByteSpan payload) {
  if (payload.size() < kHeaderSize) {
    return Error{Errc::truncated, payload.size(), "payload header (status, type)"};
  }
  return PayloadHeader{payload[0], payload[1]};
}

CommandCode command_code(const Command& command) noexcept {
  return std::visit([](const auto& c) { return CodeOf<std::decay_t<decltype(c)>>::value; },
                    command);
}

CommandCode reply_code(const Reply& reply) noexcept {
  return std::visit([](const auto& c) { return CodeOf<std::decay_t<decltype(c)>>::value; }, reply);
}

Result<std::vector<std::uint8_t>> encode_command(const Command& command, std::uint8_t status) {
  if (const auto* echo = std::get_if<Echo>(&command); echo != nullptr) {
    if (echo->data.size() > kMaxDataSize) {
      return Error{Errc::payload_too_large, 0, "echo data over 98 bytes"};
    }
  }
  std::vector<std::uint8_t> out;
  out.reserve(kHeaderSize + 24);
  Writer w(out);
  w.u8(status);
  w.u8(code_of(command_code(command)));
  std::visit(CommandWriter{w}, command);
  return out;
}

Result<DecodedCommand> decode_command(ByteSpan payload) {
  const auto header = decode_header(payload);
  if (!header) {
    return header.error();
  }
  const ByteSpan data = payload.subspan(kHeaderSize);
  const std::size_t n = data.size();
  Reader r(data);
  DecodedCommand out;
  out.status = header->status;

  // Fixed-size commands check the exact data size before reading.
  auto need = [n](std::size_t size) { return n == size; };

  switch (static_cast<CommandCode>(header->type)) {
    case CommandCode::echo:
      out.command = Echo{data.to_vector()};
      return out;
    case CommandCode::set_thrust_open_loop:
      if (!need(4)) {
        return length_error(n, "SET_THRUST_OPEN_LOOP data is 4 bytes");
      }
      {
        SetThrustOpenLoop c;
        c.channel = r.i16le("channel");
        c.duty = r.i16le("duty");
        out.command = c;
      }
      return out;
    case CommandCode::pid_start_motors:
      out.command = PidStartMotors{};
      return out;
    case CommandCode::set_pid_gains:
      if (!need(20)) {
        return length_error(n, "SET_PID_GAINS data is 20 bytes");
      }
      {
        SetPidGains c;
        c.left = read_gains(r);
        c.right = read_gains(r);
        out.command = c;
      }
      return out;
    case CommandCode::get_ams_pos:
      out.command = GetAmsPos{};
      return out;
    case CommandCode::set_vel_profile:
      if (!need(24)) {
        return length_error(n, "SET_VEL_PROFILE data is 24 bytes");
      }
      {
        SetVelProfile c;
        c.left = read_profile(r);
        c.right = read_profile(r);
        out.command = c;
      }
      return out;
    case CommandCode::who_am_i:
      out.command = WhoAmI{};
      return out;
    case CommandCode::start_telemetry:
      if (!need(4)) {
        return length_error(n, "START_TELEMETRY data is 4 bytes");
      }
      out.command = StartTelemetry{r.u32le("sample count")};
      return out;
    case CommandCode::zero_pos:
      out.command = ZeroPos{};
      return out;
    case CommandCode::start_timed_run:
      if (!need(2)) {
        return length_error(n, "START_TIMED_RUN data is 2 bytes");
      }
      out.command = StartTimedRun{r.i16le("duration")};
      return out;
    case CommandCode::pid_stop_motors:
      out.command = PidStopMotors{};
      return out;
    case CommandCode::set_phase:
      if (!need(4)) {
        return length_error(n, "SET_PHASE data is 4 bytes");
      }
      out.command = SetPhase{r.i32le("phase offset")};
      return out;
    case CommandCode::set_thrust_get_imu:
      if (!need(4)) {
        return length_error(n, "SET_THRUST_GET_IMU data is 4 bytes");
      }
      {
        SetThrustGetImu c;
        c.left = r.i16le("left PWM");
        c.right = r.i16le("right PWM");
        out.command = c;
      }
      return out;
    case CommandCode::set_vel_get_imu:
      if (!need(4)) {
        return length_error(n, "SET_VEL_GET_IMU data is 4 bytes");
      }
      {
        SetVelGetImu c;
        c.left = r.i16le("left velocity");
        c.right = r.i16le("right velocity");
        out.command = c;
      }
      return out;
    case CommandCode::set_pid_output_channel:
      if (!need(2)) {
        return length_error(n, "SET_PID_OUTPUT_CHANNEL data is 2 bytes");
      }
      out.command = SetPidOutputChannel{r.i16le("channel")};
      return out;
    case CommandCode::telemetry:
      break;
  }
  return Error{Errc::unknown_type, 1, "not a host -> robot command code"};
}

Result<std::vector<std::uint8_t>> encode_reply(const Reply& reply, std::uint8_t status) {
  if (const auto* echo = std::get_if<EchoReply>(&reply); echo != nullptr) {
    if (echo->data.size() > kMaxDataSize) {
      return Error{Errc::payload_too_large, 0, "echo data over 98 bytes"};
    }
  }
  if (const auto* who = std::get_if<WhoAmIReply>(&reply); who != nullptr) {
    if (who->version.size() > kMaxDataSize) {
      return Error{Errc::payload_too_large, 0, "version string over 98 bytes"};
    }
  }
  std::vector<std::uint8_t> out;
  out.reserve(kHeaderSize + kTelemetrySize);
  Writer w(out);
  w.u8(status);
  w.u8(code_of(reply_code(reply)));
  std::visit(ReplyWriter{w}, reply);
  return out;
}

Result<DecodedReply> decode_reply(ByteSpan payload) {
  const auto header = decode_header(payload);
  if (!header) {
    return header.error();
  }
  const ByteSpan data = payload.subspan(kHeaderSize);
  const std::size_t n = data.size();
  Reader r(data);
  DecodedReply out;
  out.status = header->status;
  switch (static_cast<CommandCode>(header->type)) {
    case CommandCode::telemetry:
      if (n != kTelemetrySize) {
        return length_error(n, "telemetry data is 46 bytes");
      }
      out.reply = read_telemetry(r);
      return out;
    case CommandCode::echo:
      out.reply = EchoReply{data.to_vector()};
      return out;
    case CommandCode::who_am_i: {
      std::size_t len = n;
      while (len > 0 && data[len - 1] == 0) {
        --len;
      }
      out.reply = WhoAmIReply{std::string(reinterpret_cast<const char*>(data.data()), len)};
      return out;
    }
    case CommandCode::set_pid_gains:
      if (n != 20) {
        return length_error(n, "SET_PID_GAINS reply data is 20 bytes");
      }
      {
        PidGainsReply g;
        g.left = read_gains(r);
        g.right = read_gains(r);
        out.reply = g;
      }
      return out;
    case CommandCode::get_ams_pos:
      if (n != 8) {
        return length_error(n, "GET_AMS_POS reply data is 8 bytes");
      }
      {
        AmsPosReply p;
        p.left = r.i32le("left position");
        p.right = r.i32le("right position");
        out.reply = p;
      }
      return out;
    case CommandCode::zero_pos:
      if (n != 8) {
        return length_error(n, "ZERO_POS reply data is 8 bytes");
      }
      {
        ZeroPosReply p;
        p.left = r.i32le("left position");
        p.right = r.i32le("right position");
        out.reply = p;
      }
      return out;
    default:
      break;
  }
  return Error{Errc::unknown_type, 1, "not a robot -> host reply type"};
}

std::vector<std::uint8_t> encode_telemetry(const TelemetrySample& sample, std::uint8_t status) {
  std::vector<std::uint8_t> out;
  out.reserve(kHeaderSize + kTelemetrySize);
  Writer w(out);
  w.u8(status);
  w.u8(code_of(CommandCode::telemetry));
  write_telemetry(w, sample);
  return out;
}

Result<TelemetrySample> decode_telemetry(ByteSpan payload) {
  const auto header = decode_header(payload);
  if (!header) {
    return header.error();
  }
  if (header->type != code_of(CommandCode::telemetry)) {
    return Error{Errc::wrong_type, 1, "not a telemetry payload"};
  }
  if (payload.size() != kHeaderSize + kTelemetrySize) {
    return length_error(payload.size() - kHeaderSize, "telemetry data is 46 bytes");
  }
  Reader r(payload.subspan(kHeaderSize));
  return read_telemetry(r);
}

namespace units {

double counts_to_rad(std::int64_t counts) noexcept {
  return static_cast<double>(counts) * (2.0 * kPi / kCountsPerRev);
}

std::int32_t rad_to_counts(double rad) noexcept {
  return saturate_round<std::int32_t>(rad * (kCountsPerRev / (2.0 * kPi)));
}

std::int16_t rev_per_s_to_counts_per_ms(double rev_per_s) noexcept {
  return saturate_round<std::int16_t>(rev_per_s * kCountsPerMsPerRevPerS);
}

double counts_per_ms_to_rev_per_s(double counts_per_ms) noexcept {
  return counts_per_ms / kCountsPerMsPerRevPerS;
}

double counts_per_ms_to_rad_per_s(double counts_per_ms) noexcept {
  return counts_per_ms_to_rev_per_s(counts_per_ms) * 2.0 * kPi;
}

double gyro_to_rad_per_s(std::int16_t raw) noexcept {
  return static_cast<double>(raw) / kGyroLsbPerDegS * (kPi / 180.0);
}

double accel_to_m_per_s2(std::int16_t raw) noexcept {
  return static_cast<double>(raw) / kAccelLsbPerG * kStandardGravity;
}

double pwm_to_fraction(std::int16_t counts) noexcept {
  return static_cast<double>(counts) / kPwmFullScale;
}

std::int16_t fraction_to_pwm(double fraction) noexcept {
  if (std::isnan(fraction)) {
    return 0;
  }
  const double clip = static_cast<double>(kPwmClip);
  double counts = std::round(fraction * kPwmFullScale);
  if (counts > clip) {
    counts = clip;
  } else if (counts < -clip) {
    counts = -clip;
  }
  return static_cast<std::int16_t>(counts);
}

}  // namespace units

}  // namespace roachlab::protocol::robot
