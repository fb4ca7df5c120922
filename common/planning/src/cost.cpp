#include "roachlab/planning/cost.hpp"

#include <cmath>
#include <stdexcept>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/state/state.hpp"

namespace roachlab::planning {

namespace {

using roachlab::kPi;

// Segment geometry needed per point (cached per segment in the loops).
struct Segment {
  double sx, sy, c, d, inv_len2;
};

Segment segment_of(const Path& path, int k) {
  const Point2& s = path.segment_start(k);
  const Point2& e = path.segment_end(k);
  const double c = e.x - s.x;
  const double d = e.y - s.y;
  return {s.x, s.y, c, d, 1.0 / (c * c + d * d)};
}

inline SegmentProjection project(const Segment& g, double x, double y) {
  const double a = x - g.sx;
  const double b = y - g.sy;
  const double t = (a * g.c + b * g.d) * g.inv_len2;
  const double tc = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
  const double ex = a - tc * g.c;
  const double ey = b - tc * g.d;
  return {t, std::sqrt(ex * ex + ey * ey)};
}

void check_segment(const Path& path, int segment) {
  if (path.segment_count() < 1)
    throw std::invalid_argument("cost: empty path");
  if (segment < 0 || segment >= path.segment_count())
    throw std::out_of_range("cost: segment " + std::to_string(segment) + " outside the path (" +
                            std::to_string(path.segment_count()) + " segments)");
}

}  // namespace

SegmentProjection project_onto_segment(const Path& path, int segment, double x, double y) {
  check_segment(path, segment);
  return project(segment_of(path, segment), x, y);
}

double heading_error(double yaw, double direction) {
  return std::abs(state::wrap_angle(yaw - direction));
}

bool switches_segment(const Path& path, int segment, double x, double y, SwitchRule rule) {
  check_segment(path, segment);
  if (segment + 1 >= path.segment_count())
    return false;
  const double dc = project(segment_of(path, segment), x, y).distance;
  const double dn = project(segment_of(path, segment + 1), x, y).distance;
  return rule == SwitchRule::kNonStrict ? dn <= dc : dn < dc;
}

void RolloutPoints::resize(Eigen::Index n, Eigen::Index horizon) {
  x.resize(n, horizon);
  y.resize(n, horizon);
  cos_yaw.resize(n, horizon);
  sin_yaw.resize(n, horizon);
  spread.setZero(n, horizon);
}

void CandidateCosts::resize(Eigen::Index n) {
  total.resize(n);
  distance.resize(n);
  progress.resize(n);
  heading.resize(n);
  smoothness.setZero(n);
  terminal_lateral.setZero(n);
  terminal_remaining.setZero(n);
  uncertainty.setZero(n);
  segment.resize(n);
}

void score_candidates(const Path& path, int start_segment, const CostWeights& w,
                      const RolloutPoints& pts, CandidateCosts& out, double heading_lookahead) {
  check_segment(path, start_segment);
  if (!(heading_lookahead >= 0.0) || !std::isfinite(heading_lookahead))
    throw std::invalid_argument("cost: heading lookahead must be finite and >= 0");
  const Eigen::Index n = pts.candidates();
  const Eigen::Index horizon = pts.horizon();
  if (out.total.size() != n)
    out.resize(n);
  const int last = path.segment_count() - 1;
  // All candidates start on the same segment; each keeps its own once it switched.
  for (Eigen::Index i = 0; i < n; ++i) {
    int k = start_segment;
    Segment cur = segment_of(path, k);
    double dir = path.segment_heading(k);
    bool switched = false;
    double prev_t = 0.0;
    double sum_p = 0.0, sum_f = 0.0, sum_h = 0.0;
    for (Eigen::Index h = 0; h < horizon; ++h) {
      const double x = pts.x(i, h);
      const double y = pts.y(i, h);
      SegmentProjection pr = project(cur, x, y);
      double heading_dir = dir;  // the segment before this point's switch test
      if (heading_lookahead > 0.0) {
        // Signed offset left of the segment's line (cross product with the unit direction).
        const double offset =
            (cur.c * (y - cur.sy) - cur.d * (x - cur.sx)) * std::sqrt(cur.inv_len2);
        heading_dir -= std::atan(offset / heading_lookahead);
      }
      if (k < last) {
        const Segment nxt = segment_of(path, k + 1);
        const SegmentProjection pn = project(nxt, x, y);
        if (pn.distance <= pr.distance) {
          ++k;
          cur = nxt;
          dir = path.segment_heading(k);
          switched = true;
          pr = pn;
        }
      }
      sum_p += pr.distance;
      if (!switched)
        sum_f += prev_t - pr.t;
      const double yaw = std::atan2(static_cast<double>(pts.sin_yaw(i, h)),
                                    static_cast<double>(pts.cos_yaw(i, h)));
      double e = std::fmod(std::abs(yaw - heading_dir), 2.0 * kPi);
      if (e > kPi)
        e = 2.0 * kPi - e;
      sum_h += e;
      prev_t = pr.t;
    }
    out.distance[i] = sum_p;
    out.progress[i] = sum_f;
    out.heading[i] = sum_h;
    out.total[i] = w.fp * sum_p + w.ff * sum_f + w.fh * sum_h;
    out.segment[i] = k;
  }
}

PathCostSummary executed_path_cost(const Path& path, const std::vector<Pose2>& trajectory,
                                   const CostWeights& w, SwitchRule rule) {
  check_segment(path, 0);
  ExecutedCost cost(rule);
  for (const Pose2& p : trajectory)
    cost.add(path, p);
  return cost.summary(w);
}

void ExecutedCost::add(const Path& path, const Pose2& p) {
  const int last = path.segment_count() - 1;
  SegmentProjection pr = project(segment_of(path, k_), p.x, p.y);
  const double heading_dir = path.segment_heading(k_);
  bool switched = false;
  if (k_ < last) {
    const SegmentProjection pn = project(segment_of(path, k_ + 1), p.x, p.y);
    if (rule_ == SwitchRule::kNonStrict ? pn.distance <= pr.distance : pn.distance < pr.distance) {
      ++k_;
      switched = true;
      pr = pn;
    }
  }
  s_.distance += pr.distance;
  if (!switched)
    s_.progress += prev_t_ - pr.t;
  s_.heading += heading_error(p.yaw, heading_dir);
  prev_t_ = pr.t;
  ++s_.points;
}

PathCostSummary ExecutedCost::summary(const CostWeights& w) const {
  PathCostSummary s = s_;
  s.total = w.fp * s.distance + w.ff * s.progress + w.fh * s.heading;
  s.final_segment = k_;
  return s;
}

PathTracker::PathTracker(Path path, double finish_tolerance)
    : path_(std::move(path)), tolerance_(finish_tolerance) {
  check_segment(path_, 0);
  if (!(finish_tolerance >= 0.0))
    throw std::invalid_argument("path tracker: finish tolerance must be >= 0");
}

void PathTracker::reset() {
  segment_ = 0;
  t_ = 0.0;
  distance_ = 0.0;
  switched_ = false;
  finished_ = false;
}

void PathTracker::update(double x, double y) {
  SegmentProjection pr = project(segment_of(path_, segment_), x, y);
  switched_ = false;
  if (segment_ + 1 < path_.segment_count()) {
    const SegmentProjection pn = project(segment_of(path_, segment_ + 1), x, y);
    if (pn.distance < pr.distance) {
      ++segment_;
      switched_ = true;
      pr = pn;
    }
  }
  t_ = pr.t;
  distance_ = pr.distance;
  // Near the goal counts only once the tracked progress has come near it along the path, so a
  // closed loop (goal = start) or a path whose end lies on an earlier segment is not finished
  // at the first pass (issue 18).
  const Point2& g = path_.goal();
  const bool at_goal = std::hypot(x - g.x, y - g.y) <= tolerance_ &&
                       remaining_length(path_, segment_, t_) <= 2.0 * tolerance_;
  const bool past_end = segment_ == path_.segment_count() - 1 && t_ >= 1.0;
  if (at_goal || past_end)
    finished_ = true;
}

bool off_arena(const ArenaBounds& a, double x, double y, double margin) {
  return !(x >= a.min_x + margin && x <= a.max_x - margin && y >= a.min_y + margin &&
           y <= a.max_y - margin);
}

}  // namespace roachlab::planning
