// Basic types of roachlab_learning: float matrices with one sample per COLUMN (a batch of N
// samples is dim x N, so every layer is one GEMM), dense layers and the model kinds.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace roachlab::learning {

using Matrix = Eigen::MatrixXf;  // column-major
using Vector = Eigen::VectorXf;
using ConstMatrixRef = Eigen::Ref<const Matrix>;
using MatrixRef = Eigen::Ref<Matrix>;

// y = weight * x + bias; weight is out x in.
struct DenseLayer {
  Matrix weight;
  Vector bias;

  Eigen::Index inputs() const { return weight.cols(); }
  Eigen::Index outputs() const { return weight.rows(); }
  Eigen::Index parameter_count() const { return weight.size() + bias.size(); }
};

// Gradients (and Adam moments) have exactly the layout of the model's layers.
using LayerList = std::vector<DenseLayer>;

// Zero-filled layers with the same shapes as `like`.
LayerList zeros_like(const LayerList& like);

enum class ModelKind : std::uint32_t {
  kPlain = 1,              // [s; a] -> MLP -> delta
  kImageConditioned = 2,   // paper Fig. 3, conditioning = image features e
  kOneHotConditioned = 3,  // same shape, conditioning = one-hot terrain label
};
const char* to_string(ModelKind kind);

// The frame of a model's inputs and outputs (frame.hpp has the transforms).
//   kWorld    the paper's: the network sees the state as measured (world-frame velocity, cos and
//             sin of the heading) and predicts world-frame changes.
//   kHeading  yaw-invariant: the network sees the velocity in the robot's heading frame and no
//             heading (cos, sin yaw replaced by 1, 0), and predicts the changes of position,
//             velocity and (cos, sin) yaw in the heading frame of s(t); predict() rotates them
//             back. A legged robot on a uniform floor walks the same whichever way it faces, so
//             the network need not learn the rotation, nor correlations with where it faced.
enum class Frame : std::uint32_t { kWorld = 0, kHeading = 1 };
const char* to_string(Frame frame);

// Which rows of the state feed the network. The network input is
// [state rows skipped_leading .. state_dim-1 ; action], the output is the change of all
// state_dim values (the paper's code leaves out x, y, z but predicts their change).
struct StateLayout {
  int state_dim = 24;
  int skipped_leading = 3;
  int action_dim = 2;
  Frame frame = Frame::kWorld;

  int network_state_dim() const { return state_dim - skipped_leading; }
  int input_dim() const { return network_state_dim() + action_dim; }
  bool operator==(const StateLayout& o) const {
    return state_dim == o.state_dim && skipped_leading == o.skipped_leading &&
           action_dim == o.action_dim && frame == o.frame;
  }
};

}  // namespace roachlab::learning
