// The heading frame of a dynamics model (Frame::kHeading in types.hpp): the transforms between
// the measured (world-frame) state and change and what the network sees and predicts.
//
// The rows are those of the roachlab state (roachlab/state/state.hpp): x, y = 0, 1; vx, vy = 3,
// 4; cos yaw, sin yaw = 10, 11. With (c, s) the cos / sin yaw rows of the state s(t) scaled to
// unit length (measured states are unit already; a state predicted open loop drifts off the
// circle, and an unscaled rotation would let that drift grow step by step), R = [c -s; s c]:
//   input   (vx, vy) -> R^T (vx, vy); (cos, sin yaw) -> (1, 0); every other row unchanged;
//   output  each pair (dx, dy), (dvx, dvy), (dcos, dsin) of the change is R times the network's
//           pair (to the world), R^T times the measured pair (to the model frame).
// (dcos, dsin) of the heading rotates as a vector: cos(a + d) - cos a, sin(a + d) - sin a is R(a)
// applied to (cos d - 1, sin d).
#pragma once

#include <cmath>

#include "roachlab/learning/types.hpp"

namespace roachlab::learning {

inline constexpr int kFrameRowX = 0, kFrameRowY = 1, kFrameRowVx = 3, kFrameRowVy = 4,
                     kFrameRowCosYaw = 10, kFrameRowSinYaw = 11;
inline constexpr int kFramePairs[3][2] = {
    {kFrameRowX, kFrameRowY}, {kFrameRowVx, kFrameRowVy}, {kFrameRowCosYaw, kFrameRowSinYaw}};

// (c, s) scaled to unit length, and that length; (1, 0) and 0 for a zero vector.
inline void unit_heading(float c, float s, float* uc, float* us, float* length) {
  const float r = std::sqrt(c * c + s * s);
  *length = r;
  if (r > 1e-12f) {
    *uc = c / r;
    *us = s / r;
  } else {
    *uc = 1.0f;
    *us = 0.0f;
  }
}

// Throws std::invalid_argument when the layout's frame cannot apply to its rows (the heading
// frame needs state_dim >= 12 and skipped_leading <= 3, the velocity being a network input).
void check_frame(const StateLayout& layout);

// The network's state rows (network_state_dim x N) of raw states (state_dim x N) in the
// layout's frame.
void network_state_rows(const StateLayout& layout, const ConstMatrixRef& state, MatrixRef rows);

// In place: a change (state_dim x N) from the model frame of `state` to the world frame
// (to_world) or from the world to the model frame. A no-op for Frame::kWorld.
void rotate_change(const StateLayout& layout, const ConstMatrixRef& state, MatrixRef change,
                   bool to_world);

}  // namespace roachlab::learning
