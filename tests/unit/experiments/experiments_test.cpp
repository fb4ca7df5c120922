#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <string>

#include "roachlab/experiments/suite.hpp"
#include "roachlab/plot/plot.hpp"

namespace ex = roachlab::experiments;
namespace rp = roachlab::plot;
namespace fs = std::filesystem;
using roachlab::planning::PathKind;
using roachlab::sim::Terrain;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("roachlab_experiments_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(ExperimentsCells, DefaultSuiteHasEveryCellOfThePaper) {
  const auto cells = ex::suite_cells({});
  int fig5 = 0, t1 = 0, t2 = 0, fig7 = 0, mixed = 0;
  for (const auto& c : cells) {
    fig5 += c.experiment == "fig5";
    t1 += c.experiment == "table1";
    t2 += c.experiment == "table2";
    fig7 += c.experiment == "fig7";
    mixed += c.experiment == "mixed";
    EXPECT_EQ(c.mixed, c.experiment == "mixed");
  }
  EXPECT_EQ(mixed, 3 * 4);     // straight / left / right x diff, joint, one-hot, image
  EXPECT_EQ(fig5, 2 * 4 * 2);  // straight and left, 4 speed levels, MPC and differential drive
  EXPECT_EQ(t1, 3 * 3);        // 3 paths x 50 / 200 / 400 rollouts
  EXPECT_EQ(t2, 2 * 4);        // carpet and styrofoam x 4 controllers
  EXPECT_EQ(fig7, 4 * 4 * 5);  // terrains x paths x methods
  // Fig. 7's per-terrain model is the one trained on that terrain.
  for (const auto& c : cells) {
    if (c.experiment == "fig7" && c.method.id.find("200") != std::string::npos) {
      EXPECT_EQ(c.method.id, std::string(roachlab::sim::terrain_name(c.terrain)) + "200");
    }
  }
}

TEST(ExperimentsMixed, EveryPathCrossesTerrainBoundariesInThePatchArena) {
  const roachlab::sim::ArenaSettings a = ex::mixed_arena();
  ASSERT_NO_THROW(a.validate());
  std::set<roachlab::sim::Terrain> seen(a.cells.begin(), a.cells.end());
  EXPECT_EQ(seen.size(), 4u);
  // Each path has its four methods in the patch arena.
  std::map<roachlab::planning::PathKind, int> per_path;
  for (const auto& c : ex::suite_cells({}))
    if (c.experiment == "mixed")
      ++per_path[c.path];
  EXPECT_EQ(per_path.size(), 3u);
  for (const auto& [path, n] : per_path)
    EXPECT_EQ(n, 4);
  // The straight path of the suite starts at (-2.5, 0) heading +x and covers about 2 m.
  int changes = 0;
  for (double x = -2.5; x < -0.5; x += 0.01)
    changes += a.terrain_at(x + 0.01, 0.0) != a.terrain_at(x, 0.0);
  EXPECT_GE(changes, 2);
}

TEST(ExperimentsCells, BadSettingsAreRejectedWithTheReason) {
  ex::SuiteSettings s;
  s.experiments = {"fig9"};
  try {
    ex::suite_cells(s);
    FAIL() << "fig9 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fig9"), std::string::npos);
  }
  s = {};
  s.runs = 0;
  EXPECT_THROW(ex::suite_cells(s), std::invalid_argument);
  s = {};
  s.speed_levels = {1.0};  // 1 - 1.5 < 0.5 rev/s
  EXPECT_THROW(ex::suite_cells(s), std::invalid_argument);
  s = {};
  s.mpc.horizon = 0;  // no free action
  EXPECT_THROW(ex::suite_cells(s), std::invalid_argument);
  s = {};
  s.planner = "diff";  // the learned-model controller must be a sampling planner
  EXPECT_THROW(ex::suite_cells(s), std::invalid_argument);
  s = {};
  s.mpc.cem.elites = s.mpc.samples + 1;
  s.planner = "cem";
  EXPECT_THROW(ex::suite_cells(s), std::invalid_argument);
  s = {};
  s.model_rollout_steps = 0;
  EXPECT_THROW(ex::suite_cells(s), std::invalid_argument);
  s.model_rollout_steps = s.rollout_steps;  // no chain that long in a rollout
  EXPECT_THROW(ex::suite_cells(s), std::invalid_argument);
  s = {};
  s.patience = -1;
  EXPECT_THROW(ex::suite_cells(s), std::invalid_argument);
  s = {};
  s.model_members = 0;
  EXPECT_THROW(ex::suite_cells(s), std::invalid_argument);
  s.model_members = 65;
  EXPECT_THROW(ex::suite_cells(s), std::invalid_argument);
}

// Table II only, on tiny data (6 rollouts of 20 steps per terrain, 2 epochs, N = 32, 15-step
// runs), one worker: seconds per suite.
namespace {
ex::SuiteSettings tiny_table2() {
  ex::SuiteSettings s = ex::smoke_settings();
  s.experiments = {"table2"};
  s.rollouts_per_terrain = 6;
  s.rollout_steps = 20;
  s.epochs = 2;
  s.mpc.samples = 32;
  s.mpc.cem.elites = 4;
  s.steps_straight = 15;
  s.threads = 1;
  return s;
}
}  // namespace

// --model-members: every model of the suite an ensemble; the runs plan with it (other costs
// than the single models', same for both modes only by chance), and the report says so.
TEST(ExperimentsSuite, EnsembleModelsPlanAndAreReported) {
  // One run per cell and pairs of members: three suites stay well inside the sanitizer
  // build's unit timeout.
  ex::SuiteSettings s = tiny_table2();
  s.runs = 1;
  s.steps_straight = 10;
  const ex::SuiteResults single = ex::run_suite(s);
  s.model_members = 2;
  const ex::SuiteResults mean = ex::run_suite(s);
  s.ensemble_mode = roachlab::planning::EnsembleMode::kPerCandidate;
  const ex::SuiteResults per_candidate = ex::run_suite(s);
  ASSERT_EQ(mean.cells.size(), single.cells.size());
  int differs = 0;
  for (std::size_t i = 0; i < mean.cells.size(); ++i) {
    for (std::size_t k = 0; k < mean.cells[i].runs.size(); ++k) {
      EXPECT_TRUE(std::isfinite(mean.cells[i].runs[k].cost));
      EXPECT_TRUE(std::isfinite(per_candidate.cells[i].runs[k].cost));
      if (mean.cells[i].spec.method.id != "diff")
        differs += mean.cells[i].runs[k].cost != single.cells[i].runs[k].cost ? 1 : 0;
      else  // the baseline does not use a model
        EXPECT_EQ(mean.cells[i].runs[k].cost, single.cells[i].runs[k].cost);
    }
  }
  EXPECT_GT(differs, 0) << "the ensembles planned exactly as the single models";
  const fs::path d = temp_dir("ensemble_report");
  ex::write_report(mean, d.string());
  EXPECT_NE(slurp(d / "report.md").find("ensembles of 2 (mean)"), std::string::npos);
  fs::remove_all(d);
}

TEST(ExperimentsPaper, RealRobotNumbersFromMethodMd) {
  ex::CellSpec c;
  c.experiment = "table1";
  c.method.id = "carpet400";
  c.path = PathKind::kRight;
  EXPECT_DOUBLE_EQ(*ex::paper_cost(c), 11.5);
  c.method.id = "carpet50";
  c.path = PathKind::kLeft;
  EXPECT_DOUBLE_EQ(*ex::paper_cost(c), 16.6);
  c.experiment = "table2";
  c.path = PathKind::kStraight;
  c.terrain = Terrain::kStyrofoam;
  c.method.id = "styrofoam200";
  EXPECT_DOUBLE_EQ(*ex::paper_cost(c), 8.15);
  c.method.id = "carpet+styrofoam";
  c.terrain = Terrain::kCarpet;
  EXPECT_DOUBLE_EQ(*ex::paper_cost(c), 7.52);
  c.method.id = "diff";
  EXPECT_DOUBLE_EQ(*ex::paper_cost(c), 13.85);
  c.experiment = "fig7";  // the paper gives no numbers for Fig. 7
  EXPECT_FALSE(ex::paper_cost(c).has_value());
}

TEST(ExperimentsPlot, ChartsAreWrittenAndBadInputIsRefused) {
  const fs::path d = temp_dir("plot");
  rp::plot_grouped_bars({"a", "b"}, {{"one", {1.0, 2.0}, {0.1, 0.2}}, {"two", {NAN, 3.0}, {}}},
                        (d / "bars.png").string(), "t", "y");
  const cv::Mat bars = cv::imread((d / "bars.png").string());
  ASSERT_FALSE(bars.empty());
  EXPECT_GT(bars.cols, 400);
  EXPECT_THROW(
      rp::plot_grouped_bars({"a", "b"}, {{"one", {1.0}, {}}}, (d / "x.png").string(), "t", "y"),
      std::invalid_argument);
  rp::plot_lines({{"l", {0.1, 0.2}, {1.0, 2.0}, {}}}, (d / "lines.png").string(), "t", "x", "y");
  EXPECT_FALSE(cv::imread((d / "lines.png").string()).empty());
  EXPECT_THROW(rp::plot_lines({{"l", {NAN}, {NAN}, {}}}, (d / "y.png").string(), "t", "x", "y"),
               std::invalid_argument);
  const roachlab::planning::Path path = roachlab::planning::make_path(PathKind::kLeft);
  rp::plot_paths(path, {{{{0, 0, 0}, {0.5, 0.05, 0.1}}, "run"}}, (d / "paths.png").string(), "t");
  EXPECT_FALSE(cv::imread((d / "paths.png").string()).empty());
  EXPECT_THROW(rp::plot_paths(path, {}, "/nonexistent-dir/p.png", "t"), std::runtime_error);
  fs::remove_all(d);
}

// A tiny Table II (differential drive and three small models, carpet and styrofoam, 2 runs):
// every run is finite and seen by the report; the result does not depend on the worker count;
// run k of a terrain starts from the same pose for every controller.
TEST(ExperimentsSuite, TinyTable2IsDeterministicAcrossThreadCountsAndReported) {
  ex::SuiteSettings s = tiny_table2();
  const ex::SuiteResults one = ex::run_suite(s);
  s.threads = 2;
  const ex::SuiteResults two = ex::run_suite(s);
  ASSERT_EQ(one.cells.size(), 8U);
  ASSERT_EQ(two.cells.size(), one.cells.size());
  EXPECT_EQ(one.models.size(), 3U);  // carpet6, styrofoam6, carpet+styrofoam
  for (std::size_t i = 0; i < one.cells.size(); ++i) {
    ASSERT_EQ(one.cells[i].runs.size(), 2U);
    for (std::size_t k = 0; k < 2; ++k) {
      const auto& a = one.cells[i].runs[k];
      const auto& b = two.cells[i].runs[k];
      EXPECT_TRUE(std::isfinite(a.cost));
      EXPECT_GT(a.steps, 0);
      EXPECT_EQ(a.cost, b.cost) << one.cells[i].spec.method.id << " run " << k;
      EXPECT_EQ(a.steps, b.steps);
      // Same start for every controller of a terrain (common random numbers).
      const auto& first = one.cells[i - i % 4].runs[k].trajectory.front();
      EXPECT_DOUBLE_EQ(a.trajectory.front().x, first.x);
      EXPECT_DOUBLE_EQ(a.trajectory.front().yaw, first.yaw);
    }
    // Two runs start from different poses.
    EXPECT_NE(one.cells[i].runs[0].trajectory.front().x, one.cells[i].runs[1].trajectory.front().x);
  }
  const fs::path d = temp_dir("report");
  const auto files = ex::write_report(one, d.string());
  const std::string md = slurp(d / "report.md");
  EXPECT_NE(md.find("Terrain knowledge (paper Table II)"), std::string::npos);
  EXPECT_NE(md.find("13.85"), std::string::npos);  // the paper's differential drive on carpet
  EXPECT_EQ(md.find("Methods x terrains"), std::string::npos);  // fig7 was not run
  const std::string csv = slurp(d / "results.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 8 * 2);
  EXPECT_TRUE(fs::exists(d / "table2_terrain.png"));
  fs::remove_all(d);
}
