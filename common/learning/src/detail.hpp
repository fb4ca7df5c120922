// Internal helpers of roachlab_learning (not installed as public headers).
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <thread>
#include <vector>

#include "roachlab/core/splitmix64.hpp"
#include "roachlab/learning/types.hpp"

namespace roachlab::learning::detail {

// The columns idx of m, in that order.
inline Matrix gather(const Matrix& m, const std::vector<Eigen::Index>& idx) {
  Matrix out(m.rows(), static_cast<Eigen::Index>(idx.size()));
  for (std::size_t c = 0; c < idx.size(); ++c)
    out.col(static_cast<Eigen::Index>(c)) = m.col(idx[c]);
  return out;
}

// out = W * in + b, optionally followed by ReLU (fused in the same pass over out).
inline void affine(const DenseLayer& layer, const ConstMatrixRef& in, MatrixRef out, bool relu) {
  out.noalias() = layer.weight * in;
  if (relu) {
    out.array() = (out.array().colwise() + layer.bias.array()).max(0.0f);
  } else {
    out.colwise() += layer.bias;
  }
}

// d := d where act > 0, else 0 (ReLU derivative; act is the ReLU output).
inline void relu_mask(MatrixRef d, const ConstMatrixRef& act) {
  d.array() = (act.array() > 0.0f).select(d.array(), 0.0f);
}

// Gradient of a dense layer from the pre-activation delta d and its input (added to g when
// accumulating).
inline void dense_grad(const ConstMatrixRef& d, const ConstMatrixRef& in, DenseLayer& g,
                       bool accumulate) {
  if (accumulate) {
    g.weight.noalias() += d * in.transpose();
    g.bias += d.rowwise().sum();
  } else {
    g.weight.noalias() = d * in.transpose();
    g.bias = d.rowwise().sum();
  }
}

// Contiguous column chunk p of `parts` for `total` columns.
inline void chunk(Eigen::Index total, int parts, int p, Eigen::Index& c0, Eigen::Index& n) {
  const Eigen::Index base = total / parts;
  const Eigen::Index rem = total % parts;
  c0 = p * base + std::min<Eigen::Index>(p, rem);
  n = base + (p < rem ? 1 : 0);
}

constexpr Eigen::Index kMinChunkCols = 64;

// Threads actually used for `cols` columns: at least kMinChunkCols columns per thread.
inline int effective_threads(int threads, Eigen::Index cols) {
  const Eigen::Index by_size = std::max<Eigen::Index>(1, cols / kMinChunkCols);
  return static_cast<int>(std::max<Eigen::Index>(1, std::min<Eigen::Index>(threads, by_size)));
}

// Chunks handed out dynamically to `threads` threads: 2 per thread if they stay >= 64 columns.
inline int chunk_count(int threads, Eigen::Index cols) {
  if (threads <= 1)
    return 1;
  const Eigen::Index by_size = std::max<Eigen::Index>(1, cols / kMinChunkCols);
  return static_cast<int>(
      std::max<Eigen::Index>(threads, std::min<Eigen::Index>(2 * threads, by_size)));
}

// Runs f(chunk, worker) for chunk = 0 .. chunks-1 on `threads` workers (the calling thread is
// worker 0; the others are std::threads started for this call and joined before returning).
// Chunks are handed out dynamically, so a worker slowed down by other load on a shared machine
// does not hold the others up, and idle workers block in join() instead of spinning (OpenMP's
// default spin-waiting made 2 threads 3x slower than 1 on a loaded 2-core machine).
// f must not throw.
template <class F>
void parallel_chunks(int threads, int chunks, F&& f) {
  if (threads <= 1 || chunks <= 1) {
    for (int p = 0; p < chunks; ++p)
      f(p, 0);
    return;
  }
  std::atomic<int> next{0};
  auto worker = [&](int id) {
    for (int p = next.fetch_add(1); p < chunks; p = next.fetch_add(1))
      f(p, id);
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads - 1));
  for (int id = 1; id < threads; ++id)
    pool.emplace_back(worker, id);
  worker(0);
  for (auto& t : pool)
    t.join();
}

// SplitMix64: small, portable, seedable generator (identical on every platform).
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() { return core::splitmix64_next(state_); }
  // Uniform in [0, 1) with 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform integer in [0, bound) (bound > 0), rejection sampling without bias.
  std::uint64_t below(std::uint64_t bound) {
    const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % bound);
    std::uint64_t r;
    do {
      r = next();
    } while (r >= limit);
    return r % bound;
  }
  // Standard normal (Box-Muller; one value per call, deterministic).
  double normal() {
    double u1 = uniform();
    while (u1 <= 0.0)
      u1 = uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

// Xavier (Glorot) uniform initialisation, bias zero.
inline DenseLayer xavier_layer(Eigen::Index in, Eigen::Index out, SplitMix64& rng) {
  DenseLayer l;
  l.weight.resize(out, in);
  const double a = std::sqrt(6.0 / static_cast<double>(in + out));
  for (Eigen::Index c = 0; c < in; ++c) {
    for (Eigen::Index r = 0; r < out; ++r) {
      l.weight(r, c) = static_cast<float>((2.0 * rng.uniform() - 1.0) * a);
    }
  }
  l.bias = Vector::Zero(out);
  return l;
}

}  // namespace roachlab::learning::detail
