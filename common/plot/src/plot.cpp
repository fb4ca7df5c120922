#include "roachlab/plot/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "roachlab/plot/png.hpp"

namespace roachlab::plot {
namespace {

const cv::Scalar kInk(30, 30, 30);
const cv::Scalar kGrid(232, 232, 232);

// A qualitative palette (BGR), distinguishable in print.
cv::Scalar palette(std::size_t i) {
  static const cv::Scalar colours[] = {
      {180, 119, 31},  {14, 127, 255}, {44, 160, 44},   {40, 39, 214},
      {189, 103, 148}, {75, 86, 140},  {194, 119, 227}, {127, 127, 127},
  };
  return colours[i % (sizeof(colours) / sizeof(colours[0]))];
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45,
          const cv::Scalar& colour = kInk) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

int text_width(const std::string& s, double scale = 0.45) {
  int baseline = 0;
  return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width;
}

void write_png(const std::string& file, const cv::Mat& img) {
  write_png_file(file, img.data, img.cols, img.rows, img.channels(), img.step[0]);
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// A "nice" tick step for a range (1, 2 or 5 times a power of ten, about 5 ticks).
double tick_step(double span) {
  if (!(span > 0))
    return 1.0;
  const double raw = span / 5.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * p)
      return m * p;
  return 10.0 * p;
}

// Plot frame: maps data (x, y) into a rectangle of the image.
struct Frame {
  cv::Rect area;
  double x0, x1, y0, y1;
  cv::Point at(double x, double y) const {
    const double fx = (x - x0) / (x1 - x0), fy = (y - y0) / (y1 - y0);
    return {area.x + static_cast<int>(std::lround(fx * area.width)),
            area.y + area.height - static_cast<int>(std::lround(fy * area.height))};
  }
};

void draw_y_axis(cv::Mat& img, const Frame& f, const std::string& label) {
  const double step = tick_step(f.y1 - f.y0);
  for (double v = std::ceil(f.y0 / step) * step; v <= f.y1 + 1e-9; v += step) {
    const cv::Point p = f.at(f.x0, v);
    cv::line(img, p, {f.area.x + f.area.width, p.y}, kGrid, 1);
    const std::string s = number(std::abs(v) < 1e-12 ? 0.0 : v);
    text(img, s, {p.x - 8 - text_width(s, 0.4), p.y + 4}, 0.4);
  }
  cv::rectangle(img, f.area, cv::Scalar(160, 160, 160), 1);
  text(img, label, {8, f.area.y - 10}, 0.45);
}

void draw_legend(cv::Mat& img, const std::vector<std::string>& labels, int x, int y) {
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const int yy = y + static_cast<int>(i) * 18;
    cv::rectangle(img, {x, yy - 9}, {x + 14, yy + 3}, palette(i), cv::FILLED);
    text(img, labels[i], {x + 20, yy + 2}, 0.42);
  }
}

bool finite(double v) {
  return std::isfinite(v);
}

}  // namespace

void plot_paths(const planning::Path& path, const std::vector<PathTrace>& executed,
                const std::string& file, const std::string& title) {
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  auto grow = [&](double x, double y) {
    min_x = std::min(min_x, x);
    max_x = std::max(max_x, x);
    min_y = std::min(min_y, y);
    max_y = std::max(max_y, y);
  };
  // The desired path only as far as the robot got (the straight path is 39 m long), plus 1 m.
  double reach = 0.0;
  for (const auto& t : executed)
    for (const auto& p : t.poses) {
      grow(p.x, p.y);
      reach = std::max(
          reach, std::hypot(p.x - path.waypoints().front().x, p.y - path.waypoints().front().y));
    }
  std::vector<planning::Point2> shown;
  for (const auto& w : path.waypoints()) {
    const double d = std::hypot(w.x - path.waypoints().front().x, w.y - path.waypoints().front().y);
    if (!shown.empty() && !executed.empty() && d > reach + 1.0)
      break;
    shown.push_back(w);
    grow(w.x, w.y);
  }
  const double span = std::max({max_x - min_x, max_y - min_y, 0.5}) * 1.15;
  const double cx = (min_x + max_x) / 2, cy = (min_y + max_y) / 2;
  const int size = 640;
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>((x - cx) / span * size + size / 2),
                     static_cast<int>(size / 2 - (y - cy) / span * size));
  };
  for (double g = std::floor((cx - span) * 2) / 2; g <= cx + span; g += 0.5)
    cv::line(img, px(g, cy - span), px(g, cy + span), kGrid);
  for (double g = std::floor((cy - span) * 2) / 2; g <= cy + span; g += 0.5)
    cv::line(img, px(cx - span, g), px(cx + span, g), kGrid);
  for (std::size_t i = 1; i < shown.size(); ++i)
    cv::line(img, px(shown[i - 1].x, shown[i - 1].y), px(shown[i].x, shown[i].y),
             cv::Scalar(150, 150, 150), 4, cv::LINE_AA);
  std::vector<std::string> labels;
  for (std::size_t k = 0; k < executed.size(); ++k) {
    const auto& e = executed[k].poses;
    const cv::Scalar c = executed.size() == 1 ? cv::Scalar(200, 60, 30) : palette(k);
    for (std::size_t i = 1; i < e.size(); ++i)
      cv::line(img, px(e[i - 1].x, e[i - 1].y), px(e[i].x, e[i].y), c, 2, cv::LINE_AA);
    if (!e.empty())
      cv::circle(img, px(e.front().x, e.front().y), 4, c, cv::FILLED, cv::LINE_AA);
    labels.push_back(executed[k].label);
  }
  text(img, title, {10, 24}, 0.55);
  if (executed.size() > 1)
    draw_legend(img, labels, 12, 48);
  text(img,
       executed.size() == 1 ? "grey: desired path   blue: executed   grid 0.5 m"
                            : "grey: desired path   dots: starts   grid 0.5 m",
       {10, size - 12}, 0.45, cv::Scalar(80, 80, 80));
  write_png(file, img);
}

void plot_grouped_bars(const std::vector<std::string>& groups, const std::vector<BarSeries>& series,
                       const std::string& file, const std::string& title,
                       const std::string& y_label) {
  if (groups.empty() || series.empty())
    throw std::invalid_argument("plot_grouped_bars: no groups or no series");
  double top = 0.0;
  for (const auto& s : series) {
    if (s.values.size() != groups.size() || (!s.errors.empty() && s.errors.size() != groups.size()))
      throw std::invalid_argument("plot_grouped_bars: series '" + s.label +
                                  "' does not have one value per group");
    for (std::size_t g = 0; g < groups.size(); ++g)
      if (finite(s.values[g]))
        top = std::max(top, s.values[g] + (s.errors.empty() ? 0.0 : std::max(0.0, s.errors[g])));
  }
  if (!(top > 0))
    top = 1.0;
  const int group_px = std::max(60, 22 * static_cast<int>(series.size()) + 24);
  const int legend_w = 210;
  const int width = std::max(560, 70 + group_px * static_cast<int>(groups.size()) + legend_w);
  const int height = 440;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const Frame f{{60, 50, width - 70 - legend_w, height - 130}, 0.0, 1.0, 0.0, top * 1.08};
  draw_y_axis(img, f, y_label);
  text(img, title, {10, 22}, 0.55);
  const double gw = static_cast<double>(f.area.width) / static_cast<double>(groups.size());
  const double bw = (gw - 16.0) / static_cast<double>(series.size());
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const int gx = f.area.x + static_cast<int>(gw * static_cast<double>(g));
    for (std::size_t k = 0; k < series.size(); ++k) {
      const double v = series[k].values[g];
      if (!finite(v))
        continue;
      const int x0 = gx + 8 + static_cast<int>(bw * static_cast<double>(k));
      const int x1 = gx + 8 + static_cast<int>(bw * static_cast<double>(k + 1)) - 2;
      const cv::Point top_left(x0, f.at(0, std::max(0.0, v)).y);
      cv::rectangle(img, top_left, {x1, f.area.y + f.area.height}, palette(k), cv::FILLED);
      if (!series[k].errors.empty() && finite(series[k].errors[g]) && series[k].errors[g] > 0) {
        const int xm = (x0 + x1) / 2;
        const double e = series[k].errors[g];
        const cv::Point a = f.at(0, std::max(0.0, v - e)), b = f.at(0, v + e);
        cv::line(img, {xm, a.y}, {xm, b.y}, kInk, 1, cv::LINE_AA);
        cv::line(img, {xm - 3, b.y}, {xm + 3, b.y}, kInk, 1);
        cv::line(img, {xm - 3, a.y}, {xm + 3, a.y}, kInk, 1);
      }
    }
    // Group labels: words greedily joined into lines that fit the group's width.
    std::vector<std::string> lines{""};
    std::size_t pos = 0;
    while (pos < groups[g].size()) {
      std::size_t next = groups[g].find(' ', pos);
      if (next == std::string::npos)
        next = groups[g].size();
      const std::string word = groups[g].substr(pos, next - pos);
      pos = next + 1;
      const std::string joined = lines.back().empty() ? word : lines.back() + " " + word;
      if (!lines.back().empty() && text_width(joined, 0.4) > static_cast<int>(gw) - 4)
        lines.push_back(word);
      else
        lines.back() = joined;
    }
    for (std::size_t l = 0; l < lines.size(); ++l) {
      const int w = text_width(lines[l], 0.4);
      text(img, lines[l],
           {gx + static_cast<int>(gw / 2) - w / 2,
            f.area.y + f.area.height + 18 + 15 * static_cast<int>(l)},
           0.4);
    }
  }
  std::vector<std::string> labels;
  for (const auto& s : series)
    labels.push_back(s.label);
  draw_legend(img, labels, width - legend_w + 10, 70);
  write_png(file, img);
}

void plot_lines(const std::vector<LineSeries>& series, const std::string& file,
                const std::string& title, const std::string& x_label, const std::string& y_label) {
  double x0 = 1e300, x1 = -1e300, y1 = 0.0;
  for (const auto& s : series) {
    if (s.x.size() != s.y.size() || (!s.y_error.empty() && s.y_error.size() != s.y.size()))
      throw std::invalid_argument("plot_lines: series '" + s.label + "' has unequal lengths");
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!finite(s.x[i]) || !finite(s.y[i]))
        continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y1 = std::max(y1, s.y[i] + (s.y_error.empty() ? 0.0 : std::max(0.0, s.y_error[i])));
    }
  }
  if (x0 > x1)
    throw std::invalid_argument("plot_lines: no finite points");
  if (x1 - x0 < 1e-9) {
    x0 -= 0.5;
    x1 += 0.5;
  }
  const double pad = 0.06 * (x1 - x0);
  const int width = 720, height = 460;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const Frame f{
      {70, 50, width - 110, height - 120}, x0 - pad, x1 + pad, 0.0, (y1 > 0 ? y1 : 1.0) * 1.08};
  draw_y_axis(img, f, y_label);
  const double step = tick_step(f.x1 - f.x0);
  for (double v = std::ceil(f.x0 / step) * step; v <= f.x1 + 1e-9; v += step) {
    const cv::Point p = f.at(v, f.y0);
    cv::line(img, p, {p.x, f.area.y}, kGrid, 1);
    const std::string s = number(v);
    text(img, s, {p.x - text_width(s, 0.4) / 2, p.y + 18}, 0.4);
  }
  text(img, x_label, {f.area.x + f.area.width / 2 - text_width(x_label) / 2, height - 30});
  text(img, title, {10, 22}, 0.55);
  std::vector<std::string> labels;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    labels.push_back(s.label);
    cv::Point last(-1, -1);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!finite(s.x[i]) || !finite(s.y[i]))
        continue;
      const cv::Point p = f.at(s.x[i], s.y[i]);
      if (last.x >= 0)
        cv::line(img, last, p, palette(k), 2, cv::LINE_AA);
      cv::circle(img, p, 4, palette(k), cv::FILLED, cv::LINE_AA);
      if (!s.y_error.empty() && finite(s.y_error[i]) && s.y_error[i] > 0) {
        const cv::Point a = f.at(s.x[i], std::max(0.0, s.y[i] - s.y_error[i]));
        const cv::Point b = f.at(s.x[i], s.y[i] + s.y_error[i]);
        cv::line(img, a, b, palette(k), 1, cv::LINE_AA);
        cv::line(img, {a.x - 4, a.y}, {a.x + 4, a.y}, palette(k), 1);
        cv::line(img, {b.x - 4, b.y}, {b.x + 4, b.y}, palette(k), 1);
      }
      last = p;
    }
  }
  draw_legend(img, labels, f.area.x + 12, f.area.y + 18);
  write_png(file, img);
}

}  // namespace roachlab::plot
