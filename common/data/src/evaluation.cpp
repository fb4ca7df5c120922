#include "roachlab/data/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <unordered_set>

#include "roachlab/core/json_text.hpp"

namespace roachlab::data {
namespace {

using learning::Matrix;
using state::Group;
namespace st = state;

double angle_of(const Matrix& s, Eigen::Index col, int cos_row, int sin_row) {
  return std::atan2(static_cast<double>(s(sin_row, col)), static_cast<double>(s(cos_row, col)));
}

std::vector<int> indices_of(Group g) {
  std::vector<int> idx;
  for (int i = 0; i < st::kStateDim; ++i)
    if (st::group_of(i) == g)
      idx.push_back(i);
  return idx;
}

}  // namespace

StepPredictor model_predictor(const learning::DynamicsModel& model, int threads) {
  auto ws = std::make_shared<learning::PredictWorkspace>();
  ws->threads = std::max(1, threads);
  auto reserved = std::make_shared<Eigen::Index>(0);
  return [&model, ws, reserved](const Matrix& s, const Matrix& a, const Matrix& c) -> Matrix {
    if (s.cols() > *reserved) {
      model.reserve(*ws, s.cols());
      *reserved = s.cols();
    }
    Matrix delta(model.output_dim(), s.cols());
    const Matrix empty(0, s.cols());
    model.predict(s, a, model.conditioning_dim() == 0 ? empty : c, delta, *ws);
    return delta;
  };
}

StepPredictor mean_predictor(std::vector<StepPredictor> members) {
  if (members.empty())
    throw std::invalid_argument("mean_predictor: no members");
  if (members.size() == 1)
    return std::move(members.front());
  return [members = std::move(members)](const Matrix& s, const Matrix& a, const Matrix& c) {
    Matrix sum = members.front()(s, a, c);
    for (std::size_t m = 1; m < members.size(); ++m)
      sum += members[m](s, a, c);
    sum /= static_cast<float>(members.size());
    return sum;
  };
}

StepPredictor ensemble_predictor(const learning::Ensemble& ensemble, int threads) {
  std::vector<StepPredictor> members;
  for (int m = 0; m < ensemble.size(); ++m)
    members.push_back(model_predictor(ensemble.member(m), threads));
  return mean_predictor(std::move(members));
}

StepPredictor no_change_predictor() {
  return [](const Matrix& s, const Matrix&, const Matrix&) -> Matrix {
    return Matrix::Zero(s.rows(), s.cols());
  };
}

StepPredictor constant_velocity_predictor(double dt) {
  return [dt](const Matrix& s, const Matrix&, const Matrix&) -> Matrix {
    Matrix d = Matrix::Zero(s.rows(), s.cols());
    for (int k = 0; k < 3; ++k)
      d.row(st::kX + k) = s.row(st::kVx + k) * static_cast<float>(dt);
    return d;
  };
}

StepPredictor terrain_routed_predictor(std::vector<StepPredictor> per_label) {
  return [per = std::move(per_label)](const Matrix& s, const Matrix& a, const Matrix& c) -> Matrix {
    if (c.cols() != s.cols() || c.rows() != static_cast<Eigen::Index>(per.size()))
      throw std::invalid_argument(
          "terrain_routed_predictor: conditioning must be one-hot with one row per predictor");
    Matrix out(s.rows(), s.cols());
    for (Eigen::Index label = 0; label < c.rows(); ++label) {
      std::vector<Eigen::Index> cols;
      for (Eigen::Index j = 0; j < c.cols(); ++j) {
        Eigen::Index best = 0;
        c.col(j).maxCoeff(&best);
        if (c(best, j) <= 0.0f)
          throw std::invalid_argument("terrain_routed_predictor: a column has no terrain label");
        if (best == label)
          cols.push_back(j);
      }
      if (cols.empty())
        continue;
      const auto n = static_cast<Eigen::Index>(cols.size());
      Matrix ss(s.rows(), n), aa(a.rows(), n);
      for (Eigen::Index j = 0; j < n; ++j) {
        ss.col(j) = s.col(cols[static_cast<std::size_t>(j)]);
        aa.col(j) = a.col(cols[static_cast<std::size_t>(j)]);
      }
      const Matrix d = per[static_cast<std::size_t>(label)](ss, aa, Matrix(0, n));
      if (d.rows() != s.rows() || d.cols() != n)
        throw std::runtime_error("terrain_routed_predictor: predictor returned a wrong shape");
      for (Eigen::Index j = 0; j < n; ++j)
        out.col(cols[static_cast<std::size_t>(j)]) = d.col(j);
    }
    return out;
  };
}

const char* metric_name(Metric m) {
  switch (m) {
    case Metric::kPosition:
      return "position_3d";
    case Metric::kPositionXY:
      return "position_xy";
    case Metric::kVelocity:
      return "velocity";
    case Metric::kHeading:
      return "heading";
    case Metric::kAttitude:
      return "attitude";
    case Metric::kBodyRate:
      return "body_rate";
    case Metric::kCrankAngle:
      return "crank_angle";
    case Metric::kCrankRate:
      return "crank_rate";
    case Metric::kMotor:
      return "motor";
  }
  return "?";
}

const char* metric_unit(Metric m) {
  switch (m) {
    case Metric::kPosition:
    case Metric::kPositionXY:
      return "m";
    case Metric::kVelocity:
      return "m/s";
    case Metric::kHeading:
    case Metric::kAttitude:
    case Metric::kCrankAngle:
      return "rad";
    case Metric::kBodyRate:
    case Metric::kCrankRate:
      return "rad/s";
    case Metric::kMotor:
      return "V";
  }
  return "?";
}

const HorizonError& Evaluation::at(int k) const {
  for (const auto& h : horizons)
    if (h.k == k)
      return h;
  throw std::out_of_range("Evaluation " + name + ": horizon " + std::to_string(k) +
                          " not evaluated");
}

Evaluation evaluate(const std::string& name, const StepPredictor& predictor, const Dataset& ds,
                    const Matrix& conditioning, const std::vector<std::int32_t>& rollouts,
                    const EvaluationSettings& settings) {
  const std::size_t n = ds.size();
  if (conditioning.rows() > 0 && conditioning.cols() != static_cast<Eigen::Index>(n))
    throw std::invalid_argument("evaluate: conditioning needs one column per data set row");
  const std::unordered_set<std::int32_t> keep(rollouts.begin(), rollouts.end());
  auto selected = [&](std::size_t i) { return keep.empty() || keep.count(ds.rollout[i]) > 0; };
  // chain[i]: number of consecutive transitions starting at row i (within selected rollouts).
  std::vector<int> chain(n, 0);
  for (std::size_t i = n; i-- > 0;) {
    if (i + 1 < n && selected(i) && ds.rollout[i + 1] == ds.rollout[i] &&
        ds.step[i + 1] == ds.step[i] + 1)
      chain[i] = chain[i + 1] + 1;
  }
  const std::vector<int> pos = indices_of(Group::kPosition);
  const std::vector<int> vel = indices_of(Group::kVelocity);
  const std::vector<int> rate = indices_of(Group::kBodyRate);
  const std::vector<int> motor = indices_of(Group::kMotor);

  Evaluation ev;
  ev.name = name;
  for (const int k : settings.horizons) {
    if (k < 1 || k > 50)
      throw std::invalid_argument("evaluate: horizons must be in [1, 50]");
    std::vector<std::size_t> starts;
    for (std::size_t i = 0; i < n; ++i)
      if (chain[i] >= k)
        starts.push_back(i);
    HorizonError h;
    h.k = k;
    h.starts = starts.size();
    if (starts.empty()) {
      h.rmse.fill(std::nan(""));
      h.change_nmse = std::nan("");
      ev.horizons.push_back(h);
      continue;
    }
    const auto m = static_cast<Eigen::Index>(starts.size());
    Matrix s(st::kStateDim, m), truth(st::kStateDim, m), a(st::kActionDim, m);
    Matrix c(conditioning.rows(), m);
    for (Eigen::Index j = 0; j < m; ++j) {
      const std::size_t i = starts[static_cast<std::size_t>(j)];
      for (int r = 0; r < st::kStateDim; ++r) {
        s(r, j) = static_cast<float>(ds.states[i][r]);
        truth(r, j) = static_cast<float>(ds.states[i + static_cast<std::size_t>(k)][r]);
      }
      if (conditioning.rows() > 0)
        c.col(j) = conditioning.col(static_cast<Eigen::Index>(i));
    }
    const Matrix s0 = s;
    for (int step = 0; step < k; ++step) {
      for (Eigen::Index j = 0; j < m; ++j) {
        const std::size_t i = starts[static_cast<std::size_t>(j)] + static_cast<std::size_t>(step);
        a(0, j) = static_cast<float>(ds.actions[i][0]);
        a(1, j) = static_cast<float>(ds.actions[i][1]);
      }
      const Matrix d = predictor(s, a, c);
      if (d.rows() != st::kStateDim || d.cols() != m)
        throw std::runtime_error("evaluate: predictor " + name + " returned " +
                                 std::to_string(d.rows()) + " x " + std::to_string(d.cols()) +
                                 ", expected 24 x " + std::to_string(m));
      s += d;
    }
    // Errors in double.
    std::array<double, kMetricCount> sum{};
    std::array<double, kMetricCount> count{};
    auto add = [&](Metric metric, double sq, double cnt) {
      sum[static_cast<int>(metric)] += sq;
      count[static_cast<int>(metric)] += cnt;
    };
    for (Eigen::Index j = 0; j < m; ++j) {
      auto sq_norm = [&](const std::vector<int>& rows) {
        double e = 0;
        for (int r : rows) {
          const double d = static_cast<double>(s(r, j)) - truth(r, j);
          e += d * d;
        }
        return e;
      };
      auto wrapped_sq = [&](int cos_row, int sin_row) {
        const double e =
            st::wrap_angle(angle_of(s, j, cos_row, sin_row) - angle_of(truth, j, cos_row, sin_row));
        return e * e;
      };
      add(Metric::kPosition, sq_norm(pos), 1);
      add(Metric::kPositionXY, sq_norm({st::kX, st::kY}), 1);
      add(Metric::kVelocity, sq_norm(vel), 1);
      add(Metric::kHeading, wrapped_sq(st::kCosYaw, st::kSinYaw), 1);
      add(Metric::kAttitude,
          wrapped_sq(st::kCosRoll, st::kSinRoll) + wrapped_sq(st::kCosPitch, st::kSinPitch), 2);
      add(Metric::kBodyRate, sq_norm(rate), 1);
      add(Metric::kCrankAngle,
          wrapped_sq(st::kCosCrankL, st::kSinCrankL) + wrapped_sq(st::kCosCrankR, st::kSinCrankR),
          2);
      add(Metric::kCrankRate, sq_norm({st::kCrankRateL, st::kCrankRateR}), 2);
      add(Metric::kMotor, sq_norm(motor), static_cast<double>(motor.size()));
    }
    for (int q = 0; q < kMetricCount; ++q)
      h.rmse[static_cast<std::size_t>(q)] =
          std::sqrt(sum[static_cast<std::size_t>(q)] / count[static_cast<std::size_t>(q)]);
    // change_nmse
    double nmse = 0;
    int dims = 0;
    for (int r = 0; r < st::kStateDim; ++r) {
      double mean = 0, mean_sq = 0, err = 0;
      for (Eigen::Index j = 0; j < m; ++j) {
        const double change = static_cast<double>(truth(r, j)) - s0(r, j);
        mean += change;
        mean_sq += change * change;
        const double e = static_cast<double>(s(r, j)) - truth(r, j);
        err += e * e;
      }
      mean /= static_cast<double>(m);
      const double var = mean_sq / static_cast<double>(m) - mean * mean;
      if (var > 1e-12) {
        nmse += err / static_cast<double>(m) / var;
        ++dims;
      }
    }
    h.change_nmse = dims > 0 ? nmse / dims : std::nan("");
    ev.horizons.push_back(h);
  }
  return ev;
}

std::string evaluation_table(const std::vector<Evaluation>& evaluations, int k) {
  std::string out = "| k = " + std::to_string(k) + " | starts |";
  std::string rule = "|---|---|";
  for (int q = 0; q < kMetricCount; ++q) {
    const auto m = static_cast<Metric>(q);
    out += std::string(" ") + metric_name(m) + " [" + metric_unit(m) + "] |";
    rule += "---|";
  }
  out += " change_nmse |\n" + rule + "---|\n";
  char buf[64];
  for (const Evaluation& e : evaluations) {
    const HorizonError& h = e.at(k);
    out += "| " + e.name + " | " + std::to_string(h.starts) + " |";
    for (int q = 0; q < kMetricCount; ++q) {
      std::snprintf(buf, sizeof buf, " %.4f |", h.rmse[static_cast<std::size_t>(q)]);
      out += buf;
    }
    std::snprintf(buf, sizeof buf, " %.3f |\n", h.change_nmse);
    out += buf;
  }
  return out;
}

std::string evaluation_json(const std::vector<EvaluationGroup>& groups) {
  std::string out = "{\"groups\": [";
  for (std::size_t g = 0; g < groups.size(); ++g) {
    out += (g ? ", " : "") + std::string("{\"group\": ") + json_string(groups[g].name) +
           ", \"evaluations\": [";
    const auto& evs = groups[g].evaluations;
    for (std::size_t e = 0; e < evs.size(); ++e) {
      out += (e ? ", " : "") + std::string("{\"name\": ") + json_string(evs[e].name) +
             ", \"horizons\": [";
      for (std::size_t h = 0; h < evs[e].horizons.size(); ++h) {
        const HorizonError& he = evs[e].horizons[h];
        out += (h ? ", " : "") + std::string("{\"k\": ") + std::to_string(he.k) +
               ", \"starts\": " + std::to_string(he.starts);
        for (int q = 0; q < kMetricCount; ++q)
          out += ", " + json_string(metric_name(static_cast<Metric>(q))) + ": " +
                 json_number(he.rmse[static_cast<std::size_t>(q)], 9);
        out += ", \"change_nmse\": " + json_number(he.change_nmse, 9) + "}";
      }
      out += "]}";
    }
    out += "]}";
  }
  return out + "]}\n";
}

}  // namespace roachlab::data
