#include "roachlab/data/collection.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/core/splitmix64.hpp"

namespace roachlab::data {
namespace {

using core::splitmix64;

struct RolloutResult {
  Dataset rows;
  bool diverged = false;
  std::size_t steered = 0;
};

RolloutResult run_rollout(sim::Simulator& sim, const CollectionSettings& cs, std::size_t index,
                          int thread) {
  RolloutResult out;
  out.rows.info.feature_dim = cs.feature_dim;
  out.rows.info.feature_extractor = cs.feature_extractor;
  out.rows.info.control_period = cs.control_period;
  const std::uint64_t seed = splitmix64(cs.seed * 0x100000001B3ull + index);
  std::mt19937_64 start_rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double r = cs.start_radius * std::sqrt(u01(start_rng));
  const double th = 2.0 * roachlab::kPi * u01(start_rng);
  sim::StartState start;
  start.x = cs.policy.centre_x + r * std::cos(th);
  start.y = cs.policy.centre_y + r * std::sin(th);
  start.yaw = state::wrap_angle(2.0 * roachlab::kPi * u01(start_rng));
  sim.reset(seed, start);
  RandomPolicy policy(cs.policy, splitmix64(seed));
  const auto id = static_cast<std::int32_t>(cs.first_rollout_id + static_cast<std::int32_t>(index));

  state::StateAssembler assembler;
  TelemetryToSample telemetry;
  // Reference sample at rest, one control period before step 0.
  assembler.update(planning::pose_from_ground_truth(sim.ground_truth()),
                   telemetry.convert(sim.telemetry()));
  sim.advance(cs.control_period);

  std::vector<float> features;
  if (cs.feature_dim > 0) {
    RolloutStart rs;
    rs.thread = thread;
    rs.index = index;
    rs.rollout_id = id;
    rs.simulator = &sim;
    features = cs.features(rs);
    if (features.size() != static_cast<std::size_t>(cs.feature_dim))
      throw std::runtime_error("collect: the feature callback returned " +
                               std::to_string(features.size()) + " values, expected " +
                               std::to_string(cs.feature_dim));
  }
  const double t0 = sim.time();
  out.rows.reserve(static_cast<std::size_t>(cs.steps));
  const std::vector<state::Action>* replay =
      cs.replay.empty() ? nullptr : &cs.replay[index % cs.replay.size()];
  const int steps = replay ? std::min(cs.steps, static_cast<int>(replay->size())) : cs.steps;
  for (int step = 0; step < steps; ++step) {
    const sim::GroundTruth g = sim.ground_truth();
    if (g.diverged) {
      out.diverged = true;
      return out;
    }
    const std::optional<state::State> s =
        assembler.update(planning::pose_from_ground_truth(g), telemetry.convert(sim.telemetry()));
    if (!s) {
      out.diverged = true;
      return out;
    }
    int steering = 0;
    const state::Action a =
        replay ? (*replay)[static_cast<std::size_t>(step)] : policy.next(*s, &steering);
    out.steered += steering != 0 ? 1 : 0;
    out.rows.add_row(g.time - t0, id, step, static_cast<std::int32_t>(g.terrain), *s, a,
                     features.empty() ? nullptr : features.data());
    if (cs.command_delay > 0.0)
      sim.advance(cs.command_delay);  // the previous setpoints still run
    sim.set_velocity_setpoint(planning::setpoint_counts_per_ms(a[0]),
                              planning::setpoint_counts_per_ms(a[1]));
    sim.advance(cs.control_period - cs.command_delay);
  }
  if (sim.ground_truth().diverged)
    out.diverged = true;
  return out;
}

}  // namespace

RandomPolicy::RandomPolicy(const RandomPolicySettings& settings, std::uint64_t seed)
    : settings_(settings), rng_(seed) {
  if (!(settings.min_rev_s <= settings.max_rev_s) || settings.turn_band_rev_s < 0 ||
      settings.circle_radius < 0)
    throw std::invalid_argument("RandomPolicy: need min <= max, band >= 0, radius >= 0");
}

double RandomPolicy::uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, std::nextafter(hi, hi + 1.0))(rng_);
}

state::Action RandomPolicy::next(const state::State& s, int* steering) {
  const RandomPolicySettings& p = settings_;
  const double dx = p.centre_x - s[state::kX];
  const double dy = p.centre_y - s[state::kY];
  int turn = 0;
  if (dx * dx + dy * dy > p.circle_radius * p.circle_radius) {
    const double error = state::wrap_angle(std::atan2(dy, dx) - state::yaw_of(s));
    turn = error > 0 ? +1 : -1;  // centre to the left: turn left (CCW)
  }
  if (steering)
    *steering = turn;
  const double band = std::min(p.turn_band_rev_s, p.max_rev_s - p.min_rev_s);
  const double slow = uniform(p.min_rev_s, p.min_rev_s + band);
  const double fast = uniform(p.max_rev_s - band, p.max_rev_s);
  if (turn > 0)
    return {slow, fast};  // left legs slow, right legs fast
  if (turn < 0)
    return {fast, slow};
  const double left = uniform(p.min_rev_s, p.max_rev_s);
  const double right = uniform(p.min_rev_s, p.max_rev_s);
  return {left, right};
}

Dataset collect(const CollectionSettings& cs, CollectionReport* report) {
  if (cs.steps < 1 || cs.threads < 1 || !(cs.control_period > 0) || cs.start_radius < 0)
    throw std::invalid_argument("collect: need steps >= 1, threads >= 1, period > 0");
  if (!(cs.command_delay >= 0.0) || !(cs.command_delay < cs.control_period))
    throw std::invalid_argument("collect: command_delay must be in [0, control_period)");
  if (cs.feature_dim < 0 || cs.feature_dim > kMaxFeatureDim || (cs.feature_dim > 0 && !cs.features))
    throw std::invalid_argument("collect: feature_dim > 0 needs a feature callback");
  RandomPolicy check(cs.policy, 0);  // validates the policy settings
  (void)check;
  for (const auto& seq : cs.replay) {
    if (seq.empty())
      throw std::invalid_argument("collect: an empty replay sequence");
    for (const state::Action& a : seq)
      if (!std::isfinite(a[0]) || !std::isfinite(a[1]))
        throw std::invalid_argument("collect: a replay action is not finite");
  }
  const auto t_start = std::chrono::steady_clock::now();
  std::vector<RolloutResult> results(cs.rollouts);
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::exception_ptr error;
  auto worker = [&](int thread) {
    try {
      sim::Simulator sim(cs.sim);
      while (true) {
        {
          std::lock_guard<std::mutex> lock(mutex);
          if (error)
            return;
        }
        const std::size_t i = next.fetch_add(1);
        if (i >= cs.rollouts)
          return;
        results[i] = run_rollout(sim, cs, i, thread);
        if (cs.on_rollout && !results[i].diverged) {
          std::lock_guard<std::mutex> lock(mutex);
          cs.on_rollout(results[i].rows);
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error)
        error = std::current_exception();
    }
  };
  const int n_threads = static_cast<int>(std::min<std::size_t>(
      static_cast<std::size_t>(cs.threads), std::max<std::size_t>(cs.rollouts, 1)));
  std::vector<std::thread> pool;
  for (int t = 1; t < n_threads; ++t)
    pool.emplace_back(worker, t);
  worker(0);
  for (auto& th : pool)
    th.join();
  if (error)
    std::rethrow_exception(error);

  Dataset ds;
  ds.info.feature_dim = cs.feature_dim;
  ds.info.feature_extractor = cs.feature_extractor;
  ds.info.control_period = cs.control_period;
  ds.info.source =
      "roachlab_sim lockstep random-policy collection, seed " + std::to_string(cs.seed);
  ds.reserve(cs.rollouts * static_cast<std::size_t>(cs.steps));
  CollectionReport rep;
  for (const RolloutResult& r : results) {
    if (r.diverged) {
      ++rep.diverged_rollouts;
      continue;
    }
    ++rep.rollouts;
    rep.steered_steps += r.steered;
    const Dataset& d = r.rows;
    for (std::size_t i = 0; i < d.size(); ++i)
      ds.add_row(d.t[i], d.rollout[i], d.step[i], d.terrain[i], d.states[i], d.actions[i],
                 d.features_of(i));
  }
  rep.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  rep.simulated_seconds = static_cast<double>(cs.rollouts) * (cs.steps + 1) * cs.control_period;
  if (report)
    *report = rep;
  return ds;
}

void append_run(Dataset& ds, const planning::RunResult& run, std::int32_t rollout,
                std::int32_t terrain_label, double control_period) {
  if (run.states.empty())
    throw std::invalid_argument("append_run: the run has no states");
  if (run.actions.size() + 1 != run.states.size())
    throw std::invalid_argument("append_run: a run of " + std::to_string(run.states.size()) +
                                " states needs " + std::to_string(run.states.size() - 1) +
                                " actions, it has " + std::to_string(run.actions.size()));
  for (const std::int32_t id : ds.rollout)
    if (id == rollout)
      throw std::invalid_argument("append_run: rollout " + std::to_string(rollout) +
                                  " is already in the data set");
  for (std::size_t t = 0; t < run.states.size(); ++t) {
    const state::Action a = t < run.actions.size() ? run.actions[t] : state::Action{0.0, 0.0};
    ds.add_row(static_cast<double>(t) * control_period, rollout, static_cast<std::int32_t>(t),
               terrain_label, run.states[t], a);
  }
}

}  // namespace roachlab::data
