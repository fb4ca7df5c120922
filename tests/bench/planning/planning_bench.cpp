// Planning-step benchmarks (docs/planner.md "Measured figures"). Single thread: the model's
// OpenMP chunking is set to 1 thread and Eigen is single-threaded (EIGEN_DONT_PARALLELIZE).
//   BM_PlanStep/N/folded/fix_first   one random-shooting act() (legacy H) with the default image-
//                                    conditioned model (paper Fig. 3 sizes), H = 5
//   BM_PlanStepChunked/model/chunk   N = 500 rolled out in chunks of `chunk` candidates (the
//                                    time budget's mode, budget never reached; 0 = one batch):
//                                    model 0 = image-conditioned, folded, H = 5, fix_first;
//                                    model 1 = plain 2 x 500 (roachlab train's default), H = 4
//   BM_Planner/planner/plain/H/rollouts/threads
//                                    a registry planner (rs, cem, mppi) with `rollouts` per step
//                                    in total, H free actions after the one in flight; CPU
//                                    time = all threads of the process (threads = 2)
//   BM_Sgemm/n                       Eigen float GEMM n x n x n: the core's practical peak
//   BM_SgemmShape/m/k/n              Eigen float GEMM (m x k) * (k x n): a model layer's shape
//                                    (500 x 500 of the plain model, 200 x 200 folded, N = 500)
//   BM_CostOnly/N                    the critic alone (score_candidates), H = 5
// Counters: model_flop (model FLOPs per step), GFLOPs (model FLOPs / time).
// compare_torch.sh runs the issue-15 cases beside the PyTorch peer (torch_peer.py).
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <memory>

#include "roachlab/learning/model.hpp"
#include "roachlab/planning/planning.hpp"

using namespace roachlab;

namespace {

const learning::ImageConditionedModel& image_model() {
  static const learning::ImageConditionedModel m{learning::ImageModelSettings{}};
  return m;
}

state::State start_state() {
  state::State s{};
  s[state::kCosRoll] = s[state::kCosPitch] = s[state::kCosYaw] = 1.0;
  s[state::kCosCrankL] = s[state::kCosCrankR] = 1.0;
  s[state::kVbat] = 3.9;
  s[state::kVx] = 0.2;
  return s;
}

void BM_PlanStep(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const bool fold = st.range(1) != 0;
  const bool fix_first = st.range(2) != 0;
  planning::LearnedModelSettings mo;
  mo.fold = fold;
  mo.threads = 1;
  planning::MpcSettings ms;
  ms.samples = n;
  ms.horizon = 5;
  ms.fix_first_action = fix_first;
  ms.legacy_horizon = true;  // H = 5 counts the action in flight, as in the figures before 2026-12
  auto mpc_ptr = planning::make_random_shooting_mpc(
      std::make_unique<planning::LearnedMotionModel>(image_model(), mo), ms);
  planning::SamplingMpc& mpc = *mpc_ptr;
  const planning::Task task = planning::make_task(planning::PathKind::kZigzag);
  planning::ControlInput in;
  in.state = start_state();
  in.task = &task;
  in.executing = {5.0, 5.0};
  in.conditioning = learning::Vector::Constant(6, 0.5f);
  planning::ControlOutput out;
  mpc.act(in, out);  // warm-up: fold, workspace shapes
  for (auto _ : st) {
    mpc.act(in, out);
    benchmark::DoNotOptimize(out.action);
  }
  const double flop = mpc.model_flops_per_step();
  st.counters["model_flop"] = flop;
  st.counters["GFLOPs"] =
      benchmark::Counter(flop * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

const learning::PlainModel& plain_model() {
  static const learning::PlainModel m{learning::PlainModelSettings{}};
  return m;
}

void BM_PlanStepChunked(benchmark::State& st) {
  const bool plain = st.range(0) != 0;
  const int chunk = static_cast<int>(st.range(1));
  planning::LearnedModelSettings mo;
  mo.threads = 1;
  planning::MpcSettings ms;
  ms.samples = 500;
  ms.horizon = plain ? 4 : 5;
  ms.fix_first_action = !plain;
  ms.legacy_horizon = true;
  if (chunk > 0) {
    ms.time_budget_s = 10.0;  // never reached: the cost of chunking alone
    ms.budget_chunk = chunk;
  }
  const learning::DynamicsModel& model =
      plain ? static_cast<const learning::DynamicsModel&>(plain_model()) : image_model();
  auto mpc_ptr = planning::make_random_shooting_mpc(
      std::make_unique<planning::LearnedMotionModel>(model, mo), ms);
  planning::SamplingMpc& mpc = *mpc_ptr;
  const planning::Task task = planning::make_task(planning::PathKind::kZigzag);
  planning::ControlInput in;
  in.state = start_state();
  in.task = &task;
  in.executing = {5.0, 5.0};
  if (!plain)
    in.conditioning = learning::Vector::Constant(6, 0.5f);
  planning::ControlOutput out;
  mpc.act(in, out);
  for (auto _ : st) {
    mpc.act(in, out);
    benchmark::DoNotOptimize(out.action);
  }
  const double flop = mpc.model_flops_per_step();
  st.counters["GFLOPs"] =
      benchmark::Counter(flop * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// One act() of a planner of the registry with its rollouts per step in total:
//   planner 0 = rs, 1 = cem (4 iterations), 2 = mppi (2 iterations); model 0 = image-conditioned
//   folded, 1 = plain 2 x 500; H free actions after the action in flight.
void BM_Planner(benchmark::State& st) {
  static const char* kNames[] = {"rs", "cem", "mppi"};
  const std::string name = kNames[st.range(0)];
  const bool plain = st.range(1) != 0;
  const int horizon = static_cast<int>(st.range(2));
  const int total = static_cast<int>(st.range(3));
  planning::LearnedModelSettings mo;
  mo.threads = static_cast<int>(st.range(4));
  planning::MpcSettings ms;
  ms.horizon = horizon;
  ms.fix_first_action = true;
  ms.critics.heading_lookahead = 0.2;
  ms.cem.iterations = 4;
  ms.mppi.iterations = 2;
  const int iterations = name == "cem" ? 4 : name == "mppi" ? 2 : 1;
  ms.samples = total / iterations;
  ms.cem.elites = std::max(1, ms.samples / 10);
  const learning::DynamicsModel& model =
      plain ? static_cast<const learning::DynamicsModel&>(plain_model()) : image_model();
  auto mpc = planning::make_sampling_mpc(
      name, std::make_unique<planning::LearnedMotionModel>(model, mo), ms);
  const planning::Task task = planning::make_task(planning::PathKind::kZigzag);
  planning::ControlInput in;
  in.state = start_state();
  in.task = &task;
  in.executing = {5.0, 5.0};
  if (!plain)
    in.conditioning = learning::Vector::Constant(6, 0.5f);
  planning::ControlOutput out;
  mpc->act(in, out);
  for (auto _ : st) {
    mpc->act(in, out);
    benchmark::DoNotOptimize(out.action);
  }
  const double flop = mpc->model_flops_per_step();
  st.counters["model_flop"] = flop;
  st.counters["GFLOPs"] =
      benchmark::Counter(flop * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Sgemm(benchmark::State& st) {
  const Eigen::Index n = st.range(0);
  Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n), b = Eigen::MatrixXf::Random(n, n);
  Eigen::MatrixXf c(n, n);
  for (auto _ : st) {
    c.noalias() = a * b;
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
  const double flop =
      2.0 * static_cast<double>(n) * static_cast<double>(n) * static_cast<double>(n);
  st.counters["GFLOPs"] =
      benchmark::Counter(flop * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// The dominant layer of a model as one GEMM: weight (m x k) times a batch (k x n).
void BM_SgemmShape(benchmark::State& st) {
  const Eigen::Index m = st.range(0), k = st.range(1), n = st.range(2);
  Eigen::MatrixXf a = Eigen::MatrixXf::Random(m, k), b = Eigen::MatrixXf::Random(k, n);
  Eigen::MatrixXf c(m, n);
  for (auto _ : st) {
    c.noalias() = a * b;
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
  const double flop =
      2.0 * static_cast<double>(m) * static_cast<double>(k) * static_cast<double>(n);
  st.counters["GFLOPs"] =
      benchmark::Counter(flop * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_CostOnly(benchmark::State& st) {
  const Eigen::Index n = st.range(0);
  planning::RolloutPoints pts;
  pts.resize(n, 5);
  pts.x.setRandom();
  pts.y.setRandom();
  pts.cos_yaw.setRandom();
  pts.sin_yaw.setRandom();
  planning::CandidateCosts costs;
  costs.resize(n);
  const planning::Task task = planning::make_task(planning::PathKind::kZigzag);
  for (auto _ : st) {
    planning::score_candidates(task.path, 0, task.weights, pts, costs);
    benchmark::DoNotOptimize(costs.total.data());
  }
}

}  // namespace

BENCHMARK(BM_PlanStep)
    ->ArgNames({"N", "folded", "fix_first"})
    ->Args({500, 1, 1})
    ->Args({500, 0, 1})
    ->Args({500, 1, 0})
    ->Args({500, 0, 0})
    ->Args({2000, 1, 1})
    ->Args({2000, 0, 1})
    ->Args({5000, 1, 1})
    ->Args({5000, 0, 1})
    ->Args({10000, 1, 1})
    ->Args({10000, 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_PlanStepChunked)
    ->ArgNames({"plain", "chunk"})
    ->Args({0, 0})
    ->Args({0, 100})
    ->Args({0, 50})
    ->Args({1, 0})
    ->Args({1, 100})
    ->Args({1, 50})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
// The targets: CEM / MPPI with 500 rollouts in total at H = 10 on the folded image model;
// random shooting N = 500, H = 5 folded image and plain 2 x 500; the plain model on 2 threads.
BENCHMARK(BM_Planner)
    ->ArgNames({"planner", "plain", "H", "rollouts", "threads"})
    ->Args({1, 0, 10, 500, 1})
    ->Args({2, 0, 10, 500, 1})
    ->Args({0, 0, 5, 500, 1})
    ->Args({0, 1, 5, 500, 1})
    ->Args({0, 1, 5, 500, 2})
    ->Args({1, 1, 8, 256, 1})
    ->Args({2, 1, 8, 256, 1})
    ->Args({1, 0, 10, 500, 2})
    ->Args({2, 0, 10, 500, 2})
    ->Args({0, 0, 5, 500, 2})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()  // CPU = all threads of the process (threads = 2)
    ->UseRealTime();
BENCHMARK(BM_Sgemm)->Arg(256)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SgemmShape)
    ->ArgNames({"m", "k", "n"})
    ->Args({500, 500, 500})
    ->Args({200, 200, 500})
    ->Args({200, 200, 125})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_CostOnly)->Arg(500)->Arg(10000)->Unit(benchmark::kMicrosecond)->UseRealTime();

BENCHMARK_MAIN();
