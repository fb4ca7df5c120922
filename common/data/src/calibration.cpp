#include "roachlab/data/calibration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>

#include "roachlab/core/robot_constants.hpp"

namespace roachlab::data {
namespace {

constexpr double kNaN = kCalibrationNaN;

bool consecutive(const CalibrationStep& a, const CalibrationStep& b) {
  return a.rollout == b.rollout && b.step == a.step + 1;
}

}  // namespace

std::vector<double> least_squares(const std::vector<std::vector<double>>& x,
                                  const std::vector<double>& y, std::size_t p) {
  std::vector<std::vector<double>> a(p, std::vector<double>(p + 1, 0.0));
  for (std::size_t r = 0; r < x.size(); ++r) {
    for (std::size_t i = 0; i < p; ++i) {
      for (std::size_t j = 0; j < p; ++j)
        a[i][j] += x[r][i] * x[r][j];
      a[i][p] += x[r][i] * y[r];
    }
  }
  double scale = 0;
  for (std::size_t i = 0; i < p; ++i)
    scale = std::max(scale, std::abs(a[i][i]));
  for (std::size_t c = 0; c < p; ++c) {
    std::size_t piv = c;
    for (std::size_t r = c + 1; r < p; ++r)
      if (std::abs(a[r][c]) > std::abs(a[piv][c]))
        piv = r;
    std::swap(a[c], a[piv]);
    if (!(std::abs(a[c][c]) > 1e-12 * scale))
      return std::vector<double>(p, kNaN);
    for (std::size_t r = 0; r < p; ++r) {
      if (r == c)
        continue;
      const double f = a[r][c] / a[c][c];
      for (std::size_t k = c; k <= p; ++k)
        a[r][k] -= f * a[c][k];
    }
  }
  std::vector<double> b(p);
  for (std::size_t i = 0; i < p; ++i)
    b[i] = a[i][p] / a[i][i];
  return b;
}

std::vector<CalibrationStep> calibration_steps(const Dataset& ds, int first_step) {
  std::vector<CalibrationStep> out;
  out.reserve(ds.size());
  for (std::size_t i = 0; i < ds.size(); ++i) {
    if (ds.step[i] < first_step)
      continue;
    const state::State& s = ds.states[i];
    CalibrationStep c;
    c.rollout = ds.rollout[i];
    c.step = ds.step[i];
    c.t = ds.t[i];
    c.cmd_left = ds.actions[i][0];
    c.cmd_right = ds.actions[i][1];
    c.roll = std::atan2(s[state::kSinRoll], s[state::kCosRoll]);
    c.pitch = std::atan2(s[state::kSinPitch], s[state::kCosPitch]);
    const bool has_prev =
        !out.empty() && out.back().rollout == c.rollout && out.back().step + 1 == c.step && i > 0;
    if (has_prev) {
      const state::State& p = ds.states[i - 1];
      const double yaw0 = state::yaw_of(p);
      const double dyaw = state::wrap_angle(state::yaw_of(s) - yaw0);
      const double h = yaw0 + 0.5 * dyaw;
      c.interval = c.t - out.back().t;
      c.v_fwd = s[state::kVx] * std::cos(h) + s[state::kVy] * std::sin(h);
      c.v_lat = -s[state::kVx] * std::sin(h) + s[state::kVy] * std::cos(h);
      c.yaw_rate = c.interval > 0 ? dyaw / c.interval : kNaN;
      c.crank_left = s[state::kCrankRateL] / (2.0 * roachlab::kPi);
      c.crank_right = s[state::kCrankRateR] / (2.0 * roachlab::kPi);
    }
    out.push_back(c);
  }
  return out;
}

std::vector<OscillationBin> oscillation_by_command(const std::vector<CalibrationStep>& steps,
                                                   const std::vector<double>& edges) {
  // Rollout means over all of its records.
  std::map<std::int32_t, std::array<double, 3>> sums;  // roll, pitch, count
  for (const CalibrationStep& c : steps) {
    auto& s = sums[c.rollout];
    s[0] += c.roll;
    s[1] += c.pitch;
    s[2] += 1.0;
  }
  std::vector<OscillationBin> bins;
  std::vector<double> roll2, pitch2;
  for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
    bins.push_back({edges[b], edges[b + 1], 0, kNaN, kNaN});
    roll2.push_back(0.0);
    pitch2.push_back(0.0);
  }
  for (std::size_t i = 1; i < steps.size(); ++i) {
    const CalibrationStep& prev = steps[i - 1];
    const CalibrationStep& c = steps[i];
    if (!consecutive(prev, c))
      continue;
    const double m = 0.5 * (prev.cmd_left + prev.cmd_right);
    for (std::size_t b = 0; b < bins.size(); ++b) {
      if (m >= bins[b].lo && m < bins[b].hi) {
        const auto& s = sums[c.rollout];
        const double dr = c.roll - s[0] / s[2];
        const double dp = c.pitch - s[1] / s[2];
        roll2[b] += dr * dr;
        pitch2[b] += dp * dp;
        ++bins[b].n;
        break;
      }
    }
  }
  for (std::size_t b = 0; b < bins.size(); ++b) {
    if (bins[b].n == 0)
      continue;
    bins[b].roll_sd = std::sqrt(roll2[b] / static_cast<double>(bins[b].n));
    bins[b].pitch_sd = std::sqrt(pitch2[b] / static_cast<double>(bins[b].n));
  }
  return bins;
}

YawSpectrum welch_psd(const std::vector<std::vector<double>>& series, double fs, int segment,
                      int hop) {
  if (!(fs > 0) || segment < 2 || segment % 2 != 0 || hop < 1)
    throw std::invalid_argument("welch_psd: need sample_rate > 0, an even segment >= 2, hop >= 1");
  const auto n = static_cast<std::size_t>(segment);
  const std::size_t half = n / 2;
  std::vector<double> w(n);
  double w2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    w[i] = 0.5 *
           (1.0 - std::cos(2.0 * roachlab::kPi * static_cast<double>(i) / static_cast<double>(n)));
    w2 += w[i] * w[i];
  }
  YawSpectrum out;
  out.frequency.resize(half + 1);
  out.psd.assign(half + 1, 0.0);
  for (std::size_t k = 0; k <= half; ++k)
    out.frequency[k] = static_cast<double>(k) * fs / static_cast<double>(n);
  std::vector<double> x(n);
  for (const std::vector<double>& s : series) {
    for (std::size_t start = 0; start + n <= s.size(); start += static_cast<std::size_t>(hop)) {
      double mean = 0;
      for (std::size_t i = 0; i < n; ++i)
        mean += s[start + i];
      mean /= static_cast<double>(n);
      for (std::size_t i = 0; i < n; ++i)
        x[i] = (s[start + i] - mean) * w[i];
      for (std::size_t k = 0; k <= half; ++k) {
        double re = 0, im = 0;
        for (std::size_t i = 0; i < n; ++i) {
          const double a =
              2.0 * roachlab::kPi * static_cast<double>(k * i % n) / static_cast<double>(n);
          re += x[i] * std::cos(a);
          im -= x[i] * std::sin(a);
        }
        const double scale = (k == 0 || k == half) ? 1.0 : 2.0;
        out.psd[k] += scale * (re * re + im * im) / (fs * w2);
      }
      ++out.segments;
    }
  }
  if (out.segments == 0) {
    std::fill(out.psd.begin(), out.psd.end(), kNaN);
    return out;
  }
  double variance = 0, power = 0, moment = 0;
  std::size_t peak = 1;
  for (std::size_t k = 0; k <= half; ++k) {
    out.psd[k] /= static_cast<double>(out.segments);
    variance += out.psd[k] * fs / static_cast<double>(n);
    if (k >= 1) {
      power += out.psd[k];
      moment += out.psd[k] * out.frequency[k];
      if (out.psd[k] > out.psd[peak])
        peak = k;
    }
  }
  out.centroid_hz = power > 0 ? moment / power : kNaN;
  out.peak_hz = out.frequency[peak];
  out.peak_power = out.psd[peak];
  out.variance = variance;
  return out;
}

YawSpectrum yaw_rate_spectrum(const std::vector<CalibrationStep>& steps, double fs, int segment,
                              int hop) {
  // Runs of consecutive records with motion: (midpoint time, yaw rate).
  std::vector<std::vector<double>> series;
  std::vector<double> tm, w;
  auto flush = [&] {
    if (tm.size() >= 2) {
      std::vector<double> grid;
      std::size_t j = 0;
      for (int m = 0;; ++m) {
        const double g = tm.front() + m / fs;
        if (g > tm.back() + 1e-9)
          break;
        while (j + 2 < tm.size() && tm[j + 1] < g)
          ++j;
        const double f = std::clamp((g - tm[j]) / (tm[j + 1] - tm[j]), 0.0, 1.0);
        grid.push_back(w[j] + f * (w[j + 1] - w[j]));
      }
      series.push_back(std::move(grid));
    }
    tm.clear();
    w.clear();
  };
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const CalibrationStep& c = steps[i];
    const bool valid = c.has_motion() && !std::isnan(c.yaw_rate) && c.interval > 0;
    const bool continues = valid && i > 0 && !tm.empty() && consecutive(steps[i - 1], c);
    if (!continues)
      flush();
    if (valid) {
      tm.push_back(c.t - 0.5 * c.interval);
      w.push_back(c.yaw_rate);
    }
  }
  flush();
  return welch_psd(series, fs, segment, hop);
}

namespace {

// y(t, t+1] = b0 + b1 u_t + b2 u_{t-1} + b3 u_{t-2}, pooled over the (u, y) channels `pick`
// returns for each record pair (a_t's record, the response's record).
template <typename Pick>
LagFit lag_fit(const std::vector<CalibrationStep>& steps, int channels, Pick pick) {
  std::vector<std::vector<double>> x;
  std::vector<double> y;
  for (std::size_t i = 2; i + 1 < steps.size(); ++i) {
    const CalibrationStep& a2 = steps[i - 2];
    const CalibrationStep& a1 = steps[i - 1];
    const CalibrationStep& a = steps[i];
    const CalibrationStep& r = steps[i + 1];
    if (!consecutive(a2, a1) || !consecutive(a1, a) || !consecutive(a, r) || !r.has_motion())
      continue;
    for (int c = 0; c < channels; ++c) {
      double response = 0;
      const double u0 = pick(a, r, c, &response);
      if (std::isnan(response))
        continue;
      x.push_back({1.0, u0, pick(a1, r, c, nullptr), pick(a2, r, c, nullptr)});
      y.push_back(response);
    }
  }
  LagFit out;
  out.n = y.size();
  if (y.size() < 4)
    return out;
  const std::vector<double> b = least_squares(x, y, 4);
  out.b0 = b[0];
  out.b1 = b[1];
  out.b2 = b[2];
  out.b3 = b[3];
  return out;
}

}  // namespace

LagFit crank_lag_fit(const std::vector<CalibrationStep>& steps) {
  return lag_fit(steps, 2,
                 [](const CalibrationStep& a, const CalibrationStep& r, int side, double* y) {
                   if (y != nullptr)
                     *y = side == 0 ? r.crank_left : r.crank_right;
                   return side == 0 ? a.cmd_left : a.cmd_right;
                 });
}

LagFit yaw_lag_fit(const std::vector<CalibrationStep>& steps) {
  return lag_fit(steps, 1, [](const CalibrationStep& a, const CalibrationStep& r, int, double* y) {
    if (y != nullptr)
      *y = r.yaw_rate;
    return a.cmd_right - a.cmd_left;
  });
}

MeanFigure straight_yaw_drift(const std::vector<CalibrationStep>& steps, double threshold) {
  MeanFigure out;
  double sum = 0, sum2 = 0;
  for (std::size_t i = 0; i + 1 < steps.size(); ++i) {
    const CalibrationStep& a = steps[i];
    const CalibrationStep& r = steps[i + 1];
    if (!consecutive(a, r) || !r.has_motion() || std::isnan(r.yaw_rate) ||
        !(std::abs(a.cmd_left - a.cmd_right) < threshold))
      continue;
    sum += r.yaw_rate;
    sum2 += r.yaw_rate * r.yaw_rate;
    ++out.n;
  }
  const auto n = static_cast<double>(out.n);
  if (out.n > 0)
    out.mean = sum / n;
  if (out.n > 1)
    out.standard_error = std::sqrt(std::max(0.0, (sum2 - n * out.mean * out.mean) / (n - 1)) / n);
  return out;
}

LineFit speed_per_hz(const std::vector<CalibrationStep>& steps) {
  std::vector<std::vector<double>> x;
  std::vector<double> y;
  for (std::size_t i = 0; i + 1 < steps.size(); ++i) {
    const CalibrationStep& a = steps[i];
    const CalibrationStep& r = steps[i + 1];
    if (!consecutive(a, r) || !r.has_motion())
      continue;
    x.push_back({1.0, 0.5 * (a.cmd_left + a.cmd_right)});
    y.push_back(r.v_fwd);
  }
  LineFit out;
  out.n = y.size();
  if (y.size() < 2)
    return out;
  const std::vector<double> b = least_squares(x, y, 2);
  out.intercept = b[0];
  out.slope = b[1];
  return out;
}

CalibrationCells calibration_cells(const std::vector<CalibrationStep>& steps,
                                   const CalibrationSettings& s) {
  CalibrationCells c;
  c.oscillation = oscillation_by_command(steps, s.oscillation_edges);
  c.spectrum = yaw_rate_spectrum(steps, s.sample_rate, s.segment, s.hop);
  c.lag = crank_lag_fit(steps);
  c.yaw_lag = yaw_lag_fit(steps);
  c.drift = straight_yaw_drift(steps, s.straight_threshold);
  c.speed = speed_per_hz(steps);
  return c;
}

}  // namespace roachlab::data
