// Shared helpers for the roachlab_learning unit tests.
#pragma once

#include <cmath>
#include <random>

#include "roachlab/learning/learning.hpp"

namespace roachlab::learning::test {

inline Matrix random_matrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed,
                            double scale = 1.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g(0.0f, static_cast<float>(scale));
  Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i)
    m.data()[i] = g(rng);
  return m;
}

// Replace every parameter by uniform(-0.5, 0.5) (biases shifted by +0.1 so most ReLUs are
// active and every tensor gets a non-zero gradient).
inline void randomize(DynamicsModel& model, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (auto& l : model.layers()) {
    for (Eigen::Index i = 0; i < l.weight.size(); ++i)
      l.weight.data()[i] = u(rng);
    for (Eigen::Index i = 0; i < l.bias.size(); ++i)
      l.bias.data()[i] = u(rng) + 0.1f;
  }
}

// Random but valid normalisers, so predict() exercises them.
inline void random_normalizers(DynamicsModel& model, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> m(-2.0f, 2.0f), s(0.2f, 3.0f);
  Vector im(model.input_dim()), is(model.input_dim()), om(model.output_dim()),
      os(model.output_dim());
  for (Eigen::Index i = 0; i < im.size(); ++i) {
    im[i] = m(rng);
    is[i] = s(rng);
  }
  for (Eigen::Index i = 0; i < om.size(); ++i) {
    om[i] = m(rng);
    os[i] = s(rng);
  }
  model.set_normalizers(Normalizer(im, is), Normalizer(om, os));
}

// Largest |a - b| / max(|b|, floor) over all entries.
inline double max_rel_diff(const Matrix& a, const Matrix& b, double floor = 1e-3) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double d = std::abs(static_cast<double>(a.data()[i]) - b.data()[i]);
    worst = std::max(worst, d / std::max(floor, std::abs(static_cast<double>(b.data()[i]))));
  }
  return worst;
}

// Largest ||a_c - b_c|| / ||b_c|| over columns c (relative error of each predicted vector).
inline double max_col_rel_diff(const Matrix& a, const Matrix& b) {
  double worst = 0.0;
  for (Eigen::Index c = 0; c < a.cols(); ++c) {
    worst = std::max(worst, static_cast<double>((a.col(c) - b.col(c)).norm()) /
                                std::max(1e-30, static_cast<double>(b.col(c).norm())));
  }
  return worst;
}

inline ConditionedModelSettings small_conditioned(int conditioning_dim) {
  ConditionedModelSettings s;
  s.conditioning_dim = conditioning_dim;
  s.state_hidden = 5;
  s.conditioning_hidden = {4, 3};
  s.conditioning_out = 3;
  s.fused_hidden = 6;
  s.seed = 3;
  return s;
}

inline ImageModelSettings small_image() {
  ImageModelSettings s;
  static_cast<ConditionedModelSettings&>(s) = small_conditioned(6);
  return s;
}

inline OneHotModelSettings small_one_hot() {
  OneHotModelSettings s;
  static_cast<ConditionedModelSettings&>(s) = small_conditioned(4);
  return s;
}

}  // namespace roachlab::learning::test
