// The deterministic MotorCommand stream the DDS probe publishes, so that a receiver (our own or
// another vendor's) can be checked sample by sample. The text format is shared with the Cyclone
// DDS interop subscriber (tests/interop/cyclone_sub.c), which prints with the same printf format.
#pragma once

#include <cstdio>
#include <string>

#include "roach.h"

namespace roachlab::test {

inline constexpr const char* kMotorCommandLineFormat = "%u %u %d %.9g %.9g %.9g %.9g %lld %lld %s";

inline roach::MotorCommand probe_command(unsigned seq, long long base_ns) {
  roach::MotorCommand c;
  c.robot_id(1);
  c.sequence_number(seq);
  c.issue_time_ns(base_ns + static_cast<long long>(seq) * 20'000'000LL);
  c.expiry_time_ns(c.issue_time_ns() + 200'000'000LL);
  c.mode(seq % 3 == 0 ? roach::DRIVE_PWM : roach::DRIVE_VELOCITY);
  c.left_rate_hz(2.0f + 0.125f * static_cast<float>(seq % 57));
  c.right_rate_hz(9.0f - 0.0625f * static_cast<float>(seq % 101));
  c.left_pwm(-0.5f + 0.01f * static_cast<float>(seq % 89));
  c.right_pwm(0.75f - 0.003f * static_cast<float>(seq));
  c.source("dds_probe@seq" + std::to_string(seq));
  return c;
}

inline std::string format_command(const roach::MotorCommand& c) {
  char line[256];
  std::snprintf(line, sizeof(line), kMotorCommandLineFormat, static_cast<unsigned>(c.robot_id()),
                static_cast<unsigned>(c.sequence_number()), static_cast<int>(c.mode()),
                static_cast<double>(c.left_rate_hz()), static_cast<double>(c.right_rate_hz()),
                static_cast<double>(c.left_pwm()), static_cast<double>(c.right_pwm()),
                static_cast<long long>(c.issue_time_ns()),
                static_cast<long long>(c.expiry_time_ns()), c.source().c_str());
  return line;
}

}  // namespace roachlab::test
