// Physical constants and the VelociRoACH's sensor and actuator scales: the one definition every
// library uses (docs/protocols.md gives the wire formats they scale).
#pragma once

namespace roachlab {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kStandardGravity = 9.80665;  // [m/s^2]

// Cranks: the encoders count 65536 per crank revolution; setpoints travel as counts per
// millisecond, so 1 rev/s = 65.536 counts/ms.
inline constexpr int kCountsPerRevInt = 65536;
inline constexpr double kCountsPerRev = 65536.0;
inline constexpr double kCountsPerMsPerRevPerS = kCountsPerRev / 1000.0;  // 65.536

// MPU6000 ranges as the firmware configures them: +/-2000 deg/s and +/-8 g.
inline constexpr double kGyroLsbPerDegS = 16.4;
inline constexpr double kAccelLsbPerG = 4096.0;

// ADC scales the radio gateway applies by default (its flags can override them): back-EMF 3.3 V
// over 10 bits; battery ~930 counts on a fully charged 1S LiPo (4.2 V).
inline constexpr double kBemfVoltsPerCount = 3.3 / 1024.0;
inline constexpr double kBatteryVoltsPerCount = 4.2 / 930.0;

}  // namespace roachlab
