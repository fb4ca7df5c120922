// Small PNG charts for reports and the planner: desired versus executed paths, grouped bars with
// error bars, and lines with error bars. Drawn with OpenCV's imgproc, written with png.hpp (no
// imgcodecs). Each throws std::runtime_error when the file
// cannot be written and std::invalid_argument for inconsistent inputs.
#pragma once

#include <string>
#include <vector>

#include "roachlab/planning/paths.hpp"

namespace roachlab::plot {

struct PathTrace {
  std::vector<planning::Pose2> poses;
  std::string label;  // legend entry (may be empty)
};

// The desired path (grey) and executed trajectories (one colour each), world frame, metres,
// equal axes with a 0.5 m grid.
void plot_paths(const planning::Path& path, const std::vector<PathTrace>& executed,
                const std::string& file, const std::string& title);

struct BarSeries {
  std::string label;
  std::vector<double> values;  // one per group (NaN: no bar)
  std::vector<double> errors;  // one per group or empty (error bar = +/- value)
};

// Groups along x, one bar per series in each group, legend and y axis from 0.
void plot_grouped_bars(const std::vector<std::string>& groups, const std::vector<BarSeries>& series,
                       const std::string& file, const std::string& title,
                       const std::string& y_label);

struct LineSeries {
  std::string label;
  std::vector<double> x, y, y_error;  // y_error may be empty
};

void plot_lines(const std::vector<LineSeries>& series, const std::string& file,
                const std::string& title, const std::string& x_label, const std::string& y_label);

}  // namespace roachlab::plot
