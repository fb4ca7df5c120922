#include "roachlab/vision/projection.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace roachlab::vision {
namespace {

// numpy's legacy random_sample(): 53-bit double from two 32-bit Mersenne Twister outputs.
double uniform01_53(std::mt19937& rng) {
  const std::uint32_t a = static_cast<std::uint32_t>(rng()) >> 5;
  const std::uint32_t b = static_cast<std::uint32_t>(rng()) >> 6;
  return (static_cast<double>(a) * 67108864.0 + static_cast<double>(b)) / 9007199254740992.0;
}

}  // namespace

RandomProjection::RandomProjection(int in_dim, int out_dim, std::uint32_t seed)
    : in_dim_(in_dim), out_dim_(out_dim), seed_(seed) {
  if (in_dim <= 0 || out_dim <= 0) {
    throw std::invalid_argument("projection sizes must be positive, got " + std::to_string(in_dim) +
                                " x " + std::to_string(out_dim));
  }
  std::mt19937 rng(seed);
  w_.resize(static_cast<std::size_t>(in_dim) * out_dim);
  for (double& w : w_) {
    w = -1.0 + 2.0 * uniform01_53(rng);
  }
}

void RandomProjection::apply(const std::vector<float>& in, std::vector<float>& out) const {
  if (static_cast<int>(in.size()) != in_dim_) {
    throw std::invalid_argument("projection expects " + std::to_string(in_dim_) + " values, got " +
                                std::to_string(in.size()));
  }
  out.assign(out_dim_, 0.0f);
  for (int j = 0; j < out_dim_; ++j) {
    double acc = 0.0;
    for (int i = 0; i < in_dim_; ++i) {
      acc += static_cast<double>(in[i]) * w_[static_cast<std::size_t>(i) * out_dim_ + j];
    }
    out[j] = static_cast<float>(acc);
  }
}

Standardisation Standardisation::fit(const std::vector<std::vector<float>>& rows) {
  if (rows.size() < 2) {
    throw std::invalid_argument("normalisation needs at least 2 samples, got " +
                                std::to_string(rows.size()));
  }
  const std::size_t dim = rows.front().size();
  if (dim == 0) {
    throw std::invalid_argument("normalisation samples are empty");
  }
  std::vector<double> sum(dim, 0.0);
  for (const auto& r : rows) {
    if (r.size() != dim) {
      throw std::invalid_argument("normalisation samples differ in length (" + std::to_string(dim) +
                                  " vs " + std::to_string(r.size()) + ")");
    }
    for (std::size_t k = 0; k < dim; ++k) {
      if (!std::isfinite(r[k])) {
        throw std::invalid_argument("normalisation sample has a non-finite value");
      }
      sum[k] += r[k];
    }
  }
  const double n = static_cast<double>(rows.size());
  Standardisation s;
  s.mean.resize(dim);
  s.stddev.resize(dim);
  std::vector<double> sq(dim, 0.0);
  for (std::size_t k = 0; k < dim; ++k) {
    s.mean[k] = static_cast<float>(sum[k] / n);
  }
  for (const auto& r : rows) {
    for (std::size_t k = 0; k < dim; ++k) {
      const double d = r[k] - sum[k] / n;
      sq[k] += d * d;
    }
  }
  for (std::size_t k = 0; k < dim; ++k) {
    const double sd = std::sqrt(sq[k] / n);
    const double scale = std::max(std::abs(sum[k] / n), 1.0);
    s.stddev[k] = sd > 1e-9 * scale ? static_cast<float>(sd) : 1.0f;
  }
  return s;
}

void Standardisation::apply(std::vector<float>& x) const {
  if (x.size() != mean.size()) {
    throw std::invalid_argument("normalisation expects " + std::to_string(mean.size()) +
                                " values, got " + std::to_string(x.size()));
  }
  for (std::size_t k = 0; k < x.size(); ++k) {
    x[k] = (x[k] - mean[k]) / stddev[k];
  }
}

}  // namespace roachlab::vision
