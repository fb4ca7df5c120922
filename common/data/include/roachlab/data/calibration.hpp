// Calibration figures of the simulator twin against the real robot, computed by the SAME code on
// both sides: the real lab logs (import_lab_logs) and simulated rollouts (collect, e.g. replaying
// the real command sequences) are both Datasets, turned into per-step records here and then
// measured (docs/simulator.md, "New calibration cells", defines every figure).
//
// Alignment (as STATS.md): the command a_t of row t acts during (t, t+1]; the response to it is
// the motion over that interval, i.e. the motion stored with row t+1. A TRANSITION is a pair of
// records of one rollout with consecutive steps.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "roachlab/data/dataset.hpp"

namespace roachlab::data {

inline constexpr double kCalibrationNaN = std::numeric_limits<double>::quiet_NaN();

// One control step.
struct CalibrationStep {
  std::int32_t rollout = 0;
  std::int32_t step = 0;
  double t = 0;                        // [s]
  double cmd_left = 0, cmd_right = 0;  // a_t [Hz = rev/s], acting during (t, t+1]
  double roll = 0, pitch = 0;          // at t [rad] (ZYX, from the state's cos/sin)
  // Motion over the interval (t_prev, t] ending at this row; NaN when the previous step of the
  // rollout is not in the data set.
  double interval = kCalibrationNaN;  // t - t_prev [s]
  double v_fwd = kCalibrationNaN;     // world velocity of the state projected on the mean heading
  double v_lat = kCalibrationNaN;     //   of t_prev and t: forward, left [m/s]
  double yaw_rate = kCalibrationNaN;  // wrapped yaw change / interval [rad/s] (pose, not gyro)
  double crank_left = kCalibrationNaN, crank_right = kCalibrationNaN;  // state rates [Hz]
  bool has_motion() const { return !std::isnan(interval); }
};

// Records of every row with step >= first_step (the lab importer keeps steps >= 2; pass 2 for
// simulated data sets to drop the same start-up steps). Rows must be grouped by rollout in step
// order (as every Dataset is).
std::vector<CalibrationStep> calibration_steps(const Dataset& ds, int first_step = 0);

struct CalibrationSettings {
  // a. oscillation: bin edges of the mean command (L+R)/2 [Hz] of a_{t-1}
  std::vector<double> oscillation_edges{2, 4, 6, 8, 10, 12};
  // b. spectrum: resampling rate [Hz], Welch segment length and hop [samples]
  double sample_rate = 10.0;
  int segment = 32;
  int hop = 8;
  // d. straight commands: |L - R| of a_t below this [Hz]
  double straight_threshold = 0.5;
};

// a. Roll and pitch oscillation per command bin: the RMS deviation of roll (pitch) at t from its
// rollout's mean roll (pitch) (removes marker-frame offsets), over records whose previous step is
// present, binned by (L+R)/2 of the command a_{t-1} that acted over the interval ending at t.
struct OscillationBin {
  double lo = 0, hi = 0;  // [lo, hi) Hz
  std::size_t n = 0;
  double roll_sd = kCalibrationNaN, pitch_sd = kCalibrationNaN;  // [rad]
};
std::vector<OscillationBin> oscillation_by_command(const std::vector<CalibrationStep>& steps,
                                                   const std::vector<double>& edges);

// b. Yaw-rate spectrum: per run of consecutive records with motion, the yaw rates (one per
// interval, placed at the interval's midpoint) are linearly interpolated onto a uniform grid of
// `sample_rate` starting at the first midpoint (the real host stamps jitter around 0.1 s, the
// simulator's do not). Welch: segments of `segment` samples every `hop` samples, segment mean
// removed, periodic Hann window, one-sided PSD [(rad/s)^2 per Hz] averaged over all segments.
// The peak is the largest PSD bin above 0 Hz (bins k*sample_rate/segment, k = 1..segment/2).
struct YawSpectrum {
  std::size_t segments = 0;
  std::vector<double> frequency;  // [Hz], k = 0..segment/2
  std::vector<double> psd;        // [(rad/s)^2 / Hz]
  double peak_hz = kCalibrationNaN;
  double peak_power = kCalibrationNaN;  // PSD at the peak [(rad/s)^2 / Hz]
  double variance = kCalibrationNaN;    // sum of the PSD x bin width [(rad/s)^2]
  // Power-weighted mean frequency of the bins above 0 Hz, sum f P / sum P [Hz]: where the power
  // sits even when the spectrum is too flat for its peak to mean much.
  double centroid_hz = kCalibrationNaN;
};
YawSpectrum yaw_rate_spectrum(const std::vector<CalibrationStep>& steps, double sample_rate,
                              int segment, int hop);
// The same on one uniformly sampled series (building block; exposed for tests).
YawSpectrum welch_psd(const std::vector<std::vector<double>>& series, double sample_rate,
                      int segment, int hop);

// c. Crank response lag (STATS.md section 4): per side, pooled, least squares
// f(t, t+1] = b0 + b1 a_t + b2 a_{t-1} + b3 a_{t-2} over records t with t-2, t-1 and t+1 present.
struct LagFit {
  std::size_t n = 0;  // samples (two per transition)
  double b0 = kCalibrationNaN, b1 = kCalibrationNaN, b2 = kCalibrationNaN, b3 = kCalibrationNaN;
};
LagFit crank_lag_fit(const std::vector<CalibrationStep>& steps);
// The same for the body's yaw: yaw_rate(t, t+1] = b0 + b1 u_t + b2 u_{t-1} + b3 u_{t-2} with
// u = R - L of the command [Hz]; b2 / b1 is how much of the turn shows one step late.
LagFit yaw_lag_fit(const std::vector<CalibrationStep>& steps);

// d. Yaw drift on straight commands: mean yaw rate over (t, t+1] for transitions with
// |L - R| of a_t below the threshold.
struct MeanFigure {
  std::size_t n = 0;
  double mean = kCalibrationNaN;
  double standard_error = kCalibrationNaN;  // sample sd / sqrt(n)
};
MeanFigure straight_yaw_drift(const std::vector<CalibrationStep>& steps, double threshold);

// e. Speed per Hz: least squares v_fwd(t, t+1] = c0 + c1 (L+R)/2 of a_t over all transitions
// (STATS.md section 3's c1).
struct LineFit {
  std::size_t n = 0;
  double intercept = kCalibrationNaN, slope = kCalibrationNaN;
};
LineFit speed_per_hz(const std::vector<CalibrationStep>& steps);

struct CalibrationCells {
  std::vector<OscillationBin> oscillation;
  YawSpectrum spectrum;
  LagFit lag;
  LagFit yaw_lag;
  MeanFigure drift;
  LineFit speed;
};
CalibrationCells calibration_cells(const std::vector<CalibrationStep>& steps,
                                   const CalibrationSettings& settings = {});

// Least squares y = X b over the first p columns of each row of x, through the normal equations
// (small p), Gaussian elimination with partial pivoting; NaNs when the system is singular.
std::vector<double> least_squares(const std::vector<std::vector<double>>& x,
                                  const std::vector<double>& y, std::size_t p);

}  // namespace roachlab::data
