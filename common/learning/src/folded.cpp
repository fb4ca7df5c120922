#include "roachlab/learning/folded.hpp"

#include <stdexcept>
#include <string>

#include "detail.hpp"
#include "roachlab/learning/frame.hpp"

namespace roachlab::learning {

FoldedConditionedModel fold(const ConditionedModel& model, const ConstMatrixRef& conditioning) {
  FoldedConditionedModel f;
  f.layout_ = model.layout();
  f.input_norm_ = model.input_normalizer();
  f.output_norm_ = model.output_normalizer();
  f.v_ = model.conditioning_code(conditioning);
  const auto& layers = model.layers();
  const DenseLayer& fused = layers[model.fused_layer()];
  const Eigen::Index U = model.settings().state_hidden;
  const Eigen::Index V = model.settings().conditioning_out;
  DenseLayer folded;
  folded.weight = Matrix::Zero(fused.weight.rows(), U);
  // Accumulate in double: the sum over j is the only place folding changes rounding.
  Eigen::MatrixXd acc = Eigen::MatrixXd::Zero(fused.weight.rows(), U);
  for (Eigen::Index j = 0; j < V; ++j) {
    acc += static_cast<double>(f.v_[j]) * fused.weight.middleCols(j * U, U).cast<double>();
  }
  folded.weight = acc.cast<float>();
  folded.bias = fused.bias;
  f.layers_ = {layers[model.state_layer()], std::move(folded), layers[model.output_layer()]};
  return f;
}

void FoldedConditionedModel::reserve(PredictWorkspace& ws, Eigen::Index max_cols) const {
  ws.input.resize(layout_.input_dim(), max_cols);
  ws.cache.act.resize(3);
  for (std::size_t l = 0; l < 3; ++l)
    ws.cache.act[l].resize(layers_[l].outputs(), max_cols);
  ws.cache.cols = max_cols;
}

Matrix FoldedConditionedModel::predict(const ConstMatrixRef& state,
                                       const ConstMatrixRef& action) const {
  PredictWorkspace ws;
  Matrix delta(layout_.state_dim, state.cols());
  predict(state, action, delta, ws);
  return delta;
}

void FoldedConditionedModel::predict(const ConstMatrixRef& state, const ConstMatrixRef& action,
                                     MatrixRef delta, PredictWorkspace& ws) const {
  if (layers_.size() != 3) {
    throw std::logic_error("FoldedConditionedModel: empty (build it with fold())");
  }
  const Eigen::Index n = state.cols();
  if (state.rows() != layout_.state_dim || action.rows() != layout_.action_dim ||
      action.cols() != n || delta.rows() != layout_.state_dim || delta.cols() != n) {
    throw std::invalid_argument("FoldedConditionedModel::predict: inconsistent shapes");
  }
  bool ready = ws.cache.act.size() == 3 && ws.cache.cols == n && ws.input.cols() == n &&
               ws.input.rows() == layout_.input_dim();
  for (std::size_t l = 0; ready && l < 3; ++l) {
    ready = ws.cache.act[l].rows() == layers_[l].outputs() && ws.cache.act[l].cols() == n;
  }
  if (!ready)
    reserve(ws, n);
  const int ns = layout_.network_state_dim();
  const int na = layout_.action_dim;
  const auto& mu = input_norm_.mean();
  const auto& inv = input_norm_.inverse_stddev();
  if (layout_.frame == Frame::kWorld) {
    ws.input.topRows(ns).array() =
        (state.bottomRows(ns).array().colwise() - mu.head(ns).array()).colwise() *
        inv.head(ns).array();
  } else {
    network_state_rows(layout_, state, ws.input.topRows(ns));
    ws.input.topRows(ns).array() =
        (ws.input.topRows(ns).array().colwise() - mu.head(ns).array()).colwise() *
        inv.head(ns).array();
  }
  ws.input.bottomRows(na).array() =
      (action.array().colwise() - mu.tail(na).array()).colwise() * inv.tail(na).array();
  auto run = [&](Eigen::Index c0, Eigen::Index nc) {
    detail::affine(layers_[0], ws.input.middleCols(c0, nc), ws.cache.act[0].middleCols(c0, nc),
                   true);
    detail::affine(layers_[1], ws.cache.act[0].middleCols(c0, nc),
                   ws.cache.act[1].middleCols(c0, nc), true);
    detail::affine(layers_[2], ws.cache.act[1].middleCols(c0, nc),
                   ws.cache.act[2].middleCols(c0, nc), false);
  };
  const int t = detail::effective_threads(ws.threads, n);
  if (t == 1) {
    run(0, n);
  } else {
    const int chunks = detail::chunk_count(t, n);
    detail::parallel_chunks(t, chunks, [&](int p, int) {
      Eigen::Index c0 = 0, nc = 0;
      detail::chunk(n, chunks, p, c0, nc);
      run(c0, nc);
    });
  }
  output_norm_.denormalize(ws.cache.act[2], delta);
  rotate_change(layout_, state, delta, true);
}

}  // namespace roachlab::learning
