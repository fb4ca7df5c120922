#include "roachlab/planning/sampler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/core/splitmix64.hpp"

namespace roachlab::planning {

std::uint64_t SplitMix64::next() {
  return core::splitmix64_next(state_);
}

double SplitMix64::uniform() {
  return static_cast<double>(next() >> 11) * 0x1.0p-53;
}

double SplitMix64::normal() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  using roachlab::kTwoPi;
  const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(kTwoPi * u2);
  have_spare_ = true;
  return r * std::cos(kTwoPi * u2);
}

namespace {

void check_shape(const SamplerShape& s) {
  if (s.samples < 1)
    throw std::invalid_argument("sampler: samples must be >= 1");
  if (s.horizon < 1)
    throw std::invalid_argument("sampler: horizon must be >= 1");
  for (const ActionBounds* b : {&s.left, &s.right})
    if (!std::isfinite(b->min) || !std::isfinite(b->max) || b->min > b->max)
      throw std::invalid_argument("sampler: bad action bounds");
}

bool positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

// (left, right) <-> the sampling space.
struct Pair {
  double a = 0.0, b = 0.0;
};
Pair to_space(ActionSpace sp, double l, double r) {
  return sp == ActionSpace::kSpeedTurn ? Pair{0.5 * (l + r), 0.5 * (r - l)} : Pair{l, r};
}

// Sequences stored per free step as (left, right) doubles.
using Sequence = std::vector<state::Action>;

class RandomShooting final : public Sampler {
 public:
  explicit RandomShooting(const SamplerShape& s) : shape_(s), rng_(s.seed) { check_shape(s); }
  const char* name() const override { return "rs"; }
  void reset() override { rng_ = SplitMix64(shape_.seed); }
  void begin_step(const state::Action&) override {}
  void sample(int, ActionSet& actions) override {
    for (Matrix& a : actions)
      for (Eigen::Index i = 0; i < shape_.samples; ++i) {
        a(0, i) = static_cast<float>(rng_.uniform(shape_.left.min, shape_.left.max));
        a(1, i) = static_cast<float>(rng_.uniform(shape_.right.min, shape_.right.max));
      }
  }
  void update(int, const ActionSet&, const Eigen::ArrayXd&, Eigen::Index) override {}
  Eigen::Index plan(const ActionSet& actions, const Eigen::ArrayXd& costs, Eigen::Index rolled,
                    Sequence& seq) override {
    Eigen::Index best = 0;
    for (Eigen::Index i = 1; i < rolled; ++i)
      if (costs[i] < costs[best])
        best = i;
    seq.resize(actions.size());
    for (std::size_t h = 0; h < actions.size(); ++h)
      seq[h] = {actions[h](0, best), actions[h](1, best)};
    return best;
  }

 private:
  SamplerShape shape_;
  SplitMix64 rng_;
};

// Shared by CEM and MPPI: a per-step pair in the sampling space, the bounds, the warm start.
class GaussianBase : public Sampler {
 protected:
  GaussianBase(const SamplerShape& s, ActionSpace space) : shape_(s), space_(space), rng_(s.seed) {
    check_shape(s);
    centre_ = to_space(space_, 0.5 * (s.left.min + s.left.max), 0.5 * (s.right.min + s.right.max));
    mean_.assign(static_cast<std::size_t>(s.horizon), centre_);
  }
  void restart() {
    rng_ = SplitMix64(shape_.seed);
    have_mean_ = false;
    mean_.assign(mean_.size(), centre_);
  }
  // Shifts the warm start one step (the first action was sent; the last is repeated), or starts
  // from the centre of the bounds.
  void shift() {
    if (!have_mean_) {
      std::fill(mean_.begin(), mean_.end(), centre_);
      return;
    }
    std::rotate(mean_.begin(), mean_.begin() + 1, mean_.end());
    mean_.back() = mean_[mean_.size() >= 2 ? mean_.size() - 2 : 0];
  }
  // Writes the space pair (a, b) as clamped (left, right) into column i of m.
  void put(Matrix& m, Eigen::Index i, Pair p) const {
    double l = p.a, r = p.b;
    if (space_ == ActionSpace::kSpeedTurn) {
      l = p.a - p.b;
      r = p.a + p.b;
    }
    m(0, i) = static_cast<float>(std::clamp(l, shape_.left.min, shape_.left.max));
    m(1, i) = static_cast<float>(std::clamp(r, shape_.right.min, shape_.right.max));
  }
  Pair get(const Matrix& m, Eigen::Index i) const { return to_space(space_, m(0, i), m(1, i)); }
  // Candidate i = mean + noise, the noise AR(1) along the horizon with coefficient rho and the
  // stationary sd of each step's `sd` (rho 0: independent steps).
  void draw(ActionSet& actions, Eigen::Index i, const std::vector<Pair>& sd, double rho) {
    const double innov = std::sqrt(1.0 - rho * rho);
    double ea = 0.0, eb = 0.0;
    for (std::size_t h = 0; h < mean_.size(); ++h) {
      const double za = rng_.normal() * sd[h].a, zb = rng_.normal() * sd[h].b;
      ea = h == 0 ? za : rho * ea + innov * za;
      eb = h == 0 ? zb : rho * eb + innov * zb;
      put(actions[h], i, {mean_[h].a + ea, mean_[h].b + eb});
    }
  }

  SamplerShape shape_;
  ActionSpace space_;
  SplitMix64 rng_;
  Pair centre_;
  std::vector<Pair> mean_;  // H: CEM's mean, MPPI's nominal
  bool have_mean_ = false;
};

class Cem final : public GaussianBase {
 public:
  Cem(const SamplerShape& s, const CemSettings& c) : GaussianBase(s, c.space), cem_(c) {
    validate(c, s.samples);
    sd_.assign(static_cast<std::size_t>(s.horizon), Pair{c.init_sd_speed, c.init_sd_turn});
    order_.resize(static_cast<std::size_t>(s.samples));
    best_.resize(static_cast<std::size_t>(s.horizon));
  }
  const char* name() const override { return "cem"; }
  int iterations() const override { return cem_.iterations; }
  void reset() override { restart(); }
  void begin_step(const state::Action&) override {
    shift();
    std::fill(sd_.begin(), sd_.end(), Pair{cem_.init_sd_speed, cem_.init_sd_turn});
    best_cost_ = std::numeric_limits<double>::infinity();
    best_it_ = -1;
    last_it_ = -1;
  }
  void sample(int, ActionSet& actions) override {
    const auto H = static_cast<std::size_t>(shape_.horizon);
    for (std::size_t h = 0; h < H; ++h)
      put(actions[h], 0, mean_[h]);
    for (Eigen::Index i = 1; i < shape_.samples; ++i)
      draw(actions, i, sd_, cem_.correlation);
  }
  void update(int it, const ActionSet& actions, const Eigen::ArrayXd& costs,
              Eigen::Index rolled) override {
    last_it_ = it;
    const auto n = static_cast<std::size_t>(rolled);
    std::iota(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(n), Eigen::Index{0});
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(cem_.elites), n);
    auto less = [&](Eigen::Index x, Eigen::Index y) {
      return costs[x] < costs[y] || (costs[x] == costs[y] && x < y);
    };
    std::nth_element(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(k - 1),
                     order_.begin() + static_cast<std::ptrdiff_t>(n), less);
    // The cheapest elite is the step's best so far?
    const Eigen::Index top =
        *std::min_element(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(k), less);
    if (costs[top] < best_cost_) {
      best_cost_ = costs[top];
      best_it_ = it;
      best_index_ = top;
      for (std::size_t h = 0; h < best_.size(); ++h)
        best_[h] = {actions[h](0, top), actions[h](1, top)};
    }
    const double inv_k = 1.0 / static_cast<double>(k);
    for (std::size_t h = 0; h < mean_.size(); ++h) {
      double ma = 0, mb = 0;
      for (std::size_t e = 0; e < k; ++e) {
        const Pair p = get(actions[h], order_[e]);
        ma += p.a;
        mb += p.b;
      }
      ma *= inv_k;
      mb *= inv_k;
      double va = 0, vb = 0;
      for (std::size_t e = 0; e < k; ++e) {
        const Pair p = get(actions[h], order_[e]);
        va += (p.a - ma) * (p.a - ma);
        vb += (p.b - mb) * (p.b - mb);
      }
      const double a = cem_.alpha;
      mean_[h] = {a * mean_[h].a + (1 - a) * ma, a * mean_[h].b + (1 - a) * mb};
      sd_[h] = {std::max(cem_.min_sd, a * sd_[h].a + (1 - a) * std::sqrt(va * inv_k)),
                std::max(cem_.min_sd, a * sd_[h].b + (1 - a) * std::sqrt(vb * inv_k))};
    }
    have_mean_ = true;
  }
  Eigen::Index plan(const ActionSet&, const Eigen::ArrayXd&, Eigen::Index, Sequence& seq) override {
    seq.assign(best_.begin(), best_.end());
    return best_it_ == last_it_ ? best_index_ : -1;
  }

 private:
  CemSettings cem_;
  std::vector<Pair> sd_;
  std::vector<Eigen::Index> order_;
  Sequence best_;
  double best_cost_ = std::numeric_limits<double>::infinity();
  int best_it_ = -1, last_it_ = -1;
  Eigen::Index best_index_ = 0;
};

class Mppi final : public GaussianBase {
 public:
  Mppi(const SamplerShape& s, const MppiSettings& m) : GaussianBase(s, m.space), mppi_(m) {
    validate(m);
    weights_.resize(s.samples);
    sd_.assign(static_cast<std::size_t>(s.horizon), Pair{m.sd_speed, m.sd_turn});
  }
  const char* name() const override { return "mppi"; }
  int iterations() const override { return mppi_.iterations; }
  void reset() override { restart(); }
  void begin_step(const state::Action&) override { shift(); }
  void sample(int, ActionSet& actions) override {
    for (std::size_t h = 0; h < mean_.size(); ++h)
      put(actions[h], 0, mean_[h]);
    for (Eigen::Index i = 1; i < shape_.samples; ++i)
      draw(actions, i, sd_, mppi_.correlation);
  }
  void update(int, const ActionSet& actions, const Eigen::ArrayXd& costs,
              Eigen::Index rolled) override {
    mppi_weights(costs, rolled, mppi_.temperature, weights_);
    for (std::size_t h = 0; h < mean_.size(); ++h) {
      // The weighted mean of the (clamped) candidates; linear, so the space does not matter.
      double l = 0.0, r = 0.0;
      for (Eigen::Index i = 0; i < rolled; ++i) {
        l += weights_[i] * actions[h](0, i);
        r += weights_[i] * actions[h](1, i);
      }
      mean_[h] = to_space(space_, l, r);
    }
    have_mean_ = true;
  }
  Eigen::Index plan(const ActionSet&, const Eigen::ArrayXd&, Eigen::Index, Sequence& seq) override {
    seq.resize(mean_.size());
    for (std::size_t h = 0; h < mean_.size(); ++h) {
      double l = mean_[h].a, r = mean_[h].b;
      if (space_ == ActionSpace::kSpeedTurn) {
        l = mean_[h].a - mean_[h].b;
        r = mean_[h].a + mean_[h].b;
      }
      seq[h] = {std::clamp(l, shape_.left.min, shape_.left.max),
                std::clamp(r, shape_.right.min, shape_.right.max)};
    }
    return -1;
  }

 private:
  MppiSettings mppi_;
  Eigen::ArrayXd weights_;
  std::vector<Pair> sd_;  // the constant noise sd per step
};

}  // namespace

void validate(const CemSettings& c, Eigen::Index samples) {
  if (c.iterations < 1)
    throw std::invalid_argument("cem: iterations must be >= 1");
  if (c.elites < 1 || c.elites > samples)
    throw std::invalid_argument("cem: elites must be in [1, samples]");
  if (!(c.alpha >= 0.0 && c.alpha < 1.0))
    throw std::invalid_argument("cem: alpha must be in [0, 1)");
  if (!positive(c.init_sd_speed) || !positive(c.init_sd_turn) || !positive(c.min_sd))
    throw std::invalid_argument("cem: standard deviations must be finite and > 0");
  if (!(c.correlation >= 0.0 && c.correlation < 1.0))
    throw std::invalid_argument("cem: correlation must be in [0, 1)");
}

void validate(const MppiSettings& m) {
  if (m.iterations < 1)
    throw std::invalid_argument("mppi: iterations must be >= 1");
  if (!positive(m.temperature))
    throw std::invalid_argument("mppi: temperature must be finite and > 0");
  if (!positive(m.sd_speed) || !positive(m.sd_turn))
    throw std::invalid_argument("mppi: noise standard deviations must be finite and > 0");
  if (!(m.correlation >= 0.0 && m.correlation < 1.0))
    throw std::invalid_argument("mppi: correlation must be in [0, 1)");
}

void mppi_weights(const Eigen::ArrayXd& costs, Eigen::Index n, double temperature,
                  Eigen::ArrayXd& w) {
  if (n < 1 || n > costs.size() || w.size() < n)
    throw std::invalid_argument("mppi weights: bad sizes");
  const double lo = costs.head(n).minCoeff();
  if (!std::isfinite(lo)) {  // nothing usable: the plain mean
    w.head(n).setConstant(1.0 / static_cast<double>(n));
    return;
  }
  double sum = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    w[i] = std::isfinite(costs[i]) ? std::exp(-(costs[i] - lo) / temperature) : 0.0;
    sum += w[i];
  }
  w.head(n) /= sum;  // sum >= 1: the cheapest candidate has weight exp(0)
}

std::unique_ptr<Sampler> make_random_shooting(const SamplerShape& shape) {
  return std::make_unique<RandomShooting>(shape);
}
std::unique_ptr<Sampler> make_cem(const SamplerShape& shape, const CemSettings& settings) {
  return std::make_unique<Cem>(shape, settings);
}
std::unique_ptr<Sampler> make_mppi(const SamplerShape& shape, const MppiSettings& settings) {
  return std::make_unique<Mppi>(shape, settings);
}

}  // namespace roachlab::planning
