// Online pose-bias correction of the motion model (offset-free MPC).
//
// A learned model is systematically wrong in the part of the state space the controller lives in:
// a model that predicts a slight left turn for equal leg rates makes the MPC hold a lateral
// offset that no weight removes, and a model of the wrong terrain (or of a worn robot) is wrong
// everywhere. The MPC sees each step how wrong it was: its own prediction of this step's pose,
// made at the previous step from the previous pose (the first predicted point of the executed
// plan), against the pose measured now. PoseBiasEstimator low-passes that one-step error in the
// robot's body frame (forward, left [m], yaw [rad] per control step); CorrectedMotionModel adds
// the estimate to every predicted step of every candidate, in that step's own body frame, so the
// rollouts bend the way the robot really goes.
//
// Safety: the estimate is clamped per component (max_forward_m, max_left_m, max_yaw_rad), an
// error larger than the gates (a mocap glitch, a collision) is not learned from, and a gap in the
// control steps (inputs gated, a restart) keeps the estimate but learns nothing across the gap.
// gain = 0 turns the whole mechanism off (the paper's MPC).
#pragma once

#include <memory>

#include "roachlab/planning/motion_model.hpp"
#include "roachlab/planning/paths.hpp"

namespace roachlab::planning {

struct PoseCorrectionSettings {
  double gain = 0.0;            // exponential-filter gain per step in [0, 1] (0: off)
  double max_forward_m = 0.02;  // clamp of the estimate per step [m] (the robot walks ~0.02 m)
  double max_left_m = 0.02;     // [m]
  double max_yaw_rad = 0.1;     // [rad] per step (1 rad/s)
  double gate_m = 0.1;          // one-step position errors above this are not learned from [m]
  double gate_rad = 0.6;        // one-step yaw errors above this are not learned from [rad]
  bool enabled() const { return gain > 0.0; }
};

// Throws std::invalid_argument for a gain outside [0, 1] or a negative / non-finite limit.
void validate(const PoseCorrectionSettings& s);

// Per-step pose error in the body frame of the pose it started from.
struct PoseBias {
  double forward = 0.0;  // [m]
  double left = 0.0;     // [m]
  double yaw = 0.0;      // [rad]
};

class PoseBiasEstimator {
 public:
  explicit PoseBiasEstimator(const PoseCorrectionSettings& settings = {});

  void reset();
  // One control step: the pose the step started from, the pose the MPC predicted for its end
  // (with the current estimate applied) and the pose measured at its end. The error in the start
  // pose's body frame is added, times the gain, to the estimate: with the estimate inside the
  // prediction this is the exponential filter of the uncorrected model's error. Returns false
  // (and learns nothing) when an error is beyond the gates or a value is not finite.
  bool observe(const Pose2& from, const Pose2& predicted, const Pose2& measured);
  const PoseBias& bias() const { return bias_; }
  long observations() const { return observations_; }
  long rejected() const { return rejected_; }

 private:
  PoseCorrectionSettings s_;
  PoseBias bias_;
  long observations_ = 0;
  long rejected_ = 0;
};

// MotionModel decorator: the inner model's state change plus `bias` applied in each column's
// body frame (position rotated by the column's yaw; the yaw change turned further by bias.yaw).
// With a zero bias the inner model's output is passed through unchanged.
class CorrectedMotionModel final : public MotionModel {
 public:
  explicit CorrectedMotionModel(std::unique_ptr<MotionModel> inner);

  void set_bias(const PoseBias& b) { bias_ = b; }
  const PoseBias& bias() const { return bias_; }
  MotionModel& inner() { return *inner_; }

  int state_dim() const override { return inner_->state_dim(); }
  int action_dim() const override { return inner_->action_dim(); }
  int conditioning_dim() const override { return inner_->conditioning_dim(); }
  void reserve(Eigen::Index max_cols) override { inner_->reserve(max_cols); }
  void begin_step(const ConstMatrixRef& conditioning) override { inner_->begin_step(conditioning); }
  void predict(const ConstMatrixRef& state, const ConstMatrixRef& action, MatrixRef delta) override;
  double flops_per_column() const override { return inner_->flops_per_column(); }
  bool has_spread() const override { return inner_->has_spread(); }
  const Eigen::VectorXf& spread() const override { return inner_->spread(); }

 private:
  std::unique_ptr<MotionModel> inner_;
  PoseBias bias_;
};

}  // namespace roachlab::planning
