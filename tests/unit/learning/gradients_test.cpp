// Analytic gradients (hand-written float backprop) against central finite differences, for
// every parameter tensor of all three model kinds.
//
// The finite differences are taken on an independent double-precision re-implementation of each
// forward pass (below), evaluated at the model's float parameters cast to double. Away from ReLU
// kinks the loss is exactly quadratic in any single parameter (the network is piecewise linear in
// each parameter, u v^T is linear in each factor, the loss is a square), so the central
// difference has no truncation error; in double with h = 1e-5 its rounding error is ~1e-16 / h
// ~ 1e-11, and kink crossings need a pre-activation within ~1e-5 of 0 (rare, and one entry would
// not break a per-tensor norm bound). What remains is the float rounding of the analytic
// gradient: sums of up to ~1000 float products, relative error ~1e-6. So we require, per
// tensor, ||analytic - numeric|| <= 1e-4 ||numeric|| + 1e-7 (absolute floor for tiny tensors);
// a wrong backprop (missing term, transposed index, missing ReLU mask) is off by O(1).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "synthetic_dynamics.hpp"
#include "test_helpers.hpp"

namespace roachlab::learning {
namespace {

using MatD = Eigen::MatrixXd;
using VecD = Eigen::VectorXd;
struct LayerD {
  MatD w;
  VecD b;
};

std::vector<LayerD> to_double(const LayerList& layers) {
  std::vector<LayerD> out;
  for (const auto& l : layers)
    out.push_back({l.weight.cast<double>(), l.bias.cast<double>()});
  return out;
}

MatD dense(const LayerD& l, const MatD& in, bool relu) {
  MatD z = (l.w * in).colwise() + l.b;
  return relu ? MatD(z.cwiseMax(0.0)) : z;
}

// Reference forward in double, written independently of the library's forward.
MatD reference_forward(const DynamicsModel& model, const std::vector<LayerD>& L, const MatD& x,
                       const MatD& c) {
  if (model.kind() == ModelKind::kPlain) {
    MatD h = x;
    for (std::size_t i = 0; i < L.size(); ++i)
      h = dense(L[i], h, i + 1 < L.size());
    return h;
  }
  const auto& cm = static_cast<const ConditionedModel&>(model);
  const std::size_t k = cm.settings().conditioning_hidden.size();
  const MatD u = dense(L[0], x, true);
  MatD v = c;
  for (std::size_t i = 1; i <= k + 1; ++i)
    v = dense(L[i], v, true);
  MatD outer(u.rows() * v.rows(), x.cols());
  for (Eigen::Index n = 0; n < x.cols(); ++n) {
    for (Eigen::Index j = 0; j < v.rows(); ++j) {
      for (Eigen::Index i = 0; i < u.rows(); ++i)
        outer(j * u.rows() + i, n) = u(i, n) * v(j, n);
    }
  }
  const MatD f = dense(L[k + 2], outer, true);
  return dense(L[k + 3], f, false);
}

double reference_loss(const DynamicsModel& model, const std::vector<LayerD>& L, const MatD& x,
                      const MatD& c, const MatD& y) {
  return (reference_forward(model, L, x, c) - y).squaredNorm() / static_cast<double>(y.size());
}

// Central differences of `loss` (a double-precision reference of the layers L) against the
// analytic `grads`, over about max_entries evenly spaced entries of every tensor; per tensor
// ||analytic - numeric|| <= rel * ||numeric|| + 1e-7 and the gradient not all zero.
void compare_with_finite_differences(std::vector<LayerD>& L, const LayerList& grads,
                                     const std::function<double()>& loss, Eigen::Index max_entries,
                                     double rel, const std::string& what) {
  const double h = 1e-5;
  for (std::size_t li = 0; li < L.size(); ++li) {
    for (int which = 0; which < 2; ++which) {
      double* p = which == 0 ? L[li].w.data() : L[li].b.data();
      const float* g = which == 0 ? grads[li].weight.data() : grads[li].bias.data();
      const Eigen::Index size = which == 0 ? L[li].w.size() : L[li].b.size();
      const Eigen::Index stride = std::max<Eigen::Index>(1, size / max_entries);
      double err2 = 0.0, num2 = 0.0, ana2 = 0.0;
      for (Eigen::Index i = 0; i < size; i += stride) {
        const double keep = p[i];
        p[i] = keep + h;
        const double lp = loss();
        p[i] = keep - h;
        const double lm = loss();
        p[i] = keep;
        const double num = (lp - lm) / (2.0 * h);
        err2 += (num - g[i]) * (num - g[i]);
        num2 += num * num;
        ana2 += static_cast<double>(g[i]) * g[i];
      }
      const std::string name =
          what + " layer " + std::to_string(li) + (which == 0 ? " weight" : " bias");
      EXPECT_GT(std::sqrt(ana2), 1e-6) << name << ": gradient is zero, the check is vacuous";
      EXPECT_LE(std::sqrt(err2), rel * std::sqrt(num2) + 1e-7)
          << name << ": |analytic - numeric| = " << std::sqrt(err2)
          << ", |numeric| = " << std::sqrt(num2);
    }
  }
}

// Checks about max_entries_per_tensor evenly spaced entries of every tensor.
void check_gradients(const DynamicsModel& model, const Matrix& x, const Matrix& c, const Matrix& y,
                     Eigen::Index max_entries_per_tensor) {
  LayerList grads;
  ForwardCache cache;
  BackwardScratch scratch;
  Matrix d;
  const double loss = loss_and_gradient(model, x, c, y, grads, cache, scratch, d, 1);
  std::vector<LayerD> L = to_double(model.layers());
  const MatD xd = x.cast<double>(), cd = c.cast<double>(), yd = y.cast<double>();
  // the reference forward agrees with the library's forward
  EXPECT_NEAR(reference_loss(model, L, xd, cd, yd), loss, 1e-5 * loss);
  compare_with_finite_differences(
      L, grads, [&] { return reference_loss(model, L, xd, cd, yd); }, max_entries_per_tensor, 1e-4,
      to_string(model.kind()));
}

TEST(LearningGradients, PlainSmallAllEntries) {
  PlainModelSettings s;
  s.hidden = {7, 5};
  PlainModel m(s);
  test::randomize(m, 11);
  const Matrix x = test::random_matrix(m.input_dim(), 6, 1);
  const Matrix y = test::random_matrix(m.output_dim(), 6, 2);
  check_gradients(m, x, Matrix(), y, 1 << 20);
}

TEST(LearningGradients, ImageConditionedSmallAllEntries) {
  ImageConditionedModel m(test::small_image());
  test::randomize(m, 12);
  const Matrix x = test::random_matrix(m.input_dim(), 6, 3);
  const Matrix c = test::random_matrix(6, 6, 4);
  const Matrix y = test::random_matrix(m.output_dim(), 6, 5);
  check_gradients(m, x, c, y, 1 << 20);
}

TEST(LearningGradients, OneHotConditionedSmallAllEntries) {
  OneHotConditionedModel m(test::small_one_hot());
  test::randomize(m, 13);
  const Matrix x = test::random_matrix(m.input_dim(), 8, 6);
  Matrix c = Matrix::Zero(4, 8);
  for (int k = 0; k < 8; ++k)
    c(k % 4, k) = 1.0f;
  const Matrix y = test::random_matrix(m.output_dim(), 8, 7);
  check_gradients(m, x, c, y, 1 << 20);
}

// Full default sizes (500-wide, 1200-wide fused input): a sample of entries of every tensor,
// with the default Xavier initialisation.
TEST(LearningGradients, DefaultSizeModelsSampled) {
  {
    PlainModel m;
    const Matrix x = test::random_matrix(m.input_dim(), 4, 8);
    const Matrix y = test::random_matrix(m.output_dim(), 4, 9);
    check_gradients(m, x, Matrix(), y, 40);
  }
  {
    ImageConditionedModel m;
    // biases > 0 so the small conditioning MLP is not dead for 4 random samples
    for (auto& l : m.layers())
      l.bias.setConstant(0.05f);
    const Matrix x = test::random_matrix(m.input_dim(), 4, 10);
    const Matrix c = test::random_matrix(6, 4, 11);
    const Matrix y = test::random_matrix(m.output_dim(), 4, 12);
    check_gradients(m, x, c, y, 40);
  }
  {
    OneHotConditionedModel m;
    for (auto& l : m.layers())
      l.bias.setConstant(0.05f);
    const Matrix x = test::random_matrix(m.input_dim(), 4, 13);
    Matrix c = Matrix::Zero(4, 4);
    for (int k = 0; k < 4; ++k)
      c(k, k) = 1.0f;
    const Matrix y = test::random_matrix(m.output_dim(), 4, 14);
    check_gradients(m, x, c, y, 40);
  }
}

// Splitting the batch over threads sums the per-chunk gradients: same result up to rounding.
TEST(LearningGradients, TwoThreadsMatchOneThread) {
  ImageConditionedModel m;
  const Matrix x = test::random_matrix(m.input_dim(), 300, 15);
  const Matrix c = test::random_matrix(6, 300, 16);
  const Matrix y = test::random_matrix(m.output_dim(), 300, 17);
  LayerList g1, g2;
  ForwardCache cache;
  BackwardScratch scratch;
  Matrix d;
  const double l1 = loss_and_gradient(m, x, c, y, g1, cache, scratch, d, 1);
  const double l2 = loss_and_gradient(m, x, c, y, g2, cache, scratch, d, 2);
  EXPECT_NEAR(l1, l2, 1e-6 * l1);
  for (std::size_t i = 0; i < g1.size(); ++i) {
    const double scale = g1[i].weight.norm() + 1e-12;
    EXPECT_LT((g1[i].weight - g2[i].weight).norm() / scale, 1e-5) << "layer " << i;
    EXPECT_LT((g1[i].bias - g2[i].bias).norm() / (g1[i].bias.norm() + 1e-12), 1e-5)
        << "layer " << i;
  }
}

// ---- multi-step loss (backpropagation through the open-loop rollout) --------------------------

// Reference k-step loss in double, from the definition in training.hpp: every chain of k
// consecutive transitions rolled out from its true first state with the recorded actions.
double reference_multistep_loss(const DynamicsModel& model, const std::vector<LayerD>& L,
                                const TrainingData& d, int k) {
  const StateLayout& l = model.layout();
  const VecD mi = model.input_normalizer().mean().cast<double>();
  const VecD si = model.input_normalizer().stddev().cast<double>();
  const VecD mo = model.output_normalizer().mean().cast<double>();
  const VecD so = model.output_normalizer().stddev().cast<double>();
  double sum = 0.0;
  long chains = 0;
  for (Eigen::Index i = 0; i + k <= d.size(); ++i) {
    bool ok = true;
    for (int j = 1; j < k; ++j)
      ok = ok &&
           d.rollout_ids[static_cast<std::size_t>(i + j)] ==
               d.rollout_ids[static_cast<std::size_t>(i)] &&
           d.steps[static_cast<std::size_t>(i + j)] == d.steps[static_cast<std::size_t>(i)] + j;
    if (!ok)
      continue;
    ++chains;
    VecD s = d.states.col(i).cast<double>();
    const bool heading = l.frame == Frame::kHeading;
    for (int j = 0; j < k; ++j) {
      VecD raw(l.input_dim());
      raw.head(l.network_state_dim()) = s.segment(l.skipped_leading, l.network_state_dim());
      raw.tail(l.action_dim) = d.actions.col(i + j).cast<double>();
      const double r = std::hypot(s(10), s(11));  // the heading frame of s^(j), unit length
      const double cy = s(10) / r, sy = s(11) / r;
      if (heading) {  // velocity into the heading frame, no heading input
        raw(3 - l.skipped_leading) = cy * s(3) + sy * s(4);
        raw(4 - l.skipped_leading) = -sy * s(3) + cy * s(4);
        raw(10 - l.skipped_leading) = 1.0;
        raw(11 - l.skipped_leading) = 0.0;
      }
      const MatD x = ((raw - mi).array() / si.array()).matrix();
      const MatD c =
          model.conditioning_dim() > 0 ? MatD(d.conditioning.col(i + j).cast<double>()) : MatD();
      const VecD o = reference_forward(model, L, x, c).col(0);
      VecD change = (o.array() * so.array()).matrix() + mo;
      if (heading) {  // (x, y), (vx, vy), (cos, sin yaw) changes back to the world
        for (const auto& p : {std::pair<int, int>{0, 1}, {3, 4}, {10, 11}}) {
          const double a = change(p.first), b = change(p.second);
          change(p.first) = cy * a - sy * b;
          change(p.second) = sy * a + cy * b;
        }
      }
      s += change;
      const VecD truth = (d.states.col(i + j) + d.deltas.col(i + j)).cast<double>();
      sum += ((s - truth).array() / so.array()).square().sum();
    }
  }
  return sum / (static_cast<double>(l.state_dim) * static_cast<double>(chains) * k);
}

void check_multistep_gradients(DynamicsModel& model, const TrainingData& d, int k) {
  // normalisers of the data's raw inputs and changes (any fixed statistics do for the check)
  Matrix x(model.input_dim(), d.size());
  x.topRows(model.layout().network_state_dim()) =
      d.states.bottomRows(model.layout().network_state_dim());
  x.bottomRows(model.layout().action_dim) = d.actions;
  Normalizer in = Normalizer::fit(x);
  if (model.layout().frame == Frame::kHeading) {  // (1, 0) rows are constant there: std 1
    Vector sd = in.stddev();
    sd(10 - model.layout().skipped_leading) = sd(11 - model.layout().skipped_leading) = 1.0f;
    in = Normalizer(in.mean(), sd);
  }
  model.set_normalizers(in, Normalizer::fit(d.deltas));
  LayerList grads;
  const double loss = multistep_loss_and_gradient(model, d, k, grads, 1);
  EXPECT_NEAR(multistep_loss(model, d, k, 1), loss, 1e-6 * loss);
  std::vector<LayerD> L = to_double(model.layers());
  EXPECT_NEAR(reference_multistep_loss(model, L, d, k), loss, 1e-4 * loss);
  // float forward / backward through k steps against a double reference: 1e-3 relative (a
  // missing term, e.g. the path through the predicted state, is off by O(1))
  compare_with_finite_differences(
      L, grads, [&] { return reference_multistep_loss(model, L, d, k); }, 1 << 20, 1e-3,
      std::string(to_string(model.kind())) + " k " + std::to_string(k));
}

TEST(LearningGradients, MultiStepLossPlainMatchesFiniteDifferences) {
  test::SyntheticSettings o;
  o.rollouts = 3;
  o.steps = 6;
  const TrainingData d = test::make_synthetic_data(o);
  for (int k : {1, 3}) {
    PlainModelSettings s;
    s.hidden = {7, 5};
    PlainModel m(s);
    test::randomize(m, 21);
    check_multistep_gradients(m, d, k);
  }
}

TEST(LearningGradients, MultiStepLossOneHotMatchesFiniteDifferences) {
  test::SyntheticSettings o;
  o.rollouts = 4;
  o.steps = 5;
  o.terrains = 4;
  const TrainingData d = test::make_synthetic_data(o);
  OneHotConditionedModel m(test::small_one_hot());
  test::randomize(m, 22);
  for (auto& l : m.layers())
    l.bias.array() += 0.05f;
  check_multistep_gradients(m, d, 4);
}

TEST(LearningGradients, MultiStepLossHeadingFrameMatchesFiniteDifferences) {
  // The heading frame rotates the inputs and the predicted changes with the predicted heading:
  // the gradient flows through both rotations.
  test::SyntheticSettings o;
  o.rollouts = 3;
  o.steps = 6;
  const TrainingData d = test::make_synthetic_data(o);
  for (int k : {1, 4}) {
    PlainModelSettings s;
    s.hidden = {7, 5};
    s.layout.frame = Frame::kHeading;
    PlainModel m(s);
    test::randomize(m, 24);
    check_multistep_gradients(m, d, k);
  }
  ImageModelSettings is = test::small_image();
  is.layout.frame = Frame::kHeading;
  is.conditioning_dim = 4;
  ImageConditionedModel im(is);
  test::randomize(im, 25);
  for (auto& l : im.layers())
    l.bias.array() += 0.05f;
  test::SyntheticSettings o4 = o;
  o4.terrains = 4;
  check_multistep_gradients(im, test::make_synthetic_data(o4), 3);
}

// k = 1 is the one-step loss: the same value and gradient as loss_and_gradient on every sample.
TEST(LearningGradients, MultiStepWithOneStepIsTheOneStepLoss) {
  test::SyntheticSettings o;
  o.rollouts = 5;
  o.steps = 8;
  const TrainingData d = test::make_synthetic_data(o);
  PlainModelSettings s;
  s.hidden = {16};
  PlainModel m(s);
  test::randomize(m, 23);
  Matrix x(m.input_dim(), d.size());
  x.topRows(m.layout().network_state_dim()) = d.states.bottomRows(m.layout().network_state_dim());
  x.bottomRows(2) = d.actions;
  m.set_normalizers(Normalizer::fit(x), Normalizer::fit(d.deltas));
  LayerList g1, g2;
  const double l1 = multistep_loss_and_gradient(m, d, 1, g1, 1);
  Matrix xn(m.input_dim(), d.size()), yn(m.output_dim(), d.size()), dd;
  m.normalize_input(d.states, d.actions, xn);
  m.output_normalizer().normalize(d.deltas, yn);
  ForwardCache cache;
  BackwardScratch scratch;
  const double l2 = loss_and_gradient(m, xn, Matrix(), yn, g2, cache, scratch, dd, 1);
  EXPECT_NEAR(l1, l2, 1e-5 * l2);
  for (std::size_t i = 0; i < g1.size(); ++i)
    EXPECT_LT((g1[i].weight - g2[i].weight).norm(), 1e-4 * g2[i].weight.norm()) << i;
  EXPECT_NEAR(normalized_mse(m, d, 1), multistep_loss(m, d, 1, 1), 1e-5 * l2);
}

}  // namespace
}  // namespace roachlab::learning
