#include "roachlab/learning/normalizer.hpp"

#include <cmath>
#include <stdexcept>

namespace roachlab::learning {

LayerList zeros_like(const LayerList& like) {
  LayerList out(like.size());
  for (std::size_t i = 0; i < like.size(); ++i) {
    out[i].weight = Matrix::Zero(like[i].weight.rows(), like[i].weight.cols());
    out[i].bias = Vector::Zero(like[i].bias.size());
  }
  return out;
}

const char* to_string(ModelKind kind) {
  switch (kind) {
    case ModelKind::kPlain:
      return "plain";
    case ModelKind::kImageConditioned:
      return "image-conditioned";
    case ModelKind::kOneHotConditioned:
      return "one-hot-conditioned";
  }
  return "unknown";
}

Normalizer::Normalizer(Vector mean, Vector stddev)
    : mean_(std::move(mean)), stddev_(std::move(stddev)) {
  if (mean_.size() != stddev_.size()) {
    throw std::invalid_argument("Normalizer: mean and stddev sizes differ");
  }
  for (Eigen::Index i = 0; i < stddev_.size(); ++i) {
    if (!std::isfinite(mean_[i]) || !std::isfinite(stddev_[i]) || !(stddev_[i] > 0.0f)) {
      throw std::invalid_argument(
          "Normalizer: mean must be finite and stddev finite and > 0 (row " + std::to_string(i) +
          ")");
    }
  }
  inv_stddev_ = stddev_.cwiseInverse();
}

Normalizer Normalizer::identity(int dim) {
  return Normalizer(Vector::Zero(dim), Vector::Ones(dim));
}

Normalizer Normalizer::fit(const ConstMatrixRef& samples, double min_relative_std) {
  const Eigen::Index n = samples.cols();
  if (n == 0) {
    throw std::invalid_argument("Normalizer::fit: no samples");
  }
  const Eigen::MatrixXd d = samples.cast<double>();
  const Eigen::VectorXd mean = d.rowwise().mean();
  const Eigen::VectorXd var =
      (d.colwise() - mean).array().square().rowwise().sum() / static_cast<double>(n);
  Vector m(d.rows()), s(d.rows());
  for (Eigen::Index i = 0; i < d.rows(); ++i) {
    const double sd = std::sqrt(var[i]);
    const double floor = min_relative_std * std::max(1.0, std::abs(mean[i]));
    m[i] = static_cast<float>(mean[i]);
    s[i] = (sd > floor && std::isfinite(sd)) ? static_cast<float>(sd) : 1.0f;
  }
  return Normalizer(std::move(m), std::move(s));
}

void Normalizer::normalize(const ConstMatrixRef& in, MatrixRef out) const {
  out.array() = (in.array().colwise() - mean_.array()).colwise() * inv_stddev_.array();
}

void Normalizer::denormalize(const ConstMatrixRef& in, MatrixRef out) const {
  out.array() = (in.array().colwise() * stddev_.array()).colwise() + mean_.array();
}

}  // namespace roachlab::learning
