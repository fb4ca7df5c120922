// The paper's fixed random projection and the per-dimension standardisation fitted on a data set.
#pragma once

#include <cstdint>
#include <vector>

namespace roachlab::vision {

// W, in_dim x out_dim (row-major), w_ij uniform in [-1, 1).
//
// Generator (documented so other tools can reproduce it): std::mt19937 seeded with `seed`; each
// value takes two 32-bit outputs a, b and forms u = ((a >> 5) * 2^26 + (b >> 6)) / 2^53, then
// w = -1 + 2u; values are drawn in row-major order. This is exactly numpy's legacy
// np.random.seed(seed); np.random.uniform(-1, 1, (in_dim, out_dim)).
class RandomProjection {
 public:
  RandomProjection() = default;
  RandomProjection(int in_dim, int out_dim, std::uint32_t seed);

  int in_dim() const { return in_dim_; }
  int out_dim() const { return out_dim_; }
  std::uint32_t seed() const { return seed_; }
  double weight(int i, int j) const { return w_[static_cast<std::size_t>(i) * out_dim_ + j]; }
  const std::vector<double>& weights() const { return w_; }

  // out[j] = sum_i in[i] * w_ij. `in` has in_dim() values; out is resized to out_dim().
  void apply(const std::vector<float>& in, std::vector<float>& out) const;

 private:
  int in_dim_ = 0;
  int out_dim_ = 0;
  std::uint32_t seed_ = 0;
  std::vector<double> w_;
};

// (x - mean) / stddev per dimension. stddev is the population standard deviation of the fit data;
// dimensions that are constant on the fit data get stddev 1 (they are only centred).
struct Standardisation {
  std::vector<float> mean;
  std::vector<float> stddev;

  bool empty() const { return mean.empty(); }
  int dim() const { return static_cast<int>(mean.size()); }
  // Fits on rows of equal length (at least 2 rows). Throws std::invalid_argument otherwise.
  static Standardisation fit(const std::vector<std::vector<float>>& rows);
  // In place; x must have dim() values.
  void apply(std::vector<float>& x) const;
};

}  // namespace roachlab::vision
