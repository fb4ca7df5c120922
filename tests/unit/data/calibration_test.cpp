// Calibration figures (roachlab/data/calibration.hpp) on synthetic signals with hand-computable
// answers: a hand-built data set's records, a sinusoid's spectral peak, a known lag's
// coefficients, a known slope, a known drift and the RMS of a sinusoidal roll.
#include "roachlab/data/calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "roachlab/core/robot_constants.hpp"

using namespace roachlab;

namespace {

// One rollout of `n` steps at 0.1 s (optionally jittered), with callbacks for the fields.
struct Synth {
  std::int32_t rollout = 0;
  int n = 50;
  double jitter = 0.0;  // uniform +/- jitter of each stamp around 0.1 k [s] (not cumulative)
  std::uint64_t seed = 1;
};

data::CalibrationStep step_at(std::int32_t rollout, int step, double t) {
  data::CalibrationStep c;
  c.rollout = rollout;
  c.step = step;
  c.t = t;
  return c;
}

// Records of one rollout whose yaw rate over each interval is w(t_mid).
template <class F>
void add_yaw_rollout(std::vector<data::CalibrationStep>* out, const Synth& s, F w) {
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> u(-s.jitter, s.jitter);
  for (int k = 0; k < s.n; ++k) {
    const double t = 0.1 * k + u(rng);
    data::CalibrationStep c = step_at(s.rollout, k, t);
    if (k > 0) {
      c.interval = t - out->back().t;
      c.yaw_rate = w(t - 0.5 * c.interval);
      c.v_fwd = c.v_lat = c.crank_left = c.crank_right = 0.0;
    }
    out->push_back(c);
  }
}

}  // namespace

TEST(DataCalibration, StepsFromADatasetFollowTheTransitionAlignment) {
  data::Dataset ds;
  // Rollout 3: heading 0.5 rad, moving at 0.2 m/s along it and 0.05 m/s to its left; yaw grows
  // 0.1 rad per 0.1 s; roll 0.2, pitch -0.1. Step 2 is missing (a dropped row).
  for (int k : {0, 1, 3, 4}) {
    state::State s{};
    const double yaw = 0.5 + 0.1 * k;
    const double h = yaw - 0.05;  // mean heading of the interval ending here
    s[state::kVx] = 0.2 * std::cos(h) - 0.05 * std::sin(h);
    s[state::kVy] = 0.2 * std::sin(h) + 0.05 * std::cos(h);
    s[state::kCosYaw] = std::cos(yaw);
    s[state::kSinYaw] = std::sin(yaw);
    s[state::kCosRoll] = std::cos(0.2);
    s[state::kSinRoll] = std::sin(0.2);
    s[state::kCosPitch] = std::cos(-0.1);
    s[state::kSinPitch] = std::sin(-0.1);
    s[state::kCrankRateL] = 2 * roachlab::kPi * 5.0;
    s[state::kCrankRateR] = 2 * roachlab::kPi * 6.0;
    ds.add_row(0.1 * k, 3, k, 0, s, {4.0 + k, 7.0});
  }
  const std::vector<data::CalibrationStep> all = data::calibration_steps(ds);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_FALSE(all[0].has_motion());  // no previous step
  EXPECT_TRUE(all[1].has_motion());
  EXPECT_FALSE(all[2].has_motion());  // step 2 missing
  EXPECT_TRUE(all[3].has_motion());
  const data::CalibrationStep& c = all[3];
  EXPECT_EQ(c.rollout, 3);
  EXPECT_EQ(c.step, 4);
  EXPECT_DOUBLE_EQ(c.cmd_left, 8.0);
  EXPECT_DOUBLE_EQ(c.cmd_right, 7.0);
  EXPECT_NEAR(c.interval, 0.1, 1e-12);
  EXPECT_NEAR(c.v_fwd, 0.2, 1e-12);
  EXPECT_NEAR(c.v_lat, 0.05, 1e-12);
  EXPECT_NEAR(c.yaw_rate, 1.0, 1e-9);
  EXPECT_NEAR(c.roll, 0.2, 1e-12);
  EXPECT_NEAR(c.pitch, -0.1, 1e-12);
  EXPECT_NEAR(c.crank_left, 5.0, 1e-12);
  EXPECT_NEAR(c.crank_right, 6.0, 1e-12);
  // first_step drops the start-up rows.
  const std::vector<data::CalibrationStep> late = data::calibration_steps(ds, 3);
  ASSERT_EQ(late.size(), 2u);
  EXPECT_FALSE(late[0].has_motion());
  EXPECT_TRUE(late[1].has_motion());
}

TEST(DataCalibration, WelchPsdOfASinusoidAtABinFrequency) {
  // A = 1 at bin 4 of 32 at 10 Hz (1.25 Hz). Periodic Hann: |X_k0| = A N / 4, sum w^2 = 3N/8,
  // so PSD(k0) = 2 (A N / 4)^2 / (fs 3N/8) = A^2 N / (3 fs); total power A^2 / 2 (Parseval).
  const double fs = 10.0, f0 = 1.25;
  std::vector<double> x;
  for (int i = 0; i < 200; ++i)
    x.push_back(0.7 +
                std::sin(2 * roachlab::kPi * f0 * i / fs + 0.3));  // offset removed per segment
  const data::YawSpectrum s = data::welch_psd({x}, fs, 32, 8);
  EXPECT_EQ(s.segments, (200u - 32u) / 8u + 1u);
  ASSERT_EQ(s.psd.size(), 17u);
  EXPECT_DOUBLE_EQ(s.peak_hz, 1.25);
  EXPECT_NEAR(s.peak_power, 32.0 / 30.0, 1e-9);
  EXPECT_NEAR(s.psd[3], s.peak_power / 4, 1e-9);  // Hann leakage: half amplitude next door
  EXPECT_NEAR(s.psd[5], s.peak_power / 4, 1e-9);
  EXPECT_NEAR(s.psd[7], 0.0, 1e-9);
  EXPECT_NEAR(s.variance, 0.5, 1e-9);      // the sinusoid's power A^2 / 2
  EXPECT_NEAR(s.centroid_hz, 1.25, 1e-9);  // symmetric leakage
  EXPECT_THROW(data::welch_psd({x}, fs, 31, 8), std::invalid_argument);
  // Too short for one segment: no figure.
  EXPECT_TRUE(std::isnan(data::welch_psd({std::vector<double>(10, 1.0)}, fs, 32, 8).peak_hz));
}

TEST(DataCalibration, YawSpectrumResamplesJitteredStampsToTheGrid) {
  // Yaw rate 0.8 sin(2 pi 1.25 t) + 0.3 (CCW drift), 20 rollouts of 48 intervals; stamps jitter
  // +/-15 ms (like the real host stamps). Peak at 1.25 Hz (bin 4 of 32), power near the
  // jitter-free A^2 N / (3 fs) = 0.64 * 32 / 30.
  std::vector<data::CalibrationStep> steps, exact;
  for (int r = 0; r < 20; ++r) {
    Synth s;
    s.rollout = r;
    s.n = 49;
    s.seed = static_cast<std::uint64_t>(r + 1);
    auto w = [](double t) { return 0.3 + 0.8 * std::sin(2 * roachlab::kPi * 1.25 * t); };
    add_yaw_rollout(&exact, s, w);
    s.jitter = 0.015;
    add_yaw_rollout(&steps, s, w);
  }
  const data::YawSpectrum e = data::yaw_rate_spectrum(exact, 10.0, 32, 8);
  EXPECT_EQ(e.segments, 20u * 3u);  // 48 samples: segments at 0, 8, 16
  EXPECT_DOUBLE_EQ(e.peak_hz, 1.25);
  EXPECT_NEAR(e.peak_power, 0.64 * 32.0 / 30.0, 1e-6);
  const data::YawSpectrum j = data::yaw_rate_spectrum(steps, 10.0, 32, 8);
  EXPECT_DOUBLE_EQ(j.peak_hz, 1.25);
  EXPECT_NEAR(j.peak_power, e.peak_power, 0.15 * e.peak_power);
  // A gap (missing step) splits a run: two runs of 24 intervals are shorter than a segment.
  std::vector<data::CalibrationStep> gap;
  Synth s;
  s.n = 49;
  add_yaw_rollout(&gap, s, [](double t) { return std::sin(2 * roachlab::kPi * 2.5 * t); });
  gap.erase(gap.begin() + 25);
  gap[25].interval = data::kCalibrationNaN;  // its previous step is gone
  gap[25].yaw_rate = data::kCalibrationNaN;
  EXPECT_EQ(data::yaw_rate_spectrum(gap, 10.0, 32, 8).segments, 0u);
}

TEST(DataCalibration, LagFitRecoversKnownCoefficients) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(2.0, 9.0);
  std::vector<data::CalibrationStep> steps;
  // Exact: f(t, t+1] = 0.2 + 0.6 a_t + 0.3 a_{t-1} + 0.05 a_{t-2} (left), same law on the right.
  for (int r = 0; r < 10; ++r) {
    for (int k = 0; k < 50; ++k) {
      data::CalibrationStep c = step_at(r, k, 0.1 * k);
      c.cmd_left = u(rng);
      c.cmd_right = u(rng);
      if (k >= 3) {
        auto law = [&](double a0, double a1, double a2) {
          return 0.2 + 0.6 * a0 + 0.3 * a1 + 0.05 * a2;
        };
        const auto& p1 = steps[steps.size() - 1];
        const auto& p2 = steps[steps.size() - 2];
        const auto& p3 = steps[steps.size() - 3];
        c.interval = 0.1;
        c.yaw_rate = c.v_fwd = c.v_lat = 0;
        c.crank_left = law(p1.cmd_left, p2.cmd_left, p3.cmd_left);
        c.crank_right = law(p1.cmd_right, p2.cmd_right, p3.cmd_right);
      }
      steps.push_back(c);
    }
  }
  const data::LagFit f = data::crank_lag_fit(steps);
  EXPECT_EQ(f.n, 10u * 2u * 47u);  // t = 2..48 with t+1 having motion (from step 3)
  EXPECT_NEAR(f.b0, 0.2, 1e-9);
  EXPECT_NEAR(f.b1, 0.6, 1e-9);
  EXPECT_NEAR(f.b2, 0.3, 1e-9);
  EXPECT_NEAR(f.b3, 0.05, 1e-9);

  // A discrete first-order lag y(t+1) = alpha a_t + (1 - alpha) y(t) with independent random
  // commands: the fit's weights are alpha (1 - alpha)^j, b2 = alpha (1 - alpha).
  const double alpha = 0.6;
  std::vector<data::CalibrationStep> lag;
  for (int r = 0; r < 200; ++r) {
    double y = 5.5;
    for (int k = 0; k < 50; ++k) {
      data::CalibrationStep c = step_at(r, k, 0.1 * k);
      if (k > 0) {
        y = alpha * lag.back().cmd_left + (1 - alpha) * y;
        c.interval = 0.1;
        c.yaw_rate = c.v_fwd = c.v_lat = 0;
        c.crank_left = c.crank_right = y;
      }
      c.cmd_left = c.cmd_right = u(rng);
      lag.push_back(c);
    }
  }
  const data::LagFit g = data::crank_lag_fit(lag);
  EXPECT_NEAR(g.b1, alpha, 0.01);
  EXPECT_NEAR(g.b2, alpha * (1 - alpha), 0.01);
  EXPECT_NEAR(g.b3, alpha * (1 - alpha) * (1 - alpha), 0.01);
}

TEST(DataCalibration, YawLagFitRecoversTheTurnResponseToRightMinusLeft) {
  // yaw_rate(t, t+1] = 0.05 + 0.09 u_t + 0.12 u_{t-1} - 0.02 u_{t-2}, u = R - L: the fit returns
  // the weights exactly, one sample per transition; records without motion are not responses.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(2.0, 9.0);
  std::vector<data::CalibrationStep> steps;
  for (int r = 0; r < 8; ++r) {
    for (int k = 0; k < 40; ++k) {
      data::CalibrationStep c = step_at(r, k, 0.1 * k);
      if (k > 2) {
        const auto turn = [&](int back) {
          const data::CalibrationStep& a = steps[steps.size() - static_cast<std::size_t>(back)];
          return a.cmd_right - a.cmd_left;
        };
        c.interval = 0.1;
        c.yaw_rate = 0.05 + 0.09 * turn(1) + 0.12 * turn(2) - 0.02 * turn(3);
        c.v_fwd = c.v_lat = c.crank_left = c.crank_right = 0;
      }
      c.cmd_left = u(rng);
      c.cmd_right = u(rng);
      steps.push_back(c);
    }
  }
  const data::LagFit f = data::yaw_lag_fit(steps);
  EXPECT_EQ(f.n, 8u * 37u);  // t = 2..38 with t+1 having motion (from step 3)
  EXPECT_NEAR(f.b0, 0.05, 1e-9);
  EXPECT_NEAR(f.b1, 0.09, 1e-9);
  EXPECT_NEAR(f.b2, 0.12, 1e-9);
  EXPECT_NEAR(f.b3, -0.02, 1e-9);
  // The crank fit on the same records sees no crank response.
  EXPECT_NEAR(data::crank_lag_fit(steps).b1, 0.0, 1e-9);
}

TEST(DataCalibration, SpeedSlopeAndStraightDrift) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(2.0, 9.0);
  std::vector<data::CalibrationStep> steps;
  for (int r = 0; r < 5; ++r) {
    for (int k = 0; k < 50; ++k) {
      data::CalibrationStep c = step_at(r, k, 0.1 * k);
      if (k > 0) {
        const data::CalibrationStep& p = steps.back();
        c.interval = 0.1;
        c.v_fwd = 0.1 + 0.015 * 0.5 * (p.cmd_left + p.cmd_right);  // response to a_{t-1}
        // Straight commands drift +0.25 rad/s, others turn by the difference.
        c.yaw_rate = std::abs(p.cmd_left - p.cmd_right) < 0.5 ? 0.25 : -0.2 * (p.cmd_left - 5);
        c.v_lat = c.crank_left = c.crank_right = 0;
      }
      c.cmd_left = u(rng);
      c.cmd_right = (k % 4 == 0) ? c.cmd_left + 0.3 : u(rng);
      steps.push_back(c);
    }
  }
  const data::LineFit s = data::speed_per_hz(steps);
  EXPECT_EQ(s.n, 5u * 49u);
  EXPECT_NEAR(s.intercept, 0.1, 1e-9);
  EXPECT_NEAR(s.slope, 0.015, 1e-9);
  const data::MeanFigure d = data::straight_yaw_drift(steps, 0.5);
  EXPECT_GE(d.n, 5u * 12u);  // every 4th command at least (k = 0, 4, ..., 48 of 0..48)
  EXPECT_NEAR(d.mean, 0.25, 1e-12);
  EXPECT_NEAR(d.standard_error, 0.0, 1e-6);  // every straight step drifts the same
}

TEST(DataCalibration, OscillationIsTheRmsAboutTheRolloutMeanPerCommandBin) {
  // Two rollouts: the command (L+R)/2 of a_{t-1} sets the roll amplitude (3 Hz -> 0.05 rad,
  // 7 Hz -> 0.15 rad), sampled at a quarter period so the RMS of A sin is exactly A / sqrt(2);
  // each rollout has its own offset (marker frame) that must not count.
  std::vector<data::CalibrationStep> steps;
  for (int r = 0; r < 2; ++r) {
    const double cmd = r == 0 ? 3.0 : 7.0;
    const double amp = r == 0 ? 0.05 : 0.15;
    for (int k = 0; k < 40; ++k) {
      data::CalibrationStep c = step_at(r, k, 0.1 * k);
      c.cmd_left = cmd - 0.5;
      c.cmd_right = cmd + 0.5;
      c.roll = (r == 0 ? 0.1 : -0.2) + amp * std::sin(roachlab::kPi / 2 * k);
      c.pitch = 0.3 + 0.5 * amp * std::cos(roachlab::kPi / 2 * k);
      steps.push_back(c);
    }
  }
  const auto bins = data::oscillation_by_command(steps, {2, 4, 6, 8});
  ASSERT_EQ(bins.size(), 3u);
  EXPECT_EQ(bins[0].n, 39u);  // records with a previous step
  EXPECT_EQ(bins[1].n, 0u);
  EXPECT_TRUE(std::isnan(bins[1].roll_sd));
  EXPECT_EQ(bins[2].n, 39u);
  // The rollout mean is over all 40 records (a whole number of periods: exactly the offset); the
  // binned records skip k = 0 (sin 0 = 0): RMS^2 = A^2 * 20 / 39.
  EXPECT_NEAR(bins[0].roll_sd, 0.05 * std::sqrt(20.0 / 39.0), 1e-12);
  EXPECT_NEAR(bins[2].roll_sd, 0.15 * std::sqrt(20.0 / 39.0), 1e-12);
  EXPECT_NEAR(bins[2].pitch_sd, 0.075 * std::sqrt(19.0 / 39.0), 1e-12);  // cos: k = 0 is a peak
}

TEST(DataCalibration, CellsBundleEveryFigure) {
  std::vector<data::CalibrationStep> steps;
  Synth s;
  s.n = 49;
  add_yaw_rollout(&steps, s, [](double t) { return std::sin(2 * roachlab::kPi * 1.25 * t); });
  for (auto& c : steps) {
    c.cmd_left = 5.0;
    c.cmd_right = 5.1;
  }
  const data::CalibrationCells cells = data::calibration_cells(steps);
  EXPECT_EQ(cells.oscillation.size(), 5u);
  EXPECT_DOUBLE_EQ(cells.spectrum.peak_hz, 1.25);
  EXPECT_EQ(cells.drift.n, 48u);
  EXPECT_EQ(cells.speed.n, 48u);
  EXPECT_TRUE(std::isnan(cells.speed.slope));  // one command value: slope undetermined
}
