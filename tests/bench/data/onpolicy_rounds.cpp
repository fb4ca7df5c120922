// On-policy aggregation in the simulator (issue 17), as the paper's code does it: collect random
// rollouts, train a model, then for R rounds run the MPC with the current model along the paper's
// paths, add those runs to the data (data::append_run), retrain from scratch on the aggregate and
// score the closed loop again. Every round is scored on the same evaluation runs (same seeds and
// start poses), so the rounds' costs are paired; the table gives each round's mean cost per path
// and its paired difference to round 0 with a 95% bootstrap interval. docs/learning.md
// ("On-policy rounds") quotes its output.
//
//   onpolicy_rounds [--rounds 3] [--terrain carpet] [--rollouts 200] [--eval-runs 10]
//                   [--agg-runs 40] [--agg-steps 100] [--epochs 50] [--frame world]
//                   [--rollout-steps 1] [--seed 1] [--threads 2] [--markdown FILE]
//                   [--aggregate mpc|random]
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "bench_tools.hpp"
#include "roachlab/data/data.hpp"
#include "roachlab/data/model_kinds.hpp"
#include "roachlab/experiments/suite.hpp"
#include "roachlab/learning/learning.hpp"
#include "roachlab/planning/controller.hpp"
#include "roachlab/planning/registry.hpp"
#include "roachlab/planning/runner.hpp"

using namespace roachlab;

namespace {

using test::since;

struct Options {
  int rounds = 3;
  std::string terrain = "carpet";
  int rollouts = 200;
  int eval_runs = 10;
  int agg_runs = 40;
  int agg_steps = 100;
  int epochs = 50;
  std::string frame = "world";
  int rollout_steps = 1;
  std::uint64_t seed = 1;
  int threads = 2;
  std::string markdown;
  // "mpc" (on-policy) or "random": the control that adds as many random-policy rows instead, so a
  // gain can be told apart from the gain of more data.
  std::string aggregate = "mpc";
};

const planning::PathKind kPaths[4] = {planning::PathKind::kStraight, planning::PathKind::kLeft,
                                      planning::PathKind::kRight, planning::PathKind::kZigzag};
const int kPathSteps[4] = {80, 150, 150, 160};  // the experiments suite's run lengths

// One MPC run along `kind` from a start jittered by +/- 0.2 m, +/- 0.2 rad (seeded).
planning::RunResult mpc_run(const learning::DynamicsModel& model, sim::Terrain terrain,
                            planning::PathKind kind, std::uint64_t seed, int max_steps) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  sim::SimSettings sc;
  sc.arena = sim::ArenaSettings::uniform(terrain);
  sim::Simulator simulator(sc);
  planning::RunSettings rs;
  rs.sim_seed = seed;
  rs.max_steps = max_steps;
  rs.command_delay = 0.025;  // the live stack's, as the suite
  rs.start = {u(rng), u(rng), u(rng)};
  const planning::Task task =
      planning::make_task(kind, planning::Pose2{rs.start.x, rs.start.y, rs.start.yaw});
  planning::ControllerSettings cc;
  cc.mpc = planning::tuned_mpc_settings(planning::kDefaultPlanner);
  cc.mpc.seed = seed;
  cc.model = &model;
  const auto controller = planning::make_controller(planning::kDefaultPlanner, cc);
  return planning::run_closed_loop(simulator, *controller, task, rs);
}

int usage() {
  std::fprintf(stderr,
               "usage: onpolicy_rounds [--rounds R] [--terrain T] [--rollouts N] [--eval-runs "
               "N] [--agg-runs N] [--agg-steps N] [--epochs E] [--frame world|heading] "
               "[--rollout-steps K] [--seed S] [--threads T] [--markdown FILE]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const test::FlagSetters flags{
      {"--rounds", [&](const std::string& v) { o.rounds = std::stoi(v); }},
      {"--terrain", [&](const std::string& v) { o.terrain = v; }},
      {"--rollouts", [&](const std::string& v) { o.rollouts = std::stoi(v); }},
      {"--eval-runs", [&](const std::string& v) { o.eval_runs = std::stoi(v); }},
      {"--agg-runs", [&](const std::string& v) { o.agg_runs = std::stoi(v); }},
      {"--agg-steps", [&](const std::string& v) { o.agg_steps = std::stoi(v); }},
      {"--epochs", [&](const std::string& v) { o.epochs = std::stoi(v); }},
      {"--frame", [&](const std::string& v) { o.frame = v; }},
      {"--rollout-steps", [&](const std::string& v) { o.rollout_steps = std::stoi(v); }},
      {"--seed", [&](const std::string& v) { o.seed = std::stoull(v); }},
      {"--threads", [&](const std::string& v) { o.threads = std::stoi(v); }},
      {"--markdown", [&](const std::string& v) { o.markdown = v; }},
      {"--aggregate", [&](const std::string& v) { o.aggregate = v; }},
  };
  if (!test::parse_flags(argc, argv, flags))
    return usage();
  sim::Terrain terrain{};
  if (!sim::terrain_from_name(o.terrain, &terrain) || o.rounds < 0 || o.eval_runs < 2 ||
      o.agg_runs < 1 || o.agg_steps < 2 || o.epochs < 1 || o.rollout_steps < 1 ||
      (o.aggregate != "mpc" && o.aggregate != "random"))
    return usage();
  const learning::Frame frame = data::frame_from_name(o.frame);
  const auto t_all = std::chrono::steady_clock::now();

  data::CollectionSettings cs;
  cs.sim.arena = sim::ArenaSettings::uniform(terrain);
  cs.rollouts = static_cast<std::size_t>(o.rollouts);
  cs.seed = o.seed;
  cs.threads = o.threads;
  data::Dataset ds = data::collect(cs);
  const std::int32_t label = ds.terrain.front();
  std::int32_t next_id = 0;
  for (const std::int32_t id : ds.rollout)
    next_id = std::max(next_id, id + 1);
  std::printf("round 0 data: %d random rollouts on %s (%zu rows)\n", o.rollouts, o.terrain.c_str(),
              ds.size());

  std::vector<std::vector<experiments::CellResult>> per_round;  // [round][path]
  std::vector<std::size_t> rows;
  std::string md;
  for (int round = 0; round <= o.rounds; ++round) {
    auto t0 = std::chrono::steady_clock::now();
    const auto model = data::model_kind("plain").create(ds.info, o.seed, frame);
    learning::TrainSettings ts;
    ts.epochs = o.epochs;
    ts.seed = o.seed;
    ts.threads = o.threads;
    ts.rollout_steps = o.rollout_steps;
    const learning::TrainResult tr =
        learning::train(*model, data::to_training_data(ds, data::Conditioning::kNone), ts);
    const double train_s = since(t0);
    t0 = std::chrono::steady_clock::now();
    std::vector<experiments::CellResult> cells(4);
    for (int p = 0; p < 4; ++p) {
      for (int k = 0; k < o.eval_runs; ++k) {
        const std::uint64_t seed =
            500000 + 1000 * static_cast<std::uint64_t>(p) + static_cast<std::uint64_t>(k);
        const planning::RunResult r = mpc_run(*model, terrain, kPaths[p], seed, kPathSteps[p]);
        experiments::RunOutcome out;
        out.cost = r.cost.mean();
        out.steps = r.steps;
        out.finished = r.finished;
        cells[static_cast<std::size_t>(p)].runs.push_back(out);
      }
    }
    per_round.push_back(cells);
    rows.push_back(ds.size());
    std::printf(
        "round %d: %zu rows, %lld training samples, validation %.4f, train %.0f s, "
        "evaluation %.0f s; cost straight %.3f left %.3f right %.3f zigzag %.3f\n",
        round, ds.size(), static_cast<long long>(tr.train_samples), tr.final_validation_loss(),
        train_s, since(t0), cells[0].mean_cost(), cells[1].mean_cost(), cells[2].mean_cost(),
        cells[3].mean_cost());
    std::fflush(stdout);
    if (round == o.rounds)
      break;
    // aggregate: the current model's MPC along the paths, from other seeds than the evaluation's
    t0 = std::chrono::steady_clock::now();
    if (o.aggregate == "random") {
      // the control: random-policy rollouts with as many rows as the MPC runs would add
      const std::size_t target =
          ds.size() + static_cast<std::size_t>(o.agg_runs) * static_cast<std::size_t>(o.agg_steps);
      data::CollectionSettings more = cs;
      more.seed = o.seed + 7919 * static_cast<std::uint64_t>(round + 1);
      more.first_rollout_id = next_id;
      more.rollouts = static_cast<std::size_t>(o.agg_runs) * static_cast<std::size_t>(o.agg_steps) /
                      static_cast<std::size_t>(cs.steps);
      const data::Dataset extra = data::collect(more);
      ds = data::concat_datasets({&ds, &extra});
      for (const std::int32_t id : extra.rollout)
        next_id = std::max(next_id, id + 1);
      std::printf(
          "round %d aggregation (random control): %zu rollouts -> %zu rows (MPC target "
          "%zu), %.0f s\n",
          round + 1, more.rollouts, ds.size(), target, since(t0));
      continue;
    }
    for (int k = 0; k < o.agg_runs; ++k) {
      const std::uint64_t seed =
          900000 + 10000 * static_cast<std::uint64_t>(round) + static_cast<std::uint64_t>(k);
      const planning::RunResult r = mpc_run(*model, terrain, kPaths[k % 4], seed, o.agg_steps);
      if (r.diverged || r.states.size() < 2)
        continue;
      data::append_run(ds, r, next_id++, label);
    }
    std::printf("round %d aggregation: %d MPC runs -> %zu rows, %.0f s\n", round + 1, o.agg_runs,
                ds.size(), since(t0));
  }

  char buf[512];
  std::snprintf(buf, sizeof buf,
                "\nOn-policy rounds on %s (aggregate: %s): %d random rollouts, then per round %d "
                "MPC runs of up to %d steps (%s, the suite's settings, 25 ms delay) added (random: "
                "as many random-policy rows instead), the plain model (%s "
                "frame, %d-step loss, %d epochs) retrained from scratch; each round scored on the "
                "same %d runs per path (paired). Cost: the paper's Eqn. 1, mean per point.\n\n",
                o.terrain.c_str(), o.aggregate.c_str(), o.rollouts, o.agg_runs, o.agg_steps,
                planning::kDefaultPlanner, o.frame.c_str(), o.rollout_steps, o.epochs, o.eval_runs);
  md += buf;
  md +=
      "| round | rows | straight | left | right | zigzag | mean | Δ to round 0 [95%] |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (std::size_t r = 0; r < per_round.size(); ++r) {
    const auto& c = per_round[r];
    double mean = 0;
    for (const auto& cell : c)
      mean += cell.mean_cost() / 4.0;
    std::string delta;
    if (r > 0) {
      std::vector<std::pair<const experiments::CellResult*, const experiments::CellResult*>> pairs;
      for (std::size_t p = 0; p < 4; ++p)
        pairs.emplace_back(&per_round[r][p], &per_round[0][p]);
      const experiments::PairedDifference d = experiments::paired_difference(pairs);
      std::snprintf(buf, sizeof buf, "%+.3f [%+.3f, %+.3f] (%+.0f%%)", d.mean, d.lo, d.hi,
                    100.0 * d.relative());
      delta = buf;
    }
    std::snprintf(buf, sizeof buf, "| %zu | %zu | %.3f | %.3f | %.3f | %.3f | %.3f | %s |\n", r,
                  rows[r], c[0].mean_cost(), c[1].mean_cost(), c[2].mean_cost(), c[3].mean_cost(),
                  mean, delta.c_str());
    md += buf;
  }
  std::snprintf(buf, sizeof buf, "\nTotal %.0f s.\n", since(t_all));
  md += buf;
  if (!test::emit_markdown(md, o.markdown)) {
    std::fprintf(stderr, "cannot write %s\n", o.markdown.c_str());
    return 1;
  }
  return 0;
}
