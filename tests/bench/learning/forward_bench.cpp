// Forward-pass throughput at MPC batch sizes: plain model, image-conditioned model (unfolded,
// conditioning broadcast to every column) and the folded image model, on 1 and 2 threads.
// Args: {columns, threads}. items_per_second = predicted columns (state transitions) per second.
#include <benchmark/benchmark.h>

#include <random>

#include "roachlab/learning/learning.hpp"

namespace {

using namespace roachlab::learning;

Matrix random_matrix(Eigen::Index rows, Eigen::Index cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i)
    m.data()[i] = g(rng);
  return m;
}

void BM_PlainForward(benchmark::State& st) {
  const Eigen::Index n = st.range(0);
  PlainModel model;
  const Matrix s = random_matrix(24, n, 1), a = random_matrix(2, n, 2);
  Matrix delta(24, n);
  PredictWorkspace ws;
  ws.threads = static_cast<int>(st.range(1));
  model.reserve(ws, n);
  for (auto _ : st) {
    model.predict(s, a, Matrix(), delta, ws);
    benchmark::DoNotOptimize(delta.data());
  }
  st.SetItemsProcessed(st.iterations() * n);
}

void BM_ImageUnfoldedForward(benchmark::State& st) {
  const Eigen::Index n = st.range(0);
  ImageConditionedModel model;
  const Matrix s = random_matrix(24, n, 1), a = random_matrix(2, n, 2);
  const Matrix e = random_matrix(6, 1, 3);
  Matrix delta(24, n);
  PredictWorkspace ws;
  ws.threads = static_cast<int>(st.range(1));
  model.reserve(ws, n);
  for (auto _ : st) {
    model.predict(s, a, e, delta, ws);
    benchmark::DoNotOptimize(delta.data());
  }
  st.SetItemsProcessed(st.iterations() * n);
}

void BM_ImageFoldedForward(benchmark::State& st) {
  const Eigen::Index n = st.range(0);
  ImageConditionedModel model;
  const FoldedImageModel folded = fold(model, random_matrix(6, 1, 3));
  const Matrix s = random_matrix(24, n, 1), a = random_matrix(2, n, 2);
  Matrix delta(24, n);
  PredictWorkspace ws;
  ws.threads = static_cast<int>(st.range(1));
  folded.reserve(ws, n);
  for (auto _ : st) {
    folded.predict(s, a, delta, ws);
    benchmark::DoNotOptimize(delta.data());
  }
  st.SetItemsProcessed(st.iterations() * n);
}

// Folding cost itself (once per planning step).
void BM_Fold(benchmark::State& st) {
  ImageConditionedModel model;
  const Matrix e = random_matrix(6, 1, 3);
  for (auto _ : st) {
    FoldedImageModel f = fold(model, e);
    benchmark::DoNotOptimize(f.layers()[1].weight.data());
  }
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int n : {500, 5000}) {
    for (int t : {1, 2})
      b->Args({n, t});
  }
  b->ArgNames({"cols", "threads"})->Unit(benchmark::kMicrosecond)->UseRealTime();
}

BENCHMARK(BM_PlainForward)->Apply(sizes);
BENCHMARK(BM_ImageUnfoldedForward)->Apply(sizes);
BENCHMARK(BM_ImageFoldedForward)->Apply(sizes);
BENCHMARK(BM_Fold)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
