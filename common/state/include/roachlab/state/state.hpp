// The robot state the dynamics model and the MPC work with: 24 values, as the paper defines it
// (../shared/reference/method.md, "State"), in SI units:
//
//   0-2   x, y, z            position, world frame [m] (mocap)
//   3-5   vx, vy, vz         velocity, world frame [m/s]: finite difference of mocap positions
//                            over the last control step
//   6-11  cos/sin of roll, pitch, yaw   (mocap orientation, ZYX Euler)
//   12-14 wx, wy, wz         body angular rate [rad/s] (onboard gyro)
//   15-18 cos/sin of the left and right crank angles (encoders)
//   19-20 crank rate left, right [rad/s] (finite difference over the last step)
//   21-22 back-EMF left, right [V]
//   23    battery voltage [V]
//
// The network input leaves out x, y, z (21 values + 2 actions) but predicts the change of all 24.
// Actions are the two leg-rate setpoints in rev/s (left, right).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace roachlab::state {

inline constexpr int kStateDim = 24;
inline constexpr int kActionDim = 2;

enum Index : int {
  kX = 0,
  kY = 1,
  kZ = 2,
  kVx = 3,
  kVy = 4,
  kVz = 5,
  kCosRoll = 6,
  kSinRoll = 7,
  kCosPitch = 8,
  kSinPitch = 9,
  kCosYaw = 10,
  kSinYaw = 11,
  kWx = 12,
  kWy = 13,
  kWz = 14,
  kCosCrankL = 15,
  kSinCrankL = 16,
  kCosCrankR = 17,
  kSinCrankR = 18,
  kCrankRateL = 19,
  kCrankRateR = 20,
  kBemfL = 21,
  kBemfR = 22,
  kVbat = 23,
};

using State = std::array<double, kStateDim>;
using Action = std::array<double, kActionDim>;  // left, right leg-rate setpoints [rev/s]

// Name of each state value, for files and reports ("x", "vx", "cos_yaw", ...).
const char* state_name(int index);

// Groups for per-group error reports.
enum class Group { kPosition, kVelocity, kHeading, kAttitude, kBodyRate, kCranks, kMotor };
Group group_of(int index);
const char* group_name(Group g);

struct Euler {
  double roll = 0, pitch = 0, yaw = 0;  // ZYX: yaw about z, then pitch about y, then roll about x
};
// Unit quaternion (x, y, z, w), body-to-world -> ZYX Euler angles; yaw in (-pi, pi].
Euler euler_zyx(double qx, double qy, double qz, double qw);
// Heading of a state (atan2 of its sin/cos yaw).
double yaw_of(const State& s);
double wrap_angle(double a);  // to (-pi, pi]

// One mocap sample and one telemetry sample, in the units above.
struct PoseSample {
  double t = 0;  // [s] (any clock, consistent across calls)
  double x = 0, y = 0, z = 0;
  double qx = 0, qy = 0, qz = 0, qw = 1;
  bool valid = true;
};
struct TelemetrySample {
  double crank_left_rad = 0, crank_right_rad = 0;  // unwrapped
  double gyro_x = 0, gyro_y = 0, gyro_z = 0;       // [rad/s] body frame
  double bemf_left_v = 0, bemf_right_v = 0;
  double battery_v = 0;
  double t = 0;  // [s] robot or host time of the sample (consistent across calls)
};

// Builds the state at each control step from the newest pose and telemetry. Velocities and crank
// rates are finite differences against the previous step's samples (the paper's definition), so
// the first step after a reset has zero rates. Time alignment (docs/learning.md): the live system
// takes, at each control tick, the newest pose (<= 1 mocap period old) and the telemetry reply of
// the previous command; the real lab logs pair them the same way.
class StateAssembler {
 public:
  // Returns the state, or nothing if the pose is invalid (not tracked) or any value of either
  // sample is not finite (the caller must not plan on it; the next state has zero rates).
  std::optional<State> update(const PoseSample& pose, const TelemetrySample& telemetry);
  void reset() { previous_.reset(); }

 private:
  struct Previous {
    PoseSample pose;
    TelemetrySample telemetry;
  };
  std::optional<Previous> previous_;
};

}  // namespace roachlab::state
