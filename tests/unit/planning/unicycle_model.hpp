// An analytic motion model for the MPC tests: a unicycle driven by the two leg rates,
//   v = k_speed (L + R) / 2 along the heading,  yaw rate = k_turn (R - L),
// integrated over one 0.1 s step from the state's x, y and (cos, sin) yaw. Every other state
// value is left unchanged (delta 0).
#pragma once

#include <cmath>

#include "roachlab/planning/controller.hpp"
#include "roachlab/planning/motion_model.hpp"
#include "roachlab/state/state.hpp"

namespace planning_test {

class UnicycleModel final : public roachlab::planning::MotionModel {
 public:
  UnicycleModel(double k_speed = 0.04, double k_turn = 0.25, double dt = 0.1)
      : k_speed_(k_speed), k_turn_(k_turn), dt_(dt) {}

  void reserve(Eigen::Index) override {}
  void begin_step(const roachlab::planning::ConstMatrixRef&) override { ++steps; }
  void predict(const roachlab::planning::ConstMatrixRef& s,
               const roachlab::planning::ConstMatrixRef& a,
               roachlab::planning::MatrixRef delta) override {
    namespace st = roachlab::state;
    delta.setZero();
    for (Eigen::Index i = 0; i < s.cols(); ++i) {
      const double yaw = std::atan2(s(st::kSinYaw, i), s(st::kCosYaw, i));
      const double v = k_speed_ * 0.5 * (a(0, i) + a(1, i));
      const double w = k_turn_ * (a(1, i) - a(0, i));
      const double mid = yaw + 0.5 * w * dt_;
      delta(st::kX, i) = static_cast<float>(v * dt_ * std::cos(mid));
      delta(st::kY, i) = static_cast<float>(v * dt_ * std::sin(mid));
      delta(st::kCosYaw, i) = static_cast<float>(std::cos(yaw + w * dt_) - std::cos(yaw));
      delta(st::kSinYaw, i) = static_cast<float>(std::sin(yaw + w * dt_) - std::sin(yaw));
    }
    columns += s.cols();
  }

  // The same step for one state (the tests' plant).
  roachlab::state::State step(const roachlab::state::State& s,
                              const roachlab::state::Action& a) const {
    namespace st = roachlab::state;
    const double yaw = std::atan2(s[st::kSinYaw], s[st::kCosYaw]);
    const double v = k_speed_ * 0.5 * (a[0] + a[1]);
    const double w = k_turn_ * (a[1] - a[0]);
    const double mid = yaw + 0.5 * w * dt_;
    roachlab::state::State n = s;
    n[st::kX] += v * dt_ * std::cos(mid);
    n[st::kY] += v * dt_ * std::sin(mid);
    n[st::kCosYaw] = std::cos(yaw + w * dt_);
    n[st::kSinYaw] = std::sin(yaw + w * dt_);
    return n;
  }

  long steps = 0;
  Eigen::Index columns = 0;

 private:
  double k_speed_, k_turn_, dt_;
};

inline roachlab::state::State pose_state(double x, double y, double yaw) {
  namespace st = roachlab::state;
  roachlab::state::State s{};
  s[st::kX] = x;
  s[st::kY] = y;
  s[st::kCosRoll] = s[st::kCosPitch] = 1.0;
  s[st::kCosYaw] = std::cos(yaw);
  s[st::kSinYaw] = std::sin(yaw);
  s[st::kCosCrankL] = s[st::kCosCrankR] = 1.0;
  s[st::kVbat] = 3.9;
  return s;
}

// A controller input with the state, the task and the tracked segment (the rest default).
inline roachlab::planning::ControlInput input(const roachlab::planning::Task& task,
                                              const roachlab::state::State& s, int segment = 0) {
  roachlab::planning::ControlInput in;
  in.state = s;
  in.task = &task;
  in.segment = segment;
  return in;
}

}  // namespace planning_test
