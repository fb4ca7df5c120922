#include "roachlab/planning/correction.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "roachlab/state/state.hpp"

namespace roachlab::planning {

void validate(const PoseCorrectionSettings& s) {
  if (!(s.gain >= 0.0 && s.gain <= 1.0))
    throw std::invalid_argument("pose correction: gain must be in [0, 1]");
  for (double v : {s.max_forward_m, s.max_left_m, s.max_yaw_rad, s.gate_m, s.gate_rad})
    if (!(v >= 0.0) || !std::isfinite(v))
      throw std::invalid_argument("pose correction: limits and gates must be finite and >= 0");
}

PoseBiasEstimator::PoseBiasEstimator(const PoseCorrectionSettings& settings) : s_(settings) {
  validate(s_);
}

void PoseBiasEstimator::reset() {
  bias_ = {};
  observations_ = 0;
  rejected_ = 0;
}

bool PoseBiasEstimator::observe(const Pose2& from, const Pose2& predicted, const Pose2& measured) {
  const double ex = measured.x - predicted.x;
  const double ey = measured.y - predicted.y;
  const double eyaw = state::wrap_angle(measured.yaw - predicted.yaw);
  const double c = std::cos(from.yaw);
  const double s = std::sin(from.yaw);
  const double forward = c * ex + s * ey;
  const double left = -s * ex + c * ey;
  if (!std::isfinite(forward) || !std::isfinite(left) || !std::isfinite(eyaw) ||
      std::hypot(ex, ey) > s_.gate_m || std::abs(eyaw) > s_.gate_rad) {
    ++rejected_;
    return false;
  }
  const double g = s_.gain;
  // The prediction already carried the current estimate, so its error is what is left over:
  // b += g * e is the exponential filter of the uncorrected model's error.
  bias_.forward = std::clamp(bias_.forward + g * forward, -s_.max_forward_m, s_.max_forward_m);
  bias_.left = std::clamp(bias_.left + g * left, -s_.max_left_m, s_.max_left_m);
  bias_.yaw = std::clamp(bias_.yaw + g * eyaw, -s_.max_yaw_rad, s_.max_yaw_rad);
  ++observations_;
  return true;
}

CorrectedMotionModel::CorrectedMotionModel(std::unique_ptr<MotionModel> inner)
    : inner_(std::move(inner)) {
  if (!inner_)
    throw std::invalid_argument("pose correction: null motion model");
}

void CorrectedMotionModel::predict(const ConstMatrixRef& state, const ConstMatrixRef& action,
                                   MatrixRef delta) {
  inner_->predict(state, action, delta);
  if (bias_.forward == 0.0 && bias_.left == 0.0 && bias_.yaw == 0.0)
    return;
  const auto bf = static_cast<float>(bias_.forward);
  const auto bl = static_cast<float>(bias_.left);
  const auto cb = static_cast<float>(std::cos(bias_.yaw));
  const auto sb = static_cast<float>(std::sin(bias_.yaw));
  for (Eigen::Index j = 0; j < state.cols(); ++j) {
    const float c = state(state::kCosYaw, j);
    const float s = state(state::kSinYaw, j);
    // The column's heading (cos, sin may be off the unit circle after a few predicted steps).
    const float inv = 1.0F / std::max(1e-6F, std::sqrt(c * c + s * s));
    const float ch = c * inv;
    const float sh = s * inv;
    delta(state::kX, j) += ch * bf - sh * bl;
    delta(state::kY, j) += sh * bf + ch * bl;
    // The predicted heading (c + dc, s + ds), turned further by bias.yaw.
    const float nc = c + delta(state::kCosYaw, j);
    const float ns = s + delta(state::kSinYaw, j);
    delta(state::kCosYaw, j) = nc * cb - ns * sb - c;
    delta(state::kSinYaw, j) = nc * sb + ns * cb - s;
  }
}

}  // namespace roachlab::planning
