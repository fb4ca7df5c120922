// Per-row affine normalisation to mean 0 / std 1, stored with the model.
#pragma once

#include "roachlab/learning/types.hpp"

namespace roachlab::learning {

class Normalizer {
 public:
  Normalizer() = default;
  // Throws std::invalid_argument if sizes differ or a stddev is not finite and > 0.
  Normalizer(Vector mean, Vector stddev);

  // Identity (mean 0, std 1) of the given dimension.
  static Normalizer identity(int dim);

  // Statistics of `samples` (dim x N, one sample per column), computed in double. Population
  // std (divide by N, as numpy's default). A row whose std is <= min_relative_std *
  // max(1, |mean|) (a constant row) gets std 1, so it normalises to 0 instead of dividing by ~0.
  // Throws std::invalid_argument for N == 0.
  static Normalizer fit(const ConstMatrixRef& samples, double min_relative_std = 1e-6);

  int dim() const { return static_cast<int>(mean_.size()); }
  const Vector& mean() const { return mean_; }
  const Vector& stddev() const { return stddev_; }
  const Vector& inverse_stddev() const { return inv_stddev_; }

  // out = (in - mean) / std, column by column (sizes must match; out may alias in).
  void normalize(const ConstMatrixRef& in, MatrixRef out) const;
  // out = in * std + mean.
  void denormalize(const ConstMatrixRef& in, MatrixRef out) const;

  bool operator==(const Normalizer& o) const { return mean_ == o.mean_ && stddev_ == o.stddev_; }

 private:
  Vector mean_;
  Vector stddev_;
  Vector inv_stddev_;
};

}  // namespace roachlab::learning
