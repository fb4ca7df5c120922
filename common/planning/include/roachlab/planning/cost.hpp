// The paper's path cost (Eqn. 1) as its code evaluates it (method.md "Cost"), the robot's own
// path-progress tracker, the executed-path cost used to report results, and an arena check.
//
// Per point (x, y, yaw) and a current segment k of the path:
//   p  distance from the point to the closest point of segment k;
//   t  projection parameter of the point on segment k as a fraction of the segment,
//      t = (a c + b d) / (c^2 + d^2), (a, b) = point - start, (c, d) = end - start;
//   f  forward progress, previous t - t (previous t starts at 0), negative when moving forward;
//   h  |yaw - direction of segment k| wrapped to [0, pi].
// Segment switching: a point moves to segment k + 1 when its distance to k + 1 is no larger
// than to k (SwitchRule::kNonStrict, the candidates' rule) or strictly smaller
// (SwitchRule::kStrict, the robot's own tracked progress); p and t are then taken on k + 1.
// The last segment has no successor. c = fp p + ff f + fh h.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "roachlab/planning/paths.hpp"

namespace roachlab::planning {

enum class SwitchRule {
  kNonStrict,  // dist(next) <= dist(current): predicted points of the MPC candidates
  kStrict,     // dist(next) <  dist(current): the robot's own state (PathTracker)
};

struct SegmentProjection {
  double t = 0.0;         // projection parameter (fraction of the segment, unclamped)
  double distance = 0.0;  // distance to the closest point of the segment (t clamped to [0, 1])
};

// Projection of (x, y) on segment `segment` (0 <= segment < path.segment_count()).
SegmentProjection project_onto_segment(const Path& path, int segment, double x, double y);

// |yaw - direction| wrapped to [0, pi].
double heading_error(double yaw, double direction);

// Whether a point on `segment` moves to segment + 1 under `rule` (false on the last segment).
bool switches_segment(const Path& path, int segment, double x, double y, SwitchRule rule);

// Predicted points of N candidates over H steps: N x H (row i = candidate i, column h = the
// state after step h + 1), float as the models predict them. Heading comes from (cos, sin) of
// yaw, which need not be unit length (atan2 of the predicted values).
struct RolloutPoints {
  Eigen::MatrixXf x, y, cos_yaw, sin_yaw;
  // The motion model's spread of the step that predicted each point [m] (MotionModel::spread();
  // zero when the model measures none).
  Eigen::MatrixXf spread;
  void resize(Eigen::Index n, Eigen::Index horizon);
  Eigen::Index candidates() const { return x.rows(); }
  Eigen::Index horizon() const { return x.cols(); }
};

// Per-candidate results. distance / progress / heading are the unweighted sums of p, f, h over
// the horizon; segment = segment after the last point. score_candidates() sets total = fp distance
// + ff progress + fh heading; the other critics (critics.hpp) add their weighted terms to total
// and keep their unweighted values in their own arrays (zero when the critic is off).
struct CandidateCosts {
  Eigen::ArrayXd total, distance, progress, heading;
  Eigen::ArrayXd smoothness;          // sum of squared action changes [(rev/s)^2]
  Eigen::ArrayXd terminal_lateral;    // distance of the last point to its segment [m]
  Eigen::ArrayXd terminal_remaining;  // path length left after the last point [m]
  Eigen::ArrayXd uncertainty;         // sum of the points' spread over the horizon [m]
  Eigen::ArrayXi segment;
  void resize(Eigen::Index n);
};

// The MPC critic: scores every candidate over the horizon, exactly as the paper's code:
//   segment = start_segment, switched = false, previous t = 0; for each predicted point:
//     heading direction = direction of the segment before this point's switch test;
//     if dist(segment + 1) <= dist(segment): segment += 1, switched = true (stays switched);
//     cost += fp p + fh h;  if not switched: cost += ff (previous t - t);  previous t = t.
// The current state itself is not scored (the paper's code also scores it; that adds the same
// constant to every candidate and does not change the choice). Allocation-free when `out` has
// been resized to points.candidates().
// heading_lookahead > 0 [m] replaces the heading direction by the direction towards the point
// `heading_lookahead` ahead on the segment's line (pure pursuit): dir - atan(offset / lookahead),
// offset = the point's signed distance left of the line. On the line it is the paper's term; off
// it, the heading term pulls back towards the path. 0: the paper's term.
void score_candidates(const Path& path, int start_segment, const CostWeights& weights,
                      const RolloutPoints& points, CandidateCosts& out,
                      double heading_lookahead = 0.0);

// Cost of one trajectory (Eqn. 1 summed over its points).
struct PathCostSummary {
  int points = 0;
  double distance = 0.0;  // sum of p [m]
  double progress = 0.0;  // sum of f (fractions of segments; negative = forward)
  double heading = 0.0;   // sum of h [rad]
  double total = 0.0;     // fp distance + ff progress + fh heading
  int final_segment = 0;
  double mean() const { return points > 0 ? total / points : 0.0; }  // per point
};

// The executed-path cost used to report results: Eqn. 1 on the executed trajectory, starting
// on segment 0 with previous t = 0, switching with `rule`; unlike a horizon candidate the
// trajectory may switch many times, so the progress term is added at every point that did not
// switch at that point (previous t restarts on the new segment).
PathCostSummary executed_path_cost(const Path& path, const std::vector<Pose2>& trajectory,
                                   const CostWeights& weights,
                                   SwitchRule rule = SwitchRule::kNonStrict);

// The same cost point by point (executed_path_cost folds it over a whole trajectory), so a long
// run keeps its sums instead of every pose. Every add() must name the same path.
class ExecutedCost {
 public:
  explicit ExecutedCost(SwitchRule rule = SwitchRule::kNonStrict) : rule_(rule) {}
  void add(const Path& path, const Pose2& p);
  PathCostSummary summary(const CostWeights& weights) const;

 private:
  SwitchRule rule_;
  int k_ = 0;
  double prev_t_ = 0.0;
  PathCostSummary s_;
};

// The robot's own progress along the path (strict switching rule, at most one segment per
// update, as the paper's code). Finished when within `finish_tolerance` of the last waypoint
// with at most 2 x finish_tolerance of the path left after the tracked point (so a closed loop
// or a path ending on an earlier segment is not finished at the first pass), or past the end
// of the last segment (t >= 1 there).
class PathTracker {
 public:
  explicit PathTracker(Path path, double finish_tolerance = 0.1);

  void reset();
  void update(double x, double y);

  const Path& path() const { return path_; }
  int segment() const { return segment_; }
  double t() const { return t_; }                // projection parameter on segment()
  double distance() const { return distance_; }  // to segment()
  bool switched_last_update() const { return switched_; }
  bool finished() const { return finished_; }
  double finish_tolerance() const { return tolerance_; }

 private:
  Path path_;
  double tolerance_;
  int segment_ = 0;
  double t_ = 0.0;
  double distance_ = 0.0;
  bool switched_ = false;
  bool finished_ = false;
};

// Axis-aligned arena rectangle in the world frame [m].
struct ArenaBounds {
  double min_x = -4.0, max_x = 4.0;
  double min_y = -4.0, max_y = 4.0;
};

// True when (x, y) is outside the arena shrunk by `margin` on every side (margin >= 0 keeps the
// robot that far from the edge).
bool off_arena(const ArenaBounds& arena, double x, double y, double margin = 0.0);

}  // namespace roachlab::planning
