// The paper's evaluation, reproduced in the lockstep simulator (issue "Reproduce the paper's
// experiments"): data collection per terrain, the models of the paper trained on it, and four
// experiments, each a table of cells (mean and standard deviation of the paper's cost over runs
// with different seeds, start poses and terrain variation):
//   fig5   cost versus speed on carpet, MPC versus differential drive (paper Fig. 5);
//   table1 models trained on 50, 200 and 400 carpet rollouts, straight / left / right (Table I);
//   table2 straight path on carpet and styrofoam: differential drive and models trained on
//          carpet, on styrofoam and on both (Table II);
//   fig7   four terrains x four paths: differential drive, the naive joint model, a model per
//          terrain, the one-hot model and the image-conditioned model (Fig. 7);
//   planners  fig7's cells with the naive joint model under the paper's random-shooting MPC
//          (N 500, H = 5 free actions after the one in flight, compute_action.py), beside fig7's
//          default planner;
//   latency   the sensitivity table: four terrains x straight / left, differential drive and the
//          joint model, with a full control step of command delay instead of the live stack's;
//   mixed  straight / left / right across the terrain-patch arena (mixed_arena(): the terrain
//          changes during a run): differential drive, the naive joint model, the one-hot model
//          told the terrain under the robot every step, and the image-conditioned model fed the
//          camera's view every step (as the live planner takes the newest vision features).
// Every cell is scored with the paper's scoring weights (30, 10, 5) whatever weights the path plans
// with (paper_calcCosts.py); differences to the differential drive come as paired bootstrap
// intervals over the runs (paired_difference()).
// Every run depends only on (experiment seed, cell, run index), so the results are the same for
// any `threads` (training uses `train_threads`). No wall clock enters the results (planning time is
// reported, not used).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "roachlab/learning/model.hpp"
#include "roachlab/planning/paths.hpp"
#include "roachlab/planning/registry.hpp"
#include "roachlab/sim/terrain.hpp"

namespace roachlab::experiments {

struct SuiteSettings {
  std::vector<std::string> experiments{"fig5",     "table1",  "table2", "fig7",
                                       "planners", "latency", "mixed"};
  int runs = 20;                              // per cell
  int rollouts_per_terrain = 200;             // the paper: 200 rollouts of 50 steps per terrain
  std::vector<int> data_sizes{50, 200, 400};  // table1 (carpet); the largest is collected
  int rollout_steps = 50;
  int epochs = 50;  // Adam, lr 1e-3, batch 1000 (the paper)
  // Model options of issue 17 (docs/learning.md), for every model of the suite; the defaults are
  // the paper's (world frame, one-step loss, a fixed number of epochs).
  learning::Frame model_frame = learning::Frame::kWorld;
  int model_rollout_steps = 1;  // multi-step loss over this many transitions
  int patience = 0;             // early stopping on the 10% validation split (0: off)
  bool keep_best_epoch = false;
  // Every model an ensemble of this many members (own initialisation and data order, all the
  // rollouts, one validation split; 1: single models), planned with in ensemble_mode.
  int model_members = 1;
  planning::EnsembleMode ensemble_mode = planning::EnsembleMode::kMean;
  // The learned-model controller: a sampling planner of the registry and its settings (bounds and
  // seed are set per run).
  std::string planner = planning::kDefaultPlanner;
  planning::MpcSettings mpc = planning::tuned_mpc_settings(planning::kDefaultPlanner);
  // The live stack's command delay: the action decided at t takes effect command_delay later
  // (mocap frame -> radio bytes, p50 17-24 ms measured over DDS, docs/planner.md); the
  // "latency" experiment uses a full step (command_latency) instead.
  double command_delay = 0.025;  // [s]
  bool command_latency = false;  // a full step of delay in every experiment
  // Executed-path scoring: the paper's scoring scripts use (30, 10, 5) for every path.
  planning::CostWeights scoring{30.0, 10.0, 5.0};
  // fig5: speed levels [rev/s]: MPC samples each side in [v - speed_band, v + speed_band] and
  // the differential drive runs at nominal v within the same bounds (both within [2, 9]).
  std::vector<double> speed_levels{3.5, 5.0, 6.5, 8.0};
  double speed_band = 1.5;
  // Steps per run by path (the paper's runs: about 80 straight, 130-160 left / right, 150-160
  // zigzag).
  int steps_straight = 80, steps_left = 150, steps_right = 150, steps_zigzag = 160;
  double start_jitter = 0.2;      // [m] start position uniform within +/- this
  double start_yaw_jitter = 0.2;  // [rad]
  std::uint64_t seed = 1;
  int threads = 2;        // collection and run workers (results do not depend on it)
  int train_threads = 2;  // threads of each training (results depend on it, bit for bit)
  // A smoke configuration keeps every experiment and cell kind but shrinks runs, data and
  // training (used by CI): see smoke_settings().
  bool smoke = false;
};

// The CI smoke configuration: 2 runs per cell, 12 rollouts of 30 steps per terrain, 3 epochs,
// two speed levels, N = 64, runs of 25-30 steps.
SuiteSettings smoke_settings();

// A controller of a cell: the differential drive, or the MPC with one of the suite's models.
struct Method {
  std::string id;     // "diff", or a model id ("carpet200", "joint", "onehot", ...)
  std::string label;  // for tables ("differential drive", "trained on carpet", ...)
  // The MPC: "" = the suite's planner (SuiteSettings::planner / mpc); "paper-rs" = the paper's
  // random shooting (N 500, H 5 free after the action in flight, the paper's heading term).
  std::string planner;
};

// The paper's random-shooting MPC as the suite runs it for the "planners" experiment.
planning::MpcSettings paper_random_shooting();

struct CellSpec {
  std::string experiment;  // fig5, table1, table2, fig7
  sim::Terrain terrain = sim::Terrain::kCarpet;
  planning::PathKind path = planning::PathKind::kStraight;
  Method method;
  double speed = 0.0;  // fig5: the speed level; 0 otherwise (the default bounds 2-9)
  bool mixed = false;  // the run is in mixed_arena() (terrain: the patch the paths start on)
};

// The terrain-patch arena of the "mixed" experiment: 8 x 8 cells of 1 m over the suite's 8 m
// arena, carpet, styrofoam, turf and gravel in diagonal stripes (cell (ix, iy) has terrain
// number (ix + iy) mod 4 of that list), so every path crosses a terrain boundary about every
// metre and the camera sees the next patch before the robot reaches it.
sim::ArenaSettings mixed_arena();

struct RunOutcome {
  double cost = 0.0;        // the paper's Eqn. 1 on the executed path, mean per point
  double mean_speed = 0.0;  // [m/s] mean planar speed over the run
  int steps = 0;
  bool finished = false;
  bool left_arena = false;
  bool diverged = false;
  double planning_ms = 0.0;  // mean per step (wall clock, reported only)
  std::vector<planning::Pose2> trajectory;
};

struct CellResult {
  CellSpec spec;
  std::vector<RunOutcome> runs;
  double mean_cost() const;
  double sd_cost() const;  // population standard deviation
  double mean_speed() const;
  int finished() const;
};

struct ModelInfo {
  std::string id, label, kind;  // kind: plain, onehot, image
  std::int64_t train_samples = 0;
  double validation_loss = 0.0;
  double train_seconds = 0.0;
};

struct SuiteResults {
  SuiteSettings settings;
  std::vector<ModelInfo> models;
  std::vector<CellResult> cells;
  std::map<std::string, double> phase_seconds;  // collect, train, fig5, ... (wall clock)
  std::string machine;                          // filled by the caller (e.g. lscpu model name)
  // Cells of one experiment, in the order they were defined.
  std::vector<const CellResult*> of(const std::string& experiment) const;
  const CellResult* find(const std::string& experiment, sim::Terrain terrain,
                         planning::PathKind path, const std::string& method_id,
                         double speed = 0.0) const;
};

// Progress messages ("collect carpet: 400 rollouts in 12.3 s", ...). May be empty.
using Progress = std::function<void(const std::string&)>;

// Runs the suite. Throws std::invalid_argument for bad settings (unknown experiment, runs < 1,
// data_sizes above what is collected, ...).
SuiteResults run_suite(const SuiteSettings& settings, const Progress& progress = {});

// A method's paired difference to another over the same runs (run k of both cells met the same
// seed, start pose and terrain variation): mean of (cost_a - cost_b) with a percentile bootstrap
// 95% interval (`resamples` resamples of the run indices, seeded: the same figures every time).
struct PairedDifference {
  int runs = 0;
  double mean_a = 0.0, mean_b = 0.0;
  double mean = 0.0;                                                       // mean_a - mean_b
  double lo = 0.0, hi = 0.0;                                               // 95% interval of mean
  double relative() const { return mean_b != 0.0 ? mean / mean_b : 0.0; }  // mean / mean_b
};
// Throws std::invalid_argument if the cells have different run counts or none.
PairedDifference paired_difference(const CellResult& a, const CellResult& b, int resamples = 2000,
                                   std::uint64_t seed = 1);
// The same over several cell pairs at once: the difference of the means over all pairs (each cell
// weighs the same), its runs resampled within each pair.
PairedDifference paired_difference(
    const std::vector<std::pair<const CellResult*, const CellResult*>>& pairs, int resamples = 2000,
    std::uint64_t seed = 1);

// The paper's real-robot numbers for a cell, if the paper reports one (method.md "Results").
std::optional<double> paper_cost(const CellSpec& spec);

// Writes report.md (tables, ours beside the paper's), results.csv (one row per run) and the PNG
// figures into `dir` (created). Returns the files written.
std::vector<std::string> write_report(const SuiteResults& results, const std::string& dir);

// The cells of the suite for the given settings (exposed for tests and --list).
std::vector<CellSpec> suite_cells(const SuiteSettings& settings);

}  // namespace roachlab::experiments
