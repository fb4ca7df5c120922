#include "roachlab/planning/critics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace roachlab::planning {

namespace {

void check_weight(double w, const char* name) {
  if (!(w >= 0.0) || !std::isfinite(w))
    throw std::invalid_argument(std::string("critics: ") + name + " must be finite and >= 0");
}

// The paper's Eqn. 1 over the horizon (score_candidates), optionally with the pure-pursuit
// heading reference. Sets total.
class PathCritic final : public Critic {
 public:
  explicit PathCritic(double lookahead) : lookahead_(lookahead) {}
  const char* name() const override { return "path"; }
  void score(const CriticInput& in, CandidateCosts& c) const override {
    score_candidates(in.task->path, in.start_segment, in.task->weights, *in.points, c, lookahead_);
  }

 private:
  double lookahead_;
};

class SmoothnessCritic final : public Critic {
 public:
  explicit SmoothnessCritic(double w) : w_(w) {}
  const char* name() const override { return "smoothness"; }
  void score(const CriticInput& in, CandidateCosts& c) const override {
    const ActionSet& a = *in.actions;
    const Eigen::Index n = in.points->candidates();
    for (Eigen::Index i = 0; i < n; ++i) {
      double prev_l = in.executing[0], prev_r = in.executing[1];
      double sum = 0.0;
      for (const Matrix& m : a) {
        const double dl = m(0, i) - prev_l, dr = m(1, i) - prev_r;
        sum += dl * dl + dr * dr;
        prev_l = m(0, i);
        prev_r = m(1, i);
      }
      c.smoothness[i] = sum;
      c.total[i] += w_ * sum;
    }
  }

 private:
  double w_;
};

class TerminalCritic final : public Critic {
 public:
  TerminalCritic(double w_lateral, double w_remaining) : wl_(w_lateral), wr_(w_remaining) {}
  const char* name() const override { return "terminal"; }
  void score(const CriticInput& in, CandidateCosts& c) const override {
    const Path& path = in.task->path;
    const RolloutPoints& p = *in.points;
    const Eigen::Index last = p.horizon() - 1;
    for (Eigen::Index i = 0; i < p.candidates(); ++i) {
      const int k = c.segment[i];  // the path critic ran first
      const SegmentProjection pr = project_onto_segment(path, k, p.x(i, last), p.y(i, last));
      c.terminal_lateral[i] = pr.distance;
      c.terminal_remaining[i] = remaining_length(path, k, pr.t);
      c.total[i] += wl_ * pr.distance + wr_ * c.terminal_remaining[i];
    }
  }

 private:
  double wl_, wr_;
};

class UncertaintyCritic final : public Critic {
 public:
  explicit UncertaintyCritic(double w) : w_(w) {}
  const char* name() const override { return "uncertainty"; }
  void score(const CriticInput& in, CandidateCosts& c) const override {
    const RolloutPoints& p = *in.points;
    for (Eigen::Index i = 0; i < p.candidates(); ++i) {
      const double sum = static_cast<double>(p.spread.row(i).sum());
      c.uncertainty[i] = sum;
      c.total[i] += w_ * sum;
    }
  }

 private:
  double w_;
};

}  // namespace

void validate(const CriticSettings& s) {
  check_weight(s.heading_lookahead, "heading_lookahead");
  check_weight(s.w_smooth, "w_smooth");
  check_weight(s.w_terminal_lateral, "w_terminal_lateral");
  check_weight(s.w_terminal_remaining, "w_terminal_remaining");
  check_weight(s.w_uncertainty, "w_uncertainty");
}

CriticSet::CriticSet(const CriticSettings& settings) : settings_(settings) {
  validate(settings_);
  critics_.push_back(std::make_unique<PathCritic>(settings_.heading_lookahead));
  if (settings_.w_smooth > 0.0)
    critics_.push_back(std::make_unique<SmoothnessCritic>(settings_.w_smooth));
  if (settings_.w_terminal_lateral > 0.0 || settings_.w_terminal_remaining > 0.0)
    critics_.push_back(std::make_unique<TerminalCritic>(settings_.w_terminal_lateral,
                                                        settings_.w_terminal_remaining));
  if (settings_.w_uncertainty > 0.0)
    critics_.push_back(std::make_unique<UncertaintyCritic>(settings_.w_uncertainty));
}

void CriticSet::score(const CriticInput& in, CandidateCosts& costs) const {
  if (in.task == nullptr || in.points == nullptr || in.actions == nullptr)
    throw std::invalid_argument("critics: incomplete input");
  if (costs.total.size() != in.points->candidates())
    costs.resize(in.points->candidates());
  for (const auto& c : critics_)
    c->score(in, costs);
}

}  // namespace roachlab::planning
