#include "roachlab/experiments/suite.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "roachlab/core/splitmix64.hpp"
#include "roachlab/data/collection.hpp"
#include "roachlab/data/dataset.hpp"
#include "roachlab/data/model_kinds.hpp"
#include "roachlab/data/training_data.hpp"
#include "roachlab/learning/ensemble.hpp"
#include "roachlab/learning/training.hpp"
#include "roachlab/planning/baselines.hpp"
#include "roachlab/planning/motion_model.hpp"
#include "roachlab/planning/mpc.hpp"
#include "roachlab/planning/registry.hpp"
#include "roachlab/planning/runner.hpp"
#include "roachlab/twin/terrain_camera.hpp"
#include "roachlab/vision/pipeline.hpp"

namespace roachlab::experiments {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::uint64_t mix(std::uint64_t x) {
  return core::splitmix64(x);
}

std::uint64_t hash_string(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (const unsigned char c : s)
    h = (h ^ c) * 1099511628211ull;
  return h;
}

const sim::Terrain kTerrains[] = {sim::Terrain::kCarpet, sim::Terrain::kStyrofoam,
                                  sim::Terrain::kGravel, sim::Terrain::kTurf};
const planning::PathKind kPaths[] = {planning::PathKind::kStraight, planning::PathKind::kLeft,
                                     planning::PathKind::kRight, planning::PathKind::kZigzag};

std::string tname(sim::Terrain t) {
  return sim::terrain_name(t);
}

std::string size_id(sim::Terrain t, int rollouts) {
  return tname(t) + std::to_string(rollouts);
}

bool wants(const SuiteSettings& s, const std::string& experiment) {
  return std::find(s.experiments.begin(), s.experiments.end(), experiment) != s.experiments.end();
}

void validate(const SuiteSettings& s) {
  static const std::set<std::string> known{"fig5",     "table1",  "table2", "fig7",
                                           "planners", "latency", "mixed"};
  const char* names = "fig5, table1, table2, fig7, planners, latency, mixed";
  if (s.experiments.empty())
    throw std::invalid_argument(std::string("no experiment chosen (") + names + ")");
  for (const auto& e : s.experiments)
    if (!known.count(e))
      throw std::invalid_argument("unknown experiment '" + e + "' (" + names + ")");
  if (!(s.command_delay >= 0.0 && s.command_delay < 0.1))
    throw std::invalid_argument("command_delay must be in [0, 0.1) s");
  for (double w : {s.scoring.fp, s.scoring.ff, s.scoring.fh})
    if (!(w >= 0.0) || !std::isfinite(w))
      throw std::invalid_argument("scoring weights must be finite and >= 0");
  if (s.runs < 1)
    throw std::invalid_argument("runs must be at least 1");
  if (s.rollouts_per_terrain < 2)
    throw std::invalid_argument("rollouts_per_terrain must be at least 2");
  if (s.rollout_steps < 2)
    throw std::invalid_argument("rollout_steps must be at least 2");
  if (s.epochs < 1)
    throw std::invalid_argument("epochs must be at least 1");
  if (s.model_rollout_steps < 1 || s.model_rollout_steps > s.rollout_steps - 1)
    throw std::invalid_argument("model_rollout_steps must be in [1, rollout_steps - 1]");
  if (s.patience < 0)
    throw std::invalid_argument("patience must be >= 0");
  if (s.model_members < 1 || s.model_members > learning::kMaxMembers)
    throw std::invalid_argument("model_members must be in [1, " +
                                std::to_string(learning::kMaxMembers) + "]");
  if (s.threads < 1 || s.train_threads < 1)
    throw std::invalid_argument("threads and train_threads must be at least 1");
  if (!planning::is_sampling_planner(s.planner))
    throw std::invalid_argument("planner must be a sampling planner (rs, cem, mppi), not '" +
                                s.planner + "'");
  (void)planning::make_sampler(s.planner, s.mpc);  // throws for bad MPC settings
  if (wants(s, "table1")) {
    if (s.data_sizes.empty())
      throw std::invalid_argument("table1 needs data_sizes");
    for (int n : s.data_sizes)
      if (n < 2)
        throw std::invalid_argument("data_sizes must be at least 2 rollouts each");
  }
  if (wants(s, "fig5")) {
    if (s.speed_levels.empty())
      throw std::invalid_argument("fig5 needs speed_levels");
    for (double v : s.speed_levels)
      if (!(v - s.speed_band >= 0.5) || !(v + s.speed_band <= 15.0))
        throw std::invalid_argument("speed level " + std::to_string(v) +
                                    " +/- speed_band leaves [0.5, 15] rev/s");
  }
  for (int n : {s.steps_straight, s.steps_left, s.steps_right, s.steps_zigzag})
    if (n < 1)
      throw std::invalid_argument("steps per path must be at least 1");
}

int steps_for(const SuiteSettings& s, planning::PathKind p) {
  switch (p) {
    case planning::PathKind::kStraight:
      return s.steps_straight;
    case planning::PathKind::kLeft:
      return s.steps_left;
    case planning::PathKind::kRight:
      return s.steps_right;
    default:
      return s.steps_zigzag;
  }
}

// Start pose for a path so that what a run covers stays inside the 8 m arena (centre 0, 0):
// the paths head +x from the start; left goes up, right down, zigzag stays near its axis.
sim::StartState nominal_start(planning::PathKind p) {
  switch (p) {
    case planning::PathKind::kStraight:
      return {-2.5, 0.0, 0.0};
    case planning::PathKind::kLeft:
      return {-1.5, -2.5, 0.0};
    case planning::PathKind::kRight:
      return {-1.5, 2.0, 0.0};
    default:
      return {-2.0, -0.5, 0.0};
  }
}

constexpr double kArenaSize = 8.0;  // [m] square, centred on the origin

// ------------------------------------------------------------------------------ models
struct SuiteModel {
  ModelInfo info;
  std::unique_ptr<learning::Ensemble> model;  // one member unless SuiteSettings::model_members
  data::Conditioning conditioning = data::Conditioning::kNone;
};

struct Prepared {
  std::map<std::string, SuiteModel> models;
  vision::VisionSettings vision;  // fitted; empty extractor when no image model
  bool have_vision = false;
};

// The models each experiment needs, as (id -> recipe).
struct Recipe {
  std::string label, kind;             // kind: plain, onehot, image
  std::vector<sim::Terrain> terrains;  // data of these terrains
  int rollouts = 0;                    // per terrain: the first `rollouts` collected
};

std::map<std::string, Recipe> recipes(const SuiteSettings& s) {
  std::map<std::string, Recipe> r;
  const int R = s.rollouts_per_terrain;
  const sim::Terrain C = sim::Terrain::kCarpet, S = sim::Terrain::kStyrofoam;
  auto plain = [&](sim::Terrain t, int n, const std::string& label) {
    r[size_id(t, n)] = {label, "plain", {t}, n};
  };
  if (wants(s, "fig5"))
    plain(C, R, "trained on carpet");
  if (wants(s, "table1"))
    for (int n : s.data_sizes)
      plain(C, n, std::to_string(n) + " carpet rollouts");
  if (wants(s, "table2")) {
    plain(C, R, "trained on carpet");
    plain(S, R, "trained on styrofoam");
    r["carpet+styrofoam"] = {"trained on both", "plain", {C, S}, R};
  }
  if (wants(s, "fig7")) {
    for (sim::Terrain t : kTerrains)
      plain(t, R, "trained on " + tname(t));
    const std::vector<sim::Terrain> all(std::begin(kTerrains), std::end(kTerrains));
    r["joint"] = {"naive joint model", "plain", all, R};
    r["onehot"] = {"one-hot model", "onehot", all, R};
    r["image"] = {"image-conditioned model", "image", all, R};
  }
  if (wants(s, "planners") || wants(s, "latency")) {
    const std::vector<sim::Terrain> all(std::begin(kTerrains), std::end(kTerrains));
    r["joint"] = {"naive joint model", "plain", all, R};
  }
  if (wants(s, "mixed")) {
    const std::vector<sim::Terrain> all(std::begin(kTerrains), std::end(kTerrains));
    r["joint"] = {"naive joint model", "plain", all, R};
    r["onehot"] = {"one-hot model", "onehot", all, R};
    r["image"] = {"image-conditioned model", "image", all, R};
  }
  return r;
}

twin::CameraSettings camera_config() {
  return twin::CameraSettings{};
}

Prepared prepare(const SuiteSettings& s, SuiteResults& out, const Progress& progress) {
  Prepared prep;
  const auto rec = recipes(s);
  // Rollouts needed per terrain, and whether image features are needed.
  std::map<sim::Terrain, int> needed;
  bool need_images = false;
  for (const auto& [id, r] : rec) {
    for (sim::Terrain t : r.terrains)
      needed[t] = std::max(needed[t], r.rollouts);
    need_images = need_images || r.kind == "image";
  }
  // ---- collection: one data set per terrain, raw image descriptors per rollout
  auto t0 = Clock::now();
  std::map<sim::Terrain, data::Dataset> per_terrain;
  std::map<std::int32_t, std::vector<float>> raw_of_rollout;
  vision::VisionSettings vision_config = vision::default_config("texture");
  for (const auto& [terrain, n] : needed) {
    const auto tc = Clock::now();
    data::CollectionSettings cs;
    cs.sim.arena = sim::ArenaSettings::uniform(terrain, kArenaSize);
    cs.rollouts = static_cast<std::size_t>(n);
    cs.steps = s.rollout_steps;
    cs.seed = mix(s.seed ^ (0xC011EC7ull + static_cast<std::uint64_t>(terrain)));
    cs.first_rollout_id = static_cast<std::int32_t>(terrain) * 1000000;
    cs.threads = s.threads;
    std::vector<std::unique_ptr<twin::TerrainCamera>> cameras(static_cast<std::size_t>(s.threads));
    std::vector<std::unique_ptr<vision::FeaturePipeline>> pipelines(
        static_cast<std::size_t>(s.threads));
    if (need_images) {
      // The raw descriptor of the start image rides along as the rollout's features until the
      // normalisation is fitted on all of them (below).
      cs.feature_dim = vision::FeaturePipeline(vision_config).raw_dim();
      cs.feature_extractor = "raw";
      cs.features = [&, terrain](const data::RolloutStart& r) {
        auto& cam = cameras[static_cast<std::size_t>(r.thread)];
        auto& pipe = pipelines[static_cast<std::size_t>(r.thread)];
        if (!cam)
          cam = std::make_unique<twin::TerrainCamera>(
              sim::ArenaSettings::uniform(terrain, kArenaSize), camera_config());
        if (!pipe)
          pipe = std::make_unique<vision::FeaturePipeline>(vision_config);
        const cv::Mat img =
            cam->render(r.simulator->ground_truth(), mix(static_cast<std::uint64_t>(r.rollout_id)));
        std::vector<float> raw;
        pipe->extract_raw(img, raw);
        return raw;
      };
    }
    data::CollectionReport report;
    per_terrain[terrain] = data::collect(cs, &report);
    if (progress) {
      std::ostringstream m;
      m << "collect " << tname(terrain) << ": " << report.rollouts << " rollouts ("
        << report.diverged_rollouts << " diverged), " << per_terrain[terrain].size() << " rows, "
        << since(tc) << " s";
      progress(m.str());
    }
  }
  // ---- features: fit the normalisation on every collected start image, then give each rollout
  // its start image's features (the paper: the image at the start of a rollout for all steps).
  int feature_dim = 0;
  if (need_images) {
    std::vector<std::vector<float>> raw;
    for (const auto& [terrain, ds] : per_terrain)
      for (const data::RolloutRange& rr : data::rollout_ranges(ds)) {
        const float* f = ds.features_of(rr.begin);
        raw_of_rollout[rr.id].assign(f, f + ds.info.feature_dim);
        raw.push_back(raw_of_rollout[rr.id]);
      }
    vision::FeaturePipeline pipe(vision_config);
    pipe.fit_normalisation_raw(raw);
    prep.vision = pipe.config();
    prep.have_vision = true;
    feature_dim = pipe.output_dim();
    for (auto& [terrain, ds] : per_terrain) {
      data::set_rollout_features(ds, feature_dim, pipe.label(),
                                 [&](std::int32_t rollout, std::int32_t) {
                                   std::vector<float> f;
                                   pipe.features_from_raw(raw_of_rollout.at(rollout), f);
                                   return f;
                                 });
    }
  }
  out.phase_seconds["collect"] = since(t0);
  // ---- training
  t0 = Clock::now();
  for (const auto& [id, r] : rec) {
    std::vector<data::Dataset> parts;
    for (sim::Terrain t : r.terrains) {
      const data::Dataset& all = per_terrain.at(t);
      std::vector<std::int32_t> ids = data::rollout_ids(all);
      if (static_cast<int>(ids.size()) > r.rollouts)
        ids.resize(static_cast<std::size_t>(r.rollouts));
      parts.push_back(data::select_rollouts(all, ids));
    }
    std::vector<const data::Dataset*> ptrs;
    for (const auto& p : parts)
      ptrs.push_back(&p);
    const data::Dataset joined = data::concat_datasets(ptrs);
    SuiteModel m;
    const data::ModelKindEntry& kind = data::model_kind(r.kind);
    m.conditioning = kind.conditioning;
    std::vector<std::unique_ptr<learning::DynamicsModel>> members;
    for (int k = 0; k < s.model_members; ++k)  // member 0 is the single model of before
      members.push_back(kind.create(joined.info,
                                    mix(s.seed ^ hash_string(id)) + static_cast<std::uint64_t>(k),
                                    s.model_frame));
    m.model = std::make_unique<learning::Ensemble>(std::move(members));
    const learning::TrainingData td = data::to_training_data(joined, m.conditioning);
    learning::TrainSettings ts;
    ts.epochs = s.epochs;
    ts.rollout_steps = s.model_rollout_steps;
    ts.patience = s.patience;
    ts.keep_best_epoch = s.keep_best_epoch;
    ts.seed = mix(s.seed + hash_string(id));
    ts.threads = s.train_threads;
    learning::TrainResult tr;
    double validation = 0.0, seconds = 0.0;
    if (s.model_members == 1) {
      tr = learning::train(m.model->member(0), td, ts);
      validation = tr.final_validation_loss();
      seconds = tr.seconds;
    } else {
      const learning::EnsembleTrainResult er =
          learning::train_ensemble(*m.model, td, ts, /*bootstrap=*/false);
      tr = er.members.front();
      for (const auto& mr : er.members)
        validation += mr.final_validation_loss() / static_cast<double>(er.members.size());
      seconds = er.seconds;
    }
    m.info = {id,         r.label, r.kind, static_cast<std::int64_t>(tr.train_samples),
              validation, seconds};
    if (progress) {
      std::ostringstream msg;
      msg << "train " << id << " (" << r.kind << "): " << tr.train_samples
          << " samples, validation loss " << tr.final_validation_loss() << ", " << tr.seconds
          << " s";
      progress(msg.str());
    }
    out.models.push_back(m.info);
    prep.models.emplace(id, std::move(m));
  }
  out.phase_seconds["train"] = since(t0);
  return prep;
}

// ------------------------------------------------------------------------------ runs
struct Worker {
  std::map<sim::Terrain, std::unique_ptr<twin::TerrainCamera>> cameras;
  std::unique_ptr<twin::TerrainCamera> mixed_camera;  // over mixed_arena()
  std::unique_ptr<vision::FeaturePipeline> pipeline;
};

RunOutcome run_one(const SuiteSettings& s, const Prepared& prep, const CellSpec& cell, int run,
                   Worker& worker) {
  // Same seed, start pose and terrain variation for every method of a (terrain, path, run):
  // the methods of one table meet the same conditions.
  const std::uint64_t key = mix(s.seed ^ mix(static_cast<std::uint64_t>(cell.terrain) * 131 +
                                             static_cast<std::uint64_t>(cell.path) * 7 +
                                             static_cast<std::uint64_t>(run) * 100003));
  planning::SplitMix64 rng(key);
  sim::StartState start = nominal_start(cell.path);
  start.x += rng.uniform(-s.start_jitter, s.start_jitter);
  start.y += rng.uniform(-s.start_jitter, s.start_jitter);
  start.yaw += rng.uniform(-s.start_yaw_jitter, s.start_yaw_jitter);

  sim::SimSettings sc;
  sc.arena = cell.mixed ? mixed_arena() : sim::ArenaSettings::uniform(cell.terrain, kArenaSize);
  sim::Simulator simulator(sc);

  planning::RunSettings rs;
  rs.start = start;
  rs.sim_seed = key;
  rs.max_steps = steps_for(s, cell.path);
  rs.command_latency = s.command_latency || cell.experiment == "latency";
  rs.command_delay = s.command_delay;
  rs.arena = planning::arena_bounds(sc.arena);
  rs.arena_margin = 0.1;
  const planning::Task task = planning::make_task(cell.path, planning::to_pose(start));

  planning::ActionBounds bounds{};
  if (cell.speed > 0) {
    bounds.min = cell.speed - s.speed_band;
    bounds.max = cell.speed + s.speed_band;
  }
  std::unique_ptr<planning::Controller> controller;
  if (cell.method.id == "diff") {
    planning::DifferentialDriveSettings dd;
    if (cell.speed > 0)
      dd.nominal = cell.speed;
    dd.left = dd.right = bounds;
    controller = std::make_unique<planning::DifferentialDrive>(dd);
  } else {
    // "joint@paper-rs": model "joint" under another planner.
    const auto it = prep.models.find(cell.method.id.substr(0, cell.method.id.find('@')));
    if (it == prep.models.end())
      throw std::logic_error("no model '" + cell.method.id + "'");
    const SuiteModel& m = it->second;
    if (m.conditioning == data::Conditioning::kOneHot) {
      rs.conditioning = learning::Vector::Zero(m.model->front().conditioning_dim());
      rs.conditioning(static_cast<int>(cell.terrain)) = 1.0F;
      if (cell.mixed) {
        // The terrain under the robot at each decision (the twin's label; in the lab the
        // vision service's terrain class).
        rs.update_conditioning = [](const sim::Simulator& sim, int, learning::Vector& c) {
          c.setZero();
          c(static_cast<int>(sim.ground_truth().terrain)) = 1.0F;
        };
      }
    } else if (m.conditioning == data::Conditioning::kFeatures && cell.mixed) {
      // The camera's view at every decision, through the fitted pipeline: what the live planner
      // gets from the vision-feature service while the terrain changes under and ahead of it.
      if (!worker.mixed_camera)
        worker.mixed_camera = std::make_unique<twin::TerrainCamera>(sc.arena, camera_config());
      if (!worker.pipeline)
        worker.pipeline = std::make_unique<vision::FeaturePipeline>(prep.vision);
      twin::TerrainCamera* cam = worker.mixed_camera.get();
      vision::FeaturePipeline* pipe = worker.pipeline.get();
      rs.conditioning = learning::Vector::Zero(m.model->front().conditioning_dim());
      rs.update_conditioning = [cam, pipe, key](const sim::Simulator& sim, int step,
                                                learning::Vector& c) {
        const std::vector<float> f = pipe->features(
            cam->render(sim.ground_truth(), mix(key + 17 + static_cast<std::uint64_t>(step))));
        c = Eigen::Map<const learning::Vector>(f.data(), static_cast<int>(f.size()));
      };
    } else if (m.conditioning == data::Conditioning::kFeatures) {
      // The camera image at the start pose (as in training), through the fitted pipeline.
      simulator.reset(rs.sim_seed, rs.start);
      auto& cam = worker.cameras[cell.terrain];
      if (!cam)
        cam = std::make_unique<twin::TerrainCamera>(sc.arena, camera_config());
      if (!worker.pipeline)
        worker.pipeline = std::make_unique<vision::FeaturePipeline>(prep.vision);
      const std::vector<float> f =
          worker.pipeline->features(cam->render(simulator.ground_truth(), mix(key + 17)));
      rs.conditioning = Eigen::Map<const learning::Vector>(f.data(), static_cast<int>(f.size()));
    }
    planning::ControllerSettings cc;
    const bool paper = cell.method.planner == "paper-rs";
    cc.mpc = paper ? paper_random_shooting() : s.mpc;
    if (s.smoke)
      cc.mpc.samples = std::min(cc.mpc.samples, s.mpc.samples);
    cc.mpc.left = cc.mpc.right = bounds;
    cc.mpc.seed = key;
    cc.ensemble = m.model.get();
    cc.ensemble_mode = s.ensemble_mode;
    controller = planning::make_controller(paper ? "rs" : s.planner, cc);
  }
  const planning::RunResult res = planning::run_closed_loop(simulator, *controller, task, rs);
  RunOutcome o;
  // Planned with the path's weights, scored with the paper's scoring weights.
  o.cost = planning::executed_path_cost(task.path, res.trajectory, s.scoring).mean();
  o.steps = res.steps;
  o.finished = res.finished;
  o.left_arena = res.left_arena;
  o.diverged = res.diverged;
  o.trajectory = res.trajectory;
  double dist = 0.0;
  for (std::size_t i = 1; i < res.trajectory.size(); ++i)
    dist += std::hypot(res.trajectory[i].x - res.trajectory[i - 1].x,
                       res.trajectory[i].y - res.trajectory[i - 1].y);
  o.mean_speed = res.steps > 0 ? dist / (res.steps * rs.control_period) : 0.0;
  double plan = 0.0;
  for (double p : res.planning_seconds)
    plan += p;
  o.planning_ms = res.planning_seconds.empty()
                      ? 0.0
                      : 1e3 * plan / static_cast<double>(res.planning_seconds.size());
  return o;
}

}  // namespace

// ------------------------------------------------------------------------------ public
SuiteSettings smoke_settings() {
  SuiteSettings s;
  s.smoke = true;
  s.runs = 2;
  s.rollouts_per_terrain = 12;
  s.data_sizes = {6, 12, 24};
  s.rollout_steps = 30;
  s.epochs = 3;
  s.mpc.samples = std::min(s.mpc.samples, 64);
  s.mpc.cem.elites = std::min(s.mpc.cem.elites, s.mpc.samples);
  s.speed_levels = {4.0, 7.0};
  s.steps_straight = 25;
  s.steps_left = s.steps_right = s.steps_zigzag = 30;
  return s;
}

double CellResult::mean_cost() const {
  double sum = 0;
  for (const auto& r : runs)
    sum += r.cost;
  return runs.empty() ? 0.0 : sum / static_cast<double>(runs.size());
}

double CellResult::sd_cost() const {
  if (runs.empty())
    return 0.0;
  const double m = mean_cost();
  double sum = 0;
  for (const auto& r : runs)
    sum += (r.cost - m) * (r.cost - m);
  return std::sqrt(sum / static_cast<double>(runs.size()));
}

double CellResult::mean_speed() const {
  double sum = 0;
  for (const auto& r : runs)
    sum += r.mean_speed;
  return runs.empty() ? 0.0 : sum / static_cast<double>(runs.size());
}

int CellResult::finished() const {
  int n = 0;
  for (const auto& r : runs)
    n += r.finished ? 1 : 0;
  return n;
}

std::vector<const CellResult*> SuiteResults::of(const std::string& experiment) const {
  std::vector<const CellResult*> v;
  for (const auto& c : cells)
    if (c.spec.experiment == experiment)
      v.push_back(&c);
  return v;
}

const CellResult* SuiteResults::find(const std::string& experiment, sim::Terrain terrain,
                                     planning::PathKind path, const std::string& method_id,
                                     double speed) const {
  for (const auto& c : cells)
    if (c.spec.experiment == experiment && c.spec.terrain == terrain && c.spec.path == path &&
        c.spec.method.id == method_id && std::abs(c.spec.speed - speed) < 1e-9)
      return &c;
  return nullptr;
}

std::vector<CellSpec> suite_cells(const SuiteSettings& s) {
  validate(s);
  std::vector<CellSpec> cells;
  const auto rec = recipes(s);
  auto method = [&](const std::string& id) {
    return id == "diff" ? Method{"diff", "differential drive", ""}
                        : Method{id, rec.at(id).label, ""};
  };
  const sim::Terrain C = sim::Terrain::kCarpet, S = sim::Terrain::kStyrofoam;
  const int R = s.rollouts_per_terrain;
  if (wants(s, "fig5"))
    for (planning::PathKind p : {planning::PathKind::kStraight, planning::PathKind::kLeft})
      for (double v : s.speed_levels)
        for (const std::string& id : {std::string("diff"), size_id(C, R)})
          cells.push_back({"fig5", C, p, method(id), v});
  if (wants(s, "table1"))
    for (planning::PathKind p :
         {planning::PathKind::kStraight, planning::PathKind::kLeft, planning::PathKind::kRight})
      for (int n : s.data_sizes)
        cells.push_back({"table1", C, p, method(size_id(C, n)), 0.0});
  if (wants(s, "table2"))
    for (sim::Terrain t : {C, S})
      for (const std::string& id :
           {std::string("diff"), size_id(C, R), size_id(S, R), std::string("carpet+styrofoam")})
        cells.push_back({"table2", t, planning::PathKind::kStraight, method(id), 0.0});
  if (wants(s, "fig7"))
    for (sim::Terrain t : kTerrains)
      for (planning::PathKind p : kPaths)
        for (const std::string& id : {std::string("diff"), std::string("joint"), size_id(t, R),
                                      std::string("onehot"), std::string("image")})
          cells.push_back({"fig7", t, p, method(id), 0.0});
  if (wants(s, "planners"))
    for (sim::Terrain t : kTerrains)
      for (planning::PathKind p : kPaths)
        cells.push_back(
            {"planners", t, p,
             Method{"joint@paper-rs", "naive joint model, the paper's random shooting", "paper-rs"},
             0.0});
  if (wants(s, "latency"))
    for (sim::Terrain t : kTerrains)
      for (planning::PathKind p : {planning::PathKind::kStraight, planning::PathKind::kLeft})
        for (const std::string& id : {std::string("diff"), std::string("joint")})
          cells.push_back({"latency", t, p, method(id), 0.0});
  if (wants(s, "mixed")) {
    const sim::ArenaSettings arena = mixed_arena();
    for (planning::PathKind p :
         {planning::PathKind::kStraight, planning::PathKind::kLeft, planning::PathKind::kRight}) {
      const sim::StartState st = nominal_start(p);
      for (const std::string& id :
           {std::string("diff"), std::string("joint"), std::string("onehot"), std::string("image")})
        cells.push_back({"mixed", arena.terrain_at(st.x, st.y), p, method(id), 0.0, true});
    }
  }
  return cells;
}

sim::ArenaSettings mixed_arena() {
  const sim::Terrain order[] = {sim::Terrain::kCarpet, sim::Terrain::kStyrofoam,
                                sim::Terrain::kTurf, sim::Terrain::kGravel};
  constexpr int n = 8;
  std::vector<sim::Terrain> cells(static_cast<std::size_t>(n * n));
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix)
      cells[static_cast<std::size_t>(iy * n + ix)] = order[(ix + iy) % 4];
  return sim::ArenaSettings::patches(n, n, kArenaSize / n, std::move(cells));
}

SuiteResults run_suite(const SuiteSettings& settings, const Progress& progress) {
  SuiteResults out;
  out.settings = settings;
  const std::vector<CellSpec> specs = suite_cells(settings);
  const Prepared prep = prepare(settings, out, progress);

  for (const auto& spec : specs) {
    CellResult c;
    c.spec = spec;
    c.runs.resize(static_cast<std::size_t>(settings.runs));
    out.cells.push_back(std::move(c));
  }
  // Jobs in cell order; the workers pull the next one. Each job writes only its own slot.
  const std::size_t jobs = out.cells.size() * static_cast<std::size_t>(settings.runs);
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  std::map<std::string, double> busy;  // per experiment, summed run wall time
  std::mutex busy_mutex;
  const auto t0 = Clock::now();
  auto work = [&] {
    Worker worker;
    for (;;) {
      const std::size_t j = next.fetch_add(1);
      if (j >= jobs)
        return;
      {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error)
          return;
      }
      CellResult& cell = out.cells[j / static_cast<std::size_t>(settings.runs)];
      const int run = static_cast<int>(j % static_cast<std::size_t>(settings.runs));
      try {
        const auto tr = Clock::now();
        cell.runs[static_cast<std::size_t>(run)] = run_one(settings, prep, cell.spec, run, worker);
        std::lock_guard<std::mutex> lock(busy_mutex);
        busy[cell.spec.experiment] += since(tr);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error)
          error = std::current_exception();
        return;
      }
      const std::size_t d = done.fetch_add(1) + 1;
      if (progress && (d % 100 == 0 || d == jobs)) {
        std::ostringstream m;
        m << "runs: " << d << " / " << jobs << " (" << since(t0) << " s)";
        std::lock_guard<std::mutex> lock(busy_mutex);
        progress(m.str());
      }
    }
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < settings.threads; ++i)
    pool.emplace_back(work);
  for (auto& t : pool)
    t.join();
  if (error)
    std::rethrow_exception(error);
  out.phase_seconds["runs"] = since(t0);
  for (const auto& [e, sec] : busy)
    out.phase_seconds["runs:" + e + " (thread-seconds)"] = sec;
  return out;
}

planning::MpcSettings paper_random_shooting() {
  // compute_action.py: N 500, H = 5 free actions after the one in flight, the paper's heading
  // term, no smoothness or terminal terms.
  planning::MpcSettings ms;
  ms.samples = 500;
  ms.horizon = 5;
  ms.fix_first_action = true;
  return ms;
}

namespace {

double mean_of(const std::vector<RunOutcome>& runs) {
  double sum = 0.0;
  for (const auto& r : runs)
    sum += r.cost;
  return sum / static_cast<double>(runs.size());
}

}  // namespace

PairedDifference paired_difference(
    const std::vector<std::pair<const CellResult*, const CellResult*>>& pairs, int resamples,
    std::uint64_t seed) {
  if (pairs.empty() || resamples < 10)
    throw std::invalid_argument("paired difference: no cells, or fewer than 10 resamples");
  PairedDifference d;
  std::vector<std::vector<double>> diffs;
  for (const auto& [a, b] : pairs) {
    if (a == nullptr || b == nullptr || a->runs.empty() || a->runs.size() != b->runs.size())
      throw std::invalid_argument("paired difference: cells with different (or no) runs");
    std::vector<double> dk;
    for (std::size_t k = 0; k < a->runs.size(); ++k)
      dk.push_back(a->runs[k].cost - b->runs[k].cost);
    diffs.push_back(std::move(dk));
    d.mean_a += mean_of(a->runs) / static_cast<double>(pairs.size());
    d.mean_b += mean_of(b->runs) / static_cast<double>(pairs.size());
    d.runs += static_cast<int>(a->runs.size());
  }
  d.mean = d.mean_a - d.mean_b;
  planning::SplitMix64 rng(mix(seed ^ 0xB007ull));
  std::vector<double> boot(static_cast<std::size_t>(resamples));
  for (double& v : boot) {
    double total = 0.0;
    for (const auto& dk : diffs) {
      double sum = 0.0;
      for (std::size_t k = 0; k < dk.size(); ++k)
        sum += dk[static_cast<std::size_t>(rng.next() % dk.size())];
      total += sum / static_cast<double>(dk.size());
    }
    v = total / static_cast<double>(diffs.size());
  }
  std::sort(boot.begin(), boot.end());
  const auto at = [&](double q) {
    return boot[static_cast<std::size_t>(std::lround(q * (resamples - 1)))];
  };
  d.lo = at(0.025);
  d.hi = at(0.975);
  return d;
}

PairedDifference paired_difference(const CellResult& a, const CellResult& b, int resamples,
                                   std::uint64_t seed) {
  return paired_difference({{&a, &b}}, resamples, seed);
}

std::optional<double> paper_cost(const CellSpec& spec) {
  using planning::PathKind;
  if (spec.experiment == "table1") {
    // method.md: 50 rollouts 14.4 / 16.6 / 29.4; 200: 10.3 / 13.6 / 17.1; 400: 10.8 / 11.3 / 11.5.
    static const std::map<std::string, std::array<double, 3>> t{{"carpet50", {14.4, 16.6, 29.4}},
                                                                {"carpet200", {10.3, 13.6, 17.1}},
                                                                {"carpet400", {10.8, 11.3, 11.5}}};
    const auto it = t.find(spec.method.id);
    if (it == t.end())
      return std::nullopt;
    const int col = spec.path == PathKind::kStraight ? 0 : spec.path == PathKind::kLeft ? 1 : 2;
    if (spec.path == PathKind::kZigzag)
      return std::nullopt;
    return it->second[static_cast<std::size_t>(col)];
  }
  if (spec.experiment == "table2" && spec.path == PathKind::kStraight) {
    // Straight line, carpet / styrofoam: differential drive 13.85 / 15.45; carpet 5.69 / 18.62;
    // styrofoam 22.25 / 8.15; both 7.52 / 15.76.
    const bool carpet = spec.terrain == sim::Terrain::kCarpet;
    if (spec.terrain != sim::Terrain::kCarpet && spec.terrain != sim::Terrain::kStyrofoam)
      return std::nullopt;
    const std::string& id = spec.method.id;
    if (id == "diff")
      return carpet ? 13.85 : 15.45;
    if (id.rfind("carpet", 0) == 0 && id != "carpet+styrofoam")
      return carpet ? 5.69 : 18.62;
    if (id.rfind("styrofoam", 0) == 0)
      return carpet ? 22.25 : 8.15;
    if (id == "carpet+styrofoam")
      return carpet ? 7.52 : 15.76;
  }
  return std::nullopt;
}

}  // namespace roachlab::experiments
