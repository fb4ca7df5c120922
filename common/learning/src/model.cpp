#include "roachlab/learning/model.hpp"

#include <stdexcept>
#include <string>

#include "detail.hpp"
#include "roachlab/learning/frame.hpp"
#include "roachlab/learning/model_io.hpp"

namespace roachlab::learning {

namespace {

void check_layout(const StateLayout& l) {
  if (l.state_dim <= 0 || l.action_dim <= 0 || l.skipped_leading < 0 ||
      l.skipped_leading >= l.state_dim) {
    throw std::invalid_argument("StateLayout: need state_dim > 0, action_dim > 0 and 0 <= " +
                                std::string("skipped_leading < state_dim"));
  }
}

void check_positive(int v, const char* what) {
  if (v <= 0) {
    throw std::invalid_argument(std::string("model settings: ") + what + " must be > 0");
  }
}

bool same_shapes(const LayerList& a, const LayerList& b) {
  if (a.size() != b.size())
    return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].weight.rows() != b[i].weight.rows() || a[i].weight.cols() != b[i].weight.cols() ||
        a[i].bias.size() != b[i].bias.size()) {
      return false;
    }
  }
  return true;
}

std::string shape(Eigen::Index r, Eigen::Index c) {
  return std::to_string(r) + "x" + std::to_string(c);
}

}  // namespace

// ---- DynamicsModel -------------------------------------------------------------------------

DynamicsModel::DynamicsModel(ModelKind kind, StateLayout layout)
    : kind_(kind),
      layout_(layout),
      input_norm_(Normalizer::identity(layout.input_dim())),
      output_norm_(Normalizer::identity(layout.state_dim)) {
  check_frame(layout_);
}

void DynamicsModel::set_normalizers(Normalizer input, Normalizer output) {
  if (input.dim() != input_dim() || output.dim() != output_dim()) {
    throw std::invalid_argument("set_normalizers: expected dimensions " +
                                std::to_string(input_dim()) + " / " + std::to_string(output_dim()) +
                                ", got " + std::to_string(input.dim()) + " / " +
                                std::to_string(output.dim()));
  }
  input_norm_ = std::move(input);
  output_norm_ = std::move(output);
}

std::size_t DynamicsModel::parameter_count() const {
  std::size_t n = 0;
  for (const auto& l : layers_)
    n += static_cast<std::size_t>(l.parameter_count());
  return n;
}

void DynamicsModel::check_conditioning(const ConstMatrixRef& conditioning, Eigen::Index n) const {
  if (conditioning_dim() == 0)
    return;
  if (conditioning.rows() != conditioning_dim() ||
      (conditioning.cols() != n && conditioning.cols() != 1)) {
    throw std::invalid_argument(std::string(to_string(kind_)) + " model: conditioning must be " +
                                std::to_string(conditioning_dim()) + " x " + std::to_string(n) +
                                " or x 1, got " + shape(conditioning.rows(), conditioning.cols()));
  }
}

void DynamicsModel::normalize_input(const ConstMatrixRef& state, const ConstMatrixRef& action,
                                    MatrixRef x) const {
  const int ns = layout_.network_state_dim();
  const int na = layout_.action_dim;
  const auto& mu = input_norm_.mean();
  const auto& inv = input_norm_.inverse_stddev();
  if (layout_.frame == Frame::kWorld) {
    x.topRows(ns).array() =
        (state.bottomRows(ns).array().colwise() - mu.head(ns).array()).colwise() *
        inv.head(ns).array();
  } else {
    network_state_rows(layout_, state, x.topRows(ns));
    x.topRows(ns).array() =
        (x.topRows(ns).array().colwise() - mu.head(ns).array()).colwise() * inv.head(ns).array();
  }
  x.bottomRows(na).array() =
      (action.array().colwise() - mu.tail(na).array()).colwise() * inv.tail(na).array();
}

void DynamicsModel::reserve(PredictWorkspace& ws, Eigen::Index max_cols) const {
  ws.input.resize(input_dim(), max_cols);
  resize_cache(ws.cache, max_cols, conditioning_dim() > 0 ? 1 : 0);
  ws.cache.cols = max_cols;
}

Matrix DynamicsModel::predict(const ConstMatrixRef& state, const ConstMatrixRef& action,
                              const ConstMatrixRef& conditioning) const {
  PredictWorkspace ws;
  Matrix delta(output_dim(), state.cols());
  predict(state, action, conditioning, delta, ws);
  return delta;
}

void DynamicsModel::predict(const ConstMatrixRef& state, const ConstMatrixRef& action,
                            const ConstMatrixRef& conditioning, MatrixRef delta,
                            PredictWorkspace& ws) const {
  const Eigen::Index n = state.cols();
  if (state.rows() != layout_.state_dim || action.rows() != layout_.action_dim ||
      action.cols() != n || delta.rows() != output_dim() || delta.cols() != n) {
    throw std::invalid_argument(
        "predict: expected state " + shape(layout_.state_dim, n) + ", action " +
        shape(layout_.action_dim, n) + ", delta " + shape(output_dim(), n) + "; got " +
        shape(state.rows(), state.cols()) + ", " + shape(action.rows(), action.cols()) + ", " +
        shape(delta.rows(), delta.cols()));
  }
  ws.input.resize(input_dim(), n);  // no-op when already n columns
  normalize_input(state, action, ws.input);
  forward(ws.input, conditioning, ws.cache, ws.threads);
  output_norm_.denormalize(ws.cache.output(), delta);
  rotate_change(layout_, state, delta, true);
}

void DynamicsModel::forward_prepare(const ConstMatrixRef&, ForwardCache&) const {}

void DynamicsModel::forward(const ConstMatrixRef& x, const ConstMatrixRef& conditioning,
                            ForwardCache& cache, int threads) const {
  const Eigen::Index n = x.cols();
  if (x.rows() != input_dim()) {
    throw std::invalid_argument("forward: input must have " + std::to_string(input_dim()) +
                                " rows, got " + std::to_string(x.rows()));
  }
  check_conditioning(conditioning, n);
  resize_cache(cache, n, conditioning_dim() > 0 ? conditioning.cols() : 0);
  cache.cols = n;
  if (n == 0)
    return;
  forward_prepare(conditioning, cache);
  const int t = detail::effective_threads(threads, n);
  if (t == 1) {
    forward_cols(x, conditioning, cache, 0, n);
    return;
  }
  const int chunks = detail::chunk_count(t, n);
  detail::parallel_chunks(t, chunks, [&](int p, int) {
    Eigen::Index c0 = 0, nc = 0;
    detail::chunk(n, chunks, p, c0, nc);
    forward_cols(x, conditioning, cache, c0, nc);
  });
}

void DynamicsModel::input_gradient(const ConstMatrixRef& d_output, const BackwardScratch& scratch,
                                   MatrixRef d_x) const {
  // Layer 0 takes x in every kind (the plain model's first layer, the conditioned models' state
  // layer); its delta is in scratch.delta[0], or is d_output for a plain model without hidden
  // layers.
  const bool direct = kind_ == ModelKind::kPlain && layers_.size() == 1;
  if (!direct && scratch.delta.empty())
    throw std::invalid_argument("input_gradient: call backward() first");
  const Eigen::Index n = direct ? d_output.cols() : scratch.delta[0].cols();
  if (d_x.rows() != input_dim() || d_x.cols() != n)
    throw std::invalid_argument("input_gradient: d_x must be " + shape(input_dim(), n));
  if (direct)
    d_x.noalias() = layers_[0].weight.transpose() * d_output;
  else
    d_x.noalias() = layers_[0].weight.transpose() * scratch.delta[0];
}

void DynamicsModel::backward(const ConstMatrixRef& x, const ConstMatrixRef& conditioning,
                             const ForwardCache& cache, const ConstMatrixRef& d_output,
                             LayerList& grads, BackwardScratch& scratch, int threads) const {
  const Eigen::Index n = x.cols();
  if (x.rows() != input_dim() || cache.cols != n || d_output.rows() != output_dim() ||
      d_output.cols() != n) {
    throw std::invalid_argument("backward: x, cache and d_output disagree on the batch");
  }
  if (conditioning_dim() > 0 &&
      (conditioning.rows() != conditioning_dim() || conditioning.cols() != n)) {
    throw std::invalid_argument("backward: conditioning must be " + shape(conditioning_dim(), n));
  }
  if (!same_shapes(grads, layers_))
    grads = zeros_like(layers_);
  resize_scratch(scratch, n);
  const int t = detail::effective_threads(threads, n);
  if (t == 1) {
    backward_cols(x, conditioning, cache, d_output, scratch, grads, 0, n, false);
    return;
  }
  if (scratch.thread_grads.size() < static_cast<std::size_t>(t) ||
      !same_shapes(scratch.thread_grads[0], layers_)) {
    scratch.thread_grads.assign(static_cast<std::size_t>(t), zeros_like(layers_));
  }
  const int chunks = detail::chunk_count(t, n);
  std::vector<char> used(static_cast<std::size_t>(t), 0);
  detail::parallel_chunks(t, chunks, [&](int p, int id) {
    Eigen::Index c0 = 0, nc = 0;
    detail::chunk(n, chunks, p, c0, nc);
    const bool accumulate = used[static_cast<std::size_t>(id)] != 0;
    backward_cols(x, conditioning, cache, d_output, scratch, scratch.thread_grads[id], c0, nc,
                  accumulate);
    used[static_cast<std::size_t>(id)] = 1;
  });
  bool first = true;
  for (int p = 0; p < t; ++p) {
    if (!used[static_cast<std::size_t>(p)])
      continue;
    const LayerList& g = scratch.thread_grads[p];
    for (std::size_t i = 0; i < layers_.size(); ++i) {
      if (first) {
        grads[i].weight = g[i].weight;
        grads[i].bias = g[i].bias;
      } else {
        grads[i].weight += g[i].weight;
        grads[i].bias += g[i].bias;
      }
    }
    first = false;
  }
}

std::vector<std::uint8_t> DynamicsModel::to_bytes() const {
  return model_to_bytes(*this);
}

void DynamicsModel::save(const std::filesystem::path& path) const {
  save_model(*this, path);
}

// ---- PlainModel ----------------------------------------------------------------------------

PlainModel::PlainModel(const PlainModelSettings& settings)
    : DynamicsModel(ModelKind::kPlain, settings.layout), settings_(settings) {
  check_layout(settings.layout);
  detail::SplitMix64 rng(settings.seed);
  Eigen::Index in = layout_.input_dim();
  for (int h : settings.hidden) {
    check_positive(h, "hidden width");
    layers_.push_back(detail::xavier_layer(in, h, rng));
    in = h;
  }
  layers_.push_back(detail::xavier_layer(in, layout_.state_dim, rng));
}

std::unique_ptr<DynamicsModel> PlainModel::clone() const {
  return std::make_unique<PlainModel>(*this);
}

std::vector<std::int32_t> PlainModel::architecture() const {
  return std::vector<std::int32_t>(settings_.hidden.begin(), settings_.hidden.end());
}

void PlainModel::resize_cache(ForwardCache& cache, Eigen::Index n, Eigen::Index) const {
  cache.act.resize(layers_.size());
  for (std::size_t l = 0; l < layers_.size(); ++l)
    cache.act[l].resize(layers_[l].outputs(), n);
}

void PlainModel::forward_cols(const ConstMatrixRef& x, const ConstMatrixRef&, ForwardCache& cache,
                              Eigen::Index c0, Eigen::Index n) const {
  const std::size_t last = layers_.size() - 1;
  for (std::size_t l = 0; l <= last; ++l) {
    if (l == 0) {
      detail::affine(layers_[0], x.middleCols(c0, n), cache.act[0].middleCols(c0, n), last != 0);
    } else {
      detail::affine(layers_[l], cache.act[l - 1].middleCols(c0, n), cache.act[l].middleCols(c0, n),
                     l != last);
    }
  }
}

void PlainModel::resize_scratch(BackwardScratch& scratch, Eigen::Index n) const {
  scratch.delta.resize(layers_.size());
  for (std::size_t l = 0; l + 1 < layers_.size(); ++l) {
    scratch.delta[l].resize(layers_[l].outputs(), n);
  }
}

void PlainModel::backward_cols(const ConstMatrixRef& x, const ConstMatrixRef&,
                               const ForwardCache& cache, const ConstMatrixRef& d_output,
                               BackwardScratch& scratch, LayerList& grads, Eigen::Index c0,
                               Eigen::Index n, bool accumulate) const {
  const std::size_t last = layers_.size() - 1;
  for (std::size_t l = last + 1; l-- > 0;) {
    const ConstMatrixRef d = l == last ? ConstMatrixRef(d_output.middleCols(c0, n))
                                       : ConstMatrixRef(scratch.delta[l].middleCols(c0, n));
    const ConstMatrixRef in = l == 0 ? ConstMatrixRef(x.middleCols(c0, n))
                                     : ConstMatrixRef(cache.act[l - 1].middleCols(c0, n));
    detail::dense_grad(d, in, grads[l], accumulate);
    if (l > 0) {
      auto prev = scratch.delta[l - 1].middleCols(c0, n);
      prev.noalias() = layers_[l].weight.transpose() * d;
      detail::relu_mask(prev, cache.act[l - 1].middleCols(c0, n));
    }
  }
}

PlainModel PlainModel::from_bytes(const std::uint8_t* data, std::size_t size) {
  auto m = model_from_bytes(data, size);
  if (m->kind() != ModelKind::kPlain) {
    throw ModelFormatError(ModelFormatError::Reason::kWrongKind,
                           std::string("model data holds a ") + to_string(m->kind()) +
                               " model, expected a plain model");
  }
  return std::move(static_cast<PlainModel&>(*m));
}

PlainModel PlainModel::load(const std::filesystem::path& path) {
  const auto bytes = read_model_file(path);
  try {
    return from_bytes(bytes.data(), bytes.size());
  } catch (const ModelFormatError& e) {
    throw ModelFormatError(e.reason(), path.string() + ": " + e.detail());
  }
}

// ---- ConditionedModel ----------------------------------------------------------------------

ConditionedModel::ConditionedModel(ModelKind kind, const ConditionedModelSettings& s)
    : DynamicsModel(kind, s.layout), settings_(s) {
  check_layout(s.layout);
  check_positive(s.conditioning_dim, "conditioning_dim");
  check_positive(s.state_hidden, "state_hidden");
  check_positive(s.conditioning_out, "conditioning_out");
  check_positive(s.fused_hidden, "fused_hidden");
  detail::SplitMix64 rng(s.seed);
  layers_.push_back(detail::xavier_layer(layout_.input_dim(), s.state_hidden, rng));
  Eigen::Index in = s.conditioning_dim;
  for (int h : s.conditioning_hidden) {
    check_positive(h, "conditioning hidden width");
    layers_.push_back(detail::xavier_layer(in, h, rng));
    in = h;
  }
  layers_.push_back(detail::xavier_layer(in, s.conditioning_out, rng));
  layers_.push_back(detail::xavier_layer(
      static_cast<Eigen::Index>(s.state_hidden) * s.conditioning_out, s.fused_hidden, rng));
  layers_.push_back(detail::xavier_layer(s.fused_hidden, layout_.state_dim, rng));
}

std::vector<std::int32_t> ConditionedModel::architecture() const {
  std::vector<std::int32_t> a{settings_.state_hidden, settings_.conditioning_out,
                              settings_.fused_hidden};
  a.insert(a.end(), settings_.conditioning_hidden.begin(), settings_.conditioning_hidden.end());
  return a;
}

Vector ConditionedModel::conditioning_code(const ConstMatrixRef& conditioning) const {
  if (conditioning.rows() != conditioning_dim() || conditioning.cols() != 1) {
    throw std::invalid_argument("conditioning_code: expected " + shape(conditioning_dim(), 1) +
                                ", got " + shape(conditioning.rows(), conditioning.cols()));
  }
  ForwardCache cache;
  resize_cache(cache, 0, 1);
  conditioning_cols(conditioning, cache, 0, 1);
  return cache.act[conditioning_out_layer()].col(0);
}

void ConditionedModel::resize_cache(ForwardCache& cache, Eigen::Index n,
                                    Eigen::Index cond_cols) const {
  const std::size_t k = settings_.conditioning_hidden.size();
  cache.act.resize(k + 5);
  cache.act[0].resize(settings_.state_hidden, n);
  for (std::size_t l = 1; l <= k + 1; ++l)
    cache.act[l].resize(layers_[l].outputs(), cond_cols);
  cache.act[k + 2].resize(
      static_cast<Eigen::Index>(settings_.state_hidden) * settings_.conditioning_out, n);
  cache.act[k + 3].resize(settings_.fused_hidden, n);
  cache.act[k + 4].resize(layout_.state_dim, n);
}

void ConditionedModel::conditioning_cols(const ConstMatrixRef& conditioning, ForwardCache& cache,
                                         Eigen::Index c0, Eigen::Index n) const {
  const std::size_t vout = conditioning_out_layer();
  for (std::size_t l = 1; l <= vout; ++l) {
    if (l == 1) {
      detail::affine(layers_[1], conditioning.middleCols(c0, n), cache.act[1].middleCols(c0, n),
                     true);
    } else {
      detail::affine(layers_[l], cache.act[l - 1].middleCols(c0, n), cache.act[l].middleCols(c0, n),
                     true);
    }
  }
}

void ConditionedModel::forward_prepare(const ConstMatrixRef& conditioning,
                                       ForwardCache& cache) const {
  if (conditioning.cols() == 1)
    conditioning_cols(conditioning, cache, 0, 1);
}

void ConditionedModel::forward_cols(const ConstMatrixRef& x, const ConstMatrixRef& conditioning,
                                    ForwardCache& cache, Eigen::Index c0, Eigen::Index n) const {
  const std::size_t k = settings_.conditioning_hidden.size();
  const Eigen::Index U = settings_.state_hidden;
  const Eigen::Index V = settings_.conditioning_out;
  const bool broadcast = conditioning.cols() == 1;
  auto u = cache.act[0].middleCols(c0, n);
  detail::affine(layers_[0], x.middleCols(c0, n), u, true);
  if (!broadcast)
    conditioning_cols(conditioning, cache, c0, n);
  const Matrix& v = cache.act[k + 1];
  Matrix& P = cache.act[k + 2];
  for (Eigen::Index j = 0; j < V; ++j) {
    if (broadcast) {
      P.block(j * U, c0, U, n) = u * v(j, 0);
    } else {
      P.block(j * U, c0, U, n).array() = u.array().rowwise() * v.row(j).segment(c0, n).array();
    }
  }
  detail::affine(layers_[k + 2], P.middleCols(c0, n), cache.act[k + 3].middleCols(c0, n), true);
  detail::affine(layers_[k + 3], cache.act[k + 3].middleCols(c0, n),
                 cache.act[k + 4].middleCols(c0, n), false);
}

void ConditionedModel::resize_scratch(BackwardScratch& scratch, Eigen::Index n) const {
  const std::size_t k = settings_.conditioning_hidden.size();
  scratch.delta.resize(k + 4);
  for (std::size_t l = 0; l <= k + 1; ++l)
    scratch.delta[l].resize(layers_[l].outputs(), n);
  scratch.delta[k + 2].resize(
      static_cast<Eigen::Index>(settings_.state_hidden) * settings_.conditioning_out, n);
  scratch.delta[k + 3].resize(settings_.fused_hidden, n);
}

void ConditionedModel::backward_cols(const ConstMatrixRef& x, const ConstMatrixRef& conditioning,
                                     const ForwardCache& cache, const ConstMatrixRef& d_output,
                                     BackwardScratch& scratch, LayerList& grads, Eigen::Index c0,
                                     Eigen::Index n, bool accumulate) const {
  const std::size_t k = settings_.conditioning_hidden.size();
  const Eigen::Index U = settings_.state_hidden;
  const Eigen::Index V = settings_.conditioning_out;
  const std::size_t fused = k + 2, out = k + 3, vout = k + 1;
  const auto d_out = d_output.middleCols(c0, n);
  const auto f = cache.act[k + 3].middleCols(c0, n);
  const auto P = cache.act[k + 2].middleCols(c0, n);
  const auto u = cache.act[0].middleCols(c0, n);
  const auto v = cache.act[vout].middleCols(c0, n);

  // output layer
  detail::dense_grad(d_out, f, grads[out], accumulate);
  auto d_f = scratch.delta[k + 3].middleCols(c0, n);
  d_f.noalias() = layers_[out].weight.transpose() * d_out;
  detail::relu_mask(d_f, f);
  // fused layer
  detail::dense_grad(d_f, P, grads[fused], accumulate);
  auto d_P = scratch.delta[k + 2].middleCols(c0, n);
  d_P.noalias() = layers_[fused].weight.transpose() * d_f;
  // outer product z[j*U + i] = u_i v_j
  auto d_u = scratch.delta[0].middleCols(c0, n);
  auto d_v = scratch.delta[vout].middleCols(c0, n);
  d_u.setZero();
  for (Eigen::Index j = 0; j < V; ++j) {
    const auto blk = d_P.middleRows(j * U, U);
    d_u.array() += blk.array().rowwise() * v.row(j).array();
    d_v.row(j) = (blk.array() * u.array()).colwise().sum().matrix();
  }
  // state branch
  detail::relu_mask(d_u, u);
  detail::dense_grad(d_u, x.middleCols(c0, n), grads[0], accumulate);
  // conditioning branch
  detail::relu_mask(d_v, v);
  for (std::size_t l = vout; l >= 1; --l) {
    const auto d = scratch.delta[l].middleCols(c0, n);
    if (l == 1) {
      detail::dense_grad(d, conditioning.middleCols(c0, n), grads[1], accumulate);
    } else {
      const auto in = cache.act[l - 1].middleCols(c0, n);
      detail::dense_grad(d, in, grads[l], accumulate);
      auto prev = scratch.delta[l - 1].middleCols(c0, n);
      prev.noalias() = layers_[l].weight.transpose() * d;
      detail::relu_mask(prev, in);
    }
  }
}

// ---- the two conditioned kinds -------------------------------------------------------------

ImageConditionedModel::ImageConditionedModel(const ImageModelSettings& settings)
    : ConditionedModel(ModelKind::kImageConditioned, settings) {}

std::unique_ptr<DynamicsModel> ImageConditionedModel::clone() const {
  return std::make_unique<ImageConditionedModel>(*this);
}

OneHotConditionedModel::OneHotConditionedModel(const OneHotModelSettings& settings)
    : ConditionedModel(ModelKind::kOneHotConditioned, settings) {}

std::unique_ptr<DynamicsModel> OneHotConditionedModel::clone() const {
  return std::make_unique<OneHotConditionedModel>(*this);
}

namespace {
template <class T>
T typed_from_bytes(const std::uint8_t* data, std::size_t size, ModelKind want) {
  auto m = model_from_bytes(data, size);
  if (m->kind() != want) {
    throw ModelFormatError(ModelFormatError::Reason::kWrongKind,
                           std::string("model data holds a ") + to_string(m->kind()) +
                               " model, expected a " + to_string(want) + " model");
  }
  return std::move(static_cast<T&>(*m));
}
template <class T>
T typed_load(const std::filesystem::path& path, ModelKind want) {
  const auto bytes = read_model_file(path);
  try {
    return typed_from_bytes<T>(bytes.data(), bytes.size(), want);
  } catch (const ModelFormatError& e) {
    throw ModelFormatError(e.reason(), path.string() + ": " + e.detail());
  }
}
}  // namespace

ImageConditionedModel ImageConditionedModel::from_bytes(const std::uint8_t* data,
                                                        std::size_t size) {
  return typed_from_bytes<ImageConditionedModel>(data, size, ModelKind::kImageConditioned);
}
ImageConditionedModel ImageConditionedModel::load(const std::filesystem::path& path) {
  return typed_load<ImageConditionedModel>(path, ModelKind::kImageConditioned);
}
OneHotConditionedModel OneHotConditionedModel::from_bytes(const std::uint8_t* data,
                                                          std::size_t size) {
  return typed_from_bytes<OneHotConditionedModel>(data, size, ModelKind::kOneHotConditioned);
}
OneHotConditionedModel OneHotConditionedModel::load(const std::filesystem::path& path) {
  return typed_load<OneHotConditionedModel>(path, ModelKind::kOneHotConditioned);
}

}  // namespace roachlab::learning
