// Model shapes, initialisation, normalisation, raw predict, hot path and feature folding.
#include <gtest/gtest.h>

#include <cmath>

#include "roachlab/learning/frame.hpp"
#include "test_helpers.hpp"

namespace roachlab::learning {
namespace {

TEST(LearningModels, DefaultArchitectures) {
  PlainModel p;
  EXPECT_EQ(p.input_dim(), 23);
  EXPECT_EQ(p.output_dim(), 24);
  ASSERT_EQ(p.layers().size(), 3u);
  EXPECT_EQ(p.layers()[0].weight.rows(), 500);
  EXPECT_EQ(p.layers()[0].weight.cols(), 23);
  EXPECT_EQ(p.layers()[1].weight.rows(), 500);
  EXPECT_EQ(p.layers()[2].weight.rows(), 24);
  EXPECT_EQ(p.parameter_count(), 23u * 500 + 500 + 500 * 500 + 500 + 500 * 24 + 24);

  ImageConditionedModel im;
  EXPECT_EQ(im.conditioning_dim(), 6);
  ASSERT_EQ(im.layers().size(), 6u);
  EXPECT_EQ(im.layers()[0].weight.rows(), 200);  // u
  EXPECT_EQ(im.layers()[1].weight.cols(), 6);    // e -> 32
  EXPECT_EQ(im.layers()[1].weight.rows(), 32);
  EXPECT_EQ(im.layers()[2].weight.rows(), 32);
  EXPECT_EQ(im.layers()[3].weight.rows(), 6);  // v
  EXPECT_EQ(im.layers()[im.fused_layer()].weight.cols(), 1200);
  EXPECT_EQ(im.layers()[im.fused_layer()].weight.rows(), 200);
  EXPECT_EQ(im.layers()[im.output_layer()].weight.rows(), 24);

  OneHotConditionedModel oh;
  EXPECT_EQ(oh.conditioning_dim(), 4);
  EXPECT_EQ(oh.layers()[1].weight.cols(), 4);
  EXPECT_EQ(oh.layers()[oh.fused_layer()].weight.cols(), 1200);
}

TEST(LearningModels, XavierInitSeededAndBounded) {
  PlainModelSettings s;
  s.seed = 5;
  PlainModel a(s), b(s);
  s.seed = 6;
  PlainModel c(s);
  for (std::size_t i = 0; i < a.layers().size(); ++i) {
    EXPECT_EQ(a.layers()[i].weight, b.layers()[i].weight);
    EXPECT_NE(a.layers()[i].weight, c.layers()[i].weight);
    const auto& w = a.layers()[i].weight;
    const double bound = std::sqrt(6.0 / static_cast<double>(w.rows() + w.cols()));
    EXPECT_LE(w.cwiseAbs().maxCoeff(), bound);
    EXPECT_GT(w.cwiseAbs().maxCoeff(), 0.9 * bound);
    // uniform(-a, a) has variance a^2 / 3
    const double var = w.cast<double>().squaredNorm() / static_cast<double>(w.size());
    EXPECT_NEAR(var, bound * bound / 3.0, 0.1 * bound * bound / 3.0);
    EXPECT_TRUE(a.layers()[i].bias.isZero());
  }
}

TEST(LearningModels, RejectsBadSettings) {
  PlainModelSettings s;
  s.hidden = {10, 0};
  EXPECT_THROW(PlainModel{s}, std::invalid_argument);
  ImageModelSettings is;
  is.fused_hidden = 0;
  EXPECT_THROW(ImageConditionedModel{is}, std::invalid_argument);
  PlainModelSettings l;
  l.layout.skipped_leading = 24;
  EXPECT_THROW(PlainModel{l}, std::invalid_argument);
}

TEST(LearningNormalizer, FitAndGuardConstantRows) {
  Matrix d(3, 4);
  d << 1, 2, 3, 4,  //
      5, 5, 5, 5,   // constant
      -2, 2, -2, 2;
  const Normalizer n = Normalizer::fit(d);
  EXPECT_FLOAT_EQ(n.mean()[0], 2.5f);
  EXPECT_FLOAT_EQ(n.stddev()[0], std::sqrt(1.25f));
  EXPECT_FLOAT_EQ(n.mean()[1], 5.0f);
  EXPECT_FLOAT_EQ(n.stddev()[1], 1.0f);  // guarded
  EXPECT_FLOAT_EQ(n.stddev()[2], 2.0f);
  Matrix z(3, 4);
  n.normalize(d, z);
  EXPECT_TRUE(z.allFinite());
  EXPECT_NEAR(z.row(0).mean(), 0.0, 1e-6);
  EXPECT_NEAR(z.row(0).squaredNorm() / 4.0, 1.0, 1e-5);
  EXPECT_TRUE(z.row(1).isZero());
  Matrix back(3, 4);
  n.denormalize(z, back);
  EXPECT_TRUE(back.isApprox(d, 1e-6f));
  EXPECT_THROW(Normalizer::fit(Matrix(3, 0)), std::invalid_argument);
  EXPECT_THROW(Normalizer(Vector::Zero(2), Vector::Zero(2)), std::invalid_argument);
}

// predict() == denormalize(network(normalize([s'; a]))) computed by hand here.
TEST(LearningModels, PredictAppliesNormalisationAndDropsXyz) {
  PlainModelSettings s;
  s.hidden = {16};
  PlainModel m(s);
  test::random_normalizers(m, 3);
  const Matrix state = test::random_matrix(24, 7, 4, 2.0);
  const Matrix action = test::random_matrix(2, 7, 5, 2.0);
  const Matrix delta = m.predict(state, action);

  Matrix x(23, 7);
  x.topRows(21) = state.bottomRows(21);
  x.bottomRows(2) = action;
  for (int r = 0; r < 23; ++r) {
    x.row(r).array() =
        (x.row(r).array() - m.input_normalizer().mean()[r]) / m.input_normalizer().stddev()[r];
  }
  const auto& l0 = m.layers()[0];
  const auto& l1 = m.layers()[1];
  const Matrix h = ((l0.weight * x).colwise() + l0.bias).cwiseMax(0.0f);
  Matrix out = (l1.weight * h).colwise() + l1.bias;
  for (int r = 0; r < 24; ++r) {
    out.row(r).array() =
        out.row(r).array() * m.output_normalizer().stddev()[r] + m.output_normalizer().mean()[r];
  }
  EXPECT_LT(test::max_col_rel_diff(delta, out), 1e-5);

  // x, y, z are not inputs: changing them does not change the prediction.
  Matrix moved = state;
  moved.topRows(3).setRandom();
  EXPECT_EQ(m.predict(moved, action), delta);
  EXPECT_THROW(m.predict(state.topRows(23), action), std::invalid_argument);
}

TEST(LearningModels, HotPathMatchesAllocatingPredictAndBroadcastsConditioning) {
  ImageConditionedModel m;
  test::random_normalizers(m, 7);
  const Eigen::Index n = 500;
  const Matrix state = test::random_matrix(24, n, 8);
  const Matrix action = test::random_matrix(2, n, 9);
  const Matrix e = test::random_matrix(6, 1, 10);
  const Matrix e_all = e.replicate(1, n);
  const Matrix ref = m.predict(state, action, e_all);

  for (int threads : {1, 2}) {
    PredictWorkspace ws;
    ws.threads = threads;
    m.reserve(ws, n);
    Matrix delta(24, n);
    m.predict(state, action, e, delta, ws);  // e broadcast to every column
    EXPECT_LT(test::max_col_rel_diff(delta, ref), 1e-5) << threads << " threads";
    const float* buffer = ws.cache.output().data();
    m.predict(state, action, e, delta, ws);
    EXPECT_EQ(buffer, ws.cache.output().data()) << "workspace was reallocated";
    EXPECT_LT(test::max_col_rel_diff(delta, ref), 1e-5);
  }
  EXPECT_THROW(m.predict(state, action, Matrix(5, 1)), std::invalid_argument);
}

// The brief's contract: folded == unfolded within 1e-5 relative.
template <class Model>
void check_fold(Model& m, const Matrix& cond) {
  test::random_normalizers(m, 21);
  for (auto& l : m.layers())
    l.bias.setConstant(0.02f);
  const Eigen::Index n = 400;
  const Matrix state = test::random_matrix(24, n, 22);
  const Matrix action = test::random_matrix(2, n, 23);
  const Matrix unfolded = m.predict(state, action, cond);
  const FoldedConditionedModel f = fold(m, cond);
  EXPECT_TRUE(f.conditioning_code().isApprox(m.conditioning_code(cond)));
  EXPECT_GT(f.conditioning_code().norm(), 0.0f);
  PredictWorkspace ws;
  ws.threads = 2;
  f.reserve(ws, n);
  Matrix folded(24, n);
  f.predict(state, action, folded, ws);
  // Relative error of every predicted delta vector (column): both sides are float GEMMs with
  // different summation orders (1200 vs 200 terms), so they agree to a few float ulps of the
  // vector's size, not of every tiny entry.
  EXPECT_LT(test::max_col_rel_diff(folded, unfolded), 1e-5);
  EXPECT_EQ(f.predict(state, action), folded);
}

TEST(LearningFolding, ImageModelFoldedEqualsUnfolded) {
  ImageConditionedModel m;
  check_fold(m, test::random_matrix(6, 1, 24));
}

TEST(LearningFolding, OneHotModelFoldedEqualsUnfolded) {
  OneHotConditionedModel m;
  Matrix c = Matrix::Zero(4, 1);
  c(2, 0) = 1.0f;
  check_fold(m, c);
}

TEST(LearningFolding, DifferentFeaturesGiveDifferentModels) {
  ImageConditionedModel m;
  for (auto& l : m.layers())
    l.bias.setConstant(0.02f);
  const Matrix state = test::random_matrix(24, 10, 25);
  const Matrix action = test::random_matrix(2, 10, 26);
  const Matrix a = fold(m, test::random_matrix(6, 1, 27)).predict(state, action);
  const Matrix b = fold(m, test::random_matrix(6, 1, 28)).predict(state, action);
  EXPECT_GT((a - b).norm(), 1e-3 * a.norm());
}

// Rotate states about the world z axis by `a`: position, velocity and heading turn with it.
Matrix rotated(const Matrix& states, double a) {
  Matrix out = states;
  const float c = static_cast<float>(std::cos(a)), s = static_cast<float>(std::sin(a));
  for (Eigen::Index j = 0; j < states.cols(); ++j)
    for (const auto& p : kFramePairs) {
      out(p[0], j) = c * states(p[0], j) - s * states(p[1], j);
      out(p[1], j) = s * states(p[0], j) + c * states(p[1], j);
    }
  return out;
}

// Random states with a unit (cos, sin) heading.
Matrix random_states(int n, std::uint64_t seed) {
  Matrix st = test::random_matrix(24, n, seed);
  for (Eigen::Index j = 0; j < n; ++j) {
    const float yaw = 3.0f * st(10, j);
    st(10, j) = std::cos(yaw);
    st(11, j) = std::sin(yaw);
  }
  return st;
}

TEST(LearningModels, HeadingFramePredictionsTurnWithTheWorld) {
  // A heading-frame model's prediction for a rotated state is the rotated prediction: the
  // (x, y), (vx, vy), (cos, sin yaw) changes turn, every other row is the same. A world-frame
  // model with the same weights has no such symmetry.
  const Matrix st = random_states(16, 31);
  const Matrix act = test::random_matrix(2, 16, 32);
  for (Frame frame : {Frame::kHeading, Frame::kWorld}) {
    PlainModelSettings ps;
    ps.hidden = {20, 20};
    ps.layout.frame = frame;
    PlainModel m(ps);
    test::randomize(m, 33);
    const double a = 0.9;
    const Matrix d0 = m.predict(st, act);
    const Matrix d1 = m.predict(rotated(st, a), act);
    const Matrix expect = rotated(d0, a);  // the change rotates like a state
    const double err = (d1 - expect).norm() / expect.norm();
    if (frame == Frame::kHeading)
      EXPECT_LT(err, 1e-5);
    else
      EXPECT_GT(err, 1e-2);
  }
}

TEST(LearningModels, HeadingFrameNeedsTheRoachlabStateRows) {
  PlainModelSettings ps;
  ps.layout.frame = Frame::kHeading;
  ps.layout.state_dim = 8;
  EXPECT_THROW(PlainModel{ps}, std::invalid_argument);
  ps.layout.state_dim = 24;
  ps.layout.skipped_leading = 5;  // vx, vy not network inputs
  EXPECT_THROW(PlainModel{ps}, std::invalid_argument);
}

}  // namespace
}  // namespace roachlab::learning
