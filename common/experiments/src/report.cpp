// The suite's report: report.md (tables, ours beside the paper's), results.csv (one row per run)
// and PNG figures.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "roachlab/experiments/suite.hpp"
#include "roachlab/plot/plot.hpp"

namespace roachlab::experiments {
namespace {

namespace fs = std::filesystem;
using planning::PathKind;
using plot::BarSeries;
using plot::LineSeries;
using plot::PathTrace;
using plot::plot_grouped_bars;
using plot::plot_lines;
using plot::plot_paths;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const sim::Terrain kTerrains[] = {sim::Terrain::kCarpet, sim::Terrain::kStyrofoam,
                                  sim::Terrain::kGravel, sim::Terrain::kTurf};
const PathKind kPaths[] = {PathKind::kStraight, PathKind::kLeft, PathKind::kRight,
                           PathKind::kZigzag};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string mean_sd(const CellResult* c) {
  if (c == nullptr)
    return "-";
  return fmt("%.2f", c->mean_cost()) + " ± " + fmt("%.2f", c->sd_cost());
}

std::string paper(const CellResult* c) {
  if (c == nullptr)
    return "-";
  const auto p = paper_cost(c->spec);
  return p ? fmt("%.2f", *p) : "-";
}

// Methods of an experiment in first-appearance order.
std::vector<Method> methods_of(const std::vector<const CellResult*>& cells) {
  std::vector<Method> m;
  for (const auto* c : cells) {
    bool seen = false;
    for (const auto& x : m)
      seen = seen || x.id == c->spec.method.id;
    if (!seen)
      m.push_back(c->spec.method);
  }
  return m;
}

// fig7's per-terrain model appears under a different id on each terrain: one row "a model per
// terrain" for all of them.
std::string fig7_row_id(const CellResult* c) {
  const std::string& id = c->spec.method.id;
  if (id == "diff" || id == "joint" || id == "onehot" || id == "image")
    return id;
  return "per-terrain";
}

const char* fig7_row_label(const std::string& row) {
  if (row == "diff")
    return "differential drive";
  if (row == "joint")
    return "naive joint model";
  if (row == "onehot")
    return "one-hot model";
  if (row == "image")
    return "image-conditioned model";
  return "a model per terrain";
}

const CellResult* fig7_cell(const SuiteResults& r, sim::Terrain t, PathKind p,
                            const std::string& row) {
  for (const auto* c : r.of("fig7"))
    if (c->spec.terrain == t && c->spec.path == p && fig7_row_id(c) == row)
      return c;
  return nullptr;
}

const std::vector<std::string> kFig7Rows{"diff", "joint", "per-terrain", "onehot", "image"};

// The differential-drive cell that met the same runs as `c` (the "planners" experiment shares
// fig7's: same terrain, path and run seeds).
const CellResult* diff_twin(const SuiteResults& r, const CellResult& c) {
  const std::string exp = c.spec.experiment == "planners" ? "fig7" : c.spec.experiment;
  return r.find(exp, c.spec.terrain, c.spec.path, "diff", c.spec.speed);
}

// "-0.52 [-0.71, -0.35] (-31%)": the paired difference to the differential drive.
std::string delta_text(const PairedDifference& d) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%+.2f [%+.2f, %+.2f] (%+.0f%%)", d.mean, d.lo, d.hi,
                100.0 * d.relative());
  return buf;
}

std::string delta_to_diff(const SuiteResults& r, const CellResult* c) {
  if (c == nullptr || c->spec.method.id == "diff")
    return "-";
  const CellResult* dd = diff_twin(r, *c);
  if (dd == nullptr || dd->runs.size() != c->runs.size())
    return "-";
  return delta_text(paired_difference(*c, *dd));
}

std::string path_name(PathKind p) {
  return planning::path_kind_name(p);
}

}  // namespace

std::vector<std::string> write_report(const SuiteResults& r, const std::string& dir_name) {
  const fs::path dir(dir_name);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
  std::vector<std::string> written;
  auto out_file = [&](const std::string& name) {
    written.push_back((dir / name).string());
    return (dir / name).string();
  };

  // ------------------------------------------------------------------ results.csv
  {
    std::ofstream csv(out_file("results.csv"));
    csv << "experiment,terrain,path,method,planner,speed_level_rev_s,run,cost,mean_speed_m_s,steps,"
           "finished,left_arena,diverged,planning_ms\n";
    for (const auto& c : r.cells)
      for (std::size_t i = 0; i < c.runs.size(); ++i) {
        const RunOutcome& o = c.runs[i];
        csv << c.spec.experiment << ',' << sim::terrain_name(c.spec.terrain) << ','
            << path_name(c.spec.path) << ',' << c.spec.method.id << ','
            << (c.spec.method.id == "diff"
                    ? std::string("diff")
                    : (c.spec.method.planner.empty() ? r.settings.planner : c.spec.method.planner))
            << ',' << c.spec.speed << ',' << i << ',' << fmt("%.5f", o.cost) << ','
            << fmt("%.4f", o.mean_speed) << ',' << o.steps << ',' << o.finished << ','
            << o.left_arena << ',' << o.diverged << ',' << fmt("%.3f", o.planning_ms) << '\n';
      }
    if (!csv)
      throw std::runtime_error("cannot write " + written.back());
  }

  std::ostringstream md;
  const SuiteSettings& s = r.settings;
  md << "# Evaluation suite: generated report\n\n"
     << "Generated by `roachlab experiments" << (s.smoke ? " --smoke" : "") << "` (see "
     << "README.md in this folder for the command and the discussion). Every cell is the mean ± "
     << "standard deviation over " << s.runs
     << " runs of the paper's cost (Eqn. 1 on the executed path, mean per point) in the lockstep "
        "simulator, scored with the paper's scoring weights ("
     << s.scoring.fp << ", " << s.scoring.ff << ", " << s.scoring.fh
     << ") on every path (paper_calcCosts.py) while each path plans with its own weights; run k "
        "of a (terrain, path) uses the same seed, start pose and terrain variation for every "
        "method. Differences to the differential drive (\"Δ\") are paired over those runs: "
        "mean [95% percentile-bootstrap interval, 2000 resamples] (relative to the differential "
        "drive's mean).\n\n"
     << "Settings: " << s.rollouts_per_terrain << " rollouts x " << s.rollout_steps
     << " steps per terrain, " << s.epochs << " epochs"
     << (s.patience > 0 ? " at most (early stopping, patience " + std::to_string(s.patience) + ")"
                        : std::string())
     << ", " << learning::to_string(s.model_frame) << "-frame models, " << s.model_rollout_steps
     << "-step loss"
     << (s.model_members > 1 ? ", ensembles of " + std::to_string(s.model_members) + " (" +
                                   planning::ensemble_mode_name(s.ensemble_mode) + ")"
                             : std::string())
     << "; MPC " << s.planner << ", N = " << s.mpc.samples << ", H = " << s.mpc.free_actions()
     << (s.mpc.fix_first_action ? " after the action in flight" : "")
     << (s.planner == "cem" ? ", " + std::to_string(s.mpc.cem.iterations) + " iterations" : "")
     << (s.planner == "mppi" ? ", " + std::to_string(s.mpc.mppi.iterations) + " iterations" : "")
     << ", heading lookahead " << s.mpc.critics.heading_lookahead << " m, smoothness "
     << s.mpc.critics.w_smooth
     << (s.command_latency ? "; one-step command latency"
                           : "; command delay " + fmt("%.0f", s.command_delay * 1e3) + " ms")
     << " (the latency experiment: a full step); steps per run straight " << s.steps_straight
     << ", left " << s.steps_left << ", right " << s.steps_right << ", zigzag " << s.steps_zigzag
     << "; seed " << s.seed << "; " << s.threads << " threads.\n\n";
  if (!r.machine.empty())
    md << "Machine: " << r.machine << ".\n\n";
  md << "Wall time:";
  for (const auto& [phase, sec] : r.phase_seconds)
    md << " " << phase << " " << fmt("%.1f", sec) << " s;";
  md << "\n\nThe paper's numbers are real-robot costs (method.md \"Results\"); their scale is "
        "not comparable with ours (see README.md), their ordering is.\n\n";

  // ------------------------------------------------------------------ models
  md << "## Models\n\n| model | kind | trained on | training samples | validation loss "
        "(normalised MSE) | training time [s] |\n|---|---|---|---|---|---|\n";
  for (const auto& m : r.models)
    md << "| " << m.id << " | " << m.kind << " | " << m.label << " | " << m.train_samples << " | "
       << fmt("%.4f", m.validation_loss) << " | " << fmt("%.1f", m.train_seconds) << " |\n";
  md << "\n";

  // ------------------------------------------------------------------ fig5
  const auto fig5 = r.of("fig5");
  if (!fig5.empty()) {
    md << "## Cost versus speed on carpet (paper Fig. 5)\n\n"
       << "Speed level v: the MPC samples each side's leg rate in [v - " << s.speed_band << ", v + "
       << s.speed_band
       << "] rev/s, the differential drive runs at nominal v within the same bounds. Speed = "
          "measured mean planar speed.\n\n";
    std::vector<LineSeries> lines;
    for (PathKind p : {PathKind::kStraight, PathKind::kLeft}) {
      md << "### " << path_name(p) << " path\n\n| level [rev/s] | differential drive | speed "
         << "[m/s] | finished | MPC | speed [m/s] | finished | MPC Δ |\n"
         << "|---|---|---|---|---|---|---|---|\n";
      LineSeries dd{"differential drive, " + path_name(p), {}, {}, {}};
      LineSeries mpc{"MPC, " + path_name(p), {}, {}, {}};
      for (double v : s.speed_levels) {
        const CellResult* a = nullptr;
        const CellResult* b = nullptr;
        for (const auto* c : fig5)
          if (c->spec.path == p && std::abs(c->spec.speed - v) < 1e-9)
            (c->spec.method.id == "diff" ? a : b) = c;
        if (a == nullptr || b == nullptr)
          continue;
        md << "| " << v << " | " << mean_sd(a) << " | " << fmt("%.3f", a->mean_speed()) << " | "
           << a->finished() << "/" << a->runs.size() << " | " << mean_sd(b) << " | "
           << fmt("%.3f", b->mean_speed()) << " | " << b->finished() << "/" << b->runs.size()
           << " | " << delta_to_diff(r, b) << " |\n";
        for (auto [line, cell] : {std::pair{&dd, a}, std::pair{&mpc, b}}) {
          line->x.push_back(cell->mean_speed());
          line->y.push_back(cell->mean_cost());
          line->y_error.push_back(cell->sd_cost());
        }
      }
      md << "\n";
      lines.push_back(dd);
      lines.push_back(mpc);
    }
    plot_lines(lines, out_file("fig5_cost_vs_speed.png"),
               "Cost vs speed on carpet (mean +/- sd over " + std::to_string(s.runs) + " runs)",
               "mean speed [m/s]", "cost per point");
    md << "![cost versus speed](fig5_cost_vs_speed.png)\n\n";
  }

  // ------------------------------------------------------------------ table1
  const auto t1 = r.of("table1");
  if (!t1.empty()) {
    md << "## More data (paper Table I), carpet\n\n| model | straight | paper | left | paper | "
          "right | paper |\n|---|---|---|---|---|---|---|\n";
    std::vector<BarSeries> bars;
    for (const Method& m : methods_of(t1)) {
      md << "| " << m.label;
      BarSeries b{m.label, {}, {}};
      for (PathKind p : {PathKind::kStraight, PathKind::kLeft, PathKind::kRight}) {
        const CellResult* c = r.find("table1", sim::Terrain::kCarpet, p, m.id);
        md << " | " << mean_sd(c) << " | " << paper(c);
        b.values.push_back(c ? c->mean_cost() : kNaN);
        b.errors.push_back(c ? c->sd_cost() : kNaN);
      }
      md << " |\n";
      bars.push_back(b);
    }
    plot_grouped_bars({"straight", "left", "right"}, bars, out_file("table1_more_data.png"),
                      "Cost by training data (carpet)", "cost per point");
    md << "\n![more data](table1_more_data.png)\n\n";
  }

  // ------------------------------------------------------------------ table2
  const auto t2 = r.of("table2");
  if (!t2.empty()) {
    md << "## Terrain knowledge (paper Table II), straight path\n\n| controller | carpet | paper "
          "| Δ | styrofoam | paper | Δ |\n|---|---|---|---|---|---|---|\n";
    std::vector<BarSeries> bars;
    for (const Method& m : methods_of(t2)) {
      md << "| " << m.label;
      BarSeries b{m.label, {}, {}};
      for (sim::Terrain t : {sim::Terrain::kCarpet, sim::Terrain::kStyrofoam}) {
        const CellResult* c = r.find("table2", t, PathKind::kStraight, m.id);
        md << " | " << mean_sd(c) << " | " << paper(c) << " | " << delta_to_diff(r, c);
        b.values.push_back(c ? c->mean_cost() : kNaN);
        b.errors.push_back(c ? c->sd_cost() : kNaN);
      }
      md << " |\n";
      bars.push_back(b);
    }
    plot_grouped_bars({"carpet", "styrofoam"}, bars, out_file("table2_terrain.png"),
                      "Straight path: cost by training terrain", "cost per point");
    md << "\n![terrain knowledge](table2_terrain.png)\n\n";
  }

  // ------------------------------------------------------------------ fig7
  const auto f7 = r.of("fig7");
  if (!f7.empty()) {
    md << "## Methods x terrains (paper Fig. 7)\n\n";
    std::vector<BarSeries> summary;
    for (const auto& row : kFig7Rows)
      summary.push_back({fig7_row_label(row), {}, {}});
    std::vector<std::string> terrain_groups;
    for (sim::Terrain t : kTerrains) {
      md << "### " << sim::terrain_name(t)
         << "\n\n| method | straight | left | right | zigzag | mean of paths |\n"
            "|---|---|---|---|---|---|\n";
      std::vector<BarSeries> bars;
      for (std::size_t k = 0; k < kFig7Rows.size(); ++k) {
        const std::string& row = kFig7Rows[k];
        md << "| " << fig7_row_label(row);
        BarSeries b{fig7_row_label(row), {}, {}};
        double sum = 0;
        int n = 0;
        for (PathKind p : kPaths) {
          const CellResult* c = fig7_cell(r, t, p, row);
          md << " | " << mean_sd(c);
          b.values.push_back(c ? c->mean_cost() : kNaN);
          b.errors.push_back(c ? c->sd_cost() : kNaN);
          if (c) {
            sum += c->mean_cost();
            ++n;
          }
        }
        md << " | " << (n ? fmt("%.2f", sum / n) : std::string("-")) << " |\n";
        summary[k].values.push_back(n ? sum / n : kNaN);
        bars.push_back(b);
      }
      const std::string png = std::string("fig7_") + sim::terrain_name(t) + ".png";
      plot_grouped_bars({"straight", "left", "right", "zigzag"}, bars, out_file(png),
                        std::string("Cost by method on ") + sim::terrain_name(t), "cost per point");
      md << "\n![" << sim::terrain_name(t) << "](" << png << ")\n\n";
      terrain_groups.push_back(sim::terrain_name(t));
    }
    plot_grouped_bars(terrain_groups, summary, out_file("fig7_summary.png"),
                      "Mean cost over the four paths, by terrain and method", "cost per point");
    md << "Mean over the four paths:\n\n![summary](fig7_summary.png)\n\n";
    // Paired differences to the differential drive over all 16 cells.
    md << "Paired differences to the differential drive over the (terrain, path) cells (each cell "
          "weighs the same):\n\n| method | mean cost | "
          "Δ to differential drive | cells lower | cells whose interval is below 0 |\n"
          "|---|---|---|---|---|\n";
    for (const auto& row : kFig7Rows) {
      std::vector<std::pair<const CellResult*, const CellResult*>> pairs;
      int lower = 0, significant = 0;
      for (sim::Terrain t : kTerrains)
        for (PathKind p : kPaths) {
          const CellResult* c = fig7_cell(r, t, p, row);
          const CellResult* dd = fig7_cell(r, t, p, "diff");
          if (c == nullptr || dd == nullptr || row == "diff")
            continue;
          pairs.emplace_back(c, dd);
          lower += c->mean_cost() < dd->mean_cost() ? 1 : 0;
          significant += paired_difference(*c, *dd).hi < 0.0 ? 1 : 0;
        }
      if (pairs.empty())
        continue;
      const PairedDifference d = paired_difference(pairs);
      md << "| " << fig7_row_label(row) << " | " << fmt("%.2f", d.mean_a) << " | " << delta_text(d)
         << " | " << lower << " of " << pairs.size() << " | " << significant << " of "
         << pairs.size() << " |\n";
    }
    md << "\nPer cell (Δ to the differential drive):\n\n| terrain | path |";
    for (const auto& row : kFig7Rows)
      if (row != "diff")
        md << " " << fig7_row_label(row) << " |";
    md << "\n|---|---|";
    for (std::size_t k = 1; k < kFig7Rows.size(); ++k)
      md << "---|";
    md << "\n";
    for (sim::Terrain t : kTerrains)
      for (PathKind p : kPaths) {
        md << "| " << sim::terrain_name(t) << " | " << path_name(p) << " |";
        for (const auto& row : kFig7Rows)
          if (row != "diff")
            md << " " << delta_to_diff(r, fig7_cell(r, t, p, row)) << " |";
        md << "\n";
      }
    md << "\n";
    // Rank of each method per (terrain, path): how often each is best.
    md << "Best method per (terrain, path) cell (lowest mean cost):\n\n| terrain | straight | "
          "left | right | zigzag |\n|---|---|---|---|---|\n";
    for (sim::Terrain t : kTerrains) {
      md << "| " << sim::terrain_name(t);
      for (PathKind p : kPaths) {
        std::string best = "-";
        double lo = 1e300;
        for (const auto& row : kFig7Rows) {
          const CellResult* c = fig7_cell(r, t, p, row);
          if (c && c->mean_cost() < lo) {
            lo = c->mean_cost();
            best = fig7_row_label(row);
          }
        }
        md << " | " << best;
      }
      md << " |\n";
    }
    md << "\n";
    // Example trajectories: run 1 of three methods on carpet for each path.
    md << "Example runs on carpet (run 1 of differential drive, the naive joint model and the "
          "image-conditioned model):\n\n";
    for (PathKind p : kPaths) {
      std::vector<PathTrace> traces;
      for (const std::string row : {"diff", "joint", "image"}) {
        const CellResult* c = fig7_cell(r, sim::Terrain::kCarpet, p, row);
        if (c && !c->runs.empty())
          traces.push_back({c->runs.front().trajectory, std::string(fig7_row_label(row)) + " " +
                                                            fmt("%.2f", c->runs.front().cost)});
      }
      if (traces.empty() || traces.front().poses.empty())
        continue;
      const auto& start = traces.front().poses.front();
      const planning::Path path = planning::make_path(p, {start.x, start.y, start.yaw});
      const std::string png = "paths_carpet_" + path_name(p) + ".png";
      plot_paths(path, traces, out_file(png), "carpet, " + path_name(p) + " path, run 1");
      md << "![" << path_name(p) << "](" << png << ") ";
    }
    md << "\n\n";
  }

  // ------------------------------------------------------------------ planners
  const auto pl = r.of("planners");
  if (!pl.empty()) {
    md << "## Planners: the paper's random shooting against the suite's " << s.planner
       << "\n\nThe naive joint model under the paper's random-shooting MPC (N 500, H 5 free "
          "actions "
          "after the one in flight, the paper's heading term) and under the suite's planner "
          "(fig7's joint-model cells), on the same runs as fig7's differential drive.\n\n"
          "| terrain | path | differential drive | paper's random shooting | Δ | "
       << s.planner << " | Δ |\n|---|---|---|---|---|---|---|\n";
    std::vector<std::pair<const CellResult*, const CellResult*>> rs_pairs, new_pairs;
    for (const auto* c : pl) {
      const CellResult* dd = diff_twin(r, *c);
      const CellResult* mine = fig7_cell(r, c->spec.terrain, c->spec.path, "joint");
      md << "| " << sim::terrain_name(c->spec.terrain) << " | " << path_name(c->spec.path) << " | "
         << mean_sd(dd) << " | " << mean_sd(c) << " | " << delta_to_diff(r, c) << " | "
         << mean_sd(mine) << " | " << delta_to_diff(r, mine) << " |\n";
      if (dd != nullptr && dd->runs.size() == c->runs.size()) {
        rs_pairs.emplace_back(c, dd);
        if (mine != nullptr)
          new_pairs.emplace_back(mine, dd);
      }
    }
    if (!rs_pairs.empty())
      md << "| all | | | | " << delta_text(paired_difference(rs_pairs)) << " | | "
         << (new_pairs.empty() ? std::string("-") : delta_text(paired_difference(new_pairs)))
         << " |\n";
    md << "\n";
  }

  // ------------------------------------------------------------------ latency
  const auto lat = r.of("latency");
  if (!lat.empty()) {
    md << "## Sensitivity: a full control step of command delay\n\nEvery other table runs "
          "with the live stack's measured delay ("
       << fmt("%.0f", s.command_delay * 1e3)
       << " ms); here each action takes effect a whole step (100 ms) after it was decided, the "
          "one-step latency of a radio that answers only once per command. The MPC compensates "
          "with the action in flight.\n\n| terrain | path | differential drive | naive joint "
          "model | Δ |\n|---|---|---|---|---|\n";
    for (sim::Terrain t : kTerrains)
      for (PathKind p : {PathKind::kStraight, PathKind::kLeft}) {
        const CellResult* dd = r.find("latency", t, p, "diff");
        const CellResult* j = r.find("latency", t, p, "joint");
        if (dd == nullptr || j == nullptr)
          continue;
        md << "| " << sim::terrain_name(t) << " | " << path_name(p) << " | " << mean_sd(dd) << " | "
           << mean_sd(j) << " | " << delta_to_diff(r, j) << " |\n";
      }
    md << "\n";
  }

  // ------------------------------------------------------------------ mixed terrain
  const auto mixed = r.of("mixed");
  if (!mixed.empty()) {
    md << "## Mixed terrain: the patch arena\n\nThe arena is 8 x 8 patches of 1 m, carpet, "
          "styrofoam, turf and gravel in diagonal stripes (experiments::mixed_arena()), so every "
          "path crosses a terrain boundary about every metre. The one-hot model is told the "
          "terrain under the robot at every decision; the image-conditioned model gets the "
          "camera's view (what lies ahead) at every decision, through the same feature pipeline "
          "as in training; the joint model gets nothing. Mean ± sd of the cost (Δ: paired "
          "difference to the differential drive, 95 % bootstrap interval).\n\n| path | "
          "differential drive | naive joint model | Δ | one-hot model | Δ | image-conditioned "
          "model | Δ |\n|---|---|---|---|---|---|---|---|\n";
    for (PathKind p : {PathKind::kStraight, PathKind::kLeft, PathKind::kRight}) {
      const CellResult* dd = nullptr;
      const CellResult* j = nullptr;
      const CellResult* oh = nullptr;
      const CellResult* im = nullptr;
      for (const CellResult* c : mixed) {
        if (c->spec.path != p)
          continue;
        const std::string& id = c->spec.method.id;
        (id == "diff" ? dd : id == "joint" ? j : id == "onehot" ? oh : im) = c;
      }
      if (dd == nullptr || j == nullptr || oh == nullptr || im == nullptr)
        continue;
      md << "| " << path_name(p) << " | " << mean_sd(dd) << " | " << mean_sd(j) << " | "
         << delta_to_diff(r, j) << " | " << mean_sd(oh) << " | " << delta_to_diff(r, oh) << " | "
         << mean_sd(im) << " | " << delta_to_diff(r, im) << " |\n";
    }
    md << "\n";
  }

  // ------------------------------------------------------------------ run health
  int total = 0, finished = 0, left = 0, diverged = 0;
  double plan = 0;
  int plan_n = 0;
  for (const auto& c : r.cells)
    for (const auto& o : c.runs) {
      ++total;
      finished += o.finished;
      left += o.left_arena;
      diverged += o.diverged;
      if (c.spec.method.id != "diff") {
        plan += o.planning_ms;
        ++plan_n;
      }
    }
  md << "## Runs\n\n"
     << total << " runs: " << finished << " reached the end of their path, " << left
     << " left the arena, " << diverged << " diverged (physics). MPC planning time "
     << (plan_n ? fmt("%.2f", plan / plan_n) : std::string("-"))
     << " ms per step on average (wall clock, shared machine). Per-run rows: results.csv.\n";

  std::ofstream f(out_file("report.md"));
  f << md.str();
  if (!f)
    throw std::runtime_error("cannot write " + written.back());
  return written;
}

}  // namespace roachlab::experiments
