#include "roachlab/learning/frame.hpp"

#include <stdexcept>

namespace roachlab::learning {

const char* to_string(Frame frame) {
  switch (frame) {
    case Frame::kWorld:
      return "world";
    case Frame::kHeading:
      return "heading";
  }
  return "unknown";
}

void check_frame(const StateLayout& l) {
  if (l.frame == Frame::kWorld)
    return;
  if (l.frame != Frame::kHeading)
    throw std::invalid_argument("unknown model frame " +
                                std::to_string(static_cast<std::uint32_t>(l.frame)));
  if (l.state_dim <= kFrameRowSinYaw || l.skipped_leading > kFrameRowVx)
    throw std::invalid_argument(
        "the heading frame needs the roachlab state rows (state_dim >= 12, x y z skipped at most)");
}

void network_state_rows(const StateLayout& l, const ConstMatrixRef& state, MatrixRef rows) {
  const int ns = l.network_state_dim();
  rows = state.bottomRows(ns);
  if (l.frame != Frame::kHeading)
    return;
  const int skip = l.skipped_leading;
  for (Eigen::Index j = 0; j < state.cols(); ++j) {
    float c = 1, s = 0, r = 0;
    unit_heading(state(kFrameRowCosYaw, j), state(kFrameRowSinYaw, j), &c, &s, &r);
    const float vx = state(kFrameRowVx, j), vy = state(kFrameRowVy, j);
    rows(kFrameRowVx - skip, j) = c * vx + s * vy;
    rows(kFrameRowVy - skip, j) = -s * vx + c * vy;
    rows(kFrameRowCosYaw - skip, j) = 1.0f;
    rows(kFrameRowSinYaw - skip, j) = 0.0f;
  }
}

void rotate_change(const StateLayout& l, const ConstMatrixRef& state, MatrixRef change,
                   bool to_world) {
  if (l.frame != Frame::kHeading)
    return;
  for (Eigen::Index j = 0; j < state.cols(); ++j) {
    float c = 1, s = 0, r = 0;
    unit_heading(state(kFrameRowCosYaw, j), state(kFrameRowSinYaw, j), &c, &s, &r);
    if (!to_world)
      s = -s;
    for (const auto& p : kFramePairs) {
      const float a = change(p[0], j), b = change(p[1], j);
      change(p[0], j) = c * a - s * b;
      change(p[1], j) = s * a + c * b;
    }
  }
}

}  // namespace roachlab::learning
