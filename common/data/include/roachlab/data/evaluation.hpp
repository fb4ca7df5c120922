// Open-loop k-step prediction error of dynamics models on held-out rollouts, beside two baselines.
//
// For a start row i whose rows i, i+1, ..., i+k are consecutive steps of one rollout (a chain of
// k transitions), the predictor is rolled out open loop from the TRUE state s(i) with the
// RECORDED actions:  s^(0) = s(i),  s^(j+1) = s^(j) + f(s^(j), a(i+j), c(i)),  and s^(k) is
// compared with s(i+k). c(i) is the conditioning column of the start row (features / one-hot; a
// rollout's conditioning is constant). Every start with a full chain counts once; the baselines
// and all models at the same k use the same starts.
//
// Error metrics (root mean square over the starts; units of the state, roachlab/state/state.hpp):
//   position_3d  [m]     norm of the 3-D position error (x, y, z)
//   position_xy  [m]     norm of the horizontal position error (x, y): what path following sees
//   velocity     [m/s]   norm of the 3-D world velocity error
//   heading      [rad]   wrapped yaw error, yaw = atan2(sin_yaw, cos_yaw) of each state
//   attitude     [rad]   wrapped roll and pitch errors, pooled (root mean over both)
//   body_rate    [rad/s] norm of the 3-D gyro-rate error
//   crank_angle  [rad]   wrapped crank-angle errors, left and right pooled
//   crank_rate   [rad/s] crank-rate errors, left and right pooled
//   motor        [V]     back-EMF left/right and battery errors, pooled
// and change_nmse: mean over the 24 values of  E[(s^(k) - s(i+k))^2] / Var(s(i+k) - s(i)), the
// squared error relative to the spread of the true k-step change (values whose change has zero
// variance are left out). 1 is about what "no change" scores when changes average to zero.
// Groups follow roachlab::state::group_of; the cranks group is split into angle and rate.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "roachlab/data/dataset.hpp"
#include "roachlab/learning/ensemble.hpp"
#include "roachlab/learning/model.hpp"

namespace roachlab::data {

// Raw states (24 x N), actions (2 x N), conditioning (c x N, 0 x N if none) -> raw state change
// (24 x N).
using StepPredictor =
    std::function<learning::Matrix(const learning::Matrix& states, const learning::Matrix& actions,
                                   const learning::Matrix& conditioning)>;

// The model's predict() (its workspace path, `threads` worker threads (std::thread) splitting the
// columns); keeps a reference to `model` (it must outlive the predictor). Plain models ignore the
// conditioning. Not thread-safe (one workspace per predictor).
StepPredictor model_predictor(const learning::DynamicsModel& model, int threads = 1);
// The mean of the members' predictions (an ensemble); throws std::invalid_argument for none.
StepPredictor mean_predictor(std::vector<StepPredictor> members);
// mean_predictor of model_predictor(member) for every member of `ensemble` (which must outlive
// the predictor); an ensemble of one is that model's predictor.
StepPredictor ensemble_predictor(const learning::Ensemble& ensemble, int threads = 1);
// Baseline: s(t+1) = s(t).
StepPredictor no_change_predictor();
// Baseline: constant-velocity extrapolation, position += v * dt (dt = the control period; the
// models do not see the measured step duration either), everything else unchanged.
StepPredictor constant_velocity_predictor(double dt = 0.1);
// Routes each column to per_label[argmax of its one-hot conditioning column] (e.g. one plain model
// per terrain); the routed predictor receives an empty conditioning. Columns whose conditioning
// is all zero throw std::invalid_argument.
StepPredictor terrain_routed_predictor(std::vector<StepPredictor> per_label);

enum class Metric : int {
  kPosition,  // 3-D
  kPositionXY,
  kVelocity,
  kHeading,
  kAttitude,
  kBodyRate,
  kCrankAngle,
  kCrankRate,
  kMotor,
};
inline constexpr int kMetricCount = 9;
const char* metric_name(Metric m);
const char* metric_unit(Metric m);

struct HorizonError {
  int k = 0;
  std::size_t starts = 0;  // number of k-step chains evaluated
  std::array<double, kMetricCount> rmse{};
  double change_nmse = 0.0;
  double operator[](Metric m) const { return rmse[static_cast<int>(m)]; }
};

struct EvaluationSettings {
  std::vector<int> horizons{1, 5, 10};  // each in [1, 50]
};

struct Evaluation {
  std::string name;
  std::vector<HorizonError> horizons;  // in the order of settings.horizons
  // Throws std::out_of_range if k was not evaluated.
  const HorizonError& at(int k) const;
};

// Evaluates on the rows of `rollouts` (empty = every rollout of ds). `conditioning` has one column
// per row of ds (conditioning_matrix()), or 0 rows. Throws std::invalid_argument for bad sizes or
// horizons, std::runtime_error if a predictor returns a wrongly sized matrix.
Evaluation evaluate(const std::string& name, const StepPredictor& predictor, const Dataset& ds,
                    const learning::Matrix& conditioning,
                    const std::vector<std::int32_t>& rollouts = {},
                    const EvaluationSettings& settings = {});

// Evaluations of one subset of a data set (e.g. "all", or one terrain's rollouts).
struct EvaluationGroup {
  std::string name;
  std::vector<Evaluation> evaluations;
};
// Machine-readable figures: {"groups": [{"group": NAME, "evaluations": [{"name": NAME,
// "horizons": [{"k": K, "starts": N, "<metric>": RMSE, ..., "change_nmse": X}]}]}]}, one key per
// metric_name(); values that are not finite are null.
std::string evaluation_json(const std::vector<EvaluationGroup>& groups);

// A Markdown table: one row per evaluation, one column per metric (and change_nmse), at horizon k.
std::string evaluation_table(const std::vector<Evaluation>& evaluations, int k);

}  // namespace roachlab::data
