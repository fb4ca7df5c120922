#include "roachlab/learning/training.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "detail.hpp"
#include "roachlab/core/splitmix64.hpp"
#include "roachlab/learning/frame.hpp"

namespace roachlab::learning {

namespace {

constexpr std::uint64_t kSplitStream = 0x5D1F3A9C27E4B861ull;
constexpr std::uint64_t kOrderStream = 0xA24BAED4963EE407ull;
constexpr std::uint64_t kNoiseStream = 0x3C6EF372FE94F82Bull;

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  detail::SplitMix64 mix(seed ^ stream);
  mix.next();
  detail::SplitMix64 mix2(mix.next() + index * core::kSplitMix64Gamma);
  return mix2.next();
}

using detail::gather;

Matrix gather_input(const DynamicsModel& model, const TrainingData& d,
                    const std::vector<Eigen::Index>& idx) {
  const int ns = model.layout().network_state_dim();
  const int skip = model.layout().skipped_leading;
  Matrix x(model.input_dim(), static_cast<Eigen::Index>(idx.size()));
  for (std::size_t c = 0; c < idx.size(); ++c) {
    x.col(c).head(ns) = d.states.col(idx[c]).segment(skip, ns);
    x.col(c).tail(model.layout().action_dim) = d.actions.col(idx[c]);
  }
  if (model.layout().frame != Frame::kWorld)
    network_state_rows(model.layout(), gather(d.states, idx), x.topRows(ns));
  return x;
}

// The measured changes of the samples idx in the model's frame (the training targets).
Matrix gather_targets(const DynamicsModel& model, const TrainingData& d,
                      const std::vector<Eigen::Index>& idx) {
  Matrix y = gather(d.deltas, idx);
  if (model.layout().frame != Frame::kWorld)
    rotate_change(model.layout(), gather(d.states, idx), y, false);
  return y;
}

void check_data(const DynamicsModel& model, const TrainingData& d) {
  const Eigen::Index n = d.size();
  const auto& l = model.layout();
  auto bad = [](const std::string& what) { throw std::invalid_argument("train data: " + what); };
  if (d.states.rows() != l.state_dim)
    bad("states must have " + std::to_string(l.state_dim) + " rows");
  if (d.actions.rows() != l.action_dim || d.actions.cols() != n) {
    bad("actions must be " + std::to_string(l.action_dim) + " x " + std::to_string(n));
  }
  if (d.deltas.rows() != l.state_dim || d.deltas.cols() != n) {
    bad("deltas must be " + std::to_string(l.state_dim) + " x " + std::to_string(n));
  }
  if (model.conditioning_dim() > 0 &&
      (d.conditioning.rows() != model.conditioning_dim() || d.conditioning.cols() != n)) {
    bad("conditioning must be " + std::to_string(model.conditioning_dim()) + " x " +
        std::to_string(n));
  }
  if (static_cast<Eigen::Index>(d.rollout_ids.size()) != n)
    bad("need one rollout id per sample");
}

double eval_normalized(const DynamicsModel& model, const Matrix& x, const Matrix& c,
                       const Matrix& y, int batch, int threads, ForwardCache& cache) {
  const Eigen::Index n = x.cols();
  if (n == 0)
    return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  const bool cond = model.conditioning_dim() > 0;
  for (Eigen::Index c0 = 0; c0 < n; c0 += batch) {
    const Eigen::Index nb = std::min<Eigen::Index>(batch, n - c0);
    model.forward(x.middleCols(c0, nb),
                  cond ? ConstMatrixRef(c.middleCols(c0, nb)) : ConstMatrixRef(c), cache, threads);
    sum += (cache.output() - y.middleCols(c0, nb)).cast<double>().squaredNorm();
  }
  return sum / (static_cast<double>(n) * static_cast<double>(y.rows()));
}

void adam_update(float* p, float* m, float* v, const float* g, Eigen::Index n, float b1, float b2,
                 float step, float bc2_sqrt, float eps) {
  Eigen::Map<Eigen::ArrayXf> P(p, n), M(m, n), V(v, n);
  const Eigen::Map<const Eigen::ArrayXf> G(g, n);
  M = b1 * M + (1.0f - b1) * G;
  V = b2 * V + (1.0f - b2) * G.square();
  P -= step * M / (V.sqrt() / bc2_sqrt + eps);
}

// Runs of consecutive transitions among the samples idx (ascending sample indices): half-open
// position ranges [b, e) of idx whose samples share a rollout and have steps +1 apart.
std::vector<std::pair<std::size_t, std::size_t>> consecutive_runs(
    const TrainingData& d, const std::vector<Eigen::Index>& idx) {
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  std::size_t b = 0;
  for (std::size_t p = 1; p <= idx.size(); ++p) {
    const bool breaks = p == idx.size() ||
                        d.rollout_ids[static_cast<std::size_t>(idx[p])] !=
                            d.rollout_ids[static_cast<std::size_t>(idx[p - 1])] ||
                        d.steps[static_cast<std::size_t>(idx[p])] !=
                            d.steps[static_cast<std::size_t>(idx[p - 1])] + 1;
    if (breaks) {
      runs.emplace_back(b, p);
      b = p;
    }
  }
  return runs;
}

// Positions (into idx) of chains of k transitions: every start (stride 1) when rng is null,
// else non-overlapping chains from a random offset in [0, k) per run.
std::vector<std::size_t> chain_starts(const std::vector<std::pair<std::size_t, std::size_t>>& runs,
                                      int k, detail::SplitMix64* rng) {
  std::vector<std::size_t> out;
  const auto kk = static_cast<std::size_t>(k);
  for (const auto& [b, e] : runs) {
    if (e - b < kk)
      continue;
    const std::size_t offset = rng == nullptr ? 0 : rng->below(std::min(kk, e - b - kk + 1));
    for (std::size_t p = b + offset; p + kk <= e; p += rng == nullptr ? 1 : kk)
      out.push_back(p);
  }
  return out;
}

struct MultiStepWork {
  std::vector<Matrix> x;       // per step: normalised input
  std::vector<Matrix> c;       // per step: conditioning (conditioned models)
  std::vector<Matrix> err;     // per step: (s^(j+1) - s(j+1)) / std
  std::vector<Matrix> state;   // per step: s^(j) (heading frame)
  std::vector<Matrix> change;  // per step: the predicted change in the model frame (heading)
  std::vector<ForwardCache> cache;
  Matrix s, a, raw, g, d_out, d_x, gcs, none;
  LayerList step_grads;
  BackwardScratch scratch;
};

// The k-step loss of the chains whose first samples are idx[starts[0..nb)], and with
// grads != nullptr its gradient (backpropagation through the rollout, TrainSettings).
double multistep_batch(const DynamicsModel& model, const TrainingData& d,
                       const std::vector<Eigen::Index>& idx, const std::size_t* starts,
                       Eigen::Index nb, int k, int threads, MultiStepWork& w, LayerList* grads,
                       detail::SplitMix64* noise, float noise_sd) {
  const StateLayout& l = model.layout();
  const int sd = l.state_dim, ns = l.network_state_dim(), skip = l.skipped_leading;
  const bool cond = model.conditioning_dim() > 0;
  const bool heading = l.frame == Frame::kHeading;
  const auto kk = static_cast<std::size_t>(k);
  if (w.x.size() < kk) {
    w.x.resize(kk);
    w.c.resize(kk);
    w.err.resize(kk);
    w.state.resize(kk);
    w.change.resize(kk);
    w.cache.resize(kk);
  }
  auto sample = [&](Eigen::Index c, int j) { return idx[starts[c] + static_cast<std::size_t>(j)]; };
  w.s.resize(sd, nb);
  for (Eigen::Index c = 0; c < nb; ++c)
    w.s.col(c) = d.states.col(sample(c, 0));
  const Vector& inv_out = model.output_normalizer().inverse_stddev();
  double loss = 0.0;
  const double count = static_cast<double>(sd) * static_cast<double>(nb) * k;
  w.a.resize(l.action_dim, nb);
  w.raw.resize(sd, nb);
  for (int j = 0; j < k; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    Matrix& x = w.x[jj];
    x.resize(model.input_dim(), nb);
    if (cond)
      w.c[jj].resize(model.conditioning_dim(), nb);
    for (Eigen::Index c = 0; c < nb; ++c) {
      w.a.col(c) = d.actions.col(sample(c, j));
      if (cond)
        w.c[jj].col(c) = d.conditioning.col(sample(c, j));
    }
    model.normalize_input(w.s, w.a, x);
    if (noise != nullptr && noise_sd > 0.0f)
      for (Eigen::Index q = 0; q < x.size(); ++q)
        x.data()[q] += noise_sd * static_cast<float>(noise->normal());
    model.forward(x, cond ? ConstMatrixRef(w.c[jj]) : ConstMatrixRef(w.none), w.cache[jj], threads);
    model.output_normalizer().denormalize(w.cache[jj].output(), w.raw);
    if (heading) {
      w.state[jj] = w.s;
      w.change[jj] = w.raw;
      rotate_change(l, w.s, w.raw, true);
    }
    w.s += w.raw;
    Matrix& e = w.err[jj];
    e.resize(sd, nb);
    for (Eigen::Index c = 0; c < nb; ++c) {
      const Eigen::Index i = sample(c, j);
      e.col(c) = (w.s.col(c) - d.states.col(i) - d.deltas.col(i)).cwiseProduct(inv_out);
    }
    loss += e.cast<double>().squaredNorm();
  }
  loss /= count;
  if (grads == nullptr)
    return loss;
  const Vector& inv_in = model.input_normalizer().inverse_stddev();
  const Vector& sd_out = model.output_normalizer().stddev();
  const auto scale = static_cast<float>(2.0 / count);
  w.g.setZero(sd, nb);  // dL / d s^(j+1)
  for (int j = k - 1; j >= 0; --j) {
    const auto jj = static_cast<std::size_t>(j);
    w.g.array() += scale * (w.err[jj].array().colwise() * inv_out.array());
    // dL / d(change j in the model frame); with the heading frame also dL / d(cos, sin yaw of
    // s^(j)) through the rotation R = [c -s; s c] of the change (frame.hpp)
    w.d_out = w.g;
    if (heading) {
      w.gcs.setZero(2, nb);
      const Matrix& st = w.state[jj];
      const Matrix& ch = w.change[jj];
      for (Eigen::Index c = 0; c < nb; ++c) {
        float cy = 1, sy = 0, r = 0;
        unit_heading(st(kFrameRowCosYaw, c), st(kFrameRowSinYaw, c), &cy, &sy, &r);
        for (const auto& p : kFramePairs) {
          const float g1 = w.g(p[0], c), g2 = w.g(p[1], c);
          const float b1 = ch(p[0], c), b2 = ch(p[1], c);
          w.d_out(p[0], c) = cy * g1 + sy * g2;
          w.d_out(p[1], c) = -sy * g1 + cy * g2;
          w.gcs(0, c) += g1 * b1 + g2 * b2;
          w.gcs(1, c) += -g1 * b2 + g2 * b1;
        }
      }
    }
    w.d_out.array().colwise() *= sd_out.array();  // dL / d(network output j)
    model.backward(w.x[jj], cond ? ConstMatrixRef(w.c[jj]) : ConstMatrixRef(w.none), w.cache[jj],
                   w.d_out, w.step_grads, w.scratch, threads);
    for (std::size_t q = 0; q < grads->size(); ++q) {
      if (j == k - 1) {
        (*grads)[q].weight = w.step_grads[q].weight;
        (*grads)[q].bias = w.step_grads[q].bias;
      } else {
        (*grads)[q].weight += w.step_grads[q].weight;
        (*grads)[q].bias += w.step_grads[q].bias;
      }
    }
    if (j > 0) {  // through the input x_j = (s^(j) rows - mean) / std into s^(j)
      w.d_x.resize(model.input_dim(), nb);
      model.input_gradient(w.d_out, w.scratch, w.d_x);
      w.d_x.topRows(ns).array().colwise() *= inv_in.head(ns).array();  // dL / d(network rows)
      if (!heading) {
        w.g.middleRows(skip, ns) += w.d_x.topRows(ns);
      } else {
        const Matrix& st = w.state[jj];
        const int rvx = kFrameRowVx - skip, rvy = kFrameRowVy - skip;
        const int rc = kFrameRowCosYaw - skip, rs = kFrameRowSinYaw - skip;
        for (Eigen::Index c = 0; c < nb; ++c) {
          float cy = 1, sy = 0, r = 0;
          unit_heading(st(kFrameRowCosYaw, c), st(kFrameRowSinYaw, c), &cy, &sy, &r);
          const float vx = st(kFrameRowVx, c), vy = st(kFrameRowVy, c);
          const float h1 = w.d_x(rvx, c), h2 = w.d_x(rvy, c);
          w.d_x(rvx, c) = cy * h1 - sy * h2;  // (vx, vy) rows: R h
          w.d_x(rvy, c) = sy * h1 + cy * h2;
          w.d_x(rc, c) = 0.0f;  // the heading is not an input
          w.d_x(rs, c) = 0.0f;
          w.gcs(0, c) += h1 * vx + h2 * vy;
          w.gcs(1, c) += h1 * vy - h2 * vx;
          // gcs holds dL / d(unit heading u); through u = (c, s) / r: (g - u (u . g)) / r
          if (r > 1e-12f) {
            const float dot = cy * w.gcs(0, c) + sy * w.gcs(1, c);
            w.gcs(0, c) = (w.gcs(0, c) - cy * dot) / r;
            w.gcs(1, c) = (w.gcs(1, c) - sy * dot) / r;
          } else {
            w.gcs(0, c) = w.gcs(1, c) = 0.0f;
          }
        }
        w.g.middleRows(skip, ns) += w.d_x.topRows(ns);
        w.g.row(kFrameRowCosYaw) += w.gcs.row(0);
        w.g.row(kFrameRowSinYaw) += w.gcs.row(1);
      }
    }
  }
  return loss;
}

double multistep_eval(const DynamicsModel& model, const TrainingData& d,
                      const std::vector<Eigen::Index>& idx, int k, int batch, int threads,
                      MultiStepWork& w) {
  const std::vector<std::size_t> starts = chain_starts(consecutive_runs(d, idx), k, nullptr);
  if (starts.empty())
    return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  const auto n = static_cast<Eigen::Index>(starts.size());
  const Eigen::Index per = std::max<Eigen::Index>(1, batch / k);
  for (Eigen::Index b = 0; b < n; b += per) {
    const Eigen::Index nb = std::min(per, n - b);
    sum += multistep_batch(model, d, idx, starts.data() + b, nb, k, threads, w, nullptr, nullptr,
                           0.0f) *
           static_cast<double>(nb);
  }
  return sum / static_cast<double>(n);
}

// 0, 1, ..., N - 1.
std::vector<Eigen::Index> every_sample(const TrainingData& d) {
  std::vector<Eigen::Index> all(static_cast<std::size_t>(d.size()));
  for (Eigen::Index i = 0; i < d.size(); ++i)
    all[static_cast<std::size_t>(i)] = i;
  return all;
}

void check_steps(const TrainingData& d) {
  if (d.steps.size() != d.rollout_ids.size())
    throw std::invalid_argument(
        "train data: the multi-step loss needs the step of every sample (TrainingData::steps)");
}

}  // namespace

RolloutSplit split_by_rollout(const std::vector<std::int64_t>& rollout_ids, double fraction,
                              std::uint64_t seed) {
  if (!(fraction >= 0.0 && fraction < 1.0)) {
    throw std::invalid_argument("validation fraction must be in [0, 1)");
  }
  std::vector<std::int64_t> distinct(rollout_ids);
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  const std::size_t r = distinct.size();
  std::size_t k = static_cast<std::size_t>(std::llround(fraction * static_cast<double>(r)));
  if (fraction > 0.0 && k == 0 && r >= 2)
    k = 1;
  if (r > 0 && k >= r)
    k = r - 1;
  detail::SplitMix64 rng(stream_seed(seed, kSplitStream, 0));
  for (std::size_t i = r; i-- > 1;) {
    std::swap(distinct[i], distinct[rng.below(i + 1)]);
  }
  return split_by_ids(rollout_ids, std::vector<std::int64_t>(
                                       distinct.begin(), distinct.begin() + static_cast<long>(k)));
}

RolloutSplit split_by_ids(const std::vector<std::int64_t>& rollout_ids,
                          std::vector<std::int64_t> held_out) {
  std::sort(held_out.begin(), held_out.end());
  held_out.erase(std::unique(held_out.begin(), held_out.end()), held_out.end());
  std::vector<std::int64_t> distinct(rollout_ids);
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  for (std::int64_t id : held_out)
    if (!std::binary_search(distinct.begin(), distinct.end(), id))
      throw std::invalid_argument("validation rollout " + std::to_string(id) +
                                  " is not in the training data");
  if (!held_out.empty() && held_out.size() >= distinct.size())
    throw std::invalid_argument("every rollout is held out for validation: nothing to train on");
  RolloutSplit split;
  split.validation_rollouts = held_out;
  for (std::size_t i = 0; i < rollout_ids.size(); ++i) {
    const bool held = std::binary_search(held_out.begin(), held_out.end(), rollout_ids[i]);
    (held ? split.validation : split.train).push_back(static_cast<Eigen::Index>(i));
  }
  return split;
}

RolloutSplit training_split(const std::vector<std::int64_t>& rollout_ids,
                            const TrainSettings& settings) {
  if (!settings.validation_rollouts.empty())
    return split_by_ids(rollout_ids, settings.validation_rollouts);
  return split_by_rollout(rollout_ids, settings.validation_fraction, settings.seed);
}

std::vector<Eigen::Index> epoch_order(std::uint64_t seed, int epoch, Eigen::Index n) {
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i)
    order[static_cast<std::size_t>(i)] = i;
  detail::SplitMix64 rng(stream_seed(seed, kOrderStream, static_cast<std::uint64_t>(epoch)));
  for (std::size_t i = order.size(); i-- > 1;) {
    std::swap(order[i], order[rng.below(i + 1)]);
  }
  return order;
}

Adam::Adam(const LayerList& shapes, float learning_rate, float beta1, float beta2, float epsilon)
    : lr_(learning_rate),
      b1_(beta1),
      b2_(beta2),
      eps_(epsilon),
      m_(zeros_like(shapes)),
      v_(zeros_like(shapes)) {}

void Adam::step(LayerList& params, const LayerList& grads, int threads) {
  if (params.size() != m_.size() || grads.size() != m_.size()) {
    throw std::invalid_argument("Adam::step: parameter list does not match the optimiser");
  }
  ++t_;
  const double bc1 = 1.0 - std::pow(static_cast<double>(b1_), static_cast<double>(t_));
  const double bc2 = 1.0 - std::pow(static_cast<double>(b2_), static_cast<double>(t_));
  const float step = static_cast<float>(static_cast<double>(lr_) / bc1);
  const float bc2_sqrt = static_cast<float>(std::sqrt(bc2));
  for (std::size_t i = 0; i < params.size(); ++i) {
    if (params[i].weight.size() != m_[i].weight.size() ||
        grads[i].weight.size() != m_[i].weight.size() ||
        params[i].bias.size() != m_[i].bias.size() || grads[i].bias.size() != m_[i].bias.size()) {
      throw std::invalid_argument("Adam::step: tensor shapes changed");
    }
    const Eigen::Index size = params[i].weight.size();
    const int t = size >= (1 << 16) ? std::max(1, threads) : 1;
    if (t == 1) {
      adam_update(params[i].weight.data(), m_[i].weight.data(), v_[i].weight.data(),
                  grads[i].weight.data(), size, b1_, b2_, step, bc2_sqrt, eps_);
    } else {
      detail::parallel_chunks(t, t, [&](int p, int) {
        Eigen::Index c0 = 0, nc = 0;
        detail::chunk(size, t, p, c0, nc);
        adam_update(params[i].weight.data() + c0, m_[i].weight.data() + c0,
                    v_[i].weight.data() + c0, grads[i].weight.data() + c0, nc, b1_, b2_, step,
                    bc2_sqrt, eps_);
      });
    }
    adam_update(params[i].bias.data(), m_[i].bias.data(), v_[i].bias.data(), grads[i].bias.data(),
                params[i].bias.size(), b1_, b2_, step, bc2_sqrt, eps_);
  }
}

double loss_and_gradient(const DynamicsModel& model, const ConstMatrixRef& x,
                         const ConstMatrixRef& conditioning, const ConstMatrixRef& y,
                         LayerList& grads, ForwardCache& cache, BackwardScratch& scratch,
                         Matrix& d_output, int threads) {
  if (y.rows() != model.output_dim() || y.cols() != x.cols()) {
    throw std::invalid_argument("loss_and_gradient: targets must be output_dim x N");
  }
  model.forward(x, conditioning, cache, threads);
  const double count = static_cast<double>(y.rows()) * static_cast<double>(y.cols());
  d_output.resize(y.rows(), y.cols());
  d_output = cache.output() - y;
  const double loss = d_output.cast<double>().squaredNorm() / count;
  d_output *= static_cast<float>(2.0 / count);
  model.backward(x, conditioning, cache, d_output, grads, scratch, threads);
  return loss;
}

double normalized_mse(const DynamicsModel& model, const TrainingData& data, int threads) {
  check_data(model, data);
  Matrix x(model.input_dim(), data.size());
  model.normalize_input(data.states, data.actions, x);
  Matrix y = data.deltas;
  rotate_change(model.layout(), data.states, y, false);
  model.output_normalizer().normalize(y, y);
  ForwardCache cache;
  return eval_normalized(model, x, data.conditioning, y, 1000, threads, cache);
}

double multistep_loss(const DynamicsModel& model, const TrainingData& data, int k, int threads) {
  check_data(model, data);
  check_steps(data);
  if (k < 1)
    throw std::invalid_argument("multistep_loss: k must be >= 1");
  const std::vector<Eigen::Index> all = every_sample(data);
  MultiStepWork w;
  return multistep_eval(model, data, all, k, 1000, threads, w);
}

double multistep_loss_and_gradient(const DynamicsModel& model, const TrainingData& data, int k,
                                   LayerList& grads, int threads) {
  check_data(model, data);
  check_steps(data);
  if (k < 1)
    throw std::invalid_argument("multistep_loss_and_gradient: k must be >= 1");
  const std::vector<Eigen::Index> all = every_sample(data);
  const std::vector<std::size_t> starts = chain_starts(consecutive_runs(data, all), k, nullptr);
  if (starts.empty())
    throw std::invalid_argument("multistep_loss_and_gradient: no chain of k transitions");
  grads = zeros_like(model.layers());
  MultiStepWork w;
  return multistep_batch(model, data, all, starts.data(), static_cast<Eigen::Index>(starts.size()),
                         k, threads, w, &grads, nullptr, 0.0f);
}

TrainResult train(DynamicsModel& model, const TrainingData& data, const TrainSettings& s) {
  const auto t0 = std::chrono::steady_clock::now();
  check_data(model, data);
  if (s.batch_size <= 0 || s.epochs < 0 || s.threads < 1) {
    throw std::invalid_argument("TrainSettings: need batch_size > 0, epochs >= 0, threads >= 1");
  }
  if (s.input_noise && !(s.noise_to_signal >= 0.0f)) {
    throw std::invalid_argument("TrainSettings: noise_to_signal must be >= 0");
  }
  if (!s.output_weights.empty()) {
    if (static_cast<int>(s.output_weights.size()) != model.output_dim())
      throw std::invalid_argument("TrainSettings: output_weights needs one weight per output (" +
                                  std::to_string(model.output_dim()) + ")");
    for (float w : s.output_weights)
      if (!(w > 0.0F) || !std::isfinite(w))
        throw std::invalid_argument("TrainSettings: output weights must be finite and > 0");
    if (!s.fit_normalization)
      throw std::invalid_argument("TrainSettings: output_weights need fit_normalization");
  }
  if (s.rollout_steps < 1 || s.rollout_steps > 50)
    throw std::invalid_argument("TrainSettings: rollout_steps must be in [1, 50]");
  if (s.patience < 0)
    throw std::invalid_argument("TrainSettings: patience must be >= 0");
  if ((s.patience > 0 || s.keep_best_epoch) && !(s.validation_fraction > 0.0) &&
      s.validation_rollouts.empty())
    throw std::invalid_argument(
        "TrainSettings: early stopping and keep_best_epoch need a validation split "
        "(validation_fraction > 0 or validation_rollouts)");
  const int k = s.rollout_steps;
  if (k > 1)
    check_steps(data);
  const RolloutSplit split = training_split(data.rollout_ids, s);
  if (split.train.empty())
    throw std::invalid_argument("train data: no training samples");

  const bool cond = model.conditioning_dim() > 0;
  Matrix x_tr = gather_input(model, data, split.train);
  Matrix y_tr = gather_targets(model, data, split.train);
  if (s.fit_normalization) {
    Normalizer out = Normalizer::fit(y_tr);
    if (!s.output_weights.empty()) {
      Vector sd = out.stddev();
      for (Eigen::Index j = 0; j < sd.size(); ++j)
        sd(j) /= std::sqrt(s.output_weights[static_cast<std::size_t>(j)]);
      out = Normalizer(out.mean(), sd);
    }
    model.set_normalizers(Normalizer::fit(x_tr), out);
  }
  model.input_normalizer().normalize(x_tr, x_tr);
  model.output_normalizer().normalize(y_tr, y_tr);
  const Matrix c_tr = cond ? gather(data.conditioning, split.train) : Matrix();
  Matrix x_va = gather_input(model, data, split.validation);
  Matrix y_va = gather_targets(model, data, split.validation);
  model.input_normalizer().normalize(x_va, x_va);
  model.output_normalizer().normalize(y_va, y_va);
  const Matrix c_va = cond ? gather(data.conditioning, split.validation) : Matrix();

  TrainResult result;
  result.validation_rollouts = split.validation_rollouts;
  result.train_samples = x_tr.cols();
  result.validation_samples = x_va.cols();

  Adam adam(model.layers(), s.learning_rate, s.beta1, s.beta2, s.epsilon);
  const Eigen::Index n_tr = x_tr.cols();
  const Eigen::Index batch = std::min<Eigen::Index>(s.batch_size, n_tr);
  Matrix xb(model.input_dim(), batch), yb(model.output_dim(), batch);
  Matrix cb(cond ? model.conditioning_dim() : 0, cond ? batch : 0);
  Matrix d_output;
  LayerList grads = zeros_like(model.layers());
  ForwardCache cache;
  BackwardScratch scratch;
  detail::SplitMix64 noise(stream_seed(s.seed, kNoiseStream, 0));

  const auto runs = k > 1 ? consecutive_runs(data, split.train)
                          : std::vector<std::pair<std::size_t, std::size_t>>{};
  if (k > 1 && chain_starts(runs, k, nullptr).empty())
    throw std::invalid_argument("train data: no chain of " + std::to_string(k) +
                                " consecutive transitions to train the multi-step loss on");
  MultiStepWork ms;
  LayerList best_layers;
  double best_loss = std::numeric_limits<double>::infinity();
  int since_best = 0;
  for (int epoch = 1; epoch <= s.epochs; ++epoch) {
    double loss_sum = 0.0;
    double loss_count = 0.0;
    if (k > 1) {
      // Non-overlapping chains from a random offset per run, visited in a shuffled order.
      detail::SplitMix64 rng(stream_seed(s.seed, kOrderStream, static_cast<std::uint64_t>(epoch)));
      std::vector<std::size_t> starts = chain_starts(runs, k, &rng);
      for (std::size_t i = starts.size(); i-- > 1;)
        std::swap(starts[i], starts[rng.below(i + 1)]);
      const auto n_chains = static_cast<Eigen::Index>(starts.size());
      const Eigen::Index per = std::max<Eigen::Index>(1, s.batch_size / k);
      for (Eigen::Index b = 0; b < n_chains; b += per) {
        const Eigen::Index nb = std::min(per, n_chains - b);
        const double loss =
            multistep_batch(model, data, split.train, starts.data() + b, nb, k, s.threads, ms,
                            &grads, s.input_noise ? &noise : nullptr, s.noise_to_signal);
        adam.step(model.layers(), grads, s.threads);
        loss_sum += loss * static_cast<double>(nb);
        loss_count += static_cast<double>(nb);
      }
    }
    const auto order = k > 1 ? std::vector<Eigen::Index>{} : epoch_order(s.seed, epoch, n_tr);
    for (Eigen::Index start = 0; k == 1 && start < n_tr; start += batch) {
      const Eigen::Index nb = std::min<Eigen::Index>(batch, n_tr - start);
      if (xb.cols() != nb) {
        xb.resize(Eigen::NoChange, nb);
        yb.resize(Eigen::NoChange, nb);
        if (cond)
          cb.resize(Eigen::NoChange, nb);
      }
      for (Eigen::Index c = 0; c < nb; ++c) {
        const Eigen::Index i = order[static_cast<std::size_t>(start + c)];
        xb.col(c) = x_tr.col(i);
        yb.col(c) = y_tr.col(i);
        if (cond)
          cb.col(c) = c_tr.col(i);
      }
      if (s.input_noise && s.noise_to_signal > 0.0f) {
        for (Eigen::Index q = 0; q < xb.size(); ++q) {
          xb.data()[q] += s.noise_to_signal * static_cast<float>(noise.normal());
        }
      }
      const double loss =
          loss_and_gradient(model, xb, cb, yb, grads, cache, scratch, d_output, s.threads);
      adam.step(model.layers(), grads, s.threads);
      loss_sum += loss * static_cast<double>(nb);
      loss_count += static_cast<double>(nb);
    }
    EpochReport rep;
    rep.epoch = epoch;
    rep.train_loss = loss_sum / std::max(1.0, loss_count);
    rep.validation_loss =
        k > 1 ? multistep_eval(model, data, split.validation, k, s.batch_size, s.threads, ms)
              : eval_normalized(model, x_va, c_va, y_va, s.batch_size, s.threads, cache);
    rep.elapsed_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result.history.push_back(rep);
    const bool finite = std::isfinite(rep.train_loss);
    const bool improved =
        finite && std::isfinite(rep.validation_loss) && rep.validation_loss < best_loss;
    if (improved) {  // snapshot before anything else can touch the layers
      best_loss = rep.validation_loss;
      result.best_epoch = epoch;
      since_best = 0;
      if (s.keep_best_epoch)
        best_layers = model.layers();
    }
    if (s.on_epoch)
      s.on_epoch(rep);
    if (!finite) {
      // Diverged (the multi-step loss can, when a rollout runs away): the layers hold NaNs or
      // infinities, so they are never returned as they are.
      result.diverged = true;
      if (!(s.keep_best_epoch && result.best_epoch != 0))
        throw std::runtime_error("training diverged in epoch " + std::to_string(epoch) +
                                 " (loss not finite); lower the learning rate or the rollout "
                                 "steps, or keep the best epoch (keep_best_epoch)");
      break;
    }
    if (!improved && s.patience > 0 && ++since_best >= s.patience && epoch < s.epochs) {
      result.stopped_early = true;  // also when the validation loss is not finite
      break;
    }
  }
  if (s.keep_best_epoch && result.best_epoch != 0) {
    if (result.best_epoch != static_cast<int>(result.history.size()))
      model.layers() = best_layers;
    result.restored_best = true;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace roachlab::learning
